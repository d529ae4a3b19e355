/**
 * Wires the stages of the data flow together on the main thread: inputs → SimClient
 * (worker) → Stage (three.js). Owns the animation loop, the settings and the messages.
 */
import type { PerformanceEvent } from '../midi/events.ts';
import { DeviceHold, InputMerge } from '../midi/merge.ts';
import {
  PH_BODY_COUNT,
  PH_SPLIT,
  POSE_BODIES_OFFSET,
  POSE_BODY_STRIDE,
  POSE_LENGTH,
  POSE_STRINGS_OFFSET,
  POSE_STRING_STRIDE,
  STRING_NAMES,
  type BuildName,
} from '../physics/layout.ts';
import { bodyIndex, buildPuppet } from '../physics/puppet.ts';
import { Stage, webglSupport, type CameraState } from '../render/stage.ts';
import { DANCE_SEED, DEFAULT_SETTINGS, sanitizeSettings, type DanceSettings } from '../sim/settings.ts';
import { ControlBar } from './bar.ts';
import { Messages } from './messages.ts';
import { releaseFocusAfterPointerUse } from './focus.ts';
import { SimClient } from './simclient.ts';
import { StatsOverlay } from './stats.ts';

export interface AppElements {
  readonly stage: HTMLElement;
  readonly bar: HTMLElement;
  readonly messages: HTMLElement;
  readonly stats: HTMLElement;
  readonly keys: HTMLElement;
}

/** What browser tests (and a curious user in the console) can read; nothing here changes the dance. */
export interface Diagnostics {
  readonly frames: () => number;
  readonly poses: () => number;
  readonly bodyCount: () => number;
  readonly build: () => BuildName;
  readonly pose: () => number[] | null;
  readonly attach: (name: (typeof STRING_NAMES)[number]) => [number, number, number] | null;
  readonly latency: () => { eventToPosted: Percentiles; eventToPose: Percentiles; eventToFrame: Percentiles };
  readonly messages: () => string[];
  readonly eventsSent: () => number;
  readonly stats: () => unknown;
  readonly injectFault: (kind: 'exception' | 'nonFinite') => void;
  readonly settings: () => DanceSettings;
  /** Canvas pixel position of a point in the live puppet's coordinates. */
  readonly project: (x: number, y: number, z: number) => [number, number] | null;
}

interface Percentiles {
  p50: number;
  p95: number;
  p99: number;
  count: number;
}


export class App {
  readonly messages: Messages;
  readonly stats: StatsOverlay;
  readonly bar: ControlBar;
  private stage: Stage | null = null;
  private sim: SimClient | null = null;
  private settings: DanceSettings;
  private bodyCount = 0;
  private drawnFrames = 0;
  private lastDrawn: Float64Array | null = null;
  private readonly poseCopy = new Float64Array(POSE_LENGTH);
  private readonly eventListeners: ((e: PerformanceEvent) => void)[] = [];
  private readonly beforeListeners: ((e: PerformanceEvent) => void)[] = [];
  private readonly playedListeners: ((e: PerformanceEvent) => void)[] = [];
  /**
   * The live sources share one dance and one sound, which know a key by its pitch alone: a
   * key is released when the last source holding it lets go (the computer's K and the
   * screen's C5), the pedal is up when no source holds it (Shift does not lift the MIDI
   * pedal), and one source's all-notes-off (a MIDI panic) ends that source's notes only.
   * The same merge as two MIDI keyboards' (merge.ts), one holder per source.
   */
  private readonly liveMerge = new InputMerge((e) => this.dispatch(e));
  private readonly fromKeys = this.liveMerge.from(new DeviceHold());
  private readonly fromScreen = this.liveMerge.from(new DeviceHold());
  private readonly fromMidi = this.liveMerge.from(new DeviceHold());
  private readonly chosenListeners: ((s: DanceSettings) => void)[] = [];
  private readonly splitListeners: ((note: number, tracked: boolean) => void)[] = [];
  private lastSplit = Number.NaN;
  private readonly settingsListeners: ((s: DanceSettings) => void)[] = [];
  private readonly frameListeners: ((now: number) => void)[] = [];
  /** The lesson view's second puppet (the teacher's), drawn into stage slot 1. */
  private second: SimClient | null = null;
  private secondFrames = 0;
  /** Seconds the live (student's) events are delayed in the dance (lesson feel); 0 outside a lesson. */
  private studentLag = 0;
  /** Latest time a delayed live event was sent with: delayed events never overtake each other. */
  private lastShifted = -Infinity;

