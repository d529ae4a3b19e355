import { afterEach, describe, expect, it, vi } from 'vitest';
import { describeMidiError, describeMidiState, MidiInput, RETRY_LABEL, type MidiState } from '../../../src/midi/webmidi.ts';
import type { PerformanceEvent } from '../../../src/midi/events.ts';

// A fake of the Web MIDI members MidiInput uses, as a test page would install it at
// navigator.requestMIDIAccess. Unplugged ports stay in the map as 'disconnected' (Chrome).
type Handler = ((e: { data: Uint8Array; timeStamp: number }) => void) | null;
class FakePort {
  readonly type = 'input';
  state = 'connected';
  onmidimessage: Handler = null;
  constructor(readonly id: string, readonly name: string) {}
  send(bytes: number[], timeStamp: number): void {
    this.onmidimessage?.({ data: Uint8Array.from(bytes), timeStamp });
  }
}
class FakeAccess {
  readonly inputs = new Map<string, FakePort>();
  onstatechange: ((e: { port: FakePort; timeStamp: number }) => void) | null = null;
  plug(port: FakePort, timeStamp: number): void {
    port.state = 'connected';
    this.inputs.set(port.id, port);
    this.onstatechange?.({ port, timeStamp });
  }
  unplug(port: FakePort, timeStamp: number): void {
    port.state = 'disconnected';
    this.onstatechange?.({ port, timeStamp });
  }
}

function install(request: () => Promise<unknown>): void {
  vi.stubGlobal('navigator', { requestMIDIAccess: request });
}

function rig(access: FakeAccess = new FakeAccess()): {
  access: FakeAccess;
  midi: MidiInput;
  events: PerformanceEvent[];
  states: MidiState[];
  clock: { ms: number };
} {
  install(() => Promise.resolve(access));
  const events: PerformanceEvent[] = [];
  const states: MidiState[] = [];
  const clock = { ms: 1000 };
  const midi = new MidiInput((e) => events.push(e), (s) => states.push(s), { now: () => clock.ms });
  return { access, midi, events, states, clock };
}

afterEach(() => {
  vi.unstubAllGlobals();
});

describe('MidiInput: permission and support', () => {
  it('says unsupported where the browser has no requestMIDIAccess (Safari, iOS)', async () => {
    vi.stubGlobal('navigator', {});
    const states: MidiState[] = [];
    const midi = new MidiInput(() => {}, (s) => states.push(s));
    expect(midi.state, 'from the start, before any Connect').toEqual({ kind: 'unsupported' });
    await midi.connect();
    expect(midi.state).toEqual({ kind: 'unsupported' });
    expect(describeMidiState(midi.state)).toMatch(/Safari/);
  });

  it('shows a waiting state while the permission prompt is open', async () => {
    let resolve: (a: unknown) => void = () => {};
    install(() => new Promise((r) => (resolve = r)));
    const midi = new MidiInput(() => {}, () => {});
    const done = midi.connect();
    expect(midi.state.kind).toBe('requesting');
    expect(midi.connect()).toBe(done); // a second click waits on the same prompt
    resolve(new FakeAccess());
    await done;
    expect(midi.state.kind).toBe('no-devices');
  });

  it('says denied with a readable message when permission is refused, and can try again', async () => {
    const access = new FakeAccess();
    let refuse = true;
    install(() => (refuse ? Promise.reject(Object.assign(new Error('denied'), { name: 'NotAllowedError' })) : Promise.resolve(access)));
    const midi = new MidiInput(() => {}, () => {});
    await midi.connect();
    expect(midi.state.kind).toBe('denied');
    expect(describeMidiState(midi.state)).toMatch(/refused/);
    refuse = false;
    access.inputs.set('a', new FakePort('a', 'Piano'));
    await midi.connect();
    expect(midi.state).toEqual({ kind: 'connected', inputs: [{ id: 'a', name: 'Piano' }], selected: 'all' });
  });

  it('turns a request that throws at once into the denied state, not an exception', async () => {
    install(() => {
      throw Object.assign(new Error('not allowed in this frame'), { name: 'SecurityError' });
    });
    const midi = new MidiInput(() => {}, () => {});
    await expect(midi.connect()).resolves.toBeUndefined();
    expect(midi.state.kind).toBe('denied');
    expect(describeMidiError(new Error('boom'))).toBe('MIDI could not start: boom');
  });

  it('tells a refused user to press the button by the name it then shows', () => {
    for (const name of ['NotAllowedError', 'SecurityError', 'InvalidStateError', 'AbortError']) {
      expect(describeMidiError(Object.assign(new Error('x'), { name })), name).toContain(`press “${RETRY_LABEL}”`);
    }
  });
});

