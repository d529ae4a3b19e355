import { describe, expect, it } from 'vitest';
import {
  createDeviceState,
  decodeMidiBytes,
  releaseDevice,
  saneStampMs,
  toPageSeconds,
  type MidiDeviceState,
} from '../../../src/midi/decode.ts';
import type { PerformanceEvent } from '../../../src/midi/events.ts';

function decoder(maxStarts?: number): { state: MidiDeviceState; events: PerformanceEvent[]; feed: (bytes: number[], ms?: number) => void } {
  const state = createDeviceState(maxStarts);
  const events: PerformanceEvent[] = [];
  const feed = (bytes: number[], ms = 1000): void => decodeMidiBytes(Uint8Array.from(bytes), ms, state, (e) => events.push(e));
  return { state, events, feed };
}

describe('decodeMidiBytes: notes (DESIGN.md "One event type")', () => {
  it('turns note-on and note-off into events with the message time in seconds', () => {
    const d = decoder();
    d.feed([0x93, 60, 100], 1234.5);
    d.feed([0x83, 60, 64], 1500);
    expect(d.events).toHaveLength(2);
    const [on, off] = d.events;
    expect(on).toMatchObject({ kind: 'noteOn', note: 60, rawVelocity: 100, channel: 3, source: 'midi' });
    expect(on.time).toBeCloseTo(1.2345, 9);
    expect(off).toMatchObject({ kind: 'noteOff', note: 60, channel: 3 });
    expect(off.time).toBeCloseTo(1.5, 9);
  });

  it('reads a note-on with velocity 0 as a note-off without release velocity', () => {
    const d = decoder();
    d.feed([0x90, 64, 90]);
    d.feed([0x90, 64, 0]);
    expect(d.events.map((e) => e.kind)).toEqual(['noteOn', 'noteOff']);
    expect(d.events[1]).toMatchObject({ note: 64, hasReleaseVelocity: false, rawVelocity: 64 });
  });

  it('follows running status inside one data array', () => {
    const d = decoder();
    d.feed([0x90, 60, 100, 64, 90, 60, 0, 64, 0]);
    expect(d.events.map((e) => `${e.kind}:${'note' in e ? e.note : ''}`)).toEqual(['noteOn:60', 'noteOn:64', 'noteOff:60', 'noteOff:64']);
  });

  it('follows running status across data arrays of one device', () => {
    const d = decoder();
    d.feed([0x91, 60, 100]);
    d.feed([62, 101]);
    d.feed([60, 0, 62, 0]);
    expect(d.events.map((e) => e.kind)).toEqual(['noteOn', 'noteOn', 'noteOff', 'noteOff']);
    expect(d.events[1]).toMatchObject({ note: 62, rawVelocity: 101, channel: 1 });
  });

  it('lets real-time bytes sit inside a message without breaking it', () => {
    const d = decoder();
    d.feed([0x90, 0xf8, 60, 0xfe, 100]);
    expect(d.events).toHaveLength(1);
    expect(d.events[0]).toMatchObject({ kind: 'noteOn', note: 60, rawVelocity: 100 });
  });

  it('emits no note-off for a note the device never struck', () => {
    const d = decoder();
    d.feed([0x80, 60, 64]);
    d.feed([0x90, 61, 0]);
    expect(d.events).toHaveLength(0);
  });

  it('restrikes a held note and ends it with one note-off', () => {
    const d = decoder();
    d.feed([0x90, 60, 80, 60, 90, 60, 0, 60, 0]);
    expect(d.events.map((e) => e.kind)).toEqual(['noteOn', 'noteOn', 'noteOff']);
  });
});

