/**
 * Scratch storage the track reader fills while it decodes: one slot per note in note-on
 * order, one per other event. It is kept between parses (scratch.ts for files up to
 * FAST_BYTES) and grown by doubling, so reading is linear and allocates O(log n) times at
 * most, never once per event (issue 4 item 3). The NoteTable a parse returns is a fresh
 * buffer copied out of it (table.ts).
 */
import { SCRATCH_NODES, SCRATCH_TIMES } from './scratch.ts';

/**
 * Per note, packed in one Int32 so a note-on costs few stores: pitch in bits 0–6, velocity
 * in 7–13, channel in 14–17, release velocity (set at the note-off) in 18–24.
 */
export const INFO_VELOCITY_SHIFT = 7;
export const INFO_CHANNEL_SHIFT = 14;
export const INFO_RELEASE_SHIFT = 18;

/**
 * Notes as two interleaved columns, so one note's fields share a cache line and the
 * decoder's hot loop holds two array bases instead of four:
 * `times[2i]` start and `times[2i+1]` end (seconds, converted while decoding);
 * `nodes[2i]` the packed info and `nodes[2i+1]` the FIFO link to the next open note of the
 * same (channel, pitch) that is still queued, -1 when none (written at the note-on).
 */
export class NoteStore {
  times: Float64Array;
  nodes: Int32Array;
  count = 0;
  /**
   * The arrays are the module scratch (scratch.ts), so the hot loops may use their
   * constant aliases instead of these fields.
   */
  fast: boolean;

  constructor(times: Float64Array, nodes: Int32Array, fast: boolean) {
    this.times = times;
    this.nodes = nodes;
    this.fast = fast;
  }

  get capacity(): number {
    return this.nodes.length >> 1;
  }

  /**
   * At least doubles the capacity (to `min` notes if that is more), keeping the notes
   * stored so far. A store on the scratch arrays moves to arrays of its own.
   */
  grow(min = 0): void {
    const c = Math.max(2 * this.capacity, min);
    const t = new Float64Array(2 * c);
    t.set(this.times.subarray(0, 2 * this.count));
    this.times = t;
    const n = new Int32Array(2 * c);
    n.set(this.nodes.subarray(0, 2 * this.count));
    this.nodes = n;
    this.fast = false;
  }
}

/** The store on the scratch arrays, for every file of at most FAST_BYTES. */
const FAST_STORE = new NoteStore(SCRATCH_TIMES, SCRATCH_NODES, true);

/**
 * A store of its own for a larger file is kept between parses while it holds at most
 * RETAIN_NOTES notes (24 bytes each: 12 MiB), so parsing a second large file does not fault
 * in fresh memory again; a larger one is dropped after its parse, so its memory is freed.
 * No slot needs clearing: each is written before it is read.
 */
const RETAIN_NOTES = 1 << 19;
let kept: NoteStore | null = null;

/**
 * The store a parse decodes into: the scratch one when the file fits the scratch (`fits`,
 * see scratch.ts), else one of its own sized by `capacityGuess`.
 */
export function acquireStore(fits: boolean, capacityGuess: number): NoteStore {
  if (fits) {
    FAST_STORE.count = 0;
    return FAST_STORE;
  }
  let s = kept;
  kept = null;
  if (s === null) s = new NoteStore(new Float64Array(0), new Int32Array(0), false);
  s.count = 0;
  // Grown before reading (nothing to copy yet) rather than doubled mid-file.
  if (s.capacity < capacityGuess) s.grow(Math.max(64, capacityGuess));
  return s;
}

export function releaseStore(store: NoteStore): void {
  if (store === FAST_STORE) {
    // A file with more notes than the scratch holds moved the store to arrays of its own.
    if (!store.fast && store.capacity <= RETAIN_NOTES) kept = new NoteStore(store.times, store.nodes, false);
    store.times = SCRATCH_TIMES;
    store.nodes = SCRATCH_NODES;
    store.fast = true;
  } else if (store.capacity <= RETAIN_NOTES) {
    kept = store;
  }
}

/** Kinds of the other events, in the top bits of EventStore.data. */
// Module-local copy for push(): an exported binding is read through a cell on every use.
const SHIFT = 28;
export const EV_SHIFT = SHIFT;
export const EV_TEMPO = 1; // payload: microseconds per quarter note (24 bits)
export const EV_PEDAL = 2; // payload: channel << 1 | down
export const EV_PROGRAM = 3; // payload: channel << 7 | program
export const EV_TIME_SIGNATURE = 4; // payload: numerator << 3 | log2(denominator)
export const EV_KEY_SIGNATURE = 5; // payload: (sharps + 7) << 1 | minor
export const EV_PAYLOAD = (1 << EV_SHIFT) - 1;

/** Events other than notes, in track order and, within a track, in tick order. */
export class EventStore {
  tick = new Float64Array(64);
  sec = new Float64Array(64);
  track = new Int32Array(64);
  data = new Int32Array(64);
  count = 0;

  grow(): void {
    const c = this.tick.length * 2;
    const t = new Float64Array(c); t.set(this.tick); this.tick = t;
    const s = new Float64Array(c); s.set(this.sec); this.sec = s;
    const r = new Int32Array(c); r.set(this.track); this.track = r;
    const d = new Int32Array(c); d.set(this.data); this.data = d;
  }

  push(tick: number, sec: number, track: number, kind: number, payload: number): void {
    const k = this.count;
    if (k === this.tick.length) this.grow();
    this.tick[k] = tick;
    this.sec[k] = sec;
    this.track[k] = track;
    this.data[k] = (kind << SHIFT) | payload;
    this.count = k + 1;
  }
}

/** Like the note store, one EventStore of up to RETAIN_EVENTS events (1.5 MiB) is kept between parses. */
const RETAIN_EVENTS = 1 << 16;
let keptEvents: EventStore | null = null;

export function acquireEvents(): EventStore {
  const e = keptEvents ?? new EventStore();
  keptEvents = null;
  e.count = 0;
  return e;
}

export function releaseEvents(events: EventStore): void {
  if (events.tick.length <= RETAIN_EVENTS) keptEvents = events;
}
