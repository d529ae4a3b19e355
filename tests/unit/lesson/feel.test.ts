import { describe, expect, it } from 'vitest';
import { align } from '../../../src/lesson/align.ts';
import { DEFAULT_FEEL_PARAMS, feel, feelTake, INITIAL_FEEL, lagAt, type FeelState } from '../../../src/lesson/feel.ts';
import { seededPiece } from './helpers.ts';

const match = (error: number) => ({ kind: 'match' as const, error });

function run(errors: readonly number[], dt = 0.25): { lag: number; state: FeelState; stumbles: number } {
  let state = INITIAL_FEEL;
  let lag = 0;
  let stumbles = 0;
  errors.forEach((e, k) => {
    const f = feel(state, match(e), 10 + k * dt);
    state = f.state;
    lag = f.lag;
    if (f.stumble > 0) stumbles++;
  });
  return { lag, state, stumbles };
}

describe('feel: the student’s puppet lags when the student is late (issue 5 item 8, §1–2)', () => {
  it('does not lag or stumble for a student on time', () => {
    const r = run([0.005, -0.004, 0.002, 0, -0.006, 0.003]);
    expect(r.lag).toBeLessThan(0.005);
    expect(r.stumbles).toBe(0);
  });

  it('lags in proportion to a steady lateness', () => {
    const a = run(new Array(20).fill(0.04)).lag;
    const b = run(new Array(20).fill(0.08)).lag;
    expect(a).toBeCloseTo(0.02, 3);
    expect(b).toBeCloseTo(0.04, 3);
  });

  it('never lags more than the bound, nor for an early student', () => {
    expect(run(new Array(20).fill(0.9)).lag).toBe(DEFAULT_FEEL_PARAMS.maxLag);
    expect(run(new Array(20).fill(-0.08)).lag).toBe(0);
  });

  it('catches up when the student stops being late', () => {
    const r = run(new Array(20).fill(0.1));
    // Kept through a short breath, half gone two seconds after the hold, then on down.
    expect(feel(r.state, null, r.state.at + 0.5).lag).toBeCloseTo(r.lag, 12);
    expect(feel(r.state, null, r.state.at + 0.75 + 2).lag).toBeCloseTo(r.lag / 2, 12);
    const later = feel(r.state, null, r.state.at + 6);
    expect(later.lag).toBeLessThan(r.lag / 3);
    expect(later.stumble).toBe(0);
    // The lesson view reads the relaxing lag each frame through lagAt: the same figures.
    for (const d of [0, 0.5, 0.75 + 2, 6, 60]) expect(lagAt(r.state, r.state.at + d), `after ${d} s`).toBe(feel(r.state, null, r.state.at + d).lag);
  });
});

describe('feel: stumbles', () => {
  it('stumbles on a wrong note, at full strength, with an impulse the nudge can take', () => {
    const f = feel(INITIAL_FEEL, { kind: 'wrong', error: 0 }, 5);
    expect(f).toMatchObject({ stumble: 1, reason: 'wrong', impulse: DEFAULT_FEEL_PARAMS.maxImpulse });
  });

  it('stumbles on a big timing error, harder the bigger, saying which way', () => {
    const small = feel(INITIAL_FEEL, match(0.1), 5);
    const late = feel(INITIAL_FEEL, match(0.2), 5);
    const later = feel(INITIAL_FEEL, match(0.3), 5);
    const early = feel(INITIAL_FEEL, match(-0.2), 5);
    expect(small.stumble).toBe(0);
    expect(late.reason).toBe('late');
    expect(early.reason).toBe('early');
    expect(later.stumble).toBeGreaterThan(late.stumble);
    expect(later.stumble).toBeLessThanOrEqual(1);
  });

  it('does not stumble twice within the cool-down', () => {
    const a = feel(INITIAL_FEEL, { kind: 'wrong', error: 0 }, 5);
    const b = feel(a.state, { kind: 'wrong', error: 0 }, 5.2);
    const c = feel(b.state, { kind: 'wrong', error: 0 }, 5.6);
    expect([a.stumble, b.stumble, c.stumble]).toEqual([1, 0, 1]);
  });
});

describe('feelTake: a take replayed with its feel', () => {
  it('stumbles exactly at the wrong and extra notes of a take otherwise on time', () => {
    const ref = seededPiece(4, 8);
    const melody = ref.filter((n) => n.pitch >= 62);
    const perf = ref.map((n) => ({ time: n.time + 0.5, pitch: n === melody[20] ? n.pitch + 1 : n.pitch, velocity: n.velocity }));
    perf.push({ time: 0.5 + 9.1, pitch: 96, velocity: 50 });
    const felt = feelTake(align(ref, perf));
    expect(felt.length).toBe(perf.length);
    const stumbles = felt.filter((f) => f.stumble > 0);
    expect(stumbles.map((f) => f.reason)).toEqual(['wrong', 'wrong']);
    expect(stumbles[0].time).toBeCloseTo(melody[20].time + 0.5, 9);
    expect(stumbles[1].time).toBeCloseTo(9.6, 9);
    for (const f of felt) expect(f.lag).toBeLessThan(0.005);
  });
});
