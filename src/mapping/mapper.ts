/**
 * §4: the performance drives the marionette. Events in, the control's string top points
 * out; time is a parameter, randomness is seeded, and the same event stream with the same
 * update times gives bit-identical tops. Every rule is cited where it is applied; the
 * choices on the paper's open points are in docs/mapping.md.
 *
 * Coordinates: the pull points move in the control's frame (x = the puppet's side axis,
 * y up, z = where it faces); §4.6 facing then turns the whole control about the vertical
 * axis through its centre. `tops` are world points, facing and head sway included.
 *
 * Envelope (layout.ts): every pull point stays within MAX_TOP_OFFSET of its rest point in
 * the control's frame (targets are clamped into that ball and points move on straight
 * lines inside it), and moves at most MAX_TOP_SPEED in the world: the local speed cap is
 * MAX_TOP_SPEED − turnSpeed · (farthest reach from the axis), so pulling and turning
 * together cannot exceed it.
 */
import type { Hand, PerformanceEvent } from '../midi/events.ts';
import {
  MAX_TOP_OFFSET,
  MAX_TOP_SPEED,
  MAX_TURN_SPEED,
  STRING_COUNT,
  S_FOOT_L,
  S_FOOT_R,
  S_HAND_L,
  S_HAND_R,
  S_HEAD,
  S_KNEE_L,
  S_KNEE_R,
} from '../physics/layout.ts';
import { BeatTracker, TempoGrid, type BeatClock } from './beat.ts';
import { ChordTracker, QUALITIES, chordDirection, directionAngle, type ChordQuality } from './chords.ts';
import { DEFAULT_GEOMETRY, type MoveGeometry } from './geometry.ts';
import { HandTracker, fixedSplitHand } from './hands.ts';
import { Rng } from './rng.ts';
import { PI, dcos, dsin, wrapAngle } from './trig.ts';

type V3 = readonly [number, number, number];

/** What the mapping needs of a puppet (a PuppetSpec from physics/puppet.ts has it). */
export interface MappingPuppet {
  /** In STRING_NAMES order; restTop is the world top point at rest, facing +z. */
  readonly strings: readonly { readonly restTop: V3 }[];
  readonly controlRest: { readonly pos: V3; readonly quat: readonly [number, number, number, number] };
  /** Standing height, m: the move geometry scales with it. */
  readonly height: number;
}

export interface MappingSettings {
  /** §4.1.2 the split point, MIDI note (60 = middle C); also the reference for §4.2 heights. */
  split: number;
  /** §4.1: follow the two hands across the split instead of splitting at a fixed key. */
  followHands: boolean;
  /** §4.5 amount of head sway, 0..1. */
  sway: number;
  /** §4.3.3 notes of one part struck within this many seconds of its first form a chord. */
  chordWindow: number;
  /** §4.6 turn the puppet by the chord. */
  facing: boolean;
  /** §4.6 fastest turn, rad/s (capped at MAX_TURN_SPEED, and lower if a big puppet needs it). */
  turnSpeed: number;
  /** A note held this long (s) with no other input is taken as stuck and released. */
  stuckTimeout: number;
  /** Record `log` (for the offline trace and tests); off for live sessions. */
  record: boolean;
  /** The geometry of the moves (§4.2–4.5), data. */
  geometry: MoveGeometry;
}

export const DEFAULT_MAPPING_SETTINGS: MappingSettings = {
  split: 60,
  followHands: true,
  sway: 0.5,
  chordWindow: 0.04,
  facing: true,
  turnSpeed: 2,
  stuckTimeout: 30,
  record: false,
  geometry: DEFAULT_GEOMETRY,
};

export interface LoggedNote {
  pitch: number;
  start: number;
  /** −1 while the note still sounds. */
  end: number;
  hand: Hand;
}

export interface LoggedChord {
  start: number;
  /** −1 while it is the current chord. */
  end: number;
  root: number;
  quality: string;
}

export interface MappingLog {
  notes: LoggedNote[];
  chords: LoggedChord[];
  /** True when the log reached MAX_LOG_ENTRIES and stopped growing. */
  truncated: boolean;
}

/** The recording stops at this many entries per list. */
export const MAX_LOG_ENTRIES = 200_000;

