/**
 * Recording in the page (issue 5, item 3; docs/lesson.md "Recording" for the rules the
 * Recorder keeps): Record → a count-in of four beats, heard as clicks when the page has
 * sound and seen as a countdown → recording (a red dot and the time) → Stop → a take
 * panel: play it back through the player, download it as .mid, share it as a link, or
 * discard it. The take is kept in localStorage as it grows, so a reload mid-take or
 * before saving loses at most the last second.
 */
import { pageToAudioTime } from '../audio/clock.ts';
import { Recorder, toMidiBytes, type RecorderState } from '../lesson/recorder.ts';
import { TakeStore } from '../lesson/take-store.ts';
import type { Take } from '../lesson/take.ts';
import type { App } from './app.ts';
import type { Playback } from './playback.ts';
import { pageStorage } from './prefs.ts';
import type { Sound } from './sound.ts';

export const COUNT_IN_BEATS = 4;
/** Count-in tempo outside a lesson (a lesson counts in at its piece's tempo). */
export const DEFAULT_RECORD_BPM = 100;
/** Arming again within this of the warning replaces an unsaved take (ms). */
const CONFIRM_MS = 10_000;

export interface RecordHooks {
  /** Count-in tempo (bpm) for a take armed now. */
  bpm(): number;
  /** A take was armed; it starts at page time `startTime` (s), after the count-in. */
  onArm?(startTime: number): void;
  /** A take was stopped by the user (or by the size bound). */
  onStop?(take: Take): void;
  /** Makes a link to the take; resolves to the link, or null when none was made. */
  share?(bytes: Uint8Array, name: string): Promise<string | null>;
}

function el<K extends keyof HTMLElementTagNameMap>(tag: K, attrs: Record<string, string> = {}, text?: string): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

/** m:ss.d */
export function elapsedText(s: number): string {
  const t = Math.max(0, s);
  const m = Math.floor(t / 60);
  const rest = t - m * 60;
  return `${m}:${rest < 10 ? '0' : ''}${rest.toFixed(1)}`;
}

function takeFileName(d: Date): string {
  const p = (n: number): string => String(n).padStart(2, '0');
  return `take-${d.getFullYear()}-${p(d.getMonth() + 1)}-${p(d.getDate())}-${p(d.getHours())}${p(d.getMinutes())}.mid`;
}

export class RecordUI {
  readonly recorder: Recorder;
  readonly button: HTMLButtonElement;
  readonly status: HTMLElement;
  /** What a screen reader is told: the count-in beats, the start and the stop. */
  private readonly said: HTMLElement;
  readonly panel: HTMLElement;
  private readonly panelText: HTMLElement;
  private readonly playBtn: HTMLButtonElement;
  private readonly download: HTMLAnchorElement;
  private readonly shareBtn: HTMLButtonElement;
  private readonly discardBtn: HTMLButtonElement;
  private take: Take | null = null;
  private takeName = '';
  private bytes: Uint8Array | null = null;
  private objectUrl: string | null = null;
  /** The take is safe elsewhere (downloaded or shared). */
  private saved = true;
  private warnedAt = -Infinity;
  /**
   * The transport's tempo before a take was played back at ×1 (the practice tempo), given
   * back when the next take is armed; null when no take was played back since.
   */
  private rateBeforePlayback: number | null = null;
  private lastTick = 0;
  private shownState: RecorderState | 'none' = 'none';
  private shownValue = -1;
  private storageWarned = false;
  private takeCount = 0;