describe('MidiInput: devices', () => {
  it('decodes messages with their own time stamps, not the handler time', async () => {
    const r = rig();
    const port = new FakePort('a', 'Stage Piano');
    r.access.inputs.set('a', port);
    await r.midi.connect();
    r.clock.ms = 5000;
    port.send([0x90, 60, 100], 4990.25);
    expect(r.events).toHaveLength(1);
    expect(r.events[0].time).toBeCloseTo(4.99025, 9);
  });

  it('gives a keyboard plugged in later its handler and shows it', async () => {
    const r = rig();
    await r.midi.connect();
    expect(r.midi.state.kind).toBe('no-devices');
    const port = new FakePort('b', 'Late Keys');
    r.access.plug(port, 2000);
    expect(r.midi.state).toEqual({ kind: 'connected', inputs: [{ id: 'b', name: 'Late Keys' }], selected: 'all' });
    port.send([0x90, 64, 80], 2100);
    expect(r.events.map((e) => e.kind)).toEqual(['noteOn']);
  });

  it('ends the notes and pedal of an unplugged keyboard at the unplug time, then changes state', async () => {
    const r = rig();
    const port = new FakePort('a', 'Piano');
    r.access.inputs.set('a', port);
    await r.midi.connect();
    port.send([0x90, 60, 100], 1100);
    port.send([0x90, 67, 100], 1101);
    port.send([0xb0, 64, 127], 1102);
    r.events.length = 0;
    let stateWhenReleased: MidiState | null = null;
    r.midi.subscribe((s) => (stateWhenReleased = s));
    r.access.unplug(port, 3000);
    expect(r.events.map((e) => `${e.kind}@${e.time}`)).toEqual(['noteOff@3', 'noteOff@3', 'pedal@3']);
    expect(stateWhenReleased).toEqual({ kind: 'no-devices' });
    expect(port.onmidimessage).toBeNull();
  });

  it('picks up a keyboard plugged back in and plays it again', async () => {
    const r = rig();
    const port = new FakePort('a', 'Piano');
    r.access.inputs.set('a', port);
    await r.midi.connect();
    r.access.unplug(port, 2000);
    r.access.plug(port, 2500);
    port.send([0x90, 60, 100], 2600);
    expect(r.events.filter((e) => e.kind === 'noteOn')).toHaveLength(1);
    expect(r.midi.state.kind).toBe('connected');
  });

  it('numbers two keyboards with the same name', async () => {
    const r = rig();
    r.access.inputs.set('x', new FakePort('x', 'USB MIDI'));
    r.access.inputs.set('y', new FakePort('y', 'USB MIDI'));
    r.access.inputs.set('z', new FakePort('z', '  '));
    await r.midi.connect();
    const s = r.midi.state;
    expect(s.kind === 'connected' && s.inputs.map((i) => i.name)).toEqual(['USB MIDI (1)', 'USB MIDI (2)', 'MIDI input']);
  });

  it('wants the input the user picked while it is unplugged, and one preferred before it is plugged in', async () => {
    const r = rig();
    const a = new FakePort('a', 'Piano A');
    const b = new FakePort('b', 'Piano B');
    r.access.inputs.set('a', a);
    r.access.inputs.set('b', b);
    await r.midi.connect();
    r.midi.select('b');
    r.access.unplug(b, 1100);
    const s = r.midi.state;
    expect(s.kind === 'connected' && s.selected, 'listening to what is left').toBe('all');
    expect(r.midi.wanted, 'but B is still the choice').toBe('b');
    // A choice remembered from an earlier visit, for a keyboard not switched on yet.
    r.midi.prefer('c');
    expect(r.midi.wanted).toBe('c');
    const c = new FakePort('c', 'Piano C');
    r.access.plug(c, 1200);
    const t = r.midi.state;
    expect(t.kind === 'connected' && t.selected, 'picked as it comes').toBe('c');
    r.midi.select('all');
    expect(r.midi.wanted, 'a choice of all inputs is a choice too').toBe('all');
  });

  it('keeps each twin keyboard its number when one is unplugged and plugged back', async () => {
    const r = rig();
    const x = new FakePort('x', 'Digital Piano');
    const y = new FakePort('y', 'Digital Piano');
    r.access.inputs.set('x', x);
    r.access.inputs.set('y', y);
    await r.midi.connect();
    const names = () => {
      const s = r.midi.state;
      return s.kind === 'connected' ? Object.fromEntries(s.inputs.map((i) => [i.id, i.name])) : {};
    };
    expect(names()).toEqual({ x: 'Digital Piano (1)', y: 'Digital Piano (2)' });
    r.access.unplug(x, 1100);
    expect(names(), 'alone, it needs no number').toEqual({ y: 'Digital Piano' });
    r.access.plug(x, 1200);
    expect(names(), 'back, as it was: the same keyboard, the same name').toEqual({ x: 'Digital Piano (1)', y: 'Digital Piano (2)' });
  });
});

