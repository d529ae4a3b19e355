/**
 * The share-link format (issue 5 items 1, 2 and 4; DESIGN.md "Sharing"; docs/share.md):
 * readable keys, the piece compressed into the hash, and hostile or broken links opening the
 * app with safe defaults and one plain-text message per bad part.
 */
import { readFileSync } from 'node:fs';
import { crc32 as zlibCrc32, deflateRawSync } from 'node:zlib';
import { describe, expect, it } from 'vitest';
import { Rng } from '../../../src/mapping/rng.ts';
import { MAX_RATE, MIN_RATE } from '../../../src/player/transport.ts';
import { CAMERA_LIMITS } from '../../../src/render/framing.ts';
import { encodeBase64url } from '../../../src/share/base64url.ts';
import {
  decodeShareHash,
  defaultShareState,
  encodeShareHash,
  LONG_LINK_CHARS,
  MAX_EMBED_COMPRESSED_BYTES,
  MAX_EMBED_PIECE_BYTES,
  MAX_HASH_LENGTH,
  MAX_START_SECONDS,
  shareUrl,
  type ShareState,
} from '../../../src/share/hash.ts';
import { DEFAULT_SETTINGS, SPLIT_MAX } from '../../../src/sim/settings.ts';
import { expectValidState, sameBytes } from './helpers.ts';

const DEMO = new Uint8Array(readFileSync(new URL('../../../public/demo.mid', import.meta.url)));

const LESSON: ShareState = {
  settings: { build: 'male', split: 58, followHands: false, stiffness: 0.7, sway: 0.5, settle: 0.8 },
  camera: { azimuth: 0.32, elevation: 0.1, distance: 3.4, target: [0, 0.95, 0] },
  start: 12.5,
  lesson: true,
  mode: 'wait',
  tempo: 0.75,
};

async function encoded(state: ShareState): Promise<string> {
  const r = await encodeShareHash(state);
  if (!r.ok) throw new Error(r.message);
  return r.hash;
}

/** Incompressible bytes: random, after a MIDI header. */
function noise(seed: number, length: number): Uint8Array {
  const rng = new Rng(seed);
  const b = new Uint8Array(length).map(() => Math.floor(rng.next() * 256));
  b.set([0x4d, 0x54, 0x68, 0x64]);
  return b;
}

