/**
 * The on-screen piano: played with pointers (mouse, pen, many fingers), and lit by the
 * notes sounding from every source (the app calls `setSounding` / `showEvent` for
 * every event it sees). It also marks the split point between the hands (§4.1.2).
 *
 * Keys are DOM elements placed in percent of the width, so the keyboard fits any width
 * with no script on resize; hit testing is pure geometry (`hitTest`), not DOM targets,
 * so one captured pointer can glide across keys (glissando) and Node can test it.
 * Velocity comes from where a key is struck: near the front edge is loud, near the back
 * soft, as where a finger lands on a real key decides its leverage.
 */
import { noteOff, noteOn, type EventSource, type PerformanceEvent } from '../midi/events.ts';
import { saneStampMs } from '../midi/decode.ts';
import { noteName } from './notes.ts';

// ---------------------------------------------------------------------------
// Geometry (pure)

/** Black keys reach this far from the back, as a fraction of the white key length. */
export const BLACK_KEY_LENGTH = 0.62;
/** Black key width in white-key widths. */
export const BLACK_KEY_WIDTH = 0.58;
/** Softest and loudest strike (raw MIDI velocity) from the back to the front of a key. */
export const SOFTEST_STRIKE = 24;
export const LOUDEST_STRIKE = 127;
/** The last tenth of a key, at the front edge, all strikes at full force. */
const FULL_FORCE_DEPTH = 0.9;

/** Black key centres relative to the gap between their white neighbours, as on a real piano. */
const BLACK_OFFSET: readonly number[] = [0, -0.1, 0, 0.1, 0, 0, -0.12, 0, 0, 0, 0.12, 0];
const IS_BLACK: readonly boolean[] = [false, true, false, true, false, false, true, false, true, false, true, false];

export function isBlackKey(note: number): boolean {
  return IS_BLACK[((note % 12) + 12) % 12];
}

/** "C4" for 60 (scientific pitch notation, middle C = C4): one spelling for the whole UI. */
export { noteName };

export interface PianoLayout {
  /** Lowest and highest notes shown (both white keys). */
  readonly low: number;
  readonly high: number;
  readonly whiteCount: number;
  /** Per MIDI note: left edge and width in white-key widths (NaN outside the range). */
  readonly left: Float64Array;
  readonly width: Float64Array;
  /** White notes left to right (index = white key number). */
  readonly whites: Int16Array;
  /** Black notes left to right. */
  readonly blacks: Int16Array;
}

/** The layout from `low` to `high`, each widened to a white key if it is black. */
export function pianoLayout(low: number, high: number): PianoLayout {
  let lo = Math.max(0, Math.min(127, Math.round(low)));
  let hi = Math.max(0, Math.min(127, Math.round(high)));
  if (hi < lo) [lo, hi] = [hi, lo];
  if (isBlackKey(lo)) lo--;
  if (isBlackKey(hi)) hi++;
  const left = new Float64Array(128).fill(Number.NaN);
  const width = new Float64Array(128).fill(Number.NaN);
  const whites: number[] = [];
  const blacks: number[] = [];
  let w = 0;
  for (let n = lo; n <= hi; n++) {
    if (isBlackKey(n)) {
      const centre = w + BLACK_OFFSET[n % 12];
      left[n] = centre - BLACK_KEY_WIDTH / 2;
      width[n] = BLACK_KEY_WIDTH;
      blacks.push(n);
    } else {
      left[n] = w;
      width[n] = 1;
      whites.push(n);
      w++;
    }
  }
  return { low: lo, high: hi, whiteCount: w, left, width, whites: Int16Array.from(whites), blacks: Int16Array.from(blacks) };
}

/** Raw velocity for a strike at `depth` along the key (0 = back, 1 = front edge). */
export function strikeVelocity(depth: number): number {
  const d = depth <= 0 ? 0 : depth >= FULL_FORCE_DEPTH ? 1 : depth / FULL_FORCE_DEPTH;
  return Math.round(SOFTEST_STRIKE + (LOUDEST_STRIKE - SOFTEST_STRIKE) * d);
}

