import { spawnSync } from 'node:child_process';
import { resolve } from 'node:path';
import { describe, expect, it } from 'vitest';
import { writeMidi } from '../../../src/midi/smf/index.ts';
import { STRING_NAMES } from '../../../src/physics/layout.ts';
import { main, type Io } from '../../../src/cli/main.ts';
import { trace, type TraceJson } from '../../../src/cli/trace.ts';

const ROOT = resolve(import.meta.dirname, '../../..');

/** Right hand: a C major chord then an octave; left hand: single low notes. */
function piece(): Uint8Array {
  return writeMidi({
    tracks: [{ name: 'Right hand' }, { name: 'Left hand' }],
    tempos: [{ time: 0, bpm: 120 }],
    notes: [
      { track: 0, channel: 0, pitch: 72, velocity: 100, start: 0.5, end: 1.5 },
      { track: 0, channel: 0, pitch: 76, velocity: 100, start: 0.5, end: 1.5 },
      { track: 0, channel: 0, pitch: 79, velocity: 100, start: 0.5, end: 1.5 },
      { track: 0, channel: 0, pitch: 67, velocity: 100, start: 2, end: 3 },
      { track: 0, channel: 0, pitch: 79, velocity: 100, start: 2, end: 3 },
      { track: 1, channel: 1, pitch: 36, velocity: 90, start: 0.5, end: 0.9 },
      { track: 1, channel: 1, pitch: 43, velocity: 90, start: 1, end: 1.4 },
    ],
  });
}

async function run(args: string[], files: Record<string, Uint8Array>): Promise<{ code: number; out: string; err: string }> {
  let out = '';
  let err = '';
  const io: Io = {
    out: (t) => (out += t),
    err: (t) => (err += t),
    readFile: (p) => {
      const f = files[p];
      if (f === undefined) throw new Error('no such file');
      return f;
    },
  };
  const code = await main(args, io);
  return { code, out, err };
}

