/**
 * The live inputs on the page (issue 3, items 1–4): Web MIDI, the computer keyboard and
 * the on-screen piano, each already normalised to PerformanceEvent at its edge, funnelled
 * into the app. Computer keys and on-screen keys make sound; MIDI keyboards make their own,
 * unless the player turns the app's piano on for one without speakers (midi-sound.ts).
 */
import type { PerformanceEvent } from '../midi/events.ts';
import { MidiInput, createMidiControl, type MidiInputInfo, type MidiState } from '../midi/webmidi.ts';
import type { App } from './app.ts';
import { ComputerKeyboard, attachComputerKeyboard, keyboardStatusText } from './keys.ts';
import { MidiSoundGate } from './midi-sound.ts';
import { Piano } from './piano.ts';
import { DEFAULT_PREFS, type Prefs } from './prefs.ts';
import type { Sound } from './sound.ts';

export interface LiveInputs {
  readonly midi: MidiInput;
  readonly keyboard: ComputerKeyboard;
  readonly piano: Piano;
}

function namesOf(s: MidiState): MidiInputInfo[] {
  return s.kind === 'connected' ? [...s.inputs] : [];
}

/** Where the inputs' choices are remembered between visits (PrefsStore). */
export interface InputPrefs {
  readonly prefs: Prefs;
  setKeyboard(baseNote: number, velocityLevel: number): void;
  setMidi(connected: boolean, input: string): void;
  setMidiSound(on: boolean): void;
}

const NO_PREFS: InputPrefs = { prefs: DEFAULT_PREFS, setKeyboard: () => {}, setMidi: () => {}, setMidiSound: () => {} };

/** The hint the first MIDI connection gives while the app's piano is off for it. */
export const MIDI_SOUND_HINT = 'MIDI keyboard connected. It plays its own sound here; if it has no speakers, tick Sound next to the MIDI status.';

