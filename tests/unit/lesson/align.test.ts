import { describe, expect, it } from 'vitest';
import { Rng } from '../../../src/mapping/rng.ts';
import { align, NOTE_EXTRA, NOTE_MATCHED, NOTE_MISSED, NOTE_WRONG, type Alignment } from '../../../src/lesson/align.ts';
import type { NoteOnLike } from '../../../src/lesson/follow.ts';
import { seededPiece, type RefNote } from './helpers.ts';

const REF = seededPiece(21, 16); // 16 bars, 4 phrases, 32 s
const MELODY = REF.filter((n) => n.pitch >= 62);

/** The reference played back as note-ons, with ±`jitter` s of seeded timing noise, shifted by `offset`, stretched by `scale`. */
function perform(ref: readonly RefNote[], { seed = 1, jitter = 0.003, offset = 0.7, scale = 1 } = {}): NoteOnLike[] {
  const rng = new Rng(seed);
  return ref.map((n) => ({ time: offset + n.time * scale + (rng.next() * 2 - 1) * jitter, pitch: n.pitch, velocity: n.velocity }));
}

function indexOf(a: Alignment, n: { time: number; pitch: number }): number {
  return a.ref.findIndex((r) => r.pitch === n.pitch && Math.abs(r.time - n.time) < 1e-9);
}

describe('align: a perfect take (issue 5 item 8)', () => {
  it('matches every note, with no error of any kind and deviations within the noise', () => {
    const a = align(REF, perform(REF));
    expect(a.total).toMatchObject({ notes: REF.length, matched: REF.length, missed: 0, wrong: 0, extra: 0 });
    expect(Math.abs(a.total.timing.maxMs)).toBeLessThan(7);
    expect(Math.abs(a.total.rawTiming.maxMs)).toBeLessThan(7);
    expect(a.total.velocityMeanAbs).toBe(0);
    expect(a.tempo.scale).toBeCloseTo(1, 3);
    expect(a.tempo.offset).toBeCloseTo(0.7, 2);
    // Each matched pair is the same note.
    for (let i = 0; i < a.ref.length; i++) {
      const j = a.refPartner[i];
      expect(a.perf[j].pitch).toBe(a.ref[i].pitch);
      expect(Math.abs(a.perf[j].time - 0.7 - a.ref[i].time)).toBeLessThan(0.004);
    }
  });

  it('splits the reference into its phrases: at the rests, every 4 bars', () => {
    const a = align(REF, perform(REF));
    expect(a.phrases.map((p) => p.start)).toEqual([0, 8, 16, 24]);
    expect(a.phrases.reduce((s, p) => s + p.notes, 0)).toBe(REF.length);
    // Without rests, long stretches are still cut every 4 bars.
    const legato = REF.map((n) => ({ ...n, end: n.time + 2.5 }));
    expect(align(legato, perform(legato)).phrases.map((p) => p.start)).toEqual([0, 8, 16, 24]);
    // A rest of a beat mid-phrase starts a new one; a shorter gap does not.
    const gap = REF.filter((n) => !(n.time >= 4 && n.time < 5));
    expect(align(gap, perform(gap)).phrases.map((p) => p.start)).toEqual([0, 5, 8, 16, 24]);
  });
});