describe('trace: the dance offline, exactly as the browser runs it (issue 4 item 10)', () => {
  it('prints frames at the asked rate with strings in the documented order and SI poses', async () => {
    const r = await run(['trace', 'p.mid', '--fps', '30'], { 'p.mid': piece() });
    expect(r.code).toBe(0);
    const j = JSON.parse(r.out) as TraceJson;
    expect(j.fps).toBe(30);
    expect(j.build).toBe('female');
    expect(j.strings).toEqual([...STRING_NAMES]);
    const dur = 3;
    expect(j.frames.length).toBe(Math.ceil((dur + 1) * 30) + 1);
    expect(j.frames[1].t).toBeCloseTo(1 / 30, 6);
    for (const f of [j.frames[0], j.frames[60]]) {
      expect(f.strings.length).toBe(7);
      for (const s of f.strings) expect(s.length).toBe(6);
      expect(f.bodies.length).toBe(12);
      for (const b of f.bodies) {
        expect(b.length).toBe(7);
        expect(Math.hypot(b[3], b[4], b[5], b[6])).toBeCloseTo(1, 4);
      }
    }
    // The head string's top is above its attachment (y up), the puppet below the control.
    expect(j.frames[0].strings[0][1]).toBeGreaterThan(j.frames[0].strings[0][4]);
  });

  it('reports each note with its hand from the tracks, and the chords the mapping heard', () => {
    const r = trace(piece(), { build: 'female', fps: 30, seed: 1, tail: 1 });
    expect(r.ok).toBe(true);
    if (!r.ok) return;
    const j = r.json;
    expect(j.notes.length).toBe(7);
    expect(j.notes.filter((n) => n.pitch >= 60).every((n) => n.hand === 'R')).toBe(true);
    expect(j.notes.filter((n) => n.pitch < 60).every((n) => n.hand === 'L')).toBe(true);
    const first = j.notes.find((n) => n.pitch === 72)!;
    expect(first.start).toBeCloseTo(0.5, 2);
    expect(first.end).toBeCloseTo(1.5, 2);
    // §4.6: C–E–G (with C in the bass) is C major.
    expect(j.chords.some((c) => c.root === 0 && /maj/.test(c.quality))).toBe(true);
  });

  it('lifts the right hand for the high chord (the dance is in the frames)', () => {
    const r = trace(piece(), { build: 'female', fps: 60, seed: 1, tail: 1 });
    if (!r.ok) throw new Error(r.message);
    const at = (t: number) => r.json.frames[Math.round(t * 60)];
    const handY = (t: number) => Math.max(at(t).strings[1][4], at(t).strings[2][4]);
    expect(handY(1.3) - handY(0.3)).toBeGreaterThan(0.05);
  });

  it('dances every note whatever the frame rate asked for, on the same strings at the same times', () => {
    const fine = trace(piece(), { build: 'female', fps: 60, seed: 1, tail: 1 });
    const coarse = trace(piece(), { build: 'female', fps: 1, seed: 1, tail: 1 });
    if (!fine.ok || !coarse.ok) throw new Error('trace failed');
    // One frame a second used to tick the player once a second, and notes older than its
    // late-skip limit were dropped: the frames are only where the dance is looked at.
    expect(coarse.json.notes).toEqual(fine.json.notes);
    expect(coarse.json.chords).toEqual(fine.json.chords);
    for (const f of coarse.json.frames) {
      const same = fine.json.frames[Math.round(f.t * 60)];
      expect(same.t).toBeCloseTo(f.t, 9);
      expect(f.strings).toEqual(same.strings);
    }
  });

  it('is deterministic, and the male build has 14 bodies', () => {
    const a = trace(piece(), { build: 'male', fps: 20, seed: 5, tail: 0.5 });
    const b = trace(piece(), { build: 'male', fps: 20, seed: 5, tail: 0.5 });
    expect(JSON.stringify(a)).toBe(JSON.stringify(b));
    if (!a.ok) throw new Error(a.message);
    expect(a.json.frames[0].bodies.length).toBe(14);
  });

  it('rejects bad options with usage, and a bad file with status 2 and one error line', async () => {
    expect((await run(['trace', 'p.mid', '--build', 'robot'], { 'p.mid': piece() })).code).toBe(1);
    expect((await run(['trace', 'p.mid', '--fps', 'x'], { 'p.mid': piece() })).code).toBe(1);
    const bad = await run(['trace', 'x.mid'], { 'x.mid': new TextEncoder().encode('<html>not midi</html>') });
    expect(bad.code).toBe(2);
    expect(bad.err.trim().split('\n').length).toBe(1);
    expect(bad.err).toMatch(/^error: /);
  });

  it('refuses a drums-only file as the app does, with status 2 and its message', async () => {
    const drums = writeMidi({
      tracks: [{ name: 'Kit' }],
      notes: [36, 38, 42, 38].map((pitch, i) => ({ track: 0, channel: 9, pitch, velocity: 100, start: i * 0.5, end: i * 0.5 + 0.1 })),
    });
    const r = await run(['trace', 'beat.mid'], { 'beat.mid': drums });
    expect(r.code).toBe(2);
    expect(r.out).toBe('');
    expect(r.err.trim().split('\n').length).toBe(1);
    expect(r.err).toMatch(/^error: “beat\.mid” holds only drum notes \(4 on channel 10\)/);
  });

  it('runs as `npm run -s cli -- trace` on the demo piece', () => {
    const p = spawnSync('npm', ['run', '-s', 'cli', '--', 'trace', 'public/demo.mid', '--fps', '5', '--build', 'male'], { cwd: ROOT, encoding: 'utf8', timeout: 60_000 });
    expect(p.status).toBe(0);
    const j = JSON.parse(p.stdout) as TraceJson;
    expect(j.build).toBe('male');
    expect(j.notes.length).toBeGreaterThan(100);
    expect(new Set(j.frames.map((f) => Math.round(f.facing * 100))).size, '§4.6: the harmony turns the puppet').toBeGreaterThan(2);
  });
});
