/**
 * Share links: the state a lesson needs (settings, camera, piece, start, lesson view) in the
 * URL's hash, which browsers never send to a server (DESIGN.md "Sharing"; docs/share.md has
 * the format and limits). Decoding treats the hash as hostile: its length is capped before
 * any work, every number is checked and clamped by the same gates the app uses
 * (sanitizeSettings, clampCamera), the embedded piece is inflated under a hard output cap,
 * and the result is data plus plain-text messages (shown with textContent), never markup.
 */
import { clampCamera, DEFAULT_VIEW, type CameraState } from '../render/framing.ts';
import { MAX_RATE, MIN_RATE } from '../player/transport.ts';
import { DEFAULT_SETTINGS, sanitizeSettings, SPLIT_MAX, SPLIT_MIN, type DanceSettings } from '../sim/settings.ts';
import { base64urlLength, decodeBase64url, encodeBase64url } from './base64url.ts';
import { crc32Hex } from './crc32.ts';
import { deflateRaw, inflateRawCapped } from './deflate.ts';
import { checkPieceUrl } from './pieceUrl.ts';
import { cleanName, sizeText } from './text.ts';

/** The format written; decoding reads links without `v` as this one too. */
export const HASH_VERSION = 1;

/**
 * Compressed MIDI a link may embed. 32 KiB is ~43,700 base64url characters: most piano pieces
 * (20–100 KB of MIDI, deflating 3–5×) fit, and the link stays far below browsers' URL limits
 * (Chromium 2 MB) and within what e-mail, documents and most chat apps carry (docs/share.md).
 */
export const MAX_EMBED_COMPRESSED_BYTES = 32 * 1024;

/** MIDI bytes an embedded piece may inflate to: the decompression-bomb cap. */
export const MAX_EMBED_PIECE_BYTES = 1024 * 1024;

/** Hash characters read at all; a longer hash is refused before it is parsed. */
export const MAX_HASH_LENGTH = 48 * 1024;

/** Latest start position a link may ask for (s); the app clamps it to the piece's length. */
export const MAX_START_SECONDS = 24 * 60 * 60;

/** Past this many characters some chat apps cut or refuse a link (Discord's message limit, SMS). */
export const LONG_LINK_CHARS = 2000;

/** Where clampCamera falls back for a missing component: the stage's opening view. */
export const DEFAULT_SHARE_CAMERA: CameraState = Object.freeze({
  azimuth: DEFAULT_VIEW.azimuth,
  elevation: DEFAULT_VIEW.elevation,
  distance: 3.4,
  target: Object.freeze([0, 0.95, 0] as const),
});

export type LessonMode = 'wait' | 'follow';
/** Where the teacher puppet stands in a lesson: beside the student's, or over it as a ghost. */
export type LessonLayout = 'beside' | 'ghost';

export type SharedPiece =
  /** The MIDI file itself, carried in the link. `name` '' means "use the file's own". */
  | { readonly kind: 'embedded'; readonly bytes: Uint8Array; readonly name: string }
  /** A hosted .mid, fetched with fetchPiece. */
  | { readonly kind: 'url'; readonly url: string; readonly name?: string };

export interface ShareState {
  readonly settings: DanceSettings;
  /** Absent: the app frames the puppet itself. */
  readonly camera?: CameraState;
  /**
   * With `camera`: how much closer than the app's own framing it stood on the sender's screen
   * (Stage.framingZoom). The receiving screen then keeps the camera's angle and target and
   * stands at its own framing distance ÷ this, so a phone shows what a desktop showed.
   * Absent (and in links from before it): the camera's distance as written.
   */
  readonly zoom?: number;
  readonly piece?: SharedPiece;
  /** Piece position to start from, seconds. */
  readonly start: number;
  /** Opens in lesson view. */
  readonly lesson: boolean;
  /** Absent: the app keeps its own. */
  readonly mode?: LessonMode;
  /** Absent: beside. */
  readonly layout?: LessonLayout;
  /** Playback rate ×, MIN_RATE…MAX_RATE; absent: ×1. */
  readonly tempo?: number;
  /** The A–B loop the teacher set, piece seconds (a < b); absent: none. */
  readonly loop?: { readonly a: number; readonly b: number };
}

