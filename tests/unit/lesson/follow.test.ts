import { describe, expect, it } from 'vitest';
import { noteOn } from '../../../src/midi/events.ts';
import { Rng } from '../../../src/mapping/rng.ts';
import { referencePositions, WaitFollower, type NoteOnLike } from '../../../src/lesson/follow.ts';

const n = (time: number, pitch: number, velocity = 80): NoteOnLike => ({ time, pitch, velocity });

/** C D E, then a C-E-G chord at 1.5 s, then F at 2 s. */
const REF = [n(0.5, 60), n(1, 62), n(1.25, 64), n(1.5, 60), n(1.51, 64), n(1.52, 67), n(2, 65)];

describe('WaitFollower: follow mode (issue 5 item 7)', () => {
  it('runs the reference at the chosen tempo whatever the student plays', () => {
    const f = new WaitFollower(REF);
    f.start(10, { mode: 'follow', rate: 0.5 });
    expect(f.position(10)).toBe(0);
    f.noteOn(10.3, 71); // wrong
    expect(f.position(12)).toBeCloseTo(1, 12);
    expect(f.position(16)).toBeCloseTo(3, 12);
    expect(f.waiting(12)).toBe(false);
  });

  it('says how late each note came against the running reference', () => {
    const f = new WaitFollower(REF);
    f.start(0, { mode: 'follow' });
    const m = f.noteOn(0.58, 60);
    expect(m.kind).toBe('match');
    expect(m.error).toBeCloseTo(0.08, 9);
    const e = f.noteOn(0.96, 62);
    expect(e.error).toBeCloseTo(-0.04, 9);
    // A note far past its time is missed; its pitch then matches nothing.
    expect(f.noteOn(1.95, 62).kind).toBe('wrong');
  });
});