  constructor(readonly els: AppElements, initial: Partial<DanceSettings> = {}) {
    this.settings = sanitizeSettings(initial, DEFAULT_SETTINGS).settings;
    this.messages = new Messages(els.messages);
    this.stats = new StatsOverlay(els.stats, () => this.sim);
    this.bar = new ControlBar(els.bar, this.settings, {
      onChange: (s) => {
        this.changeSettings(s);
        for (const fn of this.chosenListeners) fn(this.settings);
      },
      onToggleStats: () => this.stats.toggle(),
    });
    this.stats.onToggle = (shown) => this.bar.setStatsShown(shown);
    this.bar.setStatsShown(this.stats.visible);

    const gl = webglSupport();
    if (!gl.ok) {
      this.showNoWebGL(gl.reason);
    } else {
      try {
        this.stage = new Stage(els.stage);
        this.stage.setPuppet(buildPuppet(this.settings.build));
        // Capture phase, before the orbit controls: a press on the puppet nudges it and does not orbit.
        this.stage.canvas.addEventListener('pointerdown', (e) => this.nudgeAt(e), { capture: true });
        window.addEventListener('pointerup', () => this.stage?.setOrbitEnabled(true));
        window.addEventListener('pointercancel', () => this.stage?.setOrbitEnabled(true));
        this.followBar();
      } catch (err) {
        this.stage = null;
        this.showNoWebGL(err instanceof Error ? err.message : String(err));
      }
    }

    this.sim = new SimClient(this.settings, DANCE_SEED, {
      onReady: (build, bodyCount) => this.onPuppetReady(build, bodyCount),
      onFault: (kind, message) => {
        this.messages.show(
          'warn',
          kind === 'nonFinite'
            ? 'The puppet tangled itself and was restarted.'
            : `The simulation hit an error and restarted the puppet (${message}).`,
        );
      },
    });

    window.addEventListener('keydown', (e) => {
      // By the key's place as well as its character: where ` is a dead key (German ^, French ²)
      // e.key reads 'Dead' or another character, and the overlay could not be opened. Not the
      // Japanese keyboard's 半角/全角 key in that place, which switches the input mode.
      const place = e.code === 'Backquote' && (e.key.length === 1 || e.key === 'Dead');
      if ((e.key === '`' || place) && !e.repeat && !isTyping(e.target)) this.stats.toggle();
    });
    releaseFocusAfterPointerUse(document);
    requestAnimationFrame(this.frame);
  }

  /**
   * The control bar floats over the stage's top; when it grows (it wraps into several rows in
   * a narrow window) the stage frames the puppet below it rather than behind it. Both start
   * at the top of the same grid, so only the bar's size changes the inset (the stage follows
   * its own size); without ResizeObserver, window resizes stand in.
   */
  private followBar(): void {
    const update = (): void => {
      const bar = this.els.bar.getBoundingClientRect();
      const stage = this.els.stage.getBoundingClientRect();
      this.stage?.setTopInset(bar.bottom - stage.top);
    };
    if (typeof ResizeObserver !== 'undefined') new ResizeObserver(update).observe(this.els.bar);
    else window.addEventListener('resize', update);
    update();
  }