/** Connected, with two keyboards plugged in: "Piano" (a) and "Pads" (b). */
async function two(): Promise<ReturnType<typeof rig> & { a: FakePort; b: FakePort }> {
  const r = rig();
  const a = new FakePort('a', 'Piano');
  const b = new FakePort('b', 'Pads');
  r.access.inputs.set('a', a);
  r.access.inputs.set('b', b);
  await r.midi.connect();
  return { ...r, a, b };
}

describe('MidiInput: selecting an input', () => {

  it('listens to all inputs by default and to one when selected', async () => {
    const r = await two();
    r.a.send([0x90, 60, 100], 1001);
    r.b.send([0x90, 40, 100], 1002);
    expect(r.events).toHaveLength(2);
    r.midi.select('a');
    r.b.send([0x90, 41, 100], 1003);
    r.a.send([0x90, 62, 100], 1004);
    expect(r.events.filter((e) => e.kind === 'noteOn').map((e) => ('note' in e ? e.note : -1))).toEqual([60, 40, 62]);
    expect(r.midi.stats.skipped).toBe(1);
    expect(r.midi.state).toMatchObject({ kind: 'connected', selected: 'a' });
    expect(describeMidiState(r.midi.state)).toBe('MIDI: Piano');
  });

  it('ends the notes held on an input that is deselected', async () => {
    const r = await two();
    r.b.send([0x90, 40, 100], 1001);
    r.clock.ms = 1500;
    r.midi.select('a');
    expect(r.events.at(-1)).toMatchObject({ kind: 'noteOff', note: 40, time: 1.5 });
  });

  it('falls back to all inputs when the selected one is unplugged, and returns to it when it is back', async () => {
    const r = await two();
    r.midi.select('b');
    r.access.unplug(r.b, 2000);
    expect(r.midi.state).toEqual({ kind: 'connected', inputs: [{ id: 'a', name: 'Piano' }], selected: 'all' });
    r.access.plug(r.b, 3000);
    expect(r.midi.state).toMatchObject({ kind: 'connected', selected: 'b' });
  });

  it('ignores the selection of an unknown input', async () => {
    const r = await two();
    r.midi.select('nope');
    expect(r.midi.state).toMatchObject({ selected: 'all' });
  });
});

