/**
 * The lesson view (issue 5, item 4; docs/lesson-ui.md): two puppets on one stage. The
 * teacher's (stage slot 1, its own simulation worker) dances the piece, paced by a
 * WaitFollower from what the student plays — in 'wait' mode it stops at each note until
 * the student plays it, in 'follow' mode it runs on at the transport's tempo. The
 * student's (the main puppet) dances the live input, and feels the playing (§1–2: "if the
 * accuracy of touch and tempo is reflected in the dance, a player can see the flaws of a
 * performance"): it lags while the student drags, and stumbles on a wrong or badly timed
 * note. After a take, the take is aligned to the piece and the report is shown.
 */
import { noteOff, noteOn, type PerformanceEvent } from '../midi/events.ts';
import { PH_FACING } from '../physics/layout.ts';
import { buildPuppet } from '../physics/puppet.ts';
import { align, NOTE_MATCHED, NOTE_WRONG, type Alignment } from '../lesson/align.ts';
import { feel, INITIAL_FEEL, lagAt, type FeelState } from '../lesson/feel.ts';
import { WaitFollower, type FollowMode } from '../lesson/follow.ts';
import { pieceBeatSeconds, pieceNotes, takeNotes } from '../lesson/notes.ts';
import { makeReport, noteName, reportText, type LessonReport } from '../lesson/report.ts';
import { renderReport } from '../lesson/report-view.ts';
import type { Take } from '../lesson/take.ts';
import type { Piece } from '../player/piece.ts';
import { fromHere, handOf, startingPoint } from '../player/piece.ts';
import type { GhostMode } from '../render/stage.ts';
import { DANCE_SEED } from '../sim/settings.ts';
import type { App } from './app.ts';
import { closeOnEscape } from './focus.ts';
import type { LoadedPiece, Playback } from './playback.ts';
import { SimClient } from './simclient.ts';

export type TeacherLayout = Exclude<GhostMode, 'off'>;

/** What the browser tests (and the console) read of the lesson. */
export interface LessonDiagnostics {
  readonly open: boolean;
  /** Puppets on the stage: 2 once the teacher's has been drawn. */
  readonly puppets: number;
  readonly mode: FollowMode;
  readonly layout: TeacherLayout;
  /** The teacher's position in the piece (s). */
  readonly position: number;
  /** Wait mode: the teacher stands at a note the student has not played. */
  readonly waiting: boolean;
  /** The student's puppet's delay now (s), and the most it was since the teacher last started. */
  readonly lag: number;
  readonly maxLag: number;
  readonly stumbles: number;
  readonly teacherFrames: number;
  readonly teacherEvents: number;
}

/** The last report's numbers, per note included (late positive, ms). */
export interface LessonReportNumbers {
  readonly notes: number;
  readonly matched: number;
  readonly missed: number;
  readonly wrong: number;
  readonly extra: number;
  readonly timingMeanMs: number;
  readonly timingMeanAbsMs: number;
  readonly timingMaxMs: number;
  readonly tempoScale: number;
  readonly grade: string;
  readonly phrases: number;
  readonly text: string;
  readonly perNote: readonly {
    readonly time: number;
    readonly pitch: number;
    readonly status: 'matched' | 'missed' | 'wrong';
    readonly timingMs: number | null;
    readonly played: number | null;
  }[];
}

/** A stumble pushes the waist: late backwards, early forwards, a wrong note sideways. */
const STUMBLE_BODY = 'waist';
/** Student notes this long before the teacher's start (s) are noodling during the count-in, not the piece. */
const BEFORE_START_S = 0.3;

const NO_KEYS: readonly number[] = [];

/** Status line states (LessonView.showStatus); waiting ones are STATUS_WAITING + group · 256 + keys awaited. */
const STATUS_NONE = -1;
const STATUS_READY = 0;
const STATUS_OVER = 1;
const STATUS_RUN_WAIT = 2;
const STATUS_RUN_FOLLOW = 3;
const STATUS_WAITING = 16;
/** Ready before the first note, its group known: STATUS_READY_AT − group · 256 − keys (≤ −16). */
const STATUS_READY_AT = -16;

const EV_OFF = 0;
const EV_ON = 1;
const EV_PEDAL = 2;

