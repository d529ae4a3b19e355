import { describe, expect, it } from 'vitest';
import { noteOff, noteOn, type PerformanceEvent } from '../../../src/midi/events.ts';
import { parseMidi } from '../../../src/midi/smf/index.ts';
import { noteList } from '../../../src/midi/smf/types.ts';
import { pieceFromMidi } from '../../../src/player/piece.ts';
import { Recorder, toMidiBytes } from '../../../src/lesson/recorder.ts';
import type { Take } from '../../../src/lesson/take.ts';
import { eventsOf, readWithMidiFile, seededNotes } from './helpers.ts';

function pedal(time: number, down: boolean, source: 'midi' | 'file' = 'midi'): PerformanceEvent {
  return { kind: 'pedal', time, down, channel: 0, source };
}

function allNotesOffAt(time: number): PerformanceEvent {
  return { kind: 'allNotesOff', time, source: 'midi' };
}

/** Arms at `t0` with a 4-beat count-in at 120 bpm (2 s), plays `evs` shifted by the count-in, stops at `stopAt`. */
function record(evs: readonly PerformanceEvent[], stopAt: number, rec = new Recorder()): Take {
  rec.arm(10, { countInBeats: 4, bpm: 120 });
  for (const e of evs) rec.add({ ...e, time: e.time + 12 });
  return rec.stop(stopAt + 12);
}

describe('Recorder: the count-in (issue 5 item 6)', () => {
  it('clicks once per beat from the arming instant and starts the take on the next downbeat', () => {
    const rec = new Recorder();
    rec.arm(100, { countInBeats: 4, bpm: 120 });
    expect(rec.clicks()).toEqual([100, 100.5, 101, 101.5]);
    expect(rec.startTime).toBeCloseTo(102, 12);
    expect(rec.state(101.9)).toBe('count-in');
    expect(rec.beatsLeft(100)).toBe(4);
    expect(rec.beatsLeft(101.6)).toBe(1);
    expect(rec.state(102)).toBe('recording');
    expect(rec.beatsLeft(102.2)).toBe(0);
    expect(rec.elapsed(103.25)).toBeCloseTo(1.25, 12);
  });

  it('leaves out what is played during the count-in, keeping a downbeat struck a hair early', () => {
    const rec = new Recorder();
    rec.arm(0, { countInBeats: 2, bpm: 60 }); // take starts at 2 s
    rec.add(noteOn(0.5, 60, 90, 'midi')); // count-in
    rec.add(noteOff(2.4, 60, 'midi')); // its release, inside the take: ignored too
    rec.add(noteOn(1.5, 62, 90, 'midi')); // count-in
    rec.add(noteOff(1.7, 62, 'midi'));
    rec.add(noteOn(1.97, 64, 100, 'midi')); // 30 ms early: the downbeat
    rec.add(noteOn(2.5, 65, 70, 'keys'));
    rec.add(noteOff(2.6, 64, 'midi'));
    rec.add(noteOff(2.9, 65, 'keys'));
    const take = rec.stop(4);
    expect(take.notes.map((n) => [n.pitch, n.start, n.end])).toEqual([
      [64, 0, expect.closeTo(0.6, 9)],
      [65, expect.closeTo(0.5, 9), expect.closeTo(0.9, 9)],
    ]);
    expect(take.duration).toBeCloseTo(2, 9);
  });

  it('starts at once with no count-in', () => {
    const rec = new Recorder();
    rec.arm(5, { countInBeats: 0, bpm: 90 });
    expect(rec.state(5)).toBe('recording');
    expect(rec.clicks()).toEqual([]);
    rec.add(noteOn(5.25, 60, 80, 'screen'));
    expect(rec.stop(6).notes[0].start).toBeCloseTo(0.25, 12);
  });

  it('holds an absurd count-in to four bars, so a bad caller cannot leave the player waiting for ever', () => {
    const rec = new Recorder();
    rec.arm(0, { countInBeats: 1e6, bpm: 120 });
    expect(rec.clicks().length).toBeLessThanOrEqual(16);
    expect(rec.startTime, 'at most 16 beats at 120 bpm').toBeLessThanOrEqual(8);
    expect(rec.state(8.01)).toBe('recording');
  });

  it('refuses to arm again while counting in or recording', () => {
    const rec = new Recorder();
    expect(rec.arm(0, { countInBeats: 4, bpm: 120 })).toBe(true);
    expect(rec.arm(1, { countInBeats: 4, bpm: 120 })).toBe(false);
    expect(rec.arm(3, { countInBeats: 4, bpm: 120 })).toBe(false);
    expect(rec.startTime).toBeCloseTo(2, 12);
  });
});