describe('MidiInput: two keyboards played at once', () => {
  const said = (events: PerformanceEvent[]) =>
    events.map((e) => (e.kind === 'noteOn' || e.kind === 'noteOff' ? `${e.kind} ${e.note}` : e.kind === 'pedal' ? `pedal ${e.down ? 'down' : 'up'}` : e.kind));

  it('keeps a key both hold sounding until the second lets go', async () => {
    const r = await two();
    r.a.send([0x90, 65, 100], 1001);
    r.b.send([0x90, 65, 90], 1002);
    r.a.send([0x80, 65, 64], 1100);
    expect(said(r.events), 'the first release ends nothing: F4 is still held').toEqual(['noteOn 65', 'noteOn 65']);
    r.b.send([0x80, 65, 64], 1200);
    expect(said(r.events).at(-1)).toBe('noteOff 65');
  });

  it('unplugging one ends only the keys no other keyboard holds', async () => {
    const r = await two();
    r.a.send([0x90, 65, 100], 1001);
    r.a.send([0x90, 60, 100], 1002);
    r.b.send([0x90, 65, 90], 1003);
    r.b.send([0x90, 69, 90], 1004);
    r.events.length = 0;
    r.access.unplug(r.a, 2000);
    expect(said(r.events)).toEqual(['noteOff 60']);
  });

  it('a panic on one keyboard ends its own notes, not the chord the other holds', async () => {
    const r = await two();
    r.b.send([0x90, 55, 90], 1001);
    r.b.send([0x90, 59, 90], 1002);
    r.a.send([0x90, 72, 100], 1003);
    r.events.length = 0;
    r.a.send([0xb0, 123, 0], 1100);
    expect(said(r.events)).toEqual(['noteOff 72']);
    // Alone, a panic is still one all-notes-off (it also lets the dance go of everything).
    r.b.send([0xb0, 123, 0], 1200);
    expect(said(r.events).at(-1)).toBe('allNotesOff');
  });

  it('a key layered on two channels, or a pedal on two, is released on each of them (the take keeps them apart)', async () => {
    const r = await two();
    r.a.send([0x90, 65, 100], 1001);
    r.a.send([0x91, 65, 100], 1002);
    r.a.send([0xb0, 64, 127], 1003);
    r.a.send([0xb1, 64, 127], 1004);
    r.events.length = 0;
    r.a.send([0x80, 65, 64], 1100);
    r.a.send([0xb0, 64, 0], 1101);
    expect(said(r.events), 'still held on channel 2').toEqual([]);
    r.a.send([0x81, 65, 64], 1200);
    r.a.send([0xb1, 64, 0], 1201);
    const ends = r.events.map((e) => `${said([e])[0]} ch${'channel' in e ? e.channel : '-'}`);
    expect(ends.sort()).toEqual(['noteOff 65 ch0', 'noteOff 65 ch1', 'pedal up ch0', 'pedal up ch1']);
  });

  it('lifts the pedal when the last keyboard holding it lifts it', async () => {
    const r = await two();
    r.a.send([0xb0, 64, 127], 1001);
    r.b.send([0xb0, 64, 127], 1002);
    r.a.send([0xb0, 64, 0], 1100);
    expect(said(r.events)).toEqual(['pedal down', 'pedal down']);
    r.b.send([0xb0, 64, 0], 1200);
    expect(said(r.events).at(-1)).toBe('pedal up');
  });
});

describe('MidiInput: counters and disposal', () => {
  it('counts messages and the notes the flood guard dropped', async () => {
    const access = new FakeAccess();
    const port = new FakePort('a', 'Sequencer');
    access.inputs.set('a', port);
    install(() => Promise.resolve(access));
    const events: PerformanceEvent[] = [];
    const midi = new MidiInput((e) => events.push(e), () => {}, { now: () => 1000, maxStartsPerSecond: 10 });
    await midi.connect();
    for (let i = 0; i < 50; i++) port.send([0x90, 30 + i, 100, 0xf8], 1000 + i);
    expect(events).toHaveLength(10);
    expect(midi.stats).toMatchObject({ messages: 50, received: 100, dropped: 40, ignored: 50 });
  });

  it('releases everything and lets go of the ports on dispose', async () => {
    const r = rig();
    const port = new FakePort('a', 'Piano');
    r.access.inputs.set('a', port);
    await r.midi.connect();
    port.send([0x90, 60, 100], 1001);
    r.midi.dispose();
    expect(r.events.at(-1)).toMatchObject({ kind: 'noteOff', note: 60 });
    expect(port.onmidimessage).toBeNull();
    expect(r.access.onstatechange).toBeNull();
    expect(r.midi.state.kind).toBe('idle');
  });

  it('never reports the same state twice in a row', async () => {
    const r = rig();
    const port = new FakePort('a', 'Piano');
    r.access.inputs.set('a', port);
    await r.midi.connect();
    r.access.onstatechange?.({ port, timeStamp: 1200 }); // e.g. the port opening
    r.access.onstatechange?.({ port, timeStamp: 1300 });
    expect(r.states.map((s) => s.kind)).toEqual(['requesting', 'connected']);
  });
});
