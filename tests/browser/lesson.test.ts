/**
 * Issue 5, the lesson view, in real headless Chromium: a lesson link opens with two
 * puppets, the teacher's waits for the student's next note in wait mode, and a take played
 * through the fake Web MIDI keyboard with known errors (three notes 150 ms late, one wrong
 * note) is recorded after a count-in and reported with exactly those errors. The take
 * survives a reload.
 */
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Page } from 'playwright-core';
import { writeMidi } from '../../src/midi/smf/index.ts';
import { BESIDE_SPACING } from '../../src/render/framing.ts';
import { DEFAULT_SETTINGS } from '../../src/sim/settings.ts';
import { encodeShareHash } from '../../src/share/index.ts';
import { openApp, startHarness, waitFor, type Harness } from './harness.ts';

interface Lesson {
  open: boolean;
  puppets: number;
  mode: string;
  layout: string;
  position: number;
  waiting: boolean;
  lag: number;
  maxLag: number;
  stumbles: number;
  teacherFrames: number;
  teacherEvents: number;
}
interface ReportNumbers {
  notes: number;
  matched: number;
  missed: number;
  wrong: number;
  extra: number;
  timingMeanMs: number;
  text: string;
  perNote: { time: number; pitch: number; status: string; timingMs: number | null; played: number | null }[];
}
interface Diag {
  poses(): number;
  messages(): string[];
  piece(): { name: string; notes: number } | null;
  playing(): boolean;
  position(): number;
  shareLink(): string;
  lesson(): Lesson;
  lessonReport(): ReportNumbers | null;
  recorder(): { state: string; beatsLeft: number; startTime: number; take: { notes: number } | null; download: string | null };
  pose(): number[] | null;
  project(x: number, y: number, z: number): [number, number] | null;
}
interface FakeMidi {
  send(id: string, bytes: number[], timeStamp?: number): boolean;
}
declare const window: Window & { __ayatsuri: Diag; __fakeMidi: FakeMidi };

const KBD = { id: 'kbd-1', name: 'Lesson Keys' };
/** The piece: 16 quarter notes at 120 bpm (0.5 s apart), up and down a C major scale. */
const PITCHES = [60, 62, 64, 65, 67, 69, 71, 72, 71, 69, 67, 65, 64, 62, 60, 62];
const BEAT = 0.5;
const LATE = new Set([5, 9, 13]);
const LATE_S = 0.15;
const WRONG = 11;

function piece(): Uint8Array {
  const notes = PITCHES.map((pitch, i) => ({ track: 0, channel: 0, pitch, velocity: 90, start: i * BEAT, end: i * BEAT + 0.4 }));
  return writeMidi({ tracks: [{ name: 'Scale lesson' }], tempos: [{ time: 0, bpm: 60 / BEAT }], notes });
}

async function lessonHash(mode: 'wait' | 'follow'): Promise<string> {
  const r = await encodeShareHash({ settings: { ...DEFAULT_SETTINGS }, start: 0, lesson: true, mode, piece: { kind: 'embedded', bytes: piece(), name: 'Scale lesson' } });
  if (!r.ok) throw new Error(r.message);
  return r.hash;
}

let h: Harness;
beforeAll(async () => {
  h = await startHarness();
});
afterAll(async () => {
  await h?.close();
});

async function connect(page: Page): Promise<void> {
  await page.locator('.ay-midi-connect').click();
  await waitFor(page, () => document.querySelector('.ay-midi')?.getAttribute('data-state') === 'connected', 10_000, 'MIDI connected');
}

const lesson = (page: Page) => page.evaluate(() => window.__ayatsuri.lesson());
const key = (page: Page, pitch: number, on: boolean) => page.evaluate(([id, p, o]) => window.__fakeMidi.send(id as string, o ? [0x90, p as number, 90] : [0x80, p as number, 64]), [KBD.id, pitch, on] as const);

/** The notes the on-screen piano marks as awaited, ascending. */
const awaitedKeys = (page: Page) =>
  page.evaluate(() => [...document.querySelectorAll<HTMLElement>('.ay-key[data-awaited]')].map((k) => Number(k.dataset.note)).sort((a, b) => a - b));