  /**
   * The panels (lesson, share link, take) float at the stage's bottom left. On a phone they
   * would cover the puppet, so the stage is told where they are (Stage.setOccluder) and frames
   * the puppet clear of them. Followed on their size and on any panel shown or hidden, in the
   * next frame (so a panel that opens and fills in moves the camera once).
   */
  followPanels(panels: HTMLElement): void {
    let pending = false;
    const update = (): void => {
      pending = false;
      const stage = this.els.stage.getBoundingClientRect();
      // The panels scroll inside #panels when they outgrow it: what shows is clipped to it.
      const host = panels.getBoundingClientRect();
      let left = Infinity;
      let top = Infinity;
      let right = -Infinity;
      let bottom = -Infinity;
      for (const c of panels.children) {
        if (!(c instanceof HTMLElement) || c.hidden) continue;
        const r = c.getBoundingClientRect();
        if (r.width <= 0 || r.height <= 0) continue;
        left = Math.min(left, Math.max(r.left, host.left));
        top = Math.min(top, Math.max(r.top, host.top));
        right = Math.max(right, Math.min(r.right, host.right));
        bottom = Math.max(bottom, Math.min(r.bottom, host.bottom));
      }
      const open = right > left && bottom > top;
      this.stage?.setOccluder(open ? { left: left - stage.left, top: top - stage.top, right: right - stage.left, bottom: bottom - stage.top } : null);
    };
    const schedule = (): void => {
      if (pending) return;
      pending = true;
      requestAnimationFrame(update);
    };
    if (typeof ResizeObserver !== 'undefined') {
      // Sizes are read at once (the callback runs after layout, before paint), so a resized
      // window is never drawn a frame with the panels' old place; shown/hidden panels wait for
      // the next frame, when their content is in.
      const ro = new ResizeObserver(update);
      ro.observe(panels);
      ro.observe(this.els.stage);
    }
    new MutationObserver(schedule).observe(panels, { childList: true, subtree: true, attributes: true, attributeFilter: ['hidden'] });
    window.addEventListener('resize', schedule);
    schedule();
  }

  private showNoWebGL(reason: string): void {
    const box = document.createElement('div');
    box.className = 'no-webgl';
    box.setAttribute('role', 'alert');
    const h = document.createElement('strong');
    h.textContent = 'This browser cannot draw the 3D stage.';
    const p = document.createElement('p');
    p.textContent = `${reason} The piano, the sound and files still work.`;
    box.append(h, p);
    this.els.stage.append(box);
    this.messages.show('error', 'No WebGL: the stage cannot be drawn in this browser.');
  }

  private onPuppetReady(build: BuildName, bodyCount: number): void {
    this.bodyCount = bodyCount;
    if (this.stage !== null && this.stage.puppetBuild !== build) this.stage.setPuppet(buildPuppet(build));
  }

  changeSettings(s: Partial<DanceSettings>): void {
    const next = sanitizeSettings(s, this.settings).settings;
    this.settings = next;
    // The next pose reports the split again, with whether it is tracked now (onSplit).
    this.lastSplit = Number.NaN;
    this.bar.show(next);
    this.sim?.setSettings(next);
    for (const fn of this.settingsListeners) fn(next);
  }

  onSettings(fn: (s: DanceSettings) => void): void {
    this.settingsListeners.push(fn);
  }

  /**
   * Called when the split the dance uses changes (from the worker's poses): the lowest note
   * the right hand gets, and whether it is tracked (Follow the hands) or the fixed setting.
   */
  onSplit(fn: (note: number, tracked: boolean) => void): void {
    this.splitListeners.push(fn);
  }

  /** Called after the user changed a setting in the bar (not a share link): the settings now. */
  onSettingsChosen(fn: (s: DanceSettings) => void): void {
    this.chosenListeners.push(fn);
  }

  get simClient(): SimClient | null {
    return this.sim;
  }

  get currentSettings(): DanceSettings {
    return this.settings;
  }

  /**
   * Every input funnels through here: to the worker, and to whoever listens (piano lights,
   * sound, the recorder, the lesson). Listeners always get the event as played; only the
   * dance sees a live event delayed by the lesson's lag.
   */
  input(e: PerformanceEvent): void {
    for (let i = 0; i < this.beforeListeners.length; i++) this.beforeListeners[i](e);
    for (let i = 0; i < this.playedListeners.length; i++) this.playedListeners[i](e);
    if (e.source === 'file') this.dispatch(e);
    else if (e.source === 'keys') this.fromKeys(e);
    else if (e.source === 'screen') this.fromScreen(e);
    else this.fromMidi(e);
  }

  /** An event past the live merge: to the dance (lagged in a lesson) and the onInput listeners. */
  private dispatch(e: PerformanceEvent): void {
    let sent = e;
    if (e.source !== 'file' && (this.studentLag > 0 || e.time < this.lastShifted)) {
      // Monotone: when the lag shrinks, later events wait for earlier delayed ones rather than
      // pass them (a note-off must never reach the dance before its note-on). Without a lag
      // and past the last delayed event, events go through untouched.
      const t = Math.max(e.time + this.studentLag, this.lastShifted);
      sent = { ...e, time: t };
      this.lastShifted = t;
    }
    this.sim?.sendEvent(sent);
    for (let i = 0; i < this.eventListeners.length; i++) this.eventListeners[i](e);
  }

