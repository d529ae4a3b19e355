/**
 * Wait and follow modes (issue 5 item 7): where the teacher's reference is, over time,
 * given what the student plays. Pure: time is a parameter; the position is a function of
 * the note-ons given so far and the time asked about. The lead drives the teacher's
 * puppet (and the reference's sound) from `position(now)`.
 *
 *  - 'follow': the reference runs at the chosen rate, whatever the student does.
 *  - 'wait': the reference runs at the chosen rate up to the next expected note (or chord)
 *    and stops there until the student plays it; then it goes on from that note, at once.
 *
 * Notes of the reference struck within `chordWindow` of each other are one chord (a group);
 * a group is played when enough of its pitches (`chordFraction`: all of one or two notes,
 * two of three, three of four…) are struck within `playWindow` seconds of each other, in any
 * order. docs/lesson.md "Wait and follow" states every rule.
 */
import type { PerformanceEvent } from '../midi/events.ts';

export type FollowMode = 'wait' | 'follow';

/** A note-on: what the follower and the aligner read (a Piece's notes, a take's notes, live events). */
export interface NoteOnLike {
  /** Seconds (reference seconds for the reference, page seconds for the student). */
  readonly time: number;
  readonly pitch: number;
  readonly velocity: number;
}

export interface FollowParams {
  /** Reference notes whose onsets lie within this of the group's first are one chord (s). */
  readonly chordWindow: number;
  /** Share of a chord's pitches that must be struck (rounded up; at least 1). */
  readonly chordFraction: number;
  /** The struck pitches of a chord count together when within this many page seconds of each other. */
  readonly playWindow: number;
  /** A note may be played this much (reference seconds) before its time and still count. */
  readonly earlyWindow: number;
  /** In 'follow' mode, a note played this much (reference seconds) after its time still counts (late); later, it is missed. */
  readonly lateWindow: number;
}

export const DEFAULT_FOLLOW_PARAMS: FollowParams = {
  chordWindow: 0.05,
  chordFraction: 2 / 3,
  // A beginner finds the keys of a chord one by one; a second is lenient but still a chord.
  playWindow: 1,
  earlyWindow: 0.3,
  lateWindow: 0.5,
};

/** What one student note-on did. */
export interface FollowMatch {
  /** 'match': a pitch of an expected chord; 'wrong': none expected there. */
  readonly kind: 'match' | 'wrong';
  /** Page seconds of the note-on. */
  readonly time: number;
  readonly pitch: number;
  /** The group matched; -1 for 'wrong'. */
  readonly group: number;
  /** True when this note completed its group. */
  readonly completes: boolean;
  /**
   * Page seconds the note came after the moment the reference clock, running on, reached
   * the group's onset: positive late, negative early. In 'wait' mode a positive value is
   * how long the teacher waited. 0 for 'wrong', and for a note that moved the teacher on.
   */
  readonly error: number;
  /** Groups this note made the teacher pass unplayed (wait mode: the student moved on); usually 0. */
  readonly skipped: number;
}

/**
 * Wait mode, moving on (docs/lesson.md "Moving on"): how many open groups past the awaited
 * one a note may be in to be remembered; how soon (page s) the next note must continue it;
 * and how far apart two notes of consecutive groups must be to be played rather than one
 * finger smudging two keys.
 */
export const MOVE_ON_GROUPS = 3;
export const MOVE_ON_WITHIN_S = 3;
export const SMUDGE_S = 0.04;

export class WaitFollower {
  readonly params: FollowParams;
  /** Group onsets, reference seconds, ascending. */
  readonly groupOnset: Float64Array;
  /** Notes of group g: groupFirst[g] … groupFirst[g + 1] - 1 in `notePitch`. */
  readonly groupFirst: Int32Array;
  readonly notePitch: Uint8Array;
  private readonly noteStruck: Float64Array;
  private readonly groupDone: Uint8Array;
  readonly groupCount: number;

  private modeValue: FollowMode = 'wait';
  private rateValue = 1;
  private anchorPos = 0;
  private anchorWall = 0;
  private started = false;
  /** First group not yet played (wait mode: where the clock stops). */
  private cursor = 0;
  private wrongCount = 0;
  private playedCount = 0;
  private skippedCount = 0;
  /**
   * Wait mode: the last note-on, when it was wrong for the awaited group but a pitch of one
   * of the next MOVE_ON_GROUPS open groups (that group, its note, its time); -1 otherwise.
   */
  private aheadGroup = -1;
  private aheadNote = -1;
  private aheadTime = 0;

