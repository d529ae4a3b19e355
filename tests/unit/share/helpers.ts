/** Seeded random share states and the validity check every decoded state must pass. */
import { expect } from 'vitest';
import { Rng } from '../../../src/mapping/rng.ts';
import { MAX_RATE, MIN_RATE } from '../../../src/player/transport.ts';
import { CAMERA_LIMITS, clampCamera } from '../../../src/render/framing.ts';
import { DEFAULT_SHARE_CAMERA, MAX_EMBED_PIECE_BYTES, MAX_START_SECONDS, type ShareState, type SharedPiece } from '../../../src/share/hash.ts';
import { checkPieceUrl } from '../../../src/share/pieceUrl.ts';
import { cleanName } from '../../../src/share/text.ts';
import { sanitizeSettings, SPLIT_MAX, SPLIT_MIN } from '../../../src/sim/settings.ts';

export function between(rng: Rng, lo: number, hi: number): number {
  return lo + (hi - lo) * rng.next();
}

export function int(rng: Rng, lo: number, hi: number): number {
  return lo + Math.floor(rng.next() * (hi - lo + 1));
}

export function pick<T>(rng: Rng, list: readonly T[]): T {
  return list[Math.floor(rng.next() * list.length)];
}

/** Characters a name may hold: ASCII, accents, CJK, an emoji (a surrogate pair), markup. */
const NAME_POOL = ['a', 'Z', '7', ' ', '-', '(', ')', '<', '>', '&', '=', '+', '%', '#', '"', "'", 'é', 'ü', 'ß', '–', '♪', '月', '光', '😀', '🎹', '\u200d'];

export function randomName(rng: Rng): string {
  let s = '';
  const n = int(rng, 0, 40);
  for (let i = 0; i < n; i++) s += pick(rng, NAME_POOL);
  return cleanName(s);
}

/** A value in [lo, hi], sometimes exactly an end (clamping edges are where bugs live). */
function edgy(rng: Rng, lo: number, hi: number): number {
  const r = rng.next();
  return r < 0.1 ? lo : r < 0.2 ? hi : between(rng, lo, hi);
}

/** Bytes like a MIDI file: the header, then runs that compress (as real files do) mixed with noise. */
export function midiLikeBytes(rng: Rng, length: number): Uint8Array {
  const b = new Uint8Array(Math.max(14, length));
  b.set([0x4d, 0x54, 0x68, 0x64, 0, 0, 0, 6, 0, 1, 0, 2, 1, 0xe0]);
  for (let i = 14; i < b.length; i++) b[i] = rng.next() < 0.9 ? [0x90, 0x3c, 0x40, 0x00, 0x80][i % 5] : int(rng, 0, 255);
  return b;
}

function randomPiece(rng: Rng): SharedPiece | undefined {
  const r = rng.next();
  if (r < 0.3) return undefined;
  if (r < 0.7) return { kind: 'embedded', bytes: midiLikeBytes(rng, int(rng, 14, 3000)), name: randomName(rng) };
  const path = Array.from({ length: int(rng, 1, 4) }, () => pick(rng, ['songs', 'a b', 'Für Elise', '%41', 'x?y=1&z=2', 'q#frag', '月光'])).join('/');
  const url = new URL(`https://${pick(rng, ['example.org', 'music.example.com:8443', 'ÉCOLE.example'])}/${path}.mid`).href;
  const name = randomName(rng);
  return name === '' ? { kind: 'url', url } : { kind: 'url', url, name };
}

/** A state as the app holds it: every value already inside its gate (so the round trip must be exact). */
export function randomState(rng: Rng): ShareState {
  const L = CAMERA_LIMITS;
  const state: { -readonly [K in keyof ShareState]: ShareState[K] } = {
    settings: {
      build: rng.next() < 0.5 ? 'female' : 'male',
      split: int(rng, SPLIT_MIN, SPLIT_MAX),
      followHands: rng.next() < 0.5,
      stiffness: edgy(rng, 0, 1),
      sway: edgy(rng, 0, 1),
      settle: edgy(rng, 0, 1),
    },
    start: rng.next() < 0.3 ? 0 : edgy(rng, 0, MAX_START_SECONDS) * (rng.next() < 0.5 ? 1e-3 : 1),
    lesson: rng.next() < 0.5,
  };
  if (rng.next() < 0.6) {
    state.camera = clampCamera(
      {
        azimuth: between(rng, -3.14159, 3.14159),
        elevation: edgy(rng, L.minElevation, L.maxElevation),
        distance: edgy(rng, L.minDistance, L.maxDistance),
        target: [rng.next() < 0.1 ? -0 : edgy(rng, -L.maxTargetOffset, L.maxTargetOffset), edgy(rng, L.minTargetY, L.maxTargetY), edgy(rng, -L.maxTargetOffset, L.maxTargetOffset)],
      },
      DEFAULT_SHARE_CAMERA,
    );
  }
  const m = rng.next();
  if (m < 0.33) state.mode = 'wait';
  else if (m < 0.66) state.mode = 'follow';
  if (rng.next() < 0.5) state.tempo = edgy(rng, MIN_RATE, MAX_RATE);
  const piece = randomPiece(rng);
  if (piece !== undefined) state.piece = piece;
  return state;
}

