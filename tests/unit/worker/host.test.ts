import { describe, expect, it } from 'vitest';
import { noteOff, noteOn } from '../../../src/midi/events.ts';
import { PH_BODY_COUNT, PH_EVENT_TIME, POSE_LENGTH } from '../../../src/physics/layout.ts';
import { DEFAULT_SETTINGS } from '../../../src/sim/settings.ts';
import { POSE_POOL_SIZE, WorkerHost } from '../../../src/worker/host.ts';
import { readEvent, type FromWorker } from '../../../src/worker/protocol.ts';

function fakeWorld() {
  let now = 10;
  const posted: { msg: FromWorker; transfer: Transferable[] }[] = [];
  const scheduled: (() => void)[] = [];
  const host = new WorkerHost({
    now: () => now,
    cpuNow: () => now * 1000,
    post: (msg, transfer) => posted.push({ msg, transfer: transfer ?? [] }),
    schedule: (fn) => scheduled.push(fn),
  });
  return {
    host,
    posted,
    advance(dt: number) {
      now += dt;
      const fns = scheduled.splice(0);
      for (const f of fns) f();
    },
    of<T extends FromWorker['type']>(type: T) {
      return posted.filter((p) => p.msg.type === type).map((p) => p.msg as Extract<FromWorker, { type: T }>);
    },
  };
}

const init = { type: 'init', pageTimeOrigin: 0, settings: DEFAULT_SETTINGS, seed: 1 } as const;

