/**
 * §4.1: which hand played a note. The paper splits the keyboard at its centre (§4.1.2,
 * open); a fixed split gets every note wrong that a hand plays across it. This tracker
 * follows the two hands instead: each hand has a position (a smoothed pitch, its last note
 * and the keys it holds), and a new note goes to the hand that could play it most
 * plausibly — near where that hand is, within one hand's stretch of the keys it holds,
 * and not reaching across the other hand. Pure and allocation-free: the lead can run one
 * beside the on-screen piano to draw the tracked split (`boundary`).
 */
import type { Hand } from '../midi/events.ts';

export const HAND_L = 0;
export const HAND_R = 1;

/** Tuning of the tracker's cost (semitone units). Measured in docs/mapping.md. */
export interface HandTrackerParams {
  /** Where each hand's position starts (and relaxes to when idle), semitones from the split. */
  readonly homeOffset: number;
  /** Weight of the distance to the hand's smoothed position (the rest goes to its nearest note). */
  readonly centreWeight: number;
  /** Smoothing of a hand's position per note it plays (0..1). */
  readonly follow: number;
  /** A hand idle this long (s) has half forgotten where it was. */
  readonly idleHalf: number;
  /** The widest a hand stretches over the keys it holds without strain, semitones. */
  readonly maxSpan: number;
  /** Cost per semitone of stretch beyond maxSpan. */
  readonly spanCost: number;
  /** Cost per semitone of reaching across a key the other hand holds. */
  readonly crossCost: number;
  /** Cost per semitone of being on the "wrong" side of the split (a weak prior). */
  readonly splitCost: number;
  /** A hand's notes this recent (s) count as where the hand is. */
  readonly recentWindow: number;
  /** Cost per key a hand already holds, for a note that is not part of its last chord. */
  readonly busyCost: number;
  /** Notes this close in time (s) to a hand's last note may belong to the same chord. */
  readonly chordWindow: number;
  /**
   * Cost per semitone across the split (§4.1.2) for a hand long idle (scaled by its idleness
   * cubed): a hand not seen for a while is known only to be on its side of the keyboard.
   */
  readonly idleSplitCost: number;
}

export const DEFAULT_HAND_TRACKER_PARAMS: HandTrackerParams = {
  // Fitted by coordinate search on the test pieces of tests/unit/mapping/pieces.ts and
  // checked on pieces from other seeds (docs/mapping.md, "Hand tracking").
  homeOffset: 9,
  centreWeight: 0.2,
  follow: 0.3,
  idleHalf: 6,
  maxSpan: 12,
  spanCost: 3,
  crossCost: 2,
  splitCost: 0,
  recentWindow: 1,
  busyCost: 6,
  chordWindow: 0.03,
  // Not fitted: the test pieces keep both hands busy, where it costs nothing (idleness ≈ 0).
  // It keeps a one-hand melody near the split in one hand after a pause (session 8: C4–G4
  // went to the feet after a phrase higher up, to the hands before it).
  idleSplitCost: 3,
};

/** How many of each hand's latest notes the tracker remembers. */
const RECENT = 8;

/** §4.1.2 the paper's rule: at or above the split → right hand. */
export function fixedSplitHand(note: number, split: number): Hand {
  return note >= split ? 'R' : 'L';
}

export class HandTracker {
  private splitNote: number;
  private readonly p: HandTrackerParams;
  private readonly centre = new Float64Array(2);
  private readonly lastNote = new Float64Array(2);
  private readonly lastTime = new Float64Array(2);
  /** 0 = not held, 1 = held by L, 2 = held by R (keys physically down). */
  private readonly held = new Uint8Array(128);
  private readonly heldCount = new Int32Array(2);
  /** Ring of each hand's latest notes: pitch and time, RECENT per hand. */
  private readonly recentNote = new Float64Array(2 * RECENT);
  private readonly recentTime = new Float64Array(2 * RECENT);
  private readonly recentHead = new Int32Array(2);

  constructor(split = 60, params: HandTrackerParams = DEFAULT_HAND_TRACKER_PARAMS) {
    this.splitNote = split;
    this.p = params;
    this.reset();
  }

  get split(): number {
    return this.splitNote;
  }

  set split(s: number) {
    this.splitNote = s;
  }

  /** Forget everything: both hands back home, no keys held. */
  reset(): void {
    this.centre[HAND_L] = this.homeOf(HAND_L);
    this.centre[HAND_R] = this.homeOf(HAND_R);
    this.lastNote[HAND_L] = this.centre[HAND_L];
    this.lastNote[HAND_R] = this.centre[HAND_R];
    this.lastTime[HAND_L] = -1e9;
    this.lastTime[HAND_R] = -1e9;
    this.held.fill(0);
    this.recentTime.fill(-1e9);
    this.recentHead[0] = 0;
    this.recentHead[1] = 0;
    this.heldCount[0] = 0;
    this.heldCount[1] = 0;
  }

