/**
 * The store's notes (note-on order, track after track) → the NoteTable a parse returns:
 * a fresh buffer the caller owns, sorted by start, then pitch, then track, then channel.
 *
 * Linear for what files hold. Within a track starts never decrease (they were converted in
 * tick order), so each track is one sorted run but for chords written out of pitch order,
 * which fixChords puts right in place. One or two tracks with notes (piano files) are then
 * written in one pass, copied or merged; more are merged pairwise as a permutation
 * (log₂ tracks passes) and gathered.
 *
 * The one- and two-track loops come twice, like track.ts fastEvents: on the scratch arrays
 * through module constants (the JIT then checks nothing but bounds), and on arrays passed
 * in, for files too large for the scratch.
 */
import { SCRATCH_NODES, SCRATCH_TIMES } from './scratch.ts';
import { INFO_CHANNEL_SHIFT, INFO_RELEASE_SHIFT, INFO_VELOCITY_SHIFT, type NoteStore } from './store.ts';
import type { NoteTable } from './types.ts';

const TIMES = SCRATCH_TIMES;
const NODES = SCRATCH_NODES;
const VELOCITY_SHIFT = INFO_VELOCITY_SHIFT;
const CHANNEL_SHIFT = INFO_CHANNEL_SHIFT;
const RELEASE_SHIFT = INFO_RELEASE_SHIFT;

/** Bytes per note in a NoteTable's buffer: start, end (8 each), track (2), pitch, velocity, release, channel. */
const NOTE_BYTES = 22;

/** A track's notes: store slots [noteBegin, noteEnd). */
export interface NoteRun {
  readonly noteBegin: number;
  readonly noteEnd: number;
}

/** The sorted table of every note in `store`; `runs[t]` are track t's slots. */
export function noteTable(store: NoteStore, runs: readonly NoteRun[]): NoteTable {
  const n = store.count;
  const times = store.times;
  const nodes = store.nodes;

  // The one allocation a parse makes in proportion to its notes: the table it returns.
  const buf = new ArrayBuffer(NOTE_BYTES * n);
  const table: NoteTable = {
    count: n,
    start: new Float64Array(buf, 0, n),
    end: new Float64Array(buf, 8 * n, n),
    track: new Uint16Array(buf, 16 * n, n),
    pitch: new Uint8Array(buf, 18 * n, n),
    velocity: new Uint8Array(buf, 19 * n, n),
    releaseVelocity: new Uint8Array(buf, 20 * n, n),
    channel: new Uint8Array(buf, 21 * n, n),
  };

  let count = 0;
  let ta = -1;
  let tb = -1;
  for (let t = 0; t < runs.length; t++) {
    const r = runs[t];
    if (r.noteEnd === r.noteBegin) continue;
    if (count === 0) ta = t;
    else if (count === 1) tb = t;
    count++;
    if (store.fast) fixChords(r.noteBegin, r.noteEnd);
    else fixChordsOn(times, nodes, r.noteBegin, r.noteEnd);
  }
  if (count === 0) return table;
  if (count === 1) {
    table.track.fill(ta);
    if (store.fast) copyRun(runs[ta].noteBegin, buf, n);
    else copyRunOn(times, nodes, runs[ta].noteBegin, buf, n);
    return table;
  }
  if (count === 2) {
    // Two tracks (a piano's two hands): one merging pass writes the table.
    const a = runs[ta];
    const b = runs[tb];
    if (store.fast) mergeTwo(a.noteBegin, a.noteEnd, ta, b.noteBegin, b.noteEnd, tb, buf, n);
    else mergeTwoOn(times, nodes, a.noteBegin, a.noteEnd, ta, b.noteBegin, b.noteEnd, tb, buf, n);
    return table;
  }
  mergeMany(times, nodes, runs, table);
  return table;
}

/**
 * One run from slot lo: the table in store order. The writers see the table's buffer as
 * three views made here (doubles, track numbers, bytes), not its seven: views the loop
 * allocated itself need no type checks, and fewer of them stay in registers.
 */
