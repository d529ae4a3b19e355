/**
 * File playback on the page (issue 4): the built-in demo on first open, drag-and-drop
 * anywhere (or the open button), the transport bar, sound scheduled ahead and the dance
 * aligned to what is heard. A bad file is explained and the current piece plays on.
 */
import { audioToPageTime } from '../audio/clock.ts';
import { PianoVoice } from '../audio/piano.ts';
import { parseMidi } from '../midi/smf/index.ts';
import type { MidiFile } from '../midi/smf/index.ts';
import { nothingToDance, pieceFromMidi } from '../player/piece.ts';
import { Player } from '../player/player.ts';
import { createTransportUI, type TransportUI } from '../player/transport-ui.ts';
import type { App } from './app.ts';
import type { LiveInputs } from './inputs.ts';
import type { Sound } from './sound.ts';

export const DEMO_URL = 'demo.mid';
export const DEMO_NAME = 'Puppet’s Promenade (built-in demo)';
/** Bigger than any real piano piece; the parser has its own cap as well. */
export const MAX_FILE_BYTES = 16 * 1024 * 1024;

/** Where a loaded piece came from: a share link needs its bytes, or the https address it was fetched from. */
export interface PieceOrigin {
  /** 'take': the student's own take played back (a lesson keeps its reference piece). */
  readonly kind?: 'piece' | 'take' | 'demo';
  /** The https address the bytes were fetched from (a share link may name it instead of embedding). */
  readonly url?: string;
}

export interface LoadedPiece {
  readonly name: string;
  readonly file: MidiFile;
  /** The file's bytes as opened, to embed in a share link. */
  readonly bytes: Uint8Array;
  readonly kind: 'piece' | 'take' | 'demo';
  readonly url: string | undefined;
}

export interface PlaybackOptions {
  /** Start the built-in demo at once (default true). False: the caller calls playDemo() (after reading a share link). */
  readonly demo?: boolean;
}

export interface Playback {
  readonly player: Player;
  readonly ui: TransportUI;
  /** The piece now loaded (its parsed file), for share links and tests. */
  current(): LoadedPiece | null;
  /** Load bytes as a piece; false (and a message) when they are not a playable MIDI file. */
  openBytes(bytes: Uint8Array, name: string, autoplay: boolean, origin?: PieceOrigin): boolean;
  openFile(file: File): Promise<boolean>;
  /**
   * Loads the built-in demo and dances it round and round. Only where no piece is loaded,
   * unless `replace` (a link that names no piece, opened in the same tab: the demo is its
   * piece); and not when another piece is opened while the demo is fetched. True once the
   * demo is the piece loaded (at once if it already was).
   */
  playDemo(replace?: boolean): Promise<boolean>;
  /** Called after every piece loaded. */
  onLoad(fn: (p: LoadedPiece) => void): void;
  /** What a failed open says of the piece loaded now, at the end of its message ('' when none). */
  keptNote(): string;
  /** The voice the piece plays on (not the live one), once sound has started; for diagnostics. */
  pieceVoice(): PianoVoice | null;
}

