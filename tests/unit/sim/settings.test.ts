import { describe, expect, it } from 'vitest';
import { DEFAULT_SETTINGS, SPLIT_MAX, sanitizeSettings, settleToDamping, stiffnessToCompliance } from '../../../src/sim/settings.ts';

describe('sanitizeSettings (the one gate for every setting)', () => {
  it('keeps valid settings as they are', () => {
    const s = { build: 'male', split: 55, followHands: false, stiffness: 0.2, sway: 1, settle: 0.9 };
    const r = sanitizeSettings(s);
    expect(r.settings).toEqual(s);
    expect(r.corrected).toEqual([]);
  });

  it('replaces absurd and non-numeric values with safe ones and names them', () => {
    const r = sanitizeSettings({ build: '<script>', split: 1e9, stiffness: 'soft', sway: NaN, followHands: 'maybe', settle: -2 });
    expect(r.settings.build).toBe(DEFAULT_SETTINGS.build);
    expect(r.settings.split).toBe(SPLIT_MAX);
    expect(r.settings.stiffness).toBe(DEFAULT_SETTINGS.stiffness);
    expect(r.settings.sway).toBe(DEFAULT_SETTINGS.sway);
    expect(r.settings.followHands).toBe(DEFAULT_SETTINGS.followHands);
    expect(r.settings.settle).toBe(0);
    expect([...r.corrected].sort()).toEqual(['build', 'followHands', 'settle', 'split', 'stiffness', 'sway']);
  });

  it('ignores unknown keys and non-objects', () => {
    expect(sanitizeSettings({ evil: 1 }).settings).toEqual(DEFAULT_SETTINGS);
    expect(sanitizeSettings(null).settings).toEqual(DEFAULT_SETTINGS);
    expect(sanitizeSettings('x').settings).toEqual(DEFAULT_SETTINGS);
  });

  it('does not read an empty or blank value as 0 (a stiffness of 0 would make the puppet floppy without a word)', () => {
    const r = sanitizeSettings({ stiffness: '', sway: '  ', settle: '0.5' });
    expect(r.settings.stiffness).toBe(DEFAULT_SETTINGS.stiffness);
    expect(r.settings.sway).toBe(DEFAULT_SETTINGS.sway);
    expect(r.settings.settle, 'a number written out is read').toBe(0.5);
    expect([...r.corrected].sort()).toEqual(['stiffness', 'sway']);
  });

  it('rounds the split to a whole key', () => {
    expect(sanitizeSettings({ split: 60.6 }).settings.split).toBe(61);
  });
});

describe('settle → the solver\'s damping (DESIGN.md: damping as its own setting)', () => {
  it('runs from a long swing to a quick rest, rising all the way, and keeps the old drag as the default', () => {
    expect(settleToDamping(0)).toBeCloseTo(0.03, 12);
    expect(settleToDamping(1)).toBeCloseTo(3, 12);
    expect(settleToDamping(DEFAULT_SETTINGS.settle)).toBe(0.1);
    let last = -1;
    for (let s = 0; s <= 1.0000001; s += 0.01) {
      const d = settleToDamping(s);
      expect(d).toBeGreaterThan(last);
      last = d;
    }
    expect(settleToDamping(-5)).toBe(settleToDamping(0));
    expect(settleToDamping(9)).toBe(settleToDamping(1));
  });
});

describe('stiffness → compliance (α = 1/k, DESIGN.md)', () => {
  it('gets stiffer (less compliant) as the slider rises, across its whole range', () => {
    let prev = Infinity;
    for (let s = 0; s <= 1.0001; s += 0.05) {
      const a = stiffnessToCompliance(s);
      expect(a).toBeLessThan(prev);
      prev = a;
    }
    expect(stiffnessToCompliance(0)).toBeCloseTo(1e-6, 14);
    expect(stiffnessToCompliance(1)).toBeCloseTo(1e-8, 14);
  });
});
