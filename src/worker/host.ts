/**
 * The simulation worker's behaviour, separate from the worker global so tests can drive
 * it with a fake clock. It owns time for the simulation (DESIGN.md): it advances the
 * fixed-step simulation to "now" on a steady tick and whenever input arrives, and posts
 * the newest pose in a recycled, transferred buffer.
 */
import type { PerformanceEvent } from '../midi/events.ts';
import { POSE_LENGTH, PH_POSTED_AT, PH_SEQ, PH_STEP_US } from '../physics/layout.ts';
import { Simulation } from '../sim/simulation.ts';
import { DEFAULT_SETTINGS, sanitizeSettings } from '../sim/settings.ts';
import type { DanceSettings } from '../sim/settings.ts';
import type { FromWorker, ToWorker, WorkerStats } from './protocol.ts';
import { readToWorker } from './protocol.ts';

export interface HostEnv {
  /** Seconds on the page's clock. */
  now(): number;
  /** Microsecond-ish wall clock for measuring work (may be the same clock). */
  cpuNow(): number;
  post(msg: FromWorker, transfer?: Transferable[]): void;
  schedule(fn: () => void, ms: number): void;
}

/** Steady tick: fast enough that a pose is always fresher than a display frame. */
export const TICK_MS = 4;
export const POSE_POOL_SIZE = 4;
const STATS_EVERY_S = 1;

export class WorkerHost {
  private sim: Simulation | null = null;
  private settings: DanceSettings = { ...DEFAULT_SETTINGS };
  private seed = 1;
  private readonly free: Float64Array[] = [];
  private seq = 0;
  private workUs = 0;
  private workSimTime = 0;
  private stepsInWindow = 0;
  private windowStart = 0;
  private lastStats: WorkerStats = { stepsPerSecond: 0, usPerFrame: 0, queued: 0, dropped: 0 };
  private pendingFault: 'exception' | 'nonFinite' | null = null;
  private lastPostedEventTime = -1;
  private lastPostedSimTime = -1;
  private ticking = false;
  private solverResets = 0;
  private watchedSolver: Simulation['solver'] | null = null;

  constructor(private readonly env: HostEnv) {
    for (let i = 0; i < POSE_POOL_SIZE; i++) this.free.push(new Float64Array(POSE_LENGTH));
  }

  get simulation(): Simulation | null {
    return this.sim;
  }

  get stats(): WorkerStats {
    return this.lastStats;
  }

  handleMessage(data: unknown): void {
    // Unknown messages, and known ones whose payload is malformed, are ignored (STYLE.md):
    // a bad message must not throw inside dispatch, where it would reset the puppet.
    const msg = readToWorker(data);
    if (msg === null) return;
    try {
      this.dispatch(msg);
    } catch (err) {
      this.recover('exception', err);
    }
  }

  private dispatch(msg: ToWorker): void {
    switch (msg.type) {
      case 'init': {
        this.settings = sanitizeSettings(msg.settings).settings;
        this.seed = msg.seed | 0;
        this.start();
        return;
      }
      case 'events': {
        const sim = this.sim;
        if (sim === null) return;
        const evs: readonly PerformanceEvent[] = msg.events;
        for (let i = 0; i < evs.length; i++) sim.push(evs[i]);
        // Input is answered at once, not on the next tick: the latency budget is 5 ms.
        this.tick(false);
        return;
      }
      case 'settings': {
        this.settings = sanitizeSettings(msg.settings, this.settings).settings;
        this.sim?.setSettings(this.settings);
        this.announce();
        return;
      }
      case 'build': {
        this.settings = sanitizeSettings({ build: msg.build }, this.settings).settings;
        this.sim?.setSettings(this.settings);
        this.announce();
        return;
      }
      case 'nudge':
        this.sim?.nudge(msg.body, msg.point, msg.impulse);
        return;
      case 'beatGrid':
        this.sim?.setBeatGrid(msg.tempos, msg.offset);
        return;
      case 'flush':
        this.sim?.flush(msg.time);
        return;
      case 'anchor':
        this.sim?.anchor(msg.time);
        return;
      case 'returnPose':
        if (msg.buffer.byteLength === POSE_LENGTH * 8 && this.free.length < POSE_POOL_SIZE) {
          this.free.push(new Float64Array(msg.buffer));
        }
        return;
      case 'injectFault':
        this.pendingFault = msg.kind;
        return;
      default: {
        const _exhaustive: never = msg;
        return _exhaustive;
      }
    }
  }

