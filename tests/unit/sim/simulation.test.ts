import { describe, expect, it } from 'vitest';
import { noteOff, noteOn, type PerformanceEvent } from '../../../src/midi/events.ts';
import { PH_BODY_COUNT, PH_EVENT_TIME, PH_SIM_TIME, PH_SPLIT, POSE_BODIES_OFFSET, POSE_BODY_STRIDE, POSE_LENGTH, POSE_STRINGS_OFFSET, POSE_STRING_STRIDE, S_HAND_L, S_HAND_R, S_FOOT_L, S_FOOT_R } from '../../../src/physics/layout.ts';
import { MAX_CATCH_UP_S, Simulation } from '../../../src/sim/simulation.ts';
import { DEFAULT_SETTINGS, type DanceSettings } from '../../../src/sim/settings.ts';

function attachY(pose: Float64Array, s: number): number {
  return pose[POSE_STRINGS_OFFSET + s * POSE_STRING_STRIDE + 4];
}

/** Advances `x` to `t` in steps the catch-up limit (MAX_CATCH_UP_S) leaves whole. */
function advanceInSteps(x: Simulation, t: number): void {
  while (x.time < t) x.advanceTo(Math.min(t, x.time + 0.05));
}

const handsPose = new Float64Array(POSE_LENGTH);
/** The higher hand's attachment height (m) now. */
function handsY(x: Simulation): number {
  x.writePose(handsPose);
  return Math.max(attachY(handsPose, S_HAND_L), attachY(handsPose, S_HAND_R));
}

/** The higher hand's attachment height (m) of a puppet left hanging 1.5 s. */
function handsYAtRest(): number {
  const sim = new Simulation({ startTime: 0 });
  advanceInSteps(sim, 2);
  return handsY(sim);
}

function performance(seed: number): PerformanceEvent[] {
  let x = seed >>> 0;
  const rnd = () => ((x = (Math.imul(x, 1664525) + 1013904223) >>> 0) / 4294967296);
  const evs: PerformanceEvent[] = [];
  let t = 0.5;
  for (let i = 0; i < 60; i++) {
    const note = 30 + Math.floor(rnd() * 60);
    evs.push(noteOn(t, note, 20 + Math.floor(rnd() * 107), 'midi'));
    evs.push(noteOff(t + 0.1 + rnd() * 0.4, note, 'midi'));
    t += 0.05 + rnd() * 0.3;
  }
  return evs.sort((a, b) => a.time - b.time);
}

function run(evs: PerformanceEvent[], until: number, build: 'female' | 'male' = 'female', startTime = 0): Float64Array[] {
  const sim = new Simulation({ settings: { ...DEFAULT_SETTINGS, build }, seed: 7, startTime });
  const out: Float64Array[] = [];
  let k = 0;
  for (let t = startTime; t <= startTime + until; t += 1 / 60) {
    while (k < evs.length && evs[k].time + startTime <= t) {
      const e = evs[k++];
      sim.push({ ...e, time: e.time + startTime });
    }
    sim.advanceTo(t);
    const pose = new Float64Array(POSE_LENGTH);
    sim.writePose(pose);
    out.push(pose);
  }
  return out;
}