export interface EncodeOptions {
  /**
   * The https address the piece was opened from. A piece too large to embed is then shared by
   * this address instead of being refused.
   */
  readonly fallbackUrl?: string;
}

export type EncodeResult =
  | { readonly ok: true; readonly hash: string; readonly notes: readonly string[] }
  | { readonly ok: false; readonly message: string };

export interface DecodeResult {
  readonly state: ShareState;
  /** One plain-text sentence per part of the link that could not be used. */
  readonly messages: readonly string[];
  /** The hash held share-link keys (false for '', '#', or an ordinary '#section' anchor). */
  readonly found: boolean;
  /**
   * The link carried a piece, or an address for one, that cannot be used (its message is in
   * `messages`): `state.piece` is then absent although the link meant one, and `state.start`
   * and `state.lesson` were meant for that piece, not for the demo.
   */
  readonly pieceLost: boolean;
}

/** The keys of the format, in the order they are written (docs/share.md). */
const KEY = {
  version: 'v',
  build: 'b',
  split: 'sp',
  followHands: 'fh',
  stiffness: 'st',
  sway: 'sw',
  settle: 'se',
  camera: 'cam',
  zoom: 'cz',
  start: 't',
  lesson: 'lesson',
  mode: 'mode',
  layout: 'layout',
  tempo: 'tempo',
  loop: 'loop',
  check: 'mc',
  name: 'n',
  url: 'u',
  midi: 'm',
} as const;

const KNOWN_KEYS: ReadonlySet<string> = new Set(Object.values(KEY));

const SETTING_KEYS: readonly (readonly [keyof DanceSettings, string])[] = [
  ['build', KEY.build],
  ['split', KEY.split],
  ['followHands', KEY.followHands],
  ['stiffness', KEY.stiffness],
  ['sway', KEY.sway],
  ['settle', KEY.settle],
];

const NUMERIC_SETTINGS: ReadonlySet<keyof DanceSettings> = new Set<keyof DanceSettings>(['split', 'stiffness', 'sway', 'settle']);

const SETTING_TEXT: Record<keyof DanceSettings, { readonly what: string; readonly valid: string }> = {
  build: { what: 'puppet build', valid: '“female” or “male”' },
  split: { what: 'split point', valid: `a MIDI note from ${SPLIT_MIN} to ${SPLIT_MAX}` },
  followHands: { what: '“follow the hands” setting', valid: '1 or 0' },
  stiffness: { what: 'stiffness', valid: 'a number from 0 to 1' },
  sway: { what: 'sway', valid: 'a number from 0 to 1' },
  settle: { what: 'settle', valid: 'a number from 0 to 1' },
};

export function defaultShareState(): ShareState {
  return { settings: { ...DEFAULT_SETTINGS }, start: 0, lesson: false };
}

function clamp(x: number, lo: number, hi: number): number {
  return x < lo ? lo : x > hi ? hi : x;
}

/** Shortest text that reads back as the same double; '-0' keeps the sign String() drops. */
function numberText(x: number): string {
  return Object.is(x, -0) ? '-0' : String(x);
}

// A plain decimal, as numberText writes (no hex, no "Infinity", no empty string meaning 0).
const NUMBER = /^[-+]?(\d+\.?\d*|\.\d+)(e[-+]?\d+)?$/i;
/** Longest number text read: a double's shortest form is at most 24 characters. */
const MAX_NUMBER_CHARS = 32;

function parseNumber(text: string): number | null {
  if (text.length > MAX_NUMBER_CHARS || !NUMBER.test(text)) return null;
  const n = Number(text);
  return Number.isFinite(n) ? n : null;
}

/**
 * Azimuths beyond this (rad) are not wrapped but replaced: clampCamera's wrap
 * az − 2π·round(az / 2π) loses all precision for huge values (at 1e300 its error is ~1e284).
 */
const MAX_AZIMUTH = 1000;

