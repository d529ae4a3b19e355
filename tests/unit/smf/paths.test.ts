import { afterEach, describe, expect, it } from 'vitest';
import { parseMidi } from '../../../src/midi/smf/parse.ts';
import { FAST_BYTES, FAST_NOTES, useScratch } from '../../../src/midi/smf/scratch.ts';
import type { ParseResult } from '../../../src/midi/smf/types.ts';
import { writeMidi } from '../../../src/midi/smf/write.ts';
import { ascii, ev, header, meta, note, smf, smpte, tempo, track, trackName, u32 } from '../../fixtures/midi/bytes.ts';
import { generatePiece, seededRandom } from '../../fixtures/midi/generate.ts';

/**
 * docs/smf.md "Speed": files that fit the parser's scratch memory are read by loops on
 * module constants, larger ones by the same loops on arrays of their own. Which one ran
 * must never show in the result.
 */

/** Everything a parse returns, as plain data (typed arrays compared element by element). */
function plain(r: ParseResult): unknown {
  if (!r.ok) return r;
  const { notes, ...rest } = r.file;
  return { ...rest, notes: { count: notes.count, start: [...notes.start], end: [...notes.end], pitch: [...notes.pitch], velocity: [...notes.velocity], releaseVelocity: [...notes.releaseVelocity], channel: [...notes.channel], track: [...notes.track] } };
}

function onGeneralPath(bytes: Uint8Array): ParseResult {
  useScratch(false);
  try {
    return parseMidi(bytes);
  } finally {
    useScratch(true);
  }
}

/** Valid files of every kind the reader distinguishes, then seeded damage to each. */
function inputs(): Uint8Array[] {
  const files = [
    writeMidi(generatePiece(600, 3)),
    writeMidi(generatePiece(300, 4, { overlaps: false, beatsPerTempo: 4 })),
    // Format 0: running status across note-on/off, pedal, program, pressure, bend, sysex, a
    // data byte after a meta event, All Notes Off, a 3-byte delta, a chord out of order.
    smf(header(0, 1, 96), track([
      trackName(0, 'all in one'), tempo(0, 400_000), ev(0, 0xc0, 5), ev(0, 0xb0, 64, 127), ev(0, 0x90, 67, 80), ev(0, 64, 80), ev(0, 60, 80),
      ev(24, 67, 0), ev(0, 0x80, 64, 10), ev(0, 60, 20), ev(0, 0xd0, 30), ev(0, 0xe0, 0, 64), ev(0, 0xa0, 60, 1), ev(0, 0xf0, 2, 1, 0xf7),
      meta(0, 0x01, ascii('text')), ev(0, 0x90, 62, 90), ev(20000, 62, 0), ev(0, 0xb0, 64, 0), ev(0, 0x90, 70, 1), ev(0, 0xb0, 123, 0),
      tempo(48, 1_000_000), note(0, 9, 36, 100, 96), ev(0, 0x90, 40, 1), ev(5, 0x80, 41, 0),
    ])),
    smf(header(2, 2, 120), track([tempo(0, 300_000), note(0, 0, 60, 100, 120)]), track([note(60, 1, 40, 100, 60), ev(0, 0x90, 41, 9)])),
    smf(header(1, 2, smpte(25, 40)), track([tempo(0, 500_000)]), track([note(0, 0, 60, 100, 2400), note(0, 0, 55, 100, 240)])),
    // Three tracks of notes (merged pairwise), chords across them, and a tempo change in a
    // later track under an earlier one (the second pass with the whole tempo map).
    smf(header(1, 3, 96),
      track([ev(0, 0x90, 72, 90), ev(0, 67, 90), ev(96, 0x80, 72, 0), ev(0, 67, 0), note(0, 0, 74, 80, 48)]),
      track([ev(0, 0x91, 48, 70), ev(0, 55, 70), ev(96, 0x81, 48, 5), ev(0, 55, 5), tempo(24, 250_000), note(0, 1, 50, 60, 24)]),
      track([note(0, 2, 60, 100, 192), note(0, 2, 36, 100, 96)])),
  ];
  const out = [...files];
  const rnd = seededRandom(77);
  for (const f of files) {
    for (let k = 0; k < 300; k++) {
      const b = Uint8Array.from(f);
      for (let m = 0; m < 1 + Math.floor(rnd() * 3); m++) b[Math.floor(rnd() * b.length)] = Math.floor(rnd() * 256);
      out.push(b);
    }
  }
  return out;
}

