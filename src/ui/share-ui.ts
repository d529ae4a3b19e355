/**
 * Share links in the page (issue 5, items 1–2; docs/share.md has the format, docs/lesson-ui.md
 * the wiring). The Share button puts the app's state — settings, camera, piece, start, lesson
 * view — into a link, copies it where the browser allows and always shows it in a field to
 * copy from. On load a link in the hash is applied before the demo would start; whatever
 * the link holds, the app opens: every part that cannot be used is a plain-text message
 * (textContent only) and its default, and a piece that does not load leaves the demo dancing.
 */
import { fromHere, startingPoint } from '../player/piece.ts';
import type { Loop } from '../player/transport.ts';
import { cleanName, decodeShareHash, encodeShareHash, fetchPiece, shareUrl, type LessonLayout, type LessonMode, type SharedPiece, type ShareState } from '../share/index.ts';
import type { DanceSettings } from '../sim/settings.ts';
import type { App } from './app.ts';
import { closeOnEscape } from './focus.ts';
import type { LoadedPiece, Playback } from './playback.ts';

/** What the share UI needs of the lesson view (kept an interface so either can be built first). */
export interface LessonLink {
  readonly isOpen: boolean;
  readonly mode: LessonMode;
  /** Where the teacher puppet stands. */
  readonly layout: LessonLayout;
  setLayout(layout: LessonLayout): void;
  /** The piece the lesson is a try at (a take played back is not it). */
  reference(): LoadedPiece | null;
  /** Piece seconds the lesson starts from. */
  readonly startPosition: number;
  open(mode?: LessonMode, start?: number): boolean;
  close(): void;
}

export interface ShareContext {
  readonly app: App;
  readonly playback: Playback;
  readonly lesson: LessonLink;
}

function el<K extends keyof HTMLElementTagNameMap>(tag: K, attrs: Record<string, string> = {}, text?: string): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

/** The piece of a loaded file for a link: its bytes embedded, or (too large) the address it came from. */
function sharedPieceOf(p: LoadedPiece): { piece: SharedPiece; fallbackUrl: string | undefined } {
  return { piece: { kind: 'embedded', bytes: p.bytes, name: p.name }, fallbackUrl: p.url };
}

export class ShareUI {
  readonly button: HTMLButtonElement;
  readonly panel: HTMLElement;
  readonly field: HTMLInputElement;
  /** "Loading piece from host… 42 %" while a linked piece downloads. */
  readonly progress: HTMLElement;
  private readonly copyBtn: HTMLButtonElement;
  private linkText = '';
  private busy = false;
  /** Counts apply() calls: a link opened while an earlier one still loads wins over it. */
  private applying = 0;
  /**
   * What the page shows came from a link (set as soon as one is read, before its piece comes):
   * the plain address again then reopens the page plain (main.ts).
   */
  linked = false;

  constructor(private readonly ctx: ShareContext, barSlot: HTMLElement, panelHost: HTMLElement) {
    this.button = el('button', { type: 'button', class: 'share-button', title: 'Make a link to this piece, these settings and this view' }, 'Share');
    this.button.addEventListener('click', () => void this.shareCurrent());
    barSlot.append(this.button);

    this.panel = el('div', { class: 'panel share-panel', role: 'group', 'aria-label': 'Share link' });
    this.panel.hidden = true;
    const label = el('label', { for: 'share-link' }, 'Link');
    this.field = el('input', { id: 'share-link', class: 'share-link', type: 'text', readonly: '', spellcheck: 'false', autocomplete: 'off' });
    this.field.addEventListener('focus', () => this.field.select());
    this.copyBtn = el('button', { type: 'button', class: 'share-copy' }, 'Copy');
    this.copyBtn.addEventListener('click', () => void this.copy(true));
    const close = el('button', { type: 'button', class: 'panel-close', 'aria-label': 'Close' }, '×');
    close.addEventListener('click', () => {
      this.panel.hidden = true;
    });
    const row = el('div', { class: 'share-row' });
    row.append(label, this.field, this.copyBtn, close);
    this.panel.append(row);
    panelHost.append(this.panel);
    closeOnEscape(this.panel, () => (this.panel.hidden = true), this.button);

    this.progress = el('div', { class: 'share-progress', role: 'status' });
    this.progress.hidden = true;
    panelHost.append(this.progress);
  }

  /** The last link shown (for tests and the console). */
  get link(): string {
    return this.linkText;
  }

  /** The state now: the lesson's piece and start while a lesson is open, else what the player holds. */
  async shareCurrent(): Promise<string | null> {
    const { playback, lesson } = this.ctx;
    const loaded = lesson.isOpen ? lesson.reference() : playback.current();
    // The built-in demo comes with the app: a link without a piece opens with it anyway.
    const shared = loaded === null || loaded.kind === 'demo' ? undefined : sharedPieceOf(loaded);
    // From the player's position; from the top for a piece played to its end, or just begun (fromHere).
    const piece = playback.player.piece;
    const start = lesson.isOpen ? lesson.startPosition : piece !== null ? fromHere(piece.notes, playback.player.position(), playback.player.playing) : 0;
    return this.share(shared?.piece, shared?.fallbackUrl, start, lesson.isOpen, { rate: playback.player.rate, loop: playback.player.loop });
  }

