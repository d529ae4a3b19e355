import { describe, expect, it } from 'vitest';
import {
  ComputerKeyboard,
  DEFAULT_BASE_NOTE,
  DEFAULT_VELOCITY_LEVEL,
  isTypingTarget,
  keyboardStatusText,
  keyLabelForNote,
  MAX_BASE_NOTE,
  MIN_BASE_NOTE,
  noteForCode,
  VELOCITY_LEVELS,
  type KeyboardSettings,
} from '../../../src/ui/keys.ts';
import type { PerformanceEvent } from '../../../src/midi/events.ts';

function keyboard(): { kb: ComputerKeyboard; events: PerformanceEvent[]; changes: KeyboardSettings[] } {
  const events: PerformanceEvent[] = [];
  const changes: KeyboardSettings[] = [];
  const kb = new ComputerKeyboard((e) => events.push(e), (s) => changes.push(s));
  return { kb, events, changes };
}

const notesOf = (events: PerformanceEvent[], kind: 'noteOn' | 'noteOff'): number[] =>
  events.flatMap((e) => (e.kind === kind ? [e.note] : []));

describe('computer keyboard layout', () => {
  it('plays C D E F G A B C D E F on the home row from middle C', () => {
    const row = ['KeyA', 'KeyS', 'KeyD', 'KeyF', 'KeyG', 'KeyH', 'KeyJ', 'KeyK', 'KeyL', 'Semicolon', 'Quote'];
    expect(row.map((c) => noteForCode(c, DEFAULT_BASE_NOTE))).toEqual([60, 62, 64, 65, 67, 69, 71, 72, 74, 76, 77]);
  });

  it('plays the sharps on the row above, where a piano puts its black keys', () => {
    const row = ['KeyW', 'KeyE', 'KeyT', 'KeyY', 'KeyU', 'KeyO', 'KeyP'];
    expect(row.map((c) => noteForCode(c, 48))).toEqual([49, 51, 54, 56, 58, 61, 63]);
  });

  it('plays nothing on keys outside the two rows', () => {
    for (const c of ['KeyQ', 'KeyR', 'KeyI', 'KeyZ', 'Space', 'Enter', 'Digit1', 'BracketLeft']) expect(noteForCode(c, 60)).toBeNull();
  });

  it('labels the keys of the current octave for the on-screen piano', () => {
    expect(keyLabelForNote(60, 60)).toBe('A');
    expect(keyLabelForNote(61, 60)).toBe('W');
    expect(keyLabelForNote(77, 60)).toBe("'");
    expect(keyLabelForNote(59, 60)).toBeNull();
    expect(keyLabelForNote(78, 60)).toBeNull();
    const { kb } = keyboard();
    kb.keyDown('KeyX', 0);
    expect(kb.labelFor(72)).toBe('A');
    expect(kb.labelFor(60)).toBeNull();
  });
});