const PART_FEET = 0; // §4.1.1 left-hand (low) part
const PART_HANDS = 1; // §4.1.1 right-hand (high) part
const MAX_GESTURES = 128; // ≥ 1 sounding note each, and at most 128 pitches sound
const QUEUE = 512;
/** The head's pull point follows the sway target at most this fast (m/s, at reference height). */
const HEAD_SPEED = 1.5;
/**
 * §4.6 turning: acceleration limit and the gentler planned deceleration (rad/s²), and the
 * gain (1/s) of the last small approach, so tiny corrections are slow, not sudden.
 */
const TURN_ACCEL = 10;
const TURN_DECEL = 6;
const TURN_GAIN = 8;

/** Strings of each part and side (side 0 = the puppet's left). */
const PART_STRINGS: readonly (readonly (readonly number[])[])[] = [
  [
    [S_FOOT_L, S_KNEE_L],
    [S_FOOT_R, S_KNEE_R],
  ],
  [[S_HAND_L], [S_HAND_R]],
];

/**
 * §4.4.1: the deceleration with which a pull point arrives at its target, m/s² (for the
 * reference puppet height). A little over gravity: a limb still flies on a touch past its
 * stopping string (the comic marionette jerk), but a hard low note no longer flings a
 * foot up to the waist, as stopping dead did (measured: 0.84 m lift for a 0.24 m pull).
 */
export const ARRIVE_DECEL = 12;

export class Mapper {
  readonly tops = new Float64Array(STRING_COUNT * 3);
  readonly control = new Float64Array(7);
  readonly log: MappingLog = { notes: [], chords: [], truncated: false };
  /** The hand tracker (§4.1), for drawing the tracked split on the on-screen piano. */
  readonly hands: HandTracker;

  private s: MappingSettings;
  private readonly seed: number;
  private readonly rng: Rng;
  private readonly beatTracker = new BeatTracker();
  private grid: TempoGrid | null = null;
  private readonly chords = new ChordTracker();

  // Geometry, from the puppet.
  private readonly rest = new Float64Array(STRING_COUNT * 3);
  private readonly centre = new Float64Array(3);
  private readonly restQuat = new Float64Array(4);
  /** Sign of the side axis (x) that points to each string's own side, per string. */
  private readonly lateral = new Float64Array(STRING_COUNT);
  private readonly scale: number;
  private readonly reach: number;
  private maxOffset = 0;
  private speedCap = 0;
  private turnCap = 0;

  // Per string: the pull point's offset from rest (control frame), its target, speed, owner.
  private readonly pos = new Float64Array(STRING_COUNT * 3);
  private readonly target = new Float64Array(STRING_COUNT * 3);
  private readonly speed = new Float64Array(STRING_COUNT);
  private readonly owner = new Int16Array(STRING_COUNT);

  // Gestures (§4.3): a single note or a chord of one part, holding the strings it moves.
  private readonly gActive = new Uint8Array(MAX_GESTURES);
  private readonly gPart = new Uint8Array(MAX_GESTURES);
  private readonly gChord = new Uint8Array(MAX_GESTURES);
  private readonly gSide = new Uint8Array(MAX_GESTURES);
  private readonly gLo = new Int16Array(MAX_GESTURES);
  private readonly gHi = new Int16Array(MAX_GESTURES);
  private readonly gCount = new Int16Array(MAX_GESTURES);
  private readonly gSpeed = new Float64Array(MAX_GESTURES);
  private readonly gRelSpeed = new Float64Array(MAX_GESTURES);
  private readonly gSeq = new Float64Array(MAX_GESTURES);
  private readonly gFree = new Int16Array(MAX_GESTURES);
  private gFreeCount = 0;
  private seq = 0;

  // Per part (§4.3.2 alternation, §4.3.3 chord window).
  private readonly lastSide = new Uint8Array(2);
  private readonly sideBefore = new Uint8Array(2);
  private readonly clusterStart = new Float64Array(2);
  private readonly clusterGesture = new Int16Array(2);

  // Per pitch: 0 silent, 1 key down, 2 key up but held by the sustain pedal.
  private readonly nState = new Uint8Array(128);
  private readonly nGesture = new Int16Array(128);
  private readonly nRelSpeed = new Float64Array(128);
  private readonly nHand = new Uint8Array(128);
  private readonly nLog = new Int32Array(128);
  private sounding = 0;
  private pedalDown = false;

