import { describe, expect, it } from 'vitest';
import { noteOn, type PerformanceEvent } from '../../../src/midi/events.ts';
import { Simulation } from '../../../src/sim/simulation.ts';
import { DEFAULT_SETTINGS } from '../../../src/sim/settings.ts';
import { Player, START_LEAD_S, type BeatGrid, type PlaybackVoice, type PlayerAudio } from '../../../src/player/player.ts';
import { checkBalanced, makePiece, note } from './helpers.ts';

/** A page clock and a timer that the test moves by hand. */
class FakeTime {
  t = 100;
  fn: (() => void) | null = null;
  now = (): number => this.t;
  setInterval = (fn: () => void): unknown => {
    this.fn = fn;
    return 1;
  };
  clearInterval = (): void => {
    this.fn = null;
  };
  /** Advance `s` seconds, firing the timer every 25 ms on the way. */
  advance(s: number): void {
    const end = this.t + s;
    while (this.t + 0.025 <= end + 1e-12) {
      this.t += 0.025;
      this.fn?.();
    }
    this.t = end;
  }
}

interface VoiceCall {
  kind: string;
  note?: number;
  when: number | undefined;
}

class FakeVoice implements PlaybackVoice {
  calls: VoiceCall[] = [];
  noteOn(note: number, _v: number, when?: number): void {
    this.calls.push({ kind: 'on', note, when });
  }
  noteOff(note: number, when?: number): void {
    this.calls.push({ kind: 'off', note, when });
  }
  setPedal(down: boolean, when?: number): void {
    this.calls.push({ kind: down ? 'pedalDown' : 'pedalUp', when });
  }
  allNotesOff(when?: number): void {
    this.calls.push({ kind: 'allOff', when });
  }
}

/** An AudioContext whose clock runs 40 s behind the page's, heard 0.08 s after it is started. */
function fakeAudio(time: FakeTime, voice: FakeVoice, state = 'running'): PlayerAudio {
  const ctx = {
    get currentTime() {
      return time.t - 40;
    },
    state,
  };
  return { ctx, voice, toPage: (c: number) => c + 40 + 0.08 };
}

function setup(audio: boolean) {
  const time = new FakeTime();
  const voice = new FakeVoice();
  const events: PerformanceEvent[] = [];
  const heard: { e: PerformanceEvent; at: number }[] = [];
  const retracts: number[] = [];
  const grids: (BeatGrid | null)[] = [];
  const player = new Player(
    {
      onEvent: (e) => events.push(e),
      onHeard: (e) => heard.push({ e, at: time.t }),
      onRetract: (t) => retracts.push(t),
      onBeatGrid: (g) => grids.push(g),
    },
    { now: time.now, setInterval: time.setInterval, clearInterval: time.clearInterval },
  );
  if (audio) player.attachAudio(fakeAudio(time, voice));
  return { time, voice, events, heard, retracts, grids, player };
}

const piece = makePiece([note(60, 0, 0.5), note(64, 0.5, 1), note(67, 1, 1.5)], [], 2);

describe('Player: sync of sound and dance (issue 4 item 7)', () => {
  it('starts the sound earlier by the output latency, so the dance\'s events fall when it is heard', () => {
    const { time, voice, events, player } = setup(true);
    player.load(piece);
    player.play();
    time.advance(3);
    const ons = events.filter((e) => e.kind === 'noteOn');
    expect(ons.length).toBe(3);
    const first = ons[0].time;
    // The first note is heard one latency plus the start lead after the press.
    expect(first).toBeCloseTo(100 + 0.08 + START_LEAD_S, 9);
    const started = voice.calls.filter((c) => c.kind === 'on');
    expect(started.length).toBe(3);
    for (let i = 0; i < 3; i++) {
      // Context time + 40 s is the page clock; + 0.08 s is when it is heard.
      expect((started[i].when as number) + 40 + 0.08).toBeCloseTo(ons[i].time, 9);
    }
    // And each was scheduled ahead of its time on the context's clock.
    expect(started.every((c) => (c.when as number) > 0)).toBe(true);
  });

  it('dances muted on the page clock when there is no sound yet', () => {
    const { time, voice, events, player } = setup(false);
    player.load(piece);
    expect(player.muted).toBe(true);
    player.play();
    time.advance(3);
    expect(voice.calls).toEqual([]);
    const ons = events.filter((e) => e.kind === 'noteOn').map((e) => e.time);
    expect(ons[0]).toBeCloseTo(100 + START_LEAD_S, 9);
    expect(ons[1] - ons[0]).toBeCloseTo(0.5, 9);
  });

  it('gives the on-screen piano each event when it is heard, not when it is scheduled', () => {
    const { time, heard, player } = setup(true);
    player.load(piece);
    player.play();
    time.advance(3);
    expect(heard.length).toBe(6);
    for (const h of heard) {
      expect(h.at).toBeGreaterThanOrEqual(h.e.time - 1e-9);
      expect(h.at - h.e.time).toBeLessThan(0.025 + 1e-9);
    }
  });

  it('stops its timer when playback ends, and starts again from the top with repeat', () => {
    const { time, events, player } = setup(false);
    player.load(piece);
    player.play();
    time.advance(3);
    expect(player.playing).toBe(false);
    expect(time.fn).toBe(null);
    player.repeat = true;
    player.play();
    time.advance(5);
    expect(player.playing).toBe(true);
    const ons = events.filter((e) => e.kind === 'noteOn');
    expect(ons.slice(3, 9).map((e) => (e.kind === 'noteOn' ? e.note : 0))).toEqual([60, 64, 67, 60, 64, 67]);
    // The next pass starts when the last one ends (2 s after its start), give or take a tick and the start lead.
    const pass = ons[6].time - ons[3].time;
    expect(pass).toBeGreaterThanOrEqual(2);
    expect(pass).toBeLessThanOrEqual(2 + 0.025 + START_LEAD_S + 1e-9);
  });
});

