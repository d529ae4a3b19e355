/**
 * The parser's scratch memory: fixed-size typed arrays made once, when the module loads,
 * and reused by every parse (parsing is synchronous, so two parses never share them).
 *
 * Why module constants (issue 4 item 3): the hot loops (track.ts fastEvents, table.ts)
 * alias these in module-level `const`s, so V8 knows each array's type, base and length when
 * it compiles the loop, and an access costs a bounds check against a constant and nothing
 * else. An array passed as an argument or read from a field is type-checked and its base
 * and length reloaded at every access: that made the decoding loop a quarter slower. (The
 * same goes for numbers: a constant imported from another module is read through a cell,
 * with a check, at each use, so the hot modules copy the ones they use into local consts.)
 * Nothing here reaches users: a parse copies what it returns into a fresh NoteTable.
 *
 * Files that do not fit (more than FAST_BYTES of input, or more than FAST_NOTES notes) are
 * read by the same loops on arrays of their own (store.ts NoteStore), about a sixth slower
 * per parse. The memory is reserved, not touched, until a file needs it: the system commits
 * a page when it is first written, so parsing 20k-note files uses about 1 MiB of the 8.
 */

/** Input bytes copied into IN when the file is at most this long (2 MiB, ~270k notes). */
export const FAST_BYTES = 1 << 21;
/** Notes the scratch store holds (24 bytes each: 6 MiB). */
export const FAST_NOTES = 1 << 18;
/** One FIFO queue per (channel, pitch): head at [key], tail (queues of two or more) at [QUEUES + key]. */
export const QUEUES = 16 * 128;

export const SCRATCH_IN = new Uint8Array(FAST_BYTES);
/** Per note i: start at [2i], end at [2i + 1] (seconds). */
export const SCRATCH_TIMES = new Float64Array(2 * FAST_NOTES);
/** Per note i: packed info at [2i], FIFO link at [2i + 1] (store.ts INFO_*). */
export const SCRATCH_NODES = new Int32Array(2 * FAST_NOTES);
/** Queue heads (-1: empty) and tails. Invariant between tracks: every head is -1. */
export const SCRATCH_QUEUE = new Int32Array(2 * QUEUES).fill(-1, 0, QUEUES);
/** Sustain pedal state per channel, for the track being read. */
export const SCRATCH_PEDAL = new Uint8Array(16);

let enabled = true;

/**
 * Whether parses may use the scratch (default true). Turning it off sends every file down
 * the general path, as if it were too large: tests use it to show both paths read every
 * file the same way. Not part of the public API (index.ts does not export it).
 */
export function useScratch(on: boolean): void {
  enabled = on;
}

export function scratchEnabled(): boolean {
  return enabled;
}

/** Restores the queue invariant (every head -1) if a parse was ever interrupted. */
export function resetQueues(): void {
  SCRATCH_QUEUE.fill(-1, 0, QUEUES);
}
