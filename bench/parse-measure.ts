/**
 * The parse race itself (bench/parse.ts), shared by the Node processes and the Chromium page
 * so that both measure exactly the same way: no Node or DOM API here, only performance.now().
 *
 * - both parsers are warmed up (≥ 300 ms each) before anything is timed;
 * - a batch repeats one parser on one file until it lasts ≥ 50 ms; its figure is the mean
 *   time per parse, garbage collection included (midi-file's garbage is most of its cost
 *   at 20k notes and more; ours is one table per parse);
 * - batches alternate between the parsers in ABBA order (A B, then B A), so both see the
 *   same load and neither always runs just after the other's garbage;
 * - a figure is the median of its batches; a ratio is the ratio of the two medians.
 */
import { parseMidi as midiFileParse } from 'midi-file';
import { parseMidi } from '../src/midi/smf/parse.ts';
import { writeMidi } from '../src/midi/smf/write.ts';
import { generatePiece } from '../tests/fixtures/midi/generate.ts';

/** label, notes, rounds (each round: two batches of each parser, ABBA). */
export const SIZES: readonly (readonly [string, number, number])[] = [
  ['2k', 2_000, 8],
  ['20k', 20_000, 8],
  ['200k', 200_000, 4],
];
const BATCH_MS = 50;
const WARM_MS = 300;
const ROTATE_FILES = 8;

export function median(xs: readonly number[]): number {
  const s = [...xs].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 === 1 ? s[m] : (s[m - 1] + s[m]) / 2;
}

/** Warms f up for WARM_MS and returns how many calls make a batch of at least BATCH_MS. */
function calibrate(f: () => unknown): number {
  let calls = 0;
  const t0 = performance.now();
  while (performance.now() - t0 < WARM_MS || calls < 3) { f(); calls++; }
  const per = (performance.now() - t0) / calls;
  return Math.max(1, Math.ceil(BATCH_MS / per));
}

/** Mean ms per call over one batch of `calls` calls. */
function batch(f: () => unknown, calls: number): number {
  const t0 = performance.now();
  for (let k = 0; k < calls; k++) f();
  return (performance.now() - t0) / calls;
}

/** Median batch time (ms per call) of each parser, batches in ABBA order. */
export function race(parsers: readonly (() => unknown)[], rounds: number): number[] {
  const calls = parsers.map(calibrate);
  const times: number[][] = parsers.map(() => []);
  for (let r = 0; r < rounds; r++) {
    for (let i = 0; i < parsers.length; i++) times[i].push(batch(parsers[i], calls[i]));
    for (let i = parsers.length - 1; i >= 0; i--) times[i].push(batch(parsers[i], calls[i]));
  }
  return times.map(median);
}

/** A parser over several files in turn: one call parses the next file. */
function rotating(parse: (b: Uint8Array) => unknown, files: readonly Uint8Array[]): () => unknown {
  let k = 0;
  return () => parse(files[k++ % files.length]);
}

/** Another peer, timed alone in a process of its own (Node only: @tonejs/midi), up to `maxNotes`. */
export interface Peer {
  readonly name: string;
  readonly maxNotes: number;
  count(bytes: Uint8Array): number;
  parse(bytes: Uint8Array): unknown;
}

export interface Measured {
  readonly figures: Record<string, number>;
  readonly lines: string[];
}

/** The seeded two-hand piece of `n` notes, and a check that our parser reads all of it. */
function piece(n: number): Uint8Array {
  const bytes = writeMidi(generatePiece(n, 1));
  const ours = parseMidi(bytes);
  if (!ours.ok || ours.file.notes.count !== n) throw new Error(`bench parse: our parser read ${ours.ok ? ours.file.notes.count : ours.error.message} notes of ${n}`);
  return bytes;
}

/**
 * Every size, ours against midi-file; `extraCases` adds two more (eight 2k files in turn,
 * 20k notes in one track). Figures are named without the `parse.` prefix's environment
 * part, e.g. `ratio_vs_midi_file.2k`.
 */
