import { describe, expect, it } from 'vitest';
import { Rng } from '../../../src/mapping/rng.ts';
import { CHASE_MIN_S, LATE_SKIP_S, MIN_LOOP_S, Transport } from '../../../src/player/transport.ts';
import type { Piece } from '../../../src/player/piece.ts';
import { checkBalanced, Heard, listNotes, makePiece, note, randomPiece } from './helpers.ts';

const TICK = 0.025;
const HORIZON = 0.15;
const TOL = 1e-9;

/** Drive the transport like the player does: a tick every `step()` seconds from `from` to `to`. */
function run(t: Transport, out: Heard, from: number, to: number, step: () => number = () => TICK, horizon = HORIZON): number {
  let now = from;
  while (now < to) {
    t.schedule(now, horizon, out);
    now += step();
  }
  t.schedule(to, horizon, out);
  return to;
}

/** The pitches struck per note, as the piece lists them (start order). */
function strikes(piece: Piece, from = 0, to = Infinity): { pitch: number; start: number }[] {
  return listNotes(piece).filter((n) => n.start >= from && n.start < to).map((n) => ({ pitch: n.pitch, start: n.start }));
}

describe('Transport: playing straight through', () => {
  it('strikes every note once, at its time, and releases it at its end', () => {
    const piece = makePiece([note(60, 0, 0.5), note(64, 0.5, 1), note(67, 1, 2.25, 100, 'R')]);
    const t = new Transport(piece);
    const out = new Heard();
    t.play(10, out);
    run(t, out, 10, 13);
    const seen = out.ordered().map((e) => [e.event.kind, 'note' in e.event ? e.event.note : -1, e.pageTime]);
    expect(seen).toEqual([
      ['noteOn', 60, 10],
      ['noteOff', 60, 10.5],
      ['noteOn', 64, 10.5],
      ['noteOff', 64, 11],
      ['noteOn', 67, 11],
      ['noteOff', 67, 12.25],
    ]);
    expect(t.playing).toBe(false);
    expect(t.position(13)).toBe(piece.duration);
  });

  it('marks every event as the file\'s and carries the hand and velocity the piece gives', () => {
    const piece = makePiece([note(72, 0, 0.2, 101, 'R', 0), note(40, 0.1, 0.3, 33, 'L', 1), note(50, 0.2, 0.4, 64, undefined, 2)]);
    const t = new Transport(piece);
    const out = new Heard();
    t.play(0, out);
    run(t, out, 0, 1);
    const ons = out.ons().map((e) => e.event);
    expect(ons.map((e) => e.source)).toEqual(['file', 'file', 'file']);
    expect(ons.map((e) => (e.kind === 'noteOn' ? [e.note, e.rawVelocity, e.channel, e.hand] : null))).toEqual([
      [72, 101, 0, 'R'],
      [40, 33, 1, 'L'],
      [50, 64, 2, undefined],
    ]);
    expect(ons[2].kind === 'noteOn' && 'hand' in ons[2]).toBe(false);
  });

  it('loses or doubles no note over many scheduling calls at random intervals', () => {
    const piece = randomPiece(7, 600, 30);
    // Reference: one call that schedules the whole piece at once.
    const refT = new Transport(piece);
    const ref = new Heard();
    refT.play(100, ref);
    refT.schedule(100, 1000, ref);
    expect(ref.ons().length).toBe(piece.notes.count);

    for (const seed of [1, 2, 3]) {
      const rng = new Rng(seed);
      const t = new Transport(piece);
      const out = new Heard();
      t.play(100, out);
      run(t, out, 100, 140, () => 0.001 + rng.next() * 0.12, 0.05 + rng.next() * 0.1);
      const ons = out.ons();
      expect(ons.length).toBe(piece.notes.count);
      // The same strikes at the same times as the reference, whatever the call pattern.
      expect(ons.map((e) => e.event.kind === 'noteOn' && e.event.note)).toEqual(ref.ons().map((e) => e.event.kind === 'noteOn' && e.event.note));
      const refOns = ref.ons();
      let worst = 0;
      for (let i = 0; i < ons.length; i++) worst = Math.max(worst, Math.abs(ons[i].pageTime - refOns[i].pageTime));
      expect(worst).toBeLessThan(1e-9);
      expect(out.kinds('noteOff').length).toBe(ref.kinds('noteOff').length);
      expect(checkBalanced(out.ordered())).toEqual([]);
    }
  });

  it('emits events in time order and never before the window it was asked for', () => {
    const piece = randomPiece(11, 300, 20);
    const t = new Transport(piece);
    const rng = new Rng(5);
    let now = 0;
    let last = -Infinity;
    t.play(0, new Heard());
    const out = {
      event(ev: { pageTime: number }) {
        expect(ev.pageTime).toBeGreaterThanOrEqual(last - TOL);
        expect(ev.pageTime).toBeLessThanOrEqual(now + HORIZON + TOL);
        last = ev.pageTime;
      },
      retract() {
        throw new Error('straight play takes nothing back');
      },
    };
    while (t.playing) {
      t.schedule(now, HORIZON, out);
      now += rng.next() * 0.1;
    }
    expect(now).toBeGreaterThan(piece.duration - 0.2);
  });

  it('holds a key struck again while down until the last of its notes ends', () => {
    const piece = makePiece([note(60, 0, 1), note(60, 0.5, 2)]);
    const t = new Transport(piece);
    const out = new Heard();
    t.play(0, out);
    run(t, out, 0, 3);
    const seq = out.ordered().map((e) => [e.event.kind, e.pageTime]);
    expect(seq).toEqual([
      ['noteOn', 0],
      ['noteOn', 0.5],
      ['noteOff', 2],
    ]);
  });

  it('plays the sustain pedal at its times and lifts it at the end', () => {
    const piece = makePiece([note(60, 0, 1)], [{ time: 0.25, channel: 0, down: true }], 2);
    const t = new Transport(piece);
    const out = new Heard();
    t.play(0, out);
    run(t, out, 0, 3);
    const ped = out.kinds('pedal').map((e) => [e.event.kind === 'pedal' && e.event.down, e.pageTime]);
    expect(ped).toEqual([
      [true, 0.25],
      [false, 2],
    ]);
  });

  it('starts again from the top after the end', () => {
    const piece = makePiece([note(60, 0, 0.5)], [], 1);
    const t = new Transport(piece);
    const out = new Heard();
    t.play(0, out);
    run(t, out, 0, 2);
    expect(t.playing).toBe(false);
    t.play(5, out);
    run(t, out, 5, 6);
    expect(out.ons().map((e) => e.pageTime)).toEqual([0, 5]);
  });
});