function el<K extends keyof HTMLElementTagNameMap>(tag: K, attrs: Record<string, string> = {}, text?: string): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

/** The piece's note-ons, note-offs and pedal changes in time order, as parallel arrays (read each frame). */
interface RefEvents {
  readonly count: number;
  readonly time: Float64Array;
  readonly kind: Uint8Array;
  readonly index: Int32Array;
}

function refEvents(piece: Piece): RefEvents {
  const n = piece.notes.count;
  const m = 2 * n + piece.pedals.length;
  const order: { t: number; k: number; i: number }[] = [];
  for (let i = 0; i < n; i++) {
    order.push({ t: piece.notes.start[i], k: EV_ON, i });
    order.push({ t: piece.notes.end[i], k: EV_OFF, i });
  }
  for (let i = 0; i < piece.pedals.length; i++) order.push({ t: piece.pedals[i].time, k: EV_PEDAL, i });
  // Releases before strikes at one instant: a repeated key is let go, then struck again.
  order.sort((a, b) => a.t - b.t || a.k - b.k);
  const out: RefEvents = { count: m, time: new Float64Array(m), kind: new Uint8Array(m), index: new Int32Array(m) };
  for (let j = 0; j < m; j++) {
    out.time[j] = order[j].t;
    out.kind[j] = order[j].k;
    out.index[j] = order[j].i;
  }
  return out;
}

export class LessonView {
  readonly button: HTMLButtonElement;
  readonly panel: HTMLElement;
  private readonly title: HTMLElement;
  private readonly modeSelect: HTMLSelectElement;
  private readonly layoutSelect: HTMLSelectElement;
  private readonly statusLine: HTMLElement;
  private readonly reportBox: HTMLElement;

  private opened = false;
  private modeValue: FollowMode = 'wait';
  private layoutValue: TeacherLayout = 'beside';
  private refLoaded: LoadedPiece | null = null;
  private refPiece: Piece | null = null;
  private events: RefEvents | null = null;
  private follower: WaitFollower | null = null;
  /** False until the student's first note (or a take's downbeat) starts the teacher. */
  private running = false;
  private startWall = 0;
  private refStart = 0;
  private cursor = 0;
  /**
   * The teacher strikes no note before this (reference s): the groups it passed when the
   * student moved on (follow.ts "moving on") are not replayed in one burst; their releases
   * and pedal changes still go out.
   */
  private passUntil = Number.NEGATIVE_INFINITY;
  private teacher: SimClient | null = null;
  private teacherBuild: string | null = null;
  private teacherEvents = 0;
  private feelState: FeelState = INITIAL_FEEL;
  private stumbles = 0;
  private maxLag = 0;
  private statusKey = STATUS_NONE;
  private readonly awaitedScratch: number[] = [];
  private lastReport: LessonReportNumbers | null = null;
  /**
   * The transport's tempo when the take was armed: its count-in was at that tempo, so the
   * take is judged against it even if the tempo is changed before Stop.
   */
  private takeRate = 1;