export interface PianoHit {
  note: number;
  rawVelocity: number;
}

/**
 * Which key is at (`x`, `y`), both fractions of the piano's box (x from the left, y from
 * the back edge), and how hard it is struck there. Writes `out` and returns true, or
 * returns false outside the keyboard. Black keys lie on top of the white ones.
 */
export function hitTest(layout: PianoLayout, x: number, y: number, out: PianoHit): boolean {
  if (!(x >= 0 && x < 1 && y >= 0 && y <= 1)) return false; // NaN fails too
  const u = x * layout.whiteCount;
  if (y < BLACK_KEY_LENGTH) {
    const blacks = layout.blacks;
    for (let i = 0; i < blacks.length; i++) {
      const n = blacks[i];
      const l = layout.left[n];
      if (u >= l && u < l + layout.width[n]) {
        out.note = n;
        out.rawVelocity = strikeVelocity(y / BLACK_KEY_LENGTH);
        return true;
      }
    }
  }
  const wi = Math.min(layout.whiteCount - 1, Math.floor(u));
  out.note = layout.whites[wi];
  out.rawVelocity = strikeVelocity(y);
  return true;
}

/**
 * Ranges tried for `range: 'auto'`, widest first, with the narrowest white key each allows
 * and its white-key count (worked out once, not at every refit).
 */
const AUTO_RANGES: readonly { low: number; high: number; minWhitePx: number; whites: number }[] = [
  { low: 21, high: 108, minWhitePx: 26 }, // the full 88 keys
  { low: 24, high: 96, minWhitePx: 22 }, // C1–C7
  { low: 36, high: 96, minWhitePx: 22 }, // C2–C7
].map((r) => ({ ...r, whites: pianoLayout(r.low, r.high).whiteCount }));
/** At least four octaves, whatever the width. */
export const DEFAULT_RANGE: readonly [number, number] = [36, 84]; // C2–C6

/** The widest range whose white keys are still comfortable at `widthPx`. */
export function chooseRange(widthPx: number): [number, number] {
  for (const r of AUTO_RANGES) {
    if (widthPx / r.whites >= r.minWhitePx) return [r.low, r.high];
  }
  return [DEFAULT_RANGE[0], DEFAULT_RANGE[1]];
}

/**
 * Below this many pixels per white key for C2–C6 in one row (a phone held upright: 13 px
 * at 390 px, too narrow for a fingertip), the piano shows its four octaves in two rows.
 */
export const TWO_ROWS_BELOW_WHITE_PX = 20;
/**
 * The two rows, top to bottom: C4–C6 (the right hand's part at the default split) above
 * C2–B3 (the left hand's), as the two manuals of an organ. 26 px white keys at 390 px.
 */
export const TWO_ROWS: readonly (readonly [number, number])[] = [
  [60, 84],
  [36, 59],
];

/** White keys of DEFAULT_RANGE in one row (29), worked out once rather than at every refit. */
const DEFAULT_WHITE_KEYS = pianoLayout(DEFAULT_RANGE[0], DEFAULT_RANGE[1]).whiteCount;

/** A window at most this tall (a phone on its side) keeps one compact row: two would fill it. */
export const TWO_ROWS_MIN_VIEWPORT_HEIGHT_PX = 481;

/**
 * The rows for a piano `widthPx` wide in a window `viewportHeightPx` tall, top to bottom:
 * one row (chooseRange), or TWO_ROWS when one row's keys would be too narrow and the window
 * is tall enough for two.
 */
