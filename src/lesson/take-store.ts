/**
 * Keeps a take in the page's storage while it is recorded, so that a reload by accident
 * mid-take loses nothing (issue 5 item 6). Works over any `StorageLike` (the lead passes
 * `window.localStorage` or `sessionStorage`; tests pass a Map). Never throws: a full quota,
 * storage switched off or damaged content come back as a sentence for the user.
 *
 * Layout (docs/lesson.md "Keeping a take across a reload"): one small JSON header under
 * `key`, and the event log in chunks of CHUNK_EVENTS events under `key.0`, `key.1`, … A
 * chunk, once full, is never written again, so saving every second rewrites only the last
 * chunk and the header. The header is written last: if a write fails half-way, what the
 * header names is still all there.
 *
 * An event is a delta time then a kind letter and fixed-width hex fields:
 *   <dt>N<pitch:2><velocity:2><channel:1><hand:1>   note-on (hand '-', 'L' or 'R')
 *   <dt>F<pitch:2><release:2><channel:1>            note-off (release 'ff' = none measured)
 *   <dt>P<channel:1><down:1>                        pedal
 *   <dt>A                                           all notes off
 * dt is the time since the previous event of the chunk (the first: since the take's start)
 * in units of 0.1 ms, in base 36 (lower case, '-' if negative). A chunk is
 * `<count>:<events>:<fnv-1a hash>`; a hash or count that does not match is damage.
 */
import {
  buildTake,
  LOG_ALL_OFF,
  LOG_HAND_L,
  LOG_HAND_NONE,
  LOG_HAND_R,
  LOG_NO_RELEASE,
  LOG_OFF,
  LOG_ON,
  LOG_PEDAL,
  type StopReason,
  type Take,
  TakeLog,
} from './take.ts';

/** The part of the Web Storage API the store uses. */
export interface StorageLike {
  getItem(key: string): string | null;
  setItem(key: string, value: string): void;
  removeItem(key: string): void;
}

export interface TakeHeader {
  readonly bpm: number;
  readonly countInBeats: number;
}

export interface SaveState extends TakeHeader {
  /** Take seconds up to which the take is saved (keys still down are closed here on restore). */
  readonly end: number;
  /** Set once the take is stopped (it stays kept until saved or discarded). */
  readonly stopReason: StopReason | null;
}

export type StoreResult = { readonly ok: true } | { readonly ok: false; readonly message: string };

export interface RestoreResult {
  /** The take found; null when there is none (or none could be read). */
  readonly take: Take | null;
  /** For the user: what was found damaged or only partly kept; null when all is well. */
  readonly message: string | null;
}

export const DEFAULT_TAKE_KEY = 'ayatsuri.take';
export const CHUNK_EVENTS = 1024;
const FORMAT_VERSION = 1;
/** Time unit of the encoding: 0.1 ms, a tenth of a tick at 480 ppq and 120 bpm. */
const TIME_UNITS_PER_S = 10_000;
/** A header naming more chunks than this is damage (the recorder's bound is 200k events). */
const MAX_CHUNKS = 4096;

interface Header {
  v: number;
  bpm: number;
  beats: number;
  count: number;
  end: number;
  reason: StopReason | null;
  chunk: number;
}

export class TakeStore {
  constructor(
    private readonly storage: StorageLike,
    readonly key: string = DEFAULT_TAKE_KEY,
  ) {}

  /** A new take: forgets the kept one and writes an empty header. */
  begin(header: TakeHeader): StoreResult {
    this.discard();
    return this.writeHeader({ v: FORMAT_VERSION, bpm: header.bpm, beats: header.countInBeats, count: 0, end: 0, reason: null, chunk: CHUNK_EVENTS });
  }

  /**
   * Saves the log. Events before `from` are already saved (the caller's count after its
   * last successful save): only the chunks from the one holding `from` on are written.
   */
  save(log: TakeLog, from: number, state: SaveState): StoreResult {
    const first = Math.floor(Math.max(0, Math.min(from, log.count)) / CHUNK_EVENTS);
    const chunks = Math.ceil(log.count / CHUNK_EVENTS);
    for (let c = first; c < chunks; c++) {
      const r = this.set(`${this.key}.${c}`, encodeChunk(log, c * CHUNK_EVENTS, Math.min(log.count, (c + 1) * CHUNK_EVENTS)));
      if (!r.ok) return r;
    }
    return this.writeHeader({
      v: FORMAT_VERSION,
      bpm: state.bpm,
      beats: state.countInBeats,
      count: log.count,
      end: state.end,
      reason: state.stopReason,
      chunk: CHUNK_EVENTS,
    });
  }