describe('the share hash is readable', () => {
  it('writes the documented keys in order, with plain numbers and a readable camera', async () => {
    expect(await encoded(LESSON)).toBe('#v=1&b=male&sp=58&fh=0&st=0.7&sw=0.5&se=0.8&cam=0.32,0.1,3.4,0,0.95,0&t=12.5&lesson=1&mode=wait&tempo=0.75');
  });

  it('puts the name before the piece and percent-encodes everything a linkifier or URLSearchParams could misread', async () => {
    const hash = await encoded({ ...LESSON, piece: { kind: 'url', url: 'https://example.org/a.mid?x=1&y=2', name: 'A & B = (C+D) #1' } });
    expect(hash).toMatch(/&n=A%20%26%20B%20%3D%20%28C%2BD%29%20%231&u=https:\/\/example\.org\/a\.mid%3Fx%3D1%26y%3D2$/);
    expect(hash.slice(1)).not.toMatch(/[ "<>`'()+#]/);
  });

  it('embeds a small piece compressed: the demo (4.5 KB of MIDI) takes well under half its base64 size', async () => {
    const hash = await encoded({ ...LESSON, piece: { kind: 'embedded', bytes: DEMO, name: 'Demo' } });
    const m = new URLSearchParams(hash.slice(1)).get('m') ?? '';
    expect(m).toMatch(/^[A-Za-z0-9_-]+$/);
    expect(m.length).toBeLessThan((DEMO.length * 4) / 3 / 2);
    const back = await decodeShareHash(hash);
    expect(back.messages).toEqual([]);
    expect(back.state.piece?.kind).toBe('embedded');
    if (back.state.piece?.kind === 'embedded') {
      expect(sameBytes(back.state.piece.bytes, DEMO)).toBe(true);
      expect(back.state.piece.name).toBe('Demo');
    }
  });

  it('builds the link from the page address, dropping any query string', () => {
    expect(shareUrl({ origin: 'https://ayatsuri.example', pathname: '/app/' }, '#v=1&t=3')).toBe('https://ayatsuri.example/app/#v=1&t=3');
    expect(shareUrl({ origin: 'https://ayatsuri.example', pathname: '/' }, 'v=1')).toBe('https://ayatsuri.example/#v=1');
  });
});

describe('encoding refuses what a link cannot carry, with a message', () => {
  it(`refuses a piece over ${MAX_EMBED_COMPRESSED_BYTES / 1024} KiB compressed, and says how to share it instead`, async () => {
    const r = await encodeShareHash({ ...LESSON, piece: { kind: 'embedded', bytes: noise(1, 40_000), name: 'Big' } });
    expect(r.ok).toBe(false);
    if (!r.ok) {
      expect(r.message).toMatch(/too large to put in a link/);
      expect(r.message).toMatch(/32 KiB/);
      expect(r.message).toMatch(/https:\/\//);
    }
  });

  it('embeds a piece just under the limit, and the link still opens', async () => {
    const bytes = noise(2, MAX_EMBED_COMPRESSED_BYTES - 200);
    const r = await encodeShareHash({ ...LESSON, piece: { kind: 'embedded', bytes, name: 'x' } });
    expect(r.ok).toBe(true);
    if (!r.ok) return;
    expect(r.hash.length).toBeLessThan(MAX_HASH_LENGTH);
    expect(r.notes.some((n) => n.includes('chat apps'))).toBe(true);
    const back = await decodeShareHash(r.hash);
    expect(back.messages).toEqual([]);
    expect(back.state.piece?.kind === 'embedded' && sameBytes(back.state.piece.bytes, bytes)).toBe(true);
  });

  it(`refuses a piece over ${MAX_EMBED_PIECE_BYTES / 1024 / 1024} MiB even when it would compress small`, async () => {
    const r = await encodeShareHash({ ...LESSON, piece: { kind: 'embedded', bytes: new Uint8Array(MAX_EMBED_PIECE_BYTES + 1), name: '' } });
    expect(r.ok).toBe(false);
  });

  it('shares a piece too large to embed by the address it was opened from, and says so', async () => {
    const r = await encodeShareHash({ ...LESSON, piece: { kind: 'embedded', bytes: noise(3, 40_000), name: 'Big' } }, { fallbackUrl: 'https://example.org/big.mid' });
    expect(r.ok).toBe(true);
    if (!r.ok) return;
    expect(r.notes.some((n) => n.includes('names the address'))).toBe(true);
    const back = await decodeShareHash(r.hash);
    expect(back.state.piece).toEqual({ kind: 'url', url: 'https://example.org/big.mid', name: 'Big' });
  });

  it('refuses to name a piece by an address that is not https', async () => {
    const r = await encodeShareHash({ ...LESSON, piece: { kind: 'url', url: 'http://example.org/a.mid' } });
    expect(r.ok).toBe(false);
    const f = await encodeShareHash({ ...LESSON, piece: { kind: 'embedded', bytes: noise(4, 40_000), name: '' } }, { fallbackUrl: 'javascript:alert(1)' });
    expect(f.ok).toBe(false);
  });

  it('refuses an empty piece', async () => {
    expect((await encodeShareHash({ ...LESSON, piece: { kind: 'embedded', bytes: new Uint8Array(0), name: '' } })).ok).toBe(false);
  });

  it('writes only gated values: an app state with bad numbers gives a link that opens without complaint', async () => {
    const hash = await encoded({
      settings: { build: 'male', split: 200, followHands: true, stiffness: Number.NaN, sway: -3, settle: 7 },
      camera: { azimuth: 7, elevation: 9, distance: 0, target: [Infinity, -1, 5] },
      start: -4,
      lesson: false,
      tempo: 100,
    });
    const back = await decodeShareHash(hash);
    expect(back.messages).toEqual([]);
    expectValidState(back.state);
    expect(back.state.settings.split).toBe(SPLIT_MAX);
    expect(back.state.start).toBe(0);
    expect(back.state.tempo).toBe(MAX_RATE);
  });

  it('does not note a short link as long', async () => {
    const r = await encodeShareHash(LESSON);
    expect(r.ok && r.hash.length < LONG_LINK_CHARS && r.notes.length === 0).toBe(true);
  });
});

describe('decoding an ordinary or empty hash', () => {
  it('gives the defaults with nothing to say for "", "#" and an in-page anchor', async () => {
    for (const h of ['', '#', '#top', '#section=intro']) {
      const r = await decodeShareHash(h);
      expect(r.found).toBe(false);
      expect(r.messages).toEqual([]);
      expect(r.state).toEqual(defaultShareState());
      expect(r.state.settings).toEqual(DEFAULT_SETTINGS);
    }
  });

  it('reads a link without a version as version 1 (a hand-written link)', async () => {
    const r = await decodeShareHash('#b=male&t=3');
    expect(r.found).toBe(true);
    expect(r.messages).toEqual([]);
    expect(r.state.settings.build).toBe('male');
    expect(r.state.start).toBe(3);
    expect(r.pieceLost, 'a link with no piece lost none').toBe(false);
  });

  it('ignores unknown keys without a message, and reads the first of a repeated key', async () => {
    const r = await decodeShareHash('#v=1&utm_source=chat&zz=<b>&b=male&b=female&future=1');
    expect(r.messages).toEqual([]);
    expect(r.state.settings.build).toBe('male');
  });

  it('tells the user when the link comes from a newer version, and still uses what it understands', async () => {
    const r = await decodeShareHash('#v=2&b=male&newthing=1');
    expect(r.messages).toHaveLength(1);
    expect(r.messages[0]).toMatch(/newer version/);
    expect(r.state.settings.build).toBe('male');
    const odd = await decodeShareHash('#v=banana&b=male');
    expect(odd.messages).toHaveLength(1);
    expect(odd.state.settings.build).toBe('male');
  });
});

describe('links made before a setting existed', () => {
  it('open without a message, with that setting at its default (the Settle setting came later)', async () => {
    const r = await decodeShareHash('#v=1&b=male&sp=58&fh=0&st=0.7&sw=0.5&t=12.5&lesson=1');
    expect(r.messages).toEqual([]);
    expect(r.state.settings).toEqual({ build: 'male', split: 58, followHands: false, stiffness: 0.7, sway: 0.5, settle: DEFAULT_SETTINGS.settle });
  });
});

describe('hostile and broken links open with safe defaults and one message per bad part (issue 5 item 4)', () => {
  it('replaces each absurd or non-numeric setting with a usable value, one message each', async () => {
    const r = await decodeShareHash('#v=1&b=robot&sp=1e999&fh=yes&st=NaN&sw=-0.5&se=2');
    expect(r.messages).toHaveLength(6);
    expect(r.state.settings).toEqual({ build: DEFAULT_SETTINGS.build, split: DEFAULT_SETTINGS.split, followHands: DEFAULT_SETTINGS.followHands, stiffness: DEFAULT_SETTINGS.stiffness, sway: 0, settle: 1 });
    expect(r.messages.join(' ')).toMatch(/settle/);
    expect(r.messages.join(' ')).toMatch(/puppet build/);
    expect(r.messages.join(' ')).toMatch(/split point/);
    expectValidState(r.state);
  });

  it('refuses a setting written as hex, binary, padded, too long or empty, as it refuses such a start or tempo, one message each', async () => {
    for (const [key, v] of [['sp', '0x54'], ['sp', '0b111100'], ['sp', '%2060%20'], ['st', '0x0'], ['st', '1.' + '0'.repeat(38) + '1'], ['st', ''], ['sw', 'Infinity'], ['se', ' ']] as const) {
      const r = await decodeShareHash(`#v=1&${key}=${v}`);
      expect(r.messages, `${key}=${v}`).toHaveLength(1);
      expect(r.state.settings, `${key}=${v}: the app's own value`).toEqual(DEFAULT_SETTINGS);
    }
    // A plain decimal is read, as the app writes it.
    const ok = await decodeShareHash('#v=1&sp=62&st=0.35&sw=1e-1&se=.75');
    expect(ok.messages).toEqual([]);
    expect(ok.state.settings).toMatchObject({ split: 62, stiffness: 0.35, sway: 0.1, settle: 0.75 });
  });

  it('clamps a split point beyond the keyboard to the nearest allowed note (§4.1.2)', async () => {
    const r = await decodeShareHash('#sp=120');
    expect(r.state.settings.split).toBe(SPLIT_MAX);
    expect(r.messages).toHaveLength(1);
  });

  it('drops a camera that is not six numbers, and moves an out-of-range one inside the limits', async () => {
    for (const cam of ['1,2,3', '1,2,3,4,5,6,7', 'a,b,c,d,e,f', '0x1,0,3,0,1,0', ',,,,,', 'Infinity,0.1,3,0,1,0', '1e400,0.1,3,0,1,0']) {
      const r = await decodeShareHash(`#cam=${cam}`);
      expect(r.state.camera).toBeUndefined();
      expect(r.messages).toHaveLength(1);
    }
    const far = await decodeShareHash('#cam=0,-5,1000,99,-99,0');
    expect(far.messages).toHaveLength(1);
    expectValidState(far.state);
    expect(far.state.camera?.distance).toBe(CAMERA_LIMITS.maxDistance);
    expect(far.state.camera?.elevation).toBe(CAMERA_LIMITS.minElevation);
  });

  it('carries the camera zoom with the camera, rounded, and drops an unusable one with a message', async () => {
    const r = await decodeShareHash(await encoded({ ...LESSON, zoom: 1.234567 }));
    expect(r.messages).toEqual([]);
    expect(r.state.zoom).toBe(1.2346);
    expect((await decodeShareHash(await encoded({ ...LESSON, zoom: 400 }))).state.zoom, 'clamped when written').toBe(20);
    for (const bad of ['0', '-1', '21', 'near', '']) {
      const d = await decodeShareHash(`#cam=0.3,0.1,3,0,1,0&cz=${bad}`);
      expect(d.state.zoom, bad).toBeUndefined();
      expect(d.state.camera, 'the view itself is kept').toBeDefined();
      expect(d.messages, bad).toEqual([expect.stringMatching(/camera zoom/)]);
    }
    // Without a camera there is nothing to zoom: the key is not written, and not read.
    expect(await encoded({ ...LESSON, camera: undefined, zoom: 2 })).not.toContain('cz=');
    expect((await decodeShareHash('#b=male&cz=2')).state.zoom).toBeUndefined();
  });

  it('wraps an azimuth around the circle silently, but replaces an absurd one', async () => {
    const wrapped = await decodeShareHash(`#cam=${0.5 + 4 * Math.PI},0.1,3,0,1,0`);
    expect(wrapped.messages).toEqual([]);
    expect(wrapped.state.camera?.azimuth).toBeCloseTo(0.5, 9);
    const absurd = await decodeShareHash('#cam=1e300,0.1,3,0,1,0');
    expect(absurd.messages).toHaveLength(1);
    expectValidState(absurd.state);
  });

  it('starts at the beginning for a bad start position and clamps an absurd one', async () => {
    expect((await decodeShareHash('#t=soon')).state.start).toBe(0);
    expect((await decodeShareHash('#t=')).messages).toHaveLength(1);
    expect((await decodeShareHash('#t=-3')).state.start).toBe(0);
    expect((await decodeShareHash('#t=1e12')).state.start).toBe(MAX_START_SECONDS);
    for (const t of ['soon', '', '-3', '1e12']) expect((await decodeShareHash(`#t=${t}`)).messages).toHaveLength(1);
  });

  it('reads lesson view, mode and tempo only from the values the format defines', async () => {
    const r = await decodeShareHash('#lesson=true&mode=%3Cscript%3E&tempo=fast');
    expect(r.state.lesson).toBe(false);
    expect(r.state.mode).toBeUndefined();
    expect(r.state.tempo).toBeUndefined();
    expect(r.messages).toHaveLength(3);
    const slow = await decodeShareHash('#tempo=0.01');
    expect(slow.state.tempo).toBe(MIN_RATE);
    expect(slow.messages).toHaveLength(1);
  });

  it('checks an embedded piece: no character changed inside it opens a damaged piece, and older links without the check still open', async () => {
    const hash = await encoded({ ...LESSON, piece: { kind: 'embedded', bytes: DEMO, name: 'Demo' } });
    const params = new URLSearchParams(hash.slice(1));
    expect(params.get('mc'), 'the CRC-32 zip uses, of the MIDI bytes').toBe(zlibCrc32(DEMO).toString(16).padStart(8, '0'));
    expect(hash, 'before the name, so a cut link keeps it').toMatch(/&mc=[0-9a-f]{8}&n=Demo&m=/);
    const m = params.get('m')!;
    const at = hash.indexOf('&m=') + 3;
    const rng = new Rng(11);
    for (let k = 0; k < 40; k++) {
      const i = at + Math.floor(rng.next() * m.length);
      const swap = hash[i] === 'A' ? 'B' : 'A';
      const r = await decodeShareHash(hash.slice(0, i) + swap + hash.slice(i + 1));
      expect(r.state.piece, `character ${i - at} of the piece changed`).toBeUndefined();
      expect(r.pieceLost).toBe(true);
      expect(r.messages.some((x) => /damaged|changed on the way/.test(x))).toBe(true);
    }
    // Cut right after the check: the piece is lost, not a link to the demo.
    const cut = await decodeShareHash(hash.slice(0, hash.indexOf('&n=')));
    expect(cut.pieceLost, 'a link cut after its check lost its piece').toBe(true);
    const old = await decodeShareHash(hash.replace(/&mc=[0-9a-f]{8}/, ''));
    expect(old.messages).toEqual([]);
    expect(sameBytes((old.state.piece as { bytes: Uint8Array }).bytes, DEMO)).toBe(true);
  });

  it('carries the lesson layout (the teacher as a ghost), and reads an unknown one as beside', async () => {
    const hash = await encoded({ ...LESSON, layout: 'ghost' });
    expect(hash).toContain('&mode=wait&layout=ghost&tempo=0.75');
    expect((await decodeShareHash(hash)).state.layout).toBe('ghost');
    const bad = await decodeShareHash('#lesson=1&layout=%3Cb%3E');
    expect(bad.state.layout).toBeUndefined();
    expect(bad.messages).toHaveLength(1);
  });

  it('carries the A–B loop the teacher set, and reads a bad one as none, with a message', async () => {
    const hash = await encoded({ ...LESSON, loop: { a: 6, b: 12.25 } });
    expect(hash).toMatch(/&tempo=0\.75&loop=6,12\.25$/);
    const back = await decodeShareHash(hash);
    expect(back.state.loop).toEqual({ a: 6, b: 12.25 });
    expect(back.messages).toEqual([]);
    for (const bad of ['12,6', '6', '6,6', 'a,b', '-1,4', '1,2,3', `0,${'9'.repeat(40)}`]) {
      const r = await decodeShareHash(`#t=0&loop=${bad}`);
      expect(r.state.loop, bad).toBeUndefined();
      expect(r.messages, bad).toHaveLength(1);
    }
    expect(await encoded({ ...LESSON, loop: { a: 5, b: 5 } }), 'an empty loop is left out').not.toContain('loop=');
  });

  it('refuses a piece address that is not https: javascript:, data:, http:, file:', async () => {
    for (const u of ['javascript:alert(document.cookie)', 'data:text/html,%3Cscript%3Ealert(1)%3C/script%3E', 'http://example.org/a.mid', 'file:///etc/passwd', 'not a url']) {
      const r = await decodeShareHash(`#v=1&u=${encodeURIComponent(u)}`);
      expect(r.state.piece).toBeUndefined();
      expect(r.pieceLost, 'the link meant a piece').toBe(true);
      expect(r.messages).toHaveLength(1);
      expect(r.messages[0]).toMatch(/not loaded/);
    }
  });

  it('calls truncated or bad base64 a damaged piece', async () => {
    const good = await encoded({ ...LESSON, piece: { kind: 'embedded', bytes: DEMO, name: '' } });
    for (const bad of [good.slice(0, good.length - 1), good.slice(0, good.length - 40), good.replace(/&m=(.{10})./, '&m=$1!'), '#m=', '#m=%%%%']) {
      const r = await decodeShareHash(bad);
      expect(r.state.piece).toBeUndefined();
      expect(r.pieceLost, 'the link meant a piece').toBe(true);
      expect(r.messages).toHaveLength(1);
      expect(r.messages[0]).toMatch(/damaged/);
      expectValidState(r.state);
    }
  });

  it('says a piece was lost when a link is cut after its name, before the piece (docs/share.md)', async () => {
    const good = await encoded({ ...LESSON, piece: { kind: 'embedded', bytes: DEMO, name: 'f1.mid' } });
    const at = good.indexOf('&m=');
    expect(at, 'the name comes just before the piece').toBeGreaterThan(good.indexOf('&n='));
    for (const cut of [good.slice(0, at), good.slice(0, at - 2)]) {
      const r = await decodeShareHash(cut);
      expect(r.state.piece).toBeUndefined();
      expect(r.pieceLost, 'the link meant a piece, not the demo').toBe(true);
      expect(r.messages).toEqual([expect.stringMatching(/names a piece .* cut short/)]);
      expect(r.state.lesson, 'what was read before the cut is kept').toBe(LESSON.lesson);
    }
  });

  it('calls corrupt compression a damaged piece', async () => {
    const r = await decodeShareHash(`#m=${encodeBase64url(noise(5, 3000))}`);
    expect(r.state.piece).toBeUndefined();
    expect(r.messages).toEqual([expect.stringMatching(/damaged/)]);
  });

  it('stops a decompression bomb in the link (32 MiB of zeros in 32 KiB) quickly, with a message', async () => {
    const bomb = new Uint8Array(deflateRawSync(new Uint8Array(32 * 1024 * 1024)));
    const t0 = performance.now();
    const r = await decodeShareHash(`#v=1&b=male&m=${encodeBase64url(bomb)}`);
    expect(performance.now() - t0).toBeLessThan(5000);
    expect(r.state.piece).toBeUndefined();
    expect(r.messages).toEqual([expect.stringMatching(/unpacks to more than 1\.0 MiB/)]);
    expect(r.state.settings.build).toBe('male');
  });

  it('refuses an embedded piece longer than the limit before decoding it', async () => {
    const r = await decodeShareHash(`#m=${'A'.repeat(45_000)}`);
    expect(r.messages).toEqual([expect.stringMatching(/larger than the 32 KiB/)]);
  });

  it(`refuses a hash over ${MAX_HASH_LENGTH} characters before any work, and answers at once`, async () => {
    const huge = `#v=1&b=male&m=${'A'.repeat(10_000_000)}`;
    const t0 = performance.now();
    const r = await decodeShareHash(huge);
    expect(performance.now() - t0).toBeLessThan(50);
    expect(r.state).toEqual(defaultShareState());
    expect(r.messages).toEqual([expect.stringMatching(/too long/)]);
    expect(r.found).toBe(true);
  });

  it('prefers the embedded piece when a link holds both a piece and an address', async () => {
    const good = await encoded({ ...LESSON, piece: { kind: 'embedded', bytes: DEMO, name: 'Demo' } });
    const r = await decodeShareHash(`${good}&u=https://example.org/other.mid`);
    expect(r.state.piece?.kind).toBe('embedded');
    expect(r.pieceLost).toBe(false);
    expect(r.messages).toHaveLength(1);
  });

  it('never echoes the link into its messages, so no markup reaches the page', async () => {
    const evil = '%3Cimg%20src%3Dx%20onerror%3Dalert(1)%3E';
    const keys = ['v', 'b', 'sp', 'fh', 'st', 'sw', 'cam', 't', 'lesson', 'mode', 'layout', 'tempo', 'loop', 'u', 'm'];
    const r = await decodeShareHash(`#${keys.map((k) => `${k}=${evil}`).join('&')}&n=${evil}`);
    expect(r.messages.length).toBe(keys.length);
    for (const m of r.messages) expect(m).not.toMatch(/[<>]|onerror/);
    expectValidState(r.state);
  });

  it('cleans a piece name of control characters and caps it, and keeps it as data', async () => {
    const r = await decodeShareHash(`#u=https://example.org/a.mid&n=${encodeURIComponent(`\u202eNocturne\u0000 <b>op. 9</b>${'x'.repeat(500)}`)}`);
    expect(r.messages).toEqual([]);
    expect(r.state.piece?.name?.startsWith('Nocturne <b>op. 9</b>x')).toBe(true);
    expect([...(r.state.piece?.name ?? '')].length).toBe(100);
  });

  it('survives malformed percent escapes', async () => {
    const r = await decodeShareHash('#b=%E0%A4%A&n=%ED%A0%80&t=%&sp=%zz&u=https://example.org/%ZZ.mid');
    expectValidState(r.state);
    expect(r.messages.length).toBeGreaterThan(0);
  });

  it('does not throw for input that is not a string at all', async () => {
    const r = await decodeShareHash(undefined as unknown as string);
    expect(r.state).toEqual(defaultShareState());
  });
});
