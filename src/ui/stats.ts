/**
 * The stats overlay a user can toggle (button or the ` key): frame rate, solver cost,
 * and latency from an input's time stamp to the first pose and to the drawn frame.
 */
import type { SimClient } from './simclient.ts';

function fmt(v: number, digits = 1): string {
  return Number.isFinite(v) ? v.toFixed(digits) : '–';
}

export class StatsOverlay {
  private frames = 0;
  private windowStart = performance.now();
  private fps = 0;
  private lastText = 0;
  private readonly lines: (() => string | null)[] = [];

  constructor(private readonly el: HTMLElement, private readonly sim: () => SimClient | null) {}

  get visible(): boolean {
    return !this.el.hidden;
  }

  /** One more line (null: none now), e.g. the MIDI keyboards' counts. */
  addLine(line: () => string | null): void {
    this.lines.push(line);
  }

  /** Called with each change of visibility (the Stats button's pressed state follows it). */
  onToggle: (shown: boolean) => void = () => {};

  toggle(show = !this.visible): void {
    this.el.hidden = !show;
    this.onToggle(show);
  }

  /** Called once per drawn frame; repaints its text at most 4× a second. */
  frame(now: number): void {
    this.frames++;
    if (now - this.windowStart >= 1000) {
      this.fps = (this.frames * 1000) / (now - this.windowStart);
      this.frames = 0;
      this.windowStart = now;
    }
    if (this.el.hidden || now - this.lastText < 250) return;
    this.lastText = now;
    const sim = this.sim();
    if (sim === null) return;
    const st = sim.stats;
    const w = sim.eventToPosted;
    const a = sim.eventToPose;
    const b = sim.eventToFrame;
    let more = '';
    for (const line of this.lines) {
      const text = line();
      if (text !== null) more += `\n${text}`;
    }
    this.el.textContent =
      `${fmt(this.fps, 0)} fps · solver ${st ? fmt(st.usPerFrame, 0) : '–'} µs per 1/60 s · ${st ? fmt(st.stepsPerSecond, 0) : '–'} steps/s\n` +
      `event → posted p50 ${fmt(w.percentile(50))} · p95 ${fmt(w.percentile(95))} · p99 ${fmt(w.percentile(99))} ms (worker)\n` +
      `event → pose  p50 ${fmt(a.percentile(50))} · p95 ${fmt(a.percentile(95))} · p99 ${fmt(a.percentile(99))} ms (${a.count})\n` +
      `event → frame p50 ${fmt(b.percentile(50))} · p95 ${fmt(b.percentile(95))} · p99 ${fmt(b.percentile(99))} ms (${b.count})\n` +
      `events sent ${sim.eventsSent} · in the worker's queue ${st?.queued ?? 0} · dropped there ${st?.dropped ?? 0}` +
      more;
  }
}
