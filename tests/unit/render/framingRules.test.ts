import { describe, expect, it } from 'vitest';
import type { ScreenRect } from '../../../src/render/framing.ts';
import {
  insetsSurviveResize,
  PANEL_WOBBLE,
  panelChange,
  panelRect,
  PressTravel,
  sameRect,
  TAP_SLOP,
} from '../../../src/render/framingRules.ts';

describe('a tap on the stage does not choose a view; a drag, a wheel or a pinch does', () => {
  it('leaves the framing automatic for a finger that rolls a pixel or two', () => {
    const p = new PressTravel();
    p.down(1, 200, 300, true);
    p.move(1, 201, 302);
    expect(p.meant, 'a 2 px roll is a tap').toBe(false);
    p.move(1, 200 + TAP_SLOP - 1, 300);
    expect(p.meant).toBe(false);
  });

  it('counts a drag once it has travelled TAP_SLOP, also after it comes back', () => {
    const p = new PressTravel();
    p.down(1, 200, 300, true);
    p.move(1, 200, 300 + TAP_SLOP);
    expect(p.meant).toBe(true);
    p.move(1, 200, 300); // back where it started: the orbit has turned all the same
    expect(p.meant).toBe(true);
  });

  it('counts a wheel (no press) at once, and a press ends with its release', () => {
    const p = new PressTravel();
    expect(p.meant, 'nothing pressed: a wheel').toBe(true);
    p.down(1, 0, 0, true);
    expect(p.meant).toBe(false);
    p.up(1);
    expect(p.meant, 'released: the next change is a wheel').toBe(true);
  });

  it('counts a second finger (a pinch) at once', () => {
    const p = new PressTravel();
    p.down(1, 100, 100, true);
    p.down(2, 140, 100, false);
    expect(p.meant).toBe(true);
  });

  it("ignores another pointer's moves and releases", () => {
    const p = new PressTravel();
    p.down(1, 100, 100, true);
    p.move(7, 400, 400);
    expect(p.meant).toBe(false);
    p.up(7);
    expect(p.meant, 'still pressed').toBe(false);
  });

  it('starts afresh at a new primary press when the last release went unseen', () => {
    const p = new PressTravel();
    p.down(1, 0, 0, true);
    p.move(1, 50, 0);
    p.down(3, 10, 10, true); // pointer 1's up never arrived
    expect(p.meant).toBe(false);
  });
});

describe('panel rectangles', () => {
  it('rounds to whole pixels and treats an empty or missing panel as none', () => {
    expect(panelRect({ left: 0.4, top: 10.6, right: 300.5, bottom: 400.2 })).toEqual({ left: 0, top: 11, right: 301, bottom: 400 });
    expect(panelRect({ left: 10, top: 10, right: 10, bottom: 50 })).toBeNull();
    expect(panelRect({ left: 10, top: 60, right: 20, bottom: 50 })).toBeNull();
    expect(panelRect({ left: 0, top: 0, right: NaN, bottom: 50 })).toBeNull();
    expect(panelRect(null)).toBeNull();
  });

  it('compares them side by side, none being equal only to none', () => {
    const a = { left: 0, top: 1, right: 2, bottom: 3 };
    expect(sameRect(a, { ...a })).toBe(true);
    expect(sameRect(a, { ...a, bottom: 4 })).toBe(false);
    expect(sameRect(a, null)).toBe(false);
    expect(sameRect(null, null)).toBe(true);
  });
});

describe('what an opening, closing or changing panel does to the picture', () => {
  const lesson: ScreenRect = { left: 0, top: 500, right: 390, bottom: 740 };
  const free = (): boolean => false;
  const covers = (): boolean => true;

  it('frames the puppets again, clear of it, when a panel opens or closes while the stage frames them', () => {
    expect(panelChange(null, lesson, true, false, free)).toBe('frame');
    expect(panelChange(lesson, null, true, true, free)).toBe('frame');
  });

  it('does not zoom at every line the lesson status wraps, while the puppets stay free', () => {
    const taller = { ...lesson, top: lesson.top - 20 };
    expect(panelChange(lesson, taller, true, true, free)).toBe('none');
    expect(panelChange(lesson, taller, true, true, covers), 'a taller panel that now reaches the puppets').toBe('frame');
  });

  it('treats a panel that moved more than PANEL_WOBBLE, or sideways, as a new panel', () => {
    expect(panelChange(lesson, { ...lesson, top: lesson.top - PANEL_WOBBLE - 1 }, true, true, free)).toBe('frame');
    expect(panelChange(lesson, { ...lesson, right: 300 }, true, true, free)).toBe('frame');
    expect(panelChange(lesson, { ...lesson, top: lesson.top - PANEL_WOBBLE }, true, true, free)).toBe('none');
  });

  it('keeps a view the user chose, and gives it the whole canvas back once the panels close', () => {
    expect(panelChange(null, lesson, false, false, covers)).toBe('none');
    expect(panelChange(lesson, { ...lesson, top: 100 }, false, true, covers)).toBe('none');
    expect(panelChange(lesson, null, false, true, covers)).toBe('clear-insets');
    expect(panelChange(lesson, null, false, false, covers), 'nothing to clear').toBe('none');
  });

  it('drops the panel insets of a chosen view when the canvas changes size, keeps them for a bar fold', () => {
    expect(insetsSurviveResize(false, true)).toBe(false);
    expect(insetsSurviveResize(false, false), 'same size: the bar folded or unfolded').toBe(true);
    expect(insetsSurviveResize(true, true), 'the framing that follows refits them').toBe(true);
  });
});