export function chooseRows(widthPx: number, viewportHeightPx = Infinity): [number, number][] {
  // A width of 0 is a piano not laid out yet: one row until it is.
  const narrow = widthPx > 0 && widthPx / DEFAULT_WHITE_KEYS < TWO_ROWS_BELOW_WHITE_PX;
  if (!narrow || viewportHeightPx < TWO_ROWS_MIN_VIEWPORT_HEIGHT_PX) return [chooseRange(widthPx)];
  return TWO_ROWS.map(([lo, hi]) => [lo, hi]);
}

/**
 * hitTest over rows stacked top to bottom, of equal heights with `gap` between them (both
 * fractions of the whole height): `y` picks the row, and the depth within it sets the
 * velocity. A touch in a gap strikes the front edge of the row above it.
 */
export function hitTestRows(rows: readonly PianoLayout[], x: number, y: number, out: PianoHit, gap = 0): boolean {
  const count = rows.length;
  if (!(y >= 0 && y <= 1) || count === 0) return false;
  const g = gap > 0 && count > 1 ? gap : 0;
  const h = (1 - g * (count - 1)) / count;
  const k = Math.min(count - 1, Math.floor(y / (h + g)));
  return hitTest(rows[k], x, Math.min(1, (y - k * (h + g)) / h), out);
}

/** Pixels between two rows of keys. */
const ROW_GAP_PX = 4;

// ---------------------------------------------------------------------------
// The element

const SOURCE_BIT: Record<EventSource, number> = { midi: 1, keys: 2, screen: 4, file: 8 };
const LIVE_BITS = 1 | 2 | 4;
// What a key shows, in order of precedence.
const SHOW_NONE = 0;
const SHOW_LIVE = 1;
const SHOW_FILE = 2;
const SHOW_HELD_BY_PEDAL = 3;
const SHOW_ATTR = ['', 'live', 'file', 'pedal'];

const STYLE_ID = 'ay-piano-style';
const CSS = `
.ay-piano { position: relative; height: var(--ay-piano-height, 124px); background: #121318; border-top: 1px solid #2a2c35;
  touch-action: none; user-select: none; -webkit-user-select: none; -webkit-touch-callout: none; overflow: hidden; cursor: pointer;
  container-type: inline-size; }
.ay-piano-keys { position: absolute; inset: 4px 2px 0 2px; }
.ay-piano[data-rows='2'] { height: var(--ay-piano-height-two-rows, 196px); }
.ay-piano-row { position: absolute; left: 0; right: 0; }
.ay-key { position: absolute; top: 0; box-sizing: border-box; display: flex; flex-direction: column; justify-content: flex-end; align-items: center;
  font: 600 10px/1.15 system-ui, sans-serif; pointer-events: none; }
.ay-white { height: 100%; background: linear-gradient(#b9b7b0, #d6d4cc 12%, #d6d4cc 88%, #c2c0b8); border: 1px solid #121318; border-top: 0; border-radius: 0 0 4px 4px; color: #5a5c66; padding-bottom: 5px; }
.ay-black { height: ${BLACK_KEY_LENGTH * 100}%; z-index: 1; background: linear-gradient(#15161b, #26272f 85%, #32333c); border: 1px solid #0b0b0e; border-top: 0; border-radius: 0 0 3px 3px; color: #9a9cab; padding-bottom: 4px; }
.ay-white[data-on='live'] { background: linear-gradient(#c58a3c, #e8b466 75%, #d9a35a); }
.ay-black[data-on='live'] { background: linear-gradient(#7a5522, #b98438 85%, #c89245); color: #fff2dc; }
.ay-white[data-on='file'] { background: linear-gradient(#5f87a8, #8fb4d3 75%, #7ea5c6); }
.ay-black[data-on='file'] { background: linear-gradient(#2f4a63, #4f7596 85%, #5b82a3); color: #e6f0f8; }
.ay-white[data-on='pedal'] { background: linear-gradient(#b9a98c, #d8c7a4 75%, #cdbd9b); }
.ay-black[data-on='pedal'] { background: linear-gradient(#3b3325, #5a4c33 85%, #655539); }
.ay-key[data-awaited]::after { content: ''; position: absolute; left: 14%; right: 14%; bottom: 34%; height: 7%; min-height: 4px; border-radius: 3px;
  background: #6fd08c; box-shadow: 0 0 8px #6fd08c; animation: ay-awaited 1.1s ease-in-out infinite alternate; }
@keyframes ay-awaited { from { opacity: 0.55; } to { opacity: 1; } }
@media (prefers-reduced-motion: reduce) { .ay-key[data-awaited]::after { animation: none; } }
.ay-key-hint { opacity: 0.85; }
.ay-key-name { font-weight: 500; font-size: 9px; opacity: 0.7; margin-top: 2px; }
@container (max-width: 640px) { .ay-key-name { display: none; } .ay-key { font-size: 9px; } }
.ay-piano-split { position: absolute; top: 0; bottom: 0; width: 0; border-left: 2px solid #d9a75b; z-index: 2; pointer-events: none; margin-left: 1px; }
.ay-piano-split.is-tracked { border-left-style: dashed; transition: left 0.35s ease-out; }
.ay-piano-split[hidden] { display: none; }
.ay-piano-split.at-row-start .ay-piano-split-tag { left: 0; border-radius: 0 0 4px 0; }
.ay-piano-split-tag { position: absolute; top: 0; left: -14px; width: 28px; text-align: center; font: 700 9px/14px system-ui, sans-serif;
  color: #121318; background: #d9a75b; border-radius: 0 0 4px 4px; letter-spacing: 0.08em; }
.ay-piano-status { position: absolute; top: 6px; right: 8px; z-index: 3; pointer-events: none; padding: 1px 7px; border-radius: 9px;
  font: 600 11px/16px system-ui, sans-serif; color: #f4e6cf; background: rgba(18, 19, 24, 0.82); border: 1px solid #4a3f36; white-space: nowrap; }
.ay-piano-status[hidden] { display: none; }
`;