describe('Simulation: events → mapping → solver on a fixed step', () => {
  it('gives bit-identical poses for the same performance, both builds', () => {
    for (const build of ['female', 'male'] as const) {
      const a = run(performance(3), 8, build);
      const b = run(performance(3), 8, build);
      expect(a.length).toBe(b.length);
      for (let i = 0; i < a.length; i++) expect(Array.from(a[i])).toEqual(Array.from(b[i]));
    }
  });

  it('lifts a hand for a high note and a foot for a low note (§4.1, §4.2)', () => {
    const rest = run([], 2);
    const high = run([noteOn(0.5, 88, 110, 'keys')], 2);
    const low = run([noteOn(0.5, 31, 110, 'keys')], 2);
    const last = (p: Float64Array[]) => p[p.length - 1];
    const handRise = Math.max(attachY(last(high), S_HAND_L), attachY(last(high), S_HAND_R)) - Math.max(attachY(last(rest), S_HAND_L), attachY(last(rest), S_HAND_R));
    const footRise = Math.max(attachY(last(low), S_FOOT_L), attachY(last(low), S_FOOT_R)) - Math.max(attachY(last(rest), S_FOOT_L), attachY(last(rest), S_FOOT_R));
    expect(handRise).toBeGreaterThan(0.05);
    expect(footRise).toBeGreaterThan(0.04);
  });

  it('stamps each pose with its time and the newest event it includes', () => {
    const poses = run([noteOn(0.5, 70, 90, 'midi')], 1);
    const before = poses.find((p) => p[PH_SIM_TIME] < 0.49)!;
    const after = poses[poses.length - 1];
    expect(before[PH_EVENT_TIME]).toBe(-1);
    expect(after[PH_EVENT_TIME]).toBe(0.5);
  });

  it('does not spiral after a stalled tab: one call catches up at most MAX_CATCH_UP_S', () => {
    const sim = new Simulation();
    const steps = sim.advanceTo(30);
    expect(steps * sim.dt).toBeLessThanOrEqual(MAX_CATCH_UP_S + sim.dt);
    expect(sim.time).toBeGreaterThan(30 - sim.dt * 1.01);
    expect(sim.isFinite()).toBe(true);
  });

  it('settles as the Settle setting asks: a puppet set to settle stops swinging long before a floppy one', () => {
    // Three seconds of hard playing, then silence; no head sway, so only the swing is left.
    const evs = performance(11).filter((e) => e.time < 3);
    const swing = (settings: Partial<DanceSettings>, change?: Partial<DanceSettings>): number => {
      const sim = new Simulation({ settings: { ...DEFAULT_SETTINGS, sway: 0, ...settings }, seed: 7 });
      const pose = new Float64Array(POSE_LENGTH);
      const last = new Float64Array(POSE_LENGTH);
      let k = 0;
      let path = 0;
      for (let f = 0; f <= 9 * 60; f++) {
        const t = f / 60;
        while (k < evs.length && evs[k].time <= t) sim.push(evs[k++]);
        if (change !== undefined && f === 4 * 60) sim.setSettings(change);
        sim.advanceTo(t);
        sim.writePose(pose);
        // How far the bodies travel between 7 s and 9 s (m).
        if (t > 7) {
          for (let b = 0; b < pose[PH_BODY_COUNT]; b++) {
            const o = POSE_BODIES_OFFSET + b * POSE_BODY_STRIDE;
            path += Math.hypot(pose[o] - last[o], pose[o + 1] - last[o + 1], pose[o + 2] - last[o + 2]);
          }
        }
        last.set(pose);
      }
      return path;
    };
    const floppy = swing({ settle: 0 });
    const usual = swing({ settle: DEFAULT_SETTINGS.settle });
    const settled = swing({ settle: 1 });
    expect(floppy, 'still swinging 4 s after the last note').toBeGreaterThan(0.05);
    expect(usual).toBeLessThan(floppy);
    expect(settled).toBeLessThan(0.1 * floppy);
    // Changed while it swings, it takes effect at once.
    expect(swing({ settle: 0 }, { settle: 1 })).toBeLessThan(0.2 * floppy);
  });

  it('keeps a held chord\'s limbs up through a build switch, and lets them down at the release', () => {
    const chord = [84, 88, 91];
    // Settle 1, so the puppet comes to rest soon after the release (at the default it swings on).
    const settings = { ...DEFAULT_SETTINGS, settle: 1 };
    const sim = new Simulation({ settings: { ...settings, build: 'female' }, seed: 7 });
    // The same chord on a male puppet from the start: what the switched one should do.
    const male = new Simulation({ settings: { ...settings, build: 'male' }, seed: 7 });
    const maleRest = new Simulation({ settings: { ...settings, build: 'male' }, seed: 7 });
    advanceInSteps(sim, 1);
    advanceInSteps(male, 1);
    for (const n of chord) {
      sim.push(noteOn(1, n, 110, 'midi'));
      male.push(noteOn(1, n, 110, 'midi'));
    }
    advanceInSteps(sim, 2);
    sim.setSettings({ build: 'male' }); // the keys stay down
    advanceInSteps(sim, 3.5);
    advanceInSteps(male, 3.5);
    advanceInSteps(maleRest, 3.5);
    expect(sim.spec.bodies.length).toBe(14);
    const rest = handsY(maleRest);
    expect(handsY(male) - rest, 'a held chord holds the hands up').toBeGreaterThan(0.1);
    expect(handsY(sim) - rest, 'the new puppet takes the held chord over').toBeGreaterThan(0.5 * (handsY(male) - rest));
    for (const n of chord) sim.push(noteOff(3.5, n, 'midi'));
    advanceInSteps(sim, 7);
    advanceInSteps(maleRest, 7);
    expect(Math.abs(handsY(sim) - handsY(maleRest)), 'released: the hands come down').toBeLessThan(0.05);
  });

  it('keeps through a build switch what the pedal holds, and not a pedal a panic let go', () => {
    const pedal = (t: number, down: boolean): PerformanceEvent => ({ kind: 'pedal', time: t, down, channel: 0, source: 'keys' });
    const chord = [84, 88, 91];
    const settings = { ...DEFAULT_SETTINGS, settle: 1 };
    /** Hands at 3.5 s after `play` from 1 s, on a male puppet: from the start, or switched to at 2 s. */
    const after = (switched: boolean, play: (x: Simulation) => void, more?: (x: Simulation) => void, until = 3.5): number => {
      const x = new Simulation({ settings: { ...settings, build: switched ? 'female' : 'male' }, seed: 7 });
      advanceInSteps(x, 1);
      play(x);
      advanceInSteps(x, 2);
      if (switched) x.setSettings({ build: 'male' });
      more?.(x);
      advanceInSteps(x, until);
      return handsY(x);
    };
    // Struck and let go under the pedal: sustained, the hands stay up.
    const sustained = (x: Simulation): void => {
      x.push(pedal(1, true));
      for (const n of chord) x.push(noteOn(1.05, n, 110, 'keys'));
      for (const n of chord) x.push(noteOff(1.3, n, 'keys'));
    };
    const rest = after(false, () => {});
    expect(after(false, sustained) - rest, 'the pedal holds the chord').toBeGreaterThan(0.1);
    expect(after(true, sustained) - rest, 'and still does on the new puppet').toBeGreaterThan(0.5 * (after(false, sustained) - rest));
    // The pedal down, then all notes off (CC123): the mapper let the pedal go, so a chord tapped
    // after the switch comes down again.
    const panic = (x: Simulation): void => {
      x.push(pedal(1, true));
      x.push({ kind: 'allNotesOff', time: 1.1, source: 'midi' });
    };
    const tap = (x: Simulation): void => {
      for (const n of chord) x.push(noteOn(2.5, n, 110, 'midi'));
      for (const n of chord) x.push(noteOff(2.7, n, 'midi'));
    };
    expect(after(true, panic, tap, 5) - rest, 'no pedal put back by the switch').toBeLessThan(0.05);
  });

  it('reports in each pose the split it dances by: the setting, or the hands it follows (§4.1.2)', () => {
    const pose = new Float64Array(POSE_LENGTH);
    const fixed = new Simulation({ settings: { ...DEFAULT_SETTINGS, followHands: false, split: 55 }, seed: 7 });
    fixed.advanceTo(0.1);
    fixed.writePose(pose);
    expect(pose[PH_SPLIT]).toBe(55);
    const follows = new Simulation({ settings: { ...DEFAULT_SETTINGS, followHands: true }, seed: 7 });
    let t = 0;
    // The left hand begins at C3–G3 and climbs to D4–A4, under a right hand at D6–G6.
    for (let i = 0; i < 12; i++, t += 0.3) {
      const low = i < 3 ? [48, 52, 55][i] : [62, 65, 69][i % 3];
      follows.push(noteOn(t, low, 80, 'midi'));
      follows.push(noteOn(t + 0.1, [86, 91, 88][i % 3], 80, 'midi'));
      follows.push(noteOff(t + 0.25, low, 'midi'));
      follows.push(noteOff(t + 0.25, [86, 91, 88][i % 3], 'midi'));
      advanceInSteps(follows, t + 0.3);
    }
    advanceInSteps(follows, t + 1.5);
    follows.writePose(pose);
    expect(pose[PH_SPLIT]).toBe(follows.mapper.trackedSplit);
    expect(pose[PH_SPLIT], 'above the setting: the left hand played D4–A4').toBeGreaterThan(DEFAULT_SETTINGS.split + 3);
  });

  it('keeps a piece\'s tempo through a build switch: the head string sways on the file\'s beat, not a live guess (§4.5)', () => {
    const sim = new Simulation({ startTime: 0 });
    sim.setBeatGrid([{ time: 0, bpm: 90 }], 0);
    advanceInSteps(sim, 1);
    expect(sim.mapper.beatPeriod).toBeCloseTo(60 / 90, 9);
    sim.setSettings({ build: 'male' });
    advanceInSteps(sim, 1.5);
    expect(sim.mapper.beatPeriod, 'the new puppet dances to the same 90 bpm').toBeCloseTo(60 / 90, 9);
  });

  it('keeps a live key held down through the start of a piece (the anchor), whether the start is ahead or past', () => {
    for (const ahead of [0.05, -0.02]) {
      const sim = new Simulation({ startTime: 0 });
      advanceInSteps(sim, 0.5);
      sim.push(noteOn(sim.time, 84, 100, 'midi'));
      advanceInSteps(sim, sim.time + 0.1);
      sim.anchor(sim.time + ahead);
      advanceInSteps(sim, sim.time + 0.5);
      expect(sim.mapper.debugCounts().sounding, `start ${ahead > 0 ? 'ahead' : 'past'}: the key is still down`).toBe(1);
    }
  });

  it('keeps a live chord and the live notes to come when the piece is paused or sought (flush), and drops only the piece’s', () => {
    const sim = new Simulation({ startTime: 0 });
    advanceInSteps(sim, 0.5);
    const t0 = sim.time;
    // The player holds C5 and E5; the piece has notes scheduled ahead, and a live note is queued too.
    sim.push(noteOn(t0, 72, 100, 'keys'));
    sim.push(noteOn(t0, 76, 100, 'keys'));
    sim.push(noteOn(t0 + 0.05, 40, 90, 'file'));
    sim.push(noteOn(t0 + 0.2, 43, 90, 'file'));
    sim.push(noteOn(t0 + 0.2, 79, 90, 'screen'));
    advanceInSteps(sim, t0 + 0.1);
    expect(sim.mapper.debugCounts().sounding).toBe(3);
    sim.flush(t0 + 0.1); // Space: the piece pauses
    advanceInSteps(sim, t0 + 0.5);
    // The two held keys and the screen's note, not the piece's 40 (let go) or 43 (dropped).
    expect(sim.mapper.debugCounts().sounding).toBe(3);
    expect(sim.mapper.handOf(72)).toBe('R');
    expect(sim.mapper.handOf(79)).toBe('R');
    expect(sim.mapper.handOf(40)).toBeNull();
    expect(sim.mapper.handOf(43)).toBeNull();
    advanceInSteps(sim, t0 + 1.5);
    expect(handsY(sim), 'the hands still up').toBeGreaterThan(handsYAtRest());
  });

  it('keeps a live chord through a seek, its strings where they were, and a key the piece and the player share until the player lets go', () => {
    const sim = new Simulation({ startTime: 0 });
    const pose = new Float64Array(POSE_LENGTH);
    const topY = (s: number): number => {
      sim.writePose(pose);
      return pose[POSE_STRINGS_OFFSET + s * POSE_STRING_STRIDE + 1];
    };
    advanceInSteps(sim, 0.5);
    const t0 = sim.time;
    sim.push(noteOn(t0, 72, 100, 'keys')); // K
    sim.push(noteOn(t0, 76, 100, 'keys')); // ;
    sim.push(noteOn(t0 + 0.1, 72, 90, 'file')); // the piece strikes C5 too
    sim.push(noteOff(t0 + 0.4, 72, 'file'));
    advanceInSteps(sim, t0 + 0.6);
    expect(sim.mapper.handOf(72), 'the piece let go of C5; the player still holds it').toBe('R');
    const before = Math.max(topY(S_HAND_L), topY(S_HAND_R));
    // A seek: the player's cut (flush) and the piece's all-notes-off at the seek.
    sim.flush(sim.time);
    sim.push({ kind: 'allNotesOff', time: sim.time, source: 'file' });
    advanceInSteps(sim, sim.time + 0.01);
    const after = Math.max(topY(S_HAND_L), topY(S_HAND_R));
    expect(sim.mapper.handOf(72)).toBe('R');
    expect(sim.mapper.handOf(76)).toBe('R');
    expect(Math.abs(after - before), 'the held strings did not drop to rest and climb again').toBeLessThan(0.01);
    sim.push(noteOff(sim.time, 72, 'keys'));
    sim.push(noteOff(sim.time, 76, 'keys'));
    advanceInSteps(sim, sim.time + 0.05);
    expect(sim.mapper.debugCounts().sounding).toBe(0);
  });

  it('ends the piece at a pause’s cut when it is heard, after the notes before it, so the mapping after it knows nothing of them', () => {
    const sim = new Simulation({ settings: { ...DEFAULT_SETTINGS, followHands: true }, startTime: 0 });
    advanceInSteps(sim, 0.5);
    const t0 = sim.time;
    // A right-hand note heard 20 ms from now, and the pause's cut heard 40 ms from now
    // (the output's latency): the message arrives before either.
    sim.push(noteOn(t0 + 0.02, 84, 100, 'file', 0, 'R'));
    sim.flush(t0 + 0.04);
    advanceInSteps(sim, t0 + 0.03);
    expect(sim.mapper.handOf(84), 'the note before the cut is danced').toBe('R');
    advanceInSteps(sim, t0 + 0.2);
    expect(sim.mapper.debugCounts().sounding, 'and ends at the cut').toBe(0);
    expect(sim.mapper.trackedSplit, 'the fresh mapping has not learnt from it').toBe(DEFAULT_SETTINGS.split);
  });

  it('switches build to 14 bodies and back, keeping time', () => {
    const sim = new Simulation();
    sim.advanceTo(1);
    sim.setSettings({ build: 'male' });
    expect(sim.spec.bodies.length).toBe(14);
    sim.advanceTo(2);
    expect(sim.isFinite()).toBe(true);
    sim.setSettings({ build: 'female' });
    expect(sim.spec.bodies.length).toBe(12);
  });
});
