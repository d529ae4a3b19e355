/**
 * §4.1: right part → hands, left part → feet; the split at middle C by default,
 * adjustable, and better: the tracker follows the hands across it. Accuracy is measured
 * against the truth of which hand played, on the crossing test pieces (pieces.ts).
 */
import { describe, expect, it } from 'vitest';
import { noteOff, noteOn, type Hand } from '../../../src/midi/events.ts';
import { HandTracker, fixedSplitHand } from '../../../src/mapping/hands.ts';
import { S_FOOT_L, S_HAND_L, S_KNEE_L } from '../../../src/physics/layout.ts';
import { drive, localOffset, quietMapper } from './helpers.ts';
import { albertiClimb, melodyDips, pieceEvents, testPieces, type Piece } from './pieces.ts';

/** Runs a tracker over a piece: the hand it gave each note-on, in order. */
function track(piece: Piece, tracker = new HandTracker(60)): Hand[] {
  const out: Hand[] = [];
  for (const e of pieceEvents(piece).events) {
    if (e.kind === 'noteOn') out.push(tracker.assign(e.note, e.time));
    else if (e.kind === 'noteOff') tracker.release(e.note);
  }
  return out;
}

function errors(got: readonly Hand[], truth: readonly Hand[]): number {
  let e = 0;
  for (let i = 0; i < truth.length; i++) if (got[i] !== truth[i]) e++;
  return e;
}

describe('§4.1.1 right part to the hands, left part to the feet', () => {
  it('a note above the split lifts a hand, a note below it lifts a leg', () => {
    const hi = quietMapper({ followHands: false });
    drive(hi, [noteOn(0.1, 72, 90, 'keys')], 0, 1);
    expect(localOffset(hi, S_HAND_L)[1]).toBeGreaterThan(0.05);
    expect(localOffset(hi, S_KNEE_L)[1]).toBe(0);
    const lo = quietMapper({ followHands: false });
    drive(lo, [noteOn(0.1, 48, 90, 'keys')], 0, 1);
    expect(localOffset(lo, S_KNEE_L)[1]).toBeGreaterThan(0.03);
    expect(localOffset(lo, S_HAND_L)[1]).toBe(0);
  });

  it('splits at middle C by default and where the setting says otherwise', () => {
    expect(fixedSplitHand(60, 60)).toBe('R');
    expect(fixedSplitHand(59, 60)).toBe('L');
    const m = quietMapper({ followHands: false, split: 66 });
    drive(m, [noteOn(0.1, 64, 90, 'keys')], 0, 1);
    expect(m.handOf(64)).toBe('L');
    expect(localOffset(m, S_FOOT_L)[1]).toBeGreaterThan(0.03);
  });

  it('lets a file’s track or channel decide the hand, over both split and tracker', () => {
    const m = quietMapper();
    drive(m, [noteOn(0.1, 84, 90, 'file', 0, 'L'), noteOn(0.5, 30, 90, 'file', 1, 'R')], 0, 1);
    expect(m.handOf(84)).toBe('L');
    expect(m.handOf(30)).toBe('R');
  });
});