/** The window's height (Infinity outside a browser, where nothing is drawn). */
function viewportHeight(): number {
  return typeof window === 'undefined' ? Infinity : window.innerHeight;
}

function injectStyle(): void {
  if (typeof document === 'undefined' || document.getElementById(STYLE_ID) !== null) return;
  const style = document.createElement('style');
  style.id = STYLE_ID;
  style.textContent = CSS;
  document.head.append(style);
}

export interface PianoOptions {
  /** Where the piano's own notes go (source 'screen'). */
  readonly onEvent?: (e: PerformanceEvent) => void;
  /** Notes shown, or 'auto' (the default): as many octaves as fit, never fewer than C2–C6. */
  readonly range?: readonly [number, number] | 'auto';
  /** Hint printed on each key (the computer key that plays it), or null for none. */
  readonly labelFor?: ((note: number) => string | null) | null;
  /** Print note names on the C keys (default true). */
  readonly showOctaveNames?: boolean;
}

export class Piano {
  readonly element: HTMLDivElement;
  private readonly keysEl: HTMLDivElement;
  private readonly splitEl: HTMLDivElement;
  private readonly statusEl: HTMLDivElement;
  /** Top to bottom: one row, or two on a narrow screen (chooseRows). */
  private rows: PianoLayout[];
  private rowEls: HTMLDivElement[] = [];
  private readonly auto: boolean;
  private readonly keyEls: (HTMLElement | null)[] = new Array<HTMLElement | null>(128).fill(null);
  private readonly hintEls: (HTMLElement | null)[] = new Array<HTMLElement | null>(128).fill(null);
  /** Per note: bits of the sources holding it down, and of those whose pedal holds it. */
  private readonly down = new Uint8Array(128);
  private readonly held = new Uint8Array(128);
  private readonly shown = new Uint8Array(128);
  /** Per note: 1 while a lesson waits for it (setAwaited). */
  private readonly awaitedKeys = new Uint8Array(128);
  private pedalBits = 0;
  /** Per note: how many of this piano's pointers hold it. */
  private readonly presses = new Uint8Array(128);
  private readonly pointers = new Map<number, number>();
  private rect: DOMRect | null = null;
  private readonly hit: PianoHit = { note: -1, rawVelocity: 0 };
  private splitNote: number | null = null;
  private splitTracked = false;
  private labelFor: ((note: number) => string | null) | null;
  private readonly showNames: boolean;
  private readonly onEvent: (e: PerformanceEvent) => void;
  private readonly resize: ResizeObserver | null = null;
  private fitPending = false;

