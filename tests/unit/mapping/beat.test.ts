/**
 * §4.5: the head string swings left and right in time with the rhythm, by a seeded random
 * amount. For files the tempo map gives the beat; live, the beat tracker estimates it.
 */
import { describe, expect, it } from 'vitest';
import { noteOff, noteOn, type PerformanceEvent } from '../../../src/midi/events.ts';
import { BeatTracker, TempoGrid } from '../../../src/mapping/beat.ts';
import { Rng } from '../../../src/mapping/rng.ts';
import { S_HEAD } from '../../../src/physics/layout.ts';
import { drive, localOffset, quietMapper } from './helpers.ts';

/** Onsets of a seeded rhythm at `bpm` from t0: per beat a quarter, two eighths or a dotted figure. */
function rhythm(bpm: number, beats: number, seed: number, t0 = 1, jitter = 0.01): { t: number; onBeat: boolean }[] {
  const rng = new Rng(seed);
  const p = 60 / bpm;
  const out: { t: number; onBeat: boolean }[] = [];
  for (let b = 0; b < beats; b++) {
    const t = t0 + b * p;
    const j = (): number => (rng.next() * 2 - 1) * jitter;
    const r = rng.next();
    out.push({ t: t + j(), onBeat: true });
    if (r < 0.4) out.push({ t: t + p / 2 + j(), onBeat: false });
    else if (r < 0.6) out.push({ t: t + 0.75 * p + j(), onBeat: false });
  }
  return out;
}

/** Mean distance (s) from the tracker's beats in [a, b] to the nearest true beat (or half-beat when it counts double time). */
function beatError(bt: BeatTracker, bpm: number, t0: number, a: number, b: number): number {
  const p = 60 / bpm;
  const grid = bt.periodAt(b) < 0.75 * p ? p / 2 : p;
  let sum = 0;
  let n = 0;
  for (let k = Math.ceil(bt.beatAt(a)); ; k++) {
    // Invert beatAt by bisection (it is monotonic).
    let lo = a - 2;
    let hi = b + 2;
    for (let i = 0; i < 60; i++) {
      const mid = 0.5 * (lo + hi);
      if (bt.beatAt(mid) < k) lo = mid;
      else hi = mid;
    }
    if (lo > b) break;
    const q = (lo - t0) / grid;
    sum += Math.abs(q - Math.round(q)) * grid;
    n++;
  }
  return sum / n;
}

describe('§4.5 live beat estimation from onsets', () => {
  for (const bpm of [80, 96, 120, 138]) {
    it(`finds the tempo of a ${bpm} bpm performance within 2% and locks onto its beats`, () => {
      const bt = new BeatTracker();
      const on = rhythm(bpm, 32, bpm);
      for (const o of on) bt.onset(o.t, 0.6);
      const p = 60 / bpm;
      const end = on[on.length - 1].t;
      // The tempo class may be counted in halves or doubles; the beat must match it.
      const got = bt.periodAt(end);
      const ratio = got / p;
      const folded = ratio > 1.5 ? ratio / 2 : ratio < 0.75 ? ratio * 2 : ratio;
      expect(Math.abs(folded - 1)).toBeLessThan(0.02);
      expect(beatError(bt, bpm, 1, end - 8 * p, end)).toBeLessThan(0.03);
    });
  }

  it('follows a tempo change within a few bars', () => {
    const bt = new BeatTracker();
    const a = rhythm(100, 24, 7, 1);
    const t1 = 1 + 24 * 0.6;
    const b = rhythm(126, 32, 8, t1);
    for (const o of a) bt.onset(o.t, 0.6);
    expect(bt.periodAt(t1)).toBeCloseTo(0.6, 1);
    for (const o of b.slice(0, 16)) bt.onset(o.t, 0.6);
    const p = 60 / 126;
    expect(Math.abs(bt.periodAt(b[15].t) / p - 1)).toBeLessThan(0.03);
  });

  it('does not lock onto the off-beats of a steady eighth-note stream with accented beats', () => {
    const bt = new BeatTracker();
    // Eighths at 120 bpm, the first onset on an off-beat; beats carry chords (more weight).
    for (let k = 0; k < 64; k++) {
      const t = 1.25 + k * 0.25;
      const onBeat = k % 2 === 1;
      bt.onset(t, onBeat ? 0.9 : 0.4);
      if (onBeat) bt.onset(t + 0.01, 0.9);
    }
    expect(beatError(bt, 120, 1, 12, 17)).toBeLessThan(0.03);
    const b = bt.beatAt(1.5 + 60 * 0.25);
    expect(Math.abs(b - Math.round(b))).toBeLessThan(0.08);
  });

  it('treats the notes of a chord as one onset', () => {
    const a = new BeatTracker();
    const b = new BeatTracker();
    for (let k = 0; k < 20; k++) {
      a.onset(1 + k * 0.5, 0.6);
      b.onset(1 + k * 0.5, 0.6);
      b.onset(1 + k * 0.5 + 0.012, 0.6);
      b.onset(1 + k * 0.5 + 0.02, 0.6);
    }
    expect(b.periodAt(11)).toBeCloseTo(a.periodAt(11), 6);
  });

  it('starts a fresh beat at the first onset after a long silence', () => {
    const bt = new BeatTracker();
    for (let k = 0; k < 10; k++) bt.onset(1 + k * 0.5, 0.6);
    bt.onset(20.123, 0.6);
    expect(bt.beatAt(20.123)).toBe(0);
  });
});