describe('WaitFollower: wait mode (issue 5 item 7)', () => {
  it('stops the reference at the next note until the student plays it, then goes on from that note', () => {
    const f = new WaitFollower(REF);
    f.start(0, { mode: 'wait' });
    expect(f.position(0.3)).toBeCloseTo(0.3, 12);
    expect(f.position(0.5)).toBeCloseTo(0.5, 12);
    expect(f.position(3)).toBeCloseTo(0.5, 12); // waiting for C
    expect(f.waiting(3)).toBe(true);
    expect(f.awaited(f.nextGroup(3), 3)).toEqual([60]);
    const m = f.noteOn(3, 60);
    expect(m).toMatchObject({ kind: 'match', completes: true, group: 0 });
    expect(m.error).toBeCloseTo(2.5, 9); // the teacher waited 2.5 s
    expect(f.position(3.25)).toBeCloseTo(0.75, 12);
    expect(f.position(4)).toBeCloseTo(1, 12); // and waits for D
  });

  it('is not released by a wrong note', () => {
    const f = new WaitFollower(REF);
    f.start(0);
    expect(f.noteOn(1, 61).kind).toBe('wrong');
    expect(f.noteOn(1.1, 72).kind).toBe('wrong');
    expect(f.position(2)).toBeCloseTo(0.5, 12);
    expect(f.wrong).toBe(2);
  });

  it('follows a student who has moved on: two notes that continue the piece pass the note missed', () => {
    const f = new WaitFollower(REF);
    f.start(0);
    f.noteOn(0.6, 60); // C
    expect(f.position(3)).toBeCloseTo(1, 12); // waiting for D, which the student never plays
    expect(f.noteOn(3, 64).kind).toBe('match'); // E, early enough to count for its own note
    expect(f.noteOn(3.5, 60).kind).toBe('wrong'); // the chord's C: still waiting for D
    expect(f.position(3.55)).toBeCloseTo(1, 12);
    const m = f.noteOn(3.6, 67); // and its G: the student has moved on
    expect(m).toMatchObject({ kind: 'match', group: 3, completes: true, error: 0, skipped: 1 });
    expect(f.skipped).toBe(1);
    expect(f.wrong, 'the chord note that looked wrong counts for its chord').toBe(0);
    expect(f.isPlayed(1), 'D was passed, not played').toBe(false);
    expect(f.position(3.9)).toBeCloseTo(1.8, 12); // on from the chord's onset, at once
    expect(f.position(5)).toBeCloseTo(2, 12); // and waiting for F
  });

  it('moves on in a fast passage, where the notes played early use up no look-ahead', () => {
    // Thirty notes 0.08 s apart; the student plays all on time but the second. Waiting for
    // it, the three after it fall in the early window (0.3 s) and are played early.
    const fast = Array.from({ length: 30 }, (_, i) => n(0.5 + i * 0.08, 50 + i));
    const f = new WaitFollower(fast);
    f.start(0);
    for (let i = 0; i < 30; i++) if (i !== 1) f.noteOn(0.5 + i * 0.08 + 0.01, 50 + i);
    expect(f.skipped).toBe(1);
    expect(f.wrong).toBe(0);
    expect(f.played).toBe(29);
  });

  it('moves on past up to three groups left out, and across a pitch the piece repeats', () => {
    // C D E F G A B C: the student leaves out D E F and plays on from G.
    const scale = [60, 62, 64, 65, 67, 69, 71, 72].map((p, i) => n(0.5 + i * 0.5, p));
    const a = new WaitFollower(scale);
    a.start(0);
    a.noteOn(0.5, 60);
    a.noteOn(5, 67);
    expect(a.noteOn(5.4, 69)).toMatchObject({ kind: 'match', skipped: 3 });
    expect(a.position(5.4)).toBeCloseTo(3, 12);
    // C D E F E G: the student leaves out D and E, then plays F E G (E again, later).
    const tune = [60, 62, 64, 65, 64, 67].map((p, i) => n(0.5 + i * 0.5, p));
    const b = new WaitFollower(tune);
    b.start(0);
    b.noteOn(0.5, 60);
    b.noteOn(4, 65);
    expect(b.noteOn(4.4, 64)).toMatchObject({ kind: 'match', group: 4, skipped: 2 });
    expect(b.noteOn(4.8, 67)).toMatchObject({ kind: 'match', group: 5, completes: true });
    expect(b.wrong).toBe(0);
  });

  it('does not move on for two keys smudged together, a note remembered long ago, or across a mode switch', () => {
    const scale = [60, 62, 64, 65, 67, 69].map((p, i) => n(0.5 + i * 0.5, p));
    const f = new WaitFollower(scale);
    f.start(0);
    f.noteOn(0.5, 60); // waiting for D from 1 s on
    f.noteOn(3, 64);
    f.noteOn(3.005, 65); // E and F with one finger
    expect(f.position(4)).toBeCloseTo(1, 12);
    f.noteOn(10, 67); // F (65) was remembered 7 s ago: G does not continue it
    expect(f.position(11)).toBeCloseTo(1, 12);
    f.noteOn(12, 64);
    f.setMode(12.1, 'follow');
    f.setMode(12.2, 'wait');
    expect(f.position(13)).toBeCloseTo(1.5, 12); // waiting for E now
    f.noteOn(13, 65); // F: the E struck before the switches is forgotten, so F alone moves nothing
    expect(f.position(13.5)).toBeCloseTo(1.5, 12);
    expect(f.skipped).toBe(0);
  });

  it('is not moved on by a stray note, nor by two that do not continue each other', () => {
    const f = new WaitFollower(REF);
    f.start(0);
    f.noteOn(0.6, 60);
    f.noteOn(2, 67); // G of the chord ahead…
    f.noteOn(2.2, 61); // …then a note that is nowhere: nothing follows from the G
    f.noteOn(2.4, 60); // C of the chord ahead, alone
    expect(f.position(3)).toBeCloseTo(1, 12);
    f.noteOn(3, 71);
    f.noteOn(3.2, 65); // F (two groups ahead)…
    f.noteOn(3.4, 67); // …then the chord's G, which comes before it: not a continuation
    expect(f.position(4)).toBeCloseTo(1, 12);
    // The same key twice is not a continuation either.
    f.noteOn(4, 67);
    f.noteOn(4.2, 67);
    expect(f.position(5)).toBeCloseTo(1, 12);
    expect(f.skipped).toBe(0);
    expect(f.wrong).toBe(8);
  });

  it('does not stop at a note played a little early', () => {
    const f = new WaitFollower(REF);
    f.start(0);
    const m = f.noteOn(0.35, 60); // 150 ms early
    expect(m.completes).toBe(true);
    expect(m.error).toBeCloseTo(-0.15, 9);
    expect(f.position(0.9)).toBeCloseTo(0.9, 12);
    // Far too early is not that note.
    expect(f.noteOn(0.4, 64).kind).toBe('wrong');
  });

  it('waits for most of a chord, struck together in any order', () => {
    const f = new WaitFollower(REF);
    f.start(0);
    f.noteOn(0.5, 60);
    f.noteOn(1, 62);
    f.noteOn(1.25, 64);
    expect(f.position(5)).toBeCloseTo(1.5, 12); // the C-E-G chord
    expect(f.awaited(f.nextGroup(5), 5)).toEqual([60, 64, 67]);
    expect(f.noteOn(5, 67).completes).toBe(false);
    expect(f.position(5.2)).toBeCloseTo(1.5, 12);
    expect(f.needed(f.nextGroup(5.2))).toBe(2);
    const m = f.noteOn(5.3, 60); // G then C: two of three, in reverse order
    expect(m.completes).toBe(true);
    expect(f.position(5.5)).toBeCloseTo(1.7, 12);
  });

  it('does not count chord notes struck too far apart as one chord', () => {
    const f = new WaitFollower(REF, { playWindow: 0.5 });
    f.start(0, { position: 1.4 });
    f.noteOn(2, 60);
    expect(f.noteOn(2.8, 64).completes).toBe(false); // C is 0.8 s old
    expect(f.position(3)).toBeCloseTo(1.5, 12);
    expect(f.noteOn(3.1, 67).completes).toBe(true); // E and G together
  });

  it('keeps the position continuous through tempo and mode changes', () => {
    const f = new WaitFollower(REF);
    f.start(0, { rate: 1 });
    f.noteOn(0.5, 60);
    f.setRate(0.7, 2);
    expect(f.position(0.7)).toBeCloseTo(0.7, 12);
    expect(f.position(0.8)).toBeCloseTo(0.9, 12);
    expect(f.position(1)).toBeCloseTo(1, 12); // waits for D
    f.setMode(1.5, 'follow');
    expect(f.position(1.5)).toBeCloseTo(1, 12);
    expect(f.position(1.75)).toBeCloseTo(1.5, 12);
    f.setMode(1.75, 'wait'); // waits at the next group not played: the chord at 1.5
    expect(f.position(3)).toBeCloseTo(1.5, 12);
  });

  it('takes live events from the student only, not the teacher’s file playback', () => {
    const f = new WaitFollower(REF);
    f.start(0);
    expect(f.add(noteOn(0.5, 60, 80, 'file'))).toBeNull();
    expect(f.position(1)).toBeCloseTo(0.5, 12);
    expect(f.add(noteOn(1, 60, 80, 'keys'))?.completes).toBe(true);
  });
});