  constructor(container: HTMLElement, options: PianoOptions = {}) {
    injectStyle();
    this.onEvent = options.onEvent ?? (() => {});
    this.labelFor = options.labelFor ?? null;
    this.showNames = options.showOctaveNames ?? true;
    const range = options.range ?? 'auto';
    this.auto = range === 'auto';
    this.rows = (range === 'auto' ? chooseRows(container.clientWidth, viewportHeight()) : [range]).map(([lo, hi]) => pianoLayout(lo, hi));

    this.element = document.createElement('div');
    this.element.className = 'ay-piano';
    this.element.setAttribute('role', 'group');
    this.keysEl = document.createElement('div');
    this.keysEl.className = 'ay-piano-keys';
    this.splitEl = document.createElement('div');
    this.splitEl.className = 'ay-piano-split';
    this.splitEl.hidden = true;
    const tag = document.createElement('div');
    tag.className = 'ay-piano-split-tag';
    tag.textContent = 'L R';
    this.splitEl.append(tag);
    this.statusEl = document.createElement('div');
    this.statusEl.className = 'ay-piano-status';
    // Read on demand, not announced: a live region would speak at every press of the pedal.
    this.statusEl.hidden = true;
    this.element.append(this.keysEl, this.statusEl);
    container.append(this.element);
    this.build();

    const el = this.element;
    el.addEventListener('pointerdown', this.onDown);
    el.addEventListener('pointermove', this.onMove);
    el.addEventListener('pointerup', this.onUp);
    el.addEventListener('pointercancel', this.onUp);
    el.addEventListener('lostpointercapture', this.onUp);
    el.addEventListener('contextmenu', this.onContextMenu);
    if (this.auto && typeof ResizeObserver === 'function') {
      // Refit in the next frame, not in the callback: going to two rows or back changes the
      // piano's own height, which inside the callback would be a ResizeObserver loop.
      this.resize = new ResizeObserver(this.scheduleFit);
      this.resize.observe(el);
      // Two rows also depend on the window's height, which the piano's own size does not follow.
      window.addEventListener('resize', this.scheduleFit);
    }
  }

  /** Lowest and highest notes shown now (over every row). */
  get range(): [number, number] {
    let lo = 127;
    let hi = 0;
    for (const r of this.rows) {
      lo = Math.min(lo, r.low);
      hi = Math.max(hi, r.high);
    }
    return [lo, hi];
  }

  /** Light or darken a key for a source (the app calls it for every note event it sees). */
  setSounding(note: number, on: boolean, source: EventSource): void {
    if (!(note >= 0 && note <= 127)) return;
    const bit = SOURCE_BIT[source];
    if (on) {
      this.down[note] |= bit;
      this.held[note] &= ~bit;
    } else {
      this.down[note] &= ~bit;
    }
    this.refresh(note);
  }

