/**
 * What the app remembers between visits (localStorage, one key): the dance settings the
 * user last chose, the computer keyboard's octave and loudness, and whether a MIDI keyboard
 * was connected, which input was picked and whether the app's piano sounds for it. A daily
 * player should not set the puppet up again at every reload.
 *
 * What a share link brings is applied for that visit and not stored (a student opening the
 * teacher's link keeps their own puppet for the next visit), until the user changes a setting
 * themselves: then the settings they see are stored. Read through sanitizeSettings and range
 * checks, so a damaged or hand-edited entry gives defaults, never a broken page; a browser that
 * refuses storage (a sandboxed frame, storage off, a full quota) just remembers nothing.
 */
import { parseJsonRecord, type StorageLike } from '../lesson/take-store.ts';
import { DEFAULT_SETTINGS, sanitizeSettings, type DanceSettings } from '../sim/settings.ts';
import { DEFAULT_BASE_NOTE, DEFAULT_VELOCITY_LEVEL, MAX_BASE_NOTE, MIN_BASE_NOTE, VELOCITY_LEVELS } from './keys.ts';

export const PREFS_KEY = 'ayatsuri.prefs.v1';

export interface Prefs {
  readonly settings: DanceSettings;
  readonly keyboard: { readonly baseNote: number; readonly velocityLevel: number };
  /**
   * A MIDI keyboard was connected on the last visit, the input picked then ('all' or an id),
   * and whether the app's piano sounds for it (midi-sound.ts).
   */
  readonly midi: { readonly connected: boolean; readonly input: string; readonly sound: boolean };
}

export const DEFAULT_PREFS: Prefs = {
  settings: DEFAULT_SETTINGS,
  keyboard: { baseNote: DEFAULT_BASE_NOTE, velocityLevel: DEFAULT_VELOCITY_LEVEL },
  midi: { connected: false, input: 'all', sound: false },
};

/** The prefs stored in `text` (null: none), every field checked; defaults for what is missing or wrong. */
export function parsePrefs(text: string | null): Prefs {
  const o = text === null ? null : parseJsonRecord(text);
  if (o === null) return DEFAULT_PREFS;
  const settings = sanitizeSettings(o.settings, DEFAULT_SETTINGS).settings;
  const k = recordOf(o.keyboard);
  const base = k.baseNote;
  const level = k.velocityLevel;
  const keyboard = {
    baseNote: typeof base === 'number' && Number.isInteger(base) && base % 12 === 0 && base >= MIN_BASE_NOTE && base <= MAX_BASE_NOTE ? base : DEFAULT_BASE_NOTE,
    velocityLevel: typeof level === 'number' && Number.isInteger(level) && level >= 1 && level <= VELOCITY_LEVELS.length ? level : DEFAULT_VELOCITY_LEVEL,
  };
  const m = recordOf(o.midi);
  const input = typeof m.input === 'string' && m.input.length > 0 && m.input.length <= 256 ? m.input : 'all';
  return { settings, keyboard, midi: { connected: m.connected === true, input, sound: m.sound === true } };
}

/** A nested object's fields, or none. */
function recordOf(x: unknown): Record<string, unknown> {
  return typeof x === 'object' && x !== null ? (x as Record<string, unknown>) : {};
}

/** Reads the prefs once, and writes them back as parts change. Never throws. */
export class PrefsStore {
  private current: Prefs;
  /** `current` as it is written: a change that changes nothing writes nothing. */
  private currentText: string;

  constructor(private readonly storage: StorageLike | undefined) {
    let text: string | null = null;
    try {
      text = storage?.getItem(PREFS_KEY) ?? null;
    } catch {
      text = null;
    }
    this.current = parsePrefs(text);
    this.currentText = JSON.stringify(this.current);
  }

  get prefs(): Prefs {
    return this.current;
  }

  setSettings(settings: DanceSettings): void {
    this.write({ ...this.current, settings });
  }

  setKeyboard(baseNote: number, velocityLevel: number): void {
    this.write({ ...this.current, keyboard: { baseNote, velocityLevel } });
  }

  setMidi(connected: boolean, input: string): void {
    this.write({ ...this.current, midi: { ...this.current.midi, connected, input } });
  }

  setMidiSound(sound: boolean): void {
    this.write({ ...this.current, midi: { ...this.current.midi, sound } });
  }

  private write(next: Prefs): void {
    const text = JSON.stringify(next);
    if (text === this.currentText) return;
    this.current = next;
    this.currentText = text;
    try {
      this.storage?.setItem(PREFS_KEY, text);
    } catch {
      // Refused or full: remembered for this visit only.
    }
  }
}

/** localStorage, or nothing where the browser refuses it (a sandboxed frame, storage switched off). */
export function pageStorage(): StorageLike | undefined {
  try {
    return window.localStorage ?? undefined;
  } catch {
    return undefined;
  }
}
