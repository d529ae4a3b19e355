/**
 * Performance → pose, as one pure, deterministic pipeline: the event queue, the §4
 * mapping and the §3 solver advanced on a fixed timestep. The worker drives it with the
 * page's clock; the offline CLI (`trace`) drives it with frame times; tests drive it by
 * hand. Same events in, same poses out, in the browser and in Node.
 */
import { noteOff, type EventSource, type NoteOnEvent, type PedalEvent, type PerformanceEvent } from '../midi/events.ts';
import { Mapper } from '../mapping/mapper.ts';
import type { MappingSettings } from '../mapping/mapper.ts';
import {
  PH_BODY_COUNT,
  PH_EVENT_TIME,
  PH_FACING,
  PH_SIM_TIME,
  PH_SPLIT,
  POSE_CONTROL_OFFSET,
  POSE_CONTROL_STRIDE,
  STRING_COUNT,
  type BuildName,
} from '../physics/layout.ts';
import { buildPuppet } from '../physics/puppet.ts';
import type { PuppetSpec } from '../physics/puppet.ts';
import { Solver } from '../physics/solver.ts';
import type { SolverParams } from '../physics/solver.ts';
import { EventQueue } from './queue.ts';
import type { DanceSettings } from './settings.ts';
import { DEFAULT_SETTINGS, settleToDamping, stiffnessToCompliance } from './settings.ts';

/** Longest stretch of simulated time one call may catch up; beyond it time is skipped (a stalled tab must not spiral). */
export const MAX_CATCH_UP_S = 0.25;

/**
 * The mapping's clock is seconds since the anchor, rounded to 2⁻²⁰ s (about 1 µs): a time
 * written as page seconds carries rounding that depends on how long the page has been open
 * (the same note 1000 s into a page differs in its last bits), and the puppet, a chaotic
 * pendulum, grows such bits into a different dance. Rounded, the same performance gives the
 * same numbers in every run (docs/mapping.md "Determinism").
 */
const TIME_GRAIN = 2 ** 20;

/** Steps that bring a new puppet exactly to rest (it takes fewer than 50; measured). */
const SETTLE_STEPS = 120;

export function mappingSettingsOf(s: DanceSettings): Partial<MappingSettings> {
  return { split: s.split, followHands: s.followHands, sway: s.sway };
}

export function solverParamsOf(s: DanceSettings): Partial<SolverParams> {
  return { compliance: stiffnessToCompliance(s.stiffness), damping: settleToDamping(s.settle) };
}

export interface SimulationOptions {
  readonly settings?: DanceSettings;
  readonly seed?: number;
  /** Simulated time at which the puppet starts, seconds. */
  readonly startTime?: number;
  /** Record the mapping's decisions (notes with hands, chords) for traces. */
  readonly record?: boolean;
}

/** Who holds a key down (Simulation.holders). */
const HOLD_PIECE = 1;
const HOLD_LIVE = 2;
const holdOf = (source: EventSource): number => (source === 'file' ? HOLD_PIECE : HOLD_LIVE);

export class Simulation {
  spec: PuppetSpec;
  solver: Solver;
  mapper: Mapper;
  readonly queue = new EventQueue();
  private settings: DanceSettings;
  private readonly seed: number;
  private readonly record: boolean;
  /** Page time the step count and the mapping's clock count from (anchor()). */
  private originTime: number;
  /** Whole steps since the anchor (negative just after an anchor ahead of the simulation). */
  private n = 0;
  /** The mapper is reset when the steps reach the anchor (it was set ahead of them). */
  private resetAtAnchor = false;
  /** The note-on of each note sounding now (its key held, or let go under the pedal; null: silent), and the pedal's down event while it is down. */
  private readonly held: (NoteOnEvent | null)[] = new Array<NoteOnEvent | null>(128).fill(null);
  private pedal: PedalEvent | null = null;
  /** 1 where a held note's key is up and the pedal holds it. */
  private readonly sustained = new Uint8Array(128);
  /**
   * Per pitch, who holds the key down: HOLD_PIECE, HOLD_LIVE, or both. The mapper knows a key
   * by its pitch, so a key struck by both the piece and the player is let go in the dance
   * when the last of them lets go (App merges the live sources among themselves).
   */
  private readonly holders = new Uint8Array(128);
  /** Page times of the piece's cuts still ahead (flush), earliest first. */
  private readonly cuts = new Float64Array(8);
  private cutCount = 0;
  /** Time stamp of the newest event applied (-1 before any). */
  lastEventTime = -1;
  /** The piece's tempo map for the beat (§4.5), kept so a new puppet's mapper gets it too. */
  private beatGrid: { readonly tempos: readonly { time: number; bpm: number }[] | null; readonly offset: number } = { tempos: null, offset: 0 };
  /** Steps skipped because a call asked to catch up more than MAX_CATCH_UP_S. */
  skippedTime = 0;
  steps = 0;

