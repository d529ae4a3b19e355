/**
 * The page's side of the simulation worker: starts it, forwards events and settings,
 * keeps the newest pose for the renderer, hands drawn buffers back, and measures
 * latency from an event's time stamp to the first pose (and drawn frame) including it.
 */
import type { PerformanceEvent } from '../midi/events.ts';
import { PH_EVENT_TIME, PH_POSTED_AT, POSE_LENGTH, type BuildName } from '../physics/layout.ts';
import type { DanceSettings } from '../sim/settings.ts';
import type { FromWorker, TempoPoint, ToWorker, WorkerStats } from '../worker/protocol.ts';
import { LatencySampler } from './latency.ts';

export interface SimClientHandlers {
  onReady(build: BuildName, bodyCount: number): void;
  onFault(kind: 'exception' | 'nonFinite', message: string): void;
  onStats?(stats: WorkerStats): void;
}

export class SimClient {
  private readonly worker: Worker;
  /** The newest pose received, not yet handed back. */
  private newest: Float64Array | null = null;
  private lastEventSeen = -1;
  private lastEventDrawn = -1;
  /** Event time stamp → the worker posting the first pose that includes it (the worker's own share). */
  readonly eventToPosted = new LatencySampler();
  /** Event time stamp → that pose arriving on the main thread (adds the wait behind rendering). */
  readonly eventToPose = new LatencySampler();
  readonly eventToFrame = new LatencySampler();
  posesReceived = 0;
  eventsSent = 0;
  stats: WorkerStats | null = null;
  private batch: PerformanceEvent[] = [];
  private flushScheduled = false;

  constructor(settings: DanceSettings, seed: number, private readonly handlers: SimClientHandlers) {
    this.worker = new Worker(new URL('../worker/worker.ts', import.meta.url), { type: 'module', name: 'ayatsuri-sim' });
    this.worker.addEventListener('message', (e: MessageEvent<FromWorker>) => this.receive(e.data));
    this.worker.addEventListener('error', (e) => {
      handlers.onFault('exception', e.message || 'the simulation worker failed to start');
    });
    this.send({ type: 'init', pageTimeOrigin: performance.timeOrigin, settings, seed });
  }

  private send(msg: ToWorker, transfer?: Transferable[]): void {
    this.worker.postMessage(msg, transfer ?? []);
  }

  private receive(msg: FromWorker): void {
    switch (msg.type) {
      case 'pose': {
        const pose = new Float64Array(msg.buffer);
        if (pose.length !== POSE_LENGTH) return;
        this.posesReceived++;
        const ev = pose[PH_EVENT_TIME];
        if (ev > this.lastEventSeen) {
          this.lastEventSeen = ev;
          this.eventToPose.add(performance.now() - ev * 1000);
          this.eventToPosted.add((pose[PH_POSTED_AT] - ev) * 1000);
        }
        if (this.newest !== null) this.giveBack(this.newest);
        this.newest = pose;
        return;
      }
      case 'ready':
        this.handlers.onReady(msg.build, msg.bodyCount);
        return;
      case 'fault':
        this.handlers.onFault(msg.kind, msg.message);
        return;
      case 'stats':
        this.stats = msg.stats;
        this.handlers.onStats?.(msg.stats);
        return;
      default: {
        const _exhaustive: never = msg;
        return _exhaustive;
      }
    }
  }

  private giveBack(pose: Float64Array): void {
    this.send({ type: 'returnPose', buffer: pose.buffer as ArrayBuffer }, [pose.buffer as ArrayBuffer]);
  }

  /**
   * The pose to draw this frame (the newest; stays valid until the next call of
   * `frameDrawn`). Null until the first pose arrives.
   */
  get pose(): Float64Array | null {
    return this.newest;
  }

  /** Call after the frame showing `pose` was rendered. */
  frameDrawn(pose: Float64Array): void {
    const ev = pose[PH_EVENT_TIME];
    if (ev > this.lastEventDrawn) {
      this.lastEventDrawn = ev;
      this.eventToFrame.add(performance.now() - ev * 1000);
    }
  }

  /** Events are batched per task: a chord arrives as one message, a flood as few. */
  sendEvent(ev: PerformanceEvent): void {
    this.batch.push(ev);
    this.eventsSent++;
    if (!this.flushScheduled) {
      this.flushScheduled = true;
      queueMicrotask(this.flushBatch);
    }
  }

  private readonly flushBatch = (): void => {
    this.flushScheduled = false;
    if (this.batch.length === 0) return;
    const events = this.batch;
    this.batch = [];
    this.send({ type: 'events', events });
  };

  setSettings(settings: Partial<DanceSettings>): void {
    this.send({ type: 'settings', settings });
  }

  nudge(body: number, point: readonly [number, number, number], impulse: readonly [number, number, number]): void {
    this.send({ type: 'nudge', body, point, impulse });
  }

  setBeatGrid(tempos: readonly TempoPoint[] | null, offset: number): void {
    this.send({ type: 'beatGrid', tempos, offset });
  }

  flush(time: number): void {
    this.flushBatch(); // events already sent must reach the worker before the flush that may void them
    this.send({ type: 'flush', time });
  }

  /** A piece starts at page time `time`: the dance counts from there (Simulation.anchor). */
  anchor(time: number): void {
    this.flushBatch(); // in order with the piece's first events
    this.send({ type: 'anchor', time });
  }

  injectFault(kind: 'exception' | 'nonFinite'): void {
    this.send({ type: 'injectFault', kind });
  }

  dispose(): void {
    this.worker.terminate();
  }
}