describe('WorkerHost (the worker behind its typed protocol)', () => {
  it('announces the puppet and posts poses in transferred buffers as time passes', () => {
    const w = fakeWorld();
    w.host.handleMessage(init);
    expect(w.of('ready')[0]).toEqual({ type: 'ready', build: 'female', bodyCount: 12 });
    w.advance(0.02);
    const poses = w.posted.filter((p) => p.msg.type === 'pose');
    expect(poses.length).toBeGreaterThan(0);
    const first = poses[0];
    expect(first.transfer.length).toBe(1);
    const pose = new Float64Array((first.msg as { buffer: ArrayBuffer }).buffer);
    expect(pose.length).toBe(POSE_LENGTH);
    expect(pose[PH_BODY_COUNT]).toBe(12);
  });

  it('recycles buffers: with none given back it stops posting, and resumes when one returns', () => {
    const w = fakeWorld();
    w.host.handleMessage(init);
    for (let i = 0; i < 20; i++) w.advance(0.01);
    const sent = w.of('pose');
    expect(sent.length).toBe(POSE_POOL_SIZE);
    w.host.handleMessage({ type: 'returnPose', buffer: sent[0].buffer });
    w.advance(0.01);
    expect(w.of('pose').length).toBe(POSE_POOL_SIZE + 1);
    expect(w.of('pose')[POSE_POOL_SIZE].buffer).toBe(sent[0].buffer);
  });

  it('answers an event at once with a pose that includes it', () => {
    const w = fakeWorld();
    w.host.handleMessage(init);
    w.advance(0.01);
    for (const p of w.of('pose')) w.host.handleMessage({ type: 'returnPose', buffer: p.buffer });
    const n = w.of('pose').length;
    w.host.handleMessage({ type: 'events', events: [noteOn(10.009, 80, 100, 'midi')] });
    const after = w.of('pose');
    expect(after.length).toBe(n + 1);
    expect(new Float64Array(after[n].buffer)[PH_EVENT_TIME]).toBeCloseTo(10.009, 9);
  });

  it('reports an exception, restarts the puppet and keeps posting', () => {
    const w = fakeWorld();
    w.host.handleMessage(init);
    w.advance(0.01);
    w.host.handleMessage({ type: 'injectFault', kind: 'exception' });
    w.advance(0.01);
    expect(w.of('fault')).toEqual([{ type: 'fault', kind: 'exception', message: 'injected fault (diagnostics)' }]);
    for (const p of w.of('pose')) w.host.handleMessage({ type: 'returnPose', buffer: p.buffer });
    const n = w.of('pose').length;
    w.advance(0.01);
    expect(w.of('pose').length).toBeGreaterThan(n);
  });

  it('reports a non-finite state and restarts from the rest pose', () => {
    const w = fakeWorld();
    w.host.handleMessage(init);
    w.advance(0.01);
    w.host.handleMessage({ type: 'injectFault', kind: 'nonFinite' });
    w.advance(0.01);
    expect(w.of('fault').map((f) => f.kind)).toEqual(['nonFinite']);
    expect(w.host.simulation!.isFinite()).toBe(true);
  });

  it('ignores unknown and malformed messages', () => {
    const w = fakeWorld();
    w.host.handleMessage(init);
    const n = w.posted.length;
    w.host.handleMessage({ type: 'launchMissiles' });
    w.host.handleMessage(null);
    w.host.handleMessage('init');
    expect(w.posted.length).toBe(n);
  });

  it('ignores a known message with a malformed payload: no fault, no new puppet, the dance goes on', () => {
    const w = fakeWorld();
    w.host.handleMessage(init);
    w.advance(0.01);
    const sim = w.host.simulation;
    const ready = w.of('ready').length;
    for (const bad of [
      { type: 'events', events: null },
      { type: 'events', events: 'C4' },
      { type: 'returnPose', buffer: null },
      { type: 'nudge' },
      { type: 'nudge', body: 1, point: [0, NaN, 0], impulse: [0, 1, 0] },
      { type: 'beatGrid', tempos: null, offset: NaN },
      { type: 'beatGrid', tempos: [{ time: 0, bpm: 0 }], offset: 0 },
      { type: 'flush', time: NaN },
      { type: 'anchor', time: NaN },
      { type: 'settings', settings: null },
      { type: 'init', pageTimeOrigin: NaN, settings: DEFAULT_SETTINGS, seed: 1 },
    ]) w.host.handleMessage(bad);
    w.advance(0.01);
    expect(w.of('fault')).toEqual([]);
    expect(w.of('ready').length, 'no rebuild').toBe(ready);
    expect(w.host.simulation, 'the same puppet').toBe(sim);
  });

  it('drops an event whose time is not a number, so the notes after it still play (it held the queue for good)', () => {
    const w = fakeWorld();
    w.host.handleMessage(init);
    const sim = w.host.simulation!;
    w.host.handleMessage({
      type: 'events',
      events: [noteOn(10.1, 80, 100, 'file'), { kind: 'pedal', time: NaN, down: true, channel: 0, source: 'file' }, noteOff(10.3, 80, 'file'), noteOn(10.5, 84, 100, 'file'), null, { kind: 'noteOn', time: 10.6, note: 300, velocity: 1, rawVelocity: 127, channel: 0, source: 'file' }],
    });
    for (let i = 0; i < 200; i++) {
      w.advance(0.004);
      for (const p of w.of('pose')) w.host.handleMessage({ type: 'returnPose', buffer: p.buffer });
      w.posted.length = 0;
    }
    expect(sim.queue.length, 'nothing left waiting').toBe(0);
    expect(sim.lastEventTime, 'the last good note was applied').toBeCloseTo(10.5, 9);
  });

  it('holds a velocity of Infinity to the loudest, so the chord after it still turns the puppet as played (§4.6)', () => {
    const facingAfter = (loud: number): number => {
      const w = fakeWorld();
      w.host.handleMessage(init);
      const sim = w.host.simulation!;
      // One loud C4, then a G major chord held: the harmony turns the puppet.
      const evs: unknown[] = [{ kind: 'noteOn', time: 10.05, note: 60, velocity: loud, rawVelocity: loud, channel: 0, source: 'midi' }, noteOff(10.2, 60, 'midi')];
      for (const n of [55, 59, 62, 67]) evs.push(noteOn(10.4, n, 90, 'midi'));
      w.host.handleMessage({ type: 'events', events: evs });
      for (let i = 0; i < 500; i++) {
        w.advance(0.004);
        for (const p of w.of('pose')) w.host.handleMessage({ type: 'returnPose', buffer: p.buffer });
        w.posted.length = 0;
      }
      expect(sim.isFinite()).toBe(true);
      return sim.mapper.facing;
    };
    expect(readEvent({ kind: 'noteOn', time: 1, note: 60, velocity: Infinity, rawVelocity: Infinity, channel: 0, source: 'midi' }), 'read as the loudest').toEqual(noteOn(1, 60, 127, 'midi'));
    const loudest = facingAfter(127);
    expect(Math.abs(loudest), 'the chord turned the puppet').toBeGreaterThan(0.1);
    expect(facingAfter(Infinity)).toBe(loudest);
  });

  it('counts the dance from the piece\'s start when the page says a piece starts (anchor)', () => {
    const w = fakeWorld();
    w.host.handleMessage(init);
    w.advance(0.5);
    w.host.handleMessage({ type: 'anchor', time: 10.6 });
    const sim = w.host.simulation!;
    expect(sim.origin).toBe(10.6);
    expect(sim.time, 'time never goes back: it moves to the next step of the new count').toBeGreaterThanOrEqual(10.5);
  });

  it('rebuilds with 14 bodies on a build switch', () => {
    const w = fakeWorld();
    w.host.handleMessage(init);
    w.host.handleMessage({ type: 'build', build: 'male' });
    expect(w.of('ready').at(-1)).toEqual({ type: 'ready', build: 'male', bodyCount: 14 });
  });
});
