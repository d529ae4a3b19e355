import { describe, expect, it } from 'vitest';
import { parseMidi } from '../../../src/midi/smf/parse.ts';
import { useScratch } from '../../../src/midi/smf/scratch.ts';
import { DRUM_CHANNEL, isDrumNote, type MidiFile, noteList } from '../../../src/midi/smf/types.ts';
import { writeMidi } from '../../../src/midi/smf/write.ts';
import {
  ascii,
  chunk,
  endOfTrack,
  ev,
  header,
  meta,
  note,
  smf,
  smpte,
  tempo,
  track,
  trackName,
} from '../../fixtures/midi/bytes.ts';
import { generatePiece, seededRandom } from '../../fixtures/midi/generate.ts';
import { referenceNotes } from './reference.ts';

const EPS = 1e-9;

function parsed(bytes: Uint8Array): MidiFile {
  const r = parseMidi(bytes);
  if (!r.ok) throw new Error(`expected a parse, got: ${r.error.message}`);
  return r.file;
}

/** Seconds of `ticks` at a constant tempo: SMF 1.0's µs per quarter ÷ ticks per quarter. */
const at = (ticks: number, ppq: number, usPerQuarter = 500_000): number => (ticks * usPerQuarter) / (1e6 * ppq);

describe('SMF formats and time division (issue 4 item 1)', () => {
  it('reads a format 0 file at the default 120 bpm when it sets no tempo', () => {
    const f = parsed(smf(header(0, 1, 96), track([note(0, 0, 60, 100, 96), note(48, 0, 64, 90, 24)])));
    expect(f.format).toBe(0);
    expect(f.division).toEqual({ kind: 'ppq', ppq: 96 });
    const n = noteList(f.notes);
    expect(n.map((x) => x.pitch)).toEqual([60, 64]);
    expect(n[0].start).toBeCloseTo(0, 12);
    expect(n[0].end).toBeCloseTo(at(96, 96), 12);
    expect(n[1].start).toBeCloseTo(at(144, 96), 12);
    expect(n[1].end).toBeCloseTo(at(168, 96), 12);
    expect(f.tempos).toEqual([{ time: 0, bpm: 120, tick: 0 }]);
    expect(f.warnings).toEqual([]);
  });

  it('applies a format 1 conductor track tempo map to every track', () => {
    // 100 bpm (600 000 µs) from tick 0, 60 bpm (1 000 000 µs) from tick 480.
    const conductor = track([trackName(0, 'Song'), tempo(0, 600_000), tempo(480, 1_000_000)]);
    const right = track([trackName(0, 'RH'), note(240, 0, 72, 80, 480)]);
    const left = track([note(960, 1, 48, 70, 240)]);
    const f = parsed(smf(header(1, 3, 480), conductor, right, left));
    expect(f.tracks.map((t) => t.name)).toEqual(['Song', 'RH', '']);
    const n = noteList(f.notes);
    const t480 = at(480, 480, 600_000);
    expect(n[0]).toMatchObject({ track: 1, channel: 0, pitch: 72 });
    expect(n[0].start).toBeCloseTo(at(240, 480, 600_000), 12);
    expect(n[0].end).toBeCloseTo(t480 + at(240, 480, 1_000_000), 12);
    expect(n[1]).toMatchObject({ track: 2, channel: 1, pitch: 48 });
    expect(n[1].start).toBeCloseTo(t480 + at(480, 480, 1_000_000), 12);
    expect(f.tempos.map((t) => [t.time, t.bpm])).toEqual([[0, 100], [t480, 60]]);
  });

  it('lays format 2 tracks end to end, each with its own tempo from 120 bpm (docs/smf.md)', () => {
    const first = track([tempo(0, 1_000_000), note(0, 0, 60, 100, 480)]);
    const second = track([note(240, 0, 62, 100, 240)]);
    const f = parsed(smf(header(2, 2, 480), first, second));
    const n = noteList(f.notes);
    expect(f.tracks[0].start).toBe(0);
    expect(f.tracks[0].end).toBeCloseTo(1, 12);
    expect(f.tracks[1].start).toBeCloseTo(1, 12);
    expect(n[1].track).toBe(1);
    // Second track: 120 bpm again, 240 ticks = 0.25 s after its start.
    expect(n[1].start).toBeCloseTo(1.25, 12);
    expect(n[1].end).toBeCloseTo(1.5, 12);
    expect(f.duration).toBeCloseTo(1.5, 12);
  });

  it('times SMPTE files in frames, ignoring tempo events for timing', () => {
    // 25 fps × 40 ticks per frame = 1000 ticks per second.
    const f = parsed(smf(header(0, 1, smpte(25, 40)), track([tempo(0, 250_000), note(500, 0, 60, 100, 250)])));
    expect(f.division).toEqual({ kind: 'smpte', fps: 25, ticksPerFrame: 40 });
    const n = noteList(f.notes);
    expect(n[0].start).toBeCloseTo(0.5, 12);
    expect(n[0].end).toBeCloseTo(0.75, 12);
    expect(f.tempos.map((t) => t.bpm)).toEqual([240]);
  });

  it('reads SMPTE code 29 as 30 drop-frame, 30000/1001 (29.97) frames per second', () => {
    const f = parsed(smf(header(0, 1, smpte(29, 100)), track([note(2997, 0, 60, 100, 2997)])));
    const ticksPerSecond = (30000 / 1001) * 100;
    expect(f.division).toMatchObject({ kind: 'smpte', ticksPerFrame: 100 });
    expect((f.division as { fps: number }).fps).toBeCloseTo(29.97, 2);
    expect(noteList(f.notes)[0].start).toBeCloseTo(2997 / ticksPerSecond, 12);
    expect(noteList(f.notes)[0].end).toBeCloseTo(5994 / ticksPerSecond, 12);
  });
});