/** clampCamera, plus whether anything but the azimuth's wrap around the circle changed. */
function gateCamera(s: CameraState): { readonly camera: CameraState; readonly changed: boolean } {
  const farAzimuth = !(Math.abs(s.azimuth) <= MAX_AZIMUTH);
  const c = clampCamera(farAzimuth ? { ...s, azimuth: DEFAULT_SHARE_CAMERA.azimuth } : s, DEFAULT_SHARE_CAMERA);
  const t = s.target;
  const changed = farAzimuth || c.elevation !== s.elevation || c.distance !== s.distance || c.target[0] !== t[0] || c.target[1] !== t[1] || c.target[2] !== t[2];
  return { camera: c, changed };
}

function clampStart(t: number): number {
  // -0 and 0 are one position; store the plain one.
  return Number.isFinite(t) ? clamp(t, 0, MAX_START_SECONDS) + 0 : 0;
}

/** A link's camera zoom: 1/20 to 20 times the framing, to 4 decimals (a link stays short). */
const MIN_ZOOM = 0.05;
const MAX_ZOOM = 20;
function clampZoom(z: number): number {
  return Math.round(clamp(z, MIN_ZOOM, MAX_ZOOM) * 1e4) / 1e4;
}

function clampTempo(r: number): number {
  return clamp(r, MIN_RATE, MAX_RATE);
}

// Characters left as they are in a value: unreserved ones and the few that keep a camera or an
// address readable. Everything else, '&', '=', '+', '%', '#', quotes, brackets, spaces and all of
// non-ASCII included, is percent-encoded (UTF-8), so linkifiers and URLSearchParams agree.
const KEEP = /^[A-Za-z0-9\-._~,:/@;]$/;

const utf8 = new TextEncoder();

function escapeValue(v: string): string {
  let out = '';
  for (const ch of v) {
    if (KEEP.test(ch)) out += ch;
    else for (const b of utf8.encode(ch)) out += `%${b.toString(16).toUpperCase().padStart(2, '0')}`;
  }
  return out;
}

function linkTooLarge(detail: string): string {
  return (
    `This piece is too large to put in a link (${detail}). ` +
    'Put the .mid file on a web server that allows cross-origin loading and open it from its https:// address; the link can then name that address.'
  );
}

/**
 * The hash ('#v=1&…') for `state`. Every value passes the app's own gates first, so what is
 * written is what decodes. A piece too large to embed is refused with a message, unless
 * `options.fallbackUrl` gives an https address to share it by. Never throws.
 */