  /** A link to a take (or any MIDI bytes) as the piece, from its start. */
  async shareBytes(bytes: Uint8Array, name: string): Promise<string | null> {
    // A take is shared as it was played: at ×1, whatever tempo the transport is set to, unlooped.
    return this.share({ kind: 'embedded', bytes, name }, undefined, 0, false, { rate: 1, loop: null });
  }

  /** `transport`: the tempo and the A–B loop the link carries. */
  private async share(
    piece: SharedPiece | undefined,
    fallbackUrl: string | undefined,
    start: number,
    lessonOpen: boolean,
    transport: { readonly rate: number; readonly loop: Loop | null },
  ): Promise<string | null> {
    if (this.busy) return null;
    this.busy = true;
    try {
      const { app, lesson } = this.ctx;
      // Only a view someone chose: the app's own framing is remade for the receiving screen.
      const camera = app.chosenCamera();
      const zoom = camera !== null ? app.cameraZoom() : null;
      const { rate, loop } = transport;
      const state: ShareState = {
        settings: app.currentSettings,
        ...(camera !== null ? { camera } : {}),
        ...(zoom !== null ? { zoom } : {}),
        ...(piece !== undefined ? { piece } : {}),
        start: Number.isFinite(start) ? start : 0,
        lesson: lessonOpen,
        ...(lessonOpen ? { mode: lesson.mode, layout: lesson.layout } : {}),
        ...(rate !== 1 ? { tempo: rate } : {}),
        // The bars the teacher loops are what the student practises.
        ...(loop !== null ? { loop } : {}),
      };
      const r = await encodeShareHash(state, fallbackUrl !== undefined ? { fallbackUrl } : {});
      if (!r.ok) {
        app.messages.show('error', r.message);
        return null;
      }
      for (const n of r.notes) app.messages.show('info', n);
      this.linkText = shareUrl(window.location, r.hash);
      this.field.value = this.linkText;
      this.panel.hidden = false;
      await this.copy(false);
      return this.linkText;
    } finally {
      this.busy = false;
    }
  }

  /** Copies the link where the browser lets us; it is always in the field to copy by hand. */
  private async copy(selectOnFailure: boolean): Promise<void> {
    const text = this.linkText;
    if (text === '') return;
    const clip = typeof navigator !== 'undefined' ? navigator.clipboard : undefined;
    let copied = false;
    if (clip !== undefined && typeof clip.writeText === 'function') {
      try {
        await clip.writeText(text);
        copied = true;
      } catch {
        copied = false; // refused (no focus, no permission): the field is the way
      }
    }
    this.copyBtn.textContent = copied ? 'Copied' : 'Copy';
    this.panel.dataset.copied = copied ? '1' : '0';
    if (copied) this.ctx.app.messages.show('info', 'Link copied.');
    else if (selectOnFailure) {
      this.field.focus();
      this.field.select();
      this.ctx.app.messages.show('info', 'The browser did not allow copying: the link is selected in the field, copy it from there.');
    }
  }

