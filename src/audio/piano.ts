/**
 * The piano the app plays through (issue 4 item 6): the synthesised fallback for every
 * key whose samples have not loaded, the sampled piano as soon as they have, key by key
 * (the middle register loads first, so music starts sounding sampled within the first
 * files). Same calls as `Synth` and `SampledPiano`.
 *
 * Each engine has its own limiter (one look-ahead each, so both are heard equally late);
 * a scheduled `when` is moved earlier by that look-ahead, so a note is heard at `when`
 * itself and `audioToPageTime(ctx, when)` is when the puppet should move (issue 4 item 7).
 */
import type { PerformanceEvent } from '../midi/events.ts';
import { playEvent } from './voice.ts';
import type { SampleBank } from './bank.ts';
import { LIMITER_LOOKAHEAD_S, SampledPiano, type SampledPianoOptions } from './sampler.ts';
import { Synth } from './synth.ts';

const ENGINE_NONE = 0;
const ENGINE_SYNTH = 1;
const ENGINE_SAMPLER = 2;

export interface PianoVoiceOptions extends SampledPianoOptions {
  /** Output level of the synthesised fallback (default 0.4: as loud as the samples, measured). */
  readonly synthVolume?: number;
}

export class PianoVoice {
  readonly sampler: SampledPiano | null;
  private readonly synth: Synth;
  private readonly master: GainNode;
  /** Which engine struck each key last, so its release goes to the same one. */
  private readonly engine = new Uint8Array(128);

  /** `bank` may be null (no samples at all: the synth plays everything). */
  constructor(
    readonly ctx: BaseAudioContext,
    bank: SampleBank | null,
    destination: AudioNode = ctx.destination,
    options: PianoVoiceOptions = {},
  ) {
    this.master = ctx.createGain();
    this.master.connect(destination);
    this.synth = new Synth(ctx, this.master, { volume: options.synthVolume ?? 0.4 });
    this.sampler = bank === null ? null : new SampledPiano(ctx, bank, this.master, { ...options, limiter: true });
  }

  /** Overall level, after both engines' limiters (1 = as they are; 0 = muted). */
  get volume(): number {
    return this.master.gain.value;
  }

  set volume(v: number) {
    this.master.gain.value = v;
  }

  /** True once every key plays from samples. */
  get usingSamples(): boolean {
    return this.sampler !== null && this.sampler.ready;
  }

  /** Voices sounding (or booked) now, both engines. */
  get activeVoices(): number {
    return this.synth.activeVoices + (this.sampler?.activeVoices ?? 0);
  }

  /** Strike `note` at `velocity01` (0–1), heard at context time `when` (default: now, live). */
  noteOn(note: number, velocity01: number, when?: number): void {
    if (!(note >= 0 && note <= 127)) return;
    const n = note | 0;
    const t = early(when);
    if (this.sampler !== null && this.sampler.noteOn(n, velocity01, t)) {
      this.engine[n] = ENGINE_SAMPLER;
      return;
    }
    this.synth.noteOn(n, velocity01, t);
    this.engine[n] = ENGINE_SYNTH;
  }

  noteOff(note: number, when?: number): void {
    if (!(note >= 0 && note <= 127)) return;
    const n = note | 0;
    const t = early(when);
    if (this.engine[n] === ENGINE_SAMPLER) this.sampler?.noteOff(n, t);
    else if (this.engine[n] === ENGINE_SYNTH) this.synth.noteOff(n, t);
    this.engine[n] = ENGINE_NONE;
  }

  setPedal(down: boolean, when?: number): void {
    const t = early(when);
    this.synth.setPedal(down, t);
    this.sampler?.setPedal(down, t);
  }

  /** Silence both engines from `when`; the sampler also cancels notes booked after it (seek, pause). */
  allNotesOff(when?: number): void {
    const t = early(when);
    this.synth.allNotesOff(t);
    this.sampler?.allNotesOff(t);
    this.engine.fill(ENGINE_NONE);
  }

  play(e: PerformanceEvent, when?: number): void {
    playEvent(this, e, when);
  }

  dispose(): void {
    this.synth.dispose();
    this.sampler?.dispose();
    this.master.disconnect();
  }
}

/** The engines' time for a sound heard at `when`: the limiter's look-ahead earlier (they clamp to now). */
function early(when: number | undefined): number | undefined {
  return when === undefined ? undefined : when - LIMITER_LOOKAHEAD_S;
}