function copyRun(lo: number, buf: ArrayBuffer, n: number): void {
  const T = TIMES;
  const N = NODES;
  const F = new Float64Array(buf, 0, 2 * n);
  const B = new Uint8Array(buf, 18 * n, 4 * n);
  for (let o = 0; o < n; o++) {
    const i = (lo + o) << 1;
    const f = N[i];
    F[o] = T[i];
    F[n + o] = T[i + 1];
    B[o] = f & 0x7f;
    B[n + o] = (f >> VELOCITY_SHIFT) & 0x7f;
    B[2 * n + o] = (f >> RELEASE_SHIFT) & 0x7f;
    B[3 * n + o] = (f >> CHANNEL_SHIFT) & 0x0f;
  }
}

/** copyRun on arrays passed in. */
function copyRunOn(T: Float64Array, N: Int32Array, lo: number, buf: ArrayBuffer, n: number): void {
  const F = new Float64Array(buf, 0, 2 * n);
  const B = new Uint8Array(buf, 18 * n, 4 * n);
  for (let o = 0; o < n; o++) {
    const i = (lo + o) << 1;
    const f = N[i];
    F[o] = T[i];
    F[n + o] = T[i + 1];
    B[o] = f & 0x7f;
    B[n + o] = (f >> VELOCITY_SHIFT) & 0x7f;
    B[2 * n + o] = (f >> RELEASE_SHIFT) & 0x7f;
    B[3 * n + o] = (f >> CHANNEL_SHIFT) & 0x0f;
  }
}

/**
 * Merges runs [a0, aEnd) of track ta and [b0, bEnd) of track tb into the table: the smaller
 * (start, pitch) first, ties to ta (the lower track). Each run's head start and packed info
 * stay in registers (the info is then written without being read again: 2 % faster than
 * keeping only the pitch); an exhausted run's start is +∞.
 */
function mergeTwo(a0: number, aEnd: number, ta: number, b0: number, bEnd: number, tb: number, buf: ArrayBuffer, n: number): void {
  const T = TIMES;
  const N = NODES;
  const F = new Float64Array(buf, 0, 2 * n);
  const W = new Uint16Array(buf, 16 * n, n);
  const B = new Uint8Array(buf, 18 * n, 4 * n);
  const trackA = ta | 0;
  const trackB = tb | 0;
  let a = a0 << 1;
  let b = b0 << 1;
  const aLast = aEnd << 1;
  const bLast = bEnd << 1;
  let sa = T[a];
  let fa = N[a];
  let sb = T[b];
  let fb = N[b];
  for (let o = 0; o < n; o++) {
    let f: number;
    if (sa < sb || (sa === sb && (fa & 0x7f) <= (fb & 0x7f))) {
      f = fa;
      F[o] = sa;
      F[n + o] = T[a + 1];
      W[o] = trackA;
      a += 2;
      if (a < aLast) { sa = T[a]; fa = N[a]; } else sa = Infinity;
    } else {
      f = fb;
      F[o] = sb;
      F[n + o] = T[b + 1];
      W[o] = trackB;
      b += 2;
      if (b < bLast) { sb = T[b]; fb = N[b]; } else sb = Infinity;
    }
    B[o] = f & 0x7f;
    B[n + o] = (f >> VELOCITY_SHIFT) & 0x7f;
    B[2 * n + o] = (f >> RELEASE_SHIFT) & 0x7f;
    B[3 * n + o] = (f >> CHANNEL_SHIFT) & 0x0f;
  }
}

/** mergeTwo on arrays passed in. */
function mergeTwoOn(T: Float64Array, N: Int32Array, a0: number, aEnd: number, ta: number, b0: number, bEnd: number, tb: number, buf: ArrayBuffer, n: number): void {
  const F = new Float64Array(buf, 0, 2 * n);
  const W = new Uint16Array(buf, 16 * n, n);
  const B = new Uint8Array(buf, 18 * n, 4 * n);
  const trackA = ta | 0;
  const trackB = tb | 0;
  let a = a0 << 1;
  let b = b0 << 1;
  const aLast = aEnd << 1;
  const bLast = bEnd << 1;
  let sa = T[a];
  let fa = N[a];
  let sb = T[b];
  let fb = N[b];
  for (let o = 0; o < n; o++) {
    let f: number;
    if (sa < sb || (sa === sb && (fa & 0x7f) <= (fb & 0x7f))) {
      f = fa;
      F[o] = sa;
      F[n + o] = T[a + 1];
      W[o] = trackA;
      a += 2;
      if (a < aLast) { sa = T[a]; fa = N[a]; } else sa = Infinity;
    } else {
      f = fb;
      F[o] = sb;
      F[n + o] = T[b + 1];
      W[o] = trackB;
      b += 2;
      if (b < bLast) { sb = T[b]; fb = N[b]; } else sb = Infinity;
    }
    B[o] = f & 0x7f;
    B[n + o] = (f >> VELOCITY_SHIFT) & 0x7f;
    B[2 * n + o] = (f >> RELEASE_SHIFT) & 0x7f;
    B[3 * n + o] = (f >> CHANNEL_SHIFT) & 0x0f;
  }
}

