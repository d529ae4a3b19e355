/**
 * File playback on the page: a Transport (pure) driven by a 25 ms timer on the page's
 * clock, its events sent to a piano voice scheduled ahead on the AudioContext's clock,
 * and to the dance stamped with the page time at which they are *heard* (issue 4 item 7).
 * Without an AudioContext yet (no user gesture) the dance goes on, muted, on the page
 * clock alone. docs/player.md describes the sync.
 *
 * Thin on purpose: everything that decides what plays when is in transport.ts. This file
 * touches no DOM; the clock and the timer can be handed in, so Node tests drive it.
 */
import type { PerformanceEvent } from '../midi/events.ts';
import type { Piece } from './piece.ts';
import { Transport, type Loop, type ScheduledEvent, type TransportOutput } from './transport.ts';

/** What the player needs of a piano (src/audio's PianoVoice and Synth both fit). Times are AudioContext seconds. */
export interface PlaybackVoice {
  noteOn(note: number, velocity01: number, when?: number): void;
  noteOff(note: number, when?: number): void;
  setPedal(down: boolean, when?: number): void;
  allNotesOff(when?: number): void;
}

/** What the player reads of an AudioContext. */
export interface AudioClockLike {
  readonly currentTime: number;
  readonly state: string;
}

export interface PlayerAudio {
  readonly ctx: AudioClockLike;
  readonly voice: PlaybackVoice;
  /**
   * Page time (s) at which a sound started at context time `t` is heard (src/audio's
   * `audioToPageTime(ctx, t)`: the context↔page clock offset plus the output latency).
   */
  readonly toPage: (contextTime: number) => number;
}

export interface BeatGrid {
  /** Tempo map in page-clock seconds from `offset` (piece tempos scaled by the rate): TempoGrid's input. */
  readonly tempos: readonly { readonly time: number; readonly bpm: number }[];
  /** Page time at which piece time 0 would play on the stretch now heard. */
  readonly offset: number;
}

export interface PlayerHooks {
  /** Every event, ahead of time, stamped with the page time it is heard at: for the simulation's queue. */
  readonly onEvent?: (ev: PerformanceEvent) => void;
  /** Events given to onEvent with a time after `pageTime` are void: wire to SimClient.flush(pageTime). */
  readonly onRetract?: (pageTime: number) => void;
  /** Each event when it is heard (from the timer): for the on-screen piano. */
  readonly onHeard?: (ev: PerformanceEvent) => void;
  /** The §4.5 beat grid of what is heard changed (play, seek, tempo, loop wrap); null when playback stopped. */
  readonly onBeatGrid?: (grid: BeatGrid | null) => void;
  /** Playing/paused, piece, tempo or loop changed (for the transport bar). */
  readonly onState?: () => void;
  /**
   * The piece starts at page time `pageTime` (play, or a seek while playing): wire to
   * SimClient.anchor, so the dance counts its steps from the piece's start (Simulation.anchor).
   */
  readonly onAnchor?: (pageTime: number) => void;
}

export interface PlayerOptions {
  /** Page clock, seconds (default performance.now() / 1000). */
  readonly now?: () => number;
  readonly setInterval?: (fn: () => void, ms: number) => unknown;
  readonly clearInterval?: (id: unknown) => void;
  /** Timer period, ms (default 25). */
  readonly tickMs?: number;
  /** How far ahead of what is heard events are scheduled, s (default 0.15; raised when the timer runs late). */
  readonly horizon?: number;
}

export const DEFAULT_TICK_MS = 25;
export const DEFAULT_HORIZON_S = 0.15;
/** The horizon never grows beyond this, however late the timer (a throttled background tab). */
export const MAX_HORIZON_S = 1.5;
/**
 * Extra time before a play, seek or loop jump takes effect, s: the audio must be started
 * before it is heard, and the timer's call costs a little.
 */
export const START_LEAD_S = 0.03;

const CHANNELS = 16;

export class Player {
  private transport: Transport | null = null;
  private audio: PlayerAudio | null = null;
  private readonly now: () => number;
  private readonly setTimer: (fn: () => void, ms: number) => unknown;
  private readonly clearTimer: (id: unknown) => void;
  private readonly tickMs: number;
  private readonly baseHorizon: number;
  private timer: unknown = null;
  private lastTick = -Infinity;
  private tickGap = 0;
  private heard: PerformanceEvent[] = [];
  private heardHead = 0;
  private readonly pedal = new Uint8Array(CHANNELS);
  private voicePedal = false;
  /** What onBeatGrid was last told: nothing yet, null, or the grid of (offset, rate). */
  private gridState: 'never' | 'none' | 'grid' = 'never';
  private gridOffset = 0;
  private gridRate = 1;
  private wasPlaying = false;
  /** Start again at the end (the built-in demo dances on until someone plays). */
  repeat = false;
  /** Inside giveWay's pause: its releases are not delivered. */
  private givingWay = false;