  constructor(options: SimulationOptions = {}) {
    this.settings = { ...(options.settings ?? DEFAULT_SETTINGS) };
    this.seed = options.seed ?? 1;
    this.record = options.record ?? false;
    this.originTime = options.startTime ?? 0;
    this.spec = buildPuppet(this.settings.build);
    this.solver = new Solver(this.spec, solverParamsOf(this.settings));
    this.mapper = this.makeMapper();
    this.mapper.update(0);
    this.settleAtRest();
  }

  /**
   * A new puppet is built a hair (10⁻⁶ m) off its resting pose and reaches it exactly within
   * a few dozen steps, after which a step changes nothing. It is stepped there before it is
   * shown, so every puppet starts from the same numbers: otherwise a puppet that waited half
   * a second before the music and one that did not would start 10⁻¹⁶ m apart, which the
   * chaotic swing grows into a different dance within seconds. No time passes.
   */
  private settleAtRest(): void {
    const solver = this.solver;
    const tops = solver.tops;
    const src = this.mapper.tops;
    for (let i = 0; i < STRING_COUNT * 3; i++) tops[i] = src[i];
    for (let k = 0; k < SETTLE_STEPS; k++) solver.step();
  }

  /** Simulated time reached, seconds on the page clock: the anchor plus whole steps. */
  get time(): number {
    return this.originTime + this.n * this.solver.dt;
  }

  /** The page time the mapping's clock counts from (its log's times are relative to it). */
  get origin(): number {
    return this.originTime;
  }

  /** Page time `t` on the mapping's clock: seconds since the anchor, rounded (TIME_GRAIN). */
  private clockOf(t: number): number {
    return Math.round((t - this.originTime) * TIME_GRAIN) / TIME_GRAIN;
  }

  /** `ev` as the mapper sees it: its time on the mapping's clock. */
  private mapped<E extends PerformanceEvent>(ev: E): E {
    return { ...ev, time: this.clockOf(ev.time) };
  }

  /**
   * A piece starts (play, or a seek) at page time `t`: the steps and the mapping's clock count
   * from there, and the mapping starts afresh at it. So the dance of a piece depends on the
   * piece and where it starts, not on when: in the worker, whenever the page was opened, and
   * in the CLI, which starts its clock at 0. The simulation's time moves on to the next step
   * of the new count (less than one step), never back.
   */
  anchor(t: number): void {
    if (!Number.isFinite(t)) return;
    const dt = this.solver.dt;
    const now = this.time;
    this.n = Math.ceil((now - t) / dt - 1e-9);
    this.originTime = t;
    this.mapper.setBeatGrid(this.beatGrid.tempos, this.gridOffset());
    if (this.n >= 0) this.startAfresh();
    else this.resetAtAnchor = true;
  }

  /**
   * The mapping afresh at the anchor, but for what is held now: a live key held down when Play
   * is pressed, or struck in the moment between a seek and the piece's start, stays held in
   * the dance (the piece's own notes were let go by the flush before).
   */
  private startAfresh(): void {
    this.resetAtAnchor = false;
    this.mapper.reset(0);
    this.replayHeld();
  }

  /** The beat grid's offset on the mapping's clock. */
  private gridOffset(): number {
    return this.clockOf(this.beatGrid.offset);
  }

  private makeMapper(): Mapper {
    return new Mapper(this.spec, { ...mappingSettingsOf(this.settings), record: this.record }, this.seed);
  }

  get dt(): number {
    return this.solver.dt;
  }

  get build(): BuildName {
    return this.settings.build;
  }

  /** File playback: the tempo map the head string's beat follows (§4.5); null: estimate it live. */
  setBeatGrid(tempos: readonly { time: number; bpm: number }[] | null, offset: number): void {
    this.beatGrid = { tempos, offset };
    this.mapper.setBeatGrid(tempos, this.gridOffset());
  }

  /** Queue an event; it takes effect when the simulation reaches its time (at once if that has passed). */
  push(ev: PerformanceEvent): void {
    // A time that is not a number would wait in the queue for ever, and every event behind it.
    if (!Number.isFinite(ev.time)) return;
    // Already due (live input always is): apply now; anything still queued is later than it.
    if (ev.time <= this.time) {
      this.apply(ev);
      return;
    }
    const evicted = this.queue.push(ev);
    if (evicted !== undefined) this.apply(evicted);
  }