  constructor(reference: readonly NoteOnLike[], params: Partial<FollowParams> = {}) {
    this.params = { ...DEFAULT_FOLLOW_PARAMS, ...params };
    const notes = reference.filter((n) => Number.isFinite(n.time)).sort((a, b) => a.time - b.time || a.pitch - b.pitch);
    const onsets: number[] = [];
    const firsts: number[] = [];
    for (let i = 0; i < notes.length; i++) {
      if (onsets.length === 0 || notes[i].time - onsets[onsets.length - 1] > this.params.chordWindow) {
        onsets.push(notes[i].time);
        firsts.push(i);
      }
    }
    firsts.push(notes.length);
    this.groupCount = onsets.length;
    this.groupOnset = Float64Array.from(onsets);
    this.groupFirst = Int32Array.from(firsts);
    this.notePitch = Uint8Array.from(notes, (n) => n.pitch & 127);
    this.noteStruck = new Float64Array(notes.length).fill(Number.NaN);
    this.groupDone = new Uint8Array(onsets.length);
  }

  get mode(): FollowMode {
    return this.modeValue;
  }

  get rate(): number {
    return this.rateValue;
  }

  /** Student notes that matched nothing expected. */
  get wrong(): number {
    return this.wrongCount;
  }

  /** Groups played so far. */
  get played(): number {
    return this.playedCount;
  }

  /** Groups the teacher passed unplayed because the student had moved on (wait mode). */
  get skipped(): number {
    return this.skippedCount;
  }

  /** Starts (or restarts) the reference at `position` (reference seconds) at page time `now`. Clears what was played. */
  start(now: number, options: { position?: number; rate?: number; mode?: FollowMode } = {}): void {
    this.modeValue = options.mode ?? this.modeValue;
    this.rateValue = clampRate(options.rate ?? this.rateValue);
    this.anchorPos = options.position ?? 0;
    this.anchorWall = now;
    this.started = true;
    this.noteStruck.fill(Number.NaN);
    this.groupDone.fill(0);
    this.wrongCount = 0;
    this.playedCount = 0;
    this.skippedCount = 0;
    this.aheadGroup = -1;
    this.cursor = this.firstGroupAtOrAfter(this.anchorPos);
  }

  /** Changes the tempo from `now` on (×0.25–×4 of the reference); the position is continuous. */
  setRate(now: number, rate: number): void {
    this.reanchor(now);
    this.rateValue = clampRate(rate);
  }

  /** Switches mode at `now`; the position is continuous (wait mode then waits for the next group not yet played). */
  setMode(now: number, mode: FollowMode): void {
    if (mode === this.modeValue) return;
    this.reanchor(now);
    this.modeValue = mode;
    this.aheadGroup = -1;
    if (mode === 'wait') {
      let c = this.firstGroupAtOrAfter(this.anchorPos);
      while (c < this.groupCount && this.groupDone[c] !== 0) c++;
      this.cursor = c;
    }
  }

  /**
   * The reference position (reference seconds) at page time `now`, for `now` at or after the
   * last note given. Allocation-free: call it every frame.
   */
  position(now: number): number {
    if (!this.started) return this.anchorPos;
    const p = this.anchorPos + (now - this.anchorWall) * this.rateValue;
    if (this.modeValue === 'wait' && this.cursor < this.groupCount) {
      const stop = this.groupOnset[this.cursor];
      if (p > stop) return stop > this.anchorPos ? stop : this.anchorPos;
    }
    return p;
  }

  /** True while the wait-mode clock stands at a group the student has not played. */
  waiting(now: number): boolean {
    return this.started && this.modeValue === 'wait' && this.cursor < this.groupCount && this.anchorPos + (now - this.anchorWall) * this.rateValue >= this.groupOnset[this.cursor];
  }

  /**
   * The group the student should play next at `now` (-1 when none is left): in 'wait' mode
   * the one the clock stops at; in 'follow' mode the first not played and not yet missed.
   */
  nextGroup(now: number): number {
    let g = this.cursor;
    if (this.modeValue === 'follow') {
      g = this.firstGroupAtOrAfter(this.position(now) - this.params.lateWindow);
      while (g < this.groupCount && this.groupDone[g] !== 0) g++;
    }
    return g < this.groupCount ? g : -1;
  }

