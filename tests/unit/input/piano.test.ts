import { describe, expect, it } from 'vitest';
import {
  BLACK_KEY_LENGTH,
  chooseRange,
  chooseRows,
  DEFAULT_RANGE,
  hitTest,
  hitTestRows,
  isBlackKey,
  LOUDEST_STRIKE,
  noteName,
  pianoLayout,
  SOFTEST_STRIKE,
  strikeVelocity,
  type PianoHit,
} from '../../../src/ui/piano.ts';

const hit: PianoHit = { note: -1, rawVelocity: 0 };
const at = (layout: ReturnType<typeof pianoLayout>, x: number, y: number): number | null =>
  hitTest(layout, x, y, hit) ? hit.note : null;

describe('piano layout', () => {
  it('shows at least four octaves by default, C2 to C6', () => {
    const L = pianoLayout(DEFAULT_RANGE[0], DEFAULT_RANGE[1]);
    expect([L.low, L.high]).toEqual([36, 84]);
    expect(L.whiteCount).toBe(29);
    expect(L.blacks.length).toBe(20);
    expect(L.high - L.low).toBeGreaterThanOrEqual(48);
  });

  it('widens a range that starts or ends on a black key to the white neighbour', () => {
    const L = pianoLayout(37, 82);
    expect([L.low, L.high]).toEqual([36, 83]);
  });

  it('places every black key between its two white neighbours, narrower than them', () => {
    const L = pianoLayout(21, 108);
    expect(L.whiteCount).toBe(52);
    for (const n of L.blacks) {
      expect(L.left[n]).toBeGreaterThan(L.left[n - 1]);
      expect(L.left[n] + L.width[n]).toBeLessThan(L.left[n + 1] + 1);
      expect(L.width[n]).toBeLessThan(1);
    }
  });

  it('names notes in scientific pitch (middle C is C4)', () => {
    expect(noteName(60)).toBe('C4');
    expect(noteName(21)).toBe('A0');
    expect(noteName(61)).toBe('C♯4');
    expect(isBlackKey(61) && !isBlackKey(64) && !isBlackKey(65)).toBe(true);
  });
});

describe('hitTest (x, y → note)', () => {
  const L = pianoLayout(36, 84);

  it('finds each white key at its centre near the front', () => {
    for (let i = 0; i < L.whiteCount; i++) expect(at(L, (i + 0.5) / L.whiteCount, 0.9)).toBe(L.whites[i]);
  });

  it('finds each black key in the back part, and the white key below it in front', () => {
    for (const n of L.blacks) {
      const x = (L.left[n] + L.width[n] / 2) / L.whiteCount;
      expect(at(L, x, BLACK_KEY_LENGTH * 0.5)).toBe(n);
      const below = at(L, x, (BLACK_KEY_LENGTH + 1) / 2);
      expect(below === n - 1 || below === n + 1).toBe(true);
    }
  });

  it('finds the white key beside a black key in the back part', () => {
    // Just right of C's left edge, at the back: still C (C♯ sits further right).
    const c = L.whites.indexOf(60);
    expect(at(L, (c + 0.05) / L.whiteCount, 0.1)).toBe(60);
  });

  it('finds nothing off the keyboard', () => {
    expect(at(L, -0.01, 0.5)).toBeNull();
    expect(at(L, 1, 0.5)).toBeNull();
    expect(at(L, 0.5, -0.01)).toBeNull();
    expect(at(L, 0.5, 1.2)).toBeNull();
    expect(at(L, Number.NaN, 0.5)).toBeNull();
  });
});

describe('strike velocity (front of the key loud, back soft)', () => {
  it('grows from the back of a key to its front edge', () => {
    let last = 0;
    for (let d = 0; d <= 1.0001; d += 0.05) {
      const v = strikeVelocity(d);
      expect(v).toBeGreaterThanOrEqual(last);
      last = v;
    }
    expect(strikeVelocity(0)).toBe(SOFTEST_STRIKE);
    expect(strikeVelocity(1)).toBe(LOUDEST_STRIKE);
    expect(strikeVelocity(0.5)).toBeGreaterThan(SOFTEST_STRIKE + 30);
  });

  it('measures a black key along its own, shorter length', () => {
    const L = pianoLayout(36, 84);
    const n = 61;
    const x = (L.left[n] + L.width[n] / 2) / L.whiteCount;
    hitTest(L, x, BLACK_KEY_LENGTH * 0.98, hit);
    expect(hit.note).toBe(61);
    expect(hit.rawVelocity).toBe(LOUDEST_STRIKE);
    hitTest(L, x + 0.5 / L.whiteCount, 0.98, hit); // the white key in front, at its front edge
    expect(hit.rawVelocity).toBe(LOUDEST_STRIKE);
    hitTest(L, x, 0.05, hit);
    expect(hit.rawVelocity).toBeLessThan(50);
  });
});

describe('chooseRange (fitting the width)', () => {
  it('keeps four octaves on a phone and shows more on a wide screen', () => {
    const phone = chooseRange(360);
    expect(phone[1] - phone[0]).toBeGreaterThanOrEqual(48);
    const laptop = chooseRange(1280);
    const wide = chooseRange(1600);
    expect(laptop[1] - laptop[0]).toBeGreaterThan(phone[1] - phone[0]);
    expect(wide).toEqual([21, 108]);
    // Middle C is always on the keyboard.
    for (const w of [200, 360, 800, 1000, 1280, 2560]) {
      const [lo, hi] = chooseRange(w);
      expect(lo <= 60 && hi >= 60).toBe(true);
    }
  });
});