describe('Recorder: what a take keeps', () => {
  it('never records file playback, only the live sources', () => {
    const rec = new Recorder();
    rec.arm(0, { countInBeats: 0, bpm: 120 });
    rec.add(noteOn(0.1, 60, 80, 'file'));
    rec.add(noteOn(0.2, 61, 80, 'midi'));
    rec.add(noteOn(0.3, 62, 80, 'keys'));
    rec.add(noteOn(0.4, 63, 80, 'screen'));
    expect(rec.stop(1).notes.map((n) => n.pitch)).toEqual([61, 62, 63]);
  });

  it('closes the keys still down at the stop, and lifts the pedal there', () => {
    const rec = new Recorder();
    rec.arm(0, { countInBeats: 0, bpm: 120 });
    rec.add(pedal(0.1, true));
    rec.add(noteOn(0.2, 60, 80, 'midi'));
    const take = rec.stop(3);
    expect(take.notes[0].end).toBeCloseTo(3, 12);
    expect(take.pedals).toEqual([
      { time: expect.closeTo(0.1, 9), channel: 0, down: true },
      { time: expect.closeTo(3, 9), channel: 0, down: false },
    ]);
    expect(take.stopReason).toBe('user');
  });

  it('keeps a pedal held down through the count-in as down from the first instant', () => {
    const rec = new Recorder();
    rec.arm(0, { countInBeats: 4, bpm: 120 });
    rec.add(pedal(1, true));
    rec.add(pedal(1.2, false, 'file')); // the file's pedal is not the student's
    rec.add(noteOn(2.5, 60, 80, 'midi'));
    rec.add(pedal(3, false));
    const take = rec.stop(4);
    expect(take.pedals.map((p) => [p.time, p.down])).toEqual([[0, true], [expect.closeTo(1, 9), false]]);
  });

  it('reads a key struck again while down as two notes, and one strike seen by two sources as one', () => {
    const rec = new Recorder();
    rec.arm(0, { countInBeats: 0, bpm: 120 });
    rec.add(noteOn(0.1, 60, 80, 'keys'));
    rec.add(noteOn(0.103, 60, 80, 'screen')); // the same press, twice
    rec.add(noteOn(0.5, 60, 90, 'midi')); // struck again under the pedal
    rec.add(noteOff(0.8, 60, 'midi'));
    rec.add(noteOff(0.81, 60, 'keys'));
    const take = rec.stop(1);
    expect(take.notes.map((n) => [n.start, n.end, n.velocity])).toEqual([
      [expect.closeTo(0.1, 9), expect.closeTo(0.5, 9), 80],
      [expect.closeTo(0.5, 9), expect.closeTo(0.8, 9), 90],
    ]);
  });

  it('closes every note on all-notes-off (a device unplugged)', () => {
    const rec = new Recorder();
    rec.arm(0, { countInBeats: 0, bpm: 120 });
    rec.add(noteOn(0.1, 60, 80, 'midi'));
    rec.add(noteOn(0.1, 64, 80, 'midi'));
    rec.add(pedal(0.2, true));
    rec.add(allNotesOffAt(0.7));
    const take = rec.stop(2);
    expect(take.notes.map((n) => n.end)).toEqual([expect.closeTo(0.7, 9), expect.closeTo(0.7, 9)]);
    expect(take.pedals.at(-1)).toEqual({ time: expect.closeTo(0.7, 9), channel: 0, down: false });
  });

  it('stops by itself at the size bound, saying why, with every note closed', () => {
    const rec = new Recorder({ maxEvents: 10 });
    rec.arm(0, { countInBeats: 0, bpm: 120 });
    const evs = eventsOf(seededNotes(3, 20));
    let kept = 0;
    for (const e of evs) if (rec.add(e)) kept++;
    expect(kept).toBe(10);
    expect(rec.state(100)).toBe('stopped');
    expect(rec.stopReason).toBe('limit');
    const take = rec.take(100);
    expect(take.stopReason).toBe('limit');
    for (const n of take.notes) expect(n.end).toBeGreaterThanOrEqual(n.start);
    expect(take.notes.length).toBeGreaterThanOrEqual(5);
  });

  it('gives an empty take when stopped during the count-in', () => {
    const rec = new Recorder();
    rec.arm(0, { countInBeats: 4, bpm: 120 });
    rec.add(noteOn(0.5, 60, 80, 'midi'));
    const take = rec.stop(1);
    expect(take.notes).toEqual([]);
    expect(rec.state(1)).toBe('stopped');
  });

  it('keeps the hand the mapping gave each note', () => {
    const rec = new Recorder();
    rec.arm(0, { countInBeats: 0, bpm: 120 });
    rec.add(noteOn(0.1, 48, 80, 'midi'), 'L');
    rec.add(noteOn(0.2, 50, 80, 'midi', 0, 'R'), 'L'); // the event's own hand wins
    rec.add(noteOn(0.3, 72, 80, 'midi'));
    expect(rec.stop(1).notes.map((n) => n.hand)).toEqual(['L', 'R', undefined]);
  });
});

