/**
 * File playback's transport: play, pause, seek, tempo and an A–B loop over a Piece,
 * turned into PerformanceEvents (source 'file') stamped with page times. Pure: no DOM, no
 * audio, no clock; every method takes the page time as a parameter (STYLE.md "Time is a
 * parameter"), so tests drive it by hand. docs/player.md states the rules.
 *
 * Page times here are the times the sound is *heard* (the player schedules the audio
 * earlier by the output latency), so the puppet's events can be used as they are.
 *
 * Events are produced ahead of time: `schedule(now, horizon)` emits every event up to
 * `now + horizon` not yet emitted. What was emitted ahead can be taken back: pause, seek
 * and a loop that starts to bite inside the scheduled window call `out.retract(t)`, which
 * voids every event given earlier with a page time after `t`; the transport then releases
 * at `t` what was sounding at `t` (it keeps a short log of the future it has emitted to
 * know what that was), so every consumer ends up with a stream in which every note-on is
 * matched by a note-off.
 *
 * Cost: a cursor into the notes (sorted by start), a cursor into the pedal events, a
 * binary heap of the notes sounding (ordered by end); a seek or a loop wrap is a binary
 * search, and a scan back over the notes begun within the longest note's length, for the
 * ones still sounding there (a piece with one note held for minutes scans every note since).
 * Linear in the notes played.
 */
import { noteOff, noteOn, type PerformanceEvent } from '../midi/events.ts';
import { handOf, NO_RELEASE, type Piece } from './piece.ts';

export const MIN_RATE = 0.5;
export const MAX_RATE = 2;
/** Shortest loop, piece seconds: anything shorter is a stutter, not a section. */
export const MIN_LOOP_S = 0.25;
/**
 * A note-on this late (page seconds behind `now`) when its turn comes is skipped, not
 * played: after a stalled tab the music resumes instead of bursting out what it missed.
 */
export const LATE_SKIP_S = 0.1;
/**
 * A note with at least this long still to be heard (page seconds) is struck even though its
 * start was missed: one late after a stall, and one sounding across the position a seek,
 * a resume or a loop's wrap starts from. A held chord or a long bass note is heard at once,
 * not after silence until the next strike; shorter notes would only be a burst of old ones.
 */
export const CHASE_MIN_S = 0.5;
/** Times closer than this are one instant (page seconds). */
const EPS = 1e-6;
const CHANNELS = 16;
const KEYS = 128;

export interface ScheduledEvent {
  /** Piece seconds the event belongs to. */
  readonly pieceTime: number;
  /** Page seconds at which it is heard (equals event.time). */
  readonly pageTime: number;
  readonly event: PerformanceEvent;
}

export interface TransportOutput {
  event(ev: ScheduledEvent): void;
  /** Void every event given earlier whose page time is after `pageTime` (drop it; silence it if it was sent on). */
  retract(pageTime: number): void;
}

export interface Loop {
  readonly a: number;
  readonly b: number;
}

/** One stretch of playback: from page time `page`, piece position `pos`, advancing at `rate`. */
interface Segment {
  readonly page: number;
  readonly pos: number;
  readonly rate: number;
  /** Began with a jump back to a loop's start. */
  readonly wrap: boolean;
}

/** What pieceAt(pageTime) answers: which stretch of the piece is playing and how fast. */
export interface PlaybackSpan {
  /** Page time at which piece time 0 would play on this stretch (TempoGrid's offset). */
  readonly offset: number;
  readonly rate: number;
  /** Page time the stretch began. */
  readonly since: number;
}

const LOG_KEY = 0;
const LOG_PEDAL = 1;

export class Transport {
  readonly piece: Piece;
  private playingNow = false;
  private pausedPos = 0;
  private rateNow = 1;
  private loopNow: Loop | null = null;
  private segs: Segment[] = [];

  // The scheduled frontier: every event before fPos on the last segment (page fPage) is out.
  private fPage = 0;
  private fPos = 0;
  /** Page time at which the piece ends on the scheduled path (Infinity until scheduled). */
  private endPage = Infinity;
  private lastNow = -Infinity;

  private cursor = 0;
  private pedalCursor = 0;
  /** Min-heap (by end) of the notes struck and not yet released. */
  private readonly heap: Int32Array;
  private heapSize = 0;
  /** How many struck notes hold each key (overlapping notes of one pitch release once, with the last). */
  private readonly holds = new Int16Array(KEYS);