  /** The kept take, if any. A damaged header is dropped with a message; a damaged chunk keeps what came before it. */
  restore(): RestoreResult {
    let text: string | null;
    try {
      text = this.storage.getItem(this.key);
    } catch (e) {
      return { take: null, message: `The page’s storage cannot be read (${errorName(e)}), so no take was restored.` };
    }
    if (text === null) return { take: null, message: null };
    const header = parseHeader(text);
    if (header === null) {
      this.discard();
      return { take: null, message: 'A take kept from before the reload was damaged and has been ignored.' };
    }
    const log = new TakeLog();
    let damagedAt = -1;
    const chunks = Math.ceil(header.count / header.chunk);
    for (let c = 0; c < chunks; c++) {
      const want = Math.min(header.chunk, header.count - c * header.chunk);
      let chunk: string | null = null;
      try {
        chunk = this.storage.getItem(`${this.key}.${c}`);
      } catch {
        chunk = null;
      }
      if (chunk === null || !decodeChunk(chunk, want, log)) {
        damagedAt = c;
        break;
      }
    }
    if (log.count === 0 && damagedAt >= 0) {
      this.discard();
      return { take: null, message: 'A take kept from before the reload was damaged and has been ignored.' };
    }
    let end = header.end;
    if (damagedAt >= 0) end = log.count > 0 ? log.time[log.count - 1] : 0;
    const take = buildTake(log, end, { bpm: header.bpm, countInBeats: header.beats, stopReason: 'restored' });
    // Armed but nothing played (or only a pedal): nothing worth offering.
    if (take.notes.length === 0) {
      this.discard();
      return { take: null, message: null };
    }
    const message =
      damagedAt >= 0
        ? `Part of the take kept from before the reload was damaged; its first ${take.duration.toFixed(1)} s were restored.`
        : null;
    return { take, message };
  }

  /** Forgets the kept take (after it was saved elsewhere, or discarded). */
  discard(): void {
    let n = 0;
    try {
      const h = parseHeader(this.storage.getItem(this.key) ?? '');
      n = h === null ? 0 : Math.ceil(h.count / h.chunk);
    } catch {
      n = 0;
    }
    try {
      this.storage.removeItem(this.key);
      // Chunks the header named, and any beyond (a header lost or damaged): stop at the first gap.
      for (let c = 0; c < MAX_CHUNKS; c++) {
        const k = `${this.key}.${c}`;
        if (c >= n && this.storage.getItem(k) === null) break;
        this.storage.removeItem(k);
      }
    } catch {
      // Storage that cannot be written cannot hold a take either.
    }
  }

  private writeHeader(h: Header): StoreResult {
    return this.set(this.key, JSON.stringify(h));
  }

  private set(key: string, value: string): StoreResult {
    try {
      this.storage.setItem(key, value);
      return { ok: true };
    } catch (e) {
      const name = errorName(e);
      const full = name === 'QuotaExceededError' || name === 'NS_ERROR_DOM_QUOTA_REACHED';
      return {
        ok: false,
        message: full
          ? 'The page’s storage is full: the rest of this take will not survive a reload. Save it soon.'
          : `The page’s storage refused the take (${name}): it will not survive a reload. Save it soon.`,
      };
    }
  }
}

function errorName(e: unknown): string {
  if (typeof e === 'object' && e !== null && 'name' in e && typeof e.name === 'string') return e.name;
  return 'error';
}

/**
 * A stored JSON object's fields, or null where `text` is not JSON or not an object (an entry
 * damaged or edited by hand): each caller then checks every field it reads.
 */
export function parseJsonRecord(text: string): Record<string, unknown> | null {
  let v: unknown;
  try {
    v = JSON.parse(text);
  } catch {
    return null;
  }
  return typeof v === 'object' && v !== null ? (v as Record<string, unknown>) : null;
}

function parseHeader(text: string): Header | null {
  const o = parseJsonRecord(text);
  if (o === null) return null;
  const num = (x: unknown): x is number => typeof x === 'number' && Number.isFinite(x);
  if (o.v !== FORMAT_VERSION) return null;
  if (!num(o.bpm) || o.bpm < 20 || o.bpm > 300) return null;
  if (!num(o.beats) || !Number.isInteger(o.beats) || o.beats < 0 || o.beats > 16) return null;
  if (!num(o.count) || !Number.isInteger(o.count) || o.count < 0) return null;
  if (!num(o.chunk) || !Number.isInteger(o.chunk) || o.chunk < 1) return null;
  if (Math.ceil(o.count / o.chunk) > MAX_CHUNKS) return null;
  if (!num(o.end) || o.end < 0) return null;
  const reason = o.reason;
  if (reason !== null && reason !== 'user' && reason !== 'limit' && reason !== 'restored') return null;
  return { v: o.v, bpm: o.bpm, beats: o.beats, count: o.count, end: o.end, reason, chunk: o.chunk };
}