describe('Player: pause, seek and the scheduled future', () => {
  it('on pause silences the voice, voids what the dance was sent ahead, and releases every key', () => {
    const { time, voice, events, retracts, player } = setup(true);
    player.load(piece);
    player.play();
    time.advance(0.45);
    player.pause();
    expect(retracts.length).toBe(1);
    const cut = retracts[0];
    expect(cut).toBeGreaterThan(time.t);
    expect(voice.calls.some((c) => c.kind === 'allOff')).toBe(true);
    // What the dance keeps (as SimClient.flush does: drop what is after the cut) is balanced.
    const kept = events.filter((e) => e.time <= cut);
    expect(checkBalanced(kept.map((e) => ({ pieceTime: 0, pageTime: e.time, event: e })))).toEqual([]);
    expect(kept.some((e) => e.kind === 'noteOn' && e.note === 64)).toBe(false);
    const n = events.length;
    time.advance(2);
    expect(events.length).toBe(n);
  });

  it('seeks to a position and carries on from there', () => {
    const { time, events, player } = setup(false);
    player.load(piece);
    player.play();
    time.advance(0.2);
    player.seek(1);
    expect(events.some((e) => e.kind === 'allNotesOff')).toBe(true);
    time.advance(1);
    const after = events.filter((e) => e.kind === 'noteOn' && e.time > 100.2);
    expect(after.map((e) => (e.kind === 'noteOn' ? e.note : 0))).toEqual([67]);
  });

  it('tells the beat grid with the tempo scaled by the rate (§4.5) and clears it when stopped', () => {
    const tempoPiece = { ...piece, tempos: [{ time: 0, bpm: 100 }, { time: 1, bpm: 50 }] };
    const { time, grids, player } = setup(false);
    player.load(tempoPiece);
    player.setRate(2);
    player.play();
    time.advance(0.1);
    const g = grids.at(-1);
    expect(g).not.toBe(null);
    expect(g?.tempos).toEqual([{ time: 0, bpm: 200 }, { time: 0.5, bpm: 100 }]);
    expect(g?.offset).toBeCloseTo(100 + START_LEAD_S, 9);
    player.pause();
    time.advance(0.1);
    expect(grids.at(-1)).toBe(null);
  });
});

describe('Player.giveWay: a piece gives way to live playing (issue 4 item 8)', () => {
  /** A piece holding C6 from 0.2 s to 6 s, played into a real Simulation as the app wires it. */
  function heldAfterTakeover(livePitch: number, giveWay: boolean): number {
    const sim = new Simulation({ settings: { ...DEFAULT_SETTINGS, settle: 1 }, seed: 7, startTime: 0 });
    let clock = 0;
    let tick: (() => void) | null = null;
    // App.input: the take-over first (App.beforeInput), then the dance.
    const input = (e: PerformanceEvent): void => {
      if (e.kind === 'noteOn' && e.source !== 'file' && player.playing) {
        if (giveWay) player.giveWay();
        else player.pause();
      }
      sim.push(e);
    };
    const player = new Player(
      { onEvent: input, onRetract: (t) => sim.flush(t) },
      { now: () => clock, setInterval: (fn) => ((tick = fn), 1), clearInterval: () => (tick = null) },
    );
    player.load(makePiece([note(84, 0.2, 6)]));
    player.play();
    for (; clock < 1; clock += 0.025) {
      sim.advanceTo(clock);
      (tick as (() => void) | null)?.();
    }
    input(noteOn(clock, livePitch, 110, 'midi')); // held from here on
    expect(player.playing, 'the piece gave way').toBe(false);
    for (const end = clock + 1.5; clock < end; clock += 0.025) {
      sim.advanceTo(clock);
      (tick as (() => void) | null)?.();
    }
    return sim.mapper.debugCounts().sounding;
  }

  it('lets the keys it lit go dark: each note heard gets its release on the piano, though not in the dance', () => {
    const time = new FakeTime();
    const heard: PerformanceEvent[] = [];
    const sent: PerformanceEvent[] = [];
    const player = new Player(
      { onEvent: (e) => sent.push(e), onHeard: (e) => heard.push(e) },
      { now: time.now, setInterval: time.setInterval, clearInterval: time.clearInterval },
    );
    // Notes every 50 ms, so some are scheduled but not yet heard when live playing comes in.
    const notes = [];
    for (let k = 0; k < 60; k++) notes.push(note(48 + (k % 24), 0.2 + k * 0.05, 0.2 + k * 0.05 + 0.3));
    player.load(makePiece(notes));
    player.play();
    time.advance(1.3);
    const sentBefore = sent.length;
    player.giveWay();
    time.advance(2);
    const lit = new Set<number>();
    for (const e of heard) {
      if (e.kind === 'noteOn') lit.add(e.note);
      else if (e.kind === 'noteOff') lit.delete(e.note);
      else if (e.kind === 'allNotesOff') lit.clear();
    }
    expect([...lit], 'no key of the piece left lit').toEqual([]);
    expect(sent.slice(sentBefore).filter((e) => e.kind !== 'noteOn'), 'no release reached the dance').toEqual([]);
  });

  it('keeps the live key struck on a pitch the piece was holding', () => {
    expect(heldAfterTakeover(84, true), 'the live C6 still sounds').toBe(1);
    // A plain pause sends the piece's release of C6 at the cut's heard time, after the live
    // note: the simulation does not let it end the key the player holds.
    expect(heldAfterTakeover(84, false), 'a plain pause too').toBe(1);
    expect(heldAfterTakeover(86, true), 'another pitch, as always').toBe(1);
  });
});
