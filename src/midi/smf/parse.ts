/**
 * Standard MIDI File → paired notes in seconds (issue 4 items 1–3). Never throws: every
 * input ends as `{ ok: true, file }` (perhaps with warnings) or `{ ok: false, error }`
 * naming what is wrong and the byte offset. The rules for damaged files are in docs/smf.md
 * "Bad files"; in short: a file that is not MIDI, or whose lengths lie while the file goes
 * on, is rejected; a file cut short keeps what was read, with a warning.
 */
import { guessFileKind, showBytes } from './sniff.ts';
import { FAST_BYTES, resetQueues, SCRATCH_IN, scratchEnabled } from './scratch.ts';
import {
  acquireEvents,
  acquireStore,
  EV_KEY_SIGNATURE,
  EV_PAYLOAD,
  EV_PEDAL,
  EV_PROGRAM,
  EV_SHIFT,
  EV_TEMPO,
  EV_TIME_SIGNATURE,
  type EventStore,
  type NoteStore,
  releaseEvents,
  releaseStore,
} from './store.ts';
import { noteTable } from './table.ts';
import { DEFAULT_USPQ, TempoSegments } from './tempo.ts';
import { END_CUT, END_DAMAGED, END_EOT, END_LIE, END_NO_EOT, readTrack, TimeContext, TrackOutcome } from './track.ts';
import {
  DEFAULT_MAX_BYTES,
  DRUM_CHANNEL,
  type MidiFile,
  type MidiKeySignature,
  type MidiPedal,
  type MidiProgram,
  type MidiTempo,
  type MidiTimeSignature,
  type MidiTrack,
  type ParseOptions,
  type ParseResult,
  type TimeDivision,
} from './types.ts';

/** Past this many, warnings are counted, not listed (a badly damaged file must not flood the UI). */
export const MAX_WARNINGS = 50;

/** A track index must fit the note store's Uint16Array; more chunks than this are ignored. */
const MAX_TRACKS = 65_535;

class Warnings {
  readonly list: string[] = [];
  private dropped = 0;
  add(w: string): void {
    if (this.list.length < MAX_WARNINGS) this.list.push(w);
    else this.dropped++;
  }
  done(): string[] {
    if (this.dropped > 0) this.list.push(`…and ${this.dropped} more warnings.`);
    return this.list;
  }
}

function fail(message: string, offset: number): ParseResult {
  return { ok: false, error: { message, offset } };
}

const u32 = (b: Uint8Array, p: number): number => ((b[p] << 24) >>> 0) + (b[p + 1] << 16) + (b[p + 2] << 8) + b[p + 3];
const u16 = (b: Uint8Array, p: number): number => (b[p] << 8) | b[p + 1];
const isTag = (b: Uint8Array, p: number, tag: string): boolean =>
  b[p] === tag.charCodeAt(0) && b[p + 1] === tag.charCodeAt(1) && b[p + 2] === tag.charCodeAt(2) && b[p + 3] === tag.charCodeAt(3);
const isPrintableTag = (b: Uint8Array, p: number): boolean => {
  for (let i = p; i < p + 4; i++) if (b[i] < 0x20 || b[i] > 0x7e) return false;
  return true;
};
const tagText = (b: Uint8Array, p: number): string => String.fromCharCode(b[p], b[p + 1], b[p + 2], b[p + 3]);

/** How messages name a track (built only when a message needs it). */
function trackLabel(t: number, chunkAt: number): string {
  return `Track ${t + 1} (chunk at byte ${chunkAt})`;
}

function fmtSec(s: number): string {
  return `${(Math.round(s * 100) / 100).toFixed(2)} s`;
}

function sizeText(n: number): string {
  return n >= 1024 * 1024 ? `${(n / (1024 * 1024)).toFixed(1)} MiB` : `${n} bytes`;
}

/** Parses a Standard MIDI File (or an RMID file wrapping one). Never throws. */
export function parseMidi(bytes: Uint8Array, options?: ParseOptions): ParseResult {
  try {
    return parseChecked(bytes, options?.maxBytes ?? DEFAULT_MAX_BYTES);
  } catch (e) {
    resetQueues();
    // Unreachable by design (the fuzz test asserts no input gets here); kept so a bug
    // shows as a rejected file rather than an exception in the caller's event handler.
    return fail(`Internal error while reading the file: ${e instanceof Error ? e.message : String(e)}.`, 0);
  }
}

