/**
 * The piano sound for a MIDI keyboard, off by default. A digital piano makes its own sound,
 * and doubling it through the browser (tens of ms later, through other speakers) would blur
 * every note; but a controller without speakers (most small USB keyboards) is silent, so the
 * player can turn the app's piano on for it, next to the MIDI status. The choice is remembered
 * (prefs.ts).
 *
 * The gate keeps what the MIDI keyboard is holding in the shared voice (keys and pedal), so
 * turning the sound off mid-chord releases exactly those notes and leaves the computer
 * keyboard's or the on-screen piano's notes sounding.
 */
import type { PerformanceEvent } from '../midi/events.ts';

/** What the gate drives: the page's PianoVoice, or nothing before the first gesture. */
export interface VoiceLike {
  play(e: PerformanceEvent): void;
  noteOff(note: number): void;
  setPedal(down: boolean): void;
}

export class MidiSoundGate {
  private on: boolean;
  /** Per key: struck by the MIDI keyboard and not yet released in the voice. */
  private readonly held = new Uint8Array(128);
  private pedalDown = false;

  constructor(
    on: boolean,
    private readonly voice: () => VoiceLike | null,
  ) {
    this.on = on;
  }

  get enabled(): boolean {
    return this.on;
  }

  /** One MIDI event: played while the sound is on; the rest are ignored. */
  handle(e: PerformanceEvent): void {
    if (!this.on || e.source !== 'midi') return;
    const v = this.voice();
    if (v === null) return;
    v.play(e);
    if (e.kind === 'noteOn') this.held[e.note] = 1;
    else if (e.kind === 'noteOff') this.held[e.note] = 0;
    else if (e.kind === 'pedal') this.pedalDown = e.down;
    else {
      this.held.fill(0);
      this.pedalDown = false;
    }
  }

  /** Turns the sound on or off; off releases what the MIDI keyboard was sounding. */
  setEnabled(on: boolean): void {
    if (on === this.on) return;
    this.on = on;
    if (on) return;
    const v = this.voice();
    for (let n = 0; n < 128; n++) {
      if (this.held[n] === 0) continue;
      this.held[n] = 0;
      v?.noteOff(n);
    }
    if (this.pedalDown) v?.setPedal(false);
    this.pedalDown = false;
  }
}