  /**
   * Show any PerformanceEvent: notes light while down; a note released under a pedal that
   * holds it stays faintly lit until the pedal lifts; allNotesOff clears the source. The live
   * sources share one sound (App's merge), so any live pedal holds every live note (Shift
   * holds a note let go on the screen); a piece's pedal holds the piece's notes.
   */
  showEvent(e: PerformanceEvent): void {
    const bit = SOURCE_BIT[e.source];
    const group = bit === SOURCE_BIT.file ? bit : LIVE_BITS;
    switch (e.kind) {
      case 'noteOn':
        this.setSounding(e.note, true, e.source);
        return;
      case 'noteOff':
        if ((this.pedalBits & group) !== 0 && (this.down[e.note] & bit) !== 0) this.held[e.note] |= bit;
        this.setSounding(e.note, false, e.source);
        return;
      case 'pedal':
        if (e.down) {
          this.pedalBits |= bit;
          return;
        }
        this.pedalBits &= ~bit;
        if ((this.pedalBits & group) !== 0) return; // another live pedal still holds them
        for (let n = 0; n < 128; n++) {
          if ((this.held[n] & group) === 0) continue;
          this.held[n] &= ~group;
          this.refresh(n);
        }
        return;
      case 'allNotesOff':
        this.clearSounding(e.source);
        return;
      default: {
        const _exhaustive: never = e;
        return _exhaustive;
      }
    }
  }

  /**
   * Mark the keys a lesson waits for (a green bar that pulses), unmarking the others; an
   * empty list clears them. Independent of lighting: a key can be awaited and sounding.
   */
  setAwaited(notes: readonly number[]): void {
    for (let n = 0; n < 128; n++) {
      let want = 0;
      for (let i = 0; i < notes.length; i++) if (notes[i] === n) want = 1;
      if (want === this.awaitedKeys[n]) continue;
      this.awaitedKeys[n] = want;
      const k = this.keyEls[n];
      if (k === null) continue;
      if (want === 1) k.dataset.awaited = '';
      else delete k.dataset.awaited;
    }
  }

  /** Darken every key of `source`, or of every source. */
  clearSounding(source?: EventSource): void {
    const mask = source === undefined ? 0xff : SOURCE_BIT[source];
    for (let n = 0; n < 128; n++) {
      if (((this.down[n] | this.held[n]) & mask) === 0) continue;
      this.down[n] &= ~mask;
      this.held[n] &= ~mask;
      this.refresh(n);
    }
  }

  /**
   * Mark the split (§4.1.2): notes below `note` are the left hand's. `tracked` marks a
   * split that follows the hands: dashed, and it glides when it moves. null hides it.
   */
  setSplit(note: number | null, tracked = false): void {
    this.splitNote = note;
    this.splitTracked = tracked;
    this.placeSplit();
  }

  /** Print the computer-key hints (call again after an octave change), or none. */
  setKeyLabels(labelFor: ((note: number) => string | null) | null): void {
    this.labelFor = labelFor;
    for (let n = 0; n < 128; n++) {
      const h = this.hintEls[n];
      if (h !== null) h.textContent = labelFor?.(n) ?? '';
    }
  }

  /** A line over the keys' top right corner (the computer keyboard's loudness and pedal), or none. */
  setStatus(text: string | null): void {
    this.statusEl.hidden = text === null;
    this.statusEl.textContent = text ?? '';
  }

  /** Show another range (fixed from now on). */
  setRange(low: number, high: number): void {
    this.show([[low, high]]);
  }

  /** End every note this piano's pointers hold (e.g. when the app pauses). */
  releasePointers(): void {
    const t = performance.now() / 1000;
    for (const [id, note] of this.pointers) {
      this.pointers.delete(id);
      if (note >= 0) this.endNote(note, t);
    }
  }

  dispose(): void {
    this.releasePointers();
    this.resize?.disconnect();
    if (this.resize !== null) window.removeEventListener('resize', this.scheduleFit);
    const el = this.element;
    el.removeEventListener('pointerdown', this.onDown);
    el.removeEventListener('pointermove', this.onMove);
    el.removeEventListener('pointerup', this.onUp);
    el.removeEventListener('pointercancel', this.onUp);
    el.removeEventListener('lostpointercapture', this.onUp);
    el.removeEventListener('contextmenu', this.onContextMenu);
    el.remove();
  }