interface Header {
  readonly base: number;
  readonly end: number;
  readonly headerLen: number;
  readonly format: 0 | 1 | 2;
  readonly declaredTracks: number;
  readonly division: TimeDivision;
  /** Ticks per quarter note, or 0 for SMPTE. */
  readonly ppq: number;
  /** SMPTE ticks per second, or 0 for PPQ. */
  readonly smpteTicksPerSecond: number;
}

function parseChecked(input: Uint8Array, maxBytes: number): ParseResult {
  const h = readHeader(input, maxBytes);
  if ('ok' in h) return h;
  // Decode from the scratch copy when the file fits (scratch.ts: the hot loop then reads a
  // module constant); offsets are the same, and nothing reads past the input's length.
  const fits = input.length <= FAST_BYTES && scratchEnabled();
  let bytes = input;
  if (fits) {
    SCRATCH_IN.set(input);
    bytes = SCRATCH_IN.subarray(0, input.length);
  }
  // A note takes at least 6 bytes (note-on and note-off with running status): a first guess
  // that rarely needs to grow.
  const store = acquireStore(fits, Math.ceil((h.end - h.base) / 6));
  const events = acquireEvents();
  try {
    let pass = decodeAll(bytes, h, store, events, null);
    if ('ok' in pass) return pass;
    if (pass.late) {
      // A track changed the tempo under times already converted (a tempo event outside the
      // first track that reaches back before an earlier track's end). Rare: build the whole
      // map from every tempo event, then read again with it fixed.
      const full = fullTempoMap(pass.events, h.ppq);
      store.count = 0;
      events.count = 0;
      pass = decodeAll(bytes, h, store, events, full);
      if ('ok' in pass) return pass;
    }
    return { ok: true, file: assemble(h, pass, store) };
  } finally {
    releaseStore(store);
    releaseEvents(events);
  }
}

function readHeader(bytes: Uint8Array, maxBytes: number): Header | ParseResult {
  const len = bytes.length;
  if (len > maxBytes) {
    return fail(`The file is ${sizeText(len)}, more than the ${sizeText(maxBytes)} a MIDI file may have here; it was not read.`, maxBytes);
  }
  if (len === 0) return fail('The file is empty (0 bytes); a MIDI file starts with "MThd".', 0);

  // RMID: a RIFF file whose "data" chunk is a Standard MIDI File.
  let base = 0;
  let end = len;
  if (len >= 12 && isTag(bytes, 0, 'RIFF') && isTag(bytes, 8, 'RMID')) {
    let q = 12;
    let found = false;
    while (q + 8 <= len) {
      const size = bytes[q + 4] + (bytes[q + 5] << 8) + (bytes[q + 6] << 16) + ((bytes[q + 7] << 24) >>> 0);
      if (isTag(bytes, q, 'data')) {
        base = q + 8;
        end = Math.min(len, base + size);
        found = true;
        break;
      }
      q += 8 + size + (size & 1);
    }
    if (!found) return fail('This RIFF MIDI (RMID) file has no "data" chunk holding the MIDI data.', 12);
  }

  if (end - base < 4 || !isTag(bytes, base, 'MThd')) {
    const kind = base === 0 ? guessFileKind(bytes) : undefined;
    const starts = showBytes(bytes, base, 8);
    return fail(
      kind !== undefined
        ? `This is not a MIDI file: it looks like ${kind} (it starts with ${starts}); a MIDI file starts with "MThd".`
        : `This is not a MIDI file: it starts with ${starts} at byte ${base}, where a MIDI file starts with "MThd".`,
      base,
    );
  }
  if (end - base < 14) {
    return fail(`The file ends at byte ${end}, inside the MIDI header (which needs 14 bytes from byte ${base}).`, end);
  }
  const headerLen = u32(bytes, base + 4);
  if (headerLen < 6) {
    return fail(`The MIDI header at byte ${base} says it is ${headerLen} bytes long; it must be at least 6.`, base + 4);
  }
  if (base + 8 + headerLen > end) {
    return fail(`The MIDI header at byte ${base} says it is ${headerLen} bytes long, but the file has only ${end - base - 8} bytes after it.`, base + 4);
  }
  const formatWord = u16(bytes, base + 8);
  if (formatWord > 2) {
    return fail(`The MIDI header says format ${formatWord} (byte ${base + 8}); MIDI files are format 0, 1 or 2.`, base + 8);
  }
  const div = u16(bytes, base + 12);
  let division: TimeDivision;
  let ppq = 0;
  let smpteTicksPerSecond = 0;
  if (div & 0x8000) {
    const code = 256 - (div >> 8);
    const tpf = div & 0xff;
    const fps = code === 24 || code === 25 || code === 30 ? code : code === 29 ? 30000 / 1001 : 0;
    if (fps === 0) {
      return fail(`The MIDI header's time division (byte ${base + 12}) gives ${code} SMPTE frames per second; only 24, 25, 29 (drop frame) and 30 exist.`, base + 12);
    }
    if (tpf === 0) return fail(`The MIDI header's time division (byte ${base + 12}) gives 0 ticks per SMPTE frame.`, base + 12);
    division = { kind: 'smpte', fps, ticksPerFrame: tpf };
    smpteTicksPerSecond = fps * tpf;
  } else {
    if (div === 0) return fail(`The MIDI header's time division (byte ${base + 12}) is 0 ticks per quarter note.`, base + 12);
    division = { kind: 'ppq', ppq: div };
    ppq = div;
  }
  return { base, end, headerLen, format: formatWord as 0 | 1 | 2, declaredTracks: u16(bytes, base + 10), division, ppq, smpteTicksPerSecond };
}

