/**
 * Several MIDI keyboards into one performance (and, in App, the live sources: computer keys,
 * on-screen piano and MIDI, each one holder). Each device's decoder speaks for itself, but
 * the dance and the sound know a key by its pitch alone: when two keyboards hold F4 and one
 * lets go, F4 must still sound (and its limb stay up) until the other lets go too. So a key
 * is released when the last device holding it releases it, and the pedal is up when no
 * device holds it down. One device's all-notes-off (a panic, or the keyboard unplugged)
 * ends that device's notes only; it stays one allNotesOff when no other device holds any.
 * Pure and allocation-free per event beyond the events it passes on.
 */
import { noteOff, type EventSource, type PerformanceEvent } from './events.ts';

export type EmitEvent = (e: PerformanceEvent) => void;

const NOTES = 128;

/** One device's share of the merge: what it holds. */
export class DeviceHold {
  /** Per (channel, pitch): 1 while this device holds it (as its decoder counts: a re-strike is one note). */
  readonly held = new Uint8Array(16 * NOTES);
  /** Per pitch: on how many channels this device holds it. */
  readonly keys = new Uint8Array(NOTES);
  /** Channels whose pedal this device holds down (a bit each). */
  pedals = 0;
}

export class InputMerge {
  /** Per pitch: how many devices hold it. */
  private readonly owners = new Uint16Array(NOTES);
  /**
   * Per pitch: the channels its note-ons went out on (a bit each). The last release ends it on
   * each of them: the recorder and the sound know a note by channel and pitch, and a layer on
   * two channels (or two keyboards on two) would otherwise keep one sounding to the take's end.
   */
  private readonly channels = new Uint16Array(NOTES);
  /** Devices holding a pedal down. */
  private pedalOwners = 0;
  /** Channels a pedal-down went out on. */
  private pedalChannels = 0;

  constructor(private readonly emit: EmitEvent) {}

  /** The emitter device `hold` passes its decoded events to. */
  from(hold: DeviceHold): EmitEvent {
    return (e) => this.route(hold, e);
  }

  private route(d: DeviceHold, e: PerformanceEvent): void {
    switch (e.kind) {
      case 'noteOn': {
        const n = e.note;
        const k = e.channel * NOTES + n;
        if (d.held[k] === 0) {
          d.held[k] = 1;
          if (d.keys[n] === 0) this.owners[n]++;
          d.keys[n]++;
        }
        this.channels[n] |= 1 << e.channel;
        this.emit(e); // a strike on a key another keyboard holds is a new strike
        return;
      }
      case 'noteOff': {
        const n = e.note;
        const k = e.channel * NOTES + n;
        if (d.held[k] === 0) return; // not held here (a decoder passes only its own, so: never)
        d.held[k] = 0;
        d.keys[n]--;
        if (d.keys[n] > 0) return;
        this.owners[n]--;
        if (this.owners[n] === 0) this.endKey(n, e, e.time, e.source);
        return;
      }
      case 'pedal': {
        const bit = 1 << e.channel;
        const was = d.pedals !== 0;
        d.pedals = e.down ? d.pedals | bit : d.pedals & ~bit;
        const is = d.pedals !== 0;
        if (is && !was) this.pedalOwners++;
        else if (!is && was) this.pedalOwners--;
        // Down passes at once; up only from the last device holding one, on every channel used.
        if (e.down) {
          this.pedalChannels |= bit;
          this.emit(e);
        } else if (this.pedalOwners === 0) {
          const others = this.pedalChannels & ~bit;
          this.pedalChannels = 0;
          this.emit(e);
          for (let c = 0; c < 16; c++) if ((others & (1 << c)) !== 0) this.emit({ kind: 'pedal', time: e.time, down: false, channel: c, source: e.source });
        }
        return;
      }
      case 'allNotesOff': {
        // Does another device hold a key or a pedal? Then only this one's notes end.
        let others = this.pedalOwners > (d.pedals !== 0 ? 1 : 0);
        for (let n = 0; n < NOTES && !others; n++) if (this.owners[n] > (d.keys[n] > 0 ? 1 : 0)) others = true;
        d.held.fill(0);
        for (let n = 0; n < NOTES; n++) {
          if (d.keys[n] === 0) continue;
          d.keys[n] = 0;
          this.owners[n]--;
          if (others && this.owners[n] === 0) this.endKey(n, null, e.time, e.source);
          else if (this.owners[n] === 0) this.channels[n] = 0;
        }
        if (!others) {
          this.pedalChannels = 0;
          this.emit(e);
        }
        return;
      }
      default: {
        const _exhaustive: never = e;
        return _exhaustive;
      }
    }
  }

  /** The key's last holder let go: `off` (if any) goes out, then a note-off on each other channel it sounds on. */
  private endKey(n: number, off: PerformanceEvent | null, time: number, source: EventSource): void {
    let rest = this.channels[n];
    this.channels[n] = 0;
    if (off !== null && off.kind === 'noteOff') {
      this.emit(off);
      rest &= ~(1 << off.channel);
    }
    for (let c = 0; c < 16; c++) if ((rest & (1 << c)) !== 0) this.emit(noteOff(time, n, source, c));
  }
}