describe('Transport: tempo', () => {
  it('plays at ×0.5 twice as long and at ×2 half as long', () => {
    const piece = makePiece([note(60, 0, 1), note(62, 1, 2), note(64, 2, 3)]);
    for (const rate of [0.5, 2]) {
      const t = new Transport(piece);
      const out = new Heard();
      t.setRate(rate, 0, out);
      t.play(0, out);
      run(t, out, 0, 7);
      expect(out.ons().map((e) => e.pageTime)).toEqual([0, 1 / rate, 2 / rate]);
      expect(out.kinds('noteOff').at(-1)?.pageTime).toBeCloseTo(3 / rate, 9);
    }
  });

  it('clamps the tempo to ×0.5–×2', () => {
    const t = new Transport(makePiece([note(60, 0, 1)]));
    const out = new Heard();
    t.setRate(5, 0, out);
    expect(t.rate).toBe(2);
    t.setRate(0.1, 0, out);
    expect(t.rate).toBe(0.5);
    t.setRate(Number.NaN, 0, out);
    expect(t.rate).toBe(1);
  });

  it('changes tempo mid-piece with the position continuous and nothing taken back', () => {
    const notes = [];
    for (let i = 0; i < 40; i++) notes.push(note(60 + (i % 12), i * 0.25, i * 0.25 + 0.2));
    const piece = makePiece(notes);
    const t = new Transport(piece);
    const out = new Heard();
    t.play(0, out);
    run(t, out, 0, 2.01);
    const before = t.position(2.01);
    t.setRate(2, 2.01, out);
    // Continuous: the position a moment later has moved by no more than the faster rate allows.
    expect(t.position(2.01)).toBeCloseTo(before, 9);
    expect(t.position(2.02)).toBeGreaterThan(before);
    expect(t.position(2.02) - before).toBeLessThanOrEqual(0.01 * 2 + TOL);
    run(t, out, 2.01, 10);
    expect(out.retractions).toEqual([]);
    const ons = out.ons();
    expect(ons.length).toBe(40);
    // Old spacing (0.25 s) until the frontier, new (0.125 s) after it: the change lands within one horizon.
    const gaps = ons.slice(1).map((e, i) => e.pageTime - ons[i].pageTime);
    const firstFast = gaps.findIndex((g) => Math.abs(g - 0.125) < 1e-9);
    expect(firstFast).toBeGreaterThan(0);
    expect(ons[firstFast].pageTime).toBeLessThanOrEqual(2.01 + HORIZON + 0.25 + TOL);
    expect(gaps.slice(firstFast + 1).every((g) => Math.abs(g - 0.125) < 1e-9)).toBe(true);
    expect(checkBalanced(out.ordered())).toEqual([]);
  });
});

