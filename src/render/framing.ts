/**
 * Camera and shadow framing math: pure, three's math classes only, so Node tests check it.
 */
import { Box3, Vector3 } from 'three';

/**
 * An orbit camera as a share link would store it. Azimuth: radians about +y, 0 = in front of
 * the puppet (on its +z side, looking toward -z), positive swings the camera toward +x.
 * Elevation: radians above the target's horizontal. Distance in metres.
 */
export interface CameraState {
  readonly azimuth: number;
  readonly elevation: number;
  readonly distance: number;
  readonly target: readonly [number, number, number];
}

/**
 * Orbit limits. The camera stays above the floor (y = 0) because the target is kept at or above
 * MIN_TARGET_Y and the elevation never goes below MIN_ELEVATION (> 0).
 */
export const CAMERA_LIMITS = {
  minDistance: 0.5,
  maxDistance: 9,
  minElevation: 0.02,
  maxElevation: 1.45,
  minTargetY: 0.1,
  maxTargetY: 2.5,
  /** How far the target may be panned from the stage centre, horizontally (m). */
  maxTargetOffset: 2,
} as const;

/** How far apart the two puppets stand in the lesson's 'beside' layout (m, centre to centre). */
export const BESIDE_SPACING = 1.0;

/** The view at start: a little to the puppet's left and above, so depth reads but the face shows. */
export const DEFAULT_VIEW = { azimuth: 0.32, elevation: 0.1 } as const;

const _r = new Vector3();
const _u = new Vector3();
const _w = new Vector3();
const _p = new Vector3();
const _c = new Vector3();

function finiteOr(x: number, fallback: number): number {
  return Number.isFinite(x) ? x : fallback;
}

function clamp(x: number, lo: number, hi: number): number {
  return x < lo ? lo : x > hi ? hi : x;
}

/**
 * The nearest allowed camera to `s`. A hostile or broken share link (NaN, huge numbers) gives a
 * usable view, never a camera under the floor or inside the puppet.
 */
export function clampCamera(s: CameraState, fallback: CameraState): CameraState {
  const L = CAMERA_LIMITS;
  const t = s.target;
  const tx = clamp(finiteOr(t[0], fallback.target[0]), -L.maxTargetOffset, L.maxTargetOffset);
  const tz = clamp(finiteOr(t[2], fallback.target[2]), -L.maxTargetOffset, L.maxTargetOffset);
  const ty = clamp(finiteOr(t[1], fallback.target[1]), L.minTargetY, L.maxTargetY);
  let az = finiteOr(s.azimuth, fallback.azimuth);
  // Wrap to (-π, π] so stored links stay short and comparable.
  az = az - 2 * Math.PI * Math.round(az / (2 * Math.PI));
  return {
    azimuth: az,
    elevation: clamp(finiteOr(s.elevation, fallback.elevation), L.minElevation, L.maxElevation),
    distance: clamp(finiteOr(s.distance, fallback.distance), L.minDistance, L.maxDistance),
    target: [tx, ty, tz],
  };
}

/** Unit vector from the target toward the camera. */
export function orbitDirection(azimuth: number, elevation: number, out: Vector3): Vector3 {
  const ce = Math.cos(elevation);
  return out.set(ce * Math.sin(azimuth), Math.sin(elevation), ce * Math.cos(azimuth));
}

export function orbitToPosition(s: CameraState, out: Vector3): Vector3 {
  orbitDirection(s.azimuth, s.elevation, out).multiplyScalar(s.distance);
  return out.set(out.x + s.target[0], out.y + s.target[1], out.z + s.target[2]);
}

export function positionToOrbit(position: Vector3, target: Vector3): CameraState {
  _p.subVectors(position, target);
  const d = _p.length();
  return {
    azimuth: Math.atan2(_p.x, _p.z),
    elevation: d > 0 ? Math.asin(clamp(_p.y / d, -1, 1)) : 0,
    distance: d,
    target: [target.x, target.y, target.z],
  };
}

/**
 * The distance at which a camera looking at the centre of `box` (or at `target`) from
 * (azimuth, elevation) sees every corner of the box inside the picture, leaving `margin` (a fraction of the half-width)
 * free at the tightest edge. fovY in degrees, aspect = width / height.
 *
 * A corner at q (relative to the target) in the camera's basis right r, up u, back w sits at
 * depth d − q·w in front of a camera at distance d; it fits when |q·r| ≤ tanH (d − q·w) and
 * |q·u| ≤ tanV (d − q·w), so d ≥ q·w + |q·r| / tanH and d ≥ q·w + |q·u| / tanV. The answer is
 * the largest such bound over the eight corners (exact for a box, not a bounding-sphere guess).
 */