const hex2 = (v: number): string => (v < 16 ? '0' : '') + v.toString(16);

/** 32-bit FNV-1a over the UTF-16 code units (all ASCII here), in base 36. */
function fnv(s: string): string {
  let h = 0x811c9dc5;
  for (let i = 0; i < s.length; i++) {
    h ^= s.charCodeAt(i);
    h = Math.imul(h, 0x01000193);
  }
  return (h >>> 0).toString(36);
}

export function encodeChunk(log: TakeLog, from: number, to: number): string {
  const parts: string[] = [];
  let prev = 0;
  for (let i = from; i < to; i++) {
    const tq = Math.round(log.time[i] * TIME_UNITS_PER_S);
    const dt = (tq - prev).toString(36);
    prev = tq;
    switch (log.kind[i]) {
      case LOG_ON: {
        const h = log.hand[i] === LOG_HAND_L ? 'L' : log.hand[i] === LOG_HAND_R ? 'R' : '-';
        parts.push(`${dt}N${hex2(log.pitch[i])}${hex2(log.value[i])}${(log.channel[i] & 15).toString(16)}${h}`);
        break;
      }
      case LOG_OFF:
        parts.push(`${dt}F${hex2(log.pitch[i])}${hex2(log.value[i])}${(log.channel[i] & 15).toString(16)}`);
        break;
      case LOG_PEDAL:
        parts.push(`${dt}P${(log.channel[i] & 15).toString(16)}${log.value[i] === 1 ? '1' : '0'}`);
        break;
      default:
        parts.push(`${dt}A`);
        break;
    }
  }
  const body = parts.join('');
  return `${to - from}:${body}:${fnv(body)}`;
}

const isDt = (c: number): boolean => (c >= 48 && c <= 57) || (c >= 97 && c <= 122) || c === 45; // 0-9 a-z -
const HEX = /^[0-9a-f]+$/;

/**
 * Appends the first `want` events of a chunk to the log. False (nothing appended) when the
 * chunk is damaged: a wrong hash, fewer events than the header says, or a value out of range.
 */
export function decodeChunk(text: string, want: number, log: TakeLog): boolean {
  const a = text.indexOf(':');
  const b = text.lastIndexOf(':');
  if (a <= 0 || b <= a) return false;
  const count = Number(text.slice(0, a));
  const body = text.slice(a + 1, b);
  if (!Number.isInteger(count) || count < want || fnv(body) !== text.slice(b + 1)) return false;
  const start = log.count;
  let p = 0;
  let t = 0;
  let n = 0;
  const field = (len: number): number => {
    const s = body.slice(p, p + len);
    p += len;
    return s.length === len && HEX.test(s) ? parseInt(s, 16) : -1;
  };
  while (n < want) {
    const q = p;
    while (p < body.length && isDt(body.charCodeAt(p))) p++;
    const dt = parseInt(body.slice(q, p), 36);
    if (p === q || !Number.isFinite(dt) || p >= body.length) return fail(log, start);
    t += dt;
    const time = t / TIME_UNITS_PER_S;
    const kind = body[p++];
    if (kind === 'N') {
      const pitch = field(2);
      const vel = field(2);
      const ch = field(1);
      const h = body[p++];
      if (pitch < 0 || pitch > 127 || vel < 1 || vel > 127 || ch < 0 || (h !== '-' && h !== 'L' && h !== 'R')) return fail(log, start);
      log.push(time, LOG_ON, pitch, vel, ch, h === 'L' ? LOG_HAND_L : h === 'R' ? LOG_HAND_R : LOG_HAND_NONE);
    } else if (kind === 'F') {
      const pitch = field(2);
      const rel = field(2);
      const ch = field(1);
      if (pitch < 0 || pitch > 127 || rel < 0 || (rel > 127 && rel !== LOG_NO_RELEASE) || ch < 0) return fail(log, start);
      log.push(time, LOG_OFF, pitch, rel, ch, 0);
    } else if (kind === 'P') {
      const ch = field(1);
      const d = body[p++];
      if (ch < 0 || (d !== '0' && d !== '1')) return fail(log, start);
      log.push(time, LOG_PEDAL, 0, d === '1' ? 1 : 0, ch, 0);
    } else if (kind === 'A') {
      log.push(time, LOG_ALL_OFF, 0, 0, 0, 0);
    } else {
      return fail(log, start);
    }
    n++;
  }
  return true;
}

function fail(log: TakeLog, start: number): false {
  log.count = start;
  return false;
}