describe('§4.5 a file’s tempo map gives the beat', () => {
  it('counts beats from the tempo map across tempo changes, with the playback offset', () => {
    const g = new TempoGrid(
      [
        { time: 0, bpm: 120 },
        { time: 2, bpm: 60 },
      ],
      10,
    );
    expect(g.beatAt(10)).toBeCloseTo(0, 12);
    expect(g.beatAt(11)).toBeCloseTo(2, 12);
    expect(g.beatAt(12)).toBeCloseTo(4, 12);
    expect(g.beatAt(14)).toBeCloseTo(6, 12);
    expect(g.periodAt(13)).toBeCloseTo(1, 12);
    // A seek back works too.
    expect(g.beatAt(10.5)).toBeCloseTo(1, 12);
  });

  it('assumes 120 bpm before the first tempo event', () => {
    const g = new TempoGrid([{ time: 1, bpm: 60 }]);
    expect(g.beatAt(1)).toBeCloseTo(2, 12);
    expect(g.beatAt(2)).toBeCloseTo(3, 12);
  });
});

/** Notes on every beat at `bpm` from t0 for `beats` beats. */
function onBeats(bpm: number, beats: number, t0 = 1): PerformanceEvent[] {
  const ev: PerformanceEvent[] = [];
  const p = 60 / bpm;
  for (let b = 0; b < beats; b++) {
    const t = t0 + b * p;
    ev.push(noteOn(t, 48, 80, 'keys'), noteOff(t + p / 2, 48, 'keys'));
  }
  return ev;
}

/** The head's sideways offset at each beat time (after `skip` beats). */
function headAtBeats(sway: number, seed: number, bpm = 100, beats = 24, skip = 4): number[] {
  const m = quietMapper({ sway }, seed);
  m.setBeatGrid([{ time: 0, bpm }], 1);
  const p = 60 / bpm;
  const out: number[] = [];
  const times = new Set<number>();
  for (let b = skip; b < beats; b++) times.add(Math.round((1 + b * p) * 480));
  drive(m, onBeats(bpm, beats), 0, 1 + beats * p, (t) => {
    if (times.has(Math.round(t * 480))) out.push(localOffset(m, S_HEAD)[0]);
  });
  return out;
}

