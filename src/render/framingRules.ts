/**
 * When the stage frames the puppets again, and when a view counts as chosen: the decisions of
 * Stage's framing, pure (no DOM, no three.js), so Node tests cover them. The camera math they
 * lead to is in framing.ts; Stage holds the state and does what these say.
 */
import type { ScreenRect } from './framing.ts';

/** How far (CSS px) a press on the stage must travel to count as choosing a view; a tap moves less. */
export const TAP_SLOP = 8;

/** How far (CSS px) an open panel's top may move (its text wrapping) before it counts as a new panel. */
export const PANEL_WOBBLE = 48;

/**
 * Tells a drag from a tap. A finger's tap rolls a pixel or two, which the orbit turns into a
 * degree or so; on a phone one stray tap would otherwise end the automatic framing for good.
 * So a camera change made during a press counts as meant once the press has travelled
 * TAP_SLOP; a wheel (no press) or a second finger (a pinch) counts at once.
 */
export class PressTravel {
  private id = -1;
  private x = 0;
  private y = 0;
  private travel = 0;

  /** A pointer went down on the stage. */
  down(pointerId: number, x: number, y: number, isPrimary: boolean): void {
    if (this.id !== -1 && !isPrimary) {
      // A second finger: a pinch, which is meant.
      this.travel = Infinity;
      return;
    }
    // A primary press starts afresh, even if the last one's release went unseen.
    this.id = pointerId;
    this.x = x;
    this.y = y;
    this.travel = 0;
  }

  move(pointerId: number, x: number, y: number): void {
    if (pointerId !== this.id) return;
    const d = Math.hypot(x - this.x, y - this.y);
    if (d > this.travel) this.travel = d;
  }

  /** The pointer went up or was cancelled. */
  up(pointerId: number): void {
    if (pointerId === this.id) this.id = -1;
  }

  /** Whether a camera change made now was meant (chooses the view), rather than a tap's roll. */
  get meant(): boolean {
    return this.id === -1 || this.travel >= TAP_SLOP;
  }
}

/** A panel rectangle in whole CSS px, or null for none or an empty one. */
export function panelRect(rect: ScreenRect | null): ScreenRect | null {
  if (rect === null || !(rect.right > rect.left && rect.bottom > rect.top)) return null;
  return { left: Math.round(rect.left), top: Math.round(rect.top), right: Math.round(rect.right), bottom: Math.round(rect.bottom) };
}

export function sameRect(a: ScreenRect | null, b: ScreenRect | null): boolean {
  if (a === null || b === null) return a === b;
  return a.left === b.left && a.top === b.top && a.right === b.right && a.bottom === b.bottom;
}

/** What the stage does after the open panels changed (panelChange). */
export type PanelChange = 'none' | 'clear-insets' | 'frame';

/**
 * What a change of the open panels from `before` to `after` (panelRect values, not the same)
 * does to the picture.
 * - `fitting`: the stage frames the puppets itself (its own framing, or a link's view refitted).
 *   Then the panels count: the picture is framed again, clear of them (sideInsets), except when
 *   a panel that stays open only grows or shrinks by a line or two (the lesson's status line
 *   wrapping) and still leaves the puppets free (`reachesPuppets` false): otherwise the
 *   puppets would zoom at every line change.
 * - A view the user chose is kept as it is; once the panels close, the picture has the whole
 *   canvas again (`insetsSet`: the framing had been fitted beside a panel).
 */
export function panelChange(
  before: ScreenRect | null,
  after: ScreenRect | null,
  fitting: boolean,
  insetsSet: boolean,
  reachesPuppets: (panel: ScreenRect) => boolean,
): PanelChange {
  if (!fitting) return after === null && insetsSet ? 'clear-insets' : 'none';
  if (before !== null && after !== null && after.left === before.left && after.right === before.right && Math.abs(after.top - before.top) <= PANEL_WOBBLE) {
    return reachesPuppets(after) ? 'frame' : 'none';
  }
  return 'frame';
}

/**
 * Whether the panel insets survive a resize. Under a chosen view they are not refitted (only
 * framing does that), and a new canvas size makes them meaningless, so they go; while the
 * stage frames the puppets, the framing that follows fits them anew.
 */
export function insetsSurviveResize(fitting: boolean, sizeChanged: boolean): boolean {
  return fitting || !sizeChanged;
}
