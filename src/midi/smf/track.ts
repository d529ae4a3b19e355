/**
 * Decodes one MTrk chunk in a single pass: delta times, running status, channel events,
 * meta and sysex events. Notes are paired as they arrive, one FIFO queue per
 * (channel, pitch) (docs/smf.md "Pairing"), and every time is converted to seconds on the
 * spot through the tempo map with a forward-only pointer (docs/smf.md "Time").
 *
 * The loops are hand-inlined (no per-byte calls, no per-event objects, no array pushes)
 * because they are nearly the whole cost of parsing (issue 4 item 3: ≥ 3× midi-file).
 */
import { QUEUES as QUEUE_COUNT, SCRATCH_IN, SCRATCH_NODES, SCRATCH_PEDAL, SCRATCH_QUEUE, SCRATCH_TIMES, resetQueues } from './scratch.ts';
import {
  EV_KEY_SIGNATURE,
  EV_PEDAL,
  EV_PROGRAM,
  EV_TEMPO,
  EV_TIME_SIGNATURE,
  type EventStore,
  INFO_CHANNEL_SHIFT,
  INFO_RELEASE_SHIFT,
  INFO_VELOCITY_SHIFT,
  type NoteStore,
} from './store.ts';
import type { TempoSegments } from './tempo.ts';
import { DEFAULT_RELEASE_VELOCITY } from './types.ts';

/** How a track's reading ended. */
export const END_EOT = 0;
/** The chunk's bytes ran out without an End of Track event. */
export const END_NO_EOT = 1;
/** The file ends inside this track (its chunk claimed more bytes than the file has). */
export const END_CUT = 2;
/** A byte that cannot be there: the track was read up to it. */
export const END_DAMAGED = 3;
/** A length field inside the track points past its chunk while the file goes on: reject. */
export const END_LIE = 4;

/** How the reader may use and extend the tempo map. */
export class TimeContext {
  /** Ticks per quarter note; 0 for SMPTE files, whose map is one fixed segment. */
  ppq = 0;
  /** True when the map is complete (SMPTE, or the second pass): tempo events are only recorded. */
  frozen = false;
  /** A tempo change may be appended only at or after this tick: earlier ticks of earlier tracks are already in seconds. */
  safeFrom = 0;
  /** Seconds added to every time (format 2 lays tracks end to end). */
  offset = 0;
  /** Set when a tempo change came too late to append (a track changed the tempo under an earlier one). */
  late = false;
}

/** What one track's reading produced besides notes and events. */
export class TrackOutcome {
  end = END_EOT;
  /** Byte offset of the problem (END_CUT/END_DAMAGED/END_LIE) or just past End of Track (END_EOT). */
  offset = 0;
  /** For END_DAMAGED and END_LIE: what is wrong, as a phrase. */
  problem = '';
  /** Tick and second of the End of Track, or of the last event read whole. */
  endTick = 0;
  endSec = 0;
  name = '';
  hasName = false;
  channelMask = 0;
  /** Notes still sounding when the track ended: closed at its end. */
  unclosed = 0;
  unclosedFirstPitch = 0;
  unclosedFirstChannel = 0;
  /** Note-offs with no sounding note of that pitch: ignored. */
  strayOffs = 0;
  /** Offset of the first data byte that relied on running status after a meta or sysex event; -1 if none. */
  runningAfterMeta = -1;
  /** Tempo events with a value that cannot play (0 µs per quarter, or too short): ignored. */
  badTempos = 0;
}

// The scratch (scratch.ts) under module-local names: the JIT folds a module's own consts
// into the code that reads them, while an imported binding is read through a cell each time.
// FIFO queues per (channel, pitch): QUEUE[key] is a queue's head and QUEUE[QUEUES + key] its
// tail, one array so a loop holds one base. A queue is empty when its head is -1. A note-on
// writes its link as -1 (no note behind it yet), so a note-off pops its queue by reading the
// link alone (measured 5 % faster at 2k notes than comparing the head with the tail), and
// the last note of a queue is the one whose link is -1. The tail is written and read only
// for a queue of two or more (a re-struck key still sounding): a queue of one is its own
// tail, so the common note-on stores nothing there (another 2.5–3.5 %). Invariant between
// tracks: every head is -1 (notes left open are closed at the track's end); resetQueues()
// restores it if a parse is ever interrupted.
const QUEUES = QUEUE_COUNT;
const IN = SCRATCH_IN;
const TIMES = SCRATCH_TIMES;
const NODES = SCRATCH_NODES;
const QUEUE = SCRATCH_QUEUE;
const PEDAL = SCRATCH_PEDAL;
const VELOCITY_SHIFT = INFO_VELOCITY_SHIFT;
const CHANNEL_SHIFT = INFO_CHANNEL_SHIFT;
const RELEASE_SHIFT = INFO_RELEASE_SHIFT;
const PROGRAM = EV_PROGRAM;
const PEDAL_EVENT = EV_PEDAL;

