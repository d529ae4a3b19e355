/**
 * The transport bar: open a file, play/pause (and the space bar), a timeline to seek
 * with the time heard and the length, tempo ×0.5–×2, an A–B loop, the piece's name, and
 * a "Click for sound" pill while the AudioContext is not running (browsers start audio
 * only after a gesture). Thin: every decision is the Player's. Text from files is shown
 * with textContent only. Styles: transport.css (class names `tp-*`).
 */
import type { Loop } from './transport.ts';

/** What the bar needs of the player (Player fits). */
export interface TransportControls {
  readonly playing: boolean;
  readonly muted: boolean;
  readonly duration: number;
  readonly rate: number;
  readonly loop: Loop | null;
  readonly piece: { readonly name: string } | null;
  position(): number;
  toggle(): void;
  seek(pos: number): void;
  setRate(rate: number): void;
  setLoop(loop: Loop | null): boolean;
}

export interface TransportUI {
  readonly root: HTMLElement;
  /** Refresh what is shown from the player (also runs by itself a few times a second). */
  update(): void;
  /** A .mid file the user picked with the open button. */
  onOpenFile(cb: (file: File) => void): void;
  /** The user asked for sound (clicked the pill): make or resume the AudioContext in this gesture. */
  onSoundRequest(cb: () => void): void;
  dispose(): void;
}

export interface TransportUIOptions {
  /** Refresh by itself on animation frames, at most this often per second (default 8; 0: only update()). */
  readonly refreshPerSecond?: number;
  /** Listen for the space bar here (default window; null: no shortcut). */
  readonly keyTarget?: EventTarget | null;
}

export const TEMPO_CHOICES: readonly number[] = [0.5, 0.75, 1, 1.25, 1.5, 2];

/** "m:ss", or "h:mm:ss" from an hour on; negative and non-finite read as 0. */
export function formatTime(s: number): string {
  const t = Number.isFinite(s) && s > 0 ? Math.floor(s) : 0;
  const h = Math.floor(t / 3600);
  const m = Math.floor((t % 3600) / 60);
  const sec = t % 60;
  const ss = sec < 10 ? `0${sec}` : String(sec);
  if (h > 0) return `${h}:${m < 10 ? `0${m}` : m}:${ss}`;
  return `${m}:${ss}`;
}

/** The tempo label: ×1, ×0.75… */
export function formatRate(r: number): string {
  return `×${Number(r.toFixed(2))}`;
}

export interface KeyTargetLike {
  readonly tagName?: string;
  readonly type?: string;
  readonly isContentEditable?: boolean;
}

/**
 * Should a space bar press on `target` toggle playback? Not while typing in a field, and
 * not on a control the space bar already presses (a focused button, link, checkbox,
 * select) — that would toggle twice or steal its key. A focused timeline does toggle.
 */
export function spaceToggles(target: KeyTargetLike | null): boolean {
  if (target === null || target.tagName === undefined) return true;
  if (target.isContentEditable === true) return false;
  const tag = target.tagName.toUpperCase();
  if (tag === 'INPUT') return (target.type ?? '').toLowerCase() === 'range';
  return tag !== 'TEXTAREA' && tag !== 'SELECT' && tag !== 'BUTTON' && tag !== 'A' && tag !== 'SUMMARY';
}

function el<K extends keyof HTMLElementTagNameMap>(tag: K, attrs: Record<string, string> = {}, text?: string): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

