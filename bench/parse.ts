/**
 * `npm run bench` (issue 4 item 3): MIDI file parse time, ours against midi-file (and
 * @tonejs/midi), measured in the same process on the same bytes: seeded two-hand pieces of
 * 2k, 20k and 200k notes written by our writer (tests/fixtures/midi/generate.ts).
 *
 * What each side does:
 * - midi-file: bytes → one object per event (delta ticks; no note pairing, no seconds).
 * - ours: bytes → notes paired on/off, in seconds, sorted, in a fresh NoteTable the caller
 *   owns (22 bytes per note) + tempo map + sustain pedal + programs + warnings.
 * - @tonejs/midi: bytes → paired notes in seconds (quadratic pairing: up to 20k only).
 * So midi-file does less work than we do; every ratio is theirs / ours.
 *
 * Method (fair and stable on a shared 2-core machine):
 * - both parsers are warmed up (≥ 300 ms each) before anything is timed;
 * - a batch repeats one parser on one file until it lasts ≥ 50 ms; its figure is the mean
 *   time per parse, garbage collection included (midi-file's garbage is most of its cost
 *   at 20k notes and more; ours is one table per parse);
 * - batches alternate between the parsers in ABBA order (A B, then B A), so both see the
 *   same load and neither always runs just after the other's garbage;
 * - a figure is the median of its batches; a ratio is the ratio of the two medians.
 *
 * The allocator. Each of our parses returns a fresh 22-byte-per-note buffer, allocated with
 * malloc; midi-file's objects live in V8's heap, which keeps its pages. glibc gives freed
 * memory back to the system as soon as more than 128 KiB lies free at the top of its heap
 * (and maps anything over 128 KiB afresh), and on this VM a page the system gets back costs
 * 10–35 µs to fault in again (free-page reporting to the host): at 2k notes that was more
 * than the whole parse, and it came and went from batch to batch. Browsers' allocators
 * (and jemalloc, tcmalloc) keep freed memory for reuse. So the figures are measured in a
 * child process with glibc told to do the same (RESIDENT_MALLOC below: keep up to 256 MiB
 * free, map only blocks over 32 MiB); the same measurement with glibc's defaults is reported
 * too, as `parse.default_malloc.*`. The setting changes where memory comes from, not what
 * either parser does; it is ignored where the C library is not glibc.
 *
 * A small file parsed over and over is partly learned by the branch predictor (ours more
 * than midi-file, whose cost is allocation): `…2k_8_files` rotates 8 seeded 2k pieces.
 */