afterEach(() => useScratch(true));

describe('the scratch path and the general path (docs/smf.md "Speed")', () => {
  it('read every file, valid or damaged, to the same result', () => {
    let differ = 0;
    let first = -1;
    const all = inputs();
    for (let i = 0; i < all.length; i++) {
      const fast = JSON.stringify(plain(parseMidi(all[i])));
      const general = JSON.stringify(plain(onGeneralPath(all[i])));
      if (fast !== general) { differ++; if (first < 0) first = i; }
    }
    expect({ differ, first }).toEqual({ differ: 0, first: -1 });
    expect(all.length).toBe(6 * 301);
  });

  it('reads a file with more notes than the scratch holds whole, and the next file as before', () => {
    // One track of FAST_NOTES + 5000 notes, 6 bytes each with running status: small enough
    // (under FAST_BYTES) to start on the scratch, so the store moves mid-track.
    const count = FAST_NOTES + 5000;
    const body = new Uint8Array(4 + 6 * count + 4);
    body.set([0x00, 0x90, 60, 100], 0);
    let p = 4;
    for (let i = 0; i < count; i++) {
      // off (velocity 0) after 1 tick, then the next on after 1 tick; pitches cycle.
      body.set([1, 60 + (i % 24), 0, 1, 60 + ((i + 1) % 24), 100], p);
      p += 6;
    }
    body.set([0x00, 0xff, 0x2f, 0x00], p);
    const bytes = smf(header(0, 1, 480), [...ascii('MTrk'), ...u32(body.length)], Array.from(body));
    expect(bytes.length).toBeLessThan(FAST_BYTES);
    const r = parseMidi(bytes);
    if (!r.ok) throw new Error(r.error.message);
    const t = r.file.notes;
    expect(t.count).toBe(count + 1);
    // 120 bpm, 480 ppq: a tick is 1/960 s; note i starts at tick 2i and lasts one tick.
    for (const i of [0, 1, FAST_NOTES - 1, FAST_NOTES, FAST_NOTES + 1, count - 1]) {
      expect(t.start[i]).toBeCloseTo((2 * i) / 960, 9);
      expect(t.end[i] - t.start[i]).toBeCloseTo(1 / 960, 9);
      expect(t.pitch[i]).toBe(60 + (i % 24));
    }
    // The last note has no note-off: it ends with the track (on its own tick), with a warning.
    expect(t.end[count]).toBe(t.start[count]);
    expect(r.file.warnings.join(' ')).toMatch(/1 note\(s\) never turned off/);
    const small = writeMidi(generatePiece(200, 8));
    expect(JSON.stringify(plain(parseMidi(small)))).toBe(JSON.stringify(plain(onGeneralPath(small))));
  });

  it('reads a file larger than the scratch on the general path', () => {
    // A 2.1 MiB sysex message between two notes.
    const sysex = new Array<number>(FAST_BYTES + 4096).fill(0x11);
    const len = sysex.length;
    const vlq = [0x80 | ((len >> 21) & 0x7f), 0x80 | ((len >> 14) & 0x7f), 0x80 | ((len >> 7) & 0x7f), len & 0x7f];
    const bytes = smf(header(0, 1, 96), track([note(0, 0, 60, 100, 96), [0x00, 0xf0, ...vlq], sysex, note(0, 0, 62, 100, 48)]));
    expect(bytes.length).toBeGreaterThan(FAST_BYTES);
    const r = parseMidi(bytes);
    if (!r.ok) throw new Error(r.error.message);
    expect([...r.file.notes.pitch]).toEqual([60, 62]);
    expect(r.file.notes.start[1]).toBeCloseTo(0.5, 12);
    expect(r.file.warnings).toEqual([]);
  });
});