/** What every decoded state must be, whatever the link: inside every gate the app has. */
export function expectValidState(state: ShareState): void {
  const gated = sanitizeSettings(state.settings);
  expect(gated.corrected).toEqual([]);
  expect(state.settings).toEqual(gated.settings);
  expect(Object.keys(state.settings).sort()).toEqual(['build', 'followHands', 'settle', 'split', 'stiffness', 'sway']);
  if (state.camera !== undefined) {
    const c = state.camera;
    const L = CAMERA_LIMITS;
    expect(Math.abs(c.azimuth)).toBeLessThanOrEqual(Math.PI + 1e-9);
    expect(c.elevation).toBeGreaterThanOrEqual(L.minElevation);
    expect(c.elevation).toBeLessThanOrEqual(L.maxElevation);
    expect(c.distance).toBeGreaterThanOrEqual(L.minDistance);
    expect(c.distance).toBeLessThanOrEqual(L.maxDistance);
    expect(c.target[1]).toBeGreaterThanOrEqual(L.minTargetY);
    expect(c.target[1]).toBeLessThanOrEqual(L.maxTargetY);
    for (const k of [0, 2]) expect(Math.abs(c.target[k])).toBeLessThanOrEqual(L.maxTargetOffset);
  }
  if (state.zoom !== undefined) {
    expect(state.camera, 'a zoom only comes with a camera').toBeDefined();
    expect(state.zoom).toBeGreaterThanOrEqual(0.05);
    expect(state.zoom).toBeLessThanOrEqual(20);
  }
  expect(Number.isFinite(state.start)).toBe(true);
  expect(state.start).toBeGreaterThanOrEqual(0);
  expect(state.start).toBeLessThanOrEqual(MAX_START_SECONDS);
  expect(typeof state.lesson).toBe('boolean');
  if (state.loop !== undefined) {
    expect(state.loop.a).toBeGreaterThanOrEqual(0);
    expect(state.loop.b).toBeGreaterThan(state.loop.a);
    expect(state.loop.b).toBeLessThanOrEqual(MAX_START_SECONDS);
  }
  if (state.mode !== undefined) expect(['wait', 'follow']).toContain(state.mode);
  if (state.tempo !== undefined) {
    expect(state.tempo).toBeGreaterThanOrEqual(MIN_RATE);
    expect(state.tempo).toBeLessThanOrEqual(MAX_RATE);
  }
  const p = state.piece;
  if (p !== undefined) {
    if (p.kind === 'embedded') {
      expect(p.bytes).toBeInstanceOf(Uint8Array);
      expect(p.bytes.length).toBeGreaterThan(0);
      expect(p.bytes.length).toBeLessThanOrEqual(MAX_EMBED_PIECE_BYTES);
      expect(p.name).toBe(cleanName(p.name));
    } else {
      const checked = checkPieceUrl(p.url);
      expect(checked.ok).toBe(true);
      if (checked.ok) expect(checked.url.protocol).toBe('https:');
      if (p.name !== undefined) {
        expect(p.name).not.toBe('');
        expect(p.name).toBe(cleanName(p.name));
      }
    }
  }
}

/** Byte equality, fast (vitest's deep equality walks a typed array element by element). */
export function sameBytes(a: Uint8Array | null, b: Uint8Array): boolean {
  return a !== null && a.length === b.length && Buffer.compare(Buffer.from(a.buffer, a.byteOffset, a.length), Buffer.from(b.buffer, b.byteOffset, b.length)) === 0;
}

/** The state with its piece's bytes as hex, so toEqual compares it quickly and prints it readably. */
export function comparable(state: ShareState): unknown {
  const p = state.piece;
  if (p === undefined || p.kind !== 'embedded') return state;
  return { ...state, piece: { ...p, bytes: Buffer.from(p.bytes).toString('hex') } };
}