  // Time.
  private now = 0;
  private started = false;
  private lastActivity = 0;
  private lastOnset = -1e9;
  private phraseStart = -1e9;
  private readonly queue: (PerformanceEvent | null)[] = new Array<PerformanceEvent | null>(QUEUE).fill(null);
  private qHead = 0;
  private qCount = 0;

  // §4.5 sway and §4.6 facing.
  private swayBeat = 0;
  private swayAmp = 0;
  private theta = 0;
  private omega = 0;
  private thetaTarget = 0;
  private chordLog = -1;

  constructor(spec: MappingPuppet, settings?: Partial<MappingSettings>, seed = 1) {
    this.s = { ...DEFAULT_MAPPING_SETTINGS, ...settings };
    this.seed = seed;
    this.rng = new Rng(seed);
    this.hands = new HandTracker(this.s.split);
    const c = spec.controlRest.pos;
    this.centre[0] = c[0];
    this.centre[1] = c[1];
    this.centre[2] = c[2];
    const q = spec.controlRest.quat;
    for (let k = 0; k < 4; k++) this.restQuat[k] = q[k];
    let reach = 0;
    for (let i = 0; i < STRING_COUNT; i++) {
      const r = spec.strings[i].restTop;
      this.rest[i * 3] = r[0];
      this.rest[i * 3 + 1] = r[1];
      this.rest[i * 3 + 2] = r[2];
      const dx = r[0] - c[0];
      const dz = r[2] - c[2];
      const d = Math.sqrt(dx * dx + dz * dz);
      if (d > reach) reach = d;
    }
    // Which way is "outward" for each side: from the pair's own geometry, not a convention.
    const pairs = [
      [S_HAND_L, S_HAND_R],
      [S_FOOT_L, S_FOOT_R],
      [S_KNEE_L, S_KNEE_R],
    ];
    for (const [l, r] of pairs) {
      const sign = this.rest[l * 3] >= this.rest[r * 3] ? 1 : -1;
      this.lateral[l] = sign;
      this.lateral[r] = -sign;
    }
    this.lateral[S_HEAD] = 1;
    this.scale = spec.height > 0 ? spec.height / this.s.geometry.referenceHeight : 1;
    this.reach = reach;
    this.configure();
    this.reset(0);
    this.started = false;
  }

  /** Current facing, radians about +y in (−π, π] (0 = +z). */
  get facing(): number {
    return wrapAngle(this.theta);
  }

  /** The settings in force (a copy). */
  get settings(): MappingSettings {
    return { ...this.s };
  }

  /** Beats counted by the current beat clock at the current time (§4.5). */
  get beat(): number {
    return this.clock().beatAt(this.now);
  }

  /** The beat period now, s. */
  get beatPeriod(): number {
    return this.clock().periodAt(this.now);
  }

  /** The current chord (§4.6): root 0..11 (−1 before any) and quality. */
  get chord(): { root: number; quality: ChordQuality } {
    return { root: this.chords.root, quality: QUALITIES[this.chords.quality] };
  }

  /** The hand a sounding pitch was given (§4.1), or null if it is silent. */
  handOf(note: number): Hand | null {
    const k = note | 0;
    if (k < 0 || k > 127 || this.nState[k] === 0) return null;
    return this.nHand[k] === PART_HANDS ? 'R' : 'L';
  }

  /** The split the mapping uses now: tracked when following the hands, else the setting. */
  get trackedSplit(): number {
    return this.s.followHands ? this.hands.boundary(this.now) : this.s.split;
  }

  /** Sizes of the internal state, for tests that check it stays bounded. */
  debugCounts(): { queued: number; gestures: number; sounding: number; logNotes: number; logChords: number } {
    return {
      queued: this.qCount,
      gestures: MAX_GESTURES - this.gFreeCount,
      sounding: this.sounding,
      logNotes: this.log.notes.length,
      logChords: this.log.chords.length,
    };
  }

  setSettings(s: Partial<MappingSettings>): void {
    this.s = { ...this.s, ...s };
    this.hands.split = this.s.split;
    this.configure();
    // Geometry or split may have changed: re-aim every held string.
    for (let i = 0; i < STRING_COUNT; i++) {
      const g = this.owner[i];
      if (g >= 0) this.aim(g, i);
    }
    if (!this.s.facing) this.thetaTarget = 0;
    else if (this.chords.root >= 0) this.thetaTarget = directionAngle(chordDirection(this.chords.root, this.chords.quality));
  }