describe('decodeMidiBytes: release velocity (§4.4.2 open point)', () => {
  it('reports no release velocity for a keyboard that always sends 64', () => {
    const d = decoder();
    for (let i = 0; i < 5; i++) d.feed([0x90, 60, 100, 0x80, 60, 64]);
    const offs = d.events.filter((e) => e.kind === 'noteOff');
    expect(offs).toHaveLength(5);
    for (const o of offs) expect(o.kind === 'noteOff' && o.hasReleaseVelocity).toBe(false);
  });

  it('does not take a constant release velocity of 0 as release sensing', () => {
    const d = decoder();
    d.feed([0x90, 60, 100, 0x80, 60, 0, 0x90, 62, 100, 0x80, 62, 0]);
    const offs = d.events.filter((e) => e.kind === 'noteOff');
    expect(offs.every((o) => o.kind === 'noteOff' && !o.hasReleaseVelocity && o.rawVelocity === 64)).toBe(true);
  });

  it('uses the release velocity once the device has sent one other than 64', () => {
    const d = decoder();
    d.feed([0x90, 60, 100, 0x80, 60, 64]);
    d.feed([0x90, 60, 100, 0x80, 60, 30]);
    d.feed([0x90, 60, 100, 0x80, 60, 64]);
    d.feed([0x90, 60, 100, 0x90, 60, 0]);
    const offs = d.events.filter((e) => e.kind === 'noteOff');
    expect(offs.map((o) => (o.kind === 'noteOff' ? [o.hasReleaseVelocity, o.rawVelocity] : null))).toEqual([
      [false, 64],
      [true, 30],
      [true, 64],
      [false, 64], // a 0x90 velocity-0 release carries no release speed
    ]);
  });
});

describe('decodeMidiBytes: controllers', () => {
  it('emits the sustain pedal only when it changes (CC64 ≥ 64 is down)', () => {
    const d = decoder();
    d.feed([0xb0, 64, 127, 64, 100, 64, 70, 64, 63, 64, 10, 64, 0, 64, 64]);
    expect(d.events.map((e) => (e.kind === 'pedal' ? e.down : e.kind))).toEqual([true, false, true]);
  });

  it('ends every note of the device on all-notes-off (CC123) with one allNotesOff event', () => {
    const d = decoder();
    d.feed([0x90, 60, 100, 0x90, 64, 100, 0x91, 67, 100, 0xb0, 64, 127]);
    d.events.length = 0;
    d.feed([0xb0, 123, 0]);
    expect(d.events).toEqual([{ kind: 'allNotesOff', time: 1, source: 'midi' }]);
    // The event ends every 'midi' note downstream, so their later note-offs close nothing.
    d.feed([0x80, 60, 64, 0x81, 67, 64]);
    expect(d.events).toHaveLength(1);
    expect(d.state.heldCount).toBe(0);
    expect(d.state.pedal[0]).toBe(1); // all-notes-off leaves the pedal down (MIDI 1.0)
  });

  it('treats all-sound-off (CC120) like all-notes-off', () => {
    const d = decoder();
    d.feed([0x90, 60, 100, 0xb0, 120, 0, 0x80, 60, 64]);
    expect(d.events.map((e) => e.kind)).toEqual(['noteOn', 'allNotesOff']);
  });

  it('merges a panic on all 16 channels into one allNotesOff', () => {
    const d = decoder();
    d.feed([0x90, 60, 100]);
    for (let c = 0; c < 16; c++) d.feed([0xb0 | c, 123, 0], 2000 + c);
    expect(d.events.filter((e) => e.kind === 'allNotesOff')).toHaveLength(1);
    d.feed([0xb0, 123, 0], 3000);
    expect(d.events.filter((e) => e.kind === 'allNotesOff')).toHaveLength(2);
  });

  it('lifts the pedal on reset-all-controllers (CC121)', () => {
    const d = decoder();
    d.feed([0xb2, 64, 127, 0xb2, 121, 0]);
    expect(d.events.map((e) => (e.kind === 'pedal' ? `${e.down}@${e.channel}` : e.kind))).toEqual(['true@2', 'false@2']);
  });
});