describe('ComputerKeyboard', () => {
  it('strikes on key down and releases on key up at the given times', () => {
    const { kb, events } = keyboard();
    expect(kb.keyDown('KeyA', 1.25)).toBe(true);
    expect(kb.keyUp('KeyA', 1.75)).toBe(true);
    expect(events).toEqual([
      expect.objectContaining({ kind: 'noteOn', note: 60, time: 1.25, source: 'keys', rawVelocity: VELOCITY_LEVELS[6] }),
      expect.objectContaining({ kind: 'noteOff', note: 60, time: 1.75, source: 'keys', hasReleaseVelocity: false }),
    ]);
  });

  it('ignores key repeat while a key is held', () => {
    const { kb, events } = keyboard();
    kb.keyDown('KeyA', 0);
    kb.keyDown('KeyA', 0.5, { repeat: true });
    kb.keyDown('KeyA', 0.6); // a system that forgets the repeat flag
    kb.keyUp('KeyA', 1);
    expect(events.map((e) => e.kind)).toEqual(['noteOn', 'noteOff']);
  });

  it('shifts octaves with Z and X, within C1 and C6, so every key of the rows is on an 88-key piano', () => {
    const { kb, changes, events } = keyboard();
    for (let i = 0; i < 10; i++) kb.keyDown('KeyZ', 0);
    expect(kb.baseNote).toBe(MIN_BASE_NOTE);
    for (let i = 0; i < 10; i++) kb.keyDown('KeyX', 0);
    expect(kb.baseNote).toBe(MAX_BASE_NOTE);
    // One change per real step: 3 down and 5 up.
    expect(changes.map((c) => c.baseNote)).toEqual([48, 36, 24, 36, 48, 60, 72, 84]);
    // The row's last key (') at the top octave is still on the piano (C8 = 108).
    kb.keyDown('Quote', 1);
    const top = events.at(-1)!;
    expect(top.kind === 'noteOn' && top.note).toBe(101);
  });

  it('releases the note a key struck, even after the octave changed under it', () => {
    const { kb, events } = keyboard();
    kb.keyDown('KeyA', 0);
    kb.keyDown('KeyX', 0.1);
    kb.keyDown('KeyS', 0.2);
    kb.keyUp('KeyA', 0.3);
    kb.keyUp('KeyS', 0.4);
    expect(notesOf(events, 'noteOn')).toEqual([60, 74]);
    expect(notesOf(events, 'noteOff')).toEqual([60, 74]);
  });

  it('sends one note-off when two keys hold the same note after an octave change', () => {
    const { kb, events } = keyboard();
    kb.keyDown('KeyK', 0); // C5
    kb.keyDown('KeyX', 0);
    kb.keyDown('KeyA', 0.1); // C5 again: a restrike
    kb.keyUp('KeyK', 0.2);
    expect(notesOf(events, 'noteOff')).toEqual([]);
    kb.keyUp('KeyA', 0.3);
    expect(notesOf(events, 'noteOn')).toEqual([72, 72]);
    expect(notesOf(events, 'noteOff')).toEqual([72]);
  });

  it('steps the velocity with C and V, and sets it with the digits 1–9', () => {
    const { kb, events } = keyboard();
    kb.keyDown('KeyC', 0);
    expect(kb.velocity).toBe(VELOCITY_LEVELS[5]);
    for (let i = 0; i < 20; i++) kb.keyDown('KeyV', 0);
    expect(kb.velocity).toBe(127);
    for (let i = 0; i < 20; i++) kb.keyDown('KeyC', 0);
    expect(kb.velocityLevel).toBe(1);
    kb.keyDown('Digit3', 0);
    kb.keyDown('KeyA', 0);
    expect(events[0]).toMatchObject({ kind: 'noteOn', rawVelocity: VELOCITY_LEVELS[2] });
    kb.keyDown('Digit9', 0);
    kb.keyDown('KeyS', 0);
    expect(events[1]).toMatchObject({ kind: 'noteOn', rawVelocity: 127 });
    // Velocity levels rise strictly from soft to full.
    for (let i = 1; i < VELOCITY_LEVELS.length; i++) expect(VELOCITY_LEVELS[i]).toBeGreaterThan(VELOCITY_LEVELS[i - 1]);
  });

  it('reports every press of its keys as a use, even one that changes nothing, but not Shift', () => {
    const uses: string[] = [];
    const changes: KeyboardSettings[] = [];
    const kb = new ComputerKeyboard(() => {}, (s) => changes.push(s), DEFAULT_BASE_NOTE, 9, (what) => uses.push(what));
    kb.keyDown('ShiftLeft', 0);
    kb.keyUp('ShiftLeft', 0.1);
    expect(uses, 'Shift is the pedal, not a question about the keyboard').toEqual([]);
    kb.keyDown('Digit9', 0.2); // already at 9: nothing changes, the press still counts
    kb.keyDown('KeyV', 0.3); // at the top already
    for (let i = 0; i < 4; i++) kb.keyDown('KeyZ', 0.4); // the fourth is past C1
    kb.keyDown('KeyA', 0.5);
    kb.keyDown('KeyA', 0.6, { repeat: true }); // a held key's repeats are not presses
    kb.keyDown('KeyQ', 0.7); // not one of ours
    expect(uses).toEqual(['loudness', 'loudness', 'octave', 'octave', 'octave', 'octave', 'note']);
    // Changes stay one per real step: the pedal down and up, then three octaves down.
    expect(changes.map((c) => c.baseNote)).toEqual([60, 60, 48, 36, 24]);
  });

  it('holds the sustain pedal while either Shift is down', () => {
    const { kb, events } = keyboard();
    kb.keyDown('ShiftLeft', 1);
    kb.keyDown('ShiftRight', 1.1);
    kb.keyDown('ShiftLeft', 1.2, { repeat: true });
    kb.keyUp('ShiftLeft', 1.3);
    expect(kb.pedalDown).toBe(true);
    kb.keyUp('ShiftRight', 1.4);
    expect(events).toEqual([
      { kind: 'pedal', time: 1, down: true, channel: 0, source: 'keys' },
      { kind: 'pedal', time: 1.4, down: false, channel: 0, source: 'keys' },
    ]);
  });

  it('leaves browser shortcuts alone (Ctrl, Alt, ⌘)', () => {
    const { kb, events } = keyboard();
    expect(kb.keyDown('KeyS', 0, { ctrlKey: true })).toBe(false);
    expect(kb.keyDown('KeyA', 0, { metaKey: true })).toBe(false);
    expect(kb.keyDown('KeyD', 0, { altKey: true })).toBe(false);
    expect(events).toHaveLength(0);
  });

  it('lets go of every key when ⌘ goes down (macOS drops their keyups)', () => {
    const { kb, events } = keyboard();
    kb.keyDown('KeyA', 0);
    kb.keyDown('MetaLeft', 0.5);
    expect(notesOf(events, 'noteOff')).toEqual([60]);
    kb.keyUp('KeyA', 0.6);
    expect(notesOf(events, 'noteOff')).toEqual([60]);
  });

  it('releases every key and the pedal at once (window blur)', () => {
    const { kb, events } = keyboard();
    kb.keyDown('ShiftLeft', 0);
    kb.keyDown('KeyA', 0);
    kb.keyDown('KeyD', 0);
    kb.keyDown('KeyG', 0);
    events.length = 0;
    kb.releaseAll(2);
    expect(events.map((e) => `${e.kind}:${'note' in e ? e.note : ''}@${e.time}`)).toEqual([
      'noteOff:60@2',
      'noteOff:64@2',
      'noteOff:67@2',
      'pedal:@2',
    ]);
    expect(kb.heldNotes).toEqual([]);
    kb.keyUp('KeyA', 3);
    expect(events).toHaveLength(4);
  });
});