describe('tempo maps (issue 4 item 1)', () => {
  it('follows a thousand tempo changes exactly as the step-by-step sum does', () => {
    const rnd = seededRandom(11);
    const changes: number[][] = [];
    const notes: number[][] = [];
    for (let k = 0; k < 1000; k++) changes.push(tempo(1 + Math.floor(rnd() * 200), 100_000 + Math.floor(rnd() * 2_000_000)));
    for (let k = 0; k < 500; k++) notes.push(note(Math.floor(rnd() * 300), 0, 40 + Math.floor(rnd() * 40), 64, 1 + Math.floor(rnd() * 400)));
    const bytes = smf(header(1, 2, 384), track(changes), track(notes));
    const ours = noteList(parsed(bytes).notes);
    const ref = referenceNotes(bytes);
    expect(ours.length).toBe(ref.length);
    for (let i = 0; i < ref.length; i++) {
      expect(ours[i].pitch).toBe(ref[i].pitch);
      expect(Math.abs(ours[i].start - ref[i].start)).toBeLessThan(1e-6);
      expect(Math.abs(ours[i].end - ref[i].end)).toBeLessThan(1e-6);
    }
  });

  it('keeps extreme tempos (1 µs and 2^24−1 µs per quarter) and ignores a tempo of 0', () => {
    const f = parsed(smf(header(0, 1, 1), track([tempo(0, 0xffffff), note(1, 0, 60, 100, 1), tempo(0, 1), note(1, 0, 61, 100, 1), tempo(0, 0)])));
    const n = noteList(f.notes);
    const slow = 0xffffff / 1e6;
    expect(n[0].start).toBeCloseTo(slow, 9);
    expect(n[0].end).toBeCloseTo(2 * slow, 9);
    expect(n[1].start).toBeCloseTo(2 * slow + 1e-6, 9);
    expect(n[1].end).toBeCloseTo(2 * slow + 2e-6, 9);
    expect(f.tempos.map((t) => t.bpm)).toEqual([60e6 / 0xffffff, 60e6]);
    expect(f.warnings.join(' ')).toMatch(/ignored 1 tempo event/);
  });

  it('applies a tempo change that a later track makes under an earlier track', () => {
    // Track 1 has the notes; track 2 (not the first) changes the tempo at tick 480.
    const bytes = smf(header(1, 2, 480), track([note(0, 0, 60, 100, 960), note(0, 0, 62, 100, 480)]), track([tempo(480, 1_000_000)]));
    const n = noteList(parsed(bytes).notes);
    expect(n[0].end).toBeCloseTo(0.5 + 1, 12);
    expect(n[1].start).toBeCloseTo(1.5, 12);
    expect(n[1].end).toBeCloseTo(2.5, 12);
  });
});