/** What one pass over the tracks produced. */
interface Pass {
  readonly tracks: TrackRecord[];
  readonly events: EventStore;
  /** The tempo map of the one timeline (formats 0/1) or of each track (format 2). */
  readonly maps: TempoSegments[];
  readonly warnings: Warnings;
  /** The map changed under times already converted: read again with the full map. */
  readonly late: boolean;
}

/** What decodeAll keeps of each track for assemble(). */
interface TrackRecord {
  readonly name: string;
  readonly channelMask: number;
  /** The track's notes are store indices [noteBegin, noteEnd), in note-on order. */
  readonly noteBegin: number;
  readonly noteEnd: number;
  readonly start: number;
  readonly end: number;
  /** Notes never turned off: how many, and the first one's pitch and channel. */
  readonly unclosed: number;
  readonly unclosedPitch: number;
  readonly unclosedChannel: number;
}

/** Walks the chunks and reads every track. `fixedMap`: the complete tempo map (second pass). */
function decodeAll(bytes: Uint8Array, h: Header, store: NoteStore, events: EventStore, fixedMap: TempoSegments | null): Pass | ParseResult {
  const { base, end, declaredTracks, format, ppq } = h;
  const warnings = new Warnings();
  const out = new TrackOutcome();
  const tracks: TrackRecord[] = [];
  const time = new TimeContext();
  time.ppq = ppq;
  const perTrack = format === 2 && ppq > 0;
  const maps: TempoSegments[] = [];
  if (ppq === 0) {
    // SMPTE: ticks are fixed fractions of a second; tempo events do not change timing.
    const seg = new TempoSegments();
    seg.push(0, 1e6 / h.smpteTicksPerSecond, 1);
    maps.push(seg);
    time.frozen = true;
  } else if (fixedMap !== null) {
    maps.push(fixedMap);
    time.frozen = true;
  } else if (!perTrack) {
    const seg = new TempoSegments();
    seg.push(0, DEFAULT_USPQ, ppq);
    maps.push(seg);
  }

  let p = base + 8 + h.headerLen;
  let previousChunk = base;
  let cut = false;
  while (p < end && tracks.length < MAX_TRACKS) {
    if (end - p < 8) {
      if (tracks.length >= declaredTracks) warnings.add(`Ignored ${end - p} stray bytes at the end of the file (byte ${p}).`);
      else { warnings.add(`The file ends at byte ${end}, inside a chunk header: it looks cut short.`); cut = true; }
      break;
    }
    const chunkLen = u32(bytes, p + 4);
    const body = p + 8;
    const isTrack = isTag(bytes, p, 'MTrk');
    if (!isTrack && !isPrintableTag(bytes, p)) {
      // Not a chunk: either junk after a complete file, or the chunk before lied about its length.
      if (tracks.length > 0 && tracks.length >= declaredTracks) {
        warnings.add(`Ignored ${end - p} bytes that are not MIDI data after the last track (from byte ${p}).`);
        break;
      }
      const before = previousChunk === base ? `the header's length (byte ${base + 4})` : `the length of the chunk at byte ${previousChunk}`;
      return fail(`Byte ${p}: expected a track chunk ("MTrk") but found ${showBytes(bytes, p, 4)}; ${before} looks wrong.`, p);
    }
    let chunkEnd = body + chunkLen;
    const cutByEof = chunkEnd > end;
    if (!isTrack) {
      // Unknown chunk types are skipped (SMF 1.0: "expect and ignore").
      if (cutByEof) {
        warnings.add(`The file ends at byte ${end}, inside a "${tagText(bytes, p)}" chunk (byte ${p}) that claims ${chunkLen} bytes: it looks cut short.`);
        cut = true;
        break;
      }
      previousChunk = p;
      p = chunkEnd;
      continue;
    }
    if (cutByEof) chunkEnd = end;
    const t = tracks.length;
    let seg = maps[0];
    if (perTrack) {
      // Format 2: each track is its own sequence, from 120 bpm, starting where the last ended.
      seg = new TempoSegments();
      seg.push(0, DEFAULT_USPQ, ppq);
      maps.push(seg);
      time.offset = t > 0 ? tracks[t - 1].end : 0;
    }
    const noteBegin = store.count;
    readTrack(bytes, body, chunkEnd, cutByEof, t, store, events, seg, time, out);
    if (out.end === END_LIE) return fail(`${trackLabel(t, p)}: ${out.problem}; a length in the file is wrong (byte ${out.offset}).`, out.offset);
    if (out.end === END_EOT && cutByEof) {
      return fail(`${trackLabel(t, p)} claims ${chunkLen} bytes, but the file has only ${end - body} after its header, and the track's End of Track is already at byte ${out.offset - 3}: the chunk length is wrong.`, p + 4);
    }
    if (out.end === END_EOT && out.offset < chunkEnd) {
      if (chunkEnd - out.offset >= 4 && isTag(bytes, out.offset, 'MTrk')) {
        return fail(`${trackLabel(t, p)} claims ${chunkLen} bytes, but it ends at byte ${out.offset} where the next track begins: the chunk length is wrong.`, p + 4);
      }
      warnings.add(`${trackLabel(t, p)}: ignored ${chunkEnd - out.offset} bytes after its End of Track (byte ${out.offset}).`);
    }
    if (out.end === END_CUT || (out.end === END_NO_EOT && cutByEof)) {
      warnings.add(`The file ends at byte ${end}, ${body + chunkLen - end} bytes before the end of track ${t + 1} (chunk at byte ${p}): it looks cut short; kept what could be read.`);
      cut = true;
    } else if (out.end === END_NO_EOT) {
      warnings.add(`${trackLabel(t, p)} has no End of Track event; read to the end of its chunk (byte ${chunkEnd}).`);
    }
    if (out.end === END_DAMAGED) {
      warnings.add(`${trackLabel(t, p)} is damaged at byte ${out.offset} (${out.problem}); kept the track up to there.`);
    }
    if (out.runningAfterMeta >= 0) {
      warnings.add(`${trackLabel(t, p)} continues running status after a meta or sysex event (byte ${out.runningAfterMeta}), which the standard does not allow; read it as meant.`);
    }
    if (out.badTempos > 0) warnings.add(`${trackLabel(t, p)}: ignored ${out.badTempos} tempo event(s) with no usable value (0 microseconds per quarter note, or too short).`);
    if (out.strayOffs > 0) warnings.add(`${trackLabel(t, p)}: ignored ${out.strayOffs} note-off(s) for notes that were not sounding.`);
    if (out.endTick > time.safeFrom && !perTrack) time.safeFrom = out.endTick;
    tracks.push({
      name: out.name,
      channelMask: out.channelMask,
      noteBegin,
      noteEnd: store.count,
      start: perTrack ? time.offset : 0,
      end: out.endSec,
      unclosed: out.unclosed,
      unclosedPitch: out.unclosedFirstPitch,
      unclosedChannel: out.unclosedFirstChannel,
    });
    previousChunk = p;
    p = chunkEnd;
    if (cut) break;
  }

  const trackCount = tracks.length;
  if (trackCount === MAX_TRACKS && p < end) warnings.add(`Read the first ${MAX_TRACKS} tracks and ignored the rest of the file (from byte ${p}).`);
  if (trackCount === 0) {
    const msg = cut || p >= end
      ? `The file has no track: it ends at byte ${end}, before any "MTrk" chunk.`
      : `The file has no track chunk ("MTrk").`;
    return fail(msg, Math.min(p, end));
  }
  if (!cut && trackCount < declaredTracks) {
    warnings.add(`The header announces ${declaredTracks} tracks but the file holds ${trackCount}.`);
  } else if (trackCount > declaredTracks) {
    warnings.add(`The header announces ${declaredTracks} track(s) but the file holds ${trackCount}; all were read.`);
  }
  if (format === 0 && trackCount > 1) warnings.add(`A format 0 file should hold one track; it holds ${trackCount}, played together as in format 1.`);
  return { tracks, events, maps, warnings, late: time.late };
}

