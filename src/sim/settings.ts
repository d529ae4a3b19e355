import type { BuildName } from '../physics/layout.ts';

/**
 * Everything a user can set that changes the dance. One validated shape, shared by the
 * settings bar, the worker and (later) share links, so a value can never reach the core
 * unchecked. `sanitizeSettings` is the one gate: it accepts anything and returns safe
 * values plus the names of the fields it had to correct.
 */
export interface DanceSettings {
  build: BuildName;
  /** §4.1.2 split point, MIDI note (default middle C). */
  split: number;
  /** Follow the two hands as they move instead of a fixed split (DESIGN.md). */
  followHands: boolean;
  /** 0 = floppy, 1 = stiff joints and strings (maps to the solver's compliance). */
  stiffness: number;
  /** §4.5 amount of head-string sway, 0..1. */
  sway: number;
  /** 0 = the puppet swings on for long after a move, 1 = it settles within a second (the solver's damping, DESIGN.md). */
  settle: number;
}

export const DEFAULT_SETTINGS: Readonly<DanceSettings> = Object.freeze({
  build: 'female',
  split: 60,
  followHands: true,
  stiffness: 0.7,
  sway: 0.5,
  // 0.25: air drag 0.1/s, the puppet's drag from the start (a swing's amplitude decays with
  // τ ≈ 16.5 s measured, docs/physics.md: the comic inertia of DESIGN.md).
  settle: 0.25,
});

export const SPLIT_MIN = 36;
export const SPLIT_MAX = 84;

function num(v: unknown, min: number, max: number, fallback: number, round: boolean): [number, boolean] {
  const n = typeof v === 'number' ? v : typeof v === 'string' && v.trim() !== '' ? Number(v) : NaN;
  if (!Number.isFinite(n)) return [fallback, true];
  const r = round ? Math.round(n) : n;
  if (r < min) return [min, true];
  if (r > max) return [max, true];
  return [r, false];
}

export interface SanitizeResult {
  readonly settings: DanceSettings;
  /** Fields that were present but invalid, and were replaced by a safe value. */
  readonly corrected: readonly string[];
}

export function sanitizeSettings(input: unknown, base: Readonly<DanceSettings> = DEFAULT_SETTINGS): SanitizeResult {
  const out: DanceSettings = { ...base };
  const corrected: string[] = [];
  if (typeof input !== 'object' || input === null) return { settings: out, corrected };
  const o = input as Record<string, unknown>;
  if ('build' in o) {
    if (o.build === 'female' || o.build === 'male') out.build = o.build;
    else corrected.push('build');
  }
  if ('followHands' in o) {
    if (typeof o.followHands === 'boolean') out.followHands = o.followHands;
    else if (o.followHands === '1' || o.followHands === '0') out.followHands = o.followHands === '1';
    else corrected.push('followHands');
  }
  const fields: [keyof DanceSettings, number, number, boolean][] = [
    ['split', SPLIT_MIN, SPLIT_MAX, true],
    ['stiffness', 0, 1, false],
    ['sway', 0, 1, false],
    ['settle', 0, 1, false],
  ];
  for (const [key, min, max, round] of fields) {
    if (!(key in o)) continue;
    const [v, bad] = num(o[key], min, max, base[key] as number, round);
    (out as unknown as Record<string, number>)[key] = v;
    if (bad) corrected.push(key);
  }
  return { settings: out, corrected };
}

/**
 * The settings slider is 0 (springy) … 1 (stiff). Compliance α = 1/k (DESIGN.md: the
 * paper's spring constant turned inside out), spread logarithmically so each step of the
 * slider feels alike: α from 1e-6 down to 1e-8 m/N (the solver's default). Softer than
 * 1e-6 the joints visibly open under hard strikes (docs/physics.md). A table of decimal
 * literals (10^(−6 − s/8), s = 0…16) interpolated linearly, rather than Math.pow at run
 * time, so Node and every browser compute the same bits.
 */
const COMPLIANCE_TABLE: readonly number[] = [
  1.000e-06, 7.499e-07, 5.623e-07, 4.217e-07, 3.162e-07, 2.371e-07, 1.778e-07, 1.334e-07, 1.000e-07, 7.499e-08, 5.623e-08, 4.217e-08, 3.162e-08, 2.371e-08, 1.778e-08, 1.334e-08, 1.000e-08,
];

/** A slider value 0 … 1 (clamped) read off `table`, evenly spaced over it, linearly between entries. */
function fromTable(table: readonly number[], slider: number): number {
  const s = slider < 0 ? 0 : slider > 1 ? 1 : slider;
  const x = s * (table.length - 1);
  const i = Math.min(table.length - 2, Math.floor(x));
  const f = x - i;
  return table[i] + (table[i + 1] - table[i]) * f;
}

export function stiffnessToCompliance(stiffness: number): number {
  return fromTable(COMPLIANCE_TABLE, stiffness);
}

/**
 * The Settle slider, 0 … 1 → the solver's air drag on every body (1/s; a swing's amplitude
 * decays about as e^(−drag·t/2), with the integrator's own slight loss): 0.03/s (τ ≈ 40 s) to 3/s (settles in
 * under a second), about ×1.8 per eighth of the slider, so each step feels alike. The default
 * (0.25) is exactly 0.1/s, the drag the puppet always had. Decimal literals interpolated
 * linearly, not Math.pow, so Node and every browser compute the same bits.
 */
const DRAG_TABLE: readonly number[] = [0.03, 0.055, 0.1, 0.18, 0.3, 0.55, 1, 1.7, 3];

export function settleToDamping(settle: number): number {
  return fromTable(DRAG_TABLE, settle);
}

/**
 * Seed of the §4.5 sway's random amplitude. Fixed, so the same performance always gives
 * the same dance: in the browser, in the offline trace and in tests.
 */
export const DANCE_SEED = 20261213;