describe('align: known injected errors are found exactly (issue 5 item 8)', () => {
  // Melody notes to shift (±80 ms), drop, and change in velocity; extras added far from the drops.
  const late = [MELODY[5], MELODY[40], MELODY[90]];
  const early = [MELODY[12], MELODY[66], MELODY[101]];
  const dropped = [MELODY[20], MELODY[52], MELODY[110]];
  const louder = [MELODY[30], MELODY[75]];
  const softer = [MELODY[8], MELODY[60], REF.find((n) => n.pitch < 60 && n.time === 10)!];
  const extraAt = [3.1, 11.6, 27.35];

  function erroneous(): NoteOnLike[] {
    const out: NoteOnLike[] = [];
    const rng = new Rng(9);
    for (const n of REF) {
      if (dropped.includes(n)) continue;
      let time = 0.5 + n.time + (rng.next() * 2 - 1) * 0.003;
      if (late.includes(n)) time += 0.08;
      if (early.includes(n)) time -= 0.08;
      let velocity = n.velocity;
      if (louder.includes(n)) velocity += 20;
      if (softer.includes(n)) velocity -= 20;
      out.push({ time, pitch: n.pitch, velocity });
    }
    // Extras: a key not sounding in the reference near there.
    for (const t of extraAt) out.push({ time: 0.5 + t, pitch: 90, velocity: 70 });
    return out;
  }

  const a = align(REF, erroneous());

  it('counts exactly the dropped notes as missed and the added ones as extra', () => {
    expect(a.total).toMatchObject({ notes: REF.length, matched: REF.length - 3, missed: 3, extra: 3, wrong: 0 });
    for (const n of dropped) expect(a.refStatus[indexOf(a, n)]).toBe(NOTE_MISSED);
    const extras = a.perf.filter((_, j) => a.perfStatus[j] === NOTE_EXTRA).map((p) => p.time - 0.5);
    expect(extras.map((t) => Math.round(t * 100) / 100)).toEqual(extraAt);
  });

  it('finds the shifted notes with their signs, early negative, and nothing else off', () => {
    for (const n of late) expect(a.timingMs[indexOf(a, n)]).toBeCloseTo(80, -1);
    for (const n of early) expect(a.timingMs[indexOf(a, n)]).toBeCloseTo(-80, -1);
    const shifted = new Set([...late, ...early].map((n) => indexOf(a, n)));
    for (let i = 0; i < a.ref.length; i++) {
      if (a.refStatus[i] !== NOTE_MATCHED || shifted.has(i)) continue;
      expect(Math.abs(a.timingMs[i])).toBeLessThan(10);
    }
    expect(Math.abs(a.total.timing.maxMs)).toBeGreaterThan(70);
  });

  it('finds the changed velocities and only those', () => {
    for (const n of louder) expect(a.velocityDelta[indexOf(a, n)]).toBe(20);
    for (const n of softer) expect(a.velocityDelta[indexOf(a, n)]).toBe(-20);
    let changed = 0;
    for (let i = 0; i < a.ref.length; i++) if (a.refStatus[i] === NOTE_MATCHED && a.velocityDelta[i] !== 0) changed++;
    expect(changed).toBe(louder.length + softer.length);
  });

  it('puts each error in its phrase', () => {
    const phraseOf = (t: number): number => Math.floor(t / 8);
    for (const p of a.phrases) {
      expect(p.missed).toBe(dropped.filter((n) => phraseOf(n.time) === p.index).length);
      expect(p.extra).toBe(extraAt.filter((t) => phraseOf(t) === p.index).length);
      const lateHere = late.filter((n) => phraseOf(n.time) === p.index).length;
      const earlyHere = early.filter((n) => phraseOf(n.time) === p.index).length;
      const expectedMean = (80 * (lateHere - earlyHere)) / p.matched;
      expect(p.timing.meanMs).toBeCloseTo(expectedMean, 0);
      if (lateHere + earlyHere > 0) expect(Math.abs(p.timing.maxMs)).toBeGreaterThan(70);
    }
  });

  it('tells a wrong key played in a note’s place from an extra note', () => {
    const wrongOnes = [MELODY[15], MELODY[70]];
    const perf = REF.map((n) => ({ time: 1 + n.time, pitch: wrongOnes.includes(n) ? n.pitch + 1 : n.pitch, velocity: n.velocity }));
    const w = align(REF, perf);
    expect(w.total).toMatchObject({ wrong: 2, missed: 0, extra: 0, matched: REF.length - 2 });
    for (const n of wrongOnes) {
      const i = indexOf(w, n);
      expect(w.refStatus[i]).toBe(NOTE_WRONG);
      expect(w.perf[w.refPartner[i]].pitch).toBe(n.pitch + 1);
    }
  });
});