export { resetQueues };

const latin1 = (bytes: Uint8Array, from: number, to: number): string => {
  let s = '';
  for (let i = from; i < to; i++) s += String.fromCharCode(bytes[i]);
  return s;
};

/** Text meta events have no declared encoding: UTF-8 when the bytes are valid UTF-8, else Latin-1. */
export function decodeText(bytes: Uint8Array, from: number, to: number): string {
  let ascii = true;
  for (let i = from; i < to; i++) if (bytes[i] >= 0x80) { ascii = false; break; }
  if (ascii) return latin1(bytes, from, to);
  try {
    return new TextDecoder('utf-8', { fatal: true }).decode(bytes.subarray(from, to));
  } catch {
    return latin1(bytes, from, to);
  }
}

/**
 * What the fast loop and readTrack hand each other (one instance: parsing is synchronous).
 * Fields are read into locals on entry and written back on exit, never touched per event.
 */
class FastState {
  p = 0;
  status = 0;
  tick = 0;
  n = 0;
  channelMask = 0;
}
const FAST = new FastState();

/**
 * The hot loop (issue 4 item 3): channel events, the bulk of every file, read while
 * p < lim. It stops, before consuming it, at the first event it does not take: a meta or
 * sysex event, a delta of 3 or more bytes, a delta that reaches the next tempo segment, a
 * note-off with no sounding note, an All Notes Off or mode message, a byte out of place.
 * readTrack's general code reads that event from its first byte and calls back.
 *
 * Every operation here is paid per event, so the loop does only what an event needs:
 * framing, seconds, and the FIFO queue of its key. Counting open notes and checking chord
 * order are left to the end of the track and to the sort (table.ts fixChords), which see
 * each note once instead of each event. The caller picks `lim` so no read passes the chunk
 * (lim ≤ end − 4: an event here is at most 5 bytes) and no note-on passes the store's
 * capacity. Seconds are base + (tick − tick0) · rate, the tempo segment in force, which
 * cannot change inside the loop; readTrack computes them the same way, so a tick has one
 * time whichever loop converts it.
 *
 * Two copies of one loop: fastEvents reads the scratch arrays through module constants
 * (scratch.ts: the JIT then checks nothing but bounds), fastEventsOn reads arrays passed in,
 * for files too large for the scratch. Keep them identical but for the first lines; the test
 * "reads every file the same way on both paths" compares them.
 */