  /** Pitches of group g not yet struck within the play window before `now` (e.g. to light the keys awaited). */
  awaited(g: number, now: number, out: number[] = []): number[] {
    out.length = 0;
    if (g < 0 || g >= this.groupCount) return out;
    for (let k = this.groupFirst[g]; k < this.groupFirst[g + 1]; k++) {
      const s = this.noteStruck[k];
      if (!(s >= now - this.params.playWindow)) out.push(this.notePitch[k]);
    }
    return out;
  }

  /** True once group g was played (not when it was passed because the student moved on). */
  isPlayed(g: number): boolean {
    return this.groupDone[g] === 1;
  }

  /** Offers a live event; only note-ons from the student's sources count ('file' is the teacher). */
  add(ev: PerformanceEvent): FollowMatch | null {
    if (ev.kind !== 'noteOn' || ev.source === 'file') return null;
    return this.noteOn(ev.time, ev.note);
  }

  /** A student note-on at page time `time`. Give them in time order. */
  noteOn(time: number, pitch: number): FollowMatch {
    if (!this.started) this.start(time);
    const par = this.params;
    const p = this.position(time);
    // Groups the note may belong to: from the first still open (follow mode: not yet missed)
    // to those a little ahead of the clock.
    let g = this.modeValue === 'wait' ? this.cursor : this.firstGroupAtOrAfter(p - par.lateWindow);
    for (; g < this.groupCount && this.groupOnset[g] <= p + par.earlyWindow; g++) {
      if (this.groupDone[g] !== 0) continue;
      const k = this.noteOf(g, pitch, time, -1);
      if (k < 0) continue;
      this.noteStruck[k] = time;
      const reach = this.anchorWall + (this.groupOnset[g] - this.anchorPos) / this.rateValue;
      const error = time - reach;
      const completes = this.struckTogether(g, time) >= this.needed(g);
      if (completes) {
        this.groupDone[g] = 1;
        this.playedCount++;
        if (g === this.cursor) {
          // Waiting at this group: the reference goes on from it, now.
          if (this.modeValue === 'wait' && p >= this.groupOnset[g]) {
            this.anchorPos = this.groupOnset[g];
            this.anchorWall = time;
          }
          let c = g + 1;
          while (c < this.groupCount && this.groupDone[c] !== 0) c++;
          this.cursor = c;
        }
      }
      this.aheadGroup = -1;
      return { kind: 'match', time, pitch, group: g, completes, error, skipped: 0 };
    }
    if (this.modeValue === 'wait') {
      const a = this.aheadGroup;
      if (a >= 0 && time - this.aheadTime <= MOVE_ON_WITHIN_S && this.waiting(time)) {
        // A continuation: another note of the remembered group (a chord), or a note of the
        // next open group after it, struck as a note of its own (not with the same finger).
        let h = a;
        let k = this.noteOf(a, pitch, time, this.aheadNote);
        if (k < 0 && time - this.aheadTime >= SMUDGE_S) {
          h = this.nextOpen(a);
          k = h < this.groupCount ? this.noteOf(h, pitch, time, -1) : -1;
        }
        if (k >= 0) return this.moveOn(h, k, time, pitch);
      }
      const g = this.aheadOf(pitch, time);
      this.aheadGroup = g;
      this.aheadNote = g >= 0 ? this.noteOf(g, pitch, time, -1) : -1;
      this.aheadTime = time;
    }
    this.wrongCount++;
    return { kind: 'wrong', time, pitch, group: -1, completes: false, error: 0, skipped: 0 };
  }

  /**
   * The first of the MOVE_ON_GROUPS open groups after the awaited one with `pitch` not yet
   * struck; -1 if none. Groups already played early do not count towards the three: in a fast
   * passage several are.
   */
  private aheadOf(pitch: number, time: number): number {
    let open = 0;
    for (let h = this.cursor + 1; h < this.groupCount && open < MOVE_ON_GROUPS; h++) {
      if (this.groupDone[h] !== 0) continue;
      open++;
      if (this.noteOf(h, pitch, time, -1) >= 0) return h;
    }
    return -1;
  }