  private readonly scheduleFit = (): void => {
    if (this.fitPending) return;
    this.fitPending = true;
    requestAnimationFrame(() => {
      this.fitPending = false;
      this.fit();
    });
  };

  private fit(): void {
    if (!this.element.isConnected) return; // disposed before the frame came
    this.show(chooseRows(this.element.clientWidth, viewportHeight()));
  }

  /** Shows these rows (top to bottom), rebuilding the keys only if they differ from the rows shown. */
  private show(ranges: readonly (readonly [number, number])[]): void {
    const next = ranges.map(([lo, hi]) => pianoLayout(lo, hi));
    const same = next.length === this.rows.length && next.every((r, i) => r.low === this.rows[i].low && r.high === this.rows[i].high);
    if (same) return;
    this.releasePointers();
    this.rows = next;
    this.build();
  }

  private build(): void {
    for (let n = 0; n < 128; n++) {
      this.keyEls[n] = null;
      this.hintEls[n] = null;
    }
    for (const r of this.rowEls) r.remove();
    this.splitEl.remove();
    const count = this.rows.length;
    this.rowEls = this.rows.map((L, i) => {
      const row = document.createElement('div');
      row.className = 'ay-piano-row';
      // Equal heights with ROW_GAP_PX between them, as hitTestRows assumes.
      const height = `((100% - ${(count - 1) * ROW_GAP_PX}px) / ${count})`;
      row.style.top = `calc(${i} * (${height} + ${ROW_GAP_PX}px))`;
      row.style.height = `calc${height}`;
      this.keysEl.append(row);
      this.buildRow(L, row);
      return row;
    });
    this.element.dataset.rows = String(count);
    const [lo, hi] = this.range;
    this.element.setAttribute('aria-label', `On-screen piano, ${noteName(lo)} to ${noteName(hi)}${count > 1 ? `, in ${count} rows` : ''}`);
    this.placeSplit();
  }

  private buildRow(L: PianoLayout, rowEl: HTMLDivElement): void {
    const pct = 100 / L.whiteCount;
    const make = (n: number): void => {
      const black = isBlackKey(n);
      const k = document.createElement('div');
      k.className = black ? 'ay-key ay-black' : 'ay-key ay-white';
      k.dataset.note = String(n);
      k.style.left = `${L.left[n] * pct}%`;
      k.style.width = `${L.width[n] * pct}%`;
      const hint = document.createElement('span');
      hint.className = 'ay-key-hint';
      hint.textContent = this.labelFor?.(n) ?? '';
      k.append(hint);
      if (this.showNames && n % 12 === 0) {
        const name = document.createElement('span');
        name.className = 'ay-key-name';
        name.textContent = noteName(n);
        k.append(name);
      }
      if (this.awaitedKeys[n] === 1) k.dataset.awaited = '';
      this.keyEls[n] = k;
      this.hintEls[n] = hint;
      this.shown[n] = SHOW_NONE;
      rowEl.append(k);
    };
    for (let i = 0; i < L.whites.length; i++) make(L.whites[i]);
    for (let i = 0; i < L.blacks.length; i++) make(L.blacks[i]);
    for (let n = L.low; n <= L.high; n++) this.refresh(n);
  }

  private refresh(note: number): void {
    const d = this.down[note];
    const show = (d & LIVE_BITS) !== 0 ? SHOW_LIVE : d !== 0 ? SHOW_FILE : this.held[note] !== 0 ? SHOW_HELD_BY_PEDAL : SHOW_NONE;
    if (show === this.shown[note]) return;
    this.shown[note] = show;
    const k = this.keyEls[note];
    if (k === null) return;
    if (show === SHOW_NONE) delete k.dataset.on;
    else k.dataset.on = SHOW_ATTR[show];
  }