describe('Transport: pause and resume', () => {
  it('releases what sounds at the pause and plays nothing after it', () => {
    const piece = makePiece([note(60, 0, 2), note(64, 0.5, 3), note(67, 1.05, 1.5)], [{ time: 0.2, channel: 0, down: true }], 4);
    const t = new Transport(piece);
    const out = new Heard();
    t.play(0, out);
    run(t, out, 0, 1);
    // 67 at 1.05 is already scheduled (horizon 0.15): pausing at 1.0 must take it back.
    expect(out.ons().some((e) => e.event.kind === 'noteOn' && e.event.note === 67)).toBe(true);
    t.pause(1, out);
    expect(out.retractions.at(-1)).toBeLessThan(1.05);
    expect(out.events.every((e) => e.pageTime <= 1)).toBe(true);
    expect(out.ons().map((e) => e.event.kind === 'noteOn' && e.event.note)).toEqual([60, 64]);
    expect(checkBalanced(out.ordered())).toEqual([]);
    const releases = out.ordered().filter((e) => e.pageTime === 1).map((e) => e.event.kind);
    expect(releases).toEqual(['noteOff', 'noteOff', 'pedal']);
    expect(t.playing).toBe(false);
    expect(t.position(50)).toBeCloseTo(1, 9);
    run(t, out, 1, 5);
    expect(out.events.every((e) => e.pageTime <= 1)).toBe(true);
  });

  it('resumes where it paused with the pedal as the piece has it, striking again at once a note that still sounds for a second', () => {
    const piece = makePiece([note(60, 0, 2), note(64, 1.5, 2), note(67, 2, 2.5)], [{ time: 0.2, channel: 0, down: true }], 3);
    const t = new Transport(piece);
    const out = new Heard();
    t.play(0, out);
    run(t, out, 0, 1);
    t.pause(1, out);
    t.play(10, out);
    run(t, out, 10, 13);
    const after = out.ordered().filter((e) => e.pageTime >= 10);
    expect(after[0].event.kind).toBe('pedal');
    expect(after[0].event.kind === 'pedal' && after[0].event.down).toBe(true);
    // 60 (0–2 s) was sounding at the pause, with 1 s still to go: it is heard again at once.
    expect(out.ons().filter((e) => e.pageTime >= 10).map((e) => [e.event.kind === 'noteOn' && e.event.note, e.pageTime])).toEqual([
      [60, 10],
      [64, 10.5],
      [67, 11],
    ]);
    expect(checkBalanced(out.ordered())).toEqual([]);
  });
});