export function frameDistance(box: Box3, azimuth: number, elevation: number, fovY: number, aspect: number, margin = 0.08, target?: Vector3): number {
  const tanV = Math.tan((fovY * Math.PI) / 360) * (1 - margin);
  const tanH = tanV * aspect;
  orbitDirection(azimuth, elevation, _w);
  _r.set(Math.cos(azimuth), 0, -Math.sin(azimuth));
  _u.crossVectors(_w, _r);
  // The camera looks at `target` (default: the box's centre); corners are measured from it.
  if (target !== undefined) _c.copy(target);
  else box.getCenter(_c);
  let d = 0;
  for (let i = 0; i < 8; i++) {
    _p.set(i & 1 ? box.max.x : box.min.x, i & 2 ? box.max.y : box.min.y, i & 4 ? box.max.z : box.min.z).sub(_c);
    const z = _p.dot(_w);
    const need = z + Math.max(Math.abs(_p.dot(_r)) / tanH, Math.abs(_p.dot(_u)) / tanV);
    if (need > d) d = need;
  }
  return d;
}

/** An orthographic shadow frustum that holds `box` whatever the light's direction. */
export interface ShadowFit {
  /** Half the side of the square frustum (m). */
  readonly halfSize: number;
  readonly near: number;
  readonly far: number;
  /** Where the light sits: the box centre plus `lightDistance` toward the light. */
  readonly lightDistance: number;
}

/**
 * Fits the key light's shadow camera to the puppet's reach (DESIGN.md look: "a shadow camera
 * fitted to the puppet"). The box's bounding sphere bounds it from any direction, so the fit
 * does not change when the light moves, and a tight frustum keeps the shadow map's texels small.
 */
export function fitShadow(box: Box3, lightDistance: number): ShadowFit {
  const radius = box.getSize(_p).length() / 2;
  return { halfSize: radius, near: Math.max(0.01, lightDistance - radius), far: lightDistance + radius, lightDistance };
}

/** A rectangle on the canvas, CSS px from its top-left corner. */
export interface ScreenRect {
  readonly left: number;
  readonly top: number;
  readonly right: number;
  readonly bottom: number;
}

/** How much of the canvas the page's floating UI covers, CSS px from each edge. */
export interface Insets {
  readonly top: number;
  readonly left: number;
  readonly bottom: number;
}

/**
 * The least of the canvas's width or height (after the bar) that sideInsets() will frame the
 * puppet in: below this a panel is better left over the puppet, for the user to close.
 */
export const MIN_FRAME_SHARE = 0.4;

/**
 * Where to frame the puppet on a w × h canvas whose top `top` px the control bar covers, when
 * a panel (a lesson, a share link: `panel`) floats at the canvas's bottom left, and the puppet,
 * framed below the bar alone, would appear at `shown`.
 *
 * If the panel leaves `shown` free (a desktop's wide stage), nothing changes. If it covers part
 * of it (a phone), the puppet is framed in the free part where it comes out larger: above
 * the panel (held upright: the panel spans the width) or right of it (on its side, or a
 * desktop window narrow enough for the panel to reach the puppets). A part under
 * MIN_FRAME_SHARE of the width, or of the height below the bar, is not used; if neither is
 * usable, the panel stays over the puppet.
 */
export function sideInsets(w: number, h: number, top: number, panel: ScreenRect | null, shown: ScreenRect): Insets {
  const none: Insets = { top, left: 0, bottom: 0 };
  if (panel === null || !(w > 0) || !(h > top) || !rectsOverlap(panel, shown)) return none;
  const below = h - top;
  const shownW = Math.max(1, shown.right - shown.left);
  const shownH = Math.max(1, shown.bottom - shown.top);
  // How large the puppets come out in a free part of vw × vh, relative to one another: the
  // framing fits their picture, so the part's tighter dimension decides (not its area: a wide
  // strip above a panel leaves tall puppets smaller than a narrower part beside it).
  const fit = (vw: number, vh: number): number => Math.min(vw / shownW, vh / shownH);
  // Above the panel: the full width, from the bar down to the panel's top.
  const aboveH = Math.min(below, Math.max(0, panel.top - top));
  const above = aboveH >= MIN_FRAME_SHARE * below ? fit(w, aboveH) : 0;
  // Right of the panel: the full height below the bar.
  const rightW = Math.min(w, Math.max(0, w - panel.right));
  const right = rightW >= MIN_FRAME_SHARE * w ? fit(rightW, below) : 0;
  if (above === 0 && right === 0) return none;
  return above >= right ? { top, left: 0, bottom: h - top - aboveH } : { top, left: w - rightW, bottom: 0 };
}

/** Whether two canvas rectangles share any area. */
export function rectsOverlap(a: ScreenRect, b: ScreenRect): boolean {
  return a.left < b.right && a.right > b.left && a.top < b.bottom && a.bottom > b.top;
}
