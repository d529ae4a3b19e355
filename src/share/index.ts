/** Share links (docs/share.md): the app's state in the URL's hash, and loading a hosted piece. */
export {
  decodeShareHash,
  defaultShareState,
  encodeShareHash,
  shareUrl,
  DEFAULT_SHARE_CAMERA,
  HASH_VERSION,
  LONG_LINK_CHARS,
  MAX_EMBED_COMPRESSED_BYTES,
  MAX_EMBED_PIECE_BYTES,
  MAX_HASH_LENGTH,
  MAX_START_SECONDS,
  type DecodeResult,
  type EncodeOptions,
  type EncodeResult,
  type LessonLayout,
  type LessonMode,
  type SharedPiece,
  type ShareState,
} from './hash.ts';
export {
  fetchPiece,
  DEFAULT_FETCH_MAX_BYTES,
  DEFAULT_FETCH_TIMEOUT_MS,
  type FetchFailure,
  type FetchLike,
  type FetchPieceOptions,
  type FetchPieceResult,
} from './fetch.ts';
export { checkPieceUrl, MAX_PIECE_URL_LENGTH, type PieceUrlCheck } from './pieceUrl.ts';
export { cleanName, MAX_NAME_LENGTH } from './text.ts';
