import { describe, expect, it } from 'vitest';
import { parseMidi, writeMidi, type NoteToWrite, type SongToWrite } from '../../../src/midi/smf/index.ts';
import { assignHands, fromHere, handFromName, JUST_BEGUN_S, makePieceNotes, nothingToDance, pieceFromMidi, startingPoint, type Piece } from '../../../src/player/piece.ts';
import { listNotes } from './helpers.ts';

function load(song: SongToWrite): Piece {
  const r = parseMidi(writeMidi(song));
  if (!r.ok) throw new Error(r.error.message);
  return pieceFromMidi(r.file, { name: 'x' });
}

/** A scale of `count` notes from `low` on track/channel, a quarter second each. */
function run(track: number, channel: number, low: number, count: number, t0 = 0): NoteToWrite[] {
  const out: NoteToWrite[] = [];
  for (let i = 0; i < count; i++) out.push({ track, channel, pitch: low + i, velocity: 70, start: t0 + i * 0.25, end: t0 + i * 0.25 + 0.2 });
  return out;
}

function handsByPitch(piece: Piece): Map<number, string> {
  const m = new Map<number, string>();
  for (const n of listNotes(piece)) m.set(n.pitch, n.hand ?? '-');
  return m;
}

describe('pieceFromMidi: the hands (§4.1)', () => {
  it('gives the higher of two tracks to the right hand and the lower to the left', () => {
    const piece = load({ tracks: [{ name: '' }, { name: 'Piano' }, { name: 'Piano' }], notes: [...run(1, 0, 40, 8), ...run(2, 0, 70, 8)] });
    expect(piece.handsFrom).toBe('tracks');
    const notes = listNotes(piece);
    expect(notes.filter((n) => n.pitch < 60).every((n) => n.hand === 'L')).toBe(true);
    expect(notes.filter((n) => n.pitch >= 60).every((n) => n.hand === 'R')).toBe(true);
  });

  it('believes track names that say which hand, even against the pitches', () => {
    // A left hand crossing over above the right for the whole piece is named so.
    const piece = load({ tracks: [{}, { name: 'Left Hand' }, { name: 'Right hand' }], notes: [...run(1, 0, 72, 4), ...run(2, 0, 60, 4)] });
    const hands = handsByPitch(piece);
    expect(hands.get(72)).toBe('L');
    expect(hands.get(60)).toBe('R');
  });

  it('splits one track by its channels when it has two', () => {
    const piece = load({ notes: [...run(0, 0, 76, 6), ...run(0, 1, 36, 6)] });
    expect(piece.handsFrom).toBe('channels');
    const hands = handsByPitch(piece);
    expect(hands.get(76)).toBe('R');
    expect(hands.get(36)).toBe('L');
  });

  it('leaves the hands to the live split when the file has one part only', () => {
    const piece = load({ notes: [...run(0, 0, 36, 30)] });
    expect(piece.handsFrom).toBe('none');
    expect(listNotes(piece).every((n) => n.hand === undefined)).toBe(true);
  });

  it('leaves out the drums, and does not count a drum track as a hand', () => {
    const piece = load({ tracks: [{}, { name: 'Melody' }, { name: 'Drums' }], notes: [...run(1, 0, 60, 5), ...run(2, 9, 35, 10)] });
    expect(piece.skippedDrumNotes).toBe(10);
    expect(piece.notes.count).toBe(5);
    expect(piece.handsFrom).toBe('none');
    expect(listNotes(piece).every((n) => n.channel !== 9)).toBe(true);
  });

  it('puts a middle part with the hand whose mean pitch it is nearer', () => {
    expect(assignHands([{ name: '', meanPitch: 40 }, { name: '', meanPitch: 62 }, { name: '', meanPitch: 80 }, { name: '', meanPitch: 55 }])).toEqual(['L', 'R', 'R', 'L']);
  });

  it('gives up on hands when all parts sit at the same pitch', () => {
    expect(assignHands([{ name: '', meanPitch: 60 }, { name: '', meanPitch: 60 }])).toBe(null);
  });

  it('ignores names that put every part in one hand', () => {
    expect(assignHands([{ name: 'RH', meanPitch: 50 }, { name: 'Right', meanPitch: 70 }])).toEqual(['L', 'R']);
  });

  it('reads the usual ways of naming a hand, and not words that merely contain the letters', () => {
    expect(['Right hand', 'Piano RH', 'R.H.', 'Treble', '右手'].map(handFromName)).toEqual(['R', 'R', 'R', 'R', 'R']);
    expect(['Left Hand', 'LH', 'Bass', '左手'].map(handFromName)).toEqual(['L', 'L', 'L', 'L']);
    expect(['Rhodes', 'Bright Piano', 'Melody', ''].map(handFromName)).toEqual([undefined, undefined, undefined, undefined]);
  });
});

