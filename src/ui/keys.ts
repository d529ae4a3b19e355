/**
 * The computer keyboard as a piano: two rows of letter keys, by physical position
 * (`KeyboardEvent.code`, so AZERTY and Dvorak players press the same places).
 *
 *   black:   W E   T Y U   O P
 *   white:  A S D F G H J K L ; '      = C D E F G A B C D E F
 *
 * Z / X: octave down / up.  C / V: softer / louder.  1–9: velocity level directly.
 * Shift (either) held: sustain pedal.
 *
 * `ComputerKeyboard` is the pure state machine (Node tests drive it with codes and
 * times); `attachComputerKeyboard` wires it to a window's key events, with the guards a
 * browser needs: nothing fires while typing in a form field, key repeat is ignored,
 * and everything is released when the window loses focus or the tab is hidden.
 */
import { noteOff, noteOn, type PerformanceEvent } from '../midi/events.ts';
import { saneStampMs } from '../midi/decode.ts';

export interface KeyBinding {
  readonly code: string;
  /** Semitones above the keyboard's base C. */
  readonly offset: number;
  /** What the key has printed on it (US layout), for hints on the on-screen piano. */
  readonly label: string;
}

export const KEY_LAYOUT: readonly KeyBinding[] = [
  { code: 'KeyA', offset: 0, label: 'A' },
  { code: 'KeyW', offset: 1, label: 'W' },
  { code: 'KeyS', offset: 2, label: 'S' },
  { code: 'KeyE', offset: 3, label: 'E' },
  { code: 'KeyD', offset: 4, label: 'D' },
  { code: 'KeyF', offset: 5, label: 'F' },
  { code: 'KeyT', offset: 6, label: 'T' },
  { code: 'KeyG', offset: 7, label: 'G' },
  { code: 'KeyY', offset: 8, label: 'Y' },
  { code: 'KeyH', offset: 9, label: 'H' },
  { code: 'KeyU', offset: 10, label: 'U' },
  { code: 'KeyJ', offset: 11, label: 'J' },
  { code: 'KeyK', offset: 12, label: 'K' },
  { code: 'KeyO', offset: 13, label: 'O' },
  { code: 'KeyL', offset: 14, label: 'L' },
  { code: 'KeyP', offset: 15, label: 'P' },
  { code: 'Semicolon', offset: 16, label: ';' },
  { code: 'Quote', offset: 17, label: "'" },
];

const OFFSET_BY_CODE = new Map<string, number>(KEY_LAYOUT.map((k) => [k.code, k.offset]));
const LABEL_BY_OFFSET: readonly string[] = KEY_LAYOUT.map((k) => k.label);

/** The A key plays middle C at first. */
export const DEFAULT_BASE_NOTE = 60;
/**
 * Octave bounds of the base C: C1 … C6, so every key of the rows (base … base + 17) is on an
 * 88-key piano (A0–C8): from C7 the row ran to F8, and most of it was above the piano and
 * off the on-screen one, silent to the eye.
 */
export const MIN_BASE_NOTE = 24;
export const MAX_BASE_NOTE = 84;
/** Velocity levels for the digits 1–9 (and the C / V steps): round(127 · n / 9). */
export const VELOCITY_LEVELS: readonly number[] = [14, 28, 42, 56, 71, 85, 99, 113, 127];
/** Level 7 (velocity 99): a firm mezzo-forte, lively enough to make the puppet move. */
export const DEFAULT_VELOCITY_LEVEL = 7;

/**
 * What the on-screen piano says about the computer keyboard once it is played: its loudness
 * (1–9, set with the digits or C / V) and the sustain pedal (Shift), which nothing else shows.
 */
export function keyboardStatusText(s: Pick<KeyboardSettings, 'velocityLevel' | 'pedalDown'>): string {
  return `Loudness ${s.velocityLevel} of ${VELOCITY_LEVELS.length}${s.pedalDown ? ' · Pedal down' : ''}`;
}

/** The note a code plays with the base C at `baseNote`, or null for a non-note key. */
export function noteForCode(code: string, baseNote: number): number | null {
  const off = OFFSET_BY_CODE.get(code);
  if (off === undefined) return null;
  const n = baseNote + off;
  return n >= 0 && n <= 127 ? n : null;
}

/** The key label that plays `note` with the base C at `baseNote`, or null. */
export function keyLabelForNote(note: number, baseNote: number): string | null {
  const off = note - baseNote;
  return off >= 0 && off < LABEL_BY_OFFSET.length ? LABEL_BY_OFFSET[off] : null;
}

/** The base C one octave down (-1) or up (+1), within the bounds. */
export function shiftBase(baseNote: number, direction: -1 | 1): number {
  const b = baseNote + 12 * direction;
  return b < MIN_BASE_NOTE ? MIN_BASE_NOTE : b > MAX_BASE_NOTE ? MAX_BASE_NOTE : b;
}

