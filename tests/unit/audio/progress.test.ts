import { describe, expect, it } from 'vitest';
import { progressText } from '../../../src/ui/sound.ts';

describe('the samples’ loading figure in the bar', () => {
  it('keeps one width from 0 to 100 %, so the controls after it do not move under the pointer', () => {
    const lengths = new Set<number>();
    for (let loaded = 0; loaded <= 90; loaded++) lengths.add(progressText(loaded, 90).length);
    expect([...lengths]).toEqual([progressText(0, 1).length]);
    // Padded with figure spaces (a digit's width in tabular figures), not plain spaces.
    expect(progressText(9, 100)).toBe('Piano samples \u2007\u20079\u00a0%');
    expect(progressText(100, 100)).toBe('Piano samples 100\u00a0%');
  });

  it('reads a sane figure for odd counts', () => {
    expect(progressText(5, 0)).toBe('Piano samples 100\u00a0%');
    expect(progressText(-3, 10)).toBe('Piano samples \u2007\u20070\u00a0%');
  });
});
