/**
 * The page's sound: one AudioContext, made in the first gesture (browsers allow nothing
 * earlier), and one PianoVoice that plays the Salamander samples as they load and the
 * synth until then. Samples start downloading with the page (no AudioContext needed);
 * a small indicator shows the progress.
 */
import { limitSample, SampleBank, type SamplerProgress } from '../audio/bank.ts';
import { LOW_MEMORY_LIMIT, shortOfMemory, type DeviceHints } from '../audio/memory.ts';
import { PianoVoice } from '../audio/piano.ts';
import { SAMPLES_PATH } from '../audio/salamander.ts';
import { ensureAudio, unlockAudioOnGesture } from '../audio/synth.ts';

/** What the page knows of the device (see shortOfMemory). */
function deviceHints(): DeviceHints {
  const mem = (navigator as Navigator & { deviceMemory?: number }).deviceMemory;
  return {
    deviceMemory: typeof mem === 'number' ? mem : undefined,
    coarsePointer: typeof matchMedia === 'function' && matchMedia('(pointer: coarse)').matches,
    shortSidePx: Math.min(screen.width, screen.height),
  };
}

/** Whether `new AudioBuffer` works (Safari 14.1 and later), which limitSample's copies need. */
function canMakeBuffers(): boolean {
  try {
    return new AudioBuffer({ length: 1, sampleRate: 44_100 }).length === 1;
  } catch {
    return false;
  }
}

export class Sound {
  readonly bank: SampleBank;
  /** The samples are kept small (LOW_MEMORY_LIMIT, src/audio/memory.ts shortOfMemory). */
  readonly lowMemory: boolean;
  private voiceObj: PianoVoice | null = null;
  private readonly readyFns: ((voice: PianoVoice, ctx: AudioContext) => void)[] = [];
  readonly indicator: HTMLElement;

  constructor(slot: HTMLElement) {
    this.indicator = document.createElement('span');
    this.indicator.className = 'samples-progress';
    // Not a live region while it counts (a screen reader would read every percent); the end
    // is said once, when samples are missing (showProgress).
    this.indicator.setAttribute('aria-live', 'off');
    this.indicator.textContent = progressText(0, 1);
    slot.append(this.indicator);
    // Where `new AudioBuffer` is missing, samples stay as decoded rather than fail to load.
    this.lowMemory = shortOfMemory(deviceHints()) && canMakeBuffers();
    const make = (channels: number, length: number, sampleRate: number): AudioBuffer => new AudioBuffer({ numberOfChannels: channels, length, sampleRate });
    this.bank = new SampleBank(new URL(SAMPLES_PATH, document.baseURI).href, this.lowMemory ? { reduce: (b) => limitSample(b, LOW_MEMORY_LIMIT, make) } : {});
    void this.bank.load((p) => this.showProgress(p)).then((p) => this.showProgress(p, true));
    unlockAudioOnGesture(window, (ctx) => this.start(ctx));
  }

  private showProgress(p: SamplerProgress, done = false): void {
    if (done || p.loaded + p.failed >= p.total) {
      if (p.failed > 0) this.indicator.setAttribute('aria-live', 'polite');
      this.indicator.textContent = p.failed > 0 ? `Piano samples: ${p.failed} of ${p.total} missing (synth fills in)` : '';
      this.indicator.hidden = p.failed === 0;
      // A phone's folded bar hides the loading figure but keeps this one (app.css).
      this.indicator.toggleAttribute('data-failed', p.failed > 0);
      return;
    }
    this.indicator.textContent = progressText(p.loaded, p.total);
  }

  /** Make or resume the AudioContext: call only from a user gesture. */
  request(): void {
    const ctx = ensureAudio();
    if (ctx !== null) this.start(ctx);
  }

  private start(ctx: AudioContext): void {
    if (this.voiceObj !== null) return;
    this.voiceObj = new PianoVoice(ctx, this.bank);
    for (const fn of this.readyFns) fn(this.voiceObj, ctx);
  }

  get voice(): PianoVoice | null {
    return this.voiceObj;
  }

  onReady(fn: (voice: PianoVoice, ctx: AudioContext) => void): void {
    this.readyFns.push(fn);
    if (this.voiceObj !== null) fn(this.voiceObj, this.voiceObj.ctx as AudioContext);
  }
}

/**
 * "Piano samples  9 %": the same width from 0 to 100 % (the figure padded with figure spaces,
 * which take a digit's width in the bar's tabular figures), so the controls after it in the
 * bar do not shift under the pointer at each step (9 % → 10 % moved the row by 9 px).
 */
export function progressText(loaded: number, total: number): string {
  const pct = Math.max(0, Math.min(100, Math.round((100 * loaded) / Math.max(1, total))));
  return `Piano samples ${String(pct).padStart(3, '\u2007')}\u00a0%`;
}