  constructor(
    private readonly app: App,
    private readonly playback: Playback,
    barSlot: HTMLElement,
    panelHost: HTMLElement,
    /** Shows the keys the teacher waits for (the on-screen piano's setAwaited); [] clears them. */
    private readonly showAwaited: (notes: readonly number[]) => void = () => {},
  ) {
    this.button = el('button', { type: 'button', class: 'lesson-button', 'aria-pressed': 'false', title: 'Practise the piece with a teacher puppet' }, 'Lesson');
    this.button.addEventListener('click', () => {
      if (this.opened) this.close();
      else this.open();
    });
    barSlot.append(this.button);

    this.panel = el('section', { class: 'panel lesson-panel', 'aria-label': 'Lesson' });
    this.panel.hidden = true;
    this.title = el('h2', { class: 'lesson-title' });
    this.modeSelect = el('select', { class: 'lesson-mode', 'aria-label': 'How the teacher plays' });
    for (const [v, label] of [['wait', 'Wait for me'], ['follow', 'Play on (follow)']] as const) {
      this.modeSelect.append(el('option', { value: v }, label));
    }
    this.modeSelect.addEventListener('change', () => this.setMode(this.modeSelect.value === 'follow' ? 'follow' : 'wait'));
    this.layoutSelect = el('select', { class: 'lesson-layout', 'aria-label': 'Where the teacher stands' });
    for (const [v, label] of [['beside', 'Teacher beside'], ['ghost', 'Teacher as ghost']] as const) {
      this.layoutSelect.append(el('option', { value: v }, label));
    }
    this.layoutSelect.addEventListener('change', () => this.setLayout(this.layoutSelect.value === 'ghost' ? 'ghost' : 'beside'));
    const restart = el('button', { type: 'button', class: 'lesson-restart' }, 'Start again');
    restart.addEventListener('click', () => this.restart());
    const close = el('button', { type: 'button', class: 'panel-close', 'aria-label': 'Close the lesson' }, '×');
    close.addEventListener('click', () => this.close());
    closeOnEscape(this.panel, () => this.close(), this.button);
    const controls = el('div', { class: 'lesson-controls' });
    controls.append(this.modeSelect, this.layoutSelect, restart);
    const head = el('div', { class: 'lesson-head' });
    head.append(this.title, close);
    this.statusLine = el('div', { class: 'lesson-status', role: 'status' });
    this.reportBox = el('div', { class: 'lesson-report-box' });
    this.panel.append(head, controls, this.statusLine, this.reportBox);
    panelHost.append(this.panel);

    playback.onLoad((p) => {
      if (p.kind === 'take') return; // the student's own take played back is not the lesson's piece
      this.refLoaded = p;
      this.refPiece = playback.player.piece;
      if (!this.opened) return;
      // A new piece in an open lesson (a file dropped, a link opened): the lesson starts on it
      // afresh, the teacher waiting for the first note, as open() does; the last take's report
      // was about the other piece.
      playback.player.pause();
      this.reportBox.replaceChildren();
      this.lastReport = null;
      this.begin(0);
    });
    app.onInput((e) => this.studentEvent(e));
    app.onSettings((s) => this.teacher?.setSettings(s));
    app.onFrame(() => this.frame());
  }

  get isOpen(): boolean {
    return this.opened;
  }

  /** Where the teacher stands (a share link carries it). */
  get layout(): TeacherLayout {
    return this.layoutValue;
  }

  get mode(): FollowMode {
    return this.modeValue;
  }

  get startPosition(): number {
    return this.refStart;
  }

  reference(): LoadedPiece | null {
    return this.refLoaded;
  }

  /** The count-in tempo for a take in the lesson: the piece's opening tempo at the transport's rate; null when closed. */
  countInBpm(): number | null {
    if (!this.opened || this.refPiece === null) return null;
    return (60 / pieceBeatSeconds(this.refPiece)) * this.playback.player.rate;
  }

  /**
   * Opens the lesson on the piece loaded, from the player's position (fromHere), or from
   * `start` when given (a link's start: taken at its word, but for startingPoint's rule). False,
   * with a message, when there is no piece.
   */
  open(mode?: FollowMode, start?: number): boolean {
    if (mode !== undefined) this.setMode(mode);
    if (this.refLoaded === null || this.refPiece === null) {
      this.app.messages.show('warn', 'Open a piece first (drop a .mid file), then start the lesson.');
      return false;
    }
    const player = this.playback.player;
    const onRef = this.playback.current() === this.refLoaded;
    // A link's start, or where the player stands (fromHere: the top for a piece just begun);
    // the top too for a piece played to its end (startingPoint).
    const from = !onRef ? 0 : start !== undefined ? startingPoint(this.refPiece.notes, start) : fromHere(this.refPiece.notes, player.position(), player.playing);
    player.pause();
    if (!this.opened) {
      this.opened = true;
      this.startTeacher();
    }
    this.panel.hidden = false;
    this.button.setAttribute('aria-pressed', 'true');
    this.button.classList.add('active');
    this.begin(from);
    return true;
  }

  close(): void {
    if (!this.opened) return;
    this.opened = false;
    this.running = false;
    this.follower = null;
    this.panel.hidden = true;
    this.button.setAttribute('aria-pressed', 'false');
    this.button.classList.remove('active');
    this.app.setSecondPuppet(null);
    this.app.stageView?.setGhost(1, 'off');
    this.teacher?.dispose();
    this.teacher = null;
    this.teacherBuild = null;
    this.app.setStudentLag(0);
    this.feelState = INITIAL_FEEL;
    this.statusKey = STATUS_NONE;
    this.showAwaited(NO_KEYS);
  }