describe('chooseRows (a phone held upright gets two rows)', () => {
  it('splits C2–C6 into two rows of fingertip-wide keys when one row would be too narrow', () => {
    for (const w of [320, 360, 390, 414]) {
      const rows = chooseRows(w);
      expect(rows.length, `${w} px`).toBe(2);
      const [upper, lower] = rows;
      // Four octaves in all, the high notes on top, no note left out or shown twice.
      expect(lower[0]).toBe(DEFAULT_RANGE[0]);
      expect(upper[1]).toBe(DEFAULT_RANGE[1]);
      expect(lower[1] + 1).toBe(upper[0]);
      // Middle C starts the upper row: the default split (§4.1.2) falls between the rows.
      expect(upper[0]).toBe(60);
      for (const [lo, hi] of rows) expect(w / pianoLayout(lo, hi).whiteCount, `${w} px`).toBeGreaterThanOrEqual(w === 320 ? 21 : 24);
      // In one row the same keys would be half as wide.
      expect(w / pianoLayout(DEFAULT_RANGE[0], DEFAULT_RANGE[1]).whiteCount).toBeLessThan(15);
    }
  });

  it('keeps one row wherever its keys are wide enough, and before the piano is laid out', () => {
    for (const w of [0, 580, 600, 740, 800, 1280, 2560]) {
      const rows = chooseRows(w);
      expect(rows, `${w} px`).toEqual([chooseRange(w)]);
    }
    // 20 px per white key is where it changes: 29 keys in 580 px.
    expect(chooseRows(579).length).toBe(2);
  });

  it('keeps one compact row in a window under 480 px tall (a small phone on its side)', () => {
    expect(chooseRows(568, 320)).toEqual([chooseRange(568)]);
    expect(chooseRows(568, 480).length).toBe(1);
    expect(chooseRows(568, 481).length).toBe(2);
    expect(chooseRows(390, 740).length).toBe(2);
  });
});

describe('hitTestRows (two rows, top to bottom)', () => {
  const rows = chooseRows(390).map(([lo, hi]) => pianoLayout(lo, hi));
  const note = (x: number, y: number): number | null => (hitTestRows(rows, x, y, hit) ? hit.note : null);
  it('finds the upper row in the top half and the lower row in the bottom half', () => {
    const half = 0.5 / rows[0].whiteCount;
    expect(note(half, 0.45)).toBe(60); // C4, the upper row's first white key, near its front
    expect(note(half / (rows[1].whiteCount / rows[0].whiteCount), 0.95)).toBe(36); // C2
    expect(note(1 - 0.5 / rows[0].whiteCount, 0.45)).toBe(84); // C6
    expect(note(1 - 0.5 / rows[1].whiteCount, 0.95)).toBe(59); // B3
    // A black key in the back part of the lower row.
    const L = rows[1];
    expect(note((L.left[37] + L.width[37] / 2) / L.whiteCount, 0.5 + 0.5 * 0.3)).toBe(37);
  });

  it('takes the velocity from the depth within the row that was struck', () => {
    const x = 0.5 / rows[0].whiteCount;
    hitTestRows(rows, x, 0.02, hit);
    const backOfUpper = hit.rawVelocity;
    hitTestRows(rows, x, 0.49, hit);
    const frontOfUpper = hit.rawVelocity;
    hitTestRows(rows, x, 0.51, hit);
    const backOfLower = hit.rawVelocity;
    expect(frontOfUpper).toBeGreaterThan(backOfUpper + 60);
    expect(backOfLower).toBeLessThan(frontOfUpper - 60);
  });

  it('finds nothing off the keyboard', () => {
    for (const [x, y] of [[-0.01, 0.3], [1, 0.3], [0.5, -0.01], [0.5, 1.01], [Number.NaN, 0.3], [0.5, Number.NaN]]) {
      expect(hitTestRows(rows, x, y, hit), `${x}, ${y}`).toBe(false);
    }
  });

  it('measures each row without the gap between them, and gives a touch in the gap to the row above', () => {
    const gap = 0.04; // rows of 0.48, the lower one from 0.52
    const x = 0.5 / rows[0].whiteCount;
    const xLow = 0.5 / rows[1].whiteCount;
    hitTestRows(rows, x, 0.48 * 0.99, hit, gap);
    expect([hit.note, hit.rawVelocity]).toEqual([60, 127]); // the front edge of the upper row
    hitTestRows(rows, x, 0.5, hit, gap);
    expect([hit.note, hit.rawVelocity]).toEqual([60, 127]); // in the gap
    hitTestRows(rows, xLow, 0.52 + 0.48 * 0.01, hit, gap);
    expect(hit.note).toBe(36);
    const withGap = hit.rawVelocity;
    expect(withGap).toBeLessThan(27); // the back edge of the lower row
    // Without the gap, the same point would be 5 % of the way into the lower row: harder.
    hitTestRows(rows, xLow, 0.52 + 0.48 * 0.01, hit);
    expect(hit.rawVelocity).toBeGreaterThan(withGap + 3);
  });
});