  constructor(
    private readonly app: App,
    private readonly playback: Playback,
    private readonly sound: Sound,
    private readonly hooks: RecordHooks,
    barSlot: HTMLElement,
    panelHost: HTMLElement,
  ) {
    const storage = pageStorage();
    this.recorder = new Recorder(storage !== undefined ? { store: new TakeStore(storage) } : {});

    this.button = el('button', { type: 'button', class: 'rec-button', title: 'Record what you play (after a count-in of four beats)' }, 'Record');
    this.button.addEventListener('click', () => this.toggle());
    // The visible count and timer change ten times a second: no live region, or a screen
    // reader would read every tenth. The count-in beats and the start and stop are said by a
    // hidden status line instead.
    this.status = el('span', { class: 'rec-status', 'aria-hidden': 'true', 'data-state': 'idle' });
    this.said = el('span', { class: 'sr-only', role: 'status' });
    barSlot.append(this.button, this.status, this.said);

    this.panel = el('div', { class: 'panel take-panel', role: 'group', 'aria-label': 'Your take' });
    this.panel.hidden = true;
    this.panelText = el('div', { class: 'take-text' });
    this.playBtn = el('button', { type: 'button', class: 'take-play' }, 'Play back');
    this.playBtn.addEventListener('click', () => this.playBack());
    this.download = el('a', { class: 'take-download', role: 'button' }, 'Download .mid');
    this.download.addEventListener('click', () => this.markSaved());
    this.shareBtn = el('button', { type: 'button', class: 'take-share' }, 'Share');
    this.shareBtn.addEventListener('click', () => void this.shareTake());
    this.discardBtn = el('button', { type: 'button', class: 'take-discard' }, 'Discard');
    this.discardBtn.addEventListener('click', () => this.discard());
    const actions = el('div', { class: 'take-actions' });
    actions.append(this.playBtn, this.download, this.shareBtn, this.discardBtn);
    this.panel.append(this.panelText, actions);
    panelHost.append(this.panel);

    // Every live event is offered (outside a take the recorder only follows the pedal, so a
    // pedal held into the take is kept); file playback is the teacher's, never recorded.
    app.onInput((e) => {
      if (e.source === 'file') return;
      const kept = this.recorder.add(e);
      if (this.recorder.stopReason === 'limit' && this.take === null && this.recorder.state(e.time) === 'stopped') {
        this.stopped(this.recorder.stop(e.time));
      }
      if (kept) this.checkStorage();
    });
    app.onFrame(() => this.update());

    // A take kept from before a reload.
    const r = this.recorder.restore();
    if (r.message !== null) app.messages.show('warn', r.message);
    if (r.take !== null) {
      this.saved = false;
      this.showTake(r.take, 'Take from before the reload');
      app.messages.show('warn', 'An unsaved take from before the reload was kept: play it back, download or share it, or discard it.');
    }
  }

  get state(): RecorderState {
    return this.recorder.state(performance.now() / 1000);
  }

  /** The take shown in the panel, if any. */
  get currentTake(): Take | null {
    return this.take;
  }

  /** The download link's address (a blob: URL) once a take is shown. */
  get downloadUrl(): string | null {
    return this.objectUrl;
  }

  toggle(): void {
    const now = performance.now() / 1000;
    const st = this.recorder.state(now);
    if (st === 'count-in' || st === 'recording') {
      this.stopped(this.recorder.stop(now));
      return;
    }
    this.arm(now);
  }

  private arm(now: number): void {
    if (this.take !== null && !this.saved && performance.now() - this.warnedAt > CONFIRM_MS) {
      this.warnedAt = performance.now();
      this.app.messages.show('warn', 'The last take is not saved: press Record again to replace it, or download or share it first.');
      return;
    }
    this.sound.request(); // this click is the gesture the browser needs for sound
    // Practising again after listening to a take: back to the practice tempo, unless the
    // tempo was chosen while the take played.
    const before = this.rateBeforePlayback;
    this.rateBeforePlayback = null;
    const player = this.playback.player;
    if (before !== null && this.playback.current()?.kind === 'take' && player.rate === 1) player.setRate(before);
    const bpm = this.hooks.bpm();
    if (!this.recorder.arm(now, { countInBeats: COUNT_IN_BEATS, bpm })) return;
    this.hideTake();
    this.storageWarned = false;
    this.clicks();
    this.hooks.onArm?.(this.recorder.startTime);
    this.update();
  }

  /** The count-in heard: short clicks, the first (the bar's downbeat) higher. */
  private clicks(): void {
    const voice = this.sound.voice;
    if (voice === null) return;
    const ctx = voice.ctx;
    if (ctx.state !== 'running') return;
    try {
      const times = this.recorder.clicks();
      for (let k = 0; k < times.length; k++) {
        const at = Math.max(ctx.currentTime, pageToAudioTime(ctx, times[k]));
        const osc = ctx.createOscillator();
        const gain = ctx.createGain();
        osc.frequency.value = k === 0 ? 1760 : 1320;
        gain.gain.setValueAtTime(0, at);
        gain.gain.linearRampToValueAtTime(k === 0 ? 0.35 : 0.22, at + 0.002);
        gain.gain.exponentialRampToValueAtTime(0.0005, at + 0.06);
        osc.connect(gain).connect(ctx.destination);
        osc.start(at);
        osc.stop(at + 0.08);
      }
    } catch {
      // A click is a help, not a need: the countdown shows the beats.
    }
  }