describe('§4.5 the head sways in time with the rhythm', () => {
  it('swings the head string to one side on one beat and to the other on the next', () => {
    const xs = headAtBeats(1, 1);
    expect(xs.length).toBe(20);
    for (let k = 1; k < xs.length; k++) expect(Math.sign(xs[k])).toBe(-Math.sign(xs[k - 1]));
    for (const x of xs) expect(Math.abs(x)).toBeGreaterThan(0.01);
  });

  it('reaches the end of each swing on the beat', () => {
    const m = quietMapper({ sway: 1 }, 3);
    m.setBeatGrid([{ time: 0, bpm: 100 }], 1);
    const p = 0.6;
    const peaks: number[] = [];
    let prev = 0;
    let prev2 = 0;
    drive(m, onBeats(100, 20), 0, 12.5, (t) => {
      const x = Math.abs(localOffset(m, S_HEAD)[0]);
      if (t > 4 && prev > prev2 && prev >= x && prev > 0.01) peaks.push(t);
      prev2 = prev;
      prev = x;
    });
    expect(peaks.length).toBeGreaterThan(10);
    for (const t of peaks) {
      const q = (t - 1) / p;
      expect(Math.abs(q - Math.round(q)) * p).toBeLessThan(0.06);
    }
  });

  it('varies the size of each swing at random', () => {
    const xs = headAtBeats(1, 5).map(Math.abs);
    const lo = Math.min(...xs);
    const hi = Math.max(...xs);
    expect(hi - lo).toBeGreaterThan(0.2 * hi);
  });

  it('sways a phrase the same after a short or a long silence: no swing is drawn while none is seen', () => {
    // The same 16 beats at 100 bpm, begun 6 or 100 beats into the piece (both on an even beat, so the first swing goes the same way).
    const phrase = (start: number): number[] => {
      const m = quietMapper({ sway: 1 }, 7);
      m.setBeatGrid([{ time: 0, bpm: 100 }], 1);
      const out: number[] = [];
      const at = new Set<number>();
      for (let b = 2; b < 16; b++) at.add(Math.round((start + b * 0.6) * 480));
      drive(m, onBeats(100, 16, start), 0, start + 16 * 0.6, (t) => {
        if (at.has(Math.round(t * 480))) out.push(localOffset(m, S_HEAD)[0]);
      });
      return out;
    };
    const soon = phrase(1 + 6 * 0.6);
    const late = phrase(1 + 100 * 0.6);
    expect(soon.length).toBe(14);
    for (let k = 0; k < soon.length; k++) expect(late[k], `swing ${k}`).toBeCloseTo(soon[k], 6);
  });

  it('draws the swings from the seed: the same seed repeats them, another changes them', () => {
    expect(headAtBeats(1, 9)).toEqual(headAtBeats(1, 9));
    expect(headAtBeats(1, 10)).not.toEqual(headAtBeats(1, 9));
  });

  it('swings more with a larger sway setting and not at all at zero', () => {
    const small = headAtBeats(0.3, 4).map(Math.abs);
    const big = headAtBeats(1, 4).map(Math.abs);
    for (let k = 0; k < small.length; k++) expect(big[k]).toBeCloseTo(small[k] / 0.3, 6);
    for (const x of headAtBeats(0, 4)) expect(x).toBe(0);
  });

  it('keeps the head still in silence and stops swaying after the music stops', () => {
    const m = quietMapper({ sway: 1 });
    drive(m, [], 0, 3);
    expect(localOffset(m, S_HEAD)[0]).toBe(0);
    drive(m, onBeats(120, 8, 3), 3, 20);
    expect(localOffset(m, S_HEAD)[0]).toBe(0);
  });

  it('sways with the live beat too, in time with what is played', () => {
    const m = quietMapper({ sway: 1 }, 2);
    const ev = onBeats(110, 30);
    const p = 60 / 110;
    const xs: number[] = [];
    drive(m, ev, 0, 1 + 30 * p, (t) => {
      const q = (t - 1) / p;
      if (q > 10 && Math.abs(q - Math.round(q)) * p < 0.5 / 480) xs.push(localOffset(m, S_HEAD)[0]);
    });
    expect(xs.length).toBeGreaterThan(15);
    for (let k = 1; k < xs.length; k++) expect(Math.sign(xs[k])).toBe(-Math.sign(xs[k - 1]));
    expect(m.beatPeriod).toBeCloseTo(p, 2);
  });
});
