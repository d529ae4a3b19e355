/**
 * The page's sound: one AudioContext, made in the first gesture (browsers allow nothing
 * earlier), and one PianoVoice that plays the Salamander samples as they load and the
 * synth until then. Samples start downloading with the page (no AudioContext needed);
 * a small indicator shows the progress.
 */
import { SampleBank, type SamplerProgress } from '../audio/bank.ts';
import { PianoVoice } from '../audio/piano.ts';
import { SAMPLES_PATH } from '../audio/salamander.ts';
import { ensureAudio, unlockAudioOnGesture } from '../audio/synth.ts';

export class Sound {
  readonly bank: SampleBank;
  private voiceObj: PianoVoice | null = null;
  private readonly readyFns: ((voice: PianoVoice, ctx: AudioContext) => void)[] = [];
  readonly indicator: HTMLElement;

  constructor(slot: HTMLElement) {
    this.indicator = document.createElement('span');
    this.indicator.className = 'samples-progress';
    this.indicator.setAttribute('role', 'status');
    this.indicator.textContent = 'Piano samples: loading…';
    slot.append(this.indicator);
    this.bank = new SampleBank(new URL(SAMPLES_PATH, document.baseURI).href);
    void this.bank.load((p) => this.showProgress(p)).then((p) => this.showProgress(p, true));
    unlockAudioOnGesture(window, (ctx) => this.start(ctx));
  }

  private showProgress(p: SamplerProgress, done = false): void {
    if (done || p.loaded + p.failed >= p.total) {
      this.indicator.textContent = p.failed > 0 ? `Piano samples: ${p.failed} of ${p.total} missing (synth fills in)` : '';
      this.indicator.hidden = p.failed === 0;
      // A phone's folded bar hides the loading figure but keeps this one (app.css).
      this.indicator.toggleAttribute('data-failed', p.failed > 0);
      return;
    }
    this.indicator.textContent = `Piano samples ${Math.round((100 * p.loaded) / Math.max(1, p.total))} %`;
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