describe('decodeMidiBytes: everything else is ignored safely', () => {
  it('ignores pitch bend, aftertouch, program change and other controllers, keeping their running status', () => {
    const d = decoder();
    d.feed([0xe0, 0, 64, 0x7f, 0x7f, 0xd0, 40, 41, 0xa0, 60, 50, 0xc0, 5, 6, 0xb0, 1, 64, 7, 100]);
    expect(d.events).toHaveLength(0);
    expect(d.state.ignored).toBe(9);
    d.feed([0x90, 60, 100]);
    expect(d.events).toHaveLength(1);
  });

  it('skips sysex, and data bytes after it make no note (sysex cancels running status)', () => {
    const d = decoder();
    d.feed([0x90, 60, 100]);
    d.feed([0xf0, 0x7e, 0x10, 60, 0x7f, 0xf7]);
    d.feed([62, 100]);
    expect(d.events).toHaveLength(1);
    expect(d.state.stray).toBe(2);
  });

  it('ends an unterminated sysex at the next status byte', () => {
    const d = decoder();
    d.feed([0xf0, 0x43, 0x10, 0x90, 60, 100]);
    expect(d.events).toHaveLength(1);
    expect(d.events[0]).toMatchObject({ kind: 'noteOn', note: 60 });
  });

  it('ignores clock, active sensing and system common messages', () => {
    const d = decoder();
    d.feed([0xf8, 0xf8, 0xfe, 0xfa, 0xfc, 0xf2, 10, 20, 0xf1, 3, 0xf3, 1, 0xf6]);
    expect(d.events).toHaveLength(0);
    expect(d.state.received).toBe(9);
  });

  it('drops a message cut short by the next status byte', () => {
    const d = decoder();
    d.feed([0x90, 60, 0x90, 62, 100]);
    expect(d.events).toHaveLength(1);
    expect(d.events[0]).toMatchObject({ note: 62 });
  });

  it('never throws on random bytes, and every note-off closes a note-on it emitted', () => {
    let seed = 12345;
    const rand = (): number => {
      seed = (Math.imul(seed, 1103515245) + 12345) >>> 0;
      return seed >>> 8;
    };
    const d = decoder(1_000_000);
    const open = new Map<string, number>();
    let bad = 0;
    let threw = 0;
    const check = (e: PerformanceEvent): void => {
      if (e.kind === 'noteOn' || e.kind === 'noteOff') {
        if (!(e.note >= 0 && e.note <= 127 && e.channel >= 0 && e.channel <= 15)) bad++;
        const k = `${e.channel}:${e.note}`;
        if (e.kind === 'noteOn') {
          if (!(e.rawVelocity >= 1 && e.rawVelocity <= 127)) bad++;
          open.set(k, 1);
        } else if (!open.delete(k)) bad++;
      }
      if (e.kind === 'allNotesOff') open.clear();
    };
    for (let i = 0; i < 5000; i++) {
      const len = rand() % 12;
      const bytes: number[] = [];
      // Mostly note traffic, so that the note paths are exercised, with garbage mixed in.
      for (let j = 0; j < len; j++) bytes.push(rand() % 3 === 0 ? 0x80 | (rand() % 0x80) : rand() % 0x80);
      try {
        decodeMidiBytes(Uint8Array.from(bytes), i, d.state, (e) => {
          d.events.push(e);
          check(e);
        });
      } catch {
        threw++;
      }
    }
    expect(threw).toBe(0);
    expect(bad).toBe(0);
    expect(d.events.some((e) => e.kind === 'noteOn')).toBe(true);
    expect(d.events.some((e) => e.kind === 'noteOff')).toBe(true);
    // Out-of-range values, NaN and a null array are survived too.
    expect(() => decodeMidiBytes([300, -1, Number.NaN, 0x90, 999, 1e9], 1, d.state, () => {})).not.toThrow();
    expect(() => decodeMidiBytes(null, 1, d.state, () => {})).not.toThrow();
  });
});

