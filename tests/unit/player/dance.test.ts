/**
 * The player driving the real simulation (queue → §4 mapping → §3 solver) the way the
 * page wires them: events ahead of time into the queue, retractions as flushes, the
 * tempo map as the beat grid. Issue 4 item 5: the puppet follows seeks without exploding.
 */
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { Rng } from '../../../src/mapping/rng.ts';
import { parseMidi } from '../../../src/midi/smf/index.ts';
import { PH_BODY_COUNT, POSE_BODIES_OFFSET, POSE_BODY_STRIDE, POSE_LENGTH } from '../../../src/physics/layout.ts';
import { pieceFromMidi } from '../../../src/player/piece.ts';
import { Player } from '../../../src/player/player.ts';
import { Simulation } from '../../../src/sim/simulation.ts';
import { DEMO_PATH } from '../../../scripts/make-demo.ts';

describe('the puppet dancing to file playback', () => {
  it('stays whole and on stage through seeks, loops, tempo changes and pauses of the demo', () => {
    const r = parseMidi(new Uint8Array(readFileSync(DEMO_PATH)));
    if (!r.ok) throw new Error(r.error.message);
    const piece = pieceFromMidi(r.file);

    let now = 10;
    const timer: { fn: (() => void) | null } = { fn: null };
    const sim = new Simulation({ startTime: now, seed: 3 });
    let sent = 0;
    const player = new Player(
      {
        onEvent: (e) => {
          sent++;
          sim.push(e);
        },
        onRetract: (t) => sim.flush(t),
        onBeatGrid: (g) => sim.setBeatGrid(g === null ? null : g.tempos, g?.offset ?? 0),
      },
      {
        now: () => now,
        setInterval: (fn) => {
          timer.fn = fn;
          return 1;
        },
        clearInterval: () => {
          timer.fn = null;
        },
      },
    );
    player.load(piece);
    player.play();

    const pose = new Float64Array(POSE_LENGTH);
    const rng = new Rng(17);
    let worstHeight = 0;
    let worstReach = 0;
    // 40 s of page time, a 25 ms timer, something done by the user every half second or so.
    for (let step = 0; step < 1600; step++) {
      now += 0.025;
      timer.fn?.();
      sim.advanceTo(now);
      if (step % 20 === 19) {
        const u = rng.next();
        if (u < 0.3) player.seek(rng.next() * piece.duration);
        else if (u < 0.4) {
          const a = rng.next() * 70;
          player.setLoop({ a, b: a + 1 + rng.next() * 6 });
        }
        else if (u < 0.5) player.setLoop(null);
        else if (u < 0.6) player.setRate(0.5 + rng.next() * 1.5);
        else if (u < 0.7) player.pause();
        else player.play();
      }
      if (step % 10 === 0) {
        expect(sim.isFinite()).toBe(true);
        sim.writePose(pose);
        const n = pose[PH_BODY_COUNT];
        for (let b = 0; b < n; b++) {
          const o = POSE_BODIES_OFFSET + b * POSE_BODY_STRIDE;
          worstHeight = Math.max(worstHeight, Math.abs(pose[o + 1]));
          worstReach = Math.max(worstReach, Math.hypot(pose[o], pose[o + 2]));
        }
      }
    }
    player.dispose();
    expect(sent).toBeGreaterThan(300);
    expect(sim.isFinite()).toBe(true);
    // A 0.8 m marionette hanging in a 3 m stage: no body flew off (it reaches ~0.9 m up and ~0.35 m out).
    expect(worstHeight).toBeLessThan(2.5);
    expect(worstReach).toBeLessThan(1.2);
  });
});