  /** Lesson feel: delay the student's puppet by `seconds` (clamped to 0…0.5) from now on. */
  setStudentLag(seconds: number): void {
    this.studentLag = Number.isFinite(seconds) ? Math.min(0.5, Math.max(0, seconds)) : 0;
  }

  get lag(): number {
    return this.studentLag;
  }

  /** Called once per animation frame, after drawing (page time in ms, as requestAnimationFrame gives it). */
  onFrame(fn: (now: number) => void): void {
    this.frameListeners.push(fn);
  }

  /** The three.js stage, or null when WebGL is missing. */
  get stageView(): Stage | null {
    return this.stage;
  }

  /**
   * The lesson view's second puppet: its newest pose is drawn into stage slot 1 every frame
   * (the caller builds the slot with stage.setPuppet(spec, 1)). Null: none.
   */
  setSecondPuppet(sim: SimClient | null): void {
    this.second = sim;
    this.secondFrames = 0;
  }

  /** Frames drawn with the second puppet's pose since it was set. */
  get secondPuppetFrames(): number {
    return this.secondFrames;
  }

  getCamera(): CameraState | null {
    return this.stage?.getCamera() ?? null;
  }

  /**
   * The camera for a share link: the view when one has been chosen (Stage.viewChosen), else
   * null. A view the stage framed by itself fits the sender's screen, and a phone opening it
   * would crop the puppets; left out, the receiving screen frames them itself.
   */
  chosenCamera(): CameraState | null {
    return this.stage !== null && this.stage.viewChosen ? this.stage.getCamera() : null;
  }

  /**
   * Share links: the camera is clamped by the stage, never trusted. With `zoom` (the link's
   * `cz`), its angle and target are kept and its distance fitted to this screen.
   */
  setCamera(c: CameraState, zoom?: number): void {
    if (zoom !== undefined) this.stage?.setLinkedCamera(c, zoom);
    else this.stage?.setCamera(c);
  }

  /** A link without a camera: the app frames the puppets itself again (after an earlier link's view). */
  resetCamera(): void {
    this.stage?.resetFraming();
  }

  /** For a share link with a chosen view: how much closer than its own framing the camera stands (Stage.framingZoom). */
  cameraZoom(): number | null {
    return this.stage?.framingZoom() ?? null;
  }

  /**
   * Pushes the live puppet's body `name` (e.g. 'waist') at its centre, as the pointer nudge
   * does: the lesson's stumble. False when there is no such body or no pose yet.
   */
  nudgeBody(name: string, impulse: readonly [number, number, number]): boolean {
    const sim = this.sim;
    const pose = sim?.pose ?? this.lastDrawn;
    if (sim === null || pose === null || pose === undefined) return false;
    const body = bodyIndex(buildPuppet(this.settings.build), name);
    if (body < 0 || body >= pose[PH_BODY_COUNT]) return false;
    const o = POSE_BODIES_OFFSET + body * POSE_BODY_STRIDE;
    sim.nudge(body, [pose[o], pose[o + 1], pose[o + 2]], impulse);
    return true;
  }

  /**
   * Called with every event before it reaches the dance and the onInput listeners: what must
   * happen first, such as a piece giving way to live playing (it releases everything it held,
   * which must not release the note that takes over).
   */
  beforeInput(fn: (e: PerformanceEvent) => void): void {
    this.beforeListeners.push(fn);
  }

  onInput(fn: (e: PerformanceEvent) => void): void {
    this.eventListeners.push(fn);
  }

  /**
   * Called with every event as its source played it, before the live merge: what shows each
   * source's own keys (the on-screen piano's lights). The dance, the sound and the recorder
   * (onInput) get the merged events.
   */
  onPlayed(fn: (e: PerformanceEvent) => void): void {
    this.playedListeners.push(fn);
  }