  /**
   * §4.5 for file playback: the tempo map gives the beat. `tempos` in file seconds;
   * `timeOffset` is the clock time of file time 0. null = estimate the beat live.
   */
  setBeatGrid(tempos: readonly { time: number; bpm: number }[] | null, timeOffset = 0): void {
    this.grid = tempos === null ? null : new TempoGrid(tempos, timeOffset);
  }

  /** Everything back to rest at time t, at once (seek, panic); the seed restarts too. */
  reset(t: number): void {
    this.now = t;
    this.started = true;
    this.pos.fill(0);
    this.target.fill(0);
    this.speed.fill(0);
    this.owner.fill(-1);
    this.gActive.fill(0);
    for (let g = 0; g < MAX_GESTURES; g++) this.gFree[g] = MAX_GESTURES - 1 - g;
    this.gFreeCount = MAX_GESTURES;
    this.seq = 0;
    this.lastSide[0] = 1; // so the first single note of each part goes to the left side
    this.lastSide[1] = 1;
    this.clusterGesture[0] = -1;
    this.clusterGesture[1] = -1;
    this.nState.fill(0);
    this.nLog.fill(-1);
    this.sounding = 0;
    this.pedalDown = false;
    this.lastActivity = t;
    this.lastOnset = -1e9;
    this.phraseStart = -1e9;
    this.queue.fill(null);
    this.qHead = 0;
    this.qCount = 0;
    this.rng.reseed(this.seed);
    this.swayBeat = 0;
    this.swayAmp = 0;
    this.theta = 0;
    this.omega = 0;
    this.thetaTarget = 0;
    this.hands.reset();
    this.beatTracker.reset(t);
    this.chords.reset(t);
    this.closeLog(t);
    this.writeOutputs();
  }

  /** End the open log entries at time t (for a trace that ends while notes sound). */
  closeLog(t: number): void {
    for (const n of this.log.notes) if (n.end < 0) n.end = t;
    if (this.chordLog >= 0) this.log.chords[this.chordLog].end = t;
    this.chordLog = -1;
    this.nLog.fill(-1);
  }

  /** An input event (time-ordered). Applied at its time stamp, or now if that has passed. */
  handle(ev: PerformanceEvent): void {
    if (!this.started) {
      this.now = ev.time;
      this.started = true;
    }
    if (!(ev.time > this.now)) {
      this.apply(ev);
      return;
    }
    if (this.qCount === QUEUE) {
      // A flood beyond the queue: apply the oldest early rather than grow.
      const old = this.queue[this.qHead];
      this.queue[this.qHead] = null;
      this.qHead = (this.qHead + 1) % QUEUE;
      this.qCount--;
      if (old) this.apply(old);
    }
    this.queue[(this.qHead + this.qCount) % QUEUE] = ev;
    this.qCount++;
  }

  /** Advance to time t (never backwards), applying queued events at their time stamps. */
  update(t: number): void {
    if (!this.started) {
      this.now = t;
      this.started = true;
    }
    while (this.qCount > 0) {
      const ev = this.queue[this.qHead];
      if (ev === null || ev.time > t) break;
      this.queue[this.qHead] = null;
      this.qHead = (this.qHead + 1) % QUEUE;
      this.qCount--;
      this.advance(ev.time);
      this.apply(ev);
    }
    this.advance(t);
    this.writeOutputs();
  }

  // ---------------------------------------------------------------- configuration

  private configure(): void {
    const s = this.s;
    this.maxOffset = 0.95 * MAX_TOP_OFFSET;
    const limit = 0.98 * MAX_TOP_SPEED;
    const reach = this.reach + this.maxOffset;
    // Turning moves a point at ω·r: keep at least half the speed budget for the strings.
    let turn = s.turnSpeed > 0 ? s.turnSpeed : 0;
    if (turn > MAX_TURN_SPEED) turn = MAX_TURN_SPEED;
    if (reach > 0 && turn * reach > 0.5 * limit) turn = (0.5 * limit) / reach;
    this.turnCap = turn;
    this.speedCap = limit - turn * reach;
  }

  private clock(): BeatClock {
    return this.grid ?? this.beatTracker;
  }

  /** §4.4.1: the speed a key velocity (0..1) gives a pull point, m/s. */
  private strikeSpeed(v: number): number {
    const g = this.s.geometry;
    const x = v < 0 ? 0 : v > 1 ? 1 : v;
    const sp = this.scale * (g.speedMin + (g.speedMax - g.speedMin) * x * x);
    return sp < this.speedCap ? sp : this.speedCap;
  }