  private apply(ev: PerformanceEvent): void {
    if (ev.time > this.lastEventTime) this.lastEventTime = ev.time;
    if (ev.kind === 'allNotesOff' && ev.source === 'file') {
      // The piece's seek or end: its notes go, not what the player holds.
      this.forgetPiece();
      return;
    }
    if (ev.kind === 'noteOff') {
      this.holders[ev.note] &= ~holdOf(ev.source);
      if (this.holders[ev.note] !== 0) return; // the other still holds the key down
    } else if (ev.kind === 'noteOn') this.holders[ev.note] |= holdOf(ev.source);
    this.mapper.handle(this.mapped(ev));
    // The notes sounding now, so a new puppet (a build switch) takes them over: keys held, and
    // keys let go under the pedal, as the mapper keeps them (§4: a sustained note still holds).
    if (ev.kind === 'noteOn') {
      this.held[ev.note] = ev;
      this.sustained[ev.note] = 0;
    } else if (ev.kind === 'noteOff') {
      if (this.pedal !== null && this.held[ev.note] !== null) this.sustained[ev.note] = 1;
      else this.held[ev.note] = null;
    } else if (ev.kind === 'pedal') {
      if (ev.down) this.pedal = ev;
      else this.pedalLifted();
    } else if (ev.kind === 'allNotesOff') {
      // A live panic: the mapper lets go of everything, the pedal included.
      this.nothingHeld();
    }
  }

  /**
   * Advance on the fixed step until simulated time reaches `t` (it may run up to one step,
   * 1/480 s, ahead). Reaching rather than stopping short means an event stamped at or
   * before `t` is always applied by the time this returns, so the pose posted right after
   * includes it (the event → pose latency budget is 5 ms). Returns the steps taken.
   */
  advanceTo(t: number): number {
    const dt = this.solver.dt;
    if (t - this.time > MAX_CATCH_UP_S) {
      // Whole steps skipped, so the count (and the mapping's clock) stays on its grid.
      const skip = Math.floor((t - this.time - MAX_CATCH_UP_S) / dt);
      this.skippedTime += skip * dt;
      this.n += skip;
    }
    let taken = 0;
    const solver = this.solver;
    const tops = solver.tops;
    while (this.time < t) {
      const k = this.n + 1;
      const next = k * dt; // on the mapping's clock
      if (this.resetAtAnchor && k >= 0) this.startAfresh();
      for (;;) {
        // A cut and the events up to it in time order (a cut before events at its own time:
        // those are the new path's, struck after the piece's notes end).
        const evT = this.queue.length > 0 ? this.queue.peekTime() : Infinity;
        if (this.cutCount > 0 && this.clockOf(this.cuts[0]) <= next && this.cuts[0] <= evT) {
          this.shiftCut();
          this.forgetPiece();
        } else if (evT !== Infinity && this.clockOf(evT) <= next) this.apply(this.queue.shift() as PerformanceEvent);
        else break;
      }
      const mapper = this.mapper;
      mapper.update(next);
      const src = mapper.tops;
      for (let i = 0; i < STRING_COUNT * 3; i++) tops[i] = src[i];
      solver.step();
      this.n = k;
      taken++;
    }
    this.steps += taken;
    return taken;
  }

  /** Fill a pose frame (layout.ts) with the current state. */
  writePose(out: Float64Array): void {
    this.solver.writePose(out);
    out[PH_SIM_TIME] = this.time;
    out[PH_BODY_COUNT] = this.spec.bodies.length;
    out[PH_FACING] = this.mapper.facing;
    out[PH_EVENT_TIME] = this.lastEventTime;
    out[PH_SPLIT] = this.mapper.trackedSplit;
    const c = this.mapper.control;
    for (let i = 0; i < POSE_CONTROL_STRIDE; i++) out[POSE_CONTROL_OFFSET + i] = c[i];
  }

  isFinite(): boolean {
    if (!this.solver.isFinite()) return false;
    const tops = this.mapper.tops;
    for (let i = 0; i < tops.length; i++) if (!Number.isFinite(tops[i])) return false;
    return true;
  }

  setSettings(s: Partial<DanceSettings>): void {
    const buildChanged = s.build !== undefined && s.build !== this.settings.build;
    this.settings = { ...this.settings, ...s };
    if (buildChanged) {
      this.rebuild();
      this.replayHeld();
      return;
    }
    this.mapper.setSettings(mappingSettingsOf(this.settings));
    this.solver.setParams(solverParamsOf(this.settings));
  }

  /** A new puppet (build switch or recovery after a fault): rest pose, strings at rest. */
  rebuild(): void {
    this.spec = buildPuppet(this.settings.build);
    this.solver = new Solver(this.spec, solverParamsOf(this.settings));
    this.mapper = this.makeMapper();
    // The piece plays on: its beat must not fall back to a live estimate (Player sends the
    // grid only when the tempo or the offset changes).
    this.mapper.setBeatGrid(this.beatGrid.tempos, this.gridOffset());
    this.mapper.update(this.n * this.solver.dt);
    this.settleAtRest();
  }

