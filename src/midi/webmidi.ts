/**
 * Web MIDI input: permission, devices coming and going, one or all inputs, and the
 * bytes of each handed to the pure decoder (decode.ts). Every message becomes a
 * PerformanceEvent through `onEvent`; every change of what the user should read
 * (unsupported, waiting, refused, no keyboard, connected) goes through `onState`.
 *
 * The API is reached only through `navigator.requestMIDIAccess` (tests fake it there),
 * and handlers are the `onmidimessage` / `onstatechange` properties: setting
 * `onmidimessage` is what opens a port implicitly in every browser that has Web MIDI.
 * Devices are re-read from `access.inputs` on every `statechange`, so a keyboard
 * plugged in later gets its handler (STYLE.md: Signal misses this), and one unplugged
 * ends its notes (noteOffs at the unplug time, pedal up) before the state changes.
 */
import {
  createDeviceState,
  decodeMidiBytes,
  releaseDevice,
  saneStampMs,
  DEFAULT_MAX_STARTS_PER_SECOND,
  type MidiDeviceState,
} from './decode.ts';
import type { PerformanceEvent } from './events.ts';
import { DeviceHold, InputMerge, type EmitEvent } from './merge.ts';

export interface MidiInputInfo {
  readonly id: string;
  /** Display name: the device's name, numbered when two devices share it. */
  readonly name: string;
}

export type MidiState =
  | { readonly kind: 'idle' }
  | { readonly kind: 'unsupported' }
  | { readonly kind: 'requesting' }
  | { readonly kind: 'denied'; readonly message: string }
  | { readonly kind: 'no-devices' }
  | { readonly kind: 'connected'; readonly inputs: readonly MidiInputInfo[]; readonly selected: string | 'all' };

export interface MidiStats {
  /** `midimessage` events seen. */
  readonly messages: number;
  /** Of those, from inputs that are not selected (not decoded). */
  readonly skipped: number;
  /** Complete MIDI messages decoded. */
  readonly received: number;
  /** Note-ons and pedal-downs the flood guard dropped. */
  readonly dropped: number;
  /** Messages deliberately ignored (sysex, clock, active sensing, bends, …). */
  readonly ignored: number;
  /** Data bytes that belonged to no message. */
  readonly stray: number;
}

// The few members of the Web MIDI API used here, as structural types: a test's fake
// needs only these, and nothing depends on a DOM library's spelling of them.
interface MidiMessageLike {
  readonly data?: ArrayLike<number> | null;
  readonly timeStamp?: number;
}
type MessageHandler = (e: MidiMessageLike) => void;
interface MidiInputPortLike {
  readonly id: string;
  readonly name?: string | null;
  readonly type?: string;
  readonly state?: string;
  onmidimessage: MessageHandler | null;
}
interface MidiAccessLike {
  readonly inputs: { forEach(cb: (port: MidiInputPortLike) => void): void };
  onstatechange: ((e: { readonly timeStamp?: number }) => void) | null;
}
type RequestMidiAccess = (options?: { sysex?: boolean }) => Promise<unknown>;

interface Device {
  readonly id: string;
  port: MidiInputPortLike;
  rawName: string;
  name: string;
  readonly decoder: MidiDeviceState;
  readonly handler: MessageHandler;
  /** Where its decoder's events go: the merge of every device (merge.ts). */
  readonly emit: EmitEvent;
}

export interface MidiInputOptions {
  /** The page clock in ms (default `performance.now()`); tests drive it by hand. */
  readonly now?: () => number;
  readonly maxStartsPerSecond?: number;
}

function isAccessLike(x: unknown): x is MidiAccessLike {
  if (typeof x !== 'object' || x === null) return false;
  const inputs = (x as { inputs?: unknown }).inputs;
  return typeof inputs === 'object' && inputs !== null && typeof (inputs as { forEach?: unknown }).forEach === 'function';
}

/** The connect button's label after a refusal or failure: the messages below tell the user to press it. */
export const RETRY_LABEL = 'Try MIDI again';