describe('channel messages (issue 4 item 1)', () => {
  it('continues running status, and ends it at meta and sysex events with a warning', () => {
    const body = [
      ...ev(0, 0x90, 60, 100), ...ev(10, 62, 100), // running status: note-on 62
      ...ev(10, 60, 0), ...ev(0, 62, 0), // note-ons with velocity 0
      ...meta(0, 0x01, ascii('text')),
      ...ev(10, 64, 90), // running status after a meta event: not allowed, still read
      ...ev(10, 0x80, 64, 30),
    ];
    const f = parsed(smf(header(0, 1, 10), track([body])));
    const n = noteList(f.notes);
    expect(n.map((x) => [x.pitch, x.start, x.end])).toEqual([[60, 0, at(20, 10)], [62, at(10, 10), at(20, 10)], [64, at(30, 10), at(40, 10)]]);
    expect(f.warnings.length).toBe(1);
    expect(f.warnings[0]).toMatch(/running status after a meta or sysex event \(byte \d+\)/);
  });

  it('treats note-on with velocity 0 as a note-off without release velocity, and keeps 0x80 release velocities', () => {
    const f = parsed(smf(header(0, 1, 96), track([[...ev(0, 0x90, 60, 100), ...ev(96, 0x90, 60, 0), ...ev(0, 0x91, 61, 1), ...ev(96, 0x81, 61, 17)]])));
    const n = noteList(f.notes);
    expect(n.map((x) => [x.pitch, x.velocity, x.releaseVelocity])).toEqual([[60, 100, 64], [61, 1, 17]]);
  });

  it('pairs overlapping notes of one pitch first-in-first-out (docs/smf.md "Pairing")', () => {
    // on A (t0), on B (t10), off (t20), off (t30): A = 0–20, B = 10–30.
    const f = parsed(smf(header(0, 1, 10), track([[...ev(0, 0x90, 60, 50), ...ev(10, 0x90, 60, 90), ...ev(10, 0x80, 60, 1), ...ev(10, 0x80, 60, 2)]])));
    const n = noteList(f.notes);
    expect(n.map((x) => [x.velocity, x.start, x.end, x.releaseVelocity])).toEqual([[50, 0, at(20, 10), 1], [90, at(10, 10), at(30, 10), 2]]);
  });

  it('keeps first-in-first-out order in queues of three, after a queue empties, at All Notes Off and at the track end', () => {
    // One key (C4), struck again and again while it sounds: the parser's queue for it grows to
    // three, empties, grows again (its old tail must not be reused), is cut by All Notes Off
    // (CC 123) and is left open at the End of Track. Velocities name the notes.
    const on = (dt: number, v: number) => ev(dt, 0x90, 60, v);
    const off = (dt: number, r: number) => ev(dt, 0x80, 60, r);
    const bytes = smf(header(0, 1, 10), track([[
      ...on(0, 1), ...on(1, 2), ...off(1, 31), ...off(1, 32), // A 0–2, B 1–3: the queue empties
      ...on(1, 3), ...on(1, 4), ...on(1, 5), ...off(1, 33), ...off(1, 34), ...off(1, 35), // C 4–7, D 5–8, E 6–9
      ...on(1, 6), ...on(1, 7), ...on(1, 8), ...ev(1, 0xb0, 123, 0), // F, G, H end at 13
      ...on(1, 9), ...on(1, 10), ...on(1, 11), // I, J, K: closed at the track's end (20)
    ], endOfTrack(4)], false));
    const expected = [
      [1, 0, 2, 31], [2, 1, 3, 32], [3, 4, 7, 33], [4, 5, 8, 34], [5, 6, 9, 35],
      [6, 10, 13, 64], [7, 11, 13, 64], [8, 12, 13, 64], [9, 14, 20, 64], [10, 15, 20, 64], [11, 16, 20, 64],
    ];
    // Times back in ticks (float rounding aside): what pairing decides is which on meets which off.
    const tick = (sec: number) => Math.round(sec / at(1, 10));
    for (const scratch of [true, false]) {
      useScratch(scratch);
      try {
        const f = parsed(bytes);
        expect(noteList(f.notes).map((x) => [x.velocity, tick(x.start), tick(x.end), x.releaseVelocity]), scratch ? 'fast path' : 'general path').toEqual(expected);
        expect(f.warnings.join('\n')).toMatch(/3 note\(s\) never turned off/);
      } finally {
        useScratch(true);
      }
    }
  });

  it('closes notes never turned off at the end of their track, with a warning naming them', () => {
    const f = parsed(smf(header(0, 1, 10), track([[...ev(0, 0x90, 60, 50), ...ev(5, 0x92, 67, 50), ...ev(10, 0x80, 61, 0)], endOfTrack(25)], false)));
    const n = noteList(f.notes);
    expect(n.map((x) => [x.pitch, x.end])).toEqual([[60, at(40, 10)], [67, at(40, 10)]]);
    expect(f.warnings.join('\n')).toMatch(/2 note\(s\) never turned off \(the first: pitch 60 on channel 1\); closed at the track's end \(2\.00 s\)/);
    expect(f.warnings.join('\n')).toMatch(/ignored 1 note-off/);
  });

  it('ends every sounding note of a channel at All Notes Off', () => {
    const f = parsed(smf(header(0, 1, 10), track([[...ev(0, 0x90, 60, 50), ...ev(0, 0x91, 61, 50), ...ev(10, 0xb0, 123, 0), ...ev(10, 0x81, 61, 0)]])));
    const n = noteList(f.notes);
    expect(n.map((x) => [x.pitch, x.end])).toEqual([[60, at(10, 10)], [61, at(20, 10)]]);
  });

  it('lists sustain pedal changes only when the pedal goes down or up, and program changes', () => {
    const f = parsed(smf(header(0, 1, 10), track([[
      ...ev(0, 0xc0, 5), ...ev(0, 0xb0, 64, 127), ...ev(5, 0xb0, 64, 100), ...ev(5, 0xb0, 64, 63), ...ev(5, 0xb0, 64, 0), ...ev(0, 0xb0, 7, 100),
    ]])));
    expect(f.pedals.map((p) => [p.time, p.down])).toEqual([[0, true], [at(10, 10), false]]);
    expect(f.programs).toEqual([{ time: 0, track: 0, channel: 0, program: 5 }]);
  });

  it('marks a track that plays only on channel 10 as drums, so the player can skip it', () => {
    const f = parsed(smf(header(1, 2, 10), track([note(0, DRUM_CHANNEL, 36, 100, 5)]), track([note(0, 0, 60, 100, 5)])));
    expect(f.tracks.map((t) => [t.isDrums, t.channels])).toEqual([[true, [9]], [false, [0]]]);
    const drums = [0, 1].filter((i) => isDrumNote(f.notes, i)).map((i) => f.notes.pitch[i]);
    expect(drums).toEqual([36]);
  });
});

describe('meta, sysex and chunks (issue 4 item 1)', () => {
  it('skips sysex events, F7 escapes included, and reads the notes after them', () => {
    const body = [
      ...ev(0, 0xf0, 3, 0x43, 0x12, 0xf7),
      ...ev(0, 0xf7, 2, 0xf3, 0x01), // escape: arbitrary bytes
      ...ev(0, 0xf0, 2, 0x7e, 0x01), ...ev(1, 0xf7, 1, 0xf7), // a sysex split in two packets
      ...note(1, 0, 60, 100, 10),
    ];
    const f = parsed(smf(header(0, 1, 10), track([body])));
    expect(noteList(f.notes).map((x) => [x.pitch, x.start])).toEqual([[60, at(2, 10)]]);
    expect(f.warnings).toEqual([]);
  });

  it('reads time and key signatures and skips every other meta event, unknown types included', () => {
    const metas: number[][] = [meta(0, 0x00, [0, 1])];
    for (let type = 0x01; type <= 0x0f; type++) metas.push(meta(0, type, ascii(`t${type}`)));
    metas.push(meta(0, 0x20, [0]), meta(0, 0x21, [1]), meta(0, 0x54, [0, 0, 0, 0, 0]), meta(0, 0x58, [6, 3, 24, 8]));
    metas.push(meta(0, 0x59, [0xfd, 1]), meta(0, 0x7f, [0, 0, 0x41, 1, 2]), meta(0, 0x60, [1, 2, 3]), meta(0, 0x33, []));
    const f = parsed(smf(header(0, 1, 10), track([...metas, note(0, 0, 60, 100, 10)])));
    expect(f.tracks[0].name).toBe('t3');
    expect(f.timeSignatures).toEqual([{ time: 0, tick: 0, numerator: 6, denominator: 8 }]);
    expect(f.keySignatures).toEqual([{ time: 0, key: -3, minor: true }]);
    expect(f.notes.count).toBe(1);
    expect(f.warnings).toEqual([]);
  });

  it('skips unknown chunks before and between tracks', () => {
    const f = parsed(smf(header(1, 2, 10), chunk('XFIH', [1, 2, 3, 4, 5]), track([note(0, 0, 60, 100, 10)]), chunk('Junk', []), track([note(0, 1, 40, 100, 10)])));
    expect(f.tracks.length).toBe(2);
    expect(noteList(f.notes).map((x) => x.track)).toEqual([1, 0]);
    expect(f.warnings).toEqual([]);
  });

  it('decodes UTF-8 track names, and Latin-1 when the bytes are not UTF-8', () => {
    const utf8 = [...new TextEncoder().encode('ピアノ')];
    const f = parsed(smf(header(1, 2, 10), track([meta(0, 0x03, utf8)]), track([meta(0, 0x03, [0x43, 0x61, 0x66, 0xe9])])));
    expect(f.tracks.map((t) => t.name)).toEqual(['ピアノ', 'Café']);
  });

  it('reads the MIDI data inside an RMID (RIFF) file', () => {
    const inner = [...header(0, 1, 10), ...track([note(0, 0, 60, 100, 10)])];
    const data = [...ascii('data'), inner.length & 0xff, (inner.length >> 8) & 0xff, 0, 0, ...inner];
    const riff = [...ascii('RIFF'), (data.length + 4) & 0xff, ((data.length + 4) >> 8) & 0xff, 0, 0, ...ascii('RMID'), ...data];
    const f = parsed(new Uint8Array(riff));
    expect(f.notes.count).toBe(1);
  });
});

describe('note order (the player schedules by time)', () => {
  it('sorts by start, then pitch, then track, then channel, whatever order the file uses', () => {
    // Same tick everywhere, pitches written downwards, in three tracks and two channels.
    const t1 = track([[...ev(0, 0x90, 67, 1), ...ev(0, 0x90, 60, 1), ...ev(0, 0x91, 60, 1), ...ev(10, 0x80, 67, 0), ...ev(0, 0x80, 60, 0), ...ev(0, 0x81, 60, 0)]]);
    const t2 = track([[...ev(0, 0x92, 64, 1), ...ev(0, 0x92, 60, 1), ...ev(10, 0x82, 64, 0), ...ev(0, 0x82, 60, 0)]]);
    const t3 = track([[...ev(0, 0x93, 60, 1), ...ev(0, 0x93, 48, 1), ...ev(10, 0x83, 60, 0), ...ev(0, 0x83, 48, 0)]]);
    const f = parsed(smf(header(1, 3, 10), t1, t2, t3));
    const n = noteList(f.notes);
    expect(n.map((x) => [x.pitch, x.track, x.channel])).toEqual([[48, 2, 3], [60, 0, 0], [60, 0, 1], [60, 1, 2], [60, 2, 3], [64, 1, 2], [67, 0, 0]]);
  });

  it('sorts a chord of hundreds of notes on one tick without slowing down', () => {
    const events: number[][] = [];
    for (let k = 0; k < 2000; k++) events.push(ev(0, 0x90 | (k % 16), 127 - (k % 128), 64));
    events.push(ev(10, 0xb0, 123, 0));
    for (let c = 1; c < 16; c++) events.push(ev(0, 0xb0 | c, 123, 0));
    const f = parsed(smf(header(0, 1, 10), track(events)));
    const n = noteList(f.notes);
    expect(n.length).toBe(2000);
    for (let i = 1; i < n.length; i++) {
      const a = n[i - 1];
      const b = n[i];
      expect(a.pitch < b.pitch || (a.pitch === b.pitch && a.channel <= b.channel)).toBe(true);
    }
  });

  it('agrees with a reference built on midi-file for seeded pieces with 1, 2 and 5 note tracks', () => {
    for (const [seed, tracks] of [[1, 1], [2, 2], [3, 5]] as const) {
      const song = generatePiece(1500, seed);
      const notes = song.notes.map((x, i) => ({ ...x, track: tracks === 2 ? x.track : 1 + (i % tracks) }));
      const bytes = writeMidi({ ...song, notes });
      const ours = noteList(parsed(bytes).notes);
      const ref = referenceNotes(bytes);
      expect(ours.length).toBe(ref.length);
      for (let i = 0; i < ref.length; i++) {
        const a = ours[i];
        const b = ref[i];
        expect([a.track, a.channel, a.pitch, a.velocity, a.releaseVelocity]).toEqual([b.track, b.channel, b.pitch, b.velocity, b.releaseVelocity]);
        expect(Math.abs(a.start - b.start)).toBeLessThan(EPS);
        expect(Math.abs(a.end - b.end)).toBeLessThan(EPS);
      }
    }
  });
});