describe('§4.1.2 following the hands across the split', () => {
  it('keeps a left hand that climbs above middle C for a few bars as the left hand', () => {
    const piece = albertiClimb();
    const { truth } = pieceEvents(piece);
    const got = track(piece);
    let above = 0;
    let trackerRight = 0;
    let fixedRight = 0;
    const ons = pieceEvents(piece).events.filter((e) => e.kind === 'noteOn');
    ons.forEach((e, i) => {
      if (truth[i] === 'L' && e.kind === 'noteOn' && e.note >= 60) {
        above++;
        if (got[i] === 'L') trackerRight++;
        if (fixedSplitHand(e.note, 60) === 'L') fixedRight++;
      }
    });
    expect(above).toBeGreaterThan(40);
    expect(fixedRight).toBe(0); // by definition: the fixed split gets all of these wrong
    expect(trackerRight / above).toBeGreaterThan(0.75);
  });

  it('keeps a right-hand melody that dips below middle C in the right hand', () => {
    const piece = melodyDips();
    const { truth, events } = pieceEvents(piece);
    const got = track(piece);
    const ons = events.filter((e) => e.kind === 'noteOn');
    let below = 0;
    let ok = 0;
    ons.forEach((e, i) => {
      if (truth[i] === 'R' && e.kind === 'noteOn' && e.note < 60) {
        below++;
        if (got[i] === 'R') ok++;
      }
    });
    expect(below).toBeGreaterThan(8);
    expect(ok / below).toBeGreaterThan(0.75);
  });

  it('gets well under a tenth of the crossing pieces’ notes wrong, far fewer than the fixed split', () => {
    let n = 0;
    let tracked = 0;
    let fixed = 0;
    for (const piece of testPieces()) {
      const { events, truth } = pieceEvents(piece);
      const got = track(piece);
      tracked += errors(got, truth);
      const f: Hand[] = [];
      for (const e of events) if (e.kind === 'noteOn') f.push(fixedSplitHand(e.note, 60));
      fixed += errors(f, truth);
      n += truth.length;
    }
    expect(n).toBeGreaterThan(2000);
    expect(tracked / n).toBeLessThan(0.05);
    expect(tracked).toBeLessThan(fixed / 4);
  });

  it('holds up on pieces it was not tuned on (other seeds)', () => {
    let n = 0;
    let tracked = 0;
    let fixed = 0;
    for (let s = 0; s < 3; s++) {
      for (const piece of [albertiClimb(300 + s), melodyDips(310 + s)]) {
        const { events, truth } = pieceEvents(piece);
        tracked += errors(track(piece), truth);
        for (const [i, e] of events.filter((x) => x.kind === 'noteOn').entries()) {
          if (e.kind === 'noteOn' && fixedSplitHand(e.note, 60) !== truth[i]) fixed++;
        }
        n += truth.length;
      }
    }
    expect(tracked / n).toBeLessThan(0.08);
    expect(tracked).toBeLessThan(fixed / 2);
  });

  it('does not stretch one hand well beyond an octave over the keys it holds while the other is free', () => {
    const t = new HandTracker(60);
    // Left hand holds C3–G3; a key two octaves up cannot be that hand.
    expect(t.assign(48, 0)).toBe('L');
    expect(t.assign(55, 0.01)).toBe('L');
    expect(t.assign(62, 0.2)).toBe('R');
  });

  it('gives a one-hand melody at the split to the same hand every time, also after a phrase higher up (§4.1.1)', () => {
    // The computer keyboard's home row starts at middle C, the split: C4–G4 and G4–C5 played
    // detached with one hand, phrases a second apart, and nothing at all in the left hand.
    const t = new HandTracker(60);
    let time = 0;
    const phrase = (notes: readonly number[]): string => {
      let hands = '';
      for (const n of notes) {
        hands += t.assign(n, time);
        t.release(n);
        time += 0.3;
      }
      time += 1;
      return hands;
    };
    const low = [60, 62, 64, 65, 67];
    for (let k = 0; k < 3; k++) expect(phrase(low), `C4–G4, time ${k + 1}`).toBe('RRRRR');
    expect(phrase([67, 69, 71, 72])).toBe('RRRR');
    for (let k = 0; k < 2; k++) expect(phrase(low), `C4–G4 after G4–C5, time ${k + 1}`).toBe('RRRRR');
    // Legato, each key let go as the next goes down.
    let prev = -1;
    let hands = '';
    for (const n of low) {
      hands += t.assign(n, time);
      if (prev >= 0) t.release(prev);
      prev = n;
      time += 0.3;
    }
    expect(hands, 'the same line legato').toBe('RRRRR');
  });

  it('reports the split between the hands while a key is held, not the far end of the keyboard', () => {
    const t = new HandTracker(60);
    expect(t.assign(60, 0)).toBe('R'); // C4 held by the right hand
    const b = t.boundary(0.1);
    expect(b, 'the marker stays on the keyboard').toBeLessThanOrEqual(60);
    expect(b).toBeGreaterThan(36);
    expect(t.prefersRight(b, 0.1)).toBe(true);
    expect(t.prefersRight(b - 1, 0.1)).toBe(false);
  });

  it('reports a tracked split that moves up when the left hand climbs', () => {
    const t = new HandTracker(60);
    expect(t.boundary(0)).toBe(60);
    let time = 0;
    // The left hand walks up from C3 to E4 (one step a beat) under a right hand at E5–G5.
    for (let k = 0; k <= 16; k++) {
      const l = 48 + k;
      expect(t.assign(l, time)).toBe('L');
      t.release(l);
      expect(t.assign(76 + (k % 4), time + 0.25)).toBe('R');
      t.release(76 + (k % 4));
      time += 0.5;
    }
    const b = t.boundary(time);
    expect(b).toBeGreaterThan(64);
    expect(b).toBeLessThanOrEqual(76);
  });

  it('is a pure function of its inputs: the same notes give the same hands, and reset forgets', () => {
    const piece = testPieces()[2];
    const t = new HandTracker(60);
    const a = track(piece, t);
    t.reset();
    const b = track(piece, t);
    expect(b).toEqual(a);
    expect(track(piece)).toEqual(a);
  });

  it('the mapper’s decisions match the tracker’s, and the on-screen split is available', () => {
    const piece = albertiClimb();
    const m = quietMapper({ record: true });
    const { events } = pieceEvents(piece);
    drive(m, events, 0, 35);
    const got = track(piece);
    expect(m.log.notes.map((n) => n.hand)).toEqual(got);
    expect(Number.isInteger(m.trackedSplit)).toBe(true);
  });

  it('a released key no longer limits its hand', () => {
    const t = new HandTracker(60);
    t.assign(48, 0);
    t.assign(55, 0.01);
    expect(t.handOf(48)).toBe('L');
    t.release(48);
    t.release(55);
    expect(t.handOf(48)).toBeNull();
    expect(noteOff(0, 48, 'keys').kind).toBe('noteOff');
  });
});