type Pt = [number, number] | null;

/**
 * The corners of a puppet as it hangs at rest (12 cm either side of the head, from the floor to
 * above the head), on the canvas: the student's at the pose, `dx` m to its right for the
 * teacher's (project() takes the student's coordinates). The framing fits the rest extent.
 */
const restCorners = (page: Page, dx: number): Promise<Pt[]> =>
  page.evaluate((shift) => {
    const p = window.__ayatsuri.pose()!;
    const out: ([number, number] | null)[] = [];
    for (const x of [shift - 0.12, shift + 0.12]) for (const y of [0.05, p[9] + 0.1]) out.push(window.__ayatsuri.project(p[8] + x, y, p[10]));
    return out;
  }, dx);

async function inPicture(page: Page, pts: Pt[]): Promise<boolean> {
  const box = (await page.locator('#stage canvas').boundingBox())!;
  return pts.every((q) => q !== null && q[0] >= 0 && q[0] <= box.width && q[1] >= 0 && q[1] <= box.height);
}

/** Not behind the lesson panel, which floats over the stage's bottom left. */
async function clearOfPanel(page: Page, pts: Pt[]): Promise<boolean> {
  const canvas = (await page.locator('#stage canvas').boundingBox())!;
  const panel = (await page.locator('.lesson-panel').boundingBox())!;
  const xs = pts.map((q) => q![0] + canvas.x);
  const ys = pts.map((q) => q![1] + canvas.y);
  return Math.max(...xs) <= panel.x || Math.min(...xs) >= panel.x + panel.width || Math.max(...ys) <= panel.y || Math.min(...ys) >= panel.y + panel.height;
}

/** Both puppets (beside layout) in the picture and clear of the lesson panel. */
async function bothShown(page: Page): Promise<boolean> {
  const student = await restCorners(page, 0);
  const teacher = await restCorners(page, BESIDE_SPACING);
  return (await inPicture(page, student)) && (await inPicture(page, teacher)) && (await clearOfPanel(page, student)) && (await clearOfPanel(page, teacher));
}

/** Polls `check` for up to 10 s (the framing follows the page a frame or two later), then asserts it. */
async function eventually(page: Page, check: () => Promise<boolean>, label: string): Promise<void> {
  for (let k = 0; k < 40; k++) {
    if (await check()) return;
    await page.waitForTimeout(250);
  }
  expect(await check(), label).toBe(true);
}

