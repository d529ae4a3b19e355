/**
 * The wire protocol between the page and the simulation worker (STYLE.md: messages are
 * types). One union each way, a string `type` on every message; unknown messages are
 * ignored; errors cross as data.
 */
import { DEFAULT_RELEASE_VELOCITY, noteOff, noteOn, type PerformanceEvent } from '../midi/events.ts';
import type { BuildName } from '../physics/layout.ts';
import type { DanceSettings } from '../sim/settings.ts';

export interface TempoPoint {
  readonly time: number;
  readonly bpm: number;
}

export type ToWorker =
  | {
      readonly type: 'init';
      /** The page's `performance.timeOrigin`, so the worker can read the page's clock. */
      readonly pageTimeOrigin: number;
      readonly settings: DanceSettings;
      readonly seed: number;
    }
  | { readonly type: 'events'; readonly events: readonly PerformanceEvent[] }
  | { readonly type: 'settings'; readonly settings: Partial<DanceSettings> }
  | { readonly type: 'build'; readonly build: BuildName }
  /** A user's nudge: an impulse (N·s) at a world point on a body. */
  | { readonly type: 'nudge'; readonly body: number; readonly point: readonly [number, number, number]; readonly impulse: readonly [number, number, number] }
  /** File playback: the tempo map gives the beat for §4.5 (null = estimate it live). */
  | { readonly type: 'beatGrid'; readonly tempos: readonly TempoPoint[] | null; readonly offset: number }
  /** Drop queued events later than `time` (a seek or a new piece) and release every string. */
  | { readonly type: 'flush'; readonly time: number }
  /** A piece starts at page time `time` (play, seek): the dance's steps count from there. */
  | { readonly type: 'anchor'; readonly time: number }
  /** A pose buffer the page has finished drawing, given back for reuse. */
  | { readonly type: 'returnPose'; readonly buffer: ArrayBuffer }
  /** Diagnostics: make the worker fail so the recovery path can be seen and tested. */
  | { readonly type: 'injectFault'; readonly kind: 'exception' | 'nonFinite' };

export interface WorkerStats {
  /** Solver steps in the last second. */
  readonly stepsPerSecond: number;
  /** Mean microseconds of simulation work per 1/60 s of simulated time. */
  readonly usPerFrame: number;
  /** Events waiting for their time. */
  readonly queued: number;
  /** Events dropped since start because the queue was full. */
  readonly dropped: number;
}

export type FromWorker =
  | { readonly type: 'ready'; readonly build: BuildName; readonly bodyCount: number }
  | { readonly type: 'pose'; readonly buffer: ArrayBuffer }
  | { readonly type: 'fault'; readonly kind: 'exception' | 'nonFinite'; readonly message: string }
  | { readonly type: 'stats'; readonly stats: WorkerStats };

export const MESSAGE_TYPES_TO_WORKER: readonly ToWorker['type'][] = [
  'init', 'events', 'settings', 'build', 'nudge', 'beatGrid', 'flush', 'anchor', 'returnPose', 'injectFault',
];

/** Whether `v` names a message type the worker knows (its payload is checked by readToWorker). */
export function isToWorker(v: unknown): v is ToWorker {
  return (
    typeof v === 'object' &&
    v !== null &&
    typeof (v as { type?: unknown }).type === 'string' &&
    (MESSAGE_TYPES_TO_WORKER as readonly string[]).includes((v as { type: string }).type)
  );
}

const finite = (x: unknown): x is number => typeof x === 'number' && Number.isFinite(x);
const vec3 = (x: unknown): x is readonly [number, number, number] => Array.isArray(x) && x.length === 3 && x.every(finite);
const SOURCES: readonly string[] = ['midi', 'keys', 'screen', 'file'];

/**
 * One event as the worker may apply it, or null. A time that is not finite would stop the
 * queue for good (NaN compares false with every step): such events are dropped. A velocity of
 * Infinity would poison the chord weights: velocities are held to 0–1 / 0–127.
 */
export function readEvent(x: unknown): PerformanceEvent | null {
  if (typeof x !== 'object' || x === null) return null;
  const e = x as Record<string, unknown>;
  const time = e.time;
  const source = e.source;
  if (!finite(time) || typeof source !== 'string' || !SOURCES.includes(source)) return null;
  const src = source as PerformanceEvent['source'];
  const channel = Number.isInteger(e.channel) && (e.channel as number) >= 0 && (e.channel as number) < 16 ? (e.channel as number) : 0;
  switch (e.kind) {
    case 'noteOn':
    case 'noteOff': {
      const note = e.note;
      if (!Number.isInteger(note) || (note as number) < 0 || (note as number) > 127) return null;
      // The raw velocity, else the 0–1 one, else the MIDI default; built by the constructors
      // every input uses, which hold it to 1–127 (a note-on) or 0–127 (Infinity: the loudest).
      const raw = e.rawVelocity;
      const v = e.velocity;
      const given = typeof raw === 'number' && !Number.isNaN(raw) ? raw : typeof v === 'number' && !Number.isNaN(v) ? v * 127 : DEFAULT_RELEASE_VELOCITY;
      const rounded = Number.isFinite(given) ? Math.round(given) : given;
      if (e.kind === 'noteOn') return noteOn(time, note as number, rounded, src, channel, e.hand === 'L' || e.hand === 'R' ? e.hand : undefined);
      return noteOff(time, note as number, src, channel, e.hasReleaseVelocity === true ? rounded : undefined);
    }
    case 'pedal':
      return typeof e.down === 'boolean' ? { kind: 'pedal', time, down: e.down, channel, source: src } : null;
    case 'allNotesOff':
      return { kind: 'allNotesOff', time, source: src };
    default:
      return null;
  }
}

/**
 * A message as the worker may act on it, or null for one to ignore (STYLE.md: unknown
 * messages are ignored): the type known and its payload of the right shape, every number
 * finite. Events are read one by one (readEvent); the bad ones are dropped, the rest kept.
 */
export function readToWorker(v: unknown): ToWorker | null {
  if (!isToWorker(v)) return null;
  const m = v as unknown as Record<string, unknown>;
  switch (v.type) {
    case 'init':
      return finite(m.pageTimeOrigin) && finite(m.seed) ? v : null;
    case 'events': {
      if (!Array.isArray(m.events)) return null;
      const events: PerformanceEvent[] = [];
      for (const x of m.events as unknown[]) {
        const e = readEvent(x);
        if (e !== null) events.push(e);
      }
      return { type: 'events', events };
    }
    case 'settings':
      return typeof m.settings === 'object' && m.settings !== null ? v : null;
    case 'build':
      return typeof m.build === 'string' ? v : null;
    case 'nudge':
      return Number.isInteger(m.body) && vec3(m.point) && vec3(m.impulse) ? v : null;
    case 'beatGrid': {
      if (!finite(m.offset)) return null;
      if (m.tempos === null) return v;
      if (!Array.isArray(m.tempos)) return null;
      const ok = (m.tempos as unknown[]).every((t) => typeof t === 'object' && t !== null && finite((t as TempoPoint).time) && finite((t as TempoPoint).bpm) && (t as TempoPoint).bpm > 0);
      return ok ? v : null;
    }
    case 'flush':
    case 'anchor':
      return finite(m.time) ? v : null;
    case 'returnPose':
      return m.buffer instanceof ArrayBuffer ? v : null;
    case 'injectFault':
      return m.kind === 'exception' || m.kind === 'nonFinite' ? v : null;
    default: {
      const _exhaustive: never = v;
      return _exhaustive;
    }
  }
}
