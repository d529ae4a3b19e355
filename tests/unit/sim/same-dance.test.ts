/**
 * The standard "the same performance always gives the same dance, in the browser and in
 * Node": the built-in demo played in a worker-like drive (jittery ticks, the page opened at
 * some moment) and traced by the CLI gives the same poses, step for step, whenever it is played.
 */
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { trace } from '../../../src/cli/trace.ts';
import { Rng } from '../../../src/mapping/rng.ts';
import { parseMidi } from '../../../src/midi/smf/parse.ts';
import { POSE_BODIES_OFFSET, POSE_BODY_STRIDE, POSE_LENGTH } from '../../../src/physics/layout.ts';
import { pieceFromMidi } from '../../../src/player/piece.ts';
import { Player } from '../../../src/player/player.ts';
import { Simulation } from '../../../src/sim/simulation.ts';
import { DANCE_SEED, DEFAULT_SETTINGS } from '../../../src/sim/settings.ts';

const DEMO = new Uint8Array(readFileSync(new URL('../../../public/demo.mid', import.meta.url)));
const SECONDS = 12;

/**
 * The demo as the page plays it: a simulation made when the worker starts, idle until the
 * page plays the piece at `playAt`, then stepped to "now" at jittery moments, the player's
 * timer firing every 20–30 ms. Returns the bodies every 1/60 s of the piece (every 8th step).
 */
function pageDance(workerStart: number, playAt: number, jitterSeed: number): Float64Array[] {
  const parsed = parseMidi(DEMO);
  if (!parsed.ok) throw new Error(parsed.error.message);
  const rng = new Rng(jitterSeed);
  const sim = new Simulation({ settings: { ...DEFAULT_SETTINGS }, seed: DANCE_SEED, startTime: workerStart });
  let clock = workerStart;
  while (clock < playAt) {
    clock = Math.min(playAt, clock + 0.004 + rng.next() * 0.004);
    sim.advanceTo(clock);
  }
  let tick: (() => void) | null = null;
  const player = new Player(
    { onEvent: (e) => sim.push(e), onRetract: (t) => sim.flush(t), onBeatGrid: (g) => sim.setBeatGrid(g?.tempos ?? null, g?.offset ?? 0), onAnchor: (t) => sim.anchor(t) },
    { now: () => clock, setInterval: (fn) => ((tick = fn), 1), clearInterval: () => (tick = null) },
  );
  player.load(pieceFromMidi(parsed.file));
  player.play();
  const dt = sim.dt;
  const out: Float64Array[] = [];
  let nextTick = clock;
  let step = 8;
  while (out.length < SECONDS * 60) {
    clock += 0.003 + rng.next() * 0.003;
    if (clock >= nextTick) {
      (tick as (() => void) | null)?.();
      nextTick = clock + 0.02 + rng.next() * 0.01;
    }
    // Looked at exactly on its steps, however the clock moved past them.
    while (sim.origin + step * dt - dt / 2 <= clock) {
      sim.advanceTo(sim.origin + step * dt - dt / 2);
      const p = new Float64Array(POSE_LENGTH);
      sim.writePose(p);
      out.push(p.slice(POSE_BODIES_OFFSET, POSE_BODIES_OFFSET + 12 * POSE_BODY_STRIDE));
      step += 8;
    }
    sim.advanceTo(clock);
  }
  player.dispose();
  return out;
}

describe('the same performance gives the same dance, whenever and wherever it is played', () => {
  it('the demo played 0.8 s or 1000 s after the page opened, with other timer jitter, dances bit for bit the same', () => {
    const soon = pageDance(0, 0.8, 1);
    const late = pageDance(998.2, 1000.37, 2);
    let moved = 0;
    for (let k = 0; k < soon.length; k++) {
      expect(late[k], `frame ${k}`).toEqual(soon[k]);
      moved = Math.max(moved, Math.abs(soon[k][0] - soon[0][0]));
    }
    expect(moved, 'and it is a dance: the puppet moved').toBeGreaterThan(0.01);
  });

  it('the CLI trace gives the page’s dance (to its six decimals)', () => {
    const page = pageDance(3.7, 41.3, 3);
    const t = trace(DEMO, { build: 'female', fps: 60, seed: DANCE_SEED, tail: 0 });
    if (!t.ok) throw new Error(t.message);
    const r6 = (v: number): number => Math.round(v * 1e6) / 1e6;
    for (let k = 0; k < page.length; k++) {
      const bodies = t.json.frames[k + 1].bodies.flat();
      const want = Array.from(page[k].subarray(0, bodies.length), r6);
      expect(bodies, `frame ${k + 1}`).toEqual(want);
    }
  });
});