/** A sentence for the user from why `requestMIDIAccess` failed. */
export function describeMidiError(err: unknown): string {
  const name = typeof err === 'object' && err !== null ? String((err as { name?: unknown }).name ?? '') : '';
  const detail = typeof err === 'object' && err !== null ? String((err as { message?: unknown }).message ?? '') : String(err);
  if (name === 'NotAllowedError' || name === 'SecurityError') {
    return `MIDI access was refused. Allow MIDI for this site in the browser’s site settings, then press “${RETRY_LABEL}”.`;
  }
  if (name === 'InvalidStateError' || name === 'AbortError') {
    return `The MIDI system could not be opened (another program may be using it). Close it and press “${RETRY_LABEL}”.`;
  }
  return detail === '' ? 'MIDI could not start.' : `MIDI could not start: ${detail}`;
}

/** The line the user reads for a state (text only: names go through textContent). */
export function describeMidiState(s: MidiState): string {
  switch (s.kind) {
    case 'idle':
      // A keyboard may well be plugged in: the page cannot see it before Connect MIDI.
      return 'Press Connect MIDI to play a MIDI keyboard, or play with your computer keys or the piano below.';
    case 'unsupported':
      return 'This browser has no Web MIDI (Safari and iOS lack it). Use Chrome, Edge or Firefox for a MIDI keyboard, or play with your computer keys.';
    case 'requesting':
      return 'Waiting for MIDI permission: answer the browser’s prompt.';
    case 'denied':
      return s.message;
    case 'no-devices':
      return 'MIDI is on, but no keyboard is plugged in. Plug one in: it will appear here.';
    case 'connected': {
      if (s.selected !== 'all') {
        const one = s.inputs.find((i) => i.id === s.selected);
        return `MIDI: ${one === undefined ? 'selected input' : one.name}`;
      }
      return s.inputs.length === 1 ? `MIDI: ${s.inputs[0].name}` : `MIDI: all ${s.inputs.length} inputs`;
    }
    default: {
      const _exhaustive: never = s;
      return _exhaustive;
    }
  }
}

function sameState(a: MidiState, b: MidiState): boolean {
  if (a.kind !== b.kind) return false;
  if (a.kind === 'denied' && b.kind === 'denied') return a.message === b.message;
  if (a.kind === 'connected' && b.kind === 'connected') {
    if (a.selected !== b.selected || a.inputs.length !== b.inputs.length) return false;
    for (let i = 0; i < a.inputs.length; i++) {
      if (a.inputs[i].id !== b.inputs[i].id || a.inputs[i].name !== b.inputs[i].name) return false;
    }
  }
  return true;
}

export class MidiInput {
  private current: MidiState = { kind: 'idle' };
  private access: MidiAccessLike | null = null;
  private pending: Promise<void> | null = null;
  private generation = 0;
  private readonly devices = new Map<string, Device>();
  private selected: string | 'all' = 'all';
  /** The input the user chose, while it is unplugged (selection fell back to all). */
  private lostSelection: string | null = null;
  private readonly listeners = new Set<(s: MidiState) => void>();
  private readonly now: () => number;
  private readonly maxStarts: number;
  private messages = 0;
  private skipped = 0;
  /** Counters of devices that have gone, so totals never go backwards. */
  private retired = { received: 0, dropped: 0, ignored: 0, stray: 0 };
  /** Every device's events, merged so one keyboard's release does not end a key another holds. */
  private readonly merge: InputMerge;
  private readonly onAccessChange = (e: { readonly timeStamp?: number }): void => {
    this.reconcile(saneStampMs(e?.timeStamp, this.now()));
  };

  constructor(
    onEvent: (e: PerformanceEvent) => void,
    private readonly onState: (s: MidiState) => void,
    options: MidiInputOptions = {},
  ) {
    this.merge = new InputMerge(onEvent);
    this.now = options.now ?? (() => performance.now());
    this.maxStarts = options.maxStartsPerSecond ?? DEFAULT_MAX_STARTS_PER_SECOND;
    // A browser without Web MIDI (Safari) says so from the start, rather than offer a Connect
    // button that can only lead there.
    const nav = (globalThis as { navigator?: { requestMIDIAccess?: unknown } }).navigator;
    if (nav === undefined || typeof nav.requestMIDIAccess !== 'function') this.current = { kind: 'unsupported' };
  }

  get state(): MidiState {
    return this.current;
  }