  // What consumers have been told, as of the newest emitted event.
  private readonly keyDown = new Uint8Array(KEYS);
  private readonly keyChannel = new Uint8Array(KEYS);
  private readonly pedalDown = new Uint8Array(CHANNELS);

  // A log of what was emitted after `lastNow`, to undo on a retraction.
  private logPage: number[] = [];
  private logKind: number[] = [];
  private logIndex: number[] = [];
  private logPrev: number[] = [];
  private logPrevChannel: number[] = [];
  private logHead = 0;

  /** How many channels have pedal events (a seek's look-back stops once it has found each). */
  private readonly pedalChannels: number;

  /** Note-ons skipped because their time had passed (a stalled tab). */
  skippedLate = 0;

  /** The longest note's length (piece seconds): how far back a note sounding at a position can start. */
  private readonly longest: number;

  constructor(piece: Piece) {
    this.piece = piece;
    this.heap = new Int32Array(Math.max(1, piece.notes.count));
    const seen = new Uint8Array(CHANNELS);
    let k = 0;
    for (const pd of piece.pedals) {
      if (seen[pd.channel] === 0) k++;
      seen[pd.channel] = 1;
    }
    this.pedalChannels = k;
    let longest = 0;
    for (let i = 0; i < piece.notes.count; i++) longest = Math.max(longest, piece.notes.end[i] - piece.notes.start[i]);
    this.longest = longest;
  }

  get playing(): boolean {
    return this.playingNow;
  }

  /** Page time the playing path started at (the last play or seek); NaN when paused. */
  get startedAt(): number {
    return this.playingNow && this.segs.length > 0 ? this.segs[0].page : NaN;
  }

  get rate(): number {
    return this.rateNow;
  }

  get loop(): Loop | null {
    return this.loopNow;
  }

  get duration(): number {
    return this.piece.duration;
  }

  /** Piece position heard at page time `t` (read-only; it does not advance anything). */
  position(t: number): number {
    if (!this.playingNow) return this.pausedPos;
    if (t >= this.endPage) return this.piece.duration;
    const k = this.segmentIndexAt(t);
    const s = this.segs[k];
    if (t <= s.page) return s.pos;
    let p = s.pos + (t - s.page) * s.rate;
    // Not scheduled that far yet: do not show a position past the loop's end or the piece's.
    if (k === this.segs.length - 1) {
      const l = this.loopNow;
      const limit = l !== null && s.pos < l.b ? l.b : this.piece.duration;
      if (p > limit) p = limit;
    }
    return p;
  }

  /** The stretch playing at page time `t` (for the §4.5 beat grid), or null when stopped. */
  spanAt(t: number): PlaybackSpan | null {
    if (!this.playingNow || this.segs.length === 0) return null;
    const s = this.segs[this.segmentIndexAt(t)];
    return { offset: s.page - s.pos / s.rate, rate: s.rate, since: s.page };
  }

  /** Start (or resume) at page time `now`. At the end, starts again from the top (or the loop's start). */
  play(now: number, out: TransportOutput): void {
    now = this.clock(now);
    if (this.playingNow) return;
    let pos = this.pausedPos;
    if (pos >= this.piece.duration - EPS) pos = this.loopNow?.a ?? 0;
    this.playingNow = true;
    this.segs = [{ page: now, pos, rate: this.rateNow, wrap: false }];
    this.restart(pos, now, out);
  }

  /** Stop at page time `now`: what sounds then is released then, and nothing after it plays. */
  pause(now: number, out: TransportOutput): void {
    now = this.clock(now);
    if (!this.playingNow) return;
    const pos = this.position(now);
    this.cut(now, out);
    this.playingNow = false;
    this.pausedPos = pos;
    this.segs = [];
  }

  /** Jump to piece position `pos`. Playing: everything is released (and an all-notes-off sent) at `now`, and play resumes at `pos` with no note struck before `pos`. */
  seek(pos: number, now: number, out: TransportOutput): void {
    now = this.clock(now);
    pos = clamp(pos, 0, this.piece.duration);
    if (!this.playingNow) {
      this.pausedPos = pos;
      return;
    }
    this.cut(now, out);
    out.event({ pieceTime: pos, pageTime: now, event: { kind: 'allNotesOff', time: now, source: 'file' } });
    this.segs = [{ page: now, pos, rate: this.rateNow, wrap: false }];
    this.restart(pos, now, out);
  }