describe('the lesson view (issue 5)', () => {
  it('a lesson link opens with two puppets, and in wait mode the teacher waits for the next note', async () => {
    const { page, context, errors } = await openApp(h, { hash: await lessonHash('wait'), midi: { mode: 'grant', devices: [KBD] } });
    await waitFor(page, () => window.__ayatsuri?.lesson().open === true && window.__ayatsuri.lesson().puppets === 2, 60_000, 'lesson view with two puppets');
    const l0 = await lesson(page);
    expect(l0).toMatchObject({ open: true, puppets: 2, mode: 'wait', layout: 'beside' });
    expect(await page.evaluate(() => window.__ayatsuri.piece()?.name)).toBe('Scale lesson');
    expect(await page.evaluate(() => window.__ayatsuri.playing()), 'the player is paused: the teacher plays').toBe(false);
    expect(await page.locator('.lesson-panel').isVisible()).toBe(true);
    await connect(page);
    await page.waitForTimeout(1000);
    expect((await lesson(page)).position, 'nothing played: the teacher has not begun').toBe(0);
    // Before the first note, its key is marked and named, so the student knows where to start.
    expect(await awaitedKeys(page)).toEqual([PITCHES[0]]);
    expect(await page.locator('.lesson-status').innerText()).toMatch(/^Play the first note \(C4\)/);

    await key(page, PITCHES[0], true);
    await page.waitForTimeout(200);
    await key(page, PITCHES[0], false);
    // The teacher plays on to the second note and stops there, waiting.
    await waitFor(page, () => window.__ayatsuri.lesson().waiting, 10_000, 'the teacher waits');
    await page.waitForTimeout(800);
    const w = await lesson(page);
    expect(w.waiting).toBe(true);
    expect(w.position).toBeCloseTo(BEAT, 6);
    expect(await page.locator('.lesson-status').innerText()).toMatch(/waits for you: D4/);
    expect(await awaitedKeys(page), 'the on-screen piano marks the key the teacher waits for').toEqual([PITCHES[1]]);
    expect(w.teacherEvents, 'the teacher danced the first note').toBeGreaterThanOrEqual(2);

    await key(page, PITCHES[1], true);
    await waitFor(page, () => window.__ayatsuri.lesson().position > 0.5 + 0.05, 5_000, 'the teacher goes on');
    await waitFor(page, () => window.__ayatsuri.lesson().waiting && window.__ayatsuri.lesson().position > 0.99, 10_000, 'and waits at the third note');
    expect((await lesson(page)).position).toBeCloseTo(2 * BEAT, 6);
    // The marks follow on the next animation frame.
    await page.waitForFunction((p) => document.querySelector<HTMLElement>('.ay-key[data-awaited]')?.dataset.note === String(p), PITCHES[2], { timeout: 5_000, polling: 50 });
    expect(await awaitedKeys(page), 'the mark moves on to the next note').toEqual([PITCHES[2]]);
    await key(page, PITCHES[1], false);

    // The ghost toggle puts the teacher over the student.
    await page.selectOption('.lesson-layout', 'ghost');
    expect((await lesson(page)).layout).toBe('ghost');
    await page.locator('.lesson-panel .panel-close').click();
    expect(await awaitedKeys(page), 'closing the lesson clears the mark').toEqual([]);
    expect(errors).toEqual([]);
    await context.close();
  });

  it('once the piece has been played to its end, a link made then and a lesson opened then start from the top', async () => {
    // A link made at the very end (7.7 s, after the last onset at 7.5 s), as earlier versions wrote it.
    const late = await encodeShareHash({ settings: { ...DEFAULT_SETTINGS }, start: 7.7, lesson: false, piece: { kind: 'embedded', bytes: piece(), name: 'Scale lesson' } });
    if (!late.ok) throw new Error(late.message);
    const { page, context, errors } = await openApp(h, { hash: late.hash, midi: { mode: 'grant', devices: [KBD] } });
    // From the top: earlier, it sat at its end, 7.7 s, and stopped at once.
    await waitFor(page, () => window.__ayatsuri?.piece()?.name === 'Scale lesson' && window.__ayatsuri.playing() && window.__ayatsuri.position() < 7.5, 60_000, 'the shared piece plays, before its end');
    // Play it to its end.
    await page.locator('.tp-timeline').fill('7.8');
    await waitFor(page, () => !window.__ayatsuri.playing(), 15_000, 'the piece ends');
    expect(await page.evaluate(() => window.__ayatsuri.position())).toBeGreaterThan(7.5);
    await page.locator('.share-button').click();
    await waitFor(page, () => window.__ayatsuri.shareLink().startsWith('http'), 20_000, 'the link');
    const sharedParams = new URLSearchParams((await page.evaluate(() => window.__ayatsuri.shareLink())).split('#')[1]);
    expect(sharedParams.get('t'), 'the link starts at the top').toBe('0');
    // Nobody chose a view here: the link leaves the camera out, so each screen frames the puppet.
    expect(sharedParams.get('cam'), 'no camera in the link').toBeNull();
    await page.locator('.share-panel .panel-close').click();
    // The lesson opened now starts at the top too: the first note sets the teacher going, and
    // it waits at the second, where before it reported the piece over.
    await page.locator('.lesson-button').click();
    await waitFor(page, () => window.__ayatsuri.lesson().open, 10_000, 'the lesson');
    await connect(page);
    await key(page, PITCHES[0], true);
    await waitFor(page, () => window.__ayatsuri.lesson().waiting, 10_000, 'the teacher waits at the next note');
    await key(page, PITCHES[0], false);
    expect((await lesson(page)).position).toBeCloseTo(BEAT, 6);
    expect(await page.locator('.lesson-status').getAttribute('data-state')).toBe('waiting');
    // The teacher as a ghost over the student's puppet travels in the lesson's link.
    await page.selectOption('.lesson-layout', 'ghost');
    await page.locator('.share-button').click();
    await page.waitForFunction(() => window.__ayatsuri.shareLink().includes('layout=ghost'), undefined, { timeout: 20_000 });
    const ghostLink = await page.evaluate(() => window.__ayatsuri.shareLink());
    const b = await openApp(h, { hash: ghostLink.slice(ghostLink.indexOf('#')) });
    await waitFor(b.page, () => window.__ayatsuri?.lesson().open === true, 60_000, 'the lesson from the link');
    expect((await lesson(b.page)).layout, 'the student sees the teacher as the teacher set it').toBe('ghost');
    expect(b.errors).toEqual([]);
    await b.context.close();
    expect(errors).toEqual([]);
    await context.close();
  });

  it('in a narrow, portrait window the beside layout frames both puppets, and the single puppet again when the lesson closes', async () => {
    const { page, context, errors } = await openApp(h, { hash: await lessonHash('wait'), viewport: { width: 390, height: 740 } });
    await waitFor(page, () => window.__ayatsuri?.lesson().open === true && window.__ayatsuri.lesson().puppets === 2, 60_000, 'lesson view with two puppets');
    await waitFor(page, () => window.__ayatsuri.pose() !== null, 30_000, 'a pose');
    const corners = (dx: number) => restCorners(page, dx);
    // Neither puppet is behind the lesson panel: they are framed above it (held upright) or
    // right of it (on its side).
    await eventually(page, () => bothShown(page), 'held upright, both puppets in the picture and clear of the lesson panel');
    // In the beside layout the student stands left of the picture's middle.
    const middle = async (): Promise<number> => {
      const c = await corners(0);
      const box = (await page.locator('#stage canvas').boundingBox())!;
      return (c[0]![0] + c[2]![0]) / 2 / box.width;
    };
    expect(await middle(), 'the student left of the middle, beside the teacher').toBeLessThan(0.4);
    // The lesson asks for Record, so a phone's folded bar keeps it while the lesson is open.
    expect(await page.locator('#bar .bar-more').getAttribute('aria-expanded'), 'the bar is folded').toBe('false');
    expect(await page.locator('#bar .rec-button').isVisible(), 'Record in the folded bar during a lesson').toBe(true);
    // A tap on the empty stage (a missed nudge), with the pixel or two a finger rolls, moves
    // the camera by next to nothing, so the framing stays the app's and follows the turn of
    // the phone.
    const canvasBox = (await page.locator('#stage canvas').boundingBox())!;
    await page.mouse.move(canvasBox.x + canvasBox.width * 0.92, canvasBox.y + canvasBox.height * 0.2);
    await page.mouse.down();
    await page.mouse.move(canvasBox.x + canvasBox.width * 0.92 + 2, canvasBox.y + canvasBox.height * 0.2 + 1, { steps: 2 });
    await page.mouse.up();
    // On its side, the panel takes the left of a short stage: the puppets move right of it.
    await page.setViewportSize({ width: 740, height: 390 });
    await eventually(page, () => bothShown(page), 'on its side, both puppets in the picture and clear of the lesson panel');
    await page.setViewportSize({ width: 390, height: 740 });
    await eventually(page, () => bothShown(page), 'upright again, both clear of the panel');
    await page.locator('.lesson-panel .panel-close').click();
    await page.waitForTimeout(500);
    expect(await page.locator('#bar .rec-button').isVisible(), 'folded away after it').toBe(false);
    // Alone, the puppet is framed on its own again: in the middle of the picture (without
    // reframing it would stay left, where it stood beside the teacher).
    await eventually(page, async () => Math.abs((await middle()) - 0.5) < 0.08, 'the single puppet in the middle once the lesson closes');
    expect(await inPicture(page, await corners(0))).toBe(true);
    expect(errors).toEqual([]);
    await context.close();
  });

  it('a view the teacher chose on a desktop opens on a phone at the same angle, both puppets in the picture and clear of the panel', async () => {
    const a = await openApp(h, { hash: await lessonHash('wait'), viewport: { width: 1280, height: 800 } });
    await waitFor(a.page, () => window.__ayatsuri?.lesson().open === true && window.__ayatsuri.lesson().puppets === 2, 60_000, 'the teacher’s lesson');
    await waitFor(a.page, () => window.__ayatsuri.pose() !== null, 30_000, 'a pose');
    // The teacher turns the view a little (a drag across the stage's floor) and shares it.
    const stage = (await a.page.locator('#stage canvas').boundingBox())!;
    await a.page.mouse.move(stage.x + stage.width * 0.8, stage.y + stage.height * 0.8);
    await a.page.mouse.down();
    await a.page.mouse.move(stage.x + stage.width * 0.86, stage.y + stage.height * 0.78, { steps: 6 });
    await a.page.mouse.up();
    // And pans it a little to the right (a right-button drag), so the target leaves the middle.
    await a.page.mouse.move(stage.x + stage.width * 0.8, stage.y + stage.height * 0.5);
    await a.page.mouse.down({ button: 'right' });
    await a.page.mouse.move(stage.x + stage.width * 0.77, stage.y + stage.height * 0.5, { steps: 6 });
    await a.page.mouse.up({ button: 'right' });
    await a.page.waitForTimeout(3000); // the orbit glides to a stop
    await a.page.locator('.share-button').click();
    await waitFor(a.page, () => window.__ayatsuri.shareLink().startsWith('http'), 20_000, 'the link');
    const link = await a.page.evaluate(() => window.__ayatsuri.shareLink());
    const params = new URLSearchParams(link.split('#')[1]);
    const sentAzimuth = Number(params.get('cam')!.split(',')[0]);
    expect(Math.abs(sentAzimuth - 0.32), 'the view was turned').toBeGreaterThan(0.02);
    const sentTarget = params.get('cam')!.split(',').slice(3).map(Number);
    expect(Math.hypot(sentTarget[0], sentTarget[2]), 'and panned off the middle').toBeGreaterThan(0.05);
    expect(Number(params.get('cz')), 'the link says how close to its framing the view stood').toBeGreaterThan(0);
    await a.context.close();

    // The student opens it on a phone held upright: at the desktop's distance the puppets
    // stood at the picture's edges with the lesson panel over them; the view keeps its angle
    // and is fitted to the phone, clear of the panel.
    const b = await openApp(h, { hash: link.slice(link.indexOf('#')), viewport: { width: 390, height: 740 } });
    await waitFor(b.page, () => window.__ayatsuri?.lesson().open === true && window.__ayatsuri.lesson().puppets === 2, 60_000, 'the student’s lesson');
    await waitFor(b.page, () => window.__ayatsuri.pose() !== null, 30_000, 'a pose');
    await eventually(b.page, () => bothShown(b.page), 'both puppets in the phone’s picture, clear of the lesson panel');
    const cam = (await b.page.evaluate(() => (window.__ayatsuri as unknown as { camera(): { azimuth: number } | null }).camera()))!;
    expect(Math.abs(cam.azimuth - sentAzimuth), 'at the teacher’s angle').toBeLessThan(1e-3);
    expect(b.errors).toEqual([]);
    await b.context.close();
  });

  it('a take with three notes 150 ms late and one wrong note is reported with exactly those errors', async () => {
    const { page, context, errors } = await openApp(h, { hash: await lessonHash('wait'), midi: { mode: 'grant', devices: [KBD] } });
    await waitFor(page, () => window.__ayatsuri?.lesson().open === true && window.__ayatsuri.poses() > 10, 60_000, 'lesson view');
    await connect(page);
    await page.selectOption('.lesson-mode', 'follow');
    expect((await lesson(page)).mode).toBe('follow');

    await page.locator('.rec-button').click();
    await waitFor(page, () => window.__ayatsuri.recorder().state === 'count-in', 5_000, 'count-in');
    const countdown = await page.locator('.rec-status').innerText();
    expect(countdown, 'the visible count-in: 4, 3, 2, 1').toMatch(/^[1-4]$/);
    // A screen reader hears the beats and the start and stop, not the timer's every tenth.
    const said = page.locator('.slot-lesson [role="status"].sr-only');
    expect(await said.textContent()).toMatch(/^Count-in [1-4]$/);
    expect(await page.locator('.rec-status').getAttribute('aria-hidden')).toBe('true');
    const startTime = await page.evaluate(() => window.__ayatsuri.recorder().startTime);
    // The take, scheduled in the page with exact time stamps (as a MIDI keyboard stamps its notes).
    await page.evaluate(
      ([id, t0, pitches, late, lateS, wrong, beat]) => {
        const list = pitches as number[];
        for (let i = 0; i < list.length; i++) {
          const t = (t0 as number) + i * (beat as number) + ((late as number[]).includes(i) ? (lateS as number) : 0);
          const p = i === wrong ? list[i] + 1 : list[i];
          const at = (s: number, bytes: number[]) => setTimeout(() => window.__fakeMidi.send(id as string, bytes, s * 1000), Math.max(0, s * 1000 - performance.now()));
          at(t, [0x90, p, 90]);
          at(t + 0.3, [0x80, p, 64]);
        }
      },
      [KBD.id, startTime, PITCHES, [...LATE], LATE_S, WRONG, BEAT] as const,
    );
    await waitFor(page, () => window.__ayatsuri.recorder().state === 'recording', 10_000, 'recording after the count-in');
    expect(await page.locator('.rec-status').innerText()).toMatch(/^● 0:0/);
    expect(await said.textContent()).toBe('Recording');
    const endAt = startTime + PITCHES.length * BEAT + 0.3;
    await page.waitForFunction((t) => performance.now() / 1000 > t, endAt, { timeout: 30_000, polling: 100 });
    await page.locator('.rec-button').click(); // Stop
    await waitFor(page, () => window.__ayatsuri.lessonReport() !== null, 10_000, 'the report');
    expect(await said.textContent()).toBe('Recording stopped');

    const r = (await page.evaluate(() => window.__ayatsuri.lessonReport()))!;
    expect(r).toMatchObject({ notes: 16, matched: 15, missed: 0, wrong: 1, extra: 0 });
    for (let i = 0; i < PITCHES.length; i++) {
      const n = r.perNote[i];
      expect(n.pitch).toBe(PITCHES[i]);
      if (i === WRONG) {
        expect(n.status).toBe('wrong');
        expect(n.played).toBe(PITCHES[i] + 1);
      } else if (LATE.has(i)) {
        expect(n.timingMs!, `note ${i} was played 150 ms late`).toBeGreaterThan(110);
        expect(n.timingMs!).toBeLessThan(190);
      } else {
        expect(Math.abs(n.timingMs!), `note ${i} was on time`).toBeLessThan(40);
      }
    }
    const summary = await page.locator('.lesson-report-summary').innerText();
    expect(summary).toContain('16 notes: 15 played right');
    expect(summary).toContain('1 wrong');
    expect(await page.locator('.lesson-report-mark.lesson-report-wrong').count()).toBe(1);
    expect(await page.locator('.lesson-report-mark.lesson-report-wrong').getAttribute('title')).toMatch(/F♯4|F#4/);

    const l = await lesson(page);
    // Felt in the dance: the wrong note tripped the student's puppet, the late ones held it back.
    expect(l.stumbles, 'the wrong note made the student puppet stumble').toBeGreaterThanOrEqual(1);
    expect(l.maxLag, 'the late notes delayed the student puppet').toBeGreaterThan(0.01);
    expect(l.maxLag).toBeLessThanOrEqual(0.15);
    const take = await page.evaluate(() => window.__ayatsuri.recorder());
    expect(take.take?.notes).toBe(16);
    expect(take.download).toMatch(/^blob:/);
    expect(await page.locator('.take-panel').isVisible()).toBe(true);
    expect(await page.locator('.take-download').getAttribute('download')).toMatch(/\.mid$/);
    expect(errors).toEqual([]);

    // Not downloaded or shared: a reload keeps it and says so.
    await page.reload();
    await waitFor(page, () => window.__ayatsuri?.recorder().take?.notes === 16, 60_000, 'the take restored');
    expect(await page.evaluate(() => window.__ayatsuri.messages())).toContainEqual(expect.stringMatching(/unsaved take from before the reload was kept/));
    expect(await page.locator('.take-panel').isVisible()).toBe(true);
    await context.close();
  });

  it('a take stopped in its count-in says so; one counted in at ×0.75 is judged at ×0.75 whatever the tempo at Stop, and the take after listening to it is at ×0.75 again', async () => {
    const r = await encodeShareHash({ settings: { ...DEFAULT_SETTINGS }, start: 0, lesson: true, mode: 'follow', tempo: 0.75, piece: { kind: 'embedded', bytes: piece(), name: 'Scale lesson' } });
    if (!r.ok) throw new Error(r.message);
    const { page, context, errors } = await openApp(h, { hash: r.hash, midi: { mode: 'grant', devices: [KBD] } });
    await waitFor(page, () => window.__ayatsuri?.lesson().open === true && window.__ayatsuri.poses() > 10, 60_000, 'lesson view');
    expect(await page.locator('.tp-tempo').inputValue(), 'the link’s practice tempo').toBe('0.75');
    await connect(page);
    const said = page.locator('.slot-lesson [role="status"].sr-only');

    // Record, then Stop at once (in one task, so the count-in cannot be over before the second click, however slow the page).
    const between = await page.evaluate(() => {
      const b = document.querySelector<HTMLButtonElement>('.rec-button')!;
      b.click();
      const s = [window.__ayatsuri.recorder().state, document.querySelector('.slot-lesson [role="status"].sr-only')?.textContent];
      b.click();
      return s;
    });
    expect(between[0]).toBe('count-in');
    expect(between[1]).toMatch(/^Count-in [1-4]$/);
    expect(await said.textContent(), 'not a beat of the count-in').toBe('Count-in cancelled, nothing recorded');

    await page.locator('.rec-button').click();
    await waitFor(page, () => window.__ayatsuri.recorder().state === 'count-in', 5_000, 'count-in again');
    const startTime = await page.evaluate(() => window.__ayatsuri.recorder().startTime);
    const beat = BEAT / 0.75;
    // Eight notes exactly at the practice tempo, stamped as a MIDI keyboard stamps them.
    await page.evaluate(
      ([id, t0, pitches, b]) => {
        const list = (pitches as number[]).slice(0, 8);
        for (let i = 0; i < list.length; i++) {
          const t = (t0 as number) + i * (b as number);
          const at = (s: number, bytes: number[]) => setTimeout(() => window.__fakeMidi.send(id as string, bytes, s * 1000), Math.max(0, s * 1000 - performance.now()));
          at(t, [0x90, list[i], 90]);
          at(t + 0.3, [0x80, list[i], 64]);
        }
      },
      [KBD.id, startTime, PITCHES, beat] as const,
    );
    const endAt = startTime + 8 * beat;
    await page.waitForFunction((t) => performance.now() / 1000 > t, endAt, { timeout: 30_000, polling: 100 });
    await page.selectOption('.tp-tempo', '1'); // the teacher's tempo, after the take was played
    await page.locator('.rec-button').click(); // Stop
    await waitFor(page, () => window.__ayatsuri.lessonReport() !== null, 10_000, 'the report');
    const report = (await page.evaluate(() => window.__ayatsuri.lessonReport()))!;
    expect(report.matched, 'the eight notes played').toBe(8);
    expect(report.text, 'judged against the tempo it was counted in at').toContain('at the practice tempo (×0.75)');

    // Listening to the take plays it at ×1; practising again goes back to the practice tempo.
    await page.selectOption('.tp-tempo', '0.75');
    await page.locator('.take-play').click();
    await waitFor(page, () => (document.querySelector('.tp-tempo') as HTMLSelectElement).value === '1' && window.__ayatsuri.piece()?.notes === 8, 10_000, 'the take playing at ×1');
    await page.locator('.rec-button').click(); // the take is not saved: this only warns
    await page.locator('.rec-button').click();
    await waitFor(page, () => window.__ayatsuri.recorder().state === 'count-in', 5_000, 'the next take armed');
    expect(await page.locator('.tp-tempo').inputValue(), 'the practice tempo again').toBe('0.75');
    expect(errors).toEqual([]);
    await context.close();
  });
});