describe('referencePositions: the position is a function of the notes and the time', () => {
  it('gives the same positions however often it is asked', () => {
    // Sixty different keys, so only the skipped note itself can release the clock.
    const rng = new Rng(5);
    const ref: NoteOnLike[] = [];
    for (let i = 0; i < 60; i++) ref.push(n(0.5 + i * 0.4 + rng.next() * 0.1, 30 + i));
    const played = ref.filter((_, i) => i % 7 !== 3).map((r, i) => n(r.time * 1.3 + 0.2 + (i % 3) * 0.05, r.pitch));
    const fine: number[] = [];
    for (let t = 0; t <= 40; t += 0.01) fine.push(t);
    const coarse = fine.filter((_, i) => i % 37 === 0);
    const a = referencePositions(ref, played, fine, { mode: 'wait' });
    const b = referencePositions(ref, played, coarse, { mode: 'wait' });
    coarse.forEach((_, k) => expect(b[k]).toBeCloseTo(a[k * 37], 12));
    // Never backwards; past every note left out (the student plays on, so the teacher moves
    // on), to wait at the last note, which is left out too (59 % 7 === 3).
    for (let i = 1; i < a.length; i++) expect(a[i]).toBeGreaterThanOrEqual(a[i - 1] - 1e-12);
    expect(a.at(-1)).toBeCloseTo(ref[59].time, 12);
  });
});