  setMode(mode: FollowMode): void {
    this.modeValue = mode;
    this.modeSelect.value = mode;
    this.follower?.setMode(performance.now() / 1000, mode);
  }

  setLayout(layout: TeacherLayout): void {
    this.layoutValue = layout;
    this.layoutSelect.value = layout;
    if (this.opened) this.app.stageView?.setGhost(1, layout);
  }

  /**
   * A take is being armed: the teacher starts again from the lesson's start at the take's
   * downbeat (page time, s), so take and piece begin together.
   */
  startAtDownbeat(pageTime: number): void {
    // Kept whether or not the lesson is open: it may be opened before the take ends.
    this.takeRate = this.playback.player.rate;
    if (!this.opened || this.follower === null) return;
    this.rewind();
    this.startFollower(pageTime, this.refStart);
    this.reportBox.replaceChildren();
  }

  /** After a take in the lesson: align it to the piece from the lesson's start and show the report. */
  takeFinished(take: Take): void {
    if (!this.opened || this.refPiece === null) return;
    if (take.notes.length === 0) {
      this.reportBox.replaceChildren(el('p', { class: 'lesson-report-empty' }, 'Nothing was played, so there is no report.'));
      return;
    }
    const from = this.refStart - 0.05;
    const ref = pieceNotes(this.refPiece).filter((n) => n.time >= from);
    if (ref.length === 0) {
      this.reportBox.replaceChildren(el('p', { class: 'lesson-report-empty' }, 'The piece has no notes after the lesson’s start.'));
      return;
    }
    try {
      const a = align(ref, takeNotes(take), { beatSeconds: pieceBeatSeconds(this.refPiece) });
      const report = makeReport(a, { practiceRate: this.takeRate });
      const heading = el('h3', { class: 'lesson-report-heading' }, 'Your take');
      const box = el('div');
      renderReport(box, report);
      this.reportBox.replaceChildren(heading, box);
      this.lastReport = numbersOf(report, a);
    } catch (err) {
      this.reportBox.replaceChildren(el('p', { class: 'lesson-report-empty' }, `The take could not be compared with the piece (${String(err)}).`));
    }
  }

  report(): LessonReportNumbers | null {
    return this.lastReport;
  }

  diagnostics(): LessonDiagnostics {
    const now = performance.now() / 1000;
    const drawn = this.opened && this.app.stageView !== null && this.app.secondPuppetFrames > 0;
    return {
      open: this.opened,
      puppets: drawn ? 2 : 1,
      mode: this.modeValue,
      layout: this.layoutValue,
      position: this.position(now),
      waiting: this.running && this.follower !== null && this.follower.waiting(now),
      lag: this.app.lag,
      maxLag: this.maxLag,
      stumbles: this.stumbles,
      teacherFrames: this.app.secondPuppetFrames,
      teacherEvents: this.teacherEvents,
    };
  }

  // ——— inside ———

  private startTeacher(): void {
    const s = this.app.currentSettings;
    const sim = new SimClient(s, DANCE_SEED, {
      onReady: (build) => {
        const stage = this.app.stageView;
        if (stage !== null && this.teacherBuild !== build) {
          this.teacherBuild = build;
          stage.setPuppet(buildPuppet(build), 1);
          stage.setGhost(1, this.layoutValue);
        }
      },
      onFault: (kind) => {
        this.app.messages.show('warn', kind === 'nonFinite' ? 'The teacher’s puppet tangled itself and was restarted.' : 'The teacher’s puppet hit an error and was restarted.');
      },
    });
    this.teacher = sim;
    const stage = this.app.stageView;
    if (stage !== null) {
      this.teacherBuild = s.build;
      stage.setPuppet(buildPuppet(s.build), 1);
      stage.setGhost(1, this.layoutValue);
    }
    this.app.setSecondPuppet(sim);
  }