  private nudgeAt(e: PointerEvent): void {
    if (this.stage === null || this.sim === null) return;
    const hit = this.stage.pick(e.clientX, e.clientY);
    if (hit === null) return;
    this.stage.setOrbitEnabled(false);
    // Push away from the viewer, a little upward: a flick of the finger. (The camera is in
    // world coordinates; the puppet is drawn at the origin except in lesson "beside" view,
    // where the small offset only tilts the push.)
    const cam = this.stage.cameraPosition();
    let dx = hit.point[0] - cam[0];
    let dz = hit.point[2] - cam[2];
    const len = Math.hypot(dx, dz) || 1;
    dx /= len;
    dz /= len;
    const strength = 0.6; // N·s: a firm flick, about 0.7 m/s on the whole puppet
    this.sim.nudge(hit.body, hit.point, [dx * strength, 0.05, dz * strength]);
    e.preventDefault();
  }

  private readonly frame = (now: number): void => {
    requestAnimationFrame(this.frame);
    try {
      const sim = this.sim;
      const pose = sim?.pose ?? null;
      if (this.stage !== null) {
        if (pose !== null && pose[PH_BODY_COUNT] === this.stage.puppetBodyCount) this.stage.drawPose(pose);
        const second = this.second?.pose ?? null;
        if (second !== null && this.stage.drawPose(second, 1)) {
          this.secondFrames++;
          this.second?.frameDrawn(second);
        }
        this.stage.render();
      }
      if (pose !== null && sim !== null) {
        const split = pose[PH_SPLIT];
        if (split !== this.lastSplit) {
          this.lastSplit = split;
          for (let i = 0; i < this.splitListeners.length; i++) this.splitListeners[i](split, this.settings.followHands);
        }
        this.lastDrawn = pose;
        this.drawnFrames++;
        sim.frameDrawn(pose);
      }
      this.stats.frame(now);
      for (let i = 0; i < this.frameListeners.length; i++) {
        try {
          this.frameListeners[i](now);
        } catch (err) {
          // One failing listener (the lesson, the recorder) must not stop the others or the drawing.
          if (this.drawnFrames % 600 === 0) this.messages.show('warn', `A frame task failed: ${String(err)}`);
        }
      }
    } catch (err) {
      // Never throw out of requestAnimationFrame (STYLE.md); say it once, keep going.
      if (this.drawnFrames % 600 === 0) this.messages.show('warn', `Drawing failed: ${String(err)}`);
    }
  };

  diagnostics(): Diagnostics {
    const pct = (s: { percentile(p: number): number; count: number }): Percentiles => ({
      p50: s.percentile(50),
      p95: s.percentile(95),
      p99: s.percentile(99),
      count: s.count,
    });
    const latest = (): Float64Array | null => {
      const p = this.sim?.pose ?? this.lastDrawn;
      if (p === null || p === undefined || p.length !== POSE_LENGTH) return null;
      this.poseCopy.set(p);
      return this.poseCopy;
    };
    return {
      frames: () => this.stage?.frameCount ?? 0,
      poses: () => this.sim?.posesReceived ?? 0,
      bodyCount: () => this.bodyCount,
      build: () => this.settings.build,
      pose: () => {
        const p = latest();
        return p === null ? null : Array.from(p);
      },
      attach: (name) => {
        const p = latest();
        const i = STRING_NAMES.indexOf(name);
        if (p === null || i < 0) return null;
        const o = POSE_STRINGS_OFFSET + i * POSE_STRING_STRIDE + 3;
        return [p[o], p[o + 1], p[o + 2]];
      },
      latency: () => ({
        eventToPosted: pct(this.sim?.eventToPosted ?? { percentile: () => NaN, count: 0 }),
        eventToPose: pct(this.sim?.eventToPose ?? { percentile: () => NaN, count: 0 }),
        eventToFrame: pct(this.sim?.eventToFrame ?? { percentile: () => NaN, count: 0 }),
      }),
      messages: () => this.messages.history.map((m) => m.text),
      eventsSent: () => this.sim?.eventsSent ?? 0,
      stats: () => this.sim?.stats ?? null,
      injectFault: (kind) => this.sim?.injectFault(kind),
      settings: () => ({ ...this.settings }),
      project: (x, y, z) => this.stage?.project(x, y, z) ?? null,
    };
  }
}

/** Keys must not play notes or toggle things while someone types in a field. */
export function isTyping(target: EventTarget | null): boolean {
  if (!(target instanceof HTMLElement)) return false;
  const tag = target.tagName;
  return tag === 'INPUT' || tag === 'TEXTAREA' || tag === 'SELECT' || target.isContentEditable;
}
