import { describe, expect, it } from 'vitest';
import { shortOfMemory } from '../../../src/audio/memory.ts';

describe('shortOfMemory (when the piano samples are kept small)', () => {
  it('keeps them small on phones, on tablets that do not say how much memory they have, and on any device of 4 GB or less', () => {
    // An Android phone in Chrome, and an iPhone in Safari (no deviceMemory).
    expect(shortOfMemory({ deviceMemory: 8, coarsePointer: true, shortSidePx: 412 })).toBe(true);
    expect(shortOfMemory({ deviceMemory: undefined, coarsePointer: true, shortSidePx: 390 })).toBe(true);
    // An iPad in Safari: a 3 GB one is as much at risk, and it does not say.
    expect(shortOfMemory({ deviceMemory: undefined, coarsePointer: true, shortSidePx: 820 })).toBe(true);
    // A 4 GB laptop in Chrome, with a mouse.
    expect(shortOfMemory({ deviceMemory: 4, coarsePointer: false, shortSidePx: 768 })).toBe(true);
  });

  it('keeps them as decoded on desktops and laptops (touch screens included) and on tablets that say they have 8 GB', () => {
    expect(shortOfMemory({ deviceMemory: 8, coarsePointer: false, shortSidePx: 1080 })).toBe(false);
    // Safari or Firefox on a Mac: no deviceMemory, a fine pointer.
    expect(shortOfMemory({ deviceMemory: undefined, coarsePointer: false, shortSidePx: 900 })).toBe(false);
    // An Android tablet in Chrome with 8 GB.
    expect(shortOfMemory({ deviceMemory: 8, coarsePointer: true, shortSidePx: 800 })).toBe(false);
  });
});
