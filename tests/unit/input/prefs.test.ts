import { describe, expect, it } from 'vitest';
import type { StorageLike } from '../../../src/lesson/take-store.ts';
import { DEFAULT_SETTINGS } from '../../../src/sim/settings.ts';
import { DEFAULT_BASE_NOTE, DEFAULT_VELOCITY_LEVEL } from '../../../src/ui/keys.ts';
import { DEFAULT_PREFS, parsePrefs, PREFS_KEY, PrefsStore } from '../../../src/ui/prefs.ts';

function memory(): StorageLike & { map: Map<string, string> } {
  const map = new Map<string, string>();
  return { map, getItem: (k) => map.get(k) ?? null, setItem: (k, v) => void map.set(k, v), removeItem: (k) => void map.delete(k) };
}

describe('what the app remembers between visits', () => {
  it('gives back the settings, keyboard and MIDI choice it stored, on the next visit', () => {
    const storage = memory();
    const a = new PrefsStore(storage);
    expect(a.prefs).toEqual(DEFAULT_PREFS);
    a.setSettings({ ...DEFAULT_SETTINGS, build: 'male', stiffness: 1, settle: 0 });
    a.setKeyboard(72, 3);
    a.setMidi(true, 'piano-b');
    a.setMidiSound(true);
    const b = new PrefsStore(storage);
    expect(b.prefs.settings).toEqual({ ...DEFAULT_SETTINGS, build: 'male', stiffness: 1, settle: 0 });
    expect(b.prefs.keyboard).toEqual({ baseNote: 72, velocityLevel: 3 });
    expect(b.prefs.midi).toEqual({ connected: true, input: 'piano-b', sound: true });
  });

  it('reads a damaged or hand-edited entry as defaults, field by field', () => {
    expect(parsePrefs('{not json')).toEqual(DEFAULT_PREFS);
    expect(parsePrefs('42')).toEqual(DEFAULT_PREFS);
    const p = parsePrefs(JSON.stringify({ settings: { build: 'robot', stiffness: 0.2, split: 'x' }, keyboard: { baseNote: 61, velocityLevel: 12 }, midi: { connected: 'yes', input: 7, sound: 1 } }));
    expect(p.settings.build, 'an unknown build').toBe(DEFAULT_SETTINGS.build);
    expect(p.settings.stiffness, 'a good value next to bad ones is kept').toBe(0.2);
    expect(p.settings.split).toBe(DEFAULT_SETTINGS.split);
    expect(p.keyboard, 'an octave must start on a C, a loudness be 1–9').toEqual({ baseNote: DEFAULT_BASE_NOTE, velocityLevel: DEFAULT_VELOCITY_LEVEL });
    expect(p.midi, 'only true turns the sound on').toEqual({ connected: false, input: 'all', sound: false });
    expect(parsePrefs(JSON.stringify({ keyboard: { baseNote: 120 } })).keyboard.baseNote, 'past C7').toBe(DEFAULT_BASE_NOTE);
  });

  it('remembers nothing, and never throws, where the browser refuses storage', () => {
    const refusing: StorageLike = {
      getItem: () => {
        throw new Error('SecurityError');
      },
      setItem: () => {
        throw new Error('QuotaExceededError');
      },
      removeItem: () => {},
    };
    const s = new PrefsStore(refusing);
    expect(s.prefs).toEqual(DEFAULT_PREFS);
    s.setKeyboard(48, 5);
    expect(s.prefs.keyboard, 'kept for this visit').toEqual({ baseNote: 48, velocityLevel: 5 });
    expect(new PrefsStore(undefined).prefs).toEqual(DEFAULT_PREFS);
  });

  it('keeps the MIDI sound choice when the connection or the input changes, and the other way round', () => {
    const storage = memory();
    const a = new PrefsStore(storage);
    a.setMidiSound(true);
    a.setMidi(true, 'piano-b');
    a.setMidi(false, 'all');
    expect(new PrefsStore(storage).prefs.midi, 'a refused connection does not forget the sound').toEqual({ connected: false, input: 'all', sound: true });
    a.setMidi(true, 'piano-c');
    a.setMidiSound(false);
    expect(new PrefsStore(storage).prefs.midi).toEqual({ connected: true, input: 'piano-c', sound: false });
  });

  it('writes one entry under its versioned key', () => {
    const storage = memory();
    new PrefsStore(storage).setMidi(true, 'all');
    expect([...storage.map.keys()]).toEqual([PREFS_KEY]);
  });
});