  // ---------------------------------------------------------------- events

  private apply(ev: PerformanceEvent): void {
    switch (ev.kind) {
      case 'noteOn':
        this.lastActivity = ev.time;
        this.noteOn(ev.note | 0, ev.velocity, ev.time, ev.hand);
        break;
      case 'noteOff':
        this.lastActivity = ev.time;
        this.noteOff(ev.note | 0, ev.hasReleaseVelocity ? ev.velocity : -1);
        break;
      case 'pedal':
        this.lastActivity = ev.time;
        this.pedalDown = ev.down;
        // §12 (docs): pedal up releases every note it was holding.
        if (!ev.down) for (let k = 0; k < 128; k++) if (this.nState[k] === 2) this.endNote(k);
        break;
      case 'allNotesOff':
        this.releaseAll();
        break;
      default: {
        const _exhaustive: never = ev;
        return _exhaustive;
      }
    }
  }

  private noteOn(p: number, velocity: number, time: number, known: Hand | undefined): void {
    if (p < 0 || p > 127) return;
    if (this.nState[p] !== 0) {
      this.hands.release(p);
      this.endNote(p); // struck again while still sounding: the old note ends here
    }
    // §4.1: a file's track or channel wins; otherwise follow the hands (or split fixed).
    let hand: Hand;
    if (known !== undefined) {
      hand = known;
      this.hands.observe(p, time, hand);
    } else if (this.s.followHands) {
      hand = this.hands.assign(p, time);
    } else {
      hand = fixedSplitHand(p, this.s.split);
      this.hands.observe(p, time, hand);
    }
    const part = hand === 'R' ? PART_HANDS : PART_FEET;
    const sp = this.strikeSpeed(velocity);

    this.beatTracker.onset(time, velocity);
    this.chords.noteOn(p, velocity);
    if (time - this.lastOnset > this.quietTime()) this.phraseStart = time;
    this.lastOnset = time;

    // §4.3.3: a note within the chord window of its part's last single note or chord
    // joins it. The first note has already moved (no waiting: latency matters); the
    // second turns the single into a chord.
    let g = this.clusterGesture[part];
    if (g >= 0 && this.gActive[g] === 1 && time - this.clusterStart[part] <= this.s.chordWindow) {
      this.gCount[g]++;
      if (p < this.gLo[g]) this.gLo[g] = p;
      if (p > this.gHi[g]) this.gHi[g] = p;
      if (sp > this.gSpeed[g]) this.gSpeed[g] = sp;
      if (this.gChord[g] === 0) {
        this.gChord[g] = 1;
        // A chord is not a single note: the alternation (§4.3.2) carries on as before it.
        this.lastSide[part] = this.sideBefore[part];
      }
      // §4.3.3: both hands or both feet at once, to opposite sides.
      for (let sd = 0; sd < 2; sd++) this.take(g, part, sd);
    } else {
      g = this.allocGesture();
      if (g < 0) return;
      // §4.3.2: each single note switches side.
      const side = 1 - this.lastSide[part];
      this.sideBefore[part] = this.lastSide[part];
      this.lastSide[part] = side;
      this.gPart[g] = part;
      this.gChord[g] = 0;
      this.gSide[g] = side;
      this.gLo[g] = p;
      this.gHi[g] = p;
      this.gCount[g] = 1;
      this.gSpeed[g] = sp;
      this.gRelSpeed[g] = sp;
      this.gSeq[g] = ++this.seq;
      this.clusterStart[part] = time;
      this.clusterGesture[part] = g;
      this.take(g, part, side);
    }
    this.nState[p] = 1;
    this.nGesture[p] = g;
    this.nHand[p] = part;
    this.nRelSpeed[p] = -1;
    this.sounding++;
    if (this.s.record) {
      if (this.log.notes.length < MAX_LOG_ENTRIES) {
        this.nLog[p] = this.log.notes.length;
        this.log.notes.push({ pitch: p, start: time, end: -1, hand });
      } else this.log.truncated = true;
    }
  }

