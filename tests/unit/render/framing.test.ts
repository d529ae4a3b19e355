import { Box3, OrthographicCamera, PerspectiveCamera, Vector3 } from 'three';
import { describe, expect, it } from 'vitest';
import { CAMERA_LIMITS, type CameraState, clampCamera, fitShadow, frameDistance, MIN_FRAME_SHARE, orbitToPosition, positionToOrbit, sideInsets } from '../../../src/render/framing.ts';
import { KEY_DIRECTION, KEY_DISTANCE } from '../../../src/render/theatre.ts';

const FALLBACK: CameraState = { azimuth: 0.3, elevation: 0.1, distance: 3, target: [0, 1, 0] };

function corners(box: Box3): Vector3[] {
  const out: Vector3[] = [];
  for (let i = 0; i < 8; i++) out.push(new Vector3(i & 1 ? box.max.x : box.min.x, i & 2 ? box.max.y : box.min.y, i & 4 ? box.max.z : box.min.z));
  return out;
}

describe('orbit camera state (share links store it)', () => {
  it('puts azimuth 0 in front of the puppet, which faces +z', () => {
    const p = orbitToPosition({ azimuth: 0, elevation: 0, distance: 2, target: [0, 1, 0] }, new Vector3());
    expect(p.x).toBeCloseTo(0, 12);
    expect(p.y).toBeCloseTo(1, 12);
    expect(p.z).toBeCloseTo(2, 12);
  });

  it('reads back the state it was placed from', () => {
    for (const s of [
      { azimuth: 1.2, elevation: 0.4, distance: 2.5, target: [0.1, 0.9, -0.2] as const },
      { azimuth: -2.8, elevation: 1.1, distance: 6, target: [0, 1.2, 0] as const },
    ]) {
      const p = orbitToPosition(s, new Vector3());
      const back = positionToOrbit(p, new Vector3(...s.target));
      expect(back.azimuth).toBeCloseTo(s.azimuth, 10);
      expect(back.elevation).toBeCloseTo(s.elevation, 10);
      expect(back.distance).toBeCloseTo(s.distance, 10);
    }
  });

  it('never lets a link put the camera under the floor or inside the puppet', () => {
    const hostile: CameraState[] = [
      { azimuth: 0, elevation: -1.5, distance: 5, target: [0, -3, 0] },
      { azimuth: NaN, elevation: NaN, distance: NaN, target: [NaN, NaN, NaN] },
      { azimuth: 1e9, elevation: 9, distance: 1e-6, target: [1e6, 1e6, -1e6] },
      { azimuth: Infinity, elevation: -Infinity, distance: Infinity, target: [0, 0, 0] },
    ];
    for (const h of hostile) {
      const s = clampCamera(h, FALLBACK);
      const p = orbitToPosition(s, new Vector3());
      expect(p.y).toBeGreaterThan(0);
      expect(s.distance).toBeGreaterThanOrEqual(CAMERA_LIMITS.minDistance);
      expect(s.distance).toBeLessThanOrEqual(CAMERA_LIMITS.maxDistance);
      expect(Math.abs(s.azimuth)).toBeLessThanOrEqual(Math.PI + 1e-9);
      for (const v of [s.azimuth, s.elevation, s.distance, ...s.target]) expect(Number.isFinite(v)).toBe(true);
    }
  });

  it('keeps a legal view as it is', () => {
    const s = clampCamera(FALLBACK, FALLBACK);
    expect(s).toEqual(FALLBACK);
  });
});

describe('framing the whole puppet at start (strings and control included)', () => {
  // A puppet of 0.8 m with its control near 1.9 m: tall and narrow, like ours.
  const box = new Box3(new Vector3(-0.15, 0.04, -0.12), new Vector3(0.15, 1.95, 0.12));
  const margin = 0.08;
  for (const [aspect, azimuth, elevation] of [
    [16 / 9, 0.32, 0.1],
    [9 / 16, 0.32, 0.1], // a phone held upright: the width limits
    [1, -2, 0.8],
  ] as const) {
    it(`fits every corner inside the picture, tight at one edge (aspect ${aspect.toFixed(2)}, azimuth ${azimuth})`, () => {
      const cam = new PerspectiveCamera(38, aspect, 0.01, 100);
      const d = frameDistance(box, azimuth, elevation, cam.fov, aspect, margin);
      const c = box.getCenter(new Vector3());
      orbitToPosition({ azimuth, elevation, distance: d, target: [c.x, c.y, c.z] }, cam.position);
      cam.lookAt(c);
      cam.updateMatrixWorld();
      let widest = 0;
      for (const p of corners(box)) {
        const n = p.clone().project(cam);
        expect(Math.abs(n.x)).toBeLessThanOrEqual(1 - margin + 1e-9);
        expect(Math.abs(n.y)).toBeLessThanOrEqual(1 - margin + 1e-9);
        widest = Math.max(widest, Math.abs(n.x), Math.abs(n.y));
      }
      expect(widest).toBeCloseTo(1 - margin, 6);
    });
  }
});