  private start(): void {
    const now = this.env.now();
    this.sim = new Simulation({ settings: this.settings, seed: this.seed, startTime: now });
    this.windowStart = now;
    this.announce();
    if (!this.ticking) {
      this.ticking = true;
      this.loop();
    }
  }

  private announce(): void {
    if (this.sim === null) return;
    this.env.post({ type: 'ready', build: this.sim.build, bodyCount: this.sim.spec.bodies.length });
  }

  private readonly loop = (): void => {
    try {
      this.tick(true);
    } catch (err) {
      this.recover('exception', err);
    }
    this.env.schedule(this.loop, TICK_MS);
  };

  /** Advance to now and post the newest pose. */
  tick(fromLoop: boolean): void {
    const sim = this.sim;
    if (sim === null) return;
    if (this.pendingFault === 'exception') {
      this.pendingFault = null;
      throw new Error('injected fault (diagnostics)');
    }
    const now = this.env.now();
    const t0 = this.env.cpuNow();
    const simBefore = sim.time;
    const steps = sim.advanceTo(now);
    const t1 = this.env.cpuNow();
    if (this.pendingFault === 'nonFinite') {
      this.pendingFault = null;
      sim.solver.pos[0] = NaN; // as if the step had produced it
    }
    if (sim.solver !== this.watchedSolver) {
      // A new puppet (build switch, recovery): start counting its resets afresh.
      this.watchedSolver = sim.solver;
      this.solverResets = sim.solver.nonFiniteResets;
    }
    if (sim.solver.nonFiniteResets !== this.solverResets) {
      // The solver caught a non-finite state itself and reset the puppet: say so.
      this.solverResets = sim.solver.nonFiniteResets;
      this.env.post({ type: 'fault', kind: 'nonFinite', message: 'the solver reset a non-finite state' });
    }
    if (!sim.isFinite()) {
      this.recover('nonFinite', new Error('the puppet’s state became non-finite'));
      return;
    }
    this.workUs += (t1 - t0) * 1000;
    this.workSimTime += sim.time - simBefore;
    this.stepsInWindow += steps;
    if (fromLoop && now - this.windowStart >= STATS_EVERY_S) this.postStats(now);
    const fresh = sim.time !== this.lastPostedSimTime || sim.lastEventTime !== this.lastPostedEventTime;
    if (fresh) this.postPose(sim, (t1 - t0) * 1000);
  }

  private postPose(sim: Simulation, stepUs: number): void {
    const pose = this.free.pop();
    if (pose === undefined) return; // the page holds every buffer: skip, a newer pose follows
    sim.writePose(pose);
    pose[PH_SEQ] = this.seq++ % 16777216;
    pose[PH_STEP_US] = stepUs;
    pose[PH_POSTED_AT] = this.env.now();
    this.lastPostedSimTime = sim.time;
    this.lastPostedEventTime = sim.lastEventTime;
    this.env.post({ type: 'pose', buffer: pose.buffer as ArrayBuffer }, [pose.buffer as ArrayBuffer]);
  }

  private postStats(now: number): void {
    const sim = this.sim;
    const elapsed = now - this.windowStart;
    this.lastStats = {
      stepsPerSecond: elapsed > 0 ? this.stepsInWindow / elapsed : 0,
      usPerFrame: this.workSimTime > 0 ? (this.workUs / this.workSimTime) / 60 : 0,
      queued: sim?.queue.length ?? 0,
      dropped: sim?.queue.overflowed ?? 0,
    };
    this.windowStart = now;
    this.stepsInWindow = 0;
    this.workUs = 0;
    this.workSimTime = 0;
    this.env.post({ type: 'stats', stats: this.lastStats });
  }

  /** §7 of the foundation issue: report in a short message and restart the puppet. */
  private recover(kind: 'exception' | 'nonFinite', err: unknown): void {
    const message = err instanceof Error ? err.message : String(err);
    this.env.post({ type: 'fault', kind, message });
    this.pendingFault = null;
    try {
      if (this.sim === null) this.start();
      else this.sim.rebuild();
      this.announce();
    } catch (again) {
      this.env.post({ type: 'fault', kind: 'exception', message: String(again) });
    }
  }
}
