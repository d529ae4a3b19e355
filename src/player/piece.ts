/**
 * A parsed MIDI file normalised for playback: the notes to play (drums left out), each
 * with the hand that plays it when the file says so (§4.1: the right-hand part drives
 * the puppet's hands, the left-hand part its feet), the sustain pedal, the tempo map for
 * the §4.5 beat and the length. docs/player.md states the hand rule.
 */
import { DEFAULT_RELEASE_VELOCITY, type Hand } from '../midi/events.ts';
import { DRUM_CHANNEL, type MidiFile } from '../midi/smf/types.ts';

/** One note as an object: what builders (tests, the demo) hand to makePieceNotes. */
export interface PieceNote {
  /** Piece seconds (at rate ×1). */
  readonly start: number;
  /** Piece seconds; end >= start. */
  readonly end: number;
  /** MIDI note number 0–127. */
  readonly pitch: number;
  /** Raw MIDI velocity 1–127. */
  readonly velocity: number;
  /** Raw release velocity 0–127, or undefined when the file carries none that means anything. */
  readonly releaseVelocity: number | undefined;
  readonly channel: number;
  /** Set when the file's tracks or channels tell the hands apart; otherwise the live split decides. */
  readonly hand: Hand | undefined;
}

/** `PieceNotes.hand` codes. */
export const HAND_NONE = 0;
export const HAND_LEFT = 1;
export const HAND_RIGHT = 2;
/** `PieceNotes.release` when there is no meaningful release velocity. */
export const NO_RELEASE = 255;

/**
 * The notes as parallel typed arrays, index i one note, sorted by start (as the parser's
 * NoteTable: a 200k-note file must not become 200k objects).
 */
export interface PieceNotes {
  readonly count: number;
  readonly start: Float64Array;
  readonly end: Float64Array;
  readonly pitch: Uint8Array;
  readonly velocity: Uint8Array;
  /** 0–127, or NO_RELEASE. */
  readonly release: Uint8Array;
  readonly channel: Uint8Array;
  /** HAND_NONE, HAND_LEFT or HAND_RIGHT. */
  readonly hand: Uint8Array;
}

export function handCode(hand: Hand | undefined): number {
  return hand === 'L' ? HAND_LEFT : hand === 'R' ? HAND_RIGHT : HAND_NONE;
}

export function handOf(code: number): Hand | undefined {
  return code === HAND_LEFT ? 'L' : code === HAND_RIGHT ? 'R' : undefined;
}

export function allocNotes(count: number): PieceNotes {
  return {
    count,
    start: new Float64Array(count),
    end: new Float64Array(count),
    pitch: new Uint8Array(count),
    velocity: new Uint8Array(count),
    release: new Uint8Array(count),
    channel: new Uint8Array(count),
    hand: new Uint8Array(count),
  };
}

/** A note table from objects, sorted by start (stable). */
export function makePieceNotes(list: readonly PieceNote[]): PieceNotes {
  const order = list.map((_, i) => i).sort((x, y) => list[x].start - list[y].start || x - y);
  const t = allocNotes(list.length);
  for (let k = 0; k < order.length; k++) {
    const n = list[order[k]];
    t.start[k] = n.start;
    t.end[k] = n.end >= n.start ? n.end : n.start;
    t.pitch[k] = n.pitch;
    t.velocity[k] = n.velocity;
    t.release[k] = n.releaseVelocity ?? NO_RELEASE;
    t.channel[k] = n.channel;
    t.hand[k] = handCode(n.hand);
  }
  return t;
}

/**
 * Where a lesson or a shared link starts when asked to start at `position` (piece seconds):
 * there, unless no note begins at or after it, and then at the top. A piece played to its
 * end, or paused on its last chord, has nothing left to play from where it stopped: a lesson
 * opened there would be over before its first note, and a link made there would open on a
 * finished piece.
 */
export function startingPoint(notes: PieceNotes, position: number): number {
  const n = notes.count;
  return n > 0 && position > 0 && position <= notes.start[n - 1] ? position : 0;
}

/** How far into its music (s after the first note) a piece that is playing counts as just begun (fromHere). */
export const JUST_BEGUN_S = 3;

/**
 * Where a lesson opened, or a link made, now starts: startingPoint of the player's position,
 * except that a piece still in its first JUST_BEGUN_S of music while it plays starts at the top.
 * A file dropped plays at once, and a teacher who clicks Lesson (or Share) a second later means
 * the piece, not its second beat: the student would play the opening and be counted wrong. A
 * paused player stands where someone put it, and is taken at its word.
 */