  private noteOff(p: number, releaseVelocity: number): void {
    if (p < 0 || p > 127 || this.nState[p] !== 1) return;
    this.hands.release(p);
    // §4.4.2: back at the strike's speed, or at the release's where the keyboard sends one.
    this.nRelSpeed[p] = releaseVelocity >= 0 ? this.strikeSpeed(releaseVelocity) : -1;
    // §12 (docs): a key released under the sustain pedal keeps its string up.
    if (this.pedalDown) this.nState[p] = 2;
    else this.endNote(p);
  }

  private releaseAll(): void {
    for (let k = 0; k < 128; k++) {
      if (this.nState[k] !== 0) {
        this.hands.release(k);
        this.endNote(k);
      }
    }
    this.pedalDown = false;
    this.clusterGesture[0] = -1;
    this.clusterGesture[1] = -1;
  }

  /** A pitch stops sounding: its gesture ends when its last note does. */
  private endNote(p: number): void {
    const g = this.nGesture[p];
    this.nState[p] = 0;
    this.sounding--;
    this.chords.noteOff(p);
    const li = this.nLog[p];
    if (li >= 0) {
      this.log.notes[li].end = this.now;
      this.nLog[p] = -1;
    }
    this.gRelSpeed[g] = this.nRelSpeed[p] >= 0 ? this.nRelSpeed[p] : this.gSpeed[g];
    if (--this.gCount[g] <= 0) this.endGesture(g);
  }

  private endGesture(g: number): void {
    this.gActive[g] = 0;
    this.gFree[this.gFreeCount++] = g;
    const part = this.gPart[g];
    if (this.clusterGesture[part] === g) this.clusterGesture[part] = -1;
    for (let i = 0; i < STRING_COUNT; i++) {
      if (this.owner[i] !== g) continue;
      // The string goes back to the newest gesture still holding its side, else to rest.
      const sd = this.sideOf(part, i);
      let best = -1;
      let bestSeq = -1;
      for (let h = 0; h < MAX_GESTURES; h++) {
        if (this.gActive[h] === 0 || this.gPart[h] !== part) continue;
        if (this.gChord[h] === 0 && this.gSide[h] !== sd) continue;
        if (this.gSeq[h] > bestSeq) {
          bestSeq = this.gSeq[h];
          best = h;
        }
      }
      this.speed[i] = this.gRelSpeed[g];
      this.owner[i] = best;
      if (best >= 0) this.aim(best, i);
      else {
        this.target[i * 3] = 0;
        this.target[i * 3 + 1] = 0;
        this.target[i * 3 + 2] = 0;
      }
    }
  }

  private allocGesture(): number {
    if (this.gFreeCount === 0) return -1;
    const g = this.gFree[--this.gFreeCount];
    this.gActive[g] = 1;
    return g;
  }

  private sideOf(part: number, i: number): number {
    const ss = PART_STRINGS[part];
    for (let sd = 0; sd < 2; sd++) for (let k = 0; k < ss[sd].length; k++) if (ss[sd][k] === i) return sd;
    return 0;
  }

  /** Gesture g takes the strings of one side of its part. */
  private take(g: number, part: number, sd: number): void {
    const ss = PART_STRINGS[part][sd];
    for (let k = 0; k < ss.length; k++) {
      const i = ss[k];
      this.owner[i] = g;
      this.speed[i] = this.gSpeed[g];
      this.aim(g, i);
    }
  }