describe('shadow camera fitted to the puppet', () => {
  it('holds the whole reach box inside the key light frustum', () => {
    const box = new Box3(new Vector3(-1.2, 0, -0.7), new Vector3(1.2, 2.1, 0.7));
    const fit = fitShadow(box, KEY_DISTANCE);
    const cam = new OrthographicCamera(-fit.halfSize, fit.halfSize, fit.halfSize, -fit.halfSize, fit.near, fit.far);
    const c = box.getCenter(new Vector3());
    cam.position.copy(KEY_DIRECTION).multiplyScalar(fit.lightDistance).add(c);
    cam.lookAt(c);
    cam.updateMatrixWorld();
    for (const p of corners(box)) {
      const n = p.clone().project(cam);
      expect(Math.abs(n.x)).toBeLessThanOrEqual(1);
      expect(Math.abs(n.y)).toBeLessThanOrEqual(1);
      expect(Math.abs(n.z)).toBeLessThanOrEqual(1);
    }
    // Not wastefully large: the frustum is no wider than the box's diagonal.
    expect(2 * fit.halfSize).toBeLessThanOrEqual(box.getSize(new Vector3()).length() + 1e-9);
  });
});

describe('framing from a target off the box centre (a shared view that was panned)', () => {
  it('stands farther back, so that the whole box stays in the picture from that target', () => {
    const box = new Box3(new Vector3(-0.6, 0, -0.1), new Vector3(0.6, 1.6, 0.1));
    const centred = frameDistance(box, 0.3, 0.1, 38, 0.8);
    const panned = frameDistance(box, 0.3, 0.1, 38, 0.8, 0.08, new Vector3(0.35, 0.8, 0));
    expect(panned).toBeGreaterThan(centred * 1.2);
    // Every corner inside the frustum of a camera at that distance, looking at the target.
    const cam = new PerspectiveCamera(38, 0.8, 0.01, 100);
    orbitToPosition({ azimuth: 0.3, elevation: 0.1, distance: panned, target: [0.35, 0.8, 0] }, cam.position);
    cam.lookAt(0.35, 0.8, 0);
    cam.updateMatrixWorld();
    for (let i = 0; i < 8; i++) {
      const p = new Vector3(i & 1 ? 0.6 : -0.6, i & 2 ? 1.6 : 0, i & 4 ? 0.1 : -0.1).project(cam);
      expect(Math.abs(p.x)).toBeLessThanOrEqual(1 + 1e-9);
      expect(Math.abs(p.y)).toBeLessThanOrEqual(1 + 1e-9);
    }
  });
});

describe('framing the puppet clear of an open panel (sideInsets)', () => {
  // Canvas sizes and panel places as the app has them (CSS px, canvas coordinates).
  const phoneUp = { w: 390, h: 544, top: 48, panel: { left: 8, top: 406, right: 332, bottom: 536 } };
  const phoneSide = { w: 740, h: 298, top: 48, panel: { left: 8, top: 160, right: 332, bottom: 290 } };

  it('leaves the framing alone when the panel does not cover the puppet (a desktop)', () => {
    const shown = { left: 470, top: 150, right: 830, bottom: 640 };
    expect(sideInsets(1280, 676, 112, { left: 12, top: 524, right: 408, bottom: 664 }, shown)).toEqual({ top: 112, left: 0, bottom: 0 });
    expect(sideInsets(1280, 676, 112, null, shown)).toEqual({ top: 112, left: 0, bottom: 0 });
  });

  it('frames above the panel on a phone held upright, where the panel spans the width', () => {
    const { w, h, top, panel } = phoneUp;
    const s = sideInsets(w, h, top, panel, { left: 60, top: 100, right: 330, bottom: 520 });
    expect(s).toEqual({ top, left: 0, bottom: h - panel.top });
  });

  it('frames right of the panel on a phone on its side, where above it is a strip', () => {
    const { w, h, top, panel } = phoneSide;
    const s = sideInsets(w, h, top, panel, { left: 250, top: 50, right: 640, bottom: 290 });
    expect(s).toEqual({ top, left: panel.right, bottom: 0 });
  });

  it('picks the side where the puppets come out larger, not the larger area (a narrow desktop window)', () => {
    // 1240 × 676 below a 112 px bar, the lesson panel at the bottom left reaching the two
    // puppets: above it is the larger area (1240 × 412) but would leave them 412 px tall at
    // most; right of it (832 × 564) keeps them as tall as with no panel.
    const shown = { left: 300, top: 150, right: 940, bottom: 640 };
    const panel = { left: 12, top: 524, right: 408, bottom: 664 };
    expect(sideInsets(1240, 676, 112, panel, shown)).toEqual({ top: 112, left: 408, bottom: 0 });
  });

  it('leaves a panel over the puppet rather than frame it in a sliver', () => {
    // A panel covering nearly all of a small canvas: neither part reaches MIN_FRAME_SHARE.
    const big = { left: 0, top: 60, right: 300, bottom: 290 };
    const below = 290 - 48;
    expect(60 - 48).toBeLessThan(MIN_FRAME_SHARE * below);
    expect(400 - 300).toBeLessThan(MIN_FRAME_SHARE * 400);
    expect(sideInsets(400, 290, 48, big, { left: 100, top: 60, right: 300, bottom: 280 })).toEqual({ top: 48, left: 0, bottom: 0 });
  });
});