  /**
   * Tempo ×`rate` (clamped to 0.5–2). Takes effect where scheduling has reached (at most
   * one horizon after `now`), so nothing emitted is taken back and the position stays
   * continuous.
   */
  setRate(rate: number, now: number, out: TransportOutput): void {
    now = this.clock(now);
    rate = clamp(Number.isFinite(rate) ? rate : 1, MIN_RATE, MAX_RATE);
    if (rate === this.rateNow) return;
    this.rateNow = rate;
    if (!this.playingNow || this.endPage !== Infinity) return;
    if (this.fPage < now) this.advance(now, now, out);
    if (!this.playingNow || this.endPage !== Infinity) return;
    const last = this.segs[this.segs.length - 1];
    const seg: Segment = { page: this.fPage, pos: this.fPos, rate, wrap: last.page === this.fPage && last.wrap };
    if (last.page === this.fPage) this.segs[this.segs.length - 1] = seg;
    else this.segs.push(seg);
  }

  /**
   * Loop the section [a, b) (piece seconds; clamped to the piece; at least MIN_LOOP_S) or,
   * with null, stop looping. Returns false for a section too short to loop. Playback wraps
   * from b to a whenever it reaches b; a play head at or past b when the loop is set goes
   * to a at once (the A–B button habit of media players); one before a plays on into it.
   */
  setLoop(loop: Loop | null, now: number, out: TransportOutput): boolean {
    now = this.clock(now);
    let next: Loop | null = null;
    if (loop !== null) {
      const a = clamp(Math.min(loop.a, loop.b), 0, this.piece.duration);
      const b = clamp(Math.max(loop.a, loop.b), 0, this.piece.duration);
      if (!(b - a >= MIN_LOOP_S)) return false;
      next = { a, b };
    }
    const prev = this.loopNow;
    if (prev === next || (prev !== null && next !== null && prev.a === next.a && prev.b === next.b)) return true;
    this.loopNow = next;
    if (!this.playingNow) {
      if (next !== null && this.pausedPos >= next.b) this.pausedPos = next.a;
      return true;
    }
    if (this.endPage !== Infinity && this.endPage <= now) return true;
    if (this.fPage < now) this.advance(now, now, out);
    if (!this.playingNow) return true;

    const p = this.position(now);
    if (next !== null && p >= next.b) {
      this.jump(now, next.a, true, out);
      return true;
    }
    // Where does the path already scheduled stop agreeing with the new loop? Walk it
    // from now to the frontier; the first disagreement is where playback is cut and
    // picks up the new path.
    const segs = this.segs;
    const k0 = this.segmentIndexAt(now);
    for (let k = k0; k < segs.length; k++) {
      const s = segs[k];
      const last = k === segs.length - 1;
      const to = last ? this.fPos : s.pos + (segs[k + 1].page - s.page) * s.rate;
      if (next !== null && to > next.b + EPS) {
        // It runs past the new end: wrap there instead.
        this.jump(Math.max(now, s.page + Math.max(0, next.b - s.pos) / s.rate), next.a, true, out);
        return true;
      }
      if (!last && segs[k + 1].wrap) {
        const at = segs[k + 1].page;
        const same = next !== null && Math.abs(to - next.b) <= EPS && Math.abs(segs[k + 1].pos - next.a) <= EPS;
        if (!same) {
          // It wraps where the new loop (or no loop) would not, or to another start.
          if (next !== null && to >= next.b - EPS) this.jump(at, next.a, true, out);
          else this.jump(at, to, false, out);
          return true;
        }
      }
    }
    // The piece's end is scheduled right at the new loop's end: wrap instead of ending.
    if (next !== null && this.endPage !== Infinity && this.fPos >= next.b - EPS) {
      this.jump(Math.max(now, this.endPage), next.a, true, out);
      return true;
    }
    // Otherwise the scheduled path agrees with the new loop, which applies from the frontier on.
    return true;
  }

  /**
   * Emit every event up to page time `now + horizon` not yet emitted. Call it often
   * (e.g. every 25 ms with a horizon of 0.1–0.2 s plus the output latency). When the
   * piece's end has passed, playback stops by itself.
   */
  schedule(now: number, horizon: number, out: TransportOutput): void {
    now = this.clock(now);
    if (!this.playingNow) return;
    if (this.endPage <= now) {
      this.playingNow = false;
      this.pausedPos = this.piece.duration;
      this.segs = [];
      return;
    }
    this.advance(now + Math.max(0, horizon), now, out);
  }

  // -------------------------------------------------------------------------------------

