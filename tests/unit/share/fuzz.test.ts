/**
 * Thousands of random and mutated links (issue 5 item 4): decoding never throws, always
 * answers in bounded time, always gives a state inside every gate, and never echoes the link
 * into a message.
 */
import { deflateRawSync } from 'node:zlib';
import { describe, expect, it } from 'vitest';
import { Rng } from '../../../src/mapping/rng.ts';
import { encodeBase64url } from '../../../src/share/base64url.ts';
import { decodeShareHash, encodeShareHash } from '../../../src/share/hash.ts';
import { expectValidState, int, pick, randomState } from './helpers.ts';

const KEYS = ['v', 'b', 'sp', 'fh', 'st', 'sw', 'cam', 't', 'lesson', 'mode', 'layout', 'tempo', 'loop', 'mc', 'n', 'u', 'm', 'x', '', '%', 'constructor', '__proto__'];
/** Longest a decode may take (ms), a bomb included, on a loaded two-core machine. */
const MAX_DECODE_MS = 3000;

function hostileValues(rng: Rng): readonly string[] {
  const junk = new Uint8Array(600).map(() => Math.floor(rng.next() * 256));
  return [
    '', 'NaN', '-Infinity', 'Infinity', '1e999', '-1e999', '-0', '0x1F', '1_000', ' 5 ', '9'.repeat(400), '1e-400', '-5', '1e308',
    '<script>alert(1)</script>', '%3Cimg%20src%3Dx%20onerror%3Dalert(1)%3E', '"><svg onload=alert(1)>',
    'javascript:alert(1)', 'data:text/html,%3Cb%3E', 'http://example.org/a.mid', 'file:///etc/passwd', 'https://example.org/a.mid', 'https://u:p@example.org/a.mid',
    '%', '%zz', '%ED%A0%80', '%E0%A4%A', '%00%01%1B', '\u202e', '😀'.repeat(300),
    ',,,,,', '1,2,3,4,5,6', 'NaN,0,0,0,0,0', '1e300,1,1,1,1,1', '0,0,0,0,0,0,0,0', '2,1', '0,1e999', '4,4', '3,9',
    'female', 'male', 'wait', 'follow', 'ghost', 'beside', '1', '0', 'true',
    encodeBase64url(junk), encodeBase64url(junk.subarray(0, 7)), 'A', 'AAAA', '====', '-_-_',
    encodeBase64url(deflateRawSync(new TextEncoder().encode('<html>not midi</html>'))),
  ];
}

/** A mutated link: small edits a chat app, a truncation or an attacker might make. */
function mutate(rng: Rng, hash: string, values: readonly string[], bomb: string): string {
  const ops = int(rng, 1, 4);
  let h = hash;
  for (let i = 0; i < ops; i++) {
    const at = int(rng, 0, h.length);
    switch (int(rng, 0, 8)) {
      case 0: // one character changed
        h = h.slice(0, at) + pick(rng, ['&', '=', '#', '%', '+', ' ', 'A', '-', '_', '.', ',', '\u0000', 'é', '<']) + h.slice(at + 1);
        break;
      case 1: // a range cut out
        h = h.slice(0, at) + h.slice(at + int(rng, 1, 200));
        break;
      case 2: // truncated
        h = h.slice(0, at);
        break;
      case 3: // a hostile pair added
        h += `&${pick(rng, KEYS)}=${pick(rng, values)}`;
        break;
      case 4: // a hostile pair at the front, where the first of a repeated key wins
        h = `#${pick(rng, KEYS)}=${pick(rng, values)}&${h.replace(/^#/, '')}`;
        break;
      case 5: // a segment doubled
        h = h.slice(0, at) + h.slice(at, at + int(rng, 1, 300)) + h.slice(at);
        break;
      case 6: // a value replaced
        h = h.replace(new RegExp(`([#&]${pick(rng, KEYS.slice(0, 17))}=)[^&]*`), `$1${pick(rng, values)}`);
        break;
      case 7: // noise
        h = h.slice(0, at) + String.fromCharCode(...Array.from({ length: int(rng, 1, 30) }, () => int(rng, 0, 0xffff))) + h.slice(at);
        break;
      default: // rarely, a decompression bomb as the piece
        h = rng.next() < 0.1 ? `${h}&m=${bomb}` : h.toUpperCase();
    }
  }
  return h;
}

describe('decoding random and mutated links', () => {
  it('never throws, stays bounded in time and always gives a valid state (3000 seeded cases)', async () => {
    const rng = new Rng(99);
    const values = hostileValues(rng);
    const bomb = encodeBase64url(deflateRawSync(new Uint8Array(30 * 1024 * 1024)));
    const bases: string[] = [];
    for (let k = 0; k < 40; k++) {
      const r = await encodeShareHash(randomState(rng));
      if (r.ok) bases.push(r.hash);
    }
    expect(bases.length).toBe(40);

    let worst = 0;
    let withMessages = 0;
    let withPiece = 0;
    for (let k = 0; k < 3000; k++) {
      const hash =
        k % 10 === 9
          ? `#${Array.from({ length: int(rng, 1, 8) }, () => `${pick(rng, KEYS)}=${pick(rng, values)}`).join('&')}`
          : mutate(rng, pick(rng, bases), values, bomb);
      const t0 = performance.now();
      const r = await decodeShareHash(hash);
      const dt = performance.now() - t0;
      worst = Math.max(worst, dt);
      expect(dt).toBeLessThan(MAX_DECODE_MS);
      expectValidState(r.state);
      expect(r.messages.length).toBeLessThanOrEqual(KEYS.length);
      for (const m of r.messages) {
        expect(typeof m).toBe('string');
        expect(m.length).toBeGreaterThan(0);
        expect(m).not.toMatch(/[<>\u0000\u202e]|onerror|alert/);
        // The catch-all (an exception inside decoding) must never be what answered.
        expect(m).not.toMatch(/^This link could not be read/);
      }
      if (r.messages.length > 0) withMessages++;
      if (r.state.piece !== undefined) withPiece++;
    }
    // The mutations did break links, and left some intact enough to carry a piece.
    expect(withMessages).toBeGreaterThan(1000);
    expect(withPiece).toBeGreaterThan(200);
    console.log(`fuzz: 3000 links, worst decode ${worst.toFixed(1)} ms, ${withMessages} with messages, ${withPiece} with a piece`);
  });
});
