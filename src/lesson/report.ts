/**
 * After a take (issue 5 item 8): the alignment as a compact report — totals, per phrase,
 * markers for each wrong, missed and extra note — a plain-text summary, and the layout of
 * the timeline the view draws (pure: positions in percent, colours as CSS strings).
 * docs/lesson.md "Report" states the thresholds.
 */
import { type Alignment, NOTE_EXTRA, NOTE_MISSED, NOTE_WRONG, type PhraseStats } from './align.ts';

export type Grade = 'good' | 'fair' | 'poor';

export interface PhraseReport {
  readonly index: number;
  /** Reference seconds. */
  readonly start: number;
  readonly end: number;
  readonly notes: number;
  readonly matched: number;
  readonly missed: number;
  readonly wrong: number;
  readonly extra: number;
  /** Tempo-normalised timing (ms, late positive): mean, mean magnitude, the worst with its sign. */
  readonly timingMeanMs: number;
  readonly timingMeanAbsMs: number;
  readonly timingMaxMs: number;
  /** Raw timing (ms) at the reference's tempo. */
  readonly rawTimingMeanMs: number;
  readonly rawTimingMaxMs: number;
  /** Played minus reference velocity, mean (MIDI units; negative: softer). */
  readonly velocityMean: number;
  readonly velocityMeanAbs: number;
  readonly grade: Grade;
}

export interface ReportMarker {
  /** Reference seconds (an extra note: where the tempo fit puts it). */
  readonly time: number;
  readonly kind: 'missed' | 'wrong' | 'extra';
  /** The reference pitch (missed, wrong) or the played one (extra). */
  readonly pitch: number;
  /** The pitch played instead (wrong only). */
  readonly played: number | undefined;
  readonly phrase: number;
}

export interface LessonReport {
  /** Reference seconds covered. */
  readonly start: number;
  readonly end: number;
  /** Performance seconds per reference second (1.1: 10 % slower). */
  readonly tempoScale: number;
  /** The transport's tempo during the take (ReportOptions.practiceRate); the tempo is judged against it. */
  readonly practiceRate: number;
  readonly totals: PhraseReport;
  readonly phrases: readonly PhraseReport[];
  /** In time order. */
  readonly markers: readonly ReportMarker[];
  /** The phrase with the most to practise (errors first, then timing); -1 when all are good. */
  readonly hardest: number;
}

export interface ReportOptions {
  /** Mean timing magnitude (ms) up to which a phrase is 'good' (default 30). */
  readonly goodMs?: number;
  /** …and up to which it is 'fair' (default 70). */
  readonly fairMs?: number;
  /**
   * The transport's tempo the take was practised at (default 1): at ×0.75 a take at exactly
   * that tempo is "at the practice tempo", not slower than the written one.
   */
  readonly practiceRate?: number;
}

/** Beyond this the colour of a timing deviation no longer changes (ms). */
export const TIMING_COLOUR_FULL_MS = 100;

function phraseReport(p: PhraseStats, goodMs: number, fairMs: number): PhraseReport {
  const errors = p.missed + p.wrong + p.extra;
  const abs = p.timing.meanAbsMs;
  // A phrase with errors in more than one note in ten is poor; any error makes it at best fair.
  const grade: Grade = errors * 10 > Math.max(1, p.notes) || abs > fairMs ? 'poor' : errors > 0 || abs > goodMs ? 'fair' : 'good';
  return {
    index: p.index,
    start: p.start,
    end: p.end,
    notes: p.notes,
    matched: p.matched,
    missed: p.missed,
    wrong: p.wrong,
    extra: p.extra,
    timingMeanMs: p.timing.meanMs,
    timingMeanAbsMs: abs,
    timingMaxMs: p.timing.maxMs,
    rawTimingMeanMs: p.rawTiming.meanMs,
    rawTimingMaxMs: p.rawTiming.maxMs,
    velocityMean: p.velocityMean,
    velocityMeanAbs: p.velocityMeanAbs,
    grade,
  };
}