  private stopped(take: Take): void {
    this.saved = take.notes.length === 0;
    if (take.notes.length === 0) this.recorder.markSaved(); // nothing worth keeping across a reload
    this.takeCount++;
    this.showTake(take, `Take ${this.takeCount}`);
    this.update();
    this.hooks.onStop?.(take);
  }

  private showTake(take: Take, name: string): void {
    this.take = take;
    this.takeName = name;
    this.bytes = toMidiBytes(take, { name, beatsPerBar: 4 });
    if (this.objectUrl !== null) URL.revokeObjectURL(this.objectUrl);
    this.objectUrl = URL.createObjectURL(new Blob([this.bytes as Uint8Array<ArrayBuffer>], { type: 'audio/midi' }));
    this.download.href = this.objectUrl;
    this.download.download = takeFileName(new Date());
    const notes = take.notes.length;
    this.panelText.textContent =
      notes === 0
        ? `${name}: nothing was played.`
        : `${name}: ${notes} note${notes === 1 ? '' : 's'}, ${elapsedText(take.duration)}${take.stopReason === 'limit' ? ' (stopped at the size limit)' : ''}.`;
    this.playBtn.disabled = notes === 0;
    this.shareBtn.disabled = notes === 0 || this.hooks.share === undefined;
    this.panel.hidden = false;
  }

  private hideTake(): void {
    this.take = null;
    this.bytes = null;
    this.panel.hidden = true;
    if (this.objectUrl !== null) URL.revokeObjectURL(this.objectUrl);
    this.objectUrl = null;
    this.download.removeAttribute('href');
  }

  private playBack(): void {
    if (this.bytes === null) return;
    this.sound.request();
    // A take sounds as it was played, not at the tempo the piece was practised at: ×1 before it
    // is loaded (which keeps the rate), so its first notes are not scheduled at the old one.
    // The tempo it replaces is kept for the next take (a take played back again keeps the first).
    if (this.playback.current()?.kind !== 'take') this.rateBeforePlayback = this.playback.player.rate;
    this.playback.player.setRate(1);
    if (this.playback.openBytes(this.bytes, this.takeName, true, { kind: 'take' })) this.playback.player.repeat = false;
  }

  private async shareTake(): Promise<void> {
    if (this.bytes === null || this.hooks.share === undefined) return;
    const link = await this.hooks.share(this.bytes, this.takeName);
    if (link !== null) this.markSaved();
  }

  private markSaved(): void {
    this.saved = true;
    this.recorder.markSaved();
  }

  private discard(): void {
    this.recorder.discard();
    this.saved = true;
    this.hideTake();
    this.update();
  }

  private checkStorage(): void {
    const m = this.recorder.storageMessage;
    if (m !== null && !this.storageWarned) {
      this.storageWarned = true;
      this.app.messages.show('warn', m);
    }
  }

  /** Once a frame: the countdown, the elapsed time, a save now and then. Text is built only when it changes. */
  private update(): void {
    const now = performance.now() / 1000;
    const st = this.recorder.state(now);
    // What is shown, as a number: the beats left during the count-in, tenths of a second while recording.
    let shown = -1;
    if (st === 'count-in') shown = this.recorder.beatsLeft(now);
    else if (st === 'recording') {
      shown = Math.floor(this.recorder.elapsed(now) * 10);
      if (now - this.lastTick >= 1) {
        this.lastTick = now;
        this.recorder.tick(now);
        this.checkStorage();
      }
    }
    const active = st === 'count-in' || st === 'recording';
    const stateChanged = st !== this.shownState;
    if (stateChanged) {
      this.shownState = st;
      this.status.dataset.state = st;
      this.button.textContent = active ? 'Stop' : 'Record';
      this.button.classList.toggle('recording', active);
      if (st === 'recording') this.said.textContent = 'Recording';
      else if (!active && this.said.textContent === 'Recording') this.said.textContent = 'Recording stopped';
      // Stopped before the take began: the last thing said was a beat of the count-in.
      else if (!active && (this.said.textContent ?? '').startsWith('Count-in')) this.said.textContent = 'Count-in cancelled, nothing recorded';
    }
    if (stateChanged || shown !== this.shownValue) {
      if (st === 'count-in') this.said.textContent = `Count-in ${shown}`;
      this.shownValue = shown;
      this.status.textContent = st === 'count-in' ? String(shown) : st === 'recording' ? `● ${elapsedText(shown / 10)}` : '';
    }
  }
}