export function createTransportUI(container: HTMLElement, player: TransportControls, options: TransportUIOptions = {}): TransportUI {
  const root = el('div', { class: 'tp', role: 'group', 'aria-label': 'Playback' });
  const fileInput = el('input', { type: 'file', accept: '.mid,.midi,.smf,.kar,.rmi,audio/midi,audio/x-midi', class: 'tp-file-input', tabindex: '-1', 'aria-hidden': 'true' });
  const openBtn = el('button', { type: 'button', class: 'tp-open', title: 'Open a MIDI file (.mid)' }, 'Open .mid');
  const playBtn = el('button', { type: 'button', class: 'tp-play', 'aria-label': 'Play', title: 'Play / pause (space bar)' }, '▶');
  const cur = el('span', { class: 'tp-time tp-cur', 'aria-label': 'Time' }, '0:00');
  const timeline = el('input', { type: 'range', class: 'tp-timeline', min: '0', max: '0', step: '0.01', value: '0', 'aria-label': 'Position in the piece' });
  const total = el('span', { class: 'tp-time tp-total', 'aria-label': 'Length' }, '0:00');
  const tempo = el('select', { class: 'tp-tempo', 'aria-label': 'Tempo', title: 'Tempo' });
  for (const r of TEMPO_CHOICES) tempo.append(el('option', { value: String(r) }, formatRate(r)));
  const loopA = el('button', { type: 'button', class: 'tp-loop-a', title: 'Loop from here (A)' }, 'A');
  const loopB = el('button', { type: 'button', class: 'tp-loop-b', title: 'Loop to here (B)' }, 'B');
  const loopOff = el('button', { type: 'button', class: 'tp-loop-off', title: 'Stop looping', 'aria-label': 'Stop looping' }, '✕');
  const loopLabel = el('span', { class: 'tp-loop-label' });
  const name = el('span', { class: 'tp-name' });
  const pill = el('button', { type: 'button', class: 'tp-sound', title: 'Browsers start sound only after a click' }, '♪ Click for sound');

  const loopBox = el('span', { class: 'tp-loop', role: 'group', 'aria-label': 'Loop' });
  loopBox.append(loopA, loopB, loopOff, loopLabel);
  root.append(fileInput, openBtn, playBtn, cur, timeline, total, tempo, loopBox, name, pill);
  container.append(root);

  let openCb: ((f: File) => void) | null = null;
  let soundCb: (() => void) | null = null;
  let dragging = false;
  /** A set with the A button, waiting for B. */
  let pendingA: number | null = null;

  openBtn.addEventListener('click', () => fileInput.click());
  fileInput.addEventListener('change', () => {
    const f = fileInput.files?.[0];
    fileInput.value = ''; // the same file may be opened again
    if (f !== undefined) openCb?.(f);
  });
  playBtn.addEventListener('click', () => {
    player.toggle();
    update();
  });
  // Dragging shows where it will go; the jump happens on release (each seek releases the strings).
  timeline.addEventListener('input', () => {
    dragging = true;
    cur.textContent = formatTime(Number(timeline.value));
  });
  timeline.addEventListener('change', () => {
    dragging = false;
    player.seek(Number(timeline.value));
    update();
  });
  tempo.addEventListener('change', () => {
    player.setRate(Number(tempo.value));
    update();
  });
  loopA.addEventListener('click', () => {
    const p = player.position();
    const l = player.loop;
    if (l !== null && p < l.b && player.setLoop({ a: p, b: l.b })) pendingA = null;
    else {
      if (l !== null) player.setLoop(null);
      pendingA = p;
    }
    update();
  });
  loopB.addEventListener('click', () => {
    const p = player.position();
    const a = pendingA ?? player.loop?.a ?? 0;
    if (player.setLoop({ a, b: p })) pendingA = null;
    update();
  });
  loopOff.addEventListener('click', () => {
    pendingA = null;
    player.setLoop(null);
    update();
  });
  pill.addEventListener('click', () => {
    soundCb?.();
    update();
  });

  const keyTarget = options.keyTarget === undefined ? window : options.keyTarget;
  const onKey = (ev: Event): void => {
    const e = ev as KeyboardEvent;
    if (e.code !== 'Space' && e.key !== ' ') return;
    if (e.defaultPrevented || e.repeat || e.ctrlKey || e.metaKey || e.altKey || e.isComposing) return;
    if (!spaceToggles(e.target as KeyTargetLike | null)) return;
    if (player.piece === null) return;
    e.preventDefault(); // no page scroll
    player.toggle();
    update();
  };
  keyTarget?.addEventListener('keydown', onKey);

  // What is on the page now: update() runs 8 times a second, also while paused, and touches
  // the DOM (and builds strings) only for what changed.
  const controls = [playBtn, loopA, loopB, tempo, timeline];
  let shownPiece: TransportControls['piece'] = null;
  let shownHas: boolean | null = null;
  let shownPlaying: boolean | null = null;
  let shownMax = -1;
  let shownPos = -1;
  let shownSecond = -1;
  let shownRate = NaN;
  let shownChoice = NaN;
  let shownA = NaN;
  let shownB = NaN;
  let shownLooping: boolean | null = null;
  const pct = (x: number, dur: number): string => `${dur > 0 ? ((100 * x) / dur).toFixed(3) : 0}%`;
  function update(): void {
    const piece = player.piece;
    // A new piece: an A waiting for its B belonged to the one before.
    if (piece !== shownPiece) {
      shownPiece = piece;
      pendingA = null;
      const text = piece?.name ?? '';
      name.textContent = text;
      name.title = text;
    }
    const has = piece !== null;
    if (has !== shownHas) {
      shownHas = has;
      for (const b of controls) b.disabled = !has;
    }
    const dur = player.duration;
    const playing = player.playing;
    if (playing !== shownPlaying) {
      shownPlaying = playing;
      playBtn.textContent = playing ? '❚❚' : '▶';
      // The label names what a press does; no aria-pressed as well ("Pause, pressed" says it twice).
      playBtn.setAttribute('aria-label', playing ? 'Pause' : 'Play');
    }
    const durChanged = dur !== shownMax;
    if (durChanged) {
      shownMax = dur;
      timeline.max = String(dur);
      total.textContent = formatTime(dur);
    }
    if (!dragging) {
      const p = player.position();
      if (p !== shownPos) {
        shownPos = p;
        timeline.value = String(p);
      }
      const second = Math.floor(p);
      if (second !== shownSecond || durChanged) {
        shownSecond = second;
        cur.textContent = formatTime(p);
        timeline.setAttribute('aria-valuetext', `${formatTime(p)} of ${formatTime(dur)}`);
      }
    } else shownSecond = -1; // the drag wrote its own text
    const rate = player.rate;
    if (rate !== shownRate || Number(tempo.value) !== shownChoice) {
      shownRate = rate;
      // A rate not in the list (set from elsewhere) is shown as the nearest choice.
      let best = TEMPO_CHOICES[0];
      for (const r of TEMPO_CHOICES) if (Math.abs(r - rate) < Math.abs(best - rate)) best = r;
      shownChoice = best;
      tempo.value = String(best);
    }
    const l = player.loop;
    const looping = l !== null;
    const a = l !== null ? l.a : pendingA !== null ? pendingA : -1;
    const b = l !== null ? l.b : a;
    if (looping !== shownLooping || a !== shownA || b !== shownB || durChanged) {
      shownLooping = looping;
      shownA = a;
      shownB = b;
      root.classList.toggle('tp-looping', looping);
      loopLabel.textContent = looping ? `${formatTime(a)}–${formatTime(b)}` : a >= 0 ? `${formatTime(a)}–…` : '';
      timeline.style.setProperty('--tp-loop-a', a >= 0 ? pct(a, dur) : '0%');
      timeline.style.setProperty('--tp-loop-b', a >= 0 ? pct(b, dur) : '0%');
      loopOff.hidden = a < 0;
    }
    const muted = player.muted;
    if (pill.hidden === muted) pill.hidden = !muted;
  }

  const perSecond = options.refreshPerSecond ?? 8;
  let raf = 0;
  let lastRefresh = 0;
  const frame = (ms: number): void => {
    raf = requestAnimationFrame(frame);
    if (ms - lastRefresh >= 1000 / perSecond) {
      lastRefresh = ms;
      update();
    }
  };
  if (perSecond > 0) raf = requestAnimationFrame(frame);
  update();

  return {
    root,
    update,
    onOpenFile(cb) {
      openCb = cb;
    },
    onSoundRequest(cb) {
      soundCb = cb;
    },
    dispose() {
      if (raf !== 0) cancelAnimationFrame(raf);
      keyTarget?.removeEventListener('keydown', onKey);
      root.remove();
    },
  };
}