describe('isTypingTarget (keys do not play while typing in a form)', () => {
  it('guards text inputs, textareas, selects and editable content', () => {
    expect(isTypingTarget({ tagName: 'INPUT', type: 'text' })).toBe(true);
    expect(isTypingTarget({ tagName: 'INPUT' })).toBe(true);
    expect(isTypingTarget({ tagName: 'input', type: 'search' })).toBe(true);
    expect(isTypingTarget({ tagName: 'INPUT', type: 'number' })).toBe(true);
    expect(isTypingTarget({ tagName: 'TEXTAREA' })).toBe(true);
    expect(isTypingTarget({ tagName: 'SELECT' })).toBe(true);
    expect(isTypingTarget({ tagName: 'DIV', isContentEditable: true })).toBe(true);
  });

  it('lets the keys play on buttons, checkboxes, sliders and the page itself', () => {
    expect(isTypingTarget({ tagName: 'BUTTON' })).toBe(false);
    expect(isTypingTarget({ tagName: 'INPUT', type: 'checkbox' })).toBe(false);
    expect(isTypingTarget({ tagName: 'INPUT', type: 'range' })).toBe(false);
    expect(isTypingTarget({ tagName: 'BODY', isContentEditable: false })).toBe(false);
    expect(isTypingTarget({})).toBe(false);
    expect(isTypingTarget(null)).toBe(false);
  });
});

describe('what the on-screen piano says about the computer keyboard', () => {
  it('follows the loudness keys and the Shift pedal as they are pressed', () => {
    const kb = new ComputerKeyboard(() => {});
    expect(keyboardStatusText(kb)).toBe(`Loudness ${DEFAULT_VELOCITY_LEVEL} of 9`);
    kb.keyDown('Digit3', 0);
    expect(keyboardStatusText(kb)).toBe('Loudness 3 of 9');
    kb.keyDown('KeyV', 0.1);
    kb.keyDown('ShiftLeft', 0.2);
    expect(keyboardStatusText(kb)).toBe('Loudness 4 of 9 · Pedal down');
    kb.keyUp('ShiftLeft', 0.3);
    expect(keyboardStatusText(kb)).toBe('Loudness 4 of 9');
  });
});