  private placeSplit(): void {
    const n = this.splitNote;
    // The row that holds the note; the boundary below the piano's lowest note is not shown
    // (but the one below the first note of an upper row is: that row's left edge).
    const lowest = this.range[0];
    const k = n === null || !(n > lowest) ? -1 : this.rows.findIndex((r) => n >= r.low && n <= r.high);
    if (n === null || k < 0) {
      this.splitEl.hidden = true;
      return;
    }
    const L = this.rows[k];
    if (this.splitEl.parentElement !== this.rowEls[k]) this.rowEls[k].append(this.splitEl);
    this.splitEl.hidden = false;
    // The boundary below `note`: a white key's left edge, a black key's centre.
    const x = isBlackKey(n) ? L.left[n] + L.width[n] / 2 : L.left[n];
    this.splitEl.style.left = `${(x / L.whiteCount) * 100}%`;
    // At a row's left edge (a split at the first note of the upper row) the tag hangs inward.
    this.splitEl.classList.toggle('at-row-start', x === 0);
    this.splitEl.classList.toggle('is-tracked', this.splitTracked);
    this.splitEl.title = `Split at ${noteName(n)}: lower notes are the left hand${this.splitTracked ? ' (following the hands)' : ''}`;
  }

  private locate(e: PointerEvent): boolean {
    const r = this.rect ?? this.keysEl.getBoundingClientRect();
    if (r.width <= 0 || r.height <= 0) return false;
    return hitTestRows(this.rows, (e.clientX - r.left) / r.width, (e.clientY - r.top) / r.height, this.hit, ROW_GAP_PX / r.height);
  }

  private startNote(note: number, rawVelocity: number, time: number): void {
    this.presses[note]++;
    this.onEvent(noteOn(time, note, rawVelocity, 'screen'));
    this.setSounding(note, true, 'screen');
  }

  private endNote(note: number, time: number): void {
    if (this.presses[note] === 0) return;
    this.presses[note]--;
    if (this.presses[note] > 0) return; // another finger still holds it
    this.onEvent(noteOff(time, note, 'screen'));
    this.setSounding(note, false, 'screen');
  }

  private readonly onDown = (e: PointerEvent): void => {
    if (e.pointerType === 'mouse' && e.button !== 0) return;
    e.preventDefault();
    if (this.pointers.has(e.pointerId)) return;
    try {
      this.element.setPointerCapture(e.pointerId);
    } catch {
      // A synthetic or already-gone pointer cannot be captured; moves still arrive.
    }
    this.rect = this.keysEl.getBoundingClientRect();
    const t = saneStampMs(e.timeStamp, performance.now()) / 1000;
    if (this.locate(e)) {
      this.pointers.set(e.pointerId, this.hit.note);
      this.startNote(this.hit.note, this.hit.rawVelocity, t);
    } else {
      this.pointers.set(e.pointerId, -1);
    }
  };

  private readonly onMove = (e: PointerEvent): void => {
    const current = this.pointers.get(e.pointerId);
    if (current === undefined) return;
    const inside = this.locate(e);
    const next = inside ? this.hit.note : -1;
    if (next === current) return;
    // Glissando: the finger left one key for another (or left the keyboard).
    const t = saneStampMs(e.timeStamp, performance.now()) / 1000;
    if (current >= 0) this.endNote(current, t);
    this.pointers.set(e.pointerId, next);
    if (next >= 0) this.startNote(next, this.hit.rawVelocity, t);
  };

  private readonly onUp = (e: PointerEvent): void => {
    const current = this.pointers.get(e.pointerId);
    if (current === undefined) return;
    this.pointers.delete(e.pointerId);
    if (current >= 0) this.endNote(current, saneStampMs(e.timeStamp, performance.now()) / 1000);
    if (this.pointers.size === 0) this.rect = null;
  };

  private readonly onContextMenu = (e: Event): void => {
    e.preventDefault(); // a long press on a touch screen must not open a menu
  };
}