  /** Write the target of string i for gesture g (control frame, offset from rest). */
  private aim(g: number, i: number): void {
    const geo = this.s.geometry;
    const sc = this.scale;
    const split = this.s.split;
    const chord = this.gChord[g] === 1;
    // §4.3.4: the spread angle grows with the chord's interval (lowest to highest);
    // one octave or more opens to 180°, i.e. each side turns 90° out from the front.
    let sn = 0;
    let cs = 1;
    if (chord) {
      const iv = this.gHi[g] - this.gLo[g];
      const frac = iv >= geo.fullSpreadSemitones ? 1 : iv / geo.fullSpreadSemitones;
      const half = 0.5 * PI * frac;
      sn = dsin(half);
      cs = dcos(half);
    }
    const lat = this.lateral[i];
    let x = 0;
    let y = 0;
    let z = 0;
    if (this.gPart[g] === PART_HANDS) {
      // §4.2: the higher above the split (the chord's top note), the higher the hand.
      const d = this.gHi[g] - split;
      y = geo.handLiftBase + geo.handLiftPerSemitone * (d > 0 ? d : 0);
      if (y > geo.handLiftMax) y = geo.handLiftMax;
      // §4.3.1 forward for a single note; §4.3.3–4 a chord puts both hands on a circle
      // of radius handSpread, each at half the spread angle out from the front.
      if (chord) {
        x = lat * sn * geo.handSpread;
        z = cs * geo.handSpread;
      } else z = geo.handForward;
    } else {
      // §4.2: the lower below the split (the chord's bottom note), the higher the foot.
      const d = split - this.gLo[g];
      const dd = d > 0 ? d : 0;
      if (i === S_KNEE_L || i === S_KNEE_R) {
        // §4.3.1: knee forward …
        y = geo.kneeLiftBase + geo.kneeLiftPerSemitone * dd;
        if (y > geo.kneeLiftMax) y = geo.kneeLiftMax;
        if (chord) {
          x = lat * sn * geo.kneeSpread;
          z = cs * geo.kneeSpread;
        } else z = geo.kneeForward;
      } else {
        // … and foot tip back, so the lifted leg bends at the knee.
        y = geo.footLiftBase + geo.footLiftPerSemitone * dd;
        if (y > geo.footLiftMax) y = geo.footLiftMax;
        if (chord) {
          x = lat * sn * geo.footSpread;
          z = -cs * geo.footSpread;
        } else z = -geo.footBack;
      }
    }
    x *= sc;
    y *= sc;
    z *= sc;
    const n = Math.sqrt(x * x + y * y + z * z);
    if (n > this.maxOffset) {
      const k = this.maxOffset / n;
      x *= k;
      y *= k;
      z *= k;
    }
    this.target[i * 3] = x;
    this.target[i * 3 + 1] = y;
    this.target[i * 3 + 2] = z;
  }

  // ---------------------------------------------------------------- time

  /** Silence longer than this ends a phrase: sway fades out, and in again with the next. */
  private quietTime(): number {
    return 4 * this.clock().periodAt(this.now);
  }

  private advance(t: number): void {
    const dt = t - this.now;
    if (!(dt > 0)) return;
    this.now = t;

    // Stuck notes (docs §12): nothing at all for stuckTimeout while notes sound.
    if (this.sounding > 0 && t - this.lastActivity > this.s.stuckTimeout) this.releaseAll();

    // §4.6: analyse the chord; a new one sets a new direction.
    if (this.chords.advance(t)) {
      const root = this.chords.root;
      const q = this.chords.quality;
      if (this.s.facing) this.thetaTarget = directionAngle(chordDirection(root, q));
      if (this.s.record) {
        if (this.chordLog >= 0) this.log.chords[this.chordLog].end = t;
        if (this.log.chords.length < MAX_LOG_ENTRIES) {
          this.chordLog = this.log.chords.length;
          this.log.chords.push({ start: t, end: -1, root, quality: QUALITIES[q] });
        } else {
          this.chordLog = -1;
          this.log.truncated = true;
        }
      }
    }
    // §4.6: turn toward it along the shorter way, smoothly, never faster than turnCap: the
    // speed that can still stop in time at a gentle deceleration, reached at a bounded
    // acceleration (so the turn starts and ends without a jerk, and arrives exactly).
    let err = wrapAngle(this.thetaTarget - this.theta);
    const cap = this.turnCap;
    const ae = err < 0 ? -err : err;
    let want = Math.sqrt(2 * TURN_DECEL * ae);
    if (want > TURN_GAIN * ae) want = TURN_GAIN * ae + 0.5 * TURN_DECEL * dt;
    if (want > cap) want = cap;
    if (err < 0) want = -want;
    const dw = TURN_ACCEL * dt;
    let w = this.omega;
    if (want > w + dw) w += dw;
    else if (want < w - dw) w -= dw;
    else w = want;
    if (w > cap) w = cap;
    else if (w < -cap) w = -cap;
    // Arrive: when this step would reach or pass the target, land on it.
    if ((err >= 0 && w * dt >= err) || (err <= 0 && w * dt <= err)) {
      const land = err / dt;
      if (land <= cap && land >= -cap) {
        this.theta = this.thetaTarget;
        this.omega = 0;
        err = 0;
      }
    }
    if (err !== 0) {
      this.omega = w;
      this.theta = wrapAngle(this.theta + w * dt);
    }

    // §4.5: the head's pull point sways sideways in time with the beat.
    this.swayTarget(t);

    // §4.4.1: every pull point moves toward its target at its own speed, in a straight line.
    for (let i = 0; i < STRING_COUNT; i++) {
      const o = i * 3;
      const dx = this.target[o] - this.pos[o];
      const dy = this.target[o + 1] - this.pos[o + 1];
      const dz = this.target[o + 2] - this.pos[o + 2];
      const d2 = dx * dx + dy * dy + dz * dz;
      if (d2 === 0) continue;
      let sp = i === S_HEAD ? HEAD_SPEED * this.scale : this.speed[i];
      if (sp > this.speedCap) sp = this.speedCap;
      // Start at the strike's speed (a key is a jerk on the string), but arrive no faster
      // than can stop at ARRIVE_DECEL (see there).
      const brake = Math.sqrt(2 * ARRIVE_DECEL * this.scale * Math.sqrt(d2));
      if (sp > brake) sp = brake;
      const step = sp * dt;
      if (d2 <= step * step) {
        this.pos[o] = this.target[o];
        this.pos[o + 1] = this.target[o + 1];
        this.pos[o + 2] = this.target[o + 2];
      } else {
        const k = step / Math.sqrt(d2);
        this.pos[o] += dx * k;
        this.pos[o + 1] += dy * k;
        this.pos[o + 2] += dz * k;
      }
    }
  }

