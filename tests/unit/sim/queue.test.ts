import { describe, expect, it } from 'vitest';
import { noteOff, noteOn } from '../../../src/midi/events.ts';
import { EventQueue } from '../../../src/sim/queue.ts';

describe('EventQueue (events wait for their time)', () => {
  it('hands events out in time order even when they arrive out of order', () => {
    const q = new EventQueue(8);
    q.push(noteOn(0.3, 60, 90, 'file'));
    q.push(noteOn(0.1, 62, 90, 'file'));
    q.push(noteOn(0.2, 64, 90, 'file'));
    const got: number[] = [];
    while (q.length > 0) got.push(q.shift()!.time);
    expect(got).toEqual([0.1, 0.2, 0.3]);
  });

  it('keeps arrival order for events at the same instant (a chord stays a chord)', () => {
    const q = new EventQueue(8);
    const notes = [60, 64, 67];
    for (const n of notes) q.push(noteOn(1, n, 90, 'midi'));
    const got: number[] = [];
    while (q.length > 0) {
      const e = q.shift()!;
      if (e.kind === 'noteOn') got.push(e.note);
    }
    expect(got).toEqual(notes);
  });

  it('stays bounded under a flood and gives back, not loses, what it pushes out', () => {
    const q = new EventQueue(16);
    const evicted: number[] = [];
    for (let i = 0; i < 1000; i++) {
      const out = q.push(noteOff(i, 60, 'midi'));
      if (out !== undefined) evicted.push(out.time);
    }
    expect(q.length).toBe(16);
    expect(q.overflowed).toBe(1000 - 16);
    expect(evicted.length + q.length).toBe(1000);
    expect(evicted[0]).toBe(0);
  });

  it('drops only events later than a seek time', () => {
    const q = new EventQueue(8);
    for (const t of [1, 2, 3, 4]) q.push(noteOn(t, 60, 90, 'file'));
    expect(q.dropFileAfter(2.5)).toBe(2);
    expect(q.length).toBe(2);
    expect(q.peekTime()).toBe(1);
  });

  it('drops a piece’s events after a time and keeps the live ones there, in order, across the ring’s end', () => {
    const q = new EventQueue(8);
    for (const t of [0, 0.5, 0.7]) q.push(noteOn(t, 50, 90, 'file'));
    q.shift();
    q.shift();
    q.shift(); // the ring's head is now at slot 3, so the events below wrap past its end
    const pushed = [
      noteOn(1, 60, 90, 'file'),
      noteOn(2, 61, 90, 'keys'),
      noteOn(3, 62, 90, 'file'),
      noteOn(4, 63, 90, 'midi'),
      noteOn(5, 64, 90, 'file'),
      noteOn(6, 65, 90, 'screen'),
    ];
    for (const e of pushed) q.push(e);
    expect(q.dropFileAfter(1.5)).toBe(2);
    const left = [];
    while (q.length > 0) left.push(q.shift()!);
    expect(left.map((e) => e.time)).toEqual([1, 2, 4, 6]);
    expect(left.map((e) => e.source)).toEqual(['file', 'keys', 'midi', 'screen']);
  });
});