export function measureParse(extraCases: boolean, only: string | null = null): Measured {
  const out: Record<string, number> = {};
  const lines: string[] = [];
  for (const [label, n, rounds] of SIZES) {
    if (only !== null && only !== label) continue;
    const bytes = piece(n);
    const [oursMs, mfMs] = race([() => parseMidi(bytes), () => midiFileParse(bytes)], rounds);
    out[`ms.${label}`] = oursMs;
    out[`midi_file_ms.${label}`] = mfMs;
    out[`ratio_vs_midi_file.${label}`] = mfMs / oursMs;
    out[`us_per_note.${label}`] = (oursMs * 1000) / n;
    out[`midi_file_us_per_note.${label}`] = (mfMs * 1000) / n;
    lines.push(`${label.padStart(4)} notes (${(bytes.length / 1024).toFixed(0)} KiB): ours ${oursMs.toFixed(3)} ms (${((oursMs * 1000) / n).toFixed(3)} µs/note) | midi-file ${mfMs.toFixed(3)} ms (${((mfMs * 1000) / n).toFixed(3)} µs/note), ×${(mfMs / oursMs).toFixed(2)}`);
  }
  if (!extraCases || only !== null) return { figures: out, lines };
  // Eight 2k pieces in turn: a small file parsed over and over is partly learned by the
  // branch predictor (ours more than midi-file, whose cost is allocation).
  const files = Array.from({ length: ROTATE_FILES }, (_, i) => writeMidi(generatePiece(2_000, i + 1)));
  const [rotMs, rotMf] = race([rotating(parseMidi, files), rotating(midiFileParse, files)], 8);
  out['ratio_vs_midi_file.2k_8_files'] = rotMf / rotMs;
  out['us_per_note.2k_8_files'] = (rotMs * 1000) / 2_000;
  lines.push(`  2k notes, ${ROTATE_FILES} files in turn: ours ${rotMs.toFixed(3)} ms (${((rotMs * 1000) / 2_000).toFixed(3)} µs/note) | midi-file ${rotMf.toFixed(3)} ms, ×${(rotMf / rotMs).toFixed(2)}`);
  // The same notes in one track (how e-pianos and recordings store a performance): no merge.
  const oneTrack = generatePiece(20_000, 1);
  const single = writeMidi({ ...oneTrack, notes: oneTrack.notes.map((x) => ({ ...x, track: 1 })) });
  const [oneMs, oneMf] = race([() => parseMidi(single), () => midiFileParse(single)], 5);
  out['ratio_vs_midi_file.20k_one_track'] = oneMf / oneMs;
  out['us_per_note.20k_one_track'] = (oneMs * 1000) / 20_000;
  lines.push(` 20k notes in one track: ours ${oneMs.toFixed(3)} ms | midi-file ${oneMf.toFixed(3)} ms, ×${(oneMf / oneMs).toFixed(2)}`);
  return { figures: out, lines };
}

/**
 * `peer` alone at every size it can take (figures `<name>_ms.*`): its ratio to ours is made
 * with ours from the midi-file race (bench/parse.ts), since its garbage would be collected on
 * our time in a shared race.
 */
export function measurePeer(peer: Peer, only: string | null = null): Measured {
  const out: Record<string, number> = {};
  const lines: string[] = [];
  for (const [label, n] of SIZES) {
    if (only !== null && only !== label) continue;
    if (n > peer.maxNotes) {
      lines.push(`${label.padStart(4)} notes: ${peer.name} skipped over ${peer.maxNotes} notes`);
      continue;
    }
    const bytes = piece(n);
    if (peer.count(bytes) !== n) throw new Error(`bench parse: ${peer.name} read ${peer.count(bytes)} notes of ${n}`);
    out[`${peer.name}_ms.${label}`] = race([() => peer.parse(bytes)], 2)[0];
  }
  return { figures: out, lines };
}

/**
 * What touching fresh memory costs here: µs per 4 KiB page written for the first time
 * (a 32 MiB buffer, one byte per page). A normal desktop pays 0.1–0.5 µs.
 */
export function firstTouchUsPerPage(): number {
  const rounds: number[] = [];
  for (let r = 0; r < 3; r++) {
    const b = new Uint8Array(32 << 20);
    const t0 = performance.now();
    for (let i = 0; i < b.length; i += 4096) b[i] = 1;
    rounds.push(((performance.now() - t0) * 1000) / (b.length / 4096));
  }
  return median(rounds);
}