  /** Page time is monotonic for the transport: an earlier `now` is read as the latest seen. */
  private clock(now: number): number {
    if (now < this.lastNow) now = this.lastNow;
    this.lastNow = now;
    // Events at or before now are heard (or about to be): they can no longer be taken back.
    let h = this.logHead;
    while (h < this.logPage.length && this.logPage[h] <= now) h++;
    this.logHead = h;
    if (h > 256 && h * 2 > this.logPage.length) {
      this.logPage = this.logPage.slice(h);
      this.logKind = this.logKind.slice(h);
      this.logIndex = this.logIndex.slice(h);
      this.logPrev = this.logPrev.slice(h);
      this.logPrevChannel = this.logPrevChannel.slice(h);
      this.logHead = 0;
    }
    return now;
  }

  private segmentIndexAt(t: number): number {
    const segs = this.segs;
    let k = segs.length - 1;
    while (k > 0 && segs[k].page > t) k--;
    return k;
  }

  /** Release at `t` and restart playing at piece position `pos` from page time `t`. */
  private jump(t: number, pos: number, wrap: boolean, out: TransportOutput): void {
    this.cut(t, out);
    this.segs.push({ page: t, pos, rate: this.rateNow, wrap });
    this.restart(pos, t, out);
  }

  /**
   * Take back everything emitted after `t`, then release at `t` every key and pedal the
   * consumers hold then. Afterwards the scheduler holds nothing; segments from `t` on are
   * dropped. `t` >= lastNow.
   */
  private cut(t: number, out: TransportOutput): void {
    // Events exactly at t may belong to the path being abandoned (a note struck at the
    // loop's end, say), so take back from just before t when t is still in the future.
    const from = t - EPS > this.lastNow ? t - EPS : t;
    out.retract(from);
    this.undoAfter(from);
    const pos = this.positionOnPath(t);
    const segs = this.segs;
    while (segs.length > 0 && segs[segs.length - 1].page >= t) segs.pop();
    this.releaseAll(t, pos, out);
    this.heapSize = 0;
    this.holds.fill(0);
    this.endPage = Infinity;
  }

  private positionOnPath(t: number): number {
    if (this.segs.length === 0) return this.pausedPos;
    const s = this.segs[this.segmentIndexAt(t)];
    return t <= s.page ? s.pos : s.pos + (t - s.page) * s.rate;
  }

  /** Note-offs for every key down and pedal-ups for every pedal down, at page `t`. */
  private releaseAll(t: number, pos: number, out: TransportOutput): void {
    for (let k = 0; k < KEYS; k++) {
      if (this.keyDown[k] === 0) continue;
      this.emitOff(k, this.keyChannel[k], t, pos, undefined, out);
    }
    for (let c = 0; c < CHANNELS; c++) {
      if (this.pedalDown[c] === 0) continue;
      this.emitPedal(c, false, t, pos, out);
    }
  }

  /** The scheduler starts afresh at piece position `pos`, page `t`: no note struck before `pos` sounds, the pedal is as the piece has it at `pos`. */
  private restart(pos: number, t: number, out: TransportOutput, now = t): void {
    const starts = this.piece.notes.start;
    this.cursor = lowerBound(starts.length, (i) => starts[i] >= pos);
    const pedals = this.piece.pedals;
    this.pedalCursor = lowerBound(pedals.length, (i) => pedals[i].time >= pos);
    this.heapSize = 0;
    this.holds.fill(0);
    this.endPage = Infinity;
    this.fPage = t;
    this.fPos = pos;
    // The pedal held over `pos` in the piece is put down again.
    const state = new Int8Array(CHANNELS).fill(-1);
    let missing = this.pedalChannels;
    for (let i = this.pedalCursor - 1; i >= 0 && missing > 0; i--) {
      const pd = pedals[i];
      if (state[pd.channel] < 0) {
        state[pd.channel] = pd.down ? 1 : 0;
        missing--;
      }
    }
    for (let c = 0; c < CHANNELS; c++) {
      const want = state[c] === 1 ? 1 : 0;
      if (this.pedalDown[c] !== want) this.emitPedal(c, want === 1, t, pos, out);
    }
    // Notes sounding across `pos` with CHASE_MIN_S or more still to be heard are struck at
    // `t`, in start order, after the pedal (which catches them, as in the piece).
    // What is heard of a note ends at the loop's end if it lies ahead. A wrap worked out
    // late (a stalled tab, `now` well after `t`) strikes only what is still to be heard then,
    // as emitBefore does, so a stall over many short loops is no burst.
    const ends = this.piece.notes.end;
    const l = this.loopNow;
    const stop = l !== null && pos < l.b ? l.b : Infinity;
    const inv = 1 / this.rateNow;
    const from = lowerBound(this.cursor, (i) => starts[i] >= pos - this.longest);
    for (let i = from; i < this.cursor; i++) {
      const heardEnd = t + ((ends[i] < stop ? ends[i] : stop) - pos) * inv;
      if (starts[i] < pos && heardEnd - t >= CHASE_MIN_S && !tooLate(t, heardEnd, now)) {
        this.holds[this.piece.notes.pitch[i]]++;
        this.heapPush(i);
        this.emitOn(i, t, out);
      }
    }
  }