  /** The first group after g not yet played or passed (groupCount if none). */
  private nextOpen(g: number): number {
    let h = g + 1;
    while (h < this.groupCount && this.groupDone[h] !== 0) h++;
    return h;
  }

  /** The note of group g with `pitch` not struck within the play window before `time`, other than `exclude`; -1 if none. */
  private noteOf(g: number, pitch: number, time: number, exclude: number): number {
    for (let k = this.groupFirst[g]; k < this.groupFirst[g + 1]; k++) {
      if (k !== exclude && this.notePitch[k] === pitch && !(this.noteStruck[k] >= time - this.params.playWindow)) return k;
    }
    return -1;
  }

  /**
   * Wait mode: the last note and this one continue the piece past the awaited group (the
   * first in group aheadGroup, this one in group h: the same, or the next open one): the
   * student has moved on. The groups before aheadGroup not played are passed, the earlier
   * note counts for its group (no longer as wrong; that group is passed too if it is a chord
   * the one note does not complete), and the teacher goes on from group h's onset, now.
   */
  private moveOn(h: number, k: number, time: number, pitch: number): FollowMatch {
    const a = this.aheadGroup;
    this.aheadGroup = -1;
    let skipped = 0;
    for (let g = this.cursor; g < a; g++) {
      if (this.groupDone[g] !== 0) continue;
      this.groupDone[g] = 2;
      skipped++;
    }
    this.skippedCount += skipped;
    this.wrongCount--;
    this.noteStruck[this.aheadNote] = this.aheadTime;
    if (a < h && this.struckTogether(a, this.aheadTime) >= this.needed(a)) {
      this.groupDone[a] = 1;
      this.playedCount++;
    } else if (a < h) {
      this.groupDone[a] = 2;
      this.skippedCount++;
      skipped++;
    }
    this.noteStruck[k] = time;
    const completes = this.struckTogether(h, time) >= this.needed(h);
    if (completes) {
      this.groupDone[h] = 1;
      this.playedCount++;
    }
    let c = h;
    while (c < this.groupCount && this.groupDone[c] !== 0) c++;
    this.cursor = c;
    this.anchorPos = this.groupOnset[h];
    this.anchorWall = time;
    return { kind: 'match', time, pitch, group: h, completes, error: 0, skipped };
  }

  /** Pitches of group g that a chord needs struck together. */
  needed(g: number): number {
    const size = this.groupFirst[g + 1] - this.groupFirst[g];
    return Math.max(1, Math.ceil(size * this.params.chordFraction - 1e-9));
  }

  private struckTogether(g: number, now: number): number {
    let n = 0;
    for (let k = this.groupFirst[g]; k < this.groupFirst[g + 1]; k++) if (this.noteStruck[k] >= now - this.params.playWindow) n++;
    return n;
  }

  private reanchor(now: number): void {
    if (!this.started) return;
    const p = this.position(now);
    this.anchorPos = p;
    this.anchorWall = now;
  }

  private firstGroupAtOrAfter(pos: number): number {
    let lo = 0;
    let hi = this.groupCount;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (this.groupOnset[mid] < pos - 1e-9) lo = mid + 1;
      else hi = mid;
    }
    return lo;
  }
}

const clampRate = (r: number): number => (!(r > 0.25) ? 0.25 : r > 4 ? 4 : r);

/**
 * The reference position at each of `times` (page seconds, ascending) for a student who plays
 * `played` (page seconds) — the follower as a pure function, for tests and offline tools.
 */
export function referencePositions(
  reference: readonly NoteOnLike[],
  played: readonly NoteOnLike[],
  times: readonly number[],
  options: { start?: number; position?: number; rate?: number; mode?: FollowMode; params?: Partial<FollowParams> } = {},
): number[] {
  const f = new WaitFollower(reference, options.params);
  f.start(options.start ?? 0, { position: options.position ?? 0, rate: options.rate ?? 1, mode: options.mode ?? 'wait' });
  const notes = [...played].sort((a, b) => a.time - b.time);
  const out: number[] = [];
  let i = 0;
  for (const t of times) {
    while (i < notes.length && notes[i].time <= t) f.noteOn(notes[i].time, notes[i].pitch), i++;
    out.push(f.position(t));
  }
  return out;
}