describe('Recorder: the take as a .mid file', () => {
  const played = seededNotes(7, 300);
  const take = record(eventsOf(played), played.at(-1)!.end + 1);
  const tick = 60 / 120 / 480;

  it('records a seeded performance note for note, times relative to the take start', () => {
    expect(take.notes.length).toBe(played.length);
    const sorted = [...played].sort((a, b) => a.start - b.start || a.pitch - b.pitch);
    take.notes.forEach((n, i) => {
      expect(n.pitch).toBe(sorted[i].pitch);
      expect(n.velocity).toBe(sorted[i].velocity);
      expect(n.start).toBeCloseTo(sorted[i].start, 9);
      expect(n.end).toBeCloseTo(sorted[i].end, 9);
    });
  });

  it('is a clean file: our parser reads it without a single warning', () => {
    // A valid SMF: every status after a meta event is written out, running status only after that.
    const r = parseMidi(toMidiBytes(take));
    if (!r.ok) throw new Error(r.error.message);
    expect(r.file.warnings).toEqual([]);
  });

  it('is read back by our parser with the same notes, each time within half a tick', () => {
    const r = parseMidi(toMidiBytes(take));
    if (!r.ok) throw new Error(r.error.message);
    const notes = noteList(r.file.notes);
    expect(notes.length).toBe(take.notes.length);
    notes.forEach((n, i) => {
      expect(n.pitch).toBe(take.notes[i].pitch);
      expect(n.velocity).toBe(take.notes[i].velocity);
      expect(Math.abs(n.start - take.notes[i].start)).toBeLessThanOrEqual(tick / 2 + 1e-9);
      expect(Math.abs(n.end - take.notes[i].end)).toBeLessThanOrEqual(tick / 2 + 1e-9);
    });
    expect(r.file.tempos[0].bpm).toBeCloseTo(120, 6);
  });

  it('is read back identically by an independent parser (midi-file)', () => {
    const bytes = toMidiBytes(take);
    const ours = parseMidi(bytes);
    if (!ours.ok) throw new Error(ours.error.message);
    const theirs = readWithMidiFile(bytes);
    expect(theirs.ppq).toBe(480);
    const a = noteList(ours.file.notes);
    expect(theirs.notes.length).toBe(a.length);
    theirs.notes.forEach((n, i) => {
      expect([n.pitch, n.velocity, n.channel]).toEqual([a[i].pitch, a[i].velocity, a[i].channel]);
      expect(n.start).toBeCloseTo(a[i].start, 9);
      expect(n.end).toBeCloseTo(a[i].end, 9);
      expect(Math.abs(n.start - take.notes[i].start)).toBeLessThanOrEqual(tick / 2 + 1e-9);
    });
  });

  it('writes the count-in tempo, or the one asked for, without moving any note in seconds', () => {
    const bytes = toMidiBytes(take, { bpm: 90, beatsPerBar: 3 });
    const theirs = readWithMidiFile(bytes);
    expect(theirs.tempos[0].uspq).toBe(Math.round(60e6 / 90));
    const r = parseMidi(bytes);
    if (!r.ok) throw new Error(r.error.message);
    expect(r.file.timeSignatures[0]).toMatchObject({ numerator: 3, denominator: 4 });
    const t90 = 60 / 90 / 480;
    theirs.notes.forEach((n, i) => expect(Math.abs(n.start - take.notes[i].start)).toBeLessThanOrEqual(t90 / 2 + 1e-9));
  });

  it('writes even an empty take as a file both parsers read', () => {
    const rec = new Recorder();
    rec.arm(0, { countInBeats: 4, bpm: 100 });
    const bytes = toMidiBytes(rec.stop(1));
    const r = parseMidi(bytes);
    expect(r.ok && r.file.notes.count).toBe(0);
    expect(readWithMidiFile(bytes).notes).toEqual([]);
  });

  it('keeps the pedal in the file', () => {
    const rec = new Recorder();
    rec.arm(0, { countInBeats: 0, bpm: 120 });
    rec.add(noteOn(0.1, 60, 80, 'midi'));
    rec.add(pedal(0.25, true));
    rec.add(noteOff(0.3, 60, 'midi'));
    rec.add(pedal(1.5, false));
    const r = parseMidi(toMidiBytes(rec.stop(2)));
    if (!r.ok) throw new Error(r.error.message);
    expect(r.file.pedals.map((p) => [p.time, p.down])).toEqual([[0.25, true], [1.5, false]]);
    expect(r.file.duration).toBeCloseTo(2, 3);
  });

  it('splits the hands into two tracks that the player reads back as hands (§4.1)', () => {
    const handed = record(eventsOf(played, 'midi', true), played.at(-1)!.end + 1);
    const r = parseMidi(toMidiBytes(handed, { name: 'My take' }));
    if (!r.ok) throw new Error(r.error.message);
    expect(r.file.tracks.map((t) => t.name)).toEqual(['My take', 'Right hand', 'Left hand']);
    const piece = pieceFromMidi(r.file);
    expect(piece.handsFrom).toBe('tracks');
    expect(piece.name).toBe('My take');
    for (let i = 0; i < piece.notes.count; i++) expect(piece.notes.hand[i]).toBe(piece.notes.pitch[i] >= 60 ? 2 : 1);
    // One track when asked, or when no note has a hand.
    const one = parseMidi(toMidiBytes(handed, { tracks: 'one' }));
    expect(one.ok && one.file.tracks.length).toBe(1);
    const none = parseMidi(toMidiBytes(take));
    expect(none.ok && none.file.tracks.length).toBe(1);
  });
});