  get stats(): MidiStats {
    let received = this.retired.received;
    let dropped = this.retired.dropped;
    let ignored = this.retired.ignored;
    let stray = this.retired.stray;
    for (const d of this.devices.values()) {
      received += d.decoder.received;
      dropped += d.decoder.dropped;
      ignored += d.decoder.ignored;
      stray += d.decoder.stray;
    }
    return { messages: this.messages, skipped: this.skipped, received, dropped, ignored, stray };
  }

  /** Listen to state changes besides the constructor's `onState` (the control does). */
  subscribe(listener: (s: MidiState) => void): () => void {
    this.listeners.add(listener);
    return () => {
      this.listeners.delete(listener);
    };
  }

  /**
   * Ask for MIDI access (call it from a click: some browsers prompt). Resolves when the
   * state has settled; never rejects (a failure is the `denied` state).
   */
  connect(): Promise<void> {
    if (this.pending !== null) return this.pending;
    if (this.access !== null) return Promise.resolve();
    const nav = (globalThis as { navigator?: { requestMIDIAccess?: RequestMidiAccess } }).navigator;
    if (nav === undefined || typeof nav.requestMIDIAccess !== 'function') {
      this.publish({ kind: 'unsupported' });
      return Promise.resolve();
    }
    const gen = ++this.generation;
    this.publish({ kind: 'requesting' });
    let settled = false;
    const run = async (): Promise<void> => {
      try {
        const access: unknown = await nav.requestMIDIAccess!({ sysex: false });
        if (gen !== this.generation) return; // disposed while the prompt was open
        if (!isAccessLike(access)) throw new Error('the browser returned no MIDI inputs');
        this.access = access;
        access.onstatechange = this.onAccessChange;
        this.reconcile(this.now());
      } catch (err) {
        if (gen !== this.generation) return;
        this.publish({ kind: 'denied', message: describeMidiError(err) });
      } finally {
        settled = true;
        if (gen === this.generation) this.pending = null;
      }
    };
    const p = run();
    // A browser that throws at once settles before `run()` returns: keep no stale promise.
    if (!settled) this.pending = p;
    return p;
  }

  /**
   * The input the user wants: the one listened to, or one picked earlier that is unplugged now
   * (listened to again when it comes back). What to remember between visits.
   */
  get wanted(): string | 'all' {
    return this.lostSelection ?? this.selected;
  }

  /**
   * Picks `inputId` if it is there, and otherwise as soon as it is plugged in (a choice
   * remembered from an earlier visit); all inputs are listened to meanwhile.
   */
  prefer(inputId: string | 'all'): void {
    if (inputId === 'all' || this.devices.has(inputId)) this.select(inputId);
    else if (this.access !== null) {
      this.lostSelection = inputId;
      this.publishDevices();
    }
  }

  /** Listen to one input, or to all (the default). An unknown id is ignored. */
  select(inputId: string | 'all'): void {
    if (inputId !== 'all' && !this.devices.has(inputId)) return;
    this.lostSelection = null;
    if (inputId === this.selected) return;
    const t = this.now();
    // Notes held on an input that stops being listened to would never get their
    // note-off: end them now.
    for (const d of this.devices.values()) {
      if (this.listensTo(d.id) && !(inputId === 'all' || inputId === d.id)) releaseDevice(d.decoder, t, d.emit);
    }
    this.selected = inputId;
    this.publishDevices();
  }

  /** Ends every held note, lets go of the ports and returns to `idle`. */
  dispose(): void {
    this.generation++;
    this.pending = null;
    const t = this.now();
    for (const d of this.devices.values()) this.removeDevice(d, t);
    if (this.access !== null && this.access.onstatechange === this.onAccessChange) this.access.onstatechange = null;
    this.access = null;
    this.selected = 'all';
    this.lostSelection = null;
    this.publish({ kind: 'idle' });
    this.listeners.clear();
  }

  private listensTo(id: string): boolean {
    return this.selected === 'all' || this.selected === id;
  }