/** The tempo map from every tempo event, by tick; ties keep file order, so the later one plays. */
function fullTempoMap(events: EventStore, ppq: number): TempoSegments {
  const idx: number[] = [];
  for (let k = 0; k < events.count; k++) if (events.data[k] >>> EV_SHIFT === EV_TEMPO) idx.push(k);
  idx.sort((a, b) => events.tick[a] - events.tick[b] || a - b);
  const seg = new TempoSegments();
  seg.push(0, DEFAULT_USPQ, ppq);
  for (const k of idx) seg.push(events.tick[k], events.data[k] & EV_PAYLOAD, ppq);
  return seg;
}

function assemble(h: Header, pass: Pass, store: NoteStore): MidiFile {
  const { tracks, events, maps, warnings } = pass;
  const perTrack = h.format === 2 && h.ppq > 0;

  const tempos: MidiTempo[] = [];
  if (h.ppq > 0) {
    for (let m = 0; m < maps.length; m++) {
      const seg = maps[m];
      const off = perTrack ? tracks[m].start : 0;
      for (let j = 0; j < seg.length; j++) tempos.push({ time: off + seg.secs[j], bpm: 60e6 / seg.uspq[j], tick: seg.ticks[j] });
    }
  }

  // Pedal events are most of them (a pianist's right foot): counted first, so their list is
  // made at its size instead of grown.
  const data = events.data;
  const secs = events.sec;
  const trackOf = events.track;
  const count = events.count;
  let pedalCount = 0;
  for (let k = 0; k < count; k++) if (data[k] >>> EV_SHIFT === EV_PEDAL) pedalCount++;
  const pedals: MidiPedal[] = new Array<MidiPedal>(pedalCount);
  const programs: MidiProgram[] = [];
  const timeSignatures: MidiTimeSignature[] = [];
  const keySignatures: MidiKeySignature[] = [];
  let np = 0;
  for (let k = 0; k < count; k++) {
    const d = data[k];
    const kind = d >>> EV_SHIFT;
    const v = d & EV_PAYLOAD;
    if (kind === EV_PEDAL) {
      pedals[np++] = { time: secs[k], track: trackOf[k], channel: v >> 1, down: (v & 1) === 1 };
      continue;
    }
    const time = secs[k];
    const track = trackOf[k];
    if (kind === EV_PROGRAM) programs.push({ time, track, channel: v >> 7, program: v & 0x7f });
    else if (kind === EV_TIME_SIGNATURE) timeSignatures.push({ time, tick: events.tick[k], numerator: v >> 3, denominator: 1 << (v & 7) });
    else if (kind === EV_KEY_SIGNATURE) keySignatures.push({ time, key: (v >> 1) - 7, minor: (v & 1) === 1 });
    else if (kind === EV_TEMPO && h.ppq === 0) tempos.push({ time, bpm: 60e6 / v, tick: events.tick[k] });
  }
  // Each list is in order within a track; a stable sort merges the tracks.
  sortByTime(pedals);
  sortByTime(programs);
  sortByTime(timeSignatures);
  sortByTime(keySignatures);
  sortByTime(tempos);

  const notes = noteTable(store, tracks);
  // Every note ends at or before its track's end (a note-off is an event of the track, and
  // notes left open end with it), so the latest track end is also the latest note end.
  let duration = 0;

  const outTracks: MidiTrack[] = [];
  for (let t = 0; t < tracks.length; t++) {
    const r = tracks[t];
    const channels: number[] = [];
    for (let c = 0; c < 16; c++) if (r.channelMask & (1 << c)) channels.push(c);
    const noteCount = r.noteEnd - r.noteBegin;
    if (r.end > duration) duration = r.end;
    outTracks.push({
      name: r.name,
      channels,
      noteCount,
      isDrums: noteCount > 0 && r.channelMask === 1 << DRUM_CHANNEL,
      start: r.start,
      end: r.end,
    });
    if (r.unclosed > 0) {
      warnings.add(
        `Track ${t + 1}: ${r.unclosed} note(s) never turned off (the first: pitch ${r.unclosedPitch} on channel ${r.unclosedChannel + 1}); closed at the track's end (${fmtSec(r.end)}).`,
      );
    }
  }

  return {
    format: h.format,
    division: h.division,
    tracks: outTracks,
    tempos,
    timeSignatures,
    keySignatures,
    notes,
    pedals,
    programs,
    duration,
    warnings: warnings.done(),
  };
}

function sortByTime(list: { time: number }[]): void {
  for (let k = 1; k < list.length; k++) {
    if (list[k].time < list[k - 1].time) {
      list.sort((a, b) => a.time - b.time);
      return;
    }
  }
}
