/**
 * `trace FILE.mid [--build female|male] [--fps 60] [--seed N]` (issue 4 item 10): the
 * mapping and the solver run offline, exactly as in the browser — the same Player and
 * Transport turn the piece into events, the same Simulation (events → §4 mapping → §3
 * solver on the fixed step) turns them into poses — and the result is printed as JSON:
 *   {"fps","build","strings":[…7 names],"notes":[{"pitch","start","end","hand"}],
 *    "chords":[{"start","end","root","quality"}],
 *    "frames":[{"t","strings":[[topX,topY,topZ,attachX,attachY,attachZ],…],"bodies":[[x,y,z,qx,qy,qz,qw],…],"facing"}]}
 * SI units, y up, facing in radians about y (0 = +z), times in piece seconds.
 */
import { basename } from 'node:path';
import { parseMidi } from '../midi/smf/parse.ts';
import {
  PH_FACING,
  POSE_BODIES_OFFSET,
  POSE_BODY_STRIDE,
  POSE_LENGTH,
  POSE_STRINGS_OFFSET,
  POSE_STRING_STRIDE,
  STRING_COUNT,
  STRING_NAMES,
  type BuildName,
} from '../physics/layout.ts';
import { nothingToDance, pieceFromMidi } from '../player/piece.ts';
import { Player } from '../player/player.ts';
import { Simulation } from '../sim/simulation.ts';
import { DANCE_SEED, DEFAULT_SETTINGS } from '../sim/settings.ts';
import { type Command, EXIT_INPUT, EXIT_OK, EXIT_USAGE, type Io } from './command.ts';

export interface TraceOptions {
  readonly build: BuildName;
  readonly fps: number;
  readonly seed: number;
  /** Seconds simulated after the piece ends, so the puppet can come to rest. */
  readonly tail: number;
  /** The file's name, for the message when it holds nothing to dance (as the app names it). */
  readonly name?: string;
}

export interface TraceJson {
  readonly fps: number;
  readonly build: BuildName;
  readonly strings: readonly string[];
  readonly notes: { pitch: number; start: number; end: number; hand: 'L' | 'R' }[];
  readonly chords: { start: number; end: number; root: number; quality: string }[];
  readonly frames: { t: number; strings: number[][]; bodies: number[][]; facing: number }[];
}

const r6 = (v: number): number => Math.round(v * 1e6) / 1e6;