export function attachPlayback(app: App, inputs: LiveInputs, sound: Sound, options: PlaybackOptions = {}): Playback {
  let current: LoadedPiece | null = null;
  // Files are read asynchronously: the last one dropped or picked (or a piece opened
  // since, openBytes) is the one that plays, even when an earlier, larger file finishes
  // reading after it.
  let opening = 0;
  const loadListeners: ((p: LoadedPiece) => void)[] = [];
  const sim = app.simClient;
  const player = new Player({
    onEvent: (ev) => app.input(ev),
    onRetract: (t) => sim?.flush(t),
    onHeard: (ev) => inputs.piano.showEvent(ev),
    onBeatGrid: (g) => sim?.setBeatGrid(g?.tempos ?? null, g?.offset ?? 0),
    onAnchor: (t) => sim?.anchor(t),
    onState: () => ui.update(),
  });
  const ui = createTransportUI(app.bar.fileSlot, player);
  ui.onSoundRequest(() => sound.request());
  // The piece plays on a voice of its own (same samples, same output): a pause, seek or loop
  // silences what the piece scheduled (allNotesOff on its voice) and not a chord the player
  // is holding on the computer keys, the screen or a MIDI keyboard.
  let pieceVoice: PianoVoice | null = null;
  sound.onReady((_live, ctx) => {
    pieceVoice = new PianoVoice(ctx, sound.bank);
    player.attachAudio({ ctx, voice: pieceVoice, toPage: (t) => audioToPageTime(ctx, t) });
  });

  // Any live playing takes over from the piece (issue 4, item 8). Before the note goes out: the
  // pause releases every string and silences the shared voice, which must not take the
  // note that takes over with them.
  app.beforeInput((e) => {
    if (e.kind === 'noteOn' && e.source !== 'file' && player.playing) {
      player.giveWay();
      inputs.piano.clearSounding('file');
    }
  });

  /** What happens to the piece loaded when another fails to open: said at the end of the message. */
  function kept(): string {
    if (current === null) return '';
    return player.playing ? ' The current piece plays on.' : ' The current piece is kept.';
  }

  /**
   * A piece opened from bytes (a take played back, a link's piece): a file still being read
   * from before is then not opened over it. The demo does not count: a file dropped while
   * the demo downloads is the user's choice over it.
   */
  function openBytes(bytes: Uint8Array, name: string, autoplay: boolean, origin: PieceOrigin = {}): boolean {
    if (origin.kind !== 'demo') opening++;
    return load(bytes, name, autoplay, origin);
  }

  function load(bytes: Uint8Array, name: string, autoplay: boolean, origin: PieceOrigin = {}): boolean {
    if (bytes.length > MAX_FILE_BYTES) return tooBig(name, bytes.length);
    const r = parseMidi(bytes);
    if (!r.ok) {
      app.messages.show('error', `“${name}” could not be opened: ${r.error.message}${kept()}`);
      return false;
    }
    const piece = pieceFromMidi(r.file, { name });
    if (piece.notes.count === 0) {
      app.messages.show('error', `${nothingToDance(name, piece, r.file.warnings)}${kept()}`);
      return false;
    }
    for (const w of r.file.warnings.slice(0, 3)) app.messages.show('warn', `${name}: ${w}`);
    const more = r.file.warnings.length - 3;
    if (more > 0) app.messages.show('warn', `${name}: ${more} more warning${more === 1 ? '' : 's'}.`);
    player.pause();
    inputs.piano.clearSounding('file');
    player.load(piece);
    current = { name, file: r.file, bytes, kind: origin.kind ?? 'piece', url: origin.url };
    if (autoplay) player.play();
    for (const fn of loadListeners) fn(current);
    return true;
  }

  /** The message for a file over the cap, with its size rounded up (so it never reads as the limit itself). */
  function tooBig(name: string, size: number): false {
    const mb = (Math.ceil(size / 104857.6) / 10).toFixed(1);
    app.messages.show('error', `“${name}” is ${mb} MB: too big for a piano piece (the limit is ${MAX_FILE_BYTES / 1048576} MB).${kept()}`);
    return false;
  }


  async function openFile(file: File): Promise<boolean> {
    const call = ++opening;
    if (file.size > MAX_FILE_BYTES) return tooBig(file.name, file.size);
    let bytes: Uint8Array;
    try {
      bytes = new Uint8Array(await file.arrayBuffer());
    } catch (err) {
      if (call !== opening) return false;
      app.messages.show('error', `“${file.name}” could not be read (${String(err)}).${kept()}`);
      return false;
    }
    if (call !== opening) return false; // a newer file was dropped or picked meanwhile
    const ok = load(bytes, file.name, true);
    if (ok) player.repeat = false;
    return ok;
  }

  ui.onOpenFile((f) => void openFile(f));
  attachDropZone(document.body, app, (f) => void openFile(f));

  // The built-in demo: loaded and dancing on first open, round and round until someone plays.
  // Its bytes are fetched once; a failure is said, and the next request tries again.
  let demoBytes: Promise<Uint8Array | null> | null = null;
  function fetchDemo(): Promise<Uint8Array | null> {
    demoBytes ??= fetch(DEMO_URL)
      .then((res) => {
        if (!res.ok) throw new Error(`HTTP ${res.status}`);
        return res.arrayBuffer();
      })
      .then(
        (buf) => new Uint8Array(buf),
        (err: unknown) => {
          app.messages.show('warn', `The demo piece could not be loaded (${String(err)}). Play, or drop a .mid file.`);
          demoBytes = null; // tried again the next time it is asked for (a network blip)
          return null;
        },
      );
    return demoBytes;
  }
  function playDemo(replace = false): Promise<boolean> {
    if (current?.kind === 'demo') return Promise.resolve(true);
    if (!replace && current !== null) return Promise.resolve(false);
    const before = current;
    return fetchDemo().then((bytes) => {
      if (current?.kind === 'demo') return true;
      // A piece opened while the demo was on its way (a file dropped first) wins.
      if (bytes === null || current !== before) return false;
      if (!openBytes(bytes, DEMO_NAME, true, { kind: 'demo' })) return false;
      player.repeat = true;
      return true;
    });
  }
  if (options.demo ?? true) void playDemo();

  return { player, ui, current: () => current, openBytes, openFile, playDemo, onLoad: (fn) => loadListeners.push(fn), keptNote: kept, pieceVoice: () => pieceVoice };
}

/** A file named or typed as a Standard MIDI File (or karaoke, RMID). */
function looksLikeMidi(f: File): boolean {
  return /\.(midi?|kar|smf|rmi)$/i.test(f.name) || f.type === 'audio/midi' || f.type === 'audio/x-midi';
}

/** Drop a file anywhere on the page. */
function attachDropZone(target: HTMLElement, app: App, open: (f: File) => void): void {
  let depth = 0;
  const hasFiles = (e: DragEvent): boolean => e.dataTransfer !== null && Array.from(e.dataTransfer.types).includes('Files');
  target.addEventListener('dragenter', (e) => {
    if (!hasFiles(e)) return;
    e.preventDefault();
    depth++;
    document.body.classList.add('dropping');
  });
  target.addEventListener('dragover', (e) => {
    if (!hasFiles(e)) return;
    e.preventDefault();
    if (e.dataTransfer !== null) e.dataTransfer.dropEffect = 'copy';
  });
  target.addEventListener('dragleave', () => {
    depth = Math.max(0, depth - 1);
    if (depth === 0) document.body.classList.remove('dropping');
  });
  target.addEventListener('drop', (e) => {
    e.preventDefault();
    depth = 0;
    document.body.classList.remove('dropping');
    const files = e.dataTransfer?.files;
    if (files === undefined || files.length === 0) {
      app.messages.show('warn', 'Nothing to open in what was dropped: drop a .mid file.');
      return;
    }
    const list = Array.from(files);
    // One piece plays at a time: the first MIDI file among those dropped (a photo dropped
    // beside it is not the one meant), else the first file, whose message then says what it is.
    const chosen = list.find(looksLikeMidi) ?? list[0];
    if (list.length > 1) {
      const others = list.length - 1;
      app.messages.show('info', `${list.length} files were dropped; one piece plays at a time, so “${chosen.name}” is opened and the other${others === 1 ? '' : ` ${others}`} ${others === 1 ? 'is' : 'are'} not.`);
    }
    open(chosen);
  });
}
