/**
 * A procedural plank floor, computed into an RGBA buffer (no canvas, no network fetch), so the
 * texture is the same everywhere and Node can test it. Randomness comes from a seeded generator.
 */

import { seededRandom } from '../mapping/rng.ts';

export interface WoodOptions {
  readonly size: number; // texture side, px (a power of two, for mipmaps)
  readonly planks: number; // planks across the texture
  readonly seed: number;
}

export const DEFAULT_WOOD: WoodOptions = { size: 256, planks: 8, seed: 7 };

/** Warm oak: the base colour the planks vary around (sRGB 0–255). */
const OAK = [146, 104, 70] as const;

/**
 * RGBA pixels of planks running along v (toward the audience), each with its own tone, wavy
 * grain, a dark seam on its long edge and one butt joint at a random place along it. Tiles
 * seamlessly in both directions.
 */
export function woodPixels(o: WoodOptions = DEFAULT_WOOD): Uint8Array {
  const { size, planks, seed } = o;
  const rnd = seededRandom(seed);
  const out = new Uint8Array(size * size * 4);
  const pw = size / planks;
  const tone: number[] = [];
  const joint: number[] = [];
  const phase: number[] = [];
  for (let k = 0; k < planks; k++) {
    tone.push(0.82 + 0.3 * rnd());
    joint.push(Math.floor(rnd() * size));
    phase.push(rnd() * 6.283);
  }
  for (let y = 0; y < size; y++) {
    for (let x = 0; x < size; x++) {
      const k = Math.floor(x / pw);
      const u = (x - k * pw) / pw; // 0..1 across the plank
      const v = (2 * Math.PI * y) / size; // around the tile, so the grain wraps
      const wobble = 0.6 * Math.sin(v * 2 + phase[k]) + 0.25 * Math.sin(v * 5 + 2 * phase[k]);
      const grain = 0.5 + 0.5 * Math.sin((u * 9 + wobble) * Math.PI * 2);
      const fine = 0.5 + 0.5 * Math.sin((u * 37 + wobble * 3) * Math.PI * 2);
      let f = tone[k] * (0.86 + 0.1 * grain + 0.05 * fine);
      const edge = Math.min(x - k * pw, (k + 1) * pw - 1 - x);
      if (edge < 1) f *= 0.45; // seam between planks
      const dj = Math.abs(y - joint[k]);
      if (Math.min(dj, size - dj) < 1) f *= 0.55; // butt joint across the plank
      const i = (y * size + x) * 4;
      out[i] = Math.min(255, OAK[0] * f);
      out[i + 1] = Math.min(255, OAK[1] * f);
      out[i + 2] = Math.min(255, OAK[2] * f);
      out[i + 3] = 255;
    }
  }
  return out;
}