export function trace(bytes: Uint8Array, opts: TraceOptions): { ok: true; json: TraceJson } | { ok: false; message: string } {
  const parsed = parseMidi(bytes);
  if (!parsed.ok) return { ok: false, message: parsed.error.message };
  const piece = pieceFromMidi(parsed.file);
  // Refused as the app refuses it (a drums-only file, one cut before its first note), not
  // traced as a dance of nothing.
  if (piece.notes.count === 0) return { ok: false, message: nothingToDance(opts.name ?? 'The file', piece, parsed.file.warnings) };
  const sim = new Simulation({ settings: { ...DEFAULT_SETTINGS, build: opts.build }, seed: opts.seed, startTime: 0, record: true });
  let clock = 0;
  let tick: (() => void) | null = null;
  let tickS = 0.025;
  const player = new Player(
    {
      onEvent: (ev) => sim.push(ev),
      onRetract: (t) => sim.flush(t),
      onBeatGrid: (g) => sim.setBeatGrid(g?.tempos ?? null, g?.offset ?? 0),
      onAnchor: (t) => sim.anchor(t),
    },
    {
      now: () => clock,
      setInterval: (fn, ms) => {
        tick = fn;
        tickS = ms / 1000;
        return 1;
      },
      clearInterval: () => {
        tick = null;
      },
    },
  );
  player.load(piece);
  player.play();
  // Page time at which piece time 0 is heard (the player starts a little ahead).
  clock = 1;
  const offset = 1 - player.position();
  clock = 0;

  const frames: TraceJson['frames'] = [];
  const pose = new Float64Array(POSE_LENGTH);
  const total = Math.ceil((piece.duration + opts.tail) * opts.fps);
  const nb = sim.spec.bodies.length;
  // The player's timer runs at its own period, as in the browser, whatever frame rate is asked
  // for: the frames are only where the dance is looked at. (Ticked once per frame, a 1 fps trace
  // skipped notes as late, LATE_SKIP_S, and stepped the solver in jumps its catch-up limit cut
  // short.) Each tick runs before the solver could step past its time: the ticks up to half a
  // period past the frame run first (the solver's step, 1/480 s, is far shorter), so what a
  // tick stamps "now" is never late, and the dance is the same at any frame rate.
  let nextTick = offset;
  for (let k = 0; k <= total; k++) {
    const t = k / opts.fps;
    const frameClock = offset + t;
    while (nextTick <= frameClock + tickS / 2) {
      // Up to half a period before the tick (never past the frame), in steps the worker's
      // catch-up limit leaves whole.
      sim.advanceTo(nextTick - tickS / 2);
      clock = nextTick;
      (tick as (() => void) | null)?.();
      nextTick += tickS;
    }
    // The pose at the first step at or after the frame's time (the steps count from the piece's
    // start: at 60 fps every 8th). Without the nanosecond of slack, rounding in the page time of
    // the piece's start put every frame one step late.
    sim.advanceTo(frameClock - 1e-9);
    sim.writePose(pose);
    const strings: number[][] = [];
    for (let s = 0; s < STRING_COUNT; s++) {
      const o = POSE_STRINGS_OFFSET + s * POSE_STRING_STRIDE;
      strings.push([r6(pose[o]), r6(pose[o + 1]), r6(pose[o + 2]), r6(pose[o + 3]), r6(pose[o + 4]), r6(pose[o + 5])]);
    }
    const bodies: number[][] = [];
    for (let b = 0; b < nb; b++) {
      const o = POSE_BODIES_OFFSET + b * POSE_BODY_STRIDE;
      bodies.push([r6(pose[o]), r6(pose[o + 1]), r6(pose[o + 2]), r6(pose[o + 3]), r6(pose[o + 4]), r6(pose[o + 5]), r6(pose[o + 6])]);
    }
    frames.push({ t: r6(t), strings, bodies, facing: r6(pose[PH_FACING]) });
  }
  player.dispose();
  // The mapping's log counts from the anchor (the piece's start): back to page time, then to piece time.
  const origin = sim.origin;
  sim.mapper.closeLog(clock - origin);
  const log = sim.mapper.log;
  return {
    ok: true,
    json: {
      fps: opts.fps,
      build: opts.build,
      strings: [...STRING_NAMES],
      notes: log.notes.map((n) => ({ pitch: n.pitch, start: r6(n.start + origin - offset), end: r6(n.end + origin - offset), hand: n.hand })),
      chords: log.chords.map((c) => ({ start: r6(c.start + origin - offset), end: r6(c.end + origin - offset), root: c.root, quality: c.quality })),
      frames,
    },
  };
}

export function parseTraceArgs(args: readonly string[]): { file: string; opts: TraceOptions } | { error: string } {
  let file: string | undefined;
  let build: BuildName = 'female';
  let fps = 60;
  let seed = DANCE_SEED;
  for (let i = 0; i < args.length; i++) {
    const a = args[i];
    const next = (): string | undefined => args[++i];
    if (a === '--build') {
      const v = next();
      if (v !== 'female' && v !== 'male') return { error: '--build must be female or male' };
      build = v;
    } else if (a === '--fps') {
      const v = Number(next());
      if (!Number.isInteger(v) || v < 1 || v > 480) return { error: '--fps must be a whole number from 1 to 480' };
      fps = v;
    } else if (a === '--seed') {
      const v = Number(next());
      if (!Number.isInteger(v) || v < 0 || v > 0xffffffff) return { error: '--seed must be a whole number from 0 to 4294967295' };
      seed = v;
    } else if (a.startsWith('-')) {
      return { error: `unknown option ${a}` };
    } else if (file === undefined) {
      file = a;
    } else {
      return { error: 'only one FILE.mid' };
    }
  }
  if (file === undefined) return { error: 'FILE.mid is missing' };
  return { file, opts: { build, fps, seed, tail: 1 } };
}

export const traceCommand: Command = {
  summary: 'FILE.mid [--build female|male] [--fps 60] [--seed N]   run the dance offline and print every frame as JSON',
  run(args: readonly string[], io: Io): number {
    const parsed = parseTraceArgs(args);
    if ('error' in parsed) {
      io.err(`usage: ayatsuri trace FILE.mid [--build female|male] [--fps 60] [--seed N]\nerror: ${parsed.error}\n`);
      return EXIT_USAGE;
    }
    let bytes: Uint8Array;
    try {
      bytes = io.readFile(parsed.file);
    } catch (e) {
      io.err(`error: cannot read ${parsed.file}: ${e instanceof Error ? e.message : String(e)}\n`);
      return EXIT_INPUT;
    }
    const r = trace(bytes, { ...parsed.opts, name: basename(parsed.file) });
    if (!r.ok) {
      io.err(`error: ${r.message.replace(/\s*\n\s*/g, ' ')}\n`);
      return EXIT_INPUT;
    }
    io.out(JSON.stringify(r.json) + '\n');
    return EXIT_OK;
  },
};