  /**
   * §4.5: the head string swings to one side on each beat and to the other on the next
   * (a parabola per beat, continuous in position and slope), each swing's size drawn from
   * the seeded generator when the swing starts (at the zero crossing, so no jump).
   */
  private swayTarget(t: number): void {
    const clock = this.clock();
    const b = clock.beatAt(t);
    const k = Math.floor(b + 0.5);
    // Sway only while music plays: fade in over a beat at a phrase's start, out after
    // quietTime of silence.
    const period = clock.periodAt(t);
    const since = (t - this.phraseStart) / period;
    const quiet = (t - this.lastOnset) / period;
    let act = since < 0 ? 0 : since < 1 ? since : 1;
    if (quiet > 6) act = 0;
    else if (quiet > 4) {
      const f = (6 - quiet) * 0.5;
      if (f < act) act = f;
    }
    if (k !== this.swayBeat) {
      this.swayBeat = k;
      // Drawn only for a swing that is seen: the beat goes on counting in silence, and a draw
      // per silent beat made the same phrase sway otherwise after a longer pause.
      if (act > 0) {
        const g = this.s.geometry;
        this.swayAmp = g.swayMinFraction + (1 - g.swayMinFraction) * this.rng.next();
      }
    }
    const u = b - k; // in [−0.5, 0.5): 0 on the beat
    const shape = 1 - 4 * u * u;
    const sign = (k & 1) === 0 ? 1 : -1;
    let sw = this.s.sway;
    sw = sw < 0 ? 0 : sw > 1 ? 1 : sw;
    const x = sign * shape * this.swayAmp * act * sw * this.s.geometry.swayMax * this.scale;
    this.target[S_HEAD * 3] = x;
    this.target[S_HEAD * 3 + 1] = 0;
    this.target[S_HEAD * 3 + 2] = 0;
  }

  private writeOutputs(): void {
    const c = dcos(this.theta);
    const sn = dsin(this.theta);
    const cx = this.centre[0];
    const cy = this.centre[1];
    const cz = this.centre[2];
    for (let i = 0; i < STRING_COUNT; i++) {
      const o = i * 3;
      const x = this.rest[o] + this.pos[o] - cx;
      const y = this.rest[o + 1] + this.pos[o + 1];
      const z = this.rest[o + 2] + this.pos[o + 2] - cz;
      // Rotation about +y by θ: the front (+z) turns toward +x.
      this.tops[o] = cx + c * x + sn * z;
      this.tops[o + 1] = y;
      this.tops[o + 2] = cz - sn * x + c * z;
    }
    const h = 0.5 * this.theta;
    const qy = dsin(h);
    const qw = dcos(h);
    const rx = this.restQuat[0];
    const ry = this.restQuat[1];
    const rz = this.restQuat[2];
    const rw = this.restQuat[3];
    this.control[0] = cx;
    this.control[1] = cy;
    this.control[2] = cz;
    // (0, qy, 0, qw) ⊗ rest
    this.control[3] = qw * rx + qy * rz;
    this.control[4] = qw * ry + qy * rw;
    this.control[5] = qw * rz - qy * rx;
    this.control[6] = qw * rw - qy * ry;
  }
}