import { spawnSync } from 'node:child_process';
import { createRequire } from 'node:module';
import { dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { parseMidi as midiFileParse } from 'midi-file';
import { parseMidi } from '../src/midi/smf/parse.ts';
import { writeMidi } from '../src/midi/smf/write.ts';
import { generatePiece } from '../tests/fixtures/midi/generate.ts';

// @tonejs/midi ships CommonJS for Node; its named export is not visible to an ES import there.
const { Midi } = createRequire(import.meta.url)('@tonejs/midi') as typeof import('@tonejs/midi');

const SIZES: readonly [string, number, number][] = [
  // label, notes, rounds (each round: two batches of each parser, ABBA)
  ['2k', 2_000, 8],
  ['20k', 20_000, 8],
  ['200k', 200_000, 4],
];
/** @tonejs/midi pairs notes in quadratic time (≈ 40 s for 200k notes): measured only up to this. */
const TONEJS_MAX_NOTES = 20_000;
const BATCH_MS = 50;
const WARM_MS = 300;
const ROTATE_FILES = 8;

/** glibc keeps freed memory (see the header); other C libraries ignore the variable. */
const RESIDENT_MALLOC = 'glibc.malloc.trim_threshold=268435456:glibc.malloc.top_pad=16777216:glibc.malloc.mmap_threshold=33554432';
const CHILD_FLAG = '--measure';

function median(xs: readonly number[]): number {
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
function race(parsers: readonly (() => unknown)[], rounds: number): number[] {
  const calls = parsers.map(calibrate);
  const times: number[][] = parsers.map(() => []);
  for (let r = 0; r < rounds; r++) {
    for (let i = 0; i < parsers.length; i++) times[i].push(batch(parsers[i], calls[i]));
    for (let i = parsers.length - 1; i >= 0; i--) times[i].push(batch(parsers[i], calls[i]));
  }
  if (process.env.DBG) console.error(times.map((t) => t.map((x) => (x * 1000).toFixed(0)).join(" ")).join(" | "));
  return times.map(median);
}

/** A parser over several files in turn: one call parses the next file. */
function rotating(parse: (b: Uint8Array) => unknown, files: readonly Uint8Array[]): () => unknown {
  let k = 0;
  return () => parse(files[k++ % files.length]);
}

/** The whole measurement, in this process; `tone`: also time @tonejs/midi and the extra cases. */
function measure(tone: boolean): Record<string, number> {
  const out: Record<string, number> = {};
  for (const [label, n, rounds] of SIZES) {
    if (process.env.PARSE_ONLY && process.env.PARSE_ONLY !== label) continue;
    const bytes = writeMidi(generatePiece(n, 1));
    const ours = parseMidi(bytes);
    if (!ours.ok || ours.file.notes.count !== n) throw new Error(`bench parse: our parser read ${ours.ok ? ours.file.notes.count : ours.error.message} notes of ${n}`);
    const withTone = tone && n <= TONEJS_MAX_NOTES;
    if (withTone) {
      const toneCount = new Midi(bytes).tracks.reduce((a, t) => a + t.notes.length, 0);
      if (toneCount !== n) throw new Error(`bench parse: @tonejs/midi read ${toneCount} notes of ${n}`);
    }
    const [oursMs, mfMs] = race([() => parseMidi(bytes), () => midiFileParse(bytes)], rounds);
    out[`parse.ms.${label}`] = oursMs;
    out[`parse.midi_file_ms.${label}`] = mfMs;
    out[`parse.ratio_vs_midi_file.${label}`] = mfMs / oursMs;
    out[`parse.us_per_note.${label}`] = (oursMs * 1000) / n;
    out[`parse.midi_file_us_per_note.${label}`] = (mfMs * 1000) / n;
    let line = `${label.padStart(4)} notes (${(bytes.length / 1024).toFixed(0)} KiB): ours ${oursMs.toFixed(3)} ms (${((oursMs * 1000) / n).toFixed(3)} µs/note)`;
    line += ` | midi-file ${mfMs.toFixed(3)} ms (${((mfMs * 1000) / n).toFixed(3)} µs/note), ×${(mfMs / oursMs).toFixed(2)}`;
    if (withTone) {
      // Alone, after the race: its garbage (a lot) is not collected on the others' time.
      const toneMs = race([() => new Midi(bytes)], 2)[0];
      out[`parse.tonejs_ms.${label}`] = toneMs;
      out[`parse.ratio_vs_tonejs.${label}`] = toneMs / oursMs;
      line += ` | @tonejs/midi ${toneMs.toFixed(3)} ms, ×${(toneMs / oursMs).toFixed(2)}`;
    } else if (tone) {
      line += ` | @tonejs/midi skipped: its note pairing is quadratic (tens of seconds at ${label})`;
    }
    console.error(line);
  }
  if (!tone) return out;
  // Eight 2k pieces in turn: what a small file costs when the branch predictor cannot learn it.
  const files = Array.from({ length: ROTATE_FILES }, (_, i) => writeMidi(generatePiece(2_000, i + 1)));
  const [rotMs, rotMf] = race([rotating(parseMidi, files), rotating(midiFileParse, files)], 8);
  out['parse.ratio_vs_midi_file.2k_8_files'] = rotMf / rotMs;
  out['parse.us_per_note.2k_8_files'] = (rotMs * 1000) / 2_000;
  console.error(`  2k notes, ${ROTATE_FILES} files in turn: ours ${rotMs.toFixed(3)} ms (${((rotMs * 1000) / 2_000).toFixed(3)} µs/note) | midi-file ${rotMf.toFixed(3)} ms, ×${(rotMf / rotMs).toFixed(2)}`);
  // The same notes in one track (how e-pianos and recordings store a performance): no merge.
  const oneTrack = generatePiece(20_000, 1);
  const single = writeMidi({ ...oneTrack, notes: oneTrack.notes.map((x) => ({ ...x, track: 1 })) });
  const [oneMs, oneMf] = race([() => parseMidi(single), () => midiFileParse(single)], 5);
  out['parse.ratio_vs_midi_file.20k_one_track'] = oneMf / oneMs;
  out['parse.us_per_note.20k_one_track'] = (oneMs * 1000) / 20_000;
  console.error(` 20k notes in one track: ours ${oneMs.toFixed(3)} ms | midi-file ${oneMf.toFixed(3)} ms, ×${(oneMf / oneMs).toFixed(2)}`);
  return out;
}

/** Runs measure() in a fresh process (`malloc`: GLIBC_TUNABLES, or null for the defaults). */
function inChild(malloc: string | null, tone: boolean): Record<string, number> {
  const here = fileURLToPath(import.meta.url);
  const env = { ...process.env };
  if (malloc === null) delete env.GLIBC_TUNABLES;
  else env.GLIBC_TUNABLES = malloc;
  const r = spawnSync(process.execPath, ['--import', 'tsx', here, CHILD_FLAG, tone ? 'tone' : 'plain'], {
    cwd: resolve(dirname(here), '..'),
    env,
    encoding: 'utf8',
    stdio: ['ignore', 'pipe', 'inherit'],
    maxBuffer: 1 << 20,
  });
  const last = (r.stdout ?? '').trim().split('\n').pop() ?? '';
  if (r.status !== 0 || !last.startsWith('{')) throw new Error(`bench parse: the measuring process failed (${r.status}): ${r.error?.message ?? last}`);
  return JSON.parse(last) as Record<string, number>;
}

export async function run(): Promise<Record<string, number>> {
  console.log('MIDI parse: ms per file, median of ≥ 50 ms batches, batches alternating (ABBA).');
  console.log('midi-file: bytes → events. ours: bytes → paired notes in seconds (own table) + tempo map + pedals + warnings.');
  console.log('glibc keeping freed memory (see bench/parse.ts):');
  const out = inChild(RESIDENT_MALLOC, true);
  console.log("glibc's defaults (freed memory goes back to the system, refaulted at 10–35 µs a page here):");
  const plain = inChild(null, false);
  for (const [k, v] of Object.entries(plain)) {
    if (k.startsWith('parse.ratio_vs_midi_file.') || k.startsWith('parse.us_per_note.')) out[k.replace('parse.', 'parse.default_malloc.')] = v;
  }
  return out;
}

if (process.argv[2] === CHILD_FLAG) {
  console.log(JSON.stringify(measure(process.argv[3] === 'tone')));
} else if (import.meta.url === `file://${process.argv[1]}`) {
  console.log(await run());
}