  private readonly out: TransportOutput = {
    event: (ev) => this.deliver(ev),
    retract: (t) => this.retract(t),
  };

  constructor(
    private readonly hooks: PlayerHooks = {},
    options: PlayerOptions = {},
  ) {
    this.now = options.now ?? (() => performance.now() / 1000);
    this.setTimer = options.setInterval ?? ((fn, ms) => setInterval(fn, ms));
    this.clearTimer = options.clearInterval ?? ((id) => clearInterval(id as ReturnType<typeof setInterval>));
    this.tickMs = options.tickMs ?? DEFAULT_TICK_MS;
    this.baseHorizon = options.horizon ?? DEFAULT_HORIZON_S;
  }

  get piece(): Piece | null {
    return this.transport?.piece ?? null;
  }

  get playing(): boolean {
    return this.transport?.playing ?? false;
  }

  get rate(): number {
    return this.transport?.rate ?? 1;
  }

  get loop(): Loop | null {
    return this.transport?.loop ?? null;
  }

  get duration(): number {
    return this.transport?.duration ?? 0;
  }

  /** True while nothing can be heard: no AudioContext yet, or it is not running (the autoplay policy). */
  get muted(): boolean {
    return this.audio === null || this.audio.ctx.state !== 'running';
  }

  /** The piece position heard now, s. */
  position(): number {
    return this.transport?.position(this.now()) ?? 0;
  }

  /**
   * How much later than the page clock's now a sound started now is heard, s (0 without
   * audio). Page times from the transport are heard times, so the audio is started this
   * much earlier.
   */
  heardLead(): number {
    const a = this.audio;
    if (a === null || a.ctx.state !== 'running') return 0;
    const lead = a.toPage(a.ctx.currentTime) - this.now();
    return lead > 0 && lead < 1 ? lead : 0;
  }

  /** A new piece (or none), stopped at its start; tempo kept, loop cleared. */
  load(piece: Piece | null): void {
    const rate = this.rate;
    if (this.transport !== null && this.transport.playing) this.transport.pause(this.cutTime(), this.out);
    this.transport = piece === null ? null : new Transport(piece);
    if (this.transport !== null && rate !== 1) this.transport.setRate(rate, this.now(), this.out);
    this.afterChange();
  }

  /** Sound from now on goes to this audio (null: muted). Called once the user's gesture has made an AudioContext. */
  attachAudio(audio: PlayerAudio | null): void {
    if (this.audio !== null && this.audio !== audio) this.audio.voice.allNotesOff();
    this.audio = audio;
    this.voicePedal = false;
    this.hooks.onState?.();
  }

  play(): void {
    const t = this.transport;
    if (t === null || t.playing) return;
    t.play(this.cutTime(), this.out);
    this.anchor();
    this.afterChange();
    this.tick();
  }

  pause(): void {
    const t = this.transport;
    if (t === null || !t.playing) return;
    t.pause(this.cutTime(), this.out);
    this.afterChange();
  }

  /**
   * Pause because live playing takes over (issue 4 item 8), before the live note goes out.
   * The retraction already silences the voice and releases every string (the simulation's
   * flush); the piece's own releases, stamped at the cut's heard time, a few ms after the
   * live note, are not sent: a note-off for a pitch the piece held would end the live key
   * struck on it, in the dance and in the shared voice. They still reach the piano's lights
   * (onHeard), which keep the piece's notes apart from the live ones.
   */
  giveWay(): void {
    const t = this.transport;
    if (t === null || !t.playing) return;
    this.givingWay = true;
    try {
      t.pause(this.cutTime(), this.out);
    } finally {
      this.givingWay = false;
    }
    this.afterChange();
  }

  toggle(): void {
    if (this.playing) this.pause();
    else this.play();
  }

  seek(pos: number): void {
    const t = this.transport;
    if (t === null) return;
    t.seek(pos, this.cutTime(), this.out);
    this.anchor();
    this.afterChange();
    this.tick();
  }

  private anchor(): void {
    const at = this.transport?.startedAt ?? NaN;
    if (Number.isFinite(at)) this.hooks.onAnchor?.(at);
  }

  setRate(rate: number): void {
    const t = this.transport;
    if (t === null) return;
    t.setRate(rate, this.now(), this.out);
    this.afterChange();
  }

  /** Loop [a, b) (piece seconds) or, with null, stop looping; false when too short. */
  setLoop(loop: Loop | null): boolean {
    const t = this.transport;
    if (t === null) return false;
    const ok = t.setLoop(loop, this.cutTime(), this.out);
    this.afterChange();
    return ok;
  }

  dispose(): void {
    this.pause();
    this.stopTimer();
    this.flushHeard(Infinity);
  }

