/**
 * Seeded pseudo-random numbers (mulberry32: integer arithmetic only, so identical in every
 * engine). The mapping draws all of its randomness (§4.5.2 sway amplitude) from one of these.
 */
export class Rng {
  private s: number;
  constructor(seed: number) {
    this.s = seed >>> 0;
  }
  /** A float in [0, 1). */
  next(): number {
    this.s = (this.s + 0x6d2b79f5) | 0;
    let t = this.s;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  }
  reseed(seed: number): void {
    this.s = seed >>> 0;
  }
}

/** The same generator as a function (fixtures, the floor texture): each call gives the next float in [0, 1). */
export function seededRandom(seed: number): () => number {
  const r = new Rng(seed);
  return () => r.next();
}