function fastEvents(
  lim: number,
  endTick: number,
  tick0: number,
  base: number,
  rate: number,
  f: FastState,
  events: EventStore,
  trackIndex: number,
): void {
  const BYTES = IN;
  const T = TIMES;
  const N = NODES;
  const Q = QUEUE;
  let p = f.p;
  let status = f.status;
  let tick = f.tick;
  let n = f.n;
  let channelMask = f.channelMask;
  // Seconds as untagged doubles for the whole loop (arguments arrive boxed).
  const tEnd = endTick + 0;
  const t0 = tick0 + 0;
  const s0 = base + 0;
  const spt = rate + 0;
  while (p < lim) {
    // Delta time of 1 or 2 bytes (up to 16 383 ticks).
    let q = p + 1;
    const b = BYTES[p];
    let t = tick + b;
    if (b >= 0x80) {
      const b1 = BYTES[q++];
      if (b1 >= 0x80) break;
      t = tick + (((b & 0x7f) << 7) | b1);
    }
    let st = BYTES[q];
    if (st >= 0x80) q++;
    else st = status; // running status (0 at a track's start: refused below)
    const d1 = BYTES[q];
    const d2 = BYTES[q + 1];
    if ((((st & 0xe0) ^ 0x80) | ((d1 | d2) & 0x80)) === 0) {
      // 0x8n or 0x9n with two data bytes.
      if (t >= tEnd) break;
      const sec = s0 + (t - t0) * spt;
      const ch = st & 0x0f;
      const key = (ch << 7) | d1;
      if (((st >> 4) & ((d2 + 127) >> 7) & 1) !== 0) {
        // Note-on (0x9n, velocity ≥ 1).
        T[n << 1] = sec;
        N[n << 1] = d1 | (d2 << VELOCITY_SHIFT) | (ch << CHANNEL_SHIFT);
        N[(n << 1) + 1] = -1;
        const h = Q[key];
        if (h < 0) Q[key] = n;
        else {
          // A queue of one has its head for tail; a longer one keeps its tail in Q.
          const tail = N[(h << 1) + 1] < 0 ? h : Q[QUEUES + key];
          N[(tail << 1) + 1] = n;
          Q[QUEUES + key] = n;
        }
        channelMask |= 1 << ch;
        n++;
      } else {
        // 0x8n, or 0x9n with velocity 0: a note-off (the latter without release velocity: 64).
        const h = Q[key];
        if (h < 0) break;
        Q[key] = N[(h << 1) + 1];
        T[(h << 1) + 1] = sec;
        N[h << 1] |= (d2 | ((st & 0x10) << 2)) << RELEASE_SHIFT;
      }
      p = q + 2;
    } else if ((st & 0xe0) === 0xc0) {
      // Program change, channel pressure: one data byte.
      if (d1 >= 0x80) break;
      if (st < 0xd0) {
        if (t >= tEnd) break;
        events.push(t, s0 + (t - t0) * spt, trackIndex, PROGRAM, ((st & 0x0f) << 7) | d1);
      }
      p = q + 1;
    } else if (st >= 0xa0 && st < 0xf0) {
      // Key pressure, control change, pitch bend: two data bytes.
      if ((d1 | d2) >= 0x80) break;
      if ((st & 0xf0) === 0xb0) {
        if (d1 === 64) {
          const ch = st & 0x0f;
          const down = d2 >> 6;
          if (PEDAL[ch] !== down) {
            if (t >= tEnd) break;
            PEDAL[ch] = down;
            events.push(t, s0 + (t - t0) * spt, trackIndex, PEDAL_EVENT, (ch << 1) | down);
          }
        } else if (d1 === 120 || d1 >= 123) break;
      }
      p = q + 2;
    } else {
      break;
    }
    status = st;
    tick = t;
  }
  f.p = p;
  f.status = status;
  f.tick = tick;
  f.n = n;
  f.channelMask = channelMask;
}