/**
 * Three or more tracks with notes: a permutation (allocated only here; piano files never
 * need it) merged bottom-up, run pairs per pass, then gathered. On equal (start, pitch) the
 * left run, which holds the lower tracks, goes first.
 */
function mergeMany(times: Float64Array, nodes: Int32Array, runs: readonly NoteRun[], table: NoteTable): void {
  const n = table.count;
  let perm = new Uint32Array(n);
  for (let i = 0; i < n; i++) perm[i] = i;
  const trackOf = new Uint16Array(n);
  let bounds: number[] = [];
  for (let t = 0; t < runs.length; t++) {
    if (runs[t].noteEnd === runs[t].noteBegin) continue;
    trackOf.fill(t, runs[t].noteBegin, runs[t].noteEnd);
    bounds.push(runs[t].noteBegin);
  }
  bounds.push(n);
  let tmp = new Uint32Array(n);
  while (bounds.length > 2) {
    const nb: number[] = [];
    for (let b = 0; b + 1 < bounds.length; b += 2) {
      const lo = bounds[b];
      const mid = bounds[b + 1];
      const hi = b + 2 < bounds.length ? bounds[b + 2] : mid;
      nb.push(lo);
      let i = lo;
      let j = mid;
      let o = lo;
      while (i < mid && j < hi) {
        const x = perm[i];
        const c = perm[j];
        const sx = times[2 * x];
        const sc = times[2 * c];
        if (sc < sx || (sc === sx && (nodes[2 * c] & 0x7f) < (nodes[2 * x] & 0x7f))) { tmp[o++] = c; j++; }
        else { tmp[o++] = x; i++; }
      }
      while (i < mid) tmp[o++] = perm[i++];
      while (j < hi) tmp[o++] = perm[j++];
    }
    nb.push(n);
    const sw = perm; perm = tmp; tmp = sw;
    bounds = nb;
  }
  const oStart = table.start;
  const oEnd = table.end;
  const oTrack = table.track;
  const oPitch = table.pitch;
  const oVel = table.velocity;
  const oRel = table.releaseVelocity;
  const oChan = table.channel;
  for (let o = 0; o < n; o++) {
    const i = perm[o];
    const f = nodes[2 * i];
    oStart[o] = times[2 * i];
    oEnd[o] = times[2 * i + 1];
    oTrack[o] = trackOf[i];
    oPitch[o] = f & 0x7f;
    oVel[o] = (f >> VELOCITY_SHIFT) & 0x7f;
    oRel[o] = (f >> RELEASE_SHIFT) & 0x7f;
    oChan[o] = (f >> CHANNEL_SHIFT) & 0x0f;
  }
}

/** Sort key of a note among notes with the same start: pitch, then channel. */
function chordKey(f: number): number {
  return ((f & 0x7f) << 4) | ((f >> CHANNEL_SHIFT) & 0x0f);
}

/**
 * Notes struck on one tick must come out by (pitch, channel), the table's order, and files
 * write chords in any order (top down is common). One pass over a track's notes in note-on
 * order, an insertion sort within each group of equal starts: starts never decrease, so a
 * note is out of place only if its start equals the one before and its key is smaller; it
 * then moves back among at most SMALL_CHORD notes of its group, and a larger group out of
 * order is sorted whole by key (never n²). A note whose start differs from the one before
 * costs one comparison. Only end and info move (the start is the group's); no queue refers
 * to the slots any more. Two copies, on the scratch and on arrays passed in, as above.
 */