/** The velocity level one step softer (-1) or louder (+1), within 1–9. */
export function stepVelocityLevel(level: number, direction: -1 | 1): number {
  const l = level + direction;
  return l < 1 ? 1 : l > VELOCITY_LEVELS.length ? VELOCITY_LEVELS.length : l;
}

/** The few members of an event target the typing guard reads. */
export interface TypingTargetLike {
  readonly tagName?: string;
  readonly type?: string;
  readonly isContentEditable?: boolean;
  readonly readOnly?: boolean;
}

/** Inputs that take no typed text: letter keys pressed on them do nothing there. */
const NON_TEXT_INPUTS = new Set(['button', 'checkbox', 'radio', 'range', 'reset', 'submit', 'color', 'file', 'image']);

/**
 * True when a key press on `target` is the user typing (text inputs, textareas, selects,
 * contenteditable), so it must not play. A focused button, checkbox or slider does not
 * take letters, so the keys still play there.
 */
export function isTypingTarget(target: TypingTargetLike | null | undefined): boolean {
  if (target === null || target === undefined) return false;
  if (target.isContentEditable === true) return true;
  const tag = typeof target.tagName === 'string' ? target.tagName.toUpperCase() : '';
  if (tag === 'TEXTAREA' || tag === 'SELECT') return true;
  if (tag === 'INPUT') {
    const type = typeof target.type === 'string' ? target.type.toLowerCase() : 'text';
    return !NON_TEXT_INPUTS.has(type);
  }
  return false;
}

export interface KeyFlags {
  readonly repeat?: boolean;
  readonly ctrlKey?: boolean;
  readonly metaKey?: boolean;
  readonly altKey?: boolean;
}

/** What a key press other than Shift was for (see ComputerKeyboard's onUse). */
export type KeyboardUse = 'note' | 'octave' | 'loudness';

export interface KeyboardSettings {
  readonly baseNote: number;
  readonly velocityLevel: number;
  readonly velocity: number;
  readonly pedalDown: boolean;
}

/**
 * The pure core: codes and times in, PerformanceEvents out. A key plays the note it
 * was pressed with until it is released, whatever octave changes in between.
 */
export class ComputerKeyboard {
  private base: number;
  private level: number;
  private readonly held = new Map<string, number>();
  private readonly shifts = new Set<string>();
  private pedal = false;

  constructor(
    private readonly onEvent: (e: PerformanceEvent) => void,
    private readonly onChange: (s: KeyboardSettings) => void = () => {},
    baseNote = DEFAULT_BASE_NOTE,
    velocityLevel = DEFAULT_VELOCITY_LEVEL,
    /** Every press of one of our keys other than Shift, changed anything or not (9 at loudness 9). */
    private readonly onUse: (what: KeyboardUse) => void = () => {},
  ) {
    this.base = Math.min(MAX_BASE_NOTE, Math.max(MIN_BASE_NOTE, 12 * Math.round(baseNote / 12)));
    this.level = Math.min(VELOCITY_LEVELS.length, Math.max(1, Math.round(velocityLevel)));
  }

  get baseNote(): number {
    return this.base;
  }
  get velocityLevel(): number {
    return this.level;
  }
  get velocity(): number {
    return VELOCITY_LEVELS[this.level - 1];
  }
  get pedalDown(): boolean {
    return this.pedal;
  }
  get settings(): KeyboardSettings {
    return { baseNote: this.base, velocityLevel: this.level, velocity: this.velocity, pedalDown: this.pedal };
  }
  /** Notes the keys are holding down now. */
  get heldNotes(): number[] {
    return [...this.held.values()];
  }

  /** Label of the key that plays `note` now (for the on-screen piano's hints). */
  readonly labelFor = (note: number): string | null => keyLabelForNote(note, this.base);

  /**
   * A key went down at `time` (seconds, page clock). Returns true when the key is ours
   * (the caller then prevents the browser's default, e.g. Firefox's quick find on ').
   */
  keyDown(code: string, time: number, flags: KeyFlags = {}): boolean {
    if (code === 'MetaLeft' || code === 'MetaRight') {
      // macOS sends no keyup for keys released while ⌘ is down: let go of them now.
      this.releaseAll(time);
      return false;
    }
    if (flags.ctrlKey === true || flags.metaKey === true || flags.altKey === true) return false;
    if (code === 'ShiftLeft' || code === 'ShiftRight') {
      this.shifts.add(code);
      if (!this.pedal) {
        this.pedal = true;
        this.onEvent({ kind: 'pedal', time, down: true, channel: 0, source: 'keys' });
        this.changed();
      }
      return false; // Shift stays Shift for the browser
    }
    const note = noteForCode(code, this.base);
    if (note !== null) {
      // Repeat flags are unreliable on some systems: a key already down never restrikes.
      if (flags.repeat === true || this.held.has(code)) return true;
      this.held.set(code, note);
      this.onUse('note');
      // After an octave change two keys can play one note: a restrike, then one release.
      this.onEvent(noteOn(time, note, this.velocity, 'keys'));
      return true;
    }
    if (flags.repeat === true) return isControlCode(code);
    switch (code) {
      case 'KeyZ':
        this.onUse('octave');
        return this.setBase(shiftBase(this.base, -1));
      case 'KeyX':
        this.onUse('octave');
        return this.setBase(shiftBase(this.base, 1));
      case 'KeyC':
        this.onUse('loudness');
        return this.setLevel(stepVelocityLevel(this.level, -1));
      case 'KeyV':
        this.onUse('loudness');
        return this.setLevel(stepVelocityLevel(this.level, 1));
      default: {
        const digit = digitOf(code);
        if (digit === 0) return false;
        this.onUse('loudness');
        return this.setLevel(digit);
      }
    }
  }