  private reconcile(timeMs: number): void {
    const access = this.access;
    if (access === null) return;
    const seen = new Set<string>();
    access.inputs.forEach((port) => {
      if (port === null || typeof port !== 'object' || typeof port.id !== 'string') return;
      if (port.state === 'disconnected') return; // Chrome keeps unplugged ports in the map
      if (port.type !== undefined && port.type !== 'input') return;
      seen.add(port.id);
      const rawName = typeof port.name === 'string' && port.name.trim() !== '' ? port.name.trim() : 'MIDI input';
      const known = this.devices.get(port.id);
      if (known === undefined) {
        this.addDevice(port, rawName);
        return;
      }
      known.rawName = rawName;
      if (known.port !== port) {
        if (known.port.onmidimessage === known.handler) known.port.onmidimessage = null;
        known.port = port;
      }
      // Re-set after a reconnect: setting the handler is what reopens the port.
      if (port.onmidimessage !== known.handler) port.onmidimessage = known.handler;
    });
    for (const d of [...this.devices.values()]) {
      if (!seen.has(d.id)) this.removeDevice(d, timeMs);
    }
    if (this.selected !== 'all' && !this.devices.has(this.selected)) {
      this.lostSelection = this.selected;
      this.selected = 'all';
    } else if (this.lostSelection !== null && this.devices.has(this.lostSelection)) {
      const back = this.lostSelection;
      this.lostSelection = null;
      for (const d of this.devices.values()) if (d.id !== back) releaseDevice(d.decoder, timeMs, d.emit);
      this.selected = back;
    }
    this.publishDevices();
  }

  private addDevice(port: MidiInputPortLike, rawName: string): void {
    const decoder = createDeviceState(this.maxStarts);
    const id = port.id;
    const emit = this.merge.from(new DeviceHold());
    const handler: MessageHandler = (e) => {
      this.messages++;
      if (!this.listensTo(id)) {
        this.skipped++;
        return;
      }
      decodeMidiBytes(e?.data, saneStampMs(e?.timeStamp, this.now()), decoder, emit);
    };
    const d: Device = { id, port, rawName, name: rawName, decoder, handler, emit };
    this.devices.set(id, d);
    port.onmidimessage = handler;
  }

  private removeDevice(d: Device, timeMs: number): void {
    releaseDevice(d.decoder, timeMs, d.emit);
    if (d.port.onmidimessage === d.handler) d.port.onmidimessage = null;
    this.retired.received += d.decoder.received;
    this.retired.dropped += d.decoder.dropped;
    this.retired.ignored += d.decoder.ignored;
    this.retired.stray += d.decoder.stray;
    this.devices.delete(d.id);
  }

  private publishDevices(): void {
    if (this.access === null) return;
    if (this.devices.size === 0) {
      this.publish({ kind: 'no-devices' });
      return;
    }
    // Two identical keyboards get "Name (1)" and "Name (2)", numbered in the order of their
    // port ids, so a keyboard unplugged and plugged back keeps its number (numbered in the
    // order they came, it swapped with the other one, and the messages named the wrong one).
    const inputs: MidiInputInfo[] = [];
    for (const d of this.devices.values()) {
      let twins = 0;
      let before = 0;
      for (const o of this.devices.values()) {
        if (o.rawName !== d.rawName) continue;
        twins++;
        if (o.id < d.id) before++;
      }
      d.name = twins > 1 ? `${d.rawName} (${before + 1})` : d.rawName;
      inputs.push({ id: d.id, name: d.name });
    }
    this.publish({ kind: 'connected', inputs, selected: this.selected });
  }

  private publish(s: MidiState): void {
    if (sameState(this.current, s)) return;
    this.current = s;
    this.onState(s);
    for (const l of this.listeners) l(s);
  }
}

// ---------------------------------------------------------------------------
// The control: Connect button, one readable line, and the input selector.

export interface MidiControl {
  readonly element: HTMLElement;
  dispose(): void;
}