export function attachLiveInputs(app: App, keysEl: HTMLElement, sound: Sound, store: InputPrefs = NO_PREFS): LiveInputs {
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
      store.setKeyboard(keyboard.baseNote, keyboard.velocityLevel);
    },
    store.prefs.keyboard.baseNote,
    store.prefs.keyboard.velocityLevel,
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

  const gate = new MidiSoundGate(store.prefs.midi.sound, () => sound.voice);
  const soundBox = midiSoundControl(app.bar.midiSlot, gate.enabled, (on) => {
    gate.setEnabled(on);
    store.setMidiSound(on);
  });
  // The hint is for a first connection ever: a returning player has seen it (or chosen).
  let hintDue = !store.prefs.midi.connected && !store.prefs.midi.sound;
  let previous: MidiInputInfo[] = [];
  let previousSelected = 'all';
  let seenConnected = false;
  const midi = new MidiInput(send, (s) => {
    soundBox.hidden = s.kind !== 'connected' && s.kind !== 'no-devices';
    if (s.kind === 'connected' && hintDue && !gate.enabled) {
      hintDue = false;
      app.messages.show('info', MIDI_SOUND_HINT);
    }
    // Say which keyboard came or went: the state line alone is easy to miss mid-piece.
    const now = namesOf(s);
    if (seenConnected) {
      for (const d of now) if (!previous.some((p) => p.id === d.id)) app.messages.show('info', `MIDI keyboard connected: ${d.name}`);
    }
    for (const d of previous) {
      if (!now.some((p) => p.id === d.id)) app.messages.show('warn', `MIDI keyboard disconnected: ${d.name}. Its notes were released.`);
    }
    // The input picked comes back: the others are not listened to again, which the player
    // would otherwise only find out when one of them stops making the puppet dance.
    const selected = s.kind === 'connected' ? s.selected : 'all';
    if (selected !== 'all' && previousSelected === 'all' && now.length > 1 && !previous.some((p) => p.id === selected)) {
      const back = now.find((d) => d.id === selected);
      if (back !== undefined) app.messages.show('info', `Listening to ${back.name} only again, as you picked; choose “All inputs” to play the others.`);
    }
    previousSelected = selected;
    previous = now;
    // Remembered: connected (and which input), or refused. A keyboard unplugged is still wanted.
    if (s.kind === 'connected' || s.kind === 'no-devices') {
      seenConnected = true;
      store.setMidi(true, midi.wanted);
    } else if (s.kind === 'denied' || s.kind === 'unsupported') store.setMidi(false, 'all');
  });
  createMidiControl(app.bar.midiSlot, midi);
  // The flood guard's drops are the MIDI decoder's, not the worker's: they get their own line.
  app.stats.addLine(() => {
    const k = midi.state.kind;
    if (k !== 'connected' && k !== 'no-devices') return null;
    const m = midi.stats;
    return `MIDI received ${m.received} · dropped by the flood guard ${m.dropped} · ignored ${m.ignored}`;
  });
  reconnect(midi, store);

  // Each source's keys as it played them (file notes light the keys when heard, not when scheduled).
  app.onPlayed((e) => {
    if (e.source !== 'file') piano.showEvent(e);
  });
  app.onInput((e) => {
    if (e.source === 'keys' || e.source === 'screen') sound.voice?.play(e);
    else if (e.source === 'midi') {
      gate.handle(e);
      // Past App's merge a release ends the key (or the pedal) for every live source, so it
      // reaches the voice even with the MIDI sound off: the MIDI keyboard letting go last of
      // a key the computer keys struck too must not leave it ringing.
      if (!gate.enabled && (e.kind === 'noteOff' || e.kind === 'allNotesOff' || (e.kind === 'pedal' && !e.down))) sound.voice?.play(e);
    }
  });
  // The marker shows the split the dance uses: the setting at once when it changes, then what
  // the worker reports, which moves with the hands while Follow the hands is on (dashed).
  // (With Follow the hands on, a change of another setting must not put the fixed split back.)
  piano.setSplit(app.currentSettings.split, app.currentSettings.followHands);
  app.onSettings((s) => {
    if (!s.followHands) piano.setSplit(s.split);
  });
  app.onSplit((note, tracked) => piano.setSplit(note, tracked));

  return { midi, keyboard, piano };
}

/**
 * "☐ Sound" beside the MIDI status: the app's piano for a MIDI keyboard without speakers.
 * Shown while MIDI is connected; `onChange` gets each change the player makes.
 */
function midiSoundControl(slot: HTMLElement, on: boolean, onChange: (on: boolean) => void): HTMLElement {
  const label = document.createElement('label');
  label.className = 'midi-sound';
  label.title = 'Play the piano sound for the MIDI keyboard too (for a keyboard without speakers)';
  const box = document.createElement('input');
  box.type = 'checkbox';
  box.id = 'midi-sound';
  box.checked = on;
  box.setAttribute('aria-label', 'Piano sound for the MIDI keyboard');
  box.addEventListener('change', () => onChange(box.checked));
  label.append(box, ' Sound');
  label.hidden = true;
  slot.append(label);
  return label;
}

/**
 * A MIDI keyboard connected on the last visit is connected again at once, where the browser
 * has already granted MIDI to the page (no prompt without a click), and the input picked then
 * is picked again when it is there.
 */
function reconnect(midi: MidiInput, store: InputPrefs): void {
  const last = store.prefs.midi;
  if (!last.connected) return;
  const perms = (globalThis as { navigator?: { permissions?: { query(d: { name: string }): Promise<{ state: string }> } } }).navigator?.permissions;
  if (perms === undefined) return;
  perms.query({ name: 'midi' }).then(
    (status) => {
      if (status.state !== 'granted') return;
      // The input picked then, now or as soon as it is plugged in (a choice made meanwhile is the user's).
      void midi.connect().then(() => {
        midi.prefer(last.input);
        store.setMidi(true, midi.wanted); // also while that input is away, which publishes nothing
      });
    },
    () => {}, // a browser that cannot say (Firefox): the user connects with the button
  );
}