  /** The cost of hand h playing `note` at `time` (lower = more plausible). */
  cost(h: number, note: number, time: number): number {
    const p = this.p;
    const home = this.homeOf(h);
    const idle = time - this.lastTime[h];
    const w = this.idleness(h, time);
    const centre = this.centre[h] + w * (home - this.centre[h]);
    let near = this.lastNote[h] + w * (home - this.lastNote[h]);
    let lo = 128;
    let hi = -1;
    let best = 1e9;
    // The hand is near its recent notes…
    for (let k = 0; k < RECENT; k++) {
      const i = h * RECENT + k;
      if (time - this.recentTime[i] > p.recentWindow) continue;
      const r = this.recentNote[i];
      const d = r > note ? r - note : note - r;
      if (d < best) {
        best = d;
        near = r;
      }
    }
    const mine = h + 1;
    const other = 2 - h;
    let oLo = 128;
    let oHi = -1;
    // … and the keys it holds.
    if (this.heldCount[0] + this.heldCount[1] > 0) {
      for (let k = 0; k < 128; k++) {
        const o = this.held[k];
        if (o === mine) {
          if (k < lo) lo = k;
          if (k > hi) hi = k;
          const d = k > note ? k - note : note - k;
          if (d < best) {
            best = d;
            near = k;
          }
        } else if (o === other) {
          if (k < oLo) oLo = k;
          if (k > oHi) oHi = k;
        }
      }
    }
    const dc = note > centre ? note - centre : centre - note;
    const dn = note > near ? note - near : near - note;
    let c = p.centreWeight * dc + (1 - p.centreWeight) * dn;
    if (hi >= 0) {
      // Fingers already down are fingers in use, unless this note joins the same chord.
      // The hand's previous note still down is legato, not a busy finger.
      if (idle > p.chordWindow) {
        const ln = this.lastNote[h] | 0;
        const legato = ln >= 0 && ln < 128 && this.held[ln] === mine ? 1 : 0;
        c += (this.heldCount[h] - legato) * p.busyCost;
      }
      const span = (note > hi ? note : hi) - (note < lo ? note : lo);
      if (span > p.maxSpan) c += (span - p.maxSpan) * p.spanCost;
    }
    // Idleness cubed: nothing for a hand resting a beat or two (w 0.05–0.25), all of the
    // prior for one silent for half a minute or more.
    const w3 = w * w * w;
    if (h === HAND_L) {
      if (oHi >= 0 && note > oLo) c += (note - oLo) * p.crossCost;
      if (note >= this.splitNote) c += (note - this.splitNote + 1) * (p.splitCost + w3 * p.idleSplitCost);
    } else {
      if (oHi >= 0 && note < oHi) c += (oHi - note) * p.crossCost;
      if (note < this.splitNote) c += (this.splitNote - note) * (p.splitCost + w3 * p.idleSplitCost);
    }
    return c;
  }

  /** Decide which hand plays `note` (a key going down at `time`) and remember it. */
  assign(note: number, time: number): Hand {
    const h = this.prefersRight(note, time) ? HAND_R : HAND_L;
    this.record(note, time, h);
    return h === HAND_L ? 'L' : 'R';
  }

  /** Would `note` go to the right hand now? Ties go to the fixed split (the paper's rule). */
  prefersRight(note: number, time: number): boolean {
    const cl = this.cost(HAND_L, note, time);
    const cr = this.cost(HAND_R, note, time);
    return cr < cl || (cr === cl && note >= this.splitNote);
  }

  /** A note whose hand is known (a file's track or channel): learn from it. */
  observe(note: number, time: number, hand: Hand): void {
    this.record(note, time, hand === 'L' ? HAND_L : HAND_R);
  }

  /** The key went up (pedal-sustained or not: a held key is what limits the hand). */
  release(note: number): void {
    const k = note | 0;
    if (k < 0 || k > 127) return;
    const o = this.held[k];
    if (o !== 0) {
      this.heldCount[o - 1]--;
      this.held[k] = 0;
    }
  }

  /** The hand holding `note` now, or null. */
  handOf(note: number): Hand | null {
    const o = note >= 0 && note < 128 ? this.held[note | 0] : 0;
    return o === 1 ? 'L' : o === 2 ? 'R' : null;
  }

  /**
   * The tracked split: the note at which both hands are equally plausible now (for the
   * on-screen piano). Notes at or above it go to the right hand.
   */
  boundary(time: number): number {
    // Right is likelier as the note rises, but not everywhere: a hand holding a key cannot
    // reach two octaves away, so far notes can flip back (with C4 held in the right hand,
    // 112 reads left). So no bisection over the whole keyboard: walk from between the two
    // hands to the nearest change, the one the player sees.
    let n = Math.round((this.centreNow(HAND_L, time) + this.centreNow(HAND_R, time)) / 2);
    n = n < 0 ? 0 : n > 127 ? 127 : n;
    if (this.prefersRight(n, time)) {
      while (n > 0 && this.prefersRight(n - 1, time)) n--;
      return n;
    }
    while (n < 127 && !this.prefersRight(n + 1, time)) n++;
    return n + 1;
  }

  /** Where hand h rests when it has not played for long: homeOffset from the split, on its side. */
  private homeOf(h: number): number {
    return h === HAND_L ? this.splitNote - this.p.homeOffset : this.splitNote + this.p.homeOffset;
  }

  /** An idle hand's position is stale: 0 just played, → 1 long idle (half-way after idleHalf). */
  private idleness(h: number, time: number): number {
    const idle = time - this.lastTime[h];
    return idle <= 0 ? 0 : idle / (idle + this.p.idleHalf);
  }

  /** Where hand h is taken to be at `time`: its centre, relaxed toward home while idle (as in cost). */
  private centreNow(h: number, time: number): number {
    const w = this.idleness(h, time);
    return this.centre[h] + w * (this.homeOf(h) - this.centre[h]);
  }

  private record(note: number, time: number, h: number): void {
    const centre = this.centreNow(h, time);
    this.centre[h] = centre + this.p.follow * (note - centre);
    this.lastNote[h] = note;
    this.lastTime[h] = time;
    const r = h * RECENT + this.recentHead[h];
    this.recentNote[r] = note;
    this.recentTime[r] = time;
    this.recentHead[h] = (this.recentHead[h] + 1) % RECENT;
    const k = note | 0;
    if (k >= 0 && k < 128) {
      const o = this.held[k];
      if (o !== 0) this.heldCount[o - 1]--;
      this.held[k] = h + 1;
      this.heldCount[h]++;
    }
  }
}