export async function encodeShareHash(state: ShareState, options: EncodeOptions = {}): Promise<EncodeResult> {
  try {
    const parts: [string, string][] = [[KEY.version, String(HASH_VERSION)]];
    const s = sanitizeSettings(state.settings).settings;
    parts.push([KEY.build, s.build], [KEY.split, numberText(s.split)], [KEY.followHands, s.followHands ? '1' : '0']);
    parts.push([KEY.stiffness, numberText(s.stiffness)], [KEY.sway, numberText(s.sway)], [KEY.settle, numberText(s.settle)]);
    if (state.camera !== undefined) {
      const c = gateCamera(state.camera).camera;
      parts.push([KEY.camera, [c.azimuth, c.elevation, c.distance, ...c.target].map(numberText).join(',')]);
      if (state.zoom !== undefined && Number.isFinite(state.zoom)) parts.push([KEY.zoom, numberText(clampZoom(state.zoom))]);
    }
    parts.push([KEY.start, numberText(clampStart(state.start))], [KEY.lesson, state.lesson ? '1' : '0']);
    if (state.mode === 'wait' || state.mode === 'follow') parts.push([KEY.mode, state.mode]);
    if (state.layout === 'ghost' || state.layout === 'beside') parts.push([KEY.layout, state.layout]);
    if (state.tempo !== undefined && Number.isFinite(state.tempo)) parts.push([KEY.tempo, numberText(clampTempo(state.tempo))]);
    const loop = state.loop;
    if (loop !== undefined && Number.isFinite(loop.a) && Number.isFinite(loop.b) && clampStart(loop.a) < clampStart(loop.b)) {
      parts.push([KEY.loop, `${numberText(clampStart(loop.a))},${numberText(clampStart(loop.b))}`]);
    }

    const notes: string[] = [];
    const piece = state.piece;
    if (piece !== undefined) {
      const name = cleanName(piece.name ?? '');
      let byUrl: string | undefined = piece.kind === 'url' ? piece.url : undefined;
      let midi: string | undefined;
      if (piece.kind === 'embedded') {
        let refusal: string | undefined;
        if (piece.bytes.length === 0) return { ok: false, message: 'The piece is empty, so there is nothing to put in the link.' };
        if (piece.bytes.length > MAX_EMBED_PIECE_BYTES) {
          refusal = linkTooLarge(`${sizeText(piece.bytes.length)}; a link holds pieces up to ${sizeText(MAX_EMBED_PIECE_BYTES)}`);
        } else {
          const packed = await deflateRaw(piece.bytes);
          if (packed === null) refusal = 'This browser cannot compress a piece for a link (it lacks CompressionStream).';
          else if (packed.length > MAX_EMBED_COMPRESSED_BYTES) {
            refusal = linkTooLarge(`${sizeText(packed.length)} compressed; a link holds at most ${sizeText(MAX_EMBED_COMPRESSED_BYTES)}`);
          } else midi = encodeBase64url(packed);
        }
        if (refusal !== undefined) {
          if (options.fallbackUrl === undefined) return { ok: false, message: refusal };
          byUrl = options.fallbackUrl;
          notes.push('The piece is too large to put in the link itself, so the link names the address it was opened from.');
        }
      }
      if (byUrl !== undefined) {
        const checked = checkPieceUrl(byUrl);
        if (!checked.ok) return { ok: false, message: `${checked.message} The link cannot name it.` };
        byUrl = checked.url.href;
      }
      // The embedded piece's check, before the name: a link cut short keeps it.
      if (midi !== undefined && piece.kind === 'embedded') parts.push([KEY.check, crc32Hex(piece.bytes)]);
      if (name !== '') parts.push([KEY.name, name]);
      if (midi !== undefined) parts.push([KEY.midi, midi]);
      else if (byUrl !== undefined) parts.push([KEY.url, byUrl]);
    }

    const hash = `#${parts.map(([k, v]) => `${k}=${escapeValue(v)}`).join('&')}`;
    // Unreachable with the caps above (43.7k + names + numbers < 48k); kept so decoding never refuses our own link.
    if (hash.length > MAX_HASH_LENGTH) return { ok: false, message: linkTooLarge(`the link would be ${hash.length} characters long`) };
    if (hash.length > LONG_LINK_CHARS) {
      notes.push(
        `The link is ${hash.length.toLocaleString('en-US')} characters long; some chat apps cut links longer than about ${LONG_LINK_CHARS.toLocaleString('en-US')} characters, so if it arrives broken, send it by e-mail or in a document.`,
      );
    }
    return { ok: true, hash, notes };
  } catch {
    return { ok: false, message: 'Could not make a link for this state.' };
  }
}

/** The page address with `hash` (the query string is dropped: the state lives in the hash). */
export function shareUrl(location: { readonly origin: string; readonly pathname: string }, hash: string): string {
  return `${location.origin}${location.pathname}${hash.startsWith('#') ? hash : `#${hash}`}`;
}

/**
 * The state a hash describes. Never throws, never waits on the network, and does bounded work
 * whatever the input: a part that cannot be used is replaced by its default with one message.
 * Unknown keys are ignored without a message (a newer version's extras must not nag an older app).
 */
export async function decodeShareHash(hash: string): Promise<DecodeResult> {
  try {
    return await decodeChecked(hash);
  } catch {
    return { state: defaultShareState(), found: true, pieceLost: false, messages: ['This link could not be read, so Ayatsuri opened with its usual settings.'] };
  }
}