describe('decodeMidiBytes: flood guard', () => {
  it('drops note-ons beyond the limit per second and counts them, never orphaning a note-off', () => {
    const d = decoder(100);
    for (let i = 0; i < 400; i++) d.feed([0x90, i % 128, 100, 0x80, i % 128, 64], 1000 + i); // 400 in 0.4 s
    const ons = d.events.filter((e) => e.kind === 'noteOn').length;
    const offs = d.events.filter((e) => e.kind === 'noteOff').length;
    expect(ons).toBe(100);
    expect(offs).toBe(100);
    expect(d.state.dropped).toBe(300);
    d.feed([0x90, 60, 100], 2100); // a new second admits notes again
    expect(d.events.at(-1)).toMatchObject({ kind: 'noteOn', note: 60 });
  });

  it('by default lets the fastest playing through and holds a machine’s flood to a few hundred notes a second', () => {
    // A glissando down the whole keyboard in 0.15 s (about 590 notes a second) is all heard.
    const g = decoder();
    for (let i = 0; i < 88; i++) g.feed([0x90, 108 - i, 90, 0x80, 108 - i, 64], 1000 + i * (150 / 88));
    expect(g.events.filter((e) => e.kind === 'noteOn')).toHaveLength(88);
    expect(g.state.dropped).toBe(0);
    // Ten thousand note-ons in one second (a stuck sequencer): the dance gets a bounded share.
    const f = decoder();
    for (let i = 0; i < 10_000; i++) f.feed([0x90, i % 128, 90, 0x80, i % 128, 64], 1000 + i / 10);
    const ons = f.events.filter((e) => e.kind === 'noteOn').length;
    expect(ons).toBeGreaterThanOrEqual(400);
    expect(ons).toBeLessThanOrEqual(1000);
    expect(f.state.dropped).toBe(10_000 - ons);
  });

  it('still lets notes end and the pedal lift while flooding', () => {
    const d = decoder(2);
    d.feed([0x90, 60, 100, 0x90, 61, 100, 0xb0, 64, 127, 0x90, 62, 100], 1000);
    d.feed([0x80, 60, 64, 0x80, 61, 64, 0xb0, 64, 0, 0xb0, 123, 0], 1001);
    expect(d.events.map((e) => e.kind)).toEqual(['noteOn', 'noteOn', 'noteOff', 'noteOff', 'allNotesOff']);
  });
});

describe('releaseDevice (a keyboard unplugged)', () => {
  it('ends every held note and lifts every pedal at the given time', () => {
    const d = decoder();
    d.feed([0x90, 60, 100, 0x95, 70, 100, 0xb5, 64, 127, 0x90, 62, 100, 0x80, 62, 64]);
    d.events.length = 0;
    releaseDevice(d.state, 5000, (e) => d.events.push(e));
    expect(d.events.map((e) => `${e.kind}:${'note' in e ? e.note : ''}:${e.time}`)).toEqual([
      'noteOff:60:5',
      'noteOff:70:5',
      'pedal::5',
    ]);
    expect(d.state.heldCount).toBe(0);
    d.events.length = 0;
    d.feed([70, 0]); // running status was forgotten with the device
    expect(d.events).toHaveLength(0);
  });
});

describe('time stamps', () => {
  it('keeps a plausible stamp and replaces one from another clock with now', () => {
    expect(saneStampMs(995, 1000)).toBe(995);
    expect(saneStampMs(undefined, 1000)).toBe(1000);
    expect(saneStampMs(0, 1000)).toBe(1000);
    expect(saneStampMs(Number.NaN, 1000)).toBe(1000);
    expect(saneStampMs(1.7e12, 1000)).toBe(1000); // epoch milliseconds
    expect(toPageSeconds(2500, 2600)).toBeCloseTo(2.5, 12);
  });
});