  /** Emit everything on the path up to page `target`; `now` decides what is too late to strike. */
  private advance(target: number, now: number, out: TransportOutput): void {
    const piece = this.piece;
    let guard = 0;
    while (this.playingNow && this.endPage === Infinity && this.fPage < target) {
      if (++guard > 100_000) break; // unreachable: every wrap moves at least MIN_LOOP_S / MAX_RATE
      const s = this.segs[this.segs.length - 1];
      const targetPos = s.pos + (target - s.page) * s.rate;
      const l = this.loopNow;
      const wraps = l !== null && this.fPos < l.b;
      const limit = wraps ? (l as Loop).b : piece.duration;
      if (targetPos < limit) {
        this.emitBefore(targetPos, s, now, out);
        this.fPos = targetPos;
        this.fPage = target;
        return;
      }
      this.emitBefore(limit, s, now, out);
      const limitPage = s.page + (limit - s.pos) / s.rate;
      // Notes crossing the loop's end are closed there; at the piece's end all are done.
      this.closeSounding(limit, limitPage, out);
      if (wraps) {
        const a = (l as Loop).a;
        this.segs.push({ page: limitPage, pos: a, rate: s.rate, wrap: true });
        for (let c = 0; c < CHANNELS; c++) if (this.pedalDown[c] !== 0) this.emitPedal(c, false, limitPage, limit, out);
        this.restart(a, limitPage, out, now);
      } else {
        this.releaseAll(limitPage, limit, out);
        this.fPos = limit;
        this.fPage = limitPage;
        this.endPage = limitPage;
      }
    }
  }

  /** Emit, in time order, the releases, pedal changes and strikes of piece time < `until` on segment `s`. */
  private emitBefore(until: number, s: Segment, now: number, out: TransportOutput): void {
    const notes = this.piece.notes;
    const starts = notes.start;
    const ends = notes.end;
    const pedals = this.piece.pedals;
    const inv = 1 / s.rate;
    for (;;) {
      const offT = this.heapSize > 0 ? ends[this.heap[0]] : Infinity;
      const pedT = this.pedalCursor < pedals.length ? pedals[this.pedalCursor].time : Infinity;
      const onT = this.cursor < notes.count ? starts[this.cursor] : Infinity;
      // Releases first, then the pedal, then strikes: a re-struck key reads off-then-on,
      // and a pedal change at a note boundary catches the new note (as the SMF writer orders them).
      if (offT < until && offT <= pedT && offT <= onT) {
        const i = this.heapPop();
        const pitch = notes.pitch[i];
        if (--this.holds[pitch] === 0) this.emitOff(pitch, notes.channel[i], s.page + (offT - s.pos) * inv, offT, releaseOf(notes.release[i]), out);
        continue;
      }
      if (pedT < until && pedT <= onT) {
        const pd = pedals[this.pedalCursor++];
        this.emitPedal(pd.channel, pd.down, s.page + (pd.time - s.pos) * inv, pd.time, out);
        continue;
      }
      if (onT < until) {
        const i = this.cursor++;
        const page = s.page + (onT - s.pos) * inv;
        if (tooLate(page, s.page + (ends[i] - s.pos) * inv, now)) {
          this.skippedLate++;
          continue;
        }
        this.holds[notes.pitch[i]]++;
        this.heapPush(i);
        this.emitOn(i, page, out);
        continue;
      }
      return;
    }
  }

  /** Close every note still held at piece time `pos` (page `page`). */
  private closeSounding(pos: number, page: number, out: TransportOutput): void {
    const notes = this.piece.notes;
    while (this.heapSize > 0) {
      const i = this.heapPop();
      const pitch = notes.pitch[i];
      if (--this.holds[pitch] === 0) {
        // A note that ends right here keeps its own release; one cut short has none.
        const rv = notes.end[i] <= pos + EPS ? releaseOf(notes.release[i]) : undefined;
        this.emitOff(pitch, notes.channel[i], page, pos, rv, out);
      }
    }
  }

