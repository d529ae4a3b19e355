/**
 * Differences felt in the dance (issue 5 item 8; §1–2: "if the accuracy of touch and
 * tempo is reflected in the dance, a player can see the flaws of a performance"). For the
 * student's puppet: a lag — its events are delayed a little while the student is late,
 * bounded, so a dragging student sees their puppet drag — and a stumble request (an
 * impulse the lead applies through the worker's nudge) on a wrong note or a big timing
 * error. A small pure reducer: state in, state out; time a parameter.
 * docs/lesson.md "Feel" states the numbers.
 */
import { type Alignment, NOTE_EXTRA, NOTE_MATCHED, NOTE_WRONG } from './align.ts';

/** What feel reads of one student note: a follower's FollowMatch fits. */
export interface NoteTiming {
  readonly kind: 'match' | 'wrong';
  /** Seconds late (negative: early) against the reference's clock. */
  readonly error: number;
}

export interface FeelParams {
  /** Seconds of lag per second of lateness. */
  readonly lagPerLate: number;
  /** The most the student's puppet is ever delayed (s): more would feel broken, not late. */
  readonly maxLag: number;
  /** While notes keep coming less than this far apart (s), the lateness is kept as it is… */
  readonly lagHold: number;
  /** …after that it halves every this many seconds without notes (the puppet catches up). */
  readonly lagHalfLife: number;
  /** Weight of the newest note in the running lateness (0–1). */
  readonly smoothing: number;
  /** A note at least this far off (s) makes the puppet stumble. */
  readonly stumbleError: number;
  /** No second stumble within this many seconds of one. */
  readonly cooldown: number;
  /** Impulse (N·s) of a full stumble; the app's pointer nudge is 0.25. */
  readonly maxImpulse: number;
}

export const DEFAULT_FEEL_PARAMS: FeelParams = {
  lagPerLate: 0.5,
  maxLag: 0.15,
  lagHold: 0.75,
  lagHalfLife: 2,
  smoothing: 0.35,
  stumbleError: 0.15,
  cooldown: 0.5,
  maxImpulse: 0.2,
};

/** A late note counts at most this much in the lateness (wait mode's waits can be long). */
const MAX_COUNTED_ERROR_S = 1;

export interface FeelState {
  /** Running lateness (s), as of `at`. */
  readonly lateness: number;
  readonly at: number;
  readonly lastStumble: number;
}

export const INITIAL_FEEL: FeelState = { lateness: 0, at: 0, lastStumble: -Infinity };

export interface Feel {
  /** Seconds to delay the student's puppet's events from now on (0 … maxLag). */
  readonly lag: number;
  /** 0: none; else the strength (0.5–1) of the stumble to apply now. */
  readonly stumble: number;
  /** stumble · maxImpulse (N·s). */
  readonly impulse: number;
  readonly reason: 'wrong' | 'late' | 'early' | null;
  readonly state: FeelState;
}

/** The lateness at `now`, decayed after the hold since it was last updated (a rational decay: no Math.exp). */
function decayed(s: FeelState, now: number, hold: number, halfLife: number): number {
  const dt = now - s.at - hold;
  return dt > 0 ? s.lateness / (1 + dt / halfLife) : s.lateness;
}

/**
 * The feel after `note` (a student note-on, at `now`), or just with time passing when
 * `note` is null (call it each frame or so for the lag to relax).
 */
export function feel(prev: FeelState, note: NoteTiming | null, now: number, params: FeelParams = DEFAULT_FEEL_PARAMS): Feel {
  let lateness = decayed(prev, now, params.lagHold, params.lagHalfLife);
  let stumble = 0;
  let reason: Feel['reason'] = null;
  if (note !== null) {
    if (note.kind === 'match') {
      const e = note.error > MAX_COUNTED_ERROR_S ? MAX_COUNTED_ERROR_S : note.error < -MAX_COUNTED_ERROR_S ? -MAX_COUNTED_ERROR_S : note.error;
      lateness = lateness * (1 - params.smoothing) + e * params.smoothing;
      const off = Math.abs(note.error);
      if (off >= params.stumbleError) {
        stumble = Math.min(1, 0.5 + (0.5 * (off - params.stumbleError)) / params.stumbleError);
        reason = note.error > 0 ? 'late' : 'early';
      }
    } else {
      stumble = 1;
      reason = 'wrong';
    }
  }
  let lastStumble = prev.lastStumble;
  if (stumble > 0) {
    if (now - lastStumble < params.cooldown) {
      stumble = 0;
      reason = null;
    } else lastStumble = now;
  }
  const lag = lagOf(lateness, params);
  return { lag, stumble, impulse: stumble * params.maxImpulse, reason, state: { lateness, at: now, lastStumble } };
}

/**
 * The lag alone as time passes with no new note: what feel(prev, null, now).lag gives, without
 * the result objects (the lesson view asks for it every frame).
 */
export function lagAt(prev: FeelState, now: number, params: FeelParams = DEFAULT_FEEL_PARAMS): number {
  return lagOf(decayed(prev, now, params.lagHold, params.lagHalfLife), params);
}

/** The lag a lateness gives: in proportion, never below 0 nor above maxLag. */
function lagOf(lateness: number, params: FeelParams): number {
  return Math.min(params.maxLag, Math.max(0, lateness * params.lagPerLate));
}

export interface FeltNote {
  /** Performance seconds of the note. */
  readonly time: number;
  readonly lag: number;
  readonly stumble: number;
  readonly impulse: number;
  readonly reason: Feel['reason'];
}

/**
 * The feel of a whole take, note by note, from its alignment (to replay the take with the
 * student's puppet dancing as it would have live): matched notes give their
 * tempo-normalised timing, wrong and extra notes stumble.
 */
export function feelTake(a: Alignment, params: FeelParams = DEFAULT_FEEL_PARAMS): FeltNote[] {
  let state = INITIAL_FEEL;
  const out: FeltNote[] = [];
  for (let j = 0; j < a.perf.length; j++) {
    const s = a.perfStatus[j];
    const t = a.perf[j].time;
    const note: NoteTiming =
      s === NOTE_MATCHED ? { kind: 'match', error: a.timingMs[a.perfPartner[j]] / 1000 } : { kind: 'wrong', error: 0 };
    if (s !== NOTE_MATCHED && s !== NOTE_WRONG && s !== NOTE_EXTRA) continue;
    const f = feel(state, note, t, params);
    state = f.state;
    out.push({ time: t, lag: f.lag, stumble: f.stumble, impulse: f.impulse, reason: f.reason });
  }
  return out;
}