/** fastEvents on arrays passed in (see there): files larger than the scratch. */
function fastEventsOn(
  BYTES: Uint8Array,
  T: Float64Array,
  N: Int32Array,
  lim: number,
  endTick: number,
  tick0: number,
  base: number,
  rate: number,
  f: FastState,
  events: EventStore,
  trackIndex: number,
): void {
  const Q = QUEUE;
  let p = f.p;
  let status = f.status;
  let tick = f.tick;
  let n = f.n;
  let channelMask = f.channelMask;
  // Seconds as untagged doubles for the whole loop (arguments arrive boxed).
  const tEnd = endTick + 0;
  const t0 = tick0 + 0;
  const s0 = base + 0;
  const spt = rate + 0;
  while (p < lim) {
    // Delta time of 1 or 2 bytes (up to 16 383 ticks).
    let q = p + 1;
    const b = BYTES[p];
    let t = tick + b;
    if (b >= 0x80) {
      const b1 = BYTES[q++];
      if (b1 >= 0x80) break;
      t = tick + (((b & 0x7f) << 7) | b1);
    }
    let st = BYTES[q];
    if (st >= 0x80) q++;
    else st = status; // running status (0 at a track's start: refused below)
    const d1 = BYTES[q];
    const d2 = BYTES[q + 1];
    if ((((st & 0xe0) ^ 0x80) | ((d1 | d2) & 0x80)) === 0) {
      // 0x8n or 0x9n with two data bytes.
      if (t >= tEnd) break;
      const sec = s0 + (t - t0) * spt;
      const ch = st & 0x0f;
      const key = (ch << 7) | d1;
      if (((st >> 4) & ((d2 + 127) >> 7) & 1) !== 0) {
        // Note-on (0x9n, velocity ≥ 1).
        T[n << 1] = sec;
        N[n << 1] = d1 | (d2 << VELOCITY_SHIFT) | (ch << CHANNEL_SHIFT);
        N[(n << 1) + 1] = -1;
        const h = Q[key];
        if (h < 0) Q[key] = n;
        else {
          // A queue of one has its head for tail; a longer one keeps its tail in Q.
          const tail = N[(h << 1) + 1] < 0 ? h : Q[QUEUES + key];
          N[(tail << 1) + 1] = n;
          Q[QUEUES + key] = n;
        }
        channelMask |= 1 << ch;
        n++;
      } else {
        // 0x8n, or 0x9n with velocity 0: a note-off (the latter without release velocity: 64).
        const h = Q[key];
        if (h < 0) break;
        Q[key] = N[(h << 1) + 1];
        T[(h << 1) + 1] = sec;
        N[h << 1] |= (d2 | ((st & 0x10) << 2)) << RELEASE_SHIFT;
      }
      p = q + 2;
    } else if ((st & 0xe0) === 0xc0) {
      // Program change, channel pressure: one data byte.
      if (d1 >= 0x80) break;
      if (st < 0xd0) {
        if (t >= tEnd) break;
        events.push(t, s0 + (t - t0) * spt, trackIndex, PROGRAM, ((st & 0x0f) << 7) | d1);
      }
      p = q + 1;
    } else if (st >= 0xa0 && st < 0xf0) {
      // Key pressure, control change, pitch bend: two data bytes.
      if ((d1 | d2) >= 0x80) break;
      if ((st & 0xf0) === 0xb0) {
        if (d1 === 64) {
          const ch = st & 0x0f;
          const down = d2 >> 6;
          if (PEDAL[ch] !== down) {
            if (t >= tEnd) break;
            PEDAL[ch] = down;
            events.push(t, s0 + (t - t0) * spt, trackIndex, PEDAL_EVENT, (ch << 1) | down);
          }
        } else if (d1 === 120 || d1 >= 123) break;
      }
      p = q + 2;
    } else {
      break;
    }
    status = st;
    tick = t;
  }
  f.p = p;
  f.status = status;
  f.tick = tick;
  f.n = n;
  f.channelMask = channelMask;
}

/**
 * Reads bytes [start, end) of one track chunk into `store` and `events`.
 * `cutByEof`: the chunk claimed more bytes than the file has, so `end` is the file's end and
 * an event cut at `end` means the file was cut short rather than a lying length.
 */