async function decodeChecked(hash: string): Promise<DecodeResult> {
  const messages: string[] = [];
  if (typeof hash !== 'string') return { state: defaultShareState(), messages, found: false, pieceLost: false };
  if (hash.length > MAX_HASH_LENGTH) {
    messages.push(
      `This link is too long to open (${hash.length.toLocaleString('en-US')} characters; a link may hold at most ${MAX_HASH_LENGTH.toLocaleString('en-US')}), so Ayatsuri opened with its usual settings.`,
    );
    return { state: defaultShareState(), messages, found: true, pieceLost: false };
  }
  const params = new URLSearchParams(hash.startsWith('#') ? hash.slice(1) : hash);
  let found = false;
  for (const k of params.keys()) {
    if (KNOWN_KEYS.has(k)) {
      found = true;
      break;
    }
  }
  if (!found) return { state: defaultShareState(), messages, found, pieceLost: false };

  const version = params.get(KEY.version);
  if (version !== null && version !== String(HASH_VERSION)) {
    messages.push(
      /^\d{1,6}$/.test(version) && Number(version) > HASH_VERSION
        ? 'This link was made by a newer version of Ayatsuri; the parts this version understands were used.'
        : 'This link names a format version Ayatsuri does not know; the parts it understands were used.',
    );
  }

  // Settings: the app's one gate does the checking. A number must be written as every other
  // number in a link is (parseNumber: plain decimal, no hex, no padding); one that is not is
  // given to the gate as NaN, so it is replaced and said.
  const raw: Record<string, string | number> = {};
  for (const [field, key] of SETTING_KEYS) {
    const v = params.get(key);
    if (v !== null) raw[field] = NUMERIC_SETTINGS.has(field) ? (parseNumber(v) ?? NaN) : v;
  }
  const { settings, corrected } = sanitizeSettings(raw);
  for (const field of corrected as readonly (keyof DanceSettings)[]) {
    const t = SETTING_TEXT[field];
    const used = settings[field];
    const shown = typeof used === 'boolean' ? (used ? 'on' : 'off') : String(used);
    messages.push(`The ${t.what} in the link is not usable (it must be ${t.valid}); ${shown} is used instead.`);
  }

  const state: { -readonly [K in keyof ShareState]: ShareState[K] } = { settings, start: 0, lesson: false };

  const cam = params.get(KEY.camera);
  if (cam !== null) {
    const nums = cam.length <= 6 * (MAX_NUMBER_CHARS + 1) ? cam.split(',').map(parseNumber) : [];
    if (nums.length !== 6 || nums.some((n) => n === null)) {
      messages.push('The camera view in the link could not be read (it needs six numbers), so the usual view is used.');
    } else {
      const [az, el, dist, tx, ty, tz] = nums as number[];
      const { camera, changed } = gateCamera({ azimuth: az, elevation: el, distance: dist, target: [tx, ty, tz] });
      if (changed) messages.push('The camera view in the link was out of range; the nearest allowed view is used.');
      state.camera = camera;
      const zoom = params.get(KEY.zoom);
      if (zoom !== null) {
        const z = parseNumber(zoom);
        if (z === null || !(z >= MIN_ZOOM && z <= MAX_ZOOM)) {
          messages.push(`The camera zoom in the link is not a number from ${MIN_ZOOM} to ${MAX_ZOOM}, so the view keeps the distance it was saved with.`);
        } else state.zoom = z;
      }
    }
  }

  const t = params.get(KEY.start);
  if (t !== null) {
    const n = parseNumber(t);
    if (n === null) messages.push('The start position in the link is not a number of seconds, so the piece starts at the beginning.');
    else {
      state.start = clampStart(n);
      if (state.start !== n + 0) messages.push(`The start position in the link is out of range; ${numberText(state.start)} s is used.`);
    }
  }

  const lesson = params.get(KEY.lesson);
  if (lesson === '1') state.lesson = true;
  else if (lesson !== null && lesson !== '0') messages.push('The lesson-view setting in the link is not 1 or 0, so the usual view is used.');

  const mode = params.get(KEY.mode);
  if (mode === 'wait' || mode === 'follow') state.mode = mode;
  else if (mode !== null) messages.push('The lesson mode in the link is not “wait” or “follow”, so the app keeps its own.');

  const layout = params.get(KEY.layout);
  if (layout === 'beside' || layout === 'ghost') state.layout = layout;
  else if (layout !== null) messages.push('The lesson layout in the link is not “beside” or “ghost”, so the teacher stands beside.');

  const tempo = params.get(KEY.tempo);
  if (tempo !== null) {
    const n = parseNumber(tempo);
    if (n === null) messages.push(`The tempo in the link is not a number (it must be from ${MIN_RATE} to ${MAX_RATE}), so the app keeps its own.`);
    else {
      state.tempo = clampTempo(n);
      if (state.tempo !== n) messages.push(`The tempo in the link is out of range (it must be from ${MIN_RATE} to ${MAX_RATE}); ×${state.tempo} is used.`);
    }
  }

  const loop = params.get(KEY.loop);
  if (loop !== null) {
    const ab = loop.length <= 2 * (MAX_NUMBER_CHARS + 1) ? loop.split(',').map(parseNumber) : [];
    const [a, b] = ab;
    if (ab.length !== 2 || a === null || b === null || !(a >= 0 && b > a && b <= MAX_START_SECONDS)) {
      messages.push('The A–B loop in the link could not be read (it needs two times in seconds, A before B), so the piece plays without a loop.');
    } else state.loop = { a: a + 0, b };
  }

  const name = cleanName(params.get(KEY.name) ?? '');
  const midi = params.get(KEY.midi);
  const url = params.get(KEY.url);
  if (midi !== null) {
    if (url !== null) messages.push('The link holds both a piece and an address for one; the piece in the link is used.');
    const got = await readEmbedded(midi);
    const check = params.get(KEY.check);
    if (typeof got === 'string') messages.push(got);
    else if (check !== null && check.toLowerCase() !== crc32Hex(got)) {
      // Links made before the check have none, and open as before.
      messages.push('The piece in the link was changed on the way (it does not match the check the link carries), so it was not loaded.');
    } else state.piece = { kind: 'embedded', bytes: got, name };
  } else if (url !== null) {
    const checked = checkPieceUrl(url);
    if (!checked.ok) messages.push(`${checked.message} The piece was not loaded.`);
    else state.piece = name === '' ? { kind: 'url', url: checked.url.href } : { kind: 'url', url: checked.url.href, name };
  } else if (name !== '') {
    // The name is written just before the piece (docs/share.md): a link that names a piece but
    // holds none was cut short after the name, and the demo is not what it meant.
    // (The message does not echo the name: no text from a link reaches a message.)
    messages.push('The link names a piece but does not hold it: it was probably cut short when it was copied, so the piece was not loaded.');
  }
  // The check, like the name, is written before the piece: a link cut after it lost its piece.
  const pieceLost = (midi !== null || url !== null || name !== '' || params.get(KEY.check) !== null) && state.piece === undefined;
  return { state, messages, found, pieceLost };
}

