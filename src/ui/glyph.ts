/**
 * Whether this browser has a font that draws a character. A machine without CJK fonts draws
 * 操 as an empty box (the font's "missing glyph"), which looks broken in the brand; the bar
 * then leaves the character out. The test: the character drawn on a canvas must differ from
 * a code point no font draws (U+10FFFD, private use), which every font shows as its missing
 * glyph.
 */
const NO_GLYPH = String.fromCodePoint(0x10fffd);

export function glyphDrawn(ch: string, font: string): boolean {
  const canvas = document.createElement('canvas');
  canvas.width = 64;
  canvas.height = 64;
  const g = canvas.getContext('2d', { willReadFrequently: true });
  // Without a 2D canvas there is nothing to compare: keep the character (the usual case).
  if (g === null) return true;
  const draw = (s: string): Uint8ClampedArray => {
    g.clearRect(0, 0, 64, 64);
    g.font = font;
    g.fillStyle = '#000';
    g.textBaseline = 'middle';
    g.fillText(s, 4, 32);
    return g.getImageData(0, 0, 64, 64).data;
  };
  const a = draw(ch);
  const b = draw(NO_GLYPH);
  for (let i = 3; i < a.length; i += 4) if (a[i] !== b[i]) return true;
  return false;
}