  /** A key came up at `time`. Handled whatever has focus now, so nothing sticks. */
  keyUp(code: string, time: number): boolean {
    if (code === 'ShiftLeft' || code === 'ShiftRight') {
      this.shifts.delete(code);
      if (this.pedal && this.shifts.size === 0) {
        this.pedal = false;
        this.onEvent({ kind: 'pedal', time, down: false, channel: 0, source: 'keys' });
        this.changed();
      }
      return false;
    }
    const note = this.held.get(code);
    if (note === undefined) return OFFSET_BY_CODE.has(code);
    this.held.delete(code);
    if (!this.isHeld(note)) this.onEvent(noteOff(time, note, 'keys'));
    return true;
  }

  /** Window blur, hidden tab, ⌘: every held key up, pedal up. */
  releaseAll(time: number): void {
    for (const [code, note] of [...this.held]) {
      this.held.delete(code);
      if (!this.isHeld(note)) this.onEvent(noteOff(time, note, 'keys'));
    }
    this.shifts.clear();
    if (this.pedal) {
      this.pedal = false;
      this.onEvent({ kind: 'pedal', time, down: false, channel: 0, source: 'keys' });
      this.changed();
    }
  }

  setBaseNote(baseNote: number): void {
    this.setBase(Math.min(MAX_BASE_NOTE, Math.max(MIN_BASE_NOTE, 12 * Math.round(baseNote / 12))));
  }

  setVelocityLevel(level: number): void {
    this.setLevel(Math.min(VELOCITY_LEVELS.length, Math.max(1, Math.round(level))));
  }

  private isHeld(note: number): boolean {
    for (const n of this.held.values()) if (n === note) return true;
    return false;
  }

  private setBase(b: number): boolean {
    if (b !== this.base) {
      this.base = b;
      this.changed();
    }
    return true;
  }

  private setLevel(l: number): boolean {
    if (l !== this.level) {
      this.level = l;
      this.changed();
    }
    return true;
  }

  private changed(): void {
    this.onChange(this.settings);
  }
}

function digitOf(code: string): number {
  if (code.length === 6 && code.startsWith('Digit')) {
    const d = code.charCodeAt(5) - 48;
    return d >= 1 && d <= 9 ? d : 0;
  }
  return 0;
}

function isControlCode(code: string): boolean {
  return code === 'KeyZ' || code === 'KeyX' || code === 'KeyC' || code === 'KeyV' || digitOf(code) > 0;
}

/**
 * Play `keyboard` from the key events of `win` (normally `window`). Returns a function
 * that detaches the listeners (and releases every key).
 */
export function attachComputerKeyboard(keyboard: ComputerKeyboard, win: Window = window): () => void {
  const nowMs = (): number => performance.now();
  const timeOf = (e: Event): number => saneStampMs(e.timeStamp, nowMs()) / 1000;
  const onDown = (ev: Event): void => {
    const e = ev as KeyboardEvent;
    if (e.defaultPrevented || e.isComposing) return;
    if (isTypingTarget(e.target as TypingTargetLike | null)) return;
    const mine = keyboard.keyDown(e.code, timeOf(e), e);
    if (mine) e.preventDefault();
  };
  const onUp = (ev: Event): void => {
    const e = ev as KeyboardEvent;
    if (keyboard.keyUp(e.code, timeOf(e)) && !isTypingTarget(e.target as TypingTargetLike | null)) e.preventDefault();
  };
  const onBlur = (): void => keyboard.releaseAll(nowMs() / 1000);
  const onVisibility = (): void => {
    if (win.document.visibilityState === 'hidden') keyboard.releaseAll(nowMs() / 1000);
  };
  win.addEventListener('keydown', onDown);
  win.addEventListener('keyup', onUp);
  win.addEventListener('blur', onBlur);
  win.document.addEventListener('visibilitychange', onVisibility);
  return () => {
    win.removeEventListener('keydown', onDown);
    win.removeEventListener('keyup', onUp);
    win.removeEventListener('blur', onBlur);
    win.document.removeEventListener('visibilitychange', onVisibility);
    keyboard.releaseAll(nowMs() / 1000);
  };
}
