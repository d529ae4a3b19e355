import { describe, expect, it } from 'vitest';
import { noteOff, noteOn, type PerformanceEvent } from '../../../src/midi/events.ts';
import { MidiSoundGate, type VoiceLike } from '../../../src/ui/midi-sound.ts';

/** A voice that writes down what it is asked to sound. */
function recorder(): VoiceLike & { log: string[] } {
  const log: string[] = [];
  return {
    log,
    play: (e) => log.push(e.kind === 'noteOn' || e.kind === 'noteOff' ? `${e.kind} ${e.note}` : e.kind === 'pedal' ? `pedal ${e.down}` : e.kind),
    noteOff: (n) => log.push(`release ${n}`),
    setPedal: (d) => log.push(`pedal ${d}`),
  };
}

const pedal = (down: boolean): PerformanceEvent => ({ kind: 'pedal', time: 0, down, channel: 0, source: 'midi' });

describe('the piano sound for a MIDI keyboard without speakers', () => {
  it('stays silent by default, since a digital piano makes its own sound', () => {
    const v = recorder();
    const gate = new MidiSoundGate(false, () => v);
    gate.handle(noteOn(0, 60, 90, 'midi'));
    expect(v.log).toEqual([]);
  });

  it('plays the MIDI keyboard when turned on, and only the MIDI keyboard (the other inputs sound already)', () => {
    const v = recorder();
    const gate = new MidiSoundGate(true, () => v);
    gate.handle(noteOn(0, 60, 90, 'midi'));
    gate.handle(noteOn(0, 64, 90, 'keys'));
    gate.handle(noteOff(0.5, 60, 'midi'));
    expect(v.log).toEqual(['noteOn 60', 'noteOff 60']);
  });

  it('turned off mid-chord, releases the held keys and the pedal, nothing else', () => {
    const v = recorder();
    const gate = new MidiSoundGate(true, () => v);
    gate.handle(noteOn(0, 60, 90, 'midi'));
    gate.handle(noteOn(0, 64, 90, 'midi'));
    gate.handle(noteOn(0, 67, 90, 'midi'));
    gate.handle(noteOff(0.2, 64, 'midi'));
    gate.handle(pedal(true));
    v.log.length = 0;
    gate.setEnabled(false);
    expect(v.log, 'C and G still held, E already released').toEqual(['release 60', 'release 67', 'pedal false']);
    v.log.length = 0;
    gate.handle(noteOn(1, 62, 90, 'midi'));
    gate.setEnabled(true);
    gate.setEnabled(false);
    expect(v.log, 'a note struck while off was never sounded, so nothing is released').toEqual([]);
  });

  it('forgets held keys at an all-notes-off (an unplugged keyboard), and waits for sound to exist', () => {
    const v = recorder();
    let ready = false;
    const gate = new MidiSoundGate(true, () => (ready ? v : null));
    gate.handle(noteOn(0, 48, 90, 'midi'));
    expect(v.log, 'before the first click there is no voice').toEqual([]);
    ready = true;
    gate.handle(noteOn(0, 60, 90, 'midi'));
    gate.handle({ kind: 'allNotesOff', time: 1, source: 'midi' });
    v.log.length = 0;
    gate.setEnabled(false);
    expect(v.log).toEqual([]);
  });
});