describe('Transport: seek', () => {
  it('jumps with an all-notes-off and plays on from there, striking at once only the old notes that sound on for half a second or more', () => {
    const notes = [];
    for (let i = 0; i < 20; i++) notes.push(note(48 + i, i * 0.5, i * 0.5 + 1.2));
    const piece = makePiece(notes);
    const t = new Transport(piece);
    const out = new Heard();
    t.play(0, out);
    run(t, out, 0, 2);
    // The player seeks a little ahead of its clock (what is heard sooner is already on its way).
    t.seek(6.3, 2.01, out);
    run(t, out, 2.01, 9);
    const ordered = out.ordered();
    const off = ordered.findIndex((e) => e.event.kind === 'allNotesOff');
    expect(ordered[off].pageTime).toBe(2.01);
    // Sounding at 6.3 s: the notes of 5.5 s (0.4 s left: not struck) and 6 s (0.9 s left: struck
    // at the seek). Then the notes from 6.5 s on, the first 0.2 s later.
    const later = out.ons().filter((e) => e.pageTime >= 2.01);
    expect(later[0].pieceTime).toBe(6);
    expect(later[0].pageTime).toBe(2.01);
    expect(later[1].pieceTime).toBe(6.5);
    expect(later[1].pageTime).toBeCloseTo(2.21, 9);
    expect(later.slice(1).map((e) => e.pieceTime)).toEqual(strikes(piece, 6.3).map((s) => s.start));
    // Before the seek: exactly what had been heard by then.
    expect(out.ons().filter((e) => e.pageTime < 2.01).map((e) => e.pieceTime)).toEqual([0, 0.5, 1, 1.5, 2]);
    expect(checkBalanced(ordered)).toEqual([]);
  });

  it('seeking backwards many times at random never leaves a key or pedal down', () => {
    const piece = randomPiece(21, 400, 20);
    const rng = new Rng(99);
    const t = new Transport(piece);
    const out = new Heard();
    let now = 0;
    t.play(now, out);
    for (let k = 0; k < 60; k++) {
      const until = now + rng.next() * 0.8;
      now = run(t, out, now, until, () => 0.01 + rng.next() * 0.04);
      t.seek(rng.next() * piece.duration, now, out);
    }
    t.pause(now, out);
    expect(checkBalanced(out.ordered())).toEqual([]);
    // A seek strikes a note begun before its target only when it sounds on past it by
    // CHASE_MIN_S or more, and then at the seek itself; every such note is struck.
    const list = listNotes(piece);
    const seeks = out.kinds('allNotesOff').map((e) => ({ at: e.pageTime, to: e.pieceTime }));
    let chased = 0;
    for (let k = 0; k < seeks.length; k++) {
      const end = k + 1 < seeks.length ? seeks[k + 1].at : Infinity;
      const { at, to } = seeks[k];
      const struck = new Set<string>();
      for (const e of out.ons()) {
        if (e.pageTime < at || e.pageTime >= end || e.pieceTime >= to || e.event.kind !== 'noteOn') continue;
        const pitch = e.event.note;
        const n = list.find((x) => x.start === e.pieceTime && x.pitch === pitch)!;
        expect(n.end - to).toBeGreaterThanOrEqual(CHASE_MIN_S - 1e-9);
        expect(e.pageTime).toBe(at);
        struck.add(`${n.pitch}@${n.start}`);
      }
      if (at >= now) continue; // the last seek, cut by the pause
      for (const n of list) if (n.start < to && n.end - to >= CHASE_MIN_S + 1e-9) expect(struck.has(`${n.pitch}@${n.start}`), `${n.pitch} at ${n.start} sounding at the seek to ${to}`).toBe(true);
      chased += struck.size;
    }
    expect(chased, 'the test met notes to strike again').toBeGreaterThan(10);
  });

  it('while paused moves the position only', () => {
    const t = new Transport(makePiece([note(60, 0, 1)], [], 5));
    const out = new Heard();
    t.seek(3, 0, out);
    expect(out.events).toEqual([]);
    expect(t.position(0)).toBe(3);
    t.seek(99, 0, out);
    expect(t.position(0)).toBe(5);
  });
});