export function makeReport(a: Alignment, options: ReportOptions = {}): LessonReport {
  const goodMs = options.goodMs ?? 30;
  const fairMs = options.fairMs ?? 70;
  const phrases = a.phrases.map((p) => phraseReport(p, goodMs, fairMs));
  const markers: ReportMarker[] = [];
  for (let i = 0; i < a.ref.length; i++) {
    const s = a.refStatus[i];
    if (s === NOTE_MISSED) markers.push({ time: a.ref[i].time, kind: 'missed', pitch: a.ref[i].pitch, played: undefined, phrase: a.refPhrase[i] });
    else if (s === NOTE_WRONG) markers.push({ time: a.ref[i].time, kind: 'wrong', pitch: a.ref[i].pitch, played: a.perf[a.refPartner[i]].pitch, phrase: a.refPhrase[i] });
  }
  for (let j = 0; j < a.perf.length; j++) {
    if (a.perfStatus[j] !== NOTE_EXTRA) continue;
    markers.push({ time: (a.perf[j].time - a.tempo.offset) / a.tempo.scale, kind: 'extra', pitch: a.perf[j].pitch, played: undefined, phrase: a.perfPhrase[j] });
  }
  markers.sort((x, y) => x.time - y.time || x.pitch - y.pitch);
  let hardest = -1;
  let worst = 0;
  for (const p of phrases) {
    if (p.grade === 'good') continue;
    // Errors weigh as a note 100 ms off each.
    const score = (p.missed + p.wrong + p.extra) * 100 + p.timingMeanAbsMs * p.matched;
    if (score > worst) {
      worst = score;
      hardest = p.index;
    }
  }
  const totals = phraseReport(a.total, goodMs, fairMs);
  let start = a.total.start;
  let end = a.total.end;
  for (const m of markers) {
    if (m.time < start) start = m.time;
    if (m.time > end) end = m.time;
  }
  const rate = options.practiceRate;
  const practiceRate = rate !== undefined && Number.isFinite(rate) && rate > 0 ? rate : 1;
  return { start, end, tempoScale: a.tempo.scale, practiceRate, totals, phrases, markers, hardest };
}

/** "12 ms late", "30 ms early", "on time" (within 1 ms). */
export function describeTiming(ms: number): string {
  const r = Math.round(ms);
  if (r === 0) return 'on time';
  return r > 0 ? `${r} ms late` : `${-r} ms early`;
}

/**
 * The take's tempo against the reference's. `scale` is a ratio of durations (2: the take
 * took twice as long), so the tempo is 1/scale of the reference's: 2 is "50 % slower" (half
 * the tempo), not "100 % slower", which would be a tempo of zero.
 */
export function describeTempo(scale: number, practiceRate = 1): string {
  // Against the tempo practised at: at ×0.75 the expected take lasts 1/0.75 of the reference.
  const tempo = 1 / (scale * practiceRate);
  const pct = Math.round(Math.abs(tempo - 1) * 100);
  const against = practiceRate === 1 ? 'the reference' : `the practice tempo (×${Math.round(practiceRate * 100) / 100})`;
  if (pct === 0) return practiceRate === 1 ? 'at the reference’s tempo' : `at ${against}`;
  return tempo < 1 ? `${pct} % slower than ${against}` : `${pct} % faster than ${against}`;
}

/** m:ss */
export function clock(s: number): string {
  const t = Math.max(0, Math.floor(s + 1e-6));
  return `${Math.floor(t / 60)}:${String(t % 60).padStart(2, '0')}`;
}

function counts(p: PhraseReport): string {
  const parts: string[] = [];
  if (p.missed > 0) parts.push(`${p.missed} missed`);
  if (p.wrong > 0) parts.push(`${p.wrong} wrong`);
  if (p.extra > 0) parts.push(`${p.extra} extra`);
  return parts.length === 0 ? 'no wrong or missed notes' : parts.join(', ');
}

function dynamics(v: number): string {
  const r = Math.round(v);
  if (Math.abs(r) < 3) return 'dynamics as written';
  return r > 0 ? `${r} louder on average` : `${-r} softer on average`;
}