describe('align: a wrong key names the note it was played for', () => {
  it('pairs a wrong key with the nearer pitch of a rolled chord, not the one struck closer in time', () => {
    // A rising line, then a rolled chord D4 + A5 (A5 30 ms after D4), then the line again.
    const line = [60, 64, 67, 72, 67, 64];
    const ref: RefNote[] = line.map((pitch, i) => ({ time: i * 0.5, end: i * 0.5 + 0.4, pitch, velocity: 80 }));
    ref.push({ time: 3, end: 3.4, pitch: 62, velocity: 80 }, { time: 3.03, end: 3.4, pitch: 81, velocity: 80 });
    for (let i = 0; i < line.length; i++) ref.push({ time: 3.5 + i * 0.5, end: 3.9 + i * 0.5, pitch: line[i], velocity: 80 });
    // The student plays the line right, and in the chord only D♯4, exactly when A5 was due.
    const perf = ref.filter((n) => n.pitch !== 62 && n.pitch !== 81).map((n) => ({ time: n.time, pitch: n.pitch, velocity: n.velocity }));
    perf.push({ time: 3.03, pitch: 63, velocity: 80 });
    perf.sort((a, b) => a.time - b.time);
    const a = align(ref, perf);
    const d4 = indexOf(a, { time: 3, pitch: 62 });
    const a5 = indexOf(a, { time: 3.03, pitch: 81 });
    expect(a.refStatus[d4], 'D♯4 was played for D4, a semitone away').toBe(NOTE_WRONG);
    expect(a.perf[a.refPartner[d4]].pitch).toBe(63);
    expect(a.refStatus[a5], 'A5 was not played').toBe(NOTE_MISSED);
    expect(a.total).toMatchObject({ wrong: 1, missed: 1, extra: 0, matched: 2 * line.length });
  });
});