describe('Transport: loop', () => {
  const notes = [note(60, 0, 0.4), note(62, 0.5, 0.9), note(64, 1, 1.8), note(65, 1.5, 1.9), note(67, 2, 2.4)];

  /** `piece` played from 0 with the loop [a, b) set, paused at `until`: [pitch, page time] of each strike. */
  function playLooped(piece: Piece, a: number, b: number, until: number): { t: Transport; out: Heard; ons: (number | false)[][] } {
    const t = new Transport(piece);
    const out = new Heard();
    expect(t.setLoop({ a, b }, 0, out)).toBe(true);
    t.play(0, out);
    run(t, out, 0, until);
    t.pause(until, out);
    return { t, out, ons: out.ons().map((e) => [e.event.kind === 'noteOn' && e.event.note, +e.pageTime.toFixed(9)]) };
  }

  it('repeats the section, closing a note that crosses the loop end at the end', () => {
    const { t, out, ons } = playLooped(makePiece(notes), 0.5, 1.6, 4.5);
    // Pass length 1.1 s; first pass from 0, then every 1.1 s from 1.6.
    expect(ons).toEqual([
      [60, 0], [62, 0.5], [64, 1], [65, 1.5],
      [62, 1.6], [64, 2.1], [65, 2.6],
      [62, 2.7], [64, 3.2], [65, 3.7],
      [62, 3.8], [64, 4.3],
    ]);
    const offs64 = out.kinds('noteOff').filter((e) => e.event.kind === 'noteOff' && e.event.note === 64).map((e) => +e.pageTime.toFixed(9));
    // 64 lasts to 1.8 but is closed at the loop end (1.6, 2.7, 3.8) and by the pause (4.5).
    expect(offs64).toEqual([1.6, 2.7, 3.8, 4.5]);
    expect(out.ons().every((e) => e.event.kind !== 'noteOn' || e.event.note !== 67)).toBe(true);
    expect(checkBalanced(out.ordered())).toEqual([]);
    expect(t.position(4.5)).toBeCloseTo(0.5 + (4.5 - 3.8), 9);
  });

  it('strikes again at each wrap a chord held across the loop’s start', () => {
    // A chord 0–4 s; the loop is 1–3 s: each pass begins with the chord, which is closed at B.
    const { out, ons } = playLooped(makePiece([note(60, 0, 4), note(64, 0, 4), note(72, 1.5, 2)], [], 5), 1, 3, 7.4);
    expect(ons).toEqual([
      [60, 0], [64, 0], [72, 1.5],
      [60, 3], [64, 3], [72, 3.5],
      [60, 5], [64, 5], [72, 5.5],
      [60, 7], [64, 7],
    ]);
    expect(checkBalanced(out.ordered())).toEqual([]);
  });

  it('shows the position wrapping with the loop', () => {
    const t = new Transport(makePiece(notes));
    const out = new Heard();
    t.setLoop({ a: 0.5, b: 1.5 }, 0, out);
    t.play(0, out);
    run(t, out, 0, 1.45);
    expect(t.position(1.45)).toBeCloseTo(1.45, 9);
    expect(t.position(1.55)).toBeCloseTo(0.55, 9);
  });

  it('refuses a section shorter than the shortest loop', () => {
    const t = new Transport(makePiece(notes));
    expect(t.setLoop({ a: 1, b: 1 + MIN_LOOP_S / 2 }, 0, new Heard())).toBe(false);
    expect(t.loop).toBe(null);
  });

  it('goes back to A at once when B is set at the play head', () => {
    const t = new Transport(makePiece(notes));
    const out = new Heard();
    t.play(0, out);
    run(t, out, 0, 1.2);
    const head = t.position(1.2);
    t.setLoop({ a: 0.5, b: head }, 1.2, out);
    run(t, out, 1.2, 2.5);
    t.pause(2.5, out);
    const ons = out.ons().map((e) => [e.event.kind === 'noteOn' && e.event.note, +e.pageTime.toFixed(9)]);
    // 65 at 1.5 had not been scheduled yet; 62 comes back at 1.2, then 64 at 1.7; the next pass at 1.9.
    expect(ons).toEqual([[60, 0], [62, 0.5], [64, 1], [62, 1.2], [64, 1.7], [62, 1.9], [64, 2.4]]);
    expect(checkBalanced(out.ordered())).toEqual([]);
  });

  it('takes back what was scheduled past a loop end set inside the window', () => {
    const t = new Transport(makePiece(notes));
    const out = new Heard();
    t.play(0, out);
    run(t, out, 0, 1.4);
    // Scheduled up to 1.55: the note at 1.5 is out. A loop ending at 1.45 must take it back.
    expect(out.ons().some((e) => e.pieceTime === 1.5)).toBe(true);
    t.setLoop({ a: 0.5, b: 1.45 }, 1.4, out);
    run(t, out, 1.4, 2);
    t.pause(2, out);
    expect(out.ons().some((e) => e.pieceTime === 1.5)).toBe(false);
    expect(out.ons().map((e) => [e.pieceTime, +e.pageTime.toFixed(9)])).toEqual([[0, 0], [0.5, 0.5], [1, 1], [0.5, 1.45], [1, 1.95]]);
    expect(checkBalanced(out.ordered())).toEqual([]);
  });

  it('stops looping when the loop is cleared, even with a wrap already scheduled', () => {
    const t = new Transport(makePiece(notes));
    const out = new Heard();
    t.setLoop({ a: 0.5, b: 1.6 }, 0, out);
    t.play(0, out);
    run(t, out, 0, 1.5);
    // The wrap at 1.6 is scheduled (frontier 1.65), with 62 struck again at 1.6.
    expect(out.ons().filter((e) => e.pieceTime === 0.5).length).toBe(2);
    t.setLoop(null, 1.5, out);
    run(t, out, 1.5, 3);
    expect(out.ons().filter((e) => e.pieceTime === 0.5).length).toBe(1);
    expect(out.ons().at(-1)?.pieceTime).toBe(2);
    expect(out.ons().at(-1)?.pageTime).toBeCloseTo(2, 9);
    expect(checkBalanced(out.ordered())).toEqual([]);
    expect(t.playing).toBe(false);
  });

  it('plays into a loop that lies ahead, and loops to the piece end when B is the end', () => {
    const piece = makePiece(notes);
    const t = new Transport(piece);
    const out = new Heard();
    t.setLoop({ a: 1.5, b: piece.duration }, 0, out);
    t.play(0, out);
    run(t, out, 0, 5);
    expect(t.playing).toBe(true);
    const ons = out.ons().map((e) => e.pieceTime);
    expect(ons.slice(0, 7)).toEqual([0, 0.5, 1, 1.5, 2, 1.5, 2]);
    t.pause(5, out);
    expect(checkBalanced(out.ordered())).toEqual([]);
  });

  it('survives random loops, seeks, tempo changes and pauses with every key released', () => {
    const piece = randomPiece(3, 500, 25);
    const rng = new Rng(1234);
    const t = new Transport(piece);
    const out = new Heard();
    let now = 0;
    t.play(now, out);
    for (let k = 0; k < 300; k++) {
      now = run(t, out, now, now + rng.next() * 0.5, () => 0.005 + rng.next() * 0.05, 0.05 + rng.next() * 0.2);
      const r = rng.next();
      if (r < 0.2) {
        const a = rng.next() * piece.duration;
        t.setLoop({ a, b: a + rng.next() * 3 }, now, out);
      } else if (r < 0.3) t.setLoop(null, now, out);
      else if (r < 0.45) t.seek(rng.next() * piece.duration, now, out);
      else if (r < 0.6) t.setRate(0.5 + rng.next() * 1.5, now, out);
      else if (r < 0.7) t.pause(now, out);
      else if (r < 0.8) t.play(now, out);
      const p = t.position(now);
      expect(p).toBeGreaterThanOrEqual(0);
      expect(p).toBeLessThanOrEqual(piece.duration);
      const l = t.loop;
      if (l !== null && t.playing && t.position(now - 1e-3) >= l.a && t.position(now - 1e-3) < l.b) {
        expect(p).toBeLessThanOrEqual(l.b + TOL);
      }
    }
    t.pause(now, out);
    expect(checkBalanced(out.ordered())).toEqual([]);
    // Nothing was emitted that took back a time already passed.
    let prev = -Infinity;
    for (const r of out.retractions) {
      expect(r).toBeGreaterThanOrEqual(prev - 1e-6);
      prev = r;
    }
  });
});