export function fromHere(notes: PieceNotes, position: number, playing: boolean): number {
  const p = startingPoint(notes, position);
  if (!playing || notes.count === 0) return p;
  return p - notes.start[0] < JUST_BEGUN_S ? 0 : p;
}

/**
 * What to tell the user when a file gives the puppet nothing to dance, in sentences: why, when
 * the file says (only drum notes, which are not danced; or the parser's first warning, such
 * as a file cut short before its first note), else just that it holds no notes.
 */
export function nothingToDance(name: string, piece: Piece, warnings: readonly string[]): string {
  if (piece.skippedDrumNotes > 0) {
    return `“${name}” holds only drum notes (${piece.skippedDrumNotes} on channel 10), and the puppet does not dance to drums.`;
  }
  const why = warnings.length > 0 ? ` ${warnings[0]}` : '';
  return `“${name}” holds no notes to dance to.${why}`;
}

/** Note i as an object (tests, tools). */
export function pieceNoteAt(t: PieceNotes, i: number): PieceNote {
  return {
    start: t.start[i],
    end: t.end[i],
    pitch: t.pitch[i],
    velocity: t.velocity[i],
    releaseVelocity: t.release[i] === NO_RELEASE ? undefined : t.release[i],
    channel: t.channel[i],
    hand: handOf(t.hand[i]),
  };
}

export interface PiecePedal {
  readonly time: number;
  readonly channel: number;
  readonly down: boolean;
}

export interface PieceTempo {
  readonly time: number;
  readonly bpm: number;
}

/** How the hands of a piece were found. */
export type HandSource = 'tracks' | 'channels' | 'none';

export interface Piece {
  /** Shown to the user (textContent only). */
  readonly name: string;
  /** Sorted by start. */
  readonly notes: PieceNotes;
  /** Sorted by time. */
  readonly pedals: readonly PiecePedal[];
  /** Sorted by time; the first at time 0. */
  readonly tempos: readonly PieceTempo[];
  /** Seconds; at least the latest note end. */
  readonly duration: number;
  readonly handsFrom: HandSource;
  /** Drum-channel notes left out (issue 4: drums are not danced by default). */
  readonly skippedDrumNotes: number;
}

export interface PieceOptions {
  /** Default: the first track's name (a format 1 file's title), else ''. */
  readonly name?: string;
  /** Keep channel-10 notes (default false). */
  readonly includeDrums?: boolean;
}

/**
 * Release velocities 0 and 64 are what writers put in when the keyboard measured nothing
 * (64 is the MIDI default, 0 a habit of many sequencers): reporting them as real would make
 * §4.4.2's return speed zero or constant, so only other values count as measured.
 */
export function meaningfulRelease(v: number): number | undefined {
  return v === DEFAULT_RELEASE_VELOCITY || v <= 0 ? undefined : v > 127 ? 127 : v;
}

/** The smallest file-shaped input pieceFromMidi needs (a MidiFile fits). */
export type MidiFileLike = Pick<MidiFile, 'tracks' | 'notes' | 'pedals' | 'tempos' | 'duration'>;

/**
 * The hand rule (docs/player.md):
 *  1. Drum-channel notes are left out unless asked for.
 *  2. Parts: the tracks that have notes, when there are two or more; otherwise, when the
 *     one track plays on two or more channels, its channels; otherwise there is one part
 *     and every hand is left undefined (the live split logic decides, §4.1.2).
 *  3. A part whose track name says "right", "RH", "treble"… or "left", "LH", "bass"… is
 *     that hand.
 *  4. Other parts go by mean pitch: the highest part is the right hand, the lowest the
 *     left; any part in between joins the hand whose mean it is nearer (the right on a tie).
 *  5. If that leaves every part in one hand (names that disagree with each other), the
 *     names are ignored and rule 4 decides alone; if all parts have the same mean pitch,
 *     hands stay undefined.
 */