/** The MIDI bytes of an `m` value, or the message saying why there are none. */
async function readEmbedded(text: string): Promise<Uint8Array<ArrayBuffer> | string> {
  const damaged = 'The piece in the link is damaged (the link may have been cut short or changed when it was copied), so it was not loaded.';
  // Checked before decoding: the base64 of the largest allowed piece, and at most two '='.
  if (text.length > base64urlLength(MAX_EMBED_COMPRESSED_BYTES) + 2) {
    return `The piece in the link is larger than the ${sizeText(MAX_EMBED_COMPRESSED_BYTES)} a link may hold, so it was not loaded.`;
  }
  const packed = decodeBase64url(text);
  if (packed === null || packed.length === 0) return damaged;
  const r = await inflateRawCapped(packed, MAX_EMBED_PIECE_BYTES);
  if (r.ok) return r.bytes.length === 0 ? 'The piece in the link is empty.' : r.bytes;
  if (r.reason === 'unsupported') return 'This browser cannot unpack the piece in the link (it lacks DecompressionStream); open the piece from a file instead.';
  if (r.reason === 'too-large') return `The piece in the link unpacks to more than ${sizeText(MAX_EMBED_PIECE_BYTES)}, more than a link may hold, so it was not loaded.`;
  return damaged;
}