describe('Transport: a stalled tab', () => {
  it('skips the notes whose time passed while nothing ran, instead of bursting them out', () => {
    const notes = [];
    for (let i = 0; i < 40; i++) notes.push(note(60, i * 0.1, i * 0.1 + 0.05));
    const t = new Transport(makePiece(notes));
    const out = new Heard();
    t.play(0, out);
    t.schedule(0, HORIZON, out);
    t.schedule(2, HORIZON, out); // two seconds without a tick
    const late = out.ons().filter((e) => e.pageTime < 2 - LATE_SKIP_S);
    expect(late.map((e) => e.pieceTime)).toEqual([0, 0.1]); // only what was scheduled in time
    expect(t.skippedLate).toBeGreaterThan(15);
    run(t, out, 2, 5);
    expect(out.ons().filter((e) => e.pageTime >= 2).length).toBe(20);
  });

  it('does not burst out a chord held across a loop’s start for every wrap a stall skipped over', () => {
    const t = new Transport(makePiece([note(60, 0, 10), note(64, 0, 10)], [], 10));
    const out = new Heard();
    expect(t.setLoop({ a: 1, b: 2 }, 0, out)).toBe(true);
    t.play(0, out);
    t.schedule(0, HORIZON, out);
    t.schedule(6, HORIZON, out); // six seconds, five wraps, without a tick
    const stale = out.ons().filter((e) => e.pageTime < 6 - LATE_SKIP_S);
    expect(stale.map((e) => e.pageTime), 'only the first strike, made in time').toEqual([0, 0]);
    run(t, out, 6, 8.5);
    // From the wrap due now (at 6 s) on, each pass strikes the chord again.
    expect(out.ons().filter((e) => e.pageTime >= 6 - LATE_SKIP_S).map((e) => e.pageTime)).toEqual([6, 6, 7, 7, 8, 8]);
    t.pause(8.5, out);
    expect(checkBalanced(out.ordered())).toEqual([]);
  });

  it('still strikes, late, a note due in the stall that has half a second or more left to sound', () => {
    // A minute-long bass note at 1 s and a short one at 1.2 s, both due while nothing ran.
    const t = new Transport(makePiece([note(36, 1, 61), note(72, 1.2, 1.4), note(74, 3, 3.2)], [], 62));
    const out = new Heard();
    t.play(0, out);
    t.schedule(0, HORIZON, out);
    t.schedule(1.6, HORIZON, out); // 1.6 s without a tick
    const ons = out.ons().map((e) => [e.event.kind === 'noteOn' && e.event.note, e.pageTime]);
    expect(ons, 'the long note, at its own time; the short one skipped').toEqual([[36, 1]]);
    expect(t.skippedLate).toBe(1);
    run(t, out, 1.6, 62);
    expect(out.ons().map((e) => e.event.kind === 'noteOn' && e.event.note)).toEqual([36, 74]);
    expect(checkBalanced(out.ordered())).toEqual([]);
  });
});