describe('align: tempo and order (issue 5 item 8)', () => {
  it('measures a uniformly 10 % slower take as on time once tempo-normalised, and as dragging raw', () => {
    const a = align(REF, perform(REF, { scale: 1.1, offset: 1.3 }));
    expect(a.tempo.scale).toBeCloseTo(1.1, 3);
    expect(a.total).toMatchObject({ matched: REF.length, missed: 0, extra: 0, wrong: 0 });
    expect(Math.abs(a.total.timing.maxMs)).toBeLessThan(7);
    for (const p of a.phrases) expect(Math.abs(p.timing.meanMs)).toBeLessThan(3);
    // Raw: early in the first phrase, late in the last (the median note is on time).
    expect(a.phrases[0].rawTiming.meanMs).toBeLessThan(-800);
    expect(a.phrases[3].rawTiming.meanMs).toBeGreaterThan(800);
  });

  it('does not make the other phrases look early when one phrase is played late', () => {
    const perf = REF.map((n) => ({ time: 0.5 + n.time + (n.time >= 8 && n.time < 16 ? 0.06 : 0), pitch: n.pitch, velocity: n.velocity }));
    const a = align(REF, perf);
    expect(a.tempo.scale).toBeCloseTo(1, 6);
    expect(a.phrases.map((p) => Math.round(p.timing.meanMs))).toEqual([0, 60, 0, 0]);
  });

  it('matches chords played in another order, even rolled', () => {
    const perf: NoteOnLike[] = [];
    const rng = new Rng(4);
    for (const n of REF) {
      // Left-hand triads: top note first, 15 ms apart (reversed); melody unchanged.
      const rank = n.pitch < 60 ? REF.filter((m) => m.pitch < 60 && m.time === n.time && m.pitch > n.pitch).length : 0;
      perf.push({ time: 0.4 + n.time + rank * 0.015 + rng.next() * 0.002, pitch: n.pitch, velocity: n.velocity });
    }
    const a = align(REF, perf.sort((x, y) => x.time - y.time));
    expect(a.total).toMatchObject({ matched: REF.length, missed: 0, wrong: 0, extra: 0 });
    for (let i = 0; i < a.ref.length; i++) expect(a.perf[a.refPartner[i]].pitch).toBe(a.ref[i].pitch);
  });

  it('follows a student who drifts: slower and slower, then back', () => {
    // Up to 25 % slower in the middle (a smooth tempo curve), no other error.
    const warp = (t: number): number => t + (0.5 * (t * t / 2 - (t * t * t) / (3 * 32))) / 16;
    const perf = REF.map((n) => ({ time: 0.2 + warp(n.time), pitch: n.pitch, velocity: n.velocity }));
    const a = align(REF, perf);
    expect(a.total).toMatchObject({ matched: REF.length, missed: 0, wrong: 0, extra: 0 });
  });

  it('does not slip by a pattern in repetitive music when notes are dropped', () => {
    // An Alberti bass (C G E G) under a repeated C: every beat looks like every other.
    const ref: RefNote[] = [];
    for (let b = 0; b < 16; b++) {
      for (let e = 0; e < 8; e++) {
        const t = b * 2 + e * 0.25;
        ref.push({ time: t, end: t + 0.2, pitch: [48, 55, 52, 55][e % 4], velocity: 60 });
        if (e % 2 === 0) ref.push({ time: t, end: t + 0.45, pitch: 72, velocity: 80 });
      }
    }
    // Seeds 13 and 27 slip by a beat with a pitch-only alignment (timeWeight 0).
    for (const seed of [3, 13, 27]) {
      const rng = new Rng(seed);
      const perf: (NoteOnLike & { src: RefNote })[] = [];
      let dropped = 0;
      for (const n of ref) {
        if (rng.next() < 0.1) {
          dropped++;
          continue;
        }
        // 25 % slower by the end, ±40 ms of noise.
        perf.push({ time: 1 + (n.time + 0.004 * n.time * n.time) * 1.25 + (rng.next() * 2 - 1) * 0.04, pitch: n.pitch, velocity: n.velocity, src: n });
      }
      const a = align(ref, perf);
      expect(a.total).toMatchObject({ missed: dropped, extra: 0, wrong: 0 });
      for (let i = 0; i < a.ref.length; i++) if (a.refPartner[i] >= 0) expect((a.perf[a.refPartner[i]] as unknown as { src: RefNote }).src).toBe(a.ref[i]);
    }
  });

  it('copes with a take that stops half-way, and with warm-up notes before the piece', () => {
    const half = perform(REF).filter((n) => n.time < 0.7 + 15.9);
    const a = align(REF, half);
    expect(a.total.extra).toBe(0);
    expect(a.total.matched).toBe(REF.filter((n) => n.time < 15.9).length);
    expect(a.phrases[2].missed + a.phrases[3].missed).toBe(a.phrases[2].notes + a.phrases[3].notes);
    const rng = new Rng(8);
    const warm = Array.from({ length: 12 }, (_, k) => ({ time: k * 0.15, pitch: 30 + Math.floor(rng.next() * 60), velocity: 50 }));
    const b = align(REF, [...warm, ...perform(REF, { offset: 3 })]);
    expect(b.total).toMatchObject({ matched: REF.length, missed: 0, extra: 12 });
    // A long noodle before the piece (150 notes, beyond the band): the band widens and finds it.
    const long = Array.from({ length: 150 }, (_, k) => ({ time: k * 0.15, pitch: 30 + Math.floor(rng.next() * 60), velocity: 50 }));
    const c = align(REF, [...long, ...perform(REF, { offset: 24 })]);
    expect(c.total).toMatchObject({ matched: REF.length, missed: 0, extra: 150 });
  });

  it('pairs every played note with the very note it stands for, over thirty noisy random takes', () => {
    // Varied music, an Alberti bass and sixteenth-note scales; each take ×0.75–×1.35 slower or
    // faster, slowing down a further 25 % over the piece, ±40 ms of noise, 10 % of the notes
    // dropped and 10 % shifted by ±80 ms.
    const alberti = (bars: number): RefNote[] => {
      const out: RefNote[] = [];
      for (let b = 0; b < bars; b++) {
        for (let e = 0; e < 8; e++) {
          const t = b * 2 + e * 0.25;
          out.push({ time: t, end: t + 0.2, pitch: [48, 55, 52, 55][e % 4], velocity: 60 });
          if (e % 2 === 0) out.push({ time: t, end: t + 0.45, pitch: 72, velocity: 80 });
        }
      }
      return out;
    };
    const scales = (bars: number): RefNote[] => {
      const sc = [60, 62, 64, 65, 67, 69, 71, 72, 74, 72, 71, 69, 67, 65, 64, 62];
      const out: RefNote[] = [];
      for (let b = 0; b < bars; b++) for (let e = 0; e < 16; e++) out.push({ time: b * 2 + e * 0.125, end: b * 2 + e * 0.125 + 0.1, pitch: sc[e], velocity: 70 });
      return out;
    };
    let wrongPairs = 0;
    let notes = 0;
    for (const make of [(s: number) => seededPiece(s, 16), alberti, scales]) {
      for (let seed = 1; seed <= 10; seed++) {
        const rng = new Rng(seed * 7);
        const ref = make === alberti || make === scales ? make(16) : make(seed);
        const scale = 0.75 + rng.next() * 0.6;
        const perf: (NoteOnLike & { src: RefNote })[] = [];
        for (const n of ref) {
          if (rng.next() < 0.1) continue;
          const shift = rng.next() < 0.1 ? (rng.next() < 0.5 ? -0.08 : 0.08) : 0;
          perf.push({ time: 1 + (n.time + 0.004 * n.time * n.time) * scale + (rng.next() * 2 - 1) * 0.04 + shift, pitch: n.pitch, velocity: n.velocity, src: n });
        }
        const a = align(ref, perf);
        for (let j = 0; j < a.perf.length; j++) {
          const i = a.perfPartner[j];
          if (a.perfStatus[j] !== NOTE_MATCHED || (a.perf[j] as unknown as { src: RefNote }).src !== a.ref[i]) wrongPairs++;
        }
        notes += ref.length;
      }
    }
    expect(notes).toBeGreaterThan(6000);
    expect(wrongPairs).toBe(0);
  });

  it('handles empty inputs', () => {
    const none = align(REF, []);
    expect(none.total).toMatchObject({ matched: 0, missed: REF.length, extra: 0 });
    const nothing = align([], perform(REF.slice(0, 10)));
    expect(nothing.total).toMatchObject({ notes: 0, extra: 10 });
    expect(nothing.phrases).toEqual([]);
  });

  it('aligns a long piece (20 000 notes) with errors in about linear time', () => {
    const big = seededPiece(3, 1500);
    const rng = new Rng(2);
    const perf: NoteOnLike[] = [];
    let dropped = 0;
    for (const n of big) {
      if (rng.next() < 0.02) {
        dropped++;
        continue;
      }
      perf.push({ time: 2 + n.time * 1.05 + (rng.next() * 2 - 1) * 0.01, pitch: n.pitch, velocity: n.velocity });
    }
    const t0 = performance.now();
    const a = align(big, perf);
    const ms = performance.now() - t0;
    expect(big.length).toBeGreaterThan(20_000);
    expect(a.total).toMatchObject({ missed: dropped, wrong: 0, extra: 0, matched: perf.length });
    expect(a.tempo.scale).toBeCloseTo(1.05, 3);
    expect(ms).toBeLessThan(5000);
  });
});