export function pieceFromMidi(file: MidiFileLike, options: PieceOptions = {}): Piece {
  const includeDrums = options.includeDrums ?? false;
  const src = file.notes;
  // Indices of the notes kept, in table order (sorted by start).
  const kept: number[] = [];
  for (let i = 0; i < src.count; i++) if (includeDrums || src.channel[i] !== DRUM_CHANNEL) kept.push(i);
  const skippedDrumNotes = src.count - kept.length;

  const byTrack = new Map<number, number[]>();
  for (let k = 0; k < kept.length; k++) push(byTrack, src.track[kept[k]], k);
  const parts: { notes: number[]; name: string }[] = [];
  let handsFrom: HandSource = 'none';
  if (byTrack.size >= 2) {
    handsFrom = 'tracks';
    for (const [t, notes] of [...byTrack].sort((x, y) => x[0] - y[0])) parts.push({ notes, name: file.tracks[t]?.name ?? '' });
  } else {
    const byChannel = new Map<number, number[]>();
    for (let k = 0; k < kept.length; k++) push(byChannel, src.channel[kept[k]], k);
    if (byChannel.size >= 2) {
      handsFrom = 'channels';
      for (const [, notes] of [...byChannel].sort((x, y) => x[0] - y[0])) parts.push({ notes, name: '' });
    }
  }

  const notes = allocNotes(kept.length);
  let duration = file.duration;
  for (let k = 0; k < kept.length; k++) {
    const i = kept[k];
    notes.start[k] = src.start[i];
    notes.end[k] = src.end[i] >= src.start[i] ? src.end[i] : src.start[i];
    notes.pitch[k] = src.pitch[i];
    notes.velocity[k] = src.velocity[i];
    notes.release[k] = meaningfulRelease(src.releaseVelocity[i]) ?? NO_RELEASE;
    notes.channel[k] = src.channel[i];
    if (notes.end[k] > duration) duration = notes.end[k];
  }
  if (parts.length >= 2) {
    const partHands = assignHands(
      parts.map((p) => {
        let sum = 0;
        for (const k of p.notes) sum += notes.pitch[k];
        return { name: p.name, meanPitch: sum / p.notes.length };
      }),
    );
    if (partHands === null) handsFrom = 'none';
    else for (let j = 0; j < parts.length; j++) for (const k of parts[j].notes) notes.hand[k] = handCode(partHands[j]);
  }

  const pedals: PiecePedal[] = file.pedals
    .filter((p) => includeDrums || p.channel !== DRUM_CHANNEL)
    .map((p) => ({ time: p.time, channel: p.channel, down: p.down }))
    .sort((a, b) => a.time - b.time);

  const tempos: PieceTempo[] = file.tempos.map((t) => ({ time: t.time, bpm: t.bpm }));
  if (tempos.length === 0 || tempos[0].time > 0) tempos.unshift({ time: 0, bpm: 120 });

  // Format 1 files keep the title in the first track's name.
  return { name: options.name ?? file.tracks[0]?.name ?? '', notes, pedals, tempos, duration, handsFrom, skippedDrumNotes };
}

function push(m: Map<number, number[]>, key: number, v: number): void {
  const list = m.get(key);
  if (list === undefined) m.set(key, [v]);
  else list.push(v);
}

const RIGHT_NAME = /(^|[^a-z])(right|rh|r\.h\.?|treble|rechte?|droite|destra|derecha|migi)([^a-z]|$)|右/i;
const LEFT_NAME = /(^|[^a-z])(left|lh|l\.h\.?|bass|linke?|gauche|sinistra|izquierda|hidari)([^a-z]|$)|左/i;

/** The hand a track's name states, if any ("Right hand", "Piano RH", "Bass"…). */
export function handFromName(name: string): Hand | undefined {
  const r = RIGHT_NAME.test(name);
  const l = LEFT_NAME.test(name);
  return r === l ? undefined : r ? 'R' : 'L';
}

/** Rules 3–5 of pieceFromMidi over parts given by name and mean pitch; null when no hands can be told apart. */
export function assignHands(parts: readonly { name: string; meanPitch: number }[]): Hand[] | null {
  const byPitch = assignByPitch(parts);
  if (byPitch === null) return null;
  const named = parts.map((p, k) => handFromName(p.name) ?? byPitch[k]);
  const both = named.includes('L') && named.includes('R');
  return both ? named : byPitch;
}

function assignByPitch(parts: readonly { meanPitch: number }[]): Hand[] | null {
  let hi = -Infinity;
  let lo = Infinity;
  for (const p of parts) {
    if (p.meanPitch > hi) hi = p.meanPitch;
    if (p.meanPitch < lo) lo = p.meanPitch;
  }
  if (!(hi > lo)) return null;
  return parts.map((p) => (hi - p.meanPitch <= p.meanPitch - lo ? 'R' : 'L'));
}