export function readTrack(
  bytes: Uint8Array,
  start: number,
  end: number,
  cutByEof: boolean,
  trackIndex: number,
  store: NoteStore,
  events: EventStore,
  seg: TempoSegments,
  time: TimeContext,
  out: TrackOutcome,
): void {
  const queue = QUEUE;
  const pedal = PEDAL;
  const fast = FAST;
  pedal.fill(0);
  let times = store.times;
  let nodes = store.nodes;
  let cap = nodes.length >> 1;
  let n = store.count;

  // Tempo map pointer: segment j covers ticks [t0, nextTick) at spt seconds per tick.
  const offset = time.offset;
  let j = 0;
  let t0 = seg.ticks[0];
  let s0 = offset + seg.secs[0];
  let spt = seg.secPerTick[0];
  let nextTick = seg.length > 1 ? seg.ticks[1] : Infinity;
  const canAppend = !time.frozen && time.ppq > 0;

  let p = start;
  let tick = 0;
  let sec = offset;
  let wholeTick = 0;
  let wholeSec = offset;
  let status = 0;
  let statusCancelled = false;
  let channelMask = 0;
  let strayOffs = 0;
  const fastEnd = end - 4;

  out.end = END_NO_EOT;
  out.offset = end;
  out.problem = '';
  out.name = '';
  out.hasName = false;
  out.runningAfterMeta = -1;
  out.badTempos = 0;

  let incompleteAt = -1;
  let damagedAt = -1;

  scan: while (p < end) {
    if (p < fastEnd && !statusCancelled) {
      // Every note-on takes at least 3 bytes: starting below p + 3·(room in the store), the
      // fast loop cannot add more notes than the store holds.
      const room = p + 3 * (cap - n);
      fast.p = p;
      fast.status = status;
      fast.tick = tick;
      fast.n = n;
      fast.channelMask = channelMask;
      const lim = room < fastEnd ? room : fastEnd;
      if (store.fast && bytes.buffer === IN.buffer) fastEvents(lim, nextTick, t0, s0, spt, fast, events, trackIndex);
      else fastEventsOn(bytes, times, nodes, lim, nextTick, t0, s0, spt, fast, events, trackIndex);
      if (fast.p !== p) {
        p = fast.p;
        status = fast.status;
        tick = fast.tick;
        n = fast.n;
        channelMask = fast.channelMask;
        // Events that need no seconds (controllers, pressure) may have passed a tempo change.
        while (tick >= nextTick) {
          j++;
          t0 = seg.ticks[j];
          s0 = offset + seg.secs[j];
          spt = seg.secPerTick[j];
          nextTick = j + 1 < seg.length ? seg.ticks[j + 1] : Infinity;
        }
        sec = s0 + (tick - t0) * spt;
        // Every event the fast loop took was whole.
        wholeTick = tick;
        wholeSec = sec;
        if (p >= end) break;
      }
    }

    const eventStart = p;
    // Delta time: a variable-length quantity of at most 4 bytes (SMF 1.0).
    let b = bytes[p++];
    let delta = b & 0x7f;
    if (b >= 0x80) {
      let k = 1;
      do {
        if (p >= end) { incompleteAt = eventStart; break scan; }
        b = bytes[p++];
        delta = (delta << 7) | (b & 0x7f);
        k++;
      } while (b >= 0x80 && k < 4);
      if (b >= 0x80) { damagedAt = eventStart; out.problem = 'a delta time longer than 4 bytes'; break; }
    }
    if (delta !== 0) {
      tick += delta;
      while (tick >= nextTick) {
        j++;
        t0 = seg.ticks[j];
        s0 = offset + seg.secs[j];
        spt = seg.secPerTick[j];
        nextTick = j + 1 < seg.length ? seg.ticks[j + 1] : Infinity;
      }
      sec = s0 + (tick - t0) * spt;
    }
    if (p >= end) { incompleteAt = eventStart; break; }

    let st = bytes[p];
    if (st >= 0x80) {
      p++;
      if (st < 0xf0) { status = st; statusCancelled = false; }
    } else {
      // Running status: a data byte continues the last channel status.
      if (status === 0) { damagedAt = p; out.problem = `a data byte (0x${hex(st)}) where an event should start, with no earlier status to continue`; break; }
      // SMF 1.0: meta and sysex events cancel running status. Some writers rely on it anyway;
      // we continue with the earlier status (and say so) rather than lose the track.
      if (statusCancelled && out.runningAfterMeta < 0) out.runningAfterMeta = p;
      st = status;
    }

    if (st < 0xf0) {
      const hi = st & 0xf0;
      const ch = st & 0x0f;
      if (hi === 0xc0 || hi === 0xd0) {
        if (p >= end) { incompleteAt = eventStart; break; }
        const d = bytes[p++];
        if (d >= 0x80) { damagedAt = p - 1; out.problem = `a status byte (0x${hex(d)}) inside a ${hi === 0xc0 ? 'program change' : 'channel pressure'} event`; break; }
        if (hi === 0xc0) events.push(tick, sec, trackIndex, EV_PROGRAM, (ch << 7) | d);
        wholeTick = tick;
        wholeSec = sec;
        continue;
      }
      if (p + 1 >= end) { incompleteAt = eventStart; break; }
      const d1 = bytes[p];
      const d2 = bytes[p + 1];
      if ((d1 | d2) >= 0x80) {
        damagedAt = d1 >= 0x80 ? p : p + 1;
        out.problem = `a status byte (0x${hex(d1 >= 0x80 ? d1 : d2)}) inside a channel event`;
        break;
      }
      p += 2;
      wholeTick = tick;
      wholeSec = sec;
      if (hi === 0x90 && d2 !== 0) {
        if (n === cap) {
          store.count = n;
          store.grow();
          times = store.times;
          nodes = store.nodes;
          cap = nodes.length >> 1;
        }
        times[n << 1] = sec;
        nodes[n << 1] = d1 | (d2 << INFO_VELOCITY_SHIFT) | (ch << INFO_CHANNEL_SHIFT);
        nodes[(n << 1) + 1] = -1;
        const key = (ch << 7) | d1;
        const h = queue[key];
        if (h < 0) queue[key] = n;
        else {
          const tail = nodes[(h << 1) + 1] < 0 ? h : queue[QUEUES + key];
          nodes[(tail << 1) + 1] = n;
          queue[QUEUES + key] = n;
        }
        channelMask |= 1 << ch;
        n++;
      } else if (hi <= 0x90) {
        // 0x80 note-off, or 0x90 with velocity 0: a note-off without a release velocity (SMF 1.0).
        const key = (ch << 7) | d1;
        const h = queue[key];
        if (h < 0) { strayOffs++; continue; }
        queue[key] = nodes[(h << 1) + 1];
        times[(h << 1) + 1] = sec;
        nodes[h << 1] |= (hi === 0x80 ? d2 : DEFAULT_RELEASE_VELOCITY) << INFO_RELEASE_SHIFT;
      } else if (hi === 0xb0) {
        if (d1 === 64) {
          const down = d2 >= 64 ? 1 : 0;
          if (pedal[ch] !== down) {
            pedal[ch] = down;
            events.push(tick, sec, trackIndex, EV_PEDAL, (ch << 1) | down);
          }
        } else if (d1 === 120 || d1 >= 123) {
          // All sound off, all notes off, and the mode messages that imply it (MIDI 1.0):
          // every note sounding on this channel ends here.
          for (let k = ch << 7, kEnd = k + 128; k < kEnd; k++) {
            let h = queue[k];
            if (h < 0) continue;
            for (;;) {
              times[(h << 1) + 1] = sec;
              nodes[h << 1] |= DEFAULT_RELEASE_VELOCITY << INFO_RELEASE_SHIFT;
              h = nodes[(h << 1) + 1];
              if (h < 0) break;
            }
            queue[k] = -1;
          }
        }
      }
      continue;
    }

    if (st === 0xff) {
      statusCancelled = true;
      if (p >= end) { incompleteAt = eventStart; break; }
      const type = bytes[p++];
      let len = 0;
      let k = 0;
      do {
        if (p >= end) { incompleteAt = eventStart; break scan; }
        b = bytes[p++];
        len = len * 128 + (b & 0x7f);
        k++;
      } while (b >= 0x80 && k < 4);
      if (b >= 0x80) { damagedAt = eventStart; out.problem = 'a meta event length longer than 4 bytes'; break; }
      if (p + len > end) {
        if (cutByEof) { incompleteAt = eventStart; break; }
        out.end = END_LIE;
        out.offset = eventStart;
        out.problem = `a meta event (type 0x${hex(type)}) claims ${len} bytes, but its track chunk ends ${end - p} bytes later`;
        resetQueues();
        return;
      }
      const data = p;
      p += len;
      wholeTick = tick;
      wholeSec = sec;
      if (type === 0x2f) {
        out.end = END_EOT;
        out.offset = p;
        break;
      } else if (type === 0x51) {
        const uspq = len >= 3 ? (bytes[data] << 16) | (bytes[data + 1] << 8) | bytes[data + 2] : 0;
        if (uspq === 0) { out.badTempos++; continue; }
        events.push(tick, sec, trackIndex, EV_TEMPO, uspq);
        if (canAppend && uspq !== seg.uspq[j]) {
          if (j === seg.length - 1 && tick >= time.safeFrom) {
            // The map grows as it is read (format 0, a conductor track, format 2).
            seg.push(tick, uspq, time.ppq);
            j = seg.length - 1;
            t0 = seg.ticks[j];
            // The new segment starts at this tick: start it at exactly the seconds already
            // given to this tick, so events before and after the tempo event here agree.
            s0 = t0 === tick ? sec : offset + seg.secs[j];
            spt = seg.secPerTick[j];
            nextTick = Infinity;
          } else {
            time.late = true;
          }
        }
      } else if (type === 0x03) {
        if (!out.hasName) {
          out.hasName = true;
          out.name = decodeText(bytes, data, p);
        }
      } else if (type === 0x58) {
        if (len >= 2 && bytes[data] > 0 && bytes[data + 1] <= 7) {
          events.push(tick, sec, trackIndex, EV_TIME_SIGNATURE, (bytes[data] << 3) | bytes[data + 1]);
        }
      } else if (type === 0x59) {
        if (len >= 2) {
          const sf = bytes[data] >= 128 ? bytes[data] - 256 : bytes[data];
          if (sf >= -7 && sf <= 7) events.push(tick, sec, trackIndex, EV_KEY_SIGNATURE, ((sf + 7) << 1) | (bytes[data + 1] === 1 ? 1 : 0));
        }
      }
      // Sequence number, other texts, channel prefix, port, SMPTE offset, sequencer-specific
      // and unknown types: read past (their length says how far).
      continue;
    }

    if (st === 0xf0 || st === 0xf7) {
      // Sysex (F0) and escape/continuation (F7) events: a length, then data to skip.
      statusCancelled = true;
      let len = 0;
      let k = 0;
      do {
        if (p >= end) { incompleteAt = eventStart; break scan; }
        b = bytes[p++];
        len = len * 128 + (b & 0x7f);
        k++;
      } while (b >= 0x80 && k < 4);
      if (b >= 0x80) { damagedAt = eventStart; out.problem = 'a sysex length longer than 4 bytes'; break; }
      if (p + len > end) {
        if (cutByEof) { incompleteAt = eventStart; break; }
        out.end = END_LIE;
        out.offset = eventStart;
        out.problem = `a sysex event claims ${len} bytes, but its track chunk ends ${end - p} bytes later`;
        resetQueues();
        return;
      }
      p += len;
      wholeTick = tick;
      wholeSec = sec;
      continue;
    }

    damagedAt = p - 1;
    out.problem = `status byte 0x${hex(st)}, which a MIDI file cannot contain`;
    break;
  }

  if (incompleteAt >= 0) {
    if (!cutByEof) {
      out.end = END_LIE;
      out.offset = incompleteAt;
      out.problem = `the event at byte ${incompleteAt} runs past the end of its track chunk (byte ${end})`;
      resetQueues();
      return;
    }
    out.end = END_CUT;
    out.offset = incompleteAt;
  } else if (damagedAt >= 0) {
    out.end = END_DAMAGED;
    out.offset = damagedAt;
  }
  // A damaged or cut track ends at its last whole event; a whole one at its End of Track
  // (whose delta may reach past the last note).
  const whole = out.end === END_EOT || out.end === END_NO_EOT;
  const trackEndSec = whole ? sec : wholeSec;
  out.endTick = whole ? tick : wholeTick;
  out.endSec = trackEndSec;

  // Notes never turned off end with their track (issue 4 item 1). Only channels this track
  // struck a note on can have a queue left.
  let unclosed = 0;
  let first = n;
  for (let c = 0; c < 16; c++) {
    if ((channelMask & (1 << c)) === 0) continue;
    for (let k = c << 7, kEnd = k + 128; k < kEnd; k++) {
      let h = queue[k];
      if (h < 0) continue;
      for (;;) {
        if (h < first) first = h;
        unclosed++;
        times[(h << 1) + 1] = trackEndSec;
        nodes[h << 1] |= DEFAULT_RELEASE_VELOCITY << INFO_RELEASE_SHIFT;
        h = nodes[(h << 1) + 1];
        if (h < 0) break;
      }
      queue[k] = -1;
    }
  }
  out.unclosed = unclosed;
  if (unclosed > 0) {
    out.unclosedFirstPitch = nodes[first << 1] & 0x7f;
    out.unclosedFirstChannel = (nodes[first << 1] >> INFO_CHANNEL_SHIFT) & 0x0f;
  }
  out.channelMask = channelMask;
  out.strayOffs = strayOffs;
  store.count = n;
}

function hex(b: number): string {
  return b.toString(16).toUpperCase().padStart(2, '0');
}