/** The report in plain sentences, one line each (for a screen reader, a copy, a log). */
export function reportText(r: LessonReport): string {
  const t = r.totals;
  const lines: string[] = [];
  const pct = t.notes > 0 ? Math.round((100 * t.matched) / t.notes) : 0;
  lines.push(`${t.notes} notes: ${t.matched} played right (${pct} %), ${t.missed} missed, ${t.wrong} wrong, ${t.extra} extra.`);
  lines.push(`Tempo: ${describeTempo(r.tempoScale, r.practiceRate)}${Math.abs(r.tempoScale - 1) >= 0.005 ? '; timing below is measured at your tempo' : ''}.`);
  if (t.matched > 0) {
    lines.push(`Timing: ${describeTiming(t.timingMeanMs)} on average, ${Math.round(t.timingMeanAbsMs)} ms off per note; ${dynamics(t.velocityMean)}.`);
  }
  for (const p of r.phrases) {
    const timing = p.matched > 0 ? `; ${describeTiming(p.timingMeanMs)} on average, at worst ${describeTiming(p.timingMaxMs)}` : '';
    lines.push(`Phrase ${p.index + 1} (${clock(p.start)}–${clock(p.end)}): ${counts(p)}${timing}.`);
  }
  if (r.hardest >= 0) lines.push(`Practise phrase ${r.hardest + 1} most.`);
  else if (r.phrases.length > 0) lines.push('Every phrase was good.');
  return lines.join('\n');
}

/**
 * A timing deviation as a colour: green on time, turning red when late and blue when early,
 * fully by TIMING_COLOUR_FULL_MS.
 */
export function timingColour(ms: number): string {
  const f = Math.min(1, Math.abs(ms) / TIMING_COLOUR_FULL_MS);
  const hue = ms >= 0 ? 140 - 140 * f : 140 + 80 * f;
  return `hsl(${Math.round(hue)}, 65%, ${Math.round(42 + 6 * f)}%)`;
}

export const MARKER_COLOURS: Readonly<Record<ReportMarker['kind'], string>> = {
  missed: '#555b66',
  wrong: '#d0342c',
  extra: '#8a4fd0',
};

export interface TimelineBar {
  readonly phrase: number;
  /** Percent of the timeline's width. */
  readonly left: number;
  readonly width: number;
  /** Percent of the bar area's height: the mean timing magnitude, at least a sliver. */
  readonly height: number;
  /** True: the bar goes up (late); false: down (early). */
  readonly late: boolean;
  readonly colour: string;
  /** Short text drawn in or by the bar. */
  readonly label: string;
  /** Longer text (a tooltip). */
  readonly detail: string;
}

export interface TimelineMark {
  readonly left: number;
  readonly kind: ReportMarker['kind'];
  readonly colour: string;
  readonly label: string;
}

export interface TimelineLayout {
  readonly bars: readonly TimelineBar[];
  readonly marks: readonly TimelineMark[];
}

const NOTE_NAMES = ['C', 'C♯', 'D', 'E♭', 'E', 'F', 'F♯', 'G', 'A♭', 'A', 'B♭', 'B'];

/** "C4" for 60. */
export function noteName(pitch: number): string {
  return `${NOTE_NAMES[pitch % 12]}${Math.floor(pitch / 12) - 1}`;
}

/** Where the view draws what: phrase bars along the reference's time, markers under them. */
export function layoutTimeline(r: LessonReport): TimelineLayout {
  const span = r.end - r.start > 0 ? r.end - r.start : 1;
  const x = (t: number): number => Math.min(100, Math.max(0, ((t - r.start) / span) * 100));
  const bars = r.phrases.map((p) => {
    const left = x(p.start);
    const full = Math.min(1, p.timingMeanAbsMs / TIMING_COLOUR_FULL_MS);
    return {
      phrase: p.index,
      left,
      width: Math.max(0.5, x(p.end) - left),
      height: 8 + 92 * full,
      late: p.timingMeanMs >= 0,
      colour: timingColour(p.timingMeanMs),
      label: p.matched > 0 ? `${p.timingMeanMs >= 0 ? '+' : '−'}${Math.abs(Math.round(p.timingMeanMs))} ms` : '—',
      detail: `Phrase ${p.index + 1}: ${counts(p)}${p.matched > 0 ? `; ${describeTiming(p.timingMeanMs)} on average, at worst ${describeTiming(p.timingMaxMs)}` : ''}.`,
    };
  });
  const marks = r.markers.map((m) => ({
    left: x(m.time),
    kind: m.kind,
    colour: MARKER_COLOURS[m.kind],
    label:
      m.kind === 'wrong' ? `${noteName(m.played ?? m.pitch)} instead of ${noteName(m.pitch)} at ${clock(m.time)}` : `${m.kind === 'missed' ? 'Missed' : 'Extra'} ${noteName(m.pitch)} at ${clock(m.time)}`,
  }));
  return { bars, marks };
}
