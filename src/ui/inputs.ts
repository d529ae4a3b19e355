/**
 * The live inputs on the page (issue 3, items 1–4): Web MIDI, the computer keyboard and
 * the on-screen piano, each already normalised to PerformanceEvent at its edge, funnelled
 * into the app. Computer keys and on-screen keys make sound; MIDI keyboards make their own.
 */
import type { PerformanceEvent } from '../midi/events.ts';
import { MidiInput, createMidiControl, type MidiInputInfo, type MidiState } from '../midi/webmidi.ts';
import type { App } from './app.ts';
import { ComputerKeyboard, attachComputerKeyboard, keyboardStatusText } from './keys.ts';
import { Piano } from './piano.ts';
import type { Sound } from './sound.ts';

export interface LiveInputs {
  readonly midi: MidiInput;
  readonly keyboard: ComputerKeyboard;
  readonly piano: Piano;
}

function namesOf(s: MidiState): MidiInputInfo[] {
  return s.kind === 'connected' ? [...s.inputs] : [];
}

export function attachLiveInputs(app: App, keysEl: HTMLElement, sound: Sound): LiveInputs {
  const send = (e: PerformanceEvent): void => app.input(e);
  const piano = new Piano(keysEl, { onEvent: send });
  // The keyboard's loudness and pedal are shown from its first use on: a note key, a digit,
  // C / V or Z / X. Not before, and not for Shift alone (Shift-Tab, a Shift-click): a MIDI or
  // touch player has no use for it.
  let keysUsed = false;
  const showKeys = (): void => piano.setStatus(keysUsed ? keyboardStatusText(keyboard) : null);
  const keyboard = new ComputerKeyboard(
    send,
    () => {
      piano.setKeyLabels(keyboard.labelFor);
      showKeys();
    },
    undefined,
    undefined,
    () => {
      // A press that changes nothing (9 at loudness 9, Z at the lowest octave) still shows
      // the line: the player is asking what the keyboard is set to.
      if (keysUsed) return;
      keysUsed = true;
      showKeys();
    },
  );
  piano.setKeyLabels(keyboard.labelFor);
  attachComputerKeyboard(keyboard, window);

  let previous: MidiInputInfo[] = [];
  let seenConnected = false;
  const midi = new MidiInput(send, (s) => {
    // Say which keyboard came or went: the state line alone is easy to miss mid-piece.
    const now = namesOf(s);
    if (seenConnected) {
      for (const d of now) if (!previous.some((p) => p.id === d.id)) app.messages.show('info', `MIDI keyboard connected: ${d.name}`);
    }
    for (const d of previous) {
      if (!now.some((p) => p.id === d.id)) app.messages.show('warn', `MIDI keyboard disconnected: ${d.name}. Its notes were released.`);
    }
    if (s.kind === 'connected' || s.kind === 'no-devices') seenConnected = true;
    previous = now;
  });
  createMidiControl(app.bar.midiSlot, midi);

  app.onInput((e) => {
    if (e.source !== 'file') piano.showEvent(e); // file notes light the keys when heard, not when scheduled
    if (e.source === 'keys' || e.source === 'screen') sound.voice?.play(e);
  });
  piano.setSplit(app.currentSettings.split);
  app.onSettings((s) => piano.setSplit(s.split));

  return { midi, keyboard, piano };
}