  /** (Re)starts on the reference from `start` (piece s): the teacher waits for the student's first note. */
  private begin(start: number): void {
    const piece = this.refPiece;
    if (piece === null) return;
    this.refStart = Math.max(0, Math.min(start, piece.duration));
    this.events = refEvents(piece);
    this.follower = new WaitFollower(pieceNotes(piece));
    this.title.textContent = `Lesson: ${this.refLoaded?.name ?? piece.name}`;
    this.rewind();
    this.statusKey = STATUS_NONE;
  }

  private restart(): void {
    this.begin(this.refStart);
  }

  /** The teacher back at the start, not running, every key it held let go. */
  private rewind(): void {
    this.running = false;
    this.feelState = INITIAL_FEEL;
    this.maxLag = 0;
    this.app.setStudentLag(0);
    const ev = this.events;
    let c = 0;
    if (ev !== null) while (c < ev.count && ev.time[c] < this.refStart - 1e-9) c++;
    this.cursor = c;
    this.passUntil = Number.NEGATIVE_INFINITY;
    this.teacher?.sendEvent({ kind: 'allNotesOff', time: performance.now() / 1000, source: 'file' });
  }

  private startFollower(now: number, position: number): void {
    const f = this.follower;
    if (f === null) return;
    f.start(now, { position, rate: this.playback.player.rate, mode: this.modeValue });
    this.running = true;
    this.startWall = now;
  }

  private position(now: number): number {
    if (!this.running || this.follower === null) return this.refStart;
    return this.follower.position(now);
  }

  private studentEvent(e: PerformanceEvent): void {
    if (!this.opened || e.source === 'file' || this.follower === null) return;
    if (e.kind !== 'noteOn') return;
    if (!this.running) {
      // The first note starts the teacher, at the first note of the piece from the start on.
      const g = this.firstOnsetFrom(this.refStart);
      this.startFollower(e.time, g);
    } else if (e.time < this.startWall - BEFORE_START_S) return;
    const m = this.follower.add(e);
    if (m === null) return;
    if (m.skipped > 0) this.passUntil = this.follower.groupOnset[m.group];
    const f = feel(this.feelState, m, e.time);
    this.feelState = f.state;
    this.app.setStudentLag(f.lag);
    if (f.lag > this.maxLag) this.maxLag = f.lag;
    if (f.impulse > 0) this.stumble(f.impulse, f.reason);
  }

  private firstOnsetFrom(pos: number): number {
    const f = this.follower;
    if (f === null) return pos;
    for (let g = 0; g < f.groupCount; g++) if (f.groupOnset[g] >= pos - 1e-9) return f.groupOnset[g];
    return pos;
  }

  private stumble(impulse: number, reason: 'wrong' | 'late' | 'early' | null): void {
    const pose = this.app.simClient?.pose ?? null;
    const facing = pose !== null ? pose[PH_FACING] : 0;
    const fx = Math.sin(facing);
    const fz = Math.cos(facing);
    let dx = 0;
    let dz = 0;
    if (reason === 'late') {
      dx = -fx;
      dz = -fz;
    } else if (reason === 'early') {
      dx = fx;
      dz = fz;
    } else {
      // Sideways, alternating, so wrong notes do not walk the puppet off in one direction.
      const side = this.stumbles % 2 === 0 ? 1 : -1;
      dx = fz * side;
      dz = -fx * side;
    }
    if (this.app.nudgeBody(STUMBLE_BODY, [dx * impulse, 0.02, dz * impulse])) this.stumbles++;
  }

  /** Once a frame: the teacher's events up to its position, the lag relaxing, the status line. */
  private frame(): void {
    if (!this.opened) return;
    const now = performance.now() / 1000;
    const f = this.follower;
    const piece = this.refPiece;
    if (f === null || piece === null) return;
    const rate = this.playback.player.rate;
    if (this.running && f.rate !== rate) f.setRate(now, rate);

    const pos = this.position(now);
    const ev = this.events;
    const sim = this.teacher;
    if (ev !== null && sim !== null && this.running) {
      while (this.cursor < ev.count && ev.time[this.cursor] <= pos) {
        const kind = ev.kind[this.cursor];
        if (kind !== EV_ON || ev.time[this.cursor] >= this.passUntil) this.emit(sim, piece, kind, ev.index[this.cursor], now);
        this.cursor++;
      }
    }
    // The lag relaxes with time since the last note: the lag of the state the last note left (not re-stored, so the hold is measured from that note).
    if (this.running && this.app.lag > 0) this.app.setStudentLag(lagAt(this.feelState, now));
    this.showStatus(now, pos, piece);
  }