describe('pieceFromMidi: notes, pedal and time', () => {
  it('keeps every note\'s time, pitch and velocity, sorted by start', () => {
    const notes: NoteToWrite[] = [
      { track: 1, channel: 0, pitch: 64, velocity: 90, start: 0.5, end: 1 },
      { track: 1, channel: 0, pitch: 60, velocity: 30, start: 0, end: 2 },
    ];
    const piece = load({ tempos: [{ time: 0, bpm: 120 }], notes, duration: 3 });
    const list = listNotes(piece);
    expect(list.map((n) => [n.pitch, n.velocity])).toEqual([[60, 30], [64, 90]]);
    expect(list[0].start).toBeCloseTo(0, 6);
    expect(list[0].end).toBeCloseTo(2, 3);
    expect(list[1].start).toBeCloseTo(0.5, 3);
    expect(piece.duration).toBeCloseTo(3, 3);
    expect(piece.tempos[0]).toEqual({ time: 0, bpm: 120 });
  });

  it('passes a real release velocity on, and none for the values writers put in by default (§4.4.2)', () => {
    const piece = load({
      notes: [
        { track: 0, channel: 0, pitch: 60, velocity: 80, releaseVelocity: 100, start: 0, end: 0.5 },
        { track: 0, channel: 0, pitch: 62, velocity: 80, releaseVelocity: 64, start: 0.5, end: 1 },
        { track: 0, channel: 0, pitch: 64, velocity: 80, releaseVelocity: 0, start: 1, end: 1.5 },
      ],
    });
    expect(listNotes(piece).map((n) => n.releaseVelocity)).toEqual([100, undefined, undefined]);
  });

  it('keeps the sustain pedal with its channel', () => {
    const piece = load({ notes: run(0, 0, 60, 4), pedals: [{ time: 0.1, track: 0, channel: 0, down: true }, { time: 0.9, track: 0, channel: 0, down: false }] });
    expect(piece.pedals.map((p) => [+p.time.toFixed(3), p.down])).toEqual([[0.1, true], [0.9, false]]);
  });
});

describe('startingPoint: where a lesson or a shared link starts', () => {
  // Four notes; the last begins at 0.75 s and rings to 1.2 s.
  const notes = makePieceNotes(
    [0, 0.25, 0.5, 0.75].map((start, i) => ({ start, end: start + (i === 3 ? 0.45 : 0.2), pitch: 60 + i, velocity: 80, releaseVelocity: undefined, channel: 0, hand: undefined })),
  );

  it('starts where the player stands while a note is still to come', () => {
    expect(startingPoint(notes, 0.3)).toBe(0.3);
    expect(startingPoint(notes, 0.75), 'on the last onset itself').toBe(0.75);
  });

  it('starts at the top once the piece has been played to its end, or stands on its last chord', () => {
    expect(startingPoint(notes, 1.2), 'at the end').toBe(0);
    expect(startingPoint(notes, 0.9), 'inside the last, ringing note: nothing left to play').toBe(0);
    expect(startingPoint(notes, 99)).toBe(0);
  });

  it('starts at the top for a position that is no position, and for a piece with no notes', () => {
    expect(startingPoint(notes, -1)).toBe(0);
    expect(startingPoint(notes, Number.NaN)).toBe(0);
    expect(startingPoint(makePieceNotes([]), 0.5)).toBe(0);
  });
});

describe('nothingToDance: why a file gives the puppet nothing to dance', () => {
  const parsed = (bytes: Uint8Array) => {
    const r = parseMidi(bytes);
    if (!r.ok) throw new Error(r.error.message);
    return { piece: pieceFromMidi(r.file, { name: 'x' }), warnings: r.file.warnings };
  };

  it('names drums when every note is on the drum channel (issue 4: drums are not danced)', () => {
    const drums = run(0, 9, 36, 5);
    const { piece, warnings } = parsed(writeMidi({ notes: drums }));
    expect(piece.notes.count).toBe(0);
    expect(nothingToDance('beat.mid', piece, warnings)).toBe('“beat.mid” holds only drum notes (5 on channel 10), and the puppet does not dance to drums.');
  });

  it('gives the parser’s reason when a file is cut short before its first note', () => {
    const whole = writeMidi({ notes: run(0, 0, 60, 8, 1) });
    // Cut just before the first note-on's status byte.
    const { piece, warnings } = parsed(whole.subarray(0, whole.indexOf(0x90)));
    expect(piece.notes.count).toBe(0);
    expect(warnings.length).toBeGreaterThan(0);
    const text = nothingToDance('cut.mid', piece, warnings);
    expect(text.startsWith('“cut.mid” holds no notes to dance to. ')).toBe(true);
    expect(text).toMatch(/cut short/);
  });

  it('says only that there are no notes when the file is whole and simply empty', () => {
    const { piece, warnings } = parsed(writeMidi({ notes: [] }));
    expect(warnings).toEqual([]);
    expect(nothingToDance('empty.mid', piece, warnings)).toBe('“empty.mid” holds no notes to dance to.');
  });
});

describe('fromHere: where a lesson opened or a link made now starts', () => {
  // A note every half second from 1 s (a second of silence first) to 10.5 s.
  const notes = makePieceNotes(
    Array.from({ length: 20 }, (_, i) => ({ start: 1 + i * 0.5, end: 1.4 + i * 0.5, pitch: 60 + (i % 12), velocity: 80, releaseVelocity: undefined, channel: 0, hand: undefined })),
  );

  it('starts at the top while a piece that is playing has only just begun', () => {
    expect(fromHere(notes, 1.99, true), 'a second after a dropped file began').toBe(0);
    expect(fromHere(notes, 1 + JUST_BEGUN_S - 0.01, true)).toBe(0);
  });

  it('starts where the player stands once the piece is under way, or when it was paused there', () => {
    expect(fromHere(notes, 1 + JUST_BEGUN_S + 0.01, true)).toBeCloseTo(1 + JUST_BEGUN_S + 0.01, 9);
    expect(fromHere(notes, 1.99, false), 'paused there by someone: taken at its word').toBe(1.99);
  });

  it('keeps startingPoint\'s rule at the end, playing or not', () => {
    expect(fromHere(notes, 11, false)).toBe(0);
    expect(fromHere(notes, 11, true)).toBe(0);
  });
});