  private emitOn(i: number, page: number, out: TransportOutput): void {
    const n = this.piece.notes;
    const pitch = n.pitch[i];
    const channel = n.channel[i];
    this.log(LOG_KEY, pitch, page, this.keyDown[pitch], this.keyChannel[pitch]);
    this.keyDown[pitch] = 1;
    this.keyChannel[pitch] = channel;
    out.event({ pieceTime: n.start[i], pageTime: page, event: noteOn(page, pitch, n.velocity[i], 'file', channel, handOf(n.hand[i])) });
  }

  private emitOff(pitch: number, channel: number, page: number, pieceTime: number, release: number | undefined, out: TransportOutput): void {
    if (this.keyDown[pitch] === 0) return;
    this.log(LOG_KEY, pitch, page, 1, this.keyChannel[pitch]);
    this.keyDown[pitch] = 0;
    out.event({ pieceTime, pageTime: page, event: noteOff(page, pitch, 'file', channel, release) });
  }

  private emitPedal(channel: number, down: boolean, page: number, pieceTime: number, out: TransportOutput): void {
    const v = down ? 1 : 0;
    if (this.pedalDown[channel] === v) return;
    this.log(LOG_PEDAL, channel, page, this.pedalDown[channel], 0);
    this.pedalDown[channel] = v;
    out.event({ pieceTime, pageTime: page, event: { kind: 'pedal', time: page, down, channel, source: 'file' } });
  }

  private log(kind: number, index: number, page: number, prev: number, prevChannel: number): void {
    // Only the future can be taken back; the past need not be remembered.
    if (page <= this.lastNow) return;
    this.logPage.push(page);
    this.logKind.push(kind);
    this.logIndex.push(index);
    this.logPrev.push(prev);
    this.logPrevChannel.push(prevChannel);
  }

  /** Undo, newest first, what the log says was emitted after `t`. */
  private undoAfter(t: number): void {
    while (this.logPage.length > this.logHead && this.logPage[this.logPage.length - 1] > t) {
      const kind = this.logKind.pop() as number;
      const index = this.logIndex.pop() as number;
      const prev = this.logPrev.pop() as number;
      const prevChannel = this.logPrevChannel.pop() as number;
      this.logPage.pop();
      if (kind === LOG_KEY) {
        this.keyDown[index] = prev;
        this.keyChannel[index] = prevChannel;
      } else {
        this.pedalDown[index] = prev;
      }
    }
  }

  private heapPush(i: number): void {
    const h = this.heap;
    const ends = this.piece.notes.end;
    let k = this.heapSize++;
    const e = ends[i];
    while (k > 0) {
      const parent = (k - 1) >> 1;
      if (ends[h[parent]] <= e) break;
      h[k] = h[parent];
      k = parent;
    }
    h[k] = i;
  }

  private heapPop(): number {
    const h = this.heap;
    const ends = this.piece.notes.end;
    const top = h[0];
    const last = h[--this.heapSize];
    const n = this.heapSize;
    if (n > 0) {
      const e = ends[last];
      let k = 0;
      for (;;) {
        let c = 2 * k + 1;
        if (c >= n) break;
        if (c + 1 < n && ends[h[c + 1]] < ends[h[c]]) c++;
        if (ends[h[c]] >= e) break;
        h[k] = h[c];
        k = c;
      }
      h[k] = last;
    }
    return top;
  }
}

function releaseOf(code: number): number | undefined {
  return code === NO_RELEASE ? undefined : code;
}

function clamp(v: number, lo: number, hi: number): number {
  return v < lo ? lo : v > hi ? hi : v;
}

/** First index in [0, n) where `pred` holds (pred is false then true). */
/**
 * A note heard from page time `start` to `end`, its turn come at `now`: skipped when its start
 * is more than LATE_SKIP_S past and less than CHASE_MIN_S of it is still to be heard.
 */
function tooLate(start: number, end: number, now: number): boolean {
  return start < now - LATE_SKIP_S && end < now + CHASE_MIN_S;
}

function lowerBound(n: number, pred: (i: number) => boolean): number {
  let lo = 0;
  let hi = n;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (pred(mid)) hi = mid;
    else lo = mid + 1;
  }
  return lo;
}