  /**
   * Applies a share link (the page's hash). Returns whether the hash was a share link at
   * all; when it was not, the caller plays the demo as on any first open. Never throws.
   */
  async apply(hash: string): Promise<boolean> {
    const { app, playback } = this.ctx;
    const call = ++this.applying;
    const r = await decodeShareHash(hash);
    if (!r.found) return false;
    if (call !== this.applying) return true; // a newer link came while this one was read
    this.linked = true;
    // A link opened in the same tab over the user's own piece keeps that piece when its own fails.
    const before = playback.current();
    // (A paused piece is kept, not "plays on": the words playback uses for a failed file.)
    const demoSays = before !== null && before.kind !== 'demo' ? playback.keptNote() : ' The built-in demo plays instead.';
    try {
      app.messages.showList('warn', 'Parts of this link could not be used:', r.messages);
      const s = r.state;
      app.changeSettings(s.settings);
      if (s.camera !== undefined) app.setCamera(s.camera, s.zoom);
      else app.resetCamera();

      let loaded = false;
      const piece = s.piece;
      if (piece === undefined) {
        if (r.pieceLost) {
          // The link's piece could not be used (its message is shown): its start and lesson
          // were meant for that piece, so the demo just dances (or the user's piece plays on),
          // as when a download fails.
          void playback.playDemo();
          if (s.lesson) app.messages.show('warn', 'The lesson view was not opened, because the link’s piece did not load.');
          return true;
        }
        // A link that names no piece is a link to the demo: the demo, in place of whatever is
        // loaded (a link opened in the same tab), and a lesson on it once it is there.
        void playback.playDemo(true).then((isDemo) => {
          if (call !== this.applying) return;
          // Not the demo: it failed to load (said so), or the user opened a piece meanwhile.
          if (isDemo) this.finish(s, s.lesson);
        });
        return true;
      }
      if (piece.kind === 'embedded') {
        loaded = playback.openBytes(piece.bytes, piece.name !== '' ? piece.name : 'Shared piece', false);
        if (!loaded) app.messages.show('warn', `The piece in the link could not be played.${demoSays}`);
      } else {
        // The demo dances while the piece downloads (on a first open); the piece replaces it when it comes.
        void playback.playDemo();
        const host = new URL(piece.url).host;
        const name = piece.name ?? nameFromUrl(piece.url);
        this.showProgress(`Loading piece from ${host}…`);
        const got = await fetchPiece(piece.url, {
          onProgress: (loadedBytes, total) =>
            this.showProgress(
              total !== undefined && total > 0
                ? `Loading piece from ${host}… ${Math.min(100, Math.round((100 * loadedBytes) / total))} %`
                : `Loading piece from ${host}… ${Math.round(loadedBytes / 1024)} kB`,
            ),
        });
        if (call !== this.applying) return true; // a newer link was opened meanwhile: it wins
        this.showProgress(null);
        const changed = playback.current() !== before && playback.current()?.kind !== 'demo';
        if (changed) return true; // the user opened something else meanwhile: theirs wins
        if (!got.ok) app.messages.show('error', `${got.message}${demoSays}`);
        else {
          loaded = playback.openBytes(got.bytes, name, false, { kind: 'piece', url: piece.url });
          if (!loaded) app.messages.show('warn', `The piece the link names could not be played.${demoSays}`);
        }
      }
      if (!loaded) {
        void playback.playDemo();
        if (s.lesson) app.messages.show('warn', 'The lesson view was not opened, because the link’s piece did not load.');
        return true;
      }
      this.finish(s, s.lesson);
    } catch (err) {
      // Defence in depth: decodeShareHash never throws, but the page must open whatever happens.
      this.showProgress(null);
      app.messages.show('warn', `The link could not be applied (${String(err)}).${demoSays}`);
      void playback.playDemo();
    }
    return true;
  }

  /**
   * The page's own address again after a link (Back past it, or the hash cleared): the page
   * as it opens without a link, with the user's `settings`, the usual view, ×1, no loop, no
   * lesson, the demo. Keeping the link's piece and settings left the page unlike its address
   * (a reload of it gave the demo).
   */
  async plain(settings: DanceSettings): Promise<void> {
    const { app, playback, lesson } = this.ctx;
    ++this.applying; // an older link still downloading gives way
    this.linked = false;
    this.showProgress(null);
    app.changeSettings(settings);
    app.resetCamera();
    lesson.close();
    // ×1 before the demo is loaded, which keeps the rate: set after, its first notes were
    // already scheduled at the old one. (A new piece has no loop.)
    playback.player.setRate(1);
    playback.player.setLoop(null); // the demo already loaded keeps its transport
    await playback.playDemo(true);
  }

  /** Start, tempo and view once the piece is in the player. */
  private finish(s: ShareState, openLesson: boolean): void {
    const { playback, lesson } = this.ctx;
    const player = playback.player;
    // A link without a tempo is at ×1 (the Share button leaves ×1 out), whatever this tab played at.
    player.setRate(s.tempo ?? 1);
    // The link's loop, or none (a loop this tab had was for another link or piece).
    if (s.loop !== undefined) {
      if (!player.setLoop(s.loop)) this.ctx.app.messages.show('warn', 'The A–B loop in the link does not fit this piece, so it plays without a loop.');
    } else player.setLoop(null);
    // A link made at a piece's end (before links were made from the top there) opens at the top.
    const start = player.piece !== null ? startingPoint(player.piece.notes, s.start) : 0;
    // Always: the piece may be one already playing here (the demo, when a demo link is opened in
    // the same tab), which must start where the link says, 0 included.
    player.seek(start);
    // The lesson gets the link's start itself: derived from a player that plays, it would be
    // taken for a piece just begun and moved to the top (fromHere).
    if (openLesson) {
      lesson.setLayout(s.layout ?? 'beside');
      lesson.open(s.mode, start);
    }
    else {
      // A link without a lesson, opened in the same tab during one: the link's view is no lesson.
      lesson.close();
      if (!player.playing) player.play();
    }
  }

  private showProgress(text: string | null): void {
    this.progress.hidden = text === null;
    this.progress.textContent = text ?? '';
  }
}

/** "waltz.mid" from https://host/pieces/waltz.mid (cleaned like any name; the host when there is no file name). */
export function nameFromUrl(url: string): string {
  try {
    const u = new URL(url);
    const last = u.pathname.split('/').filter((p) => p !== '').pop() ?? '';
    let name = last;
    try {
      name = decodeURIComponent(last);
    } catch {
      name = last;
    }
    const clean = cleanName(name);
    return clean !== '' ? clean : u.host;
  } catch {
    return 'Linked piece';
  }
}