  private emit(sim: SimClient, piece: Piece, kind: number, i: number, now: number): void {
    const t = piece.notes;
    if (kind === EV_ON) sim.sendEvent(noteOn(now, t.pitch[i], t.velocity[i], 'file', t.channel[i], handOf(t.hand[i])));
    else if (kind === EV_OFF) sim.sendEvent(noteOff(now, t.pitch[i], 'file', t.channel[i]));
    else {
      const p = piece.pedals[i];
      sim.sendEvent({ kind: 'pedal', time: now, down: p.down, channel: p.channel, source: 'file' });
    }
    this.teacherEvents++;
  }

  private showStatus(now: number, pos: number, piece: Piece): void {
    const f = this.follower;
    if (f === null) return;
    // A number first, the text only when it changes: nothing is built per frame.
    let key: number;
    let keys: number[] = this.awaitedScratch;
    if (!this.running) {
      // The keys of the first note or chord are marked before the lesson begins, so the
      // student knows where to start.
      const g = f.nextGroup(now);
      keys = f.awaited(g, now, this.awaitedScratch);
      key = g < 0 ? STATUS_READY : STATUS_READY_AT - g * 256 - keys.length;
    } else if (pos >= piece.duration) key = STATUS_OVER;
    else if (f.waiting(now)) {
      const g = f.nextGroup(now);
      keys = f.awaited(g, now, this.awaitedScratch);
      key = STATUS_WAITING + g * 256 + keys.length;
    } else key = this.modeValue === 'wait' ? STATUS_RUN_WAIT : STATUS_RUN_FOLLOW;
    if (key === this.statusKey) return;
    this.statusKey = key;
    const waiting = key >= STATUS_WAITING;
    const ready = key === STATUS_READY || key <= STATUS_READY_AT;
    this.showAwaited(waiting || ready ? keys : NO_KEYS);
    let text: string;
    if (ready) text = keys.length > 0 ? `Play the first note (${keys.map(noteName).join(' ')}), or press Record, and the teacher begins.` : 'Play the first note, or press Record, and the teacher begins.';
    else if (key === STATUS_OVER) text = 'The piece is over. Press Start again, or Record a take.';
    else if (waiting) text = keys.length > 0 ? `The teacher waits for you: ${keys.map(noteName).join(' ')}` : 'The teacher waits for you.';
    else if (key === STATUS_RUN_WAIT) text = 'The teacher plays, and waits at each note you have not played.';
    else text = 'The teacher plays on: play along.';
    this.statusLine.textContent = text;
    this.statusLine.dataset.state = waiting ? 'waiting' : ready ? 'ready' : key === STATUS_OVER ? 'over' : 'playing';
  }
}

function numbersOf(r: LessonReport, a: Alignment): LessonReportNumbers {
  const t = r.totals;
  const perNote: LessonReportNumbers['perNote'][number][] = [];
  for (let i = 0; i < a.ref.length; i++) {
    const s = a.refStatus[i];
    const partner = a.refPartner[i];
    perNote.push({
      time: a.ref[i].time,
      pitch: a.ref[i].pitch,
      status: s === NOTE_MATCHED ? 'matched' : s === NOTE_WRONG ? 'wrong' : 'missed',
      timingMs: Number.isFinite(a.timingMs[i]) ? a.timingMs[i] : null,
      played: partner >= 0 ? a.perf[partner].pitch : null,
    });
  }
  return {
    notes: t.notes,
    matched: t.matched,
    missed: t.missed,
    wrong: t.wrong,
    extra: t.extra,
    timingMeanMs: t.timingMeanMs,
    timingMeanAbsMs: t.timingMeanAbsMs,
    timingMaxMs: t.timingMaxMs,
    tempoScale: r.tempoScale,
    grade: t.grade,
    phrases: r.phrases.length,
    text: reportText(r),
    perNote,
  };
}