const CONTROL_STYLE_ID = 'ay-midi-style';
const CONTROL_CSS = `
.ay-midi { display: flex; align-items: center; gap: 0.6em; min-width: 0; font: 13px/1.3 system-ui, sans-serif; color: #c9ccd6; }
.ay-midi-connect { font: inherit; color: #e8e9ef; background: #2a2d38; border: 1px solid #434759; border-radius: 6px; padding: 0.3em 0.8em; cursor: pointer; white-space: nowrap; }
.ay-midi-connect:hover { background: #343848; }
.ay-midi-connect:focus-visible, .ay-midi-select:focus-visible { outline: 2px solid #d9a75b; outline-offset: 1px; }
.ay-midi-connect:disabled { opacity: 0.55; cursor: default; }
.ay-midi-status { min-width: 0; overflow: hidden; text-overflow: ellipsis; white-space: nowrap; }
.ay-midi-status::before { content: ''; display: inline-block; width: 0.55em; height: 0.55em; border-radius: 50%; margin-right: 0.45em; background: #5c6070; vertical-align: 0.05em; }
.ay-midi[data-state='connected'] .ay-midi-status::before { background: #7fc47a; }
.ay-midi[data-state='requesting'] .ay-midi-status::before, .ay-midi[data-state='no-devices'] .ay-midi-status::before { background: #d9a75b; }
.ay-midi[data-state='denied'] .ay-midi-status::before, .ay-midi[data-state='unsupported'] .ay-midi-status::before { background: #d0675f; }
.ay-midi[data-state='denied'] .ay-midi-status, .ay-midi[data-state='unsupported'] .ay-midi-status { white-space: normal; }
@media (max-width: 600px) { .ay-midi-status { white-space: normal; } }
.ay-midi-select { font: inherit; color: #e8e9ef; background: #22252f; border: 1px solid #434759; border-radius: 6px; padding: 0.2em 0.4em; max-width: 16em; }
.ay-midi-select[hidden], .ay-midi-connect[hidden] { display: none; }
`;

function injectStyle(id: string, css: string): void {
  if (typeof document === 'undefined' || document.getElementById(id) !== null) return;
  const style = document.createElement('style');
  style.id = id;
  style.textContent = css;
  document.head.append(style);
}

/**
 * Renders the MIDI control into `container` and keeps it in step with `midi`.
 * Device names only ever reach the page through `textContent`.
 */
export function createMidiControl(container: HTMLElement, midi: MidiInput): MidiControl {
  injectStyle(CONTROL_STYLE_ID, CONTROL_CSS);
  const root = document.createElement('div');
  root.className = 'ay-midi';
  const button = document.createElement('button');
  button.type = 'button';
  button.className = 'ay-midi-connect';
  const status = document.createElement('span');
  status.className = 'ay-midi-status';
  status.setAttribute('role', 'status');
  status.setAttribute('aria-live', 'polite');
  const select = document.createElement('select');
  select.className = 'ay-midi-select';
  select.setAttribute('aria-label', 'MIDI input');
  root.append(button, status, select);
  container.append(root);

  let optionsKey = '';
  // The status line takes the focus when the button that had it goes away (connected), so a
  // keyboard or screen-reader user is not thrown back to the top of the page.
  status.tabIndex = -1;
  const render = (s: MidiState): void => {
    const hadFocus = document.activeElement === button;
    try {
      show(s);
    } finally {
      if (hadFocus && button.hidden) (select.hidden ? status : select).focus();
    }
  };
  const show = (s: MidiState): void => {
    root.dataset.state = s.kind;
    status.textContent = describeMidiState(s);
    status.title = s.kind === 'connected' ? s.inputs.map((i) => i.name).join('\n') : '';
    button.hidden = s.kind === 'connected' || s.kind === 'no-devices' || s.kind === 'unsupported';
    button.disabled = s.kind === 'requesting';
    button.textContent = s.kind === 'denied' ? RETRY_LABEL : 'Connect MIDI';
    if (s.kind !== 'connected' || s.inputs.length < 2) {
      select.hidden = true;
      return;
    }
    select.hidden = false;
    const key = s.inputs.map((i) => `${i.id}\u0000${i.name}`).join('\u0001');
    if (key !== optionsKey) {
      optionsKey = key;
      select.replaceChildren();
      const all = document.createElement('option');
      all.value = 'all';
      all.textContent = `All inputs (${s.inputs.length})`;
      select.append(all);
      for (const i of s.inputs) {
        const o = document.createElement('option');
        o.value = i.id;
        o.textContent = i.name;
        select.append(o);
      }
    }
    select.value = s.selected;
  };
  const onClick = (): void => {
    void midi.connect();
  };
  const onChange = (): void => {
    midi.select(select.value);
  };
  button.addEventListener('click', onClick);
  select.addEventListener('change', onChange);
  const unsubscribe = midi.subscribe(render);
  render(midi.state);
  return {
    element: root,
    dispose(): void {
      unsubscribe();
      button.removeEventListener('click', onClick);
      select.removeEventListener('change', onChange);
      root.remove();
    },
  };
}