  /** One timer tick (public so tests and a rAF loop can call it too). */
  tick(): void {
    const now = this.now();
    if (this.lastTick > -Infinity) this.tickGap = now - this.lastTick;
    this.lastTick = now;
    const t = this.transport;
    if (t !== null) {
      // A late timer (a background tab) gets a longer horizon, so the music does not break up.
      let horizon = this.baseHorizon;
      if (this.tickGap * 2 > horizon) horizon = Math.min(MAX_HORIZON_S, this.tickGap * 2);
      const was = t.playing;
      t.schedule(now, horizon + this.heardLead(), this.out);
      if (was && !t.playing) {
        if (this.repeat) t.play(this.cutTime(), this.out);
        this.afterChange();
      }
    }
    this.flushHeard(now);
    this.updateGrid(now);
    if (!this.playing && this.heardHead >= this.heard.length) this.stopTimer();
  }

  // -------------------------------------------------------------------------------------

  /** Page time of the earliest heard instant a change can still reach. */
  private cutTime(): number {
    return this.now() + this.heardLead() + START_LEAD_S;
  }

  private afterChange(): void {
    if (this.playing || this.heardHead < this.heard.length) this.startTimer();
    if (this.playing !== this.wasPlaying && !this.playing) this.updateGrid(this.now());
    this.wasPlaying = this.playing;
    this.hooks.onState?.();
  }

  private startTimer(): void {
    if (this.timer !== null) return;
    this.lastTick = -Infinity;
    this.timer = this.setTimer(() => this.tick(), this.tickMs);
  }

  private stopTimer(): void {
    if (this.timer === null) return;
    this.clearTimer(this.timer);
    this.timer = null;
  }

  private deliver(ev: ScheduledEvent): void {
    if (this.givingWay) {
      // giveWay: the cut's releases go to neither the dance nor the voice (see there), but the
      // piano hears them, or the notes heard before the cut would stay lit for good.
      this.heard.push(ev.event);
      return;
    }
    const a = this.audio;
    if (a !== null && a.ctx.state === 'running') this.sound(a, ev);
    this.hooks.onEvent?.(ev.event);
    this.heard.push(ev.event);
  }

  private sound(a: PlayerAudio, ev: ScheduledEvent): void {
    const c = a.ctx.currentTime;
    // The context time whose sound is heard at ev.pageTime (toPage is c ↦ c + offset + latency).
    const when = c + (ev.pageTime - a.toPage(c));
    const e = ev.event;
    switch (e.kind) {
      case 'noteOn':
        a.voice.noteOn(e.note, e.velocity, when);
        return;
      case 'noteOff':
        a.voice.noteOff(e.note, when);
        return;
      case 'pedal': {
        // One piano, one pedal: it is down while any channel holds it.
        this.pedal[e.channel] = e.down ? 1 : 0;
        let any = false;
        for (let k = 0; k < CHANNELS; k++) if (this.pedal[k] !== 0) any = true;
        if (any !== this.voicePedal) {
          this.voicePedal = any;
          a.voice.setPedal(any, when);
        }
        return;
      }
      case 'allNotesOff':
        a.voice.allNotesOff(when);
        this.pedal.fill(0);
        this.voicePedal = false;
        return;
      default: {
        const _exhaustive: never = e;
        return _exhaustive;
      }
    }
  }

  private retract(t: number): void {
    const a = this.audio;
    if (a !== null && a.ctx.state === 'running') {
      const c = a.ctx.currentTime;
      // Silences what sounds at t and what was to start after it; the pedal comes up too.
      a.voice.allNotesOff(c + (t - a.toPage(c)));
      this.voicePedal = false;
    }
    this.pedal.fill(0);
    this.hooks.onRetract?.(t);
    let n = this.heard.length;
    while (n > this.heardHead && this.heard[n - 1].time > t) n--;
    this.heard.length = n;
  }

  private flushHeard(now: number): void {
    const q = this.heard;
    let h = this.heardHead;
    const onHeard = this.hooks.onHeard;
    while (h < q.length && q[h].time <= now) {
      const e = q[h++];
      onHeard?.(e);
    }
    if (h === q.length) {
      q.length = 0;
      h = 0;
    } else if (h > 512) {
      q.splice(0, h);
      h = 0;
    }
    this.heardHead = h;
  }

  private updateGrid(now: number): void {
    const hook = this.hooks.onBeatGrid;
    const t = this.transport;
    const span = t?.spanAt(now) ?? null;
    if (span === null || t === null) {
      if (this.gridState !== 'none') {
        this.gridState = 'none';
        hook?.(null);
      }
      return;
    }
    if (this.gridState === 'grid' && span.offset === this.gridOffset && span.rate === this.gridRate) return;
    this.gridState = 'grid';
    this.gridOffset = span.offset;
    this.gridRate = span.rate;
    const r = span.rate;
    hook?.({ tempos: t.piece.tempos.map((x) => ({ time: x.time / r, bpm: x.bpm * r })), offset: span.offset });
  }
}