  /**
   * The notes sounding (and the pedal) struck again on the new puppet, now, in the order they
   * were struck, and those the pedal held let go again under it: switching the build while a
   * chord is held keeps its limbs up, as the keys still light on the piano (the new mapper knew
   * nothing of them).
   */
  private replayHeld(): void {
    const held: NoteOnEvent[] = [];
    for (const e of this.held) if (e !== null) held.push(e);
    held.sort((a, b) => a.time - b.time);
    const t = this.n * this.solver.dt; // now, on the mapping's clock
    if (this.pedal !== null) this.mapper.handle({ ...this.pedal, time: t });
    for (const e of held) this.mapper.handle({ ...e, time: t });
    // Keys already let go under the pedal: released again, so the pedal holds them as before.
    for (const e of held) {
      if (this.sustained[e.note] !== 0) this.mapper.handle(noteOff(t, e.note, e.source, e.channel));
    }
  }

  /**
   * A piece's future is void after `time` (the player paused, sought, looped or loaded
   * another): its waiting events are dropped and its notes let go. What the live player
   * holds (keys, pedal) and plays meanwhile is kept, so pressing Space while holding a chord
   * does not drop it.
   */
  flush(time: number): void {
    this.queue.dropFileAfter(time);
    // The cut is heard at `time`, usually a little ahead (the output's latency): the piece's
    // notes before it are still applied, then its notes end there, in time order with the
    // queue. Ending them when the message came applied those notes to the fresh mapping, so
    // the dance after a pause depended on when the message arrived.
    if (!(time > this.time)) {
      this.forgetPiece();
      return;
    }
    if (this.cutCount === this.cuts.length) {
      this.shiftCut();
      this.forgetPiece();
    }
    let i = this.cutCount++;
    while (i > 0 && this.cuts[i - 1] > time) {
      this.cuts[i] = this.cuts[i - 1];
      i--;
    }
    this.cuts[i] = time;
  }

  /** The pedal came up: the keys it alone was holding are silent now. */
  private pedalLifted(): void {
    this.pedal = null;
    for (let k = 0; k < 128; k++) {
      if (this.sustained[k] === 0) continue;
      this.sustained[k] = 0;
      this.held[k] = null;
    }
  }

  /** Nothing sounds any more: no key held, none sustained, no pedal. */
  private nothingHeld(): void {
    this.held.fill(null);
    this.sustained.fill(0);
    this.holders.fill(0);
    this.pedal = null;
  }

  private shiftCut(): void {
    for (let i = 1; i < this.cutCount; i++) this.cuts[i - 1] = this.cuts[i];
    this.cutCount--;
  }

  /**
   * The piece's notes and pedal end now. With nothing live sounding, the mapping starts
   * afresh, as it always did (the dance after a pause or seek depends on the piece only).
   * With the player holding keys or the pedal, the mapping is not reset, which would drop
   * their strings to rest for a moment: the piece's keys are let go in it one by one.
   */
  private forgetPiece(): void {
    let live = this.pedal !== null && this.pedal.source !== 'file';
    for (let k = 0; k < 128 && !live; k++) {
      const e = this.held[k];
      if (e !== null && e.source !== 'file') live = true;
      else if ((this.holders[k] & HOLD_LIVE) !== 0) live = true;
    }
    const t = this.n * this.solver.dt; // now, on the mapping's clock
    if (!live) {
      this.nothingHeld();
      this.mapper.reset(t);
      return;
    }
    if (this.pedal !== null && this.pedal.source === 'file') {
      // Its pedal lifts (the mapper lets go of the keys it held), and so do they here.
      this.mapper.handle({ ...this.pedal, time: t, down: false });
      this.pedalLifted();
    }
    for (let k = 0; k < 128; k++) {
      if ((this.holders[k] & HOLD_PIECE) === 0) continue;
      this.holders[k] &= ~HOLD_PIECE;
      if (this.holders[k] !== 0) continue; // the player holds it too
      const e = this.held[k];
      this.mapper.handle(noteOff(t, k, 'file', e?.channel ?? 0));
      if (this.pedal !== null && e !== null) this.sustained[k] = 1; // the player's pedal holds it
      else this.held[k] = null;
    }
  }

  nudge(body: number, point: ArrayLike<number>, impulse: ArrayLike<number>): void {
    if (body >= 0 && body < this.spec.bodies.length) this.solver.applyImpulse(body, point, impulse);
  }
}