function fixChords(lo: number, hi: number): void {
  const T = TIMES;
  const N = NODES;
  let prev = T[2 * lo];
  let group = lo;
  for (let i = lo + 1; i < hi; i++) {
    const s = T[2 * i];
    if (s !== prev) {
      prev = s;
      group = i;
      continue;
    }
    const f = N[2 * i];
    const k = ((f & 0x7f) << 4) | ((f >> CHANNEL_SHIFT) & 0x0f);
    const g = N[2 * i - 2];
    if (k >= (((g & 0x7f) << 4) | ((g >> CHANNEL_SHIFT) & 0x0f))) continue;
    if (i - group >= SMALL_CHORD) {
      // A large chord out of order: sort it whole by key, then go on after it.
      let e = i + 1;
      while (e < hi && T[2 * e] === s) e++;
      sortChord(T, N, group, e);
      i = e - 1;
      continue;
    }
    // Insert note i among the notes before it on this start (at most SMALL_CHORD of them).
    const end = T[2 * i + 1];
    let j = i - 1;
    do {
      N[2 * j + 2] = N[2 * j];
      T[2 * j + 3] = T[2 * j + 1];
      j--;
    } while (j >= group && chordKey(N[2 * j]) > k);
    N[2 * j + 2] = f;
    T[2 * j + 3] = end;
  }
}

/** fixChords on arrays passed in. */
function fixChordsOn(T: Float64Array, N: Int32Array, lo: number, hi: number): void {
  let prev = T[2 * lo];
  let group = lo;
  for (let i = lo + 1; i < hi; i++) {
    const s = T[2 * i];
    if (s !== prev) {
      prev = s;
      group = i;
      continue;
    }
    const f = N[2 * i];
    const k = ((f & 0x7f) << 4) | ((f >> CHANNEL_SHIFT) & 0x0f);
    const g = N[2 * i - 2];
    if (k >= (((g & 0x7f) << 4) | ((g >> CHANNEL_SHIFT) & 0x0f))) continue;
    if (i - group >= SMALL_CHORD) {
      // A large chord out of order: sort it whole by key, then go on after it.
      let e = i + 1;
      while (e < hi && T[2 * e] === s) e++;
      sortChord(T, N, group, e);
      i = e - 1;
      continue;
    }
    // Insert note i among the notes before it on this start (at most SMALL_CHORD of them).
    const end = T[2 * i + 1];
    let j = i - 1;
    do {
      N[2 * j + 2] = N[2 * j];
      T[2 * j + 3] = T[2 * j + 1];
      j--;
    } while (j >= group && chordKey(N[2 * j]) > k);
    N[2 * j + 2] = f;
    T[2 * j + 3] = end;
  }
}

const SMALL_CHORD = 16;
/** Larger than any chord, so (key, index) fits one float64 exactly (keys < 2^11). */
const INDEX_SPAN = 2 ** 32;

/**
 * Orders the notes in slots [lo, hi) (one start) by chordKey, stably, moving their end
 * (times[2i+1]) and info (nodes[2i]); never n²: a large chord is sorted by key.
 */
function sortChord(times: Float64Array, nodes: Int32Array, lo: number, hi: number): void {
  if (hi - lo <= SMALL_CHORD) {
    for (let i = lo + 1; i < hi; i++) {
      const f = nodes[2 * i];
      const e = times[2 * i + 1];
      const k = chordKey(f);
      let j = i - 1;
      while (j >= lo && chordKey(nodes[2 * j]) > k) { nodes[2 * j + 2] = nodes[2 * j]; times[2 * j + 3] = times[2 * j + 1]; j--; }
      nodes[2 * j + 2] = f;
      times[2 * j + 3] = e;
    }
    return;
  }
  const m = hi - lo;
  const keys = new Float64Array(m);
  for (let i = 0; i < m; i++) keys[i] = chordKey(nodes[2 * (lo + i)]) * INDEX_SPAN + i;
  keys.sort();
  const fs = new Int32Array(m);
  const es = new Float64Array(m);
  for (let i = 0; i < m; i++) { fs[i] = nodes[2 * (lo + i)]; es[i] = times[2 * (lo + i) + 1]; }
  for (let i = 0; i < m; i++) {
    const from = keys[i] % INDEX_SPAN;
    nodes[2 * (lo + i)] = fs[from];
    times[2 * (lo + i) + 1] = es[from];
  }
}
