/**
 * Issue 5, share links, in real headless Chromium: a link made with the Share button opens
 * the same piece and settings in a fresh browser; hostile links open the app with a clear
 * message, defaults and the demo still dancing, and never run markup they carry
 * (DESIGN.md "Sharing": "A broken or hostile link opens the app with a clear message and
 * defaults").
 */
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { BrowserContext, Page, Route } from 'playwright-core';
import { DEFAULT_SETTINGS } from '../../src/sim/settings.ts';
import { encodeShareHash } from '../../src/share/index.ts';
import { openApp, startHarness, waitFor, type Harness } from './harness.ts';
import { dropFile, motion, twoHandRun } from './page-helpers.ts';
import { DEFAULT_VIEW } from '../../src/render/framing.ts';

type V3 = [number, number, number];
interface Camera {
  azimuth: number;
  elevation: number;
  distance: number;
  target: V3;
}
interface Diag {
  poses(): number;
  bodyCount(): number;
  attach(name: string): V3 | null;
  messages(): string[];
  piece(): { name: string; notes: number } | null;
  playing(): boolean;
  position(): number;
  settings(): { build: string; split: number; stiffness: number; sway: number; followHands: boolean; settle: number };
  camera(): Camera | null;
  shareLink(): string;
}
declare const window: Window & { __ayatsuri: Diag; __pwned?: unknown };

let h: Harness;
beforeAll(async () => {
  h = await startHarness();
});
afterAll(async () => {
  await h?.close();
});


// 24 s long, so the piece is still playing when the link is made and opened.
const scale = (): Uint8Array => twoHandRun(48, 0.5);

/** The app opened anyway: the demo is loaded and playing, the puppet moves, defaults hold, no markup ran. */
async function opensSafely(page: Page, errors: string[]): Promise<string[]> {
  await waitFor(page, () => window.__ayatsuri?.playing() === true && window.__ayatsuri.position() > 0.5, 60_000, 'the demo dancing');
  expect((await page.evaluate(() => window.__ayatsuri.piece()))!.name).toMatch(/demo/i);
  expect(await motion(page, 2000), 'the puppet still dances').toBeGreaterThan(0.02);
  expect(await page.evaluate(() => window.__pwned)).toBeUndefined();
  expect(await page.evaluate(() => document.querySelectorAll('img, script:not([type="module"]), iframe').length)).toBe(0);
  expect(errors.filter((e) => !/Failed to load resource/.test(e))).toEqual([]);
  return page.evaluate(() => window.__ayatsuri.messages());
}

const HOST = 'pieces.example.org';

/** A fresh page whose requests to https://pieces.example.org are answered by `serve` (no network). */
async function openServed(hash: string, serve: (route: Route) => Promise<void>): Promise<{ page: Page; context: BrowserContext; errors: string[] }> {
  const context = await h.browser.newContext({ viewport: { width: 800, height: 500 } });
  context.setDefaultNavigationTimeout(90_000);
  context.setDefaultTimeout(60_000);
  await context.route(`https://${HOST}/**`, serve);
  const page = await context.newPage();
  const errors: string[] = [];
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(m.text());
  });
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto(h.url + hash);
  return { page, context, errors };
}

describe('share links (issue 5)', () => {
  it('a link from the Share button opens the same piece, settings and view in a fresh browser', async () => {
    const a = await openApp(h);
    const { page } = a;
    await waitFor(page, () => window.__ayatsuri?.playing() === true, 60_000, 'demo playing');
    await page.locator('#bar .settings summary').click();
    await page.selectOption('#set-build', 'male');
    await page.locator('#set-split').fill('55');
    await page.locator('#set-stiffness').fill('0.3');
    await page.locator('#set-settle').fill('0.65');
    await page.locator('#bar .settings summary').click();
    // Choose a view (a drag across the stage's floor orbits it): the link carries a chosen view.
    // Done before the piece is dropped, so the piece is still playing when the link is made.
    const stage = (await page.locator('#stage canvas').boundingBox())!;
    await page.mouse.move(stage.x + stage.width * 0.15, stage.y + stage.height * 0.8);
    await page.mouse.down();
    await page.mouse.move(stage.x + stage.width * 0.3, stage.y + stage.height * 0.75, { steps: 8 });
    await page.mouse.up();
    // The orbit glides to a stop (damping): wait until two readings agree.
    let before = await page.evaluate(() => window.__ayatsuri.camera());
    for (let k = 0; k < 40; k++) {
      await page.waitForTimeout(300);
      const now = await page.evaluate(() => window.__ayatsuri.camera());
      const still = Math.abs(now!.azimuth - before!.azimuth) < 1e-6 && Math.abs(now!.distance - before!.distance) < 1e-6;
      before = now;
      if (still) break;
    }
    const name = 'Scale in C & G <1>.mid';
    await dropFile(page, scale(), name);
    await waitFor(page, () => window.__ayatsuri.piece()?.notes === 72, 20_000, 'dropped piece loaded');
    await waitFor(page, () => window.__ayatsuri.bodyCount() === 14, 20_000, 'male build (14 parts)');
    const sent = await page.evaluate(() => ({ settings: window.__ayatsuri.settings(), camera: window.__ayatsuri.camera() }));
    expect(Math.abs(sent.camera!.azimuth - DEFAULT_VIEW.azimuth), 'the drag turned the view').toBeGreaterThan(0.05);
    expect(sent.settings).toMatchObject({ build: 'male', split: 55, stiffness: 0.3, settle: 0.65 });

    await page.locator('.share-button').click();
    await waitFor(page, () => (document.querySelector('.share-link') as HTMLInputElement | null)?.value.startsWith('http') === true, 20_000, 'the link in the field');
    const link = await page.locator('.share-link').inputValue();
    expect(await page.locator('.share-panel').isVisible()).toBe(true);
    expect(link).toBe(await page.evaluate(() => window.__ayatsuri.shareLink()));
    expect(link).toContain('#v=1&b=male&sp=55');
    await a.context.close();

    const b = await openApp(h, { hash: link.slice(link.indexOf('#')) });
    await waitFor(b.page, () => window.__ayatsuri?.piece()?.notes === 72, 60_000, 'the shared piece');
    const got = await b.page.evaluate(() => ({ piece: window.__ayatsuri.piece(), settings: window.__ayatsuri.settings(), camera: window.__ayatsuri.camera() }));
    expect(got.piece).toEqual({ name, notes: 72 });
    expect(got.settings).toEqual(sent.settings);
    await waitFor(b.page, () => window.__ayatsuri.bodyCount() === 14, 30_000, 'the male puppet in the fresh page');
    const c0 = sent.camera!;
    const c1 = got.camera!;
    expect(Math.abs(c1.azimuth - c0.azimuth)).toBeLessThan(1e-3);
    expect(Math.abs(c1.elevation - c0.elevation)).toBeLessThan(1e-3);
    expect(Math.abs(c1.distance - c0.distance)).toBeLessThan(1e-3);
    for (let k = 0; k < 3; k++) expect(Math.abs(c1.target[k] - c0.target[k])).toBeLessThan(1e-3);
    await waitFor(b.page, () => window.__ayatsuri.playing() && window.__ayatsuri.position() > 0.3, 20_000, 'the shared piece plays');
    expect(await b.page.locator('.tp-name').innerText()).toBe(name);
    const warnings = await b.page.evaluate(() => window.__ayatsuri.messages());
    expect(warnings.filter((m) => /link/i.test(m) && !/copied|copy/i.test(m)), 'our own link opens without a complaint').toEqual([]);
    expect(b.errors).toEqual([]);
    await b.context.close();
  });

  it('a piece in the link that is not valid base64 is named damaged, and the demo dances, with no lesson opened on it', async () => {
    const { page, context, errors } = await openApp(h, { hash: '#v=1&n=Broken&m=%21%21not*base64%21%21&t=3&lesson=1' });
    await waitFor(page, () => /damaged/.test(document.getElementById('messages')?.textContent ?? ''), 60_000, 'the message shown on the page');
    // The message is shown under the control bar, never over its buttons (the bar wraps into
    // two rows at this width, and the sound button sits at the right end of one).
    const [barBottom, msgTop] = await page.evaluate(() => [document.getElementById('bar')!.getBoundingClientRect().bottom, document.querySelector('#messages .msg')!.getBoundingClientRect().top]);
    expect(msgTop, 'the message starts below the bar').toBeGreaterThanOrEqual(barBottom);
    const messages = await opensSafely(page, errors);
    expect(messages.some((m) => /damaged/.test(m))).toBe(true);
    // The lesson and the start were meant for the piece that did not load, as when a hosted
    // piece cannot be fetched.
    expect(messages.some((m) => /lesson view was not opened/.test(m))).toBe(true);
    expect(await page.evaluate(() => (window.__ayatsuri as unknown as { lesson(): { open: boolean } }).lesson().open)).toBe(false);
    await context.close();
  });

  it('links opened in the same tab replace what is there: the demo over a dropped file, a lesson closed by a link without one', async () => {
    type Lesson = { open: boolean; position: number };
    const lessonNow = (page: Page) => page.evaluate(() => (window.__ayatsuri as unknown as { lesson(): Lesson }).lesson());
    const { page, context, errors } = await openApp(h);
    await waitFor(page, () => window.__ayatsuri?.playing() === true, 60_000, 'demo playing');
    await dropFile(page, scale(), 'my-piece.mid');
    await waitFor(page, () => window.__ayatsuri.piece()?.name === 'my-piece.mid', 30_000, 'the dropped file loaded');
    // A link to the demo (it names no piece) at 2 s, in a lesson: the demo replaces the file,
    // and the lesson starts at the link's 2 s (the demo plays as it loads, but a link's start is
    // not a piece just begun).
    const demoLink = await encodeShareHash({ settings: { ...DEFAULT_SETTINGS }, start: 2, lesson: true, mode: 'wait' });
    if (!demoLink.ok) throw new Error(demoLink.message);
    await page.evaluate((hash) => (location.hash = hash), demoLink.hash);
    await waitFor(page, () => /demo/i.test(window.__ayatsuri.piece()?.name ?? '') && (window.__ayatsuri as unknown as { lesson(): Lesson }).lesson().open, 30_000, 'the demo, in a lesson');
    expect((await lessonNow(page)).position, 'from the link’s start').toBeCloseTo(2, 1);
    expect(await page.locator('.lesson-title').innerText()).toMatch(/demo/i);
    // A file dropped in the lesson: a fresh lesson on it, waiting for the student, not playing.
    await dropFile(page, scale(), 'second.mid');
    await waitFor(page, () => window.__ayatsuri.piece()?.name === 'second.mid', 30_000, 'the second file loaded');
    expect(await page.locator('.lesson-title').innerText()).toContain('second.mid');
    await page.waitForTimeout(500);
    expect(await page.evaluate(() => window.__ayatsuri.playing()), 'the lesson waits for the student').toBe(false);
    // A link without a lesson, opened now: its piece plays, and the lesson closes.
    // (At half tempo, so it is still in its first seconds when Lesson is pressed below.)
    const plain = await encodeShareHash({ settings: { ...DEFAULT_SETTINGS }, start: 0, tempo: 0.5, lesson: false, piece: { kind: 'embedded', bytes: scale(), name: 'linked.mid' } });
    if (!plain.ok) throw new Error(plain.message);
    await page.evaluate((hash) => (location.hash = hash), plain.hash);
    await waitFor(page, () => window.__ayatsuri.piece()?.name === 'linked.mid' && window.__ayatsuri.playing(), 30_000, 'the linked piece playing');
    expect((await lessonNow(page)).open, 'the link has no lesson').toBe(false);
    expect(await page.locator('.lesson-panel').isVisible()).toBe(false);
    // Lesson pressed now, its piece only seconds in and playing: the lesson starts at the top.
    await page.locator('.lesson-button').click();
    await waitFor(page, () => (window.__ayatsuri as unknown as { lesson(): Lesson }).lesson().open, 10_000, 'the lesson');
    expect((await lessonNow(page)).position, 'a piece just begun is taught from its top').toBe(0);
    expect(errors).toEqual([]);
    await context.close();
  });

  it('a teacher’s tempo and A–B loop travel in the link, and a link without them opens at ×1, unlooped, seen from the front', async () => {
    type More = { rate(): number; loop(): { a: number; b: number } | null };
    const more = (page: Page) => page.evaluate(() => {
      const d = window.__ayatsuri as unknown as More;
      return { rate: d.rate(), loop: d.loop(), camera: window.__ayatsuri.camera() };
    });
    const { page, context, errors } = await openApp(h);
    await waitFor(page, () => window.__ayatsuri?.playing() === true, 60_000, 'demo playing');
    const looped = await encodeShareHash({
      settings: { ...DEFAULT_SETTINGS },
      camera: { azimuth: -2.3, elevation: 0.1, distance: 3.4, target: [0, 0.95, 0] },
      start: 2,
      lesson: false,
      tempo: 0.75,
      loop: { a: 2, b: 6 },
      piece: { kind: 'embedded', bytes: scale(), name: 'looped.mid' },
    });
    if (!looped.ok) throw new Error(looped.message);
    await page.evaluate((hash) => (location.hash = hash), looped.hash);
    await waitFor(page, () => window.__ayatsuri.piece()?.name === 'looped.mid', 30_000, 'the looped piece');
    const a = await more(page);
    expect(a.rate).toBe(0.75);
    expect(a.loop).toEqual({ a: 2, b: 6 });
    expect(a.camera!.azimuth).toBeCloseTo(-2.3, 3);
    // The teacher shares again: the loop is in the new link too.
    await page.locator('.share-button').click();
    await waitFor(page, () => (document.querySelector('.share-link') as HTMLInputElement | null)?.value.includes('loop=') === true, 20_000, 'the link with its loop');
    expect(await page.locator('.share-link').inputValue()).toContain('&tempo=0.75&loop=2,6');
    // Escape in the panel closes it and gives the focus back to Share.
    await page.locator('.share-link').focus();
    await page.keyboard.press('Escape');
    expect(await page.locator('.share-panel').isVisible()).toBe(false);
    expect(await page.evaluate(() => document.activeElement?.className)).toBe('share-button');

    const plain = await encodeShareHash({ settings: { ...DEFAULT_SETTINGS }, start: 0, lesson: false, piece: { kind: 'embedded', bytes: scale(), name: 'plain.mid' } });
    if (!plain.ok) throw new Error(plain.message);
    await page.evaluate((hash) => (location.hash = hash), plain.hash);
    await waitFor(page, () => window.__ayatsuri.piece()?.name === 'plain.mid', 30_000, 'the plain piece');
    const b = await more(page);
    expect(b.rate, 'as in a fresh browser: ×1').toBe(1);
    expect(b.loop, 'and no loop').toBeNull();
    expect(b.camera!.azimuth, 'and the usual view, not the last link’s').toBeCloseTo(DEFAULT_VIEW.azimuth, 3);
    expect(errors).toEqual([]);
    await context.close();
  });

  it('Back from a link to the plain address opens the page as that address does: the demo, ×1, the user’s own settings', async () => {
    type More = { rate(): number; settings(): { build: string } };
    const { page, context, errors } = await openApp(h);
    await waitFor(page, () => window.__ayatsuri?.playing() === true, 60_000, 'demo playing');
    const link = await encodeShareHash({ settings: { ...DEFAULT_SETTINGS, build: 'male' }, start: 0, lesson: false, tempo: 0.75, piece: { kind: 'embedded', bytes: scale(), name: 'etude.mid' } });
    if (!link.ok) throw new Error(link.message);
    await page.evaluate((hash) => (location.hash = hash), link.hash);
    await waitFor(page, () => window.__ayatsuri.piece()?.name === 'etude.mid' && window.__ayatsuri.bodyCount() === 14, 30_000, 'the link’s piece on the male puppet');
    await page.goBack();
    await waitFor(page, () => /demo/i.test(window.__ayatsuri.piece()?.name ?? '') && window.__ayatsuri.bodyCount() === 12, 30_000, 'the demo on the user’s puppet again');
    expect(await page.evaluate(() => location.hash)).toBe('');
    expect(await page.evaluate(() => (window.__ayatsuri as unknown as More).rate())).toBe(1);
    expect(await page.evaluate(() => (window.__ayatsuri as unknown as More).settings().build)).toBe('female');
    await waitFor(page, () => window.__ayatsuri.playing(), 10_000, 'the demo dancing');
    // Back while a link's piece still downloads: the plain page too, and the late piece does not land.
    let release: () => void = () => {};
    const held = new Promise<void>((r) => (release = r));
    await context.route(`https://${HOST}/**`, async (route) => {
      await held;
      await route.fulfill({ status: 200, headers: { 'access-control-allow-origin': '*', 'content-type': 'audio/midi' }, body: Buffer.from(scale()) });
    });
    await page.evaluate((hash) => (location.hash = hash), `#v=1&b=male&t=0&u=https://${HOST}/music/slow.mid`);
    await waitFor(page, () => window.__ayatsuri.bodyCount() === 14, 30_000, 'the link’s male build, its piece still coming');
    await page.goBack();
    await waitFor(page, () => window.__ayatsuri.bodyCount() === 12, 30_000, 'the user’s puppet again, before the piece came');
    release();
    await page.waitForTimeout(2000);
    expect((await page.evaluate(() => window.__ayatsuri.piece()))?.name, 'the late download does not replace the demo').toMatch(/demo/i);
    expect(errors.filter((e) => !/Failed to load resource/.test(e))).toEqual([]);
    await context.close();
  });

  it('a javascript: address for the piece is refused with a message, and nothing runs', async () => {
    const { page, context, errors } = await openApp(h, { hash: '#v=1&u=javascript%3Awindow.__pwned%3D1' });
    const messages = await opensSafely(page, errors);
    expect(messages.some((m) => /https/i.test(m) && /not loaded/.test(m))).toBe(true);
    await context.close();
  });

  it('absurd settings are replaced by usable ones, each with a message', async () => {
    const hash = '#v=1&b=robot&sp=99999&fh=maybe&st=NaN&sw=-5&cam=1,2&t=-3&lesson=7&mode=sing&tempo=1e308';
    const { page, context, errors } = await openApp(h, { hash });
    // All ten are on the page together, as one list (the page shows four messages at most).
    await waitFor(page, () => document.querySelectorAll('#messages .msg li').length > 0, 30_000, 'the link’s messages');
    const shown = await page.locator('#messages').innerText();
    expect(await page.locator('#messages .msg li').count()).toBe(10);
    const messages = await opensSafely(page, errors);
    const s = await page.evaluate(() => window.__ayatsuri.settings());
    expect(s.build).toBe(DEFAULT_SETTINGS.build);
    expect(s.stiffness).toBe(DEFAULT_SETTINGS.stiffness);
    expect(s.followHands).toBe(DEFAULT_SETTINGS.followHands);
    expect(s.split).toBeGreaterThanOrEqual(36);
    expect(s.split).toBeLessThanOrEqual(84);
    expect(s.sway).toBe(0);
    for (const what of [/puppet build/, /split point/, /stiffness/, /sway/, /camera/, /lesson-view/, /lesson mode/, /tempo/]) {
      expect(messages.some((m) => what.test(m)), String(what)).toBe(true);
      expect(shown, `${String(what)}, on the page`).toMatch(what);
    }
    expect(await page.evaluate(() => (window.__ayatsuri as unknown as { lesson(): { open: boolean } }).lesson().open)).toBe(false);
    await context.close();
  });

  it('an oversized link is refused before it is read', async () => {
    const { page, context, errors } = await openApp(h, { hash: `#v=1&m=${'A'.repeat(60_000)}` });
    const messages = await opensSafely(page, errors);
    expect(messages.some((m) => /too long/.test(m))).toBe(true);
    await context.close();
  });

  it('a piece name with markup is shown as text and never runs', async () => {
    const evil = '<img src=x onerror=window.__pwned=1>';
    const r = await encodeShareHash({ settings: { ...DEFAULT_SETTINGS }, start: 0, lesson: false, piece: { kind: 'embedded', bytes: scale(), name: evil } });
    if (!r.ok) throw new Error(r.message);
    const { page, context, errors } = await openApp(h, { hash: r.hash });
    await waitFor(page, () => window.__ayatsuri?.piece()?.notes === 72 && window.__ayatsuri.playing(), 60_000, 'the linked piece playing');
    expect((await page.evaluate(() => window.__ayatsuri.piece()))!.name).toBe(evil);
    expect(await page.locator('.tp-name').innerText()).toBe(evil);
    await page.waitForTimeout(500);
    expect(await page.evaluate(() => window.__pwned)).toBeUndefined();
    expect(await page.evaluate(() => document.querySelectorAll('img').length)).toBe(0);
    // Sharing it on passes the name on as data too.
    await page.locator('.share-button').click();
    await waitFor(page, () => (document.querySelector('.share-link') as HTMLInputElement | null)?.value.includes('#v=1') === true, 20_000, 'the link');
    expect(await page.locator('.share-link').inputValue()).not.toContain('<');
    expect(errors).toEqual([]);
    await context.close();
  });

  it('a link opened while an earlier link’s piece still downloads wins over it', async () => {
    let release: () => void = () => {};
    const held = new Promise<void>((res) => {
      release = res;
    });
    const bytes = scale();
    const { page, context, errors } = await openServed(`#v=1&t=3&lesson=1&u=https://${HOST}/music/slow.mid`, async (route) => {
      await held;
      await route.fulfill({ status: 200, headers: { 'access-control-allow-origin': '*', 'content-type': 'audio/midi' }, body: Buffer.from(bytes) });
    });
    await waitFor(page, () => /Loading piece from/.test(document.querySelector('.share-progress')?.textContent ?? ''), 60_000, 'the first link downloading');
    // The user opens a link to the demo instead; then the first download arrives.
    const demoLink = await encodeShareHash({ settings: { ...DEFAULT_SETTINGS, build: 'male' }, start: 0, lesson: false });
    if (!demoLink.ok) throw new Error(demoLink.message);
    await page.evaluate((hash) => (location.hash = hash), demoLink.hash);
    await waitFor(page, () => window.__ayatsuri.settings().build === 'male', 10_000, 'the second link applied');
    release();
    await page.waitForTimeout(2000);
    expect((await page.evaluate(() => window.__ayatsuri.piece()))!.name, 'the second link’s piece stays').toMatch(/demo/i);
    expect(await page.evaluate(() => (window.__ayatsuri as unknown as { lesson(): { open: boolean } }).lesson().open), 'nor the first link’s lesson').toBe(false);
    expect(errors.filter((e) => !/Failed to load resource/.test(e))).toEqual([]);
    await context.close();
  });

  it('a link naming a hosted piece shows the download, then plays the piece from the start it names', async () => {
    let release: () => void = () => {};
    const held = new Promise<void>((res) => {
      release = res;
    });
    const bytes = scale();
    const { page, context, errors } = await openServed(`#v=1&t=3&u=https://${HOST}/music/etude%20no.1.mid`, async (route) => {
      await held;
      await route.fulfill({ status: 200, headers: { 'access-control-allow-origin': '*', 'content-type': 'audio/midi' }, body: Buffer.from(bytes) });
    });
    await waitFor(page, () => /Loading piece from pieces\.example\.org…/.test(document.querySelector('.share-progress')?.textContent ?? ''), 60_000, 'the progress line');
    release();
    await waitFor(page, () => window.__ayatsuri?.piece()?.notes === 72, 30_000, 'the hosted piece');
    expect((await page.evaluate(() => window.__ayatsuri.piece()))!.name).toBe('etude no.1.mid');
    await waitFor(page, () => window.__ayatsuri.playing(), 10_000, 'playing');
    expect(await page.evaluate(() => window.__ayatsuri.position())).toBeGreaterThanOrEqual(3);
    expect(await page.locator('.share-progress').isHidden()).toBe(true);
    expect(errors).toEqual([]);
    await context.close();
  });

  it('a hosted piece that is not there is explained: the demo dances, or the user’s paused piece is kept', async () => {
    const { page, context, errors } = await openServed(`#v=1&u=https://${HOST}/missing.mid`, async (route) => {
      await route.fulfill({ status: 404, headers: { 'access-control-allow-origin': '*' }, body: 'not found' });
    });
    const messages = await opensSafely(page, errors);
    expect(messages.some((m) => m.includes(HOST) && /not there/.test(m))).toBe(true);
    // The same link opened over the user's own piece, paused: that piece is kept, and the
    // message says so in the words a failed file uses (it does not "play on").
    await dropFile(page, scale(), 'my-piece.mid');
    await waitFor(page, () => window.__ayatsuri.piece()?.name === 'my-piece.mid' && window.__ayatsuri.playing(), 30_000, 'the dropped file playing');
    await page.locator('.tp-play').click();
    await waitFor(page, () => !window.__ayatsuri.playing(), 5_000, 'paused');
    await page.evaluate((hash) => (location.hash = hash), `#v=1&t=1&u=https://${HOST}/missing.mid`);
    await page.waitForFunction((n) => window.__ayatsuri.messages().filter((m) => m.includes('not there')).length > n, 1, { timeout: 30_000 });
    const last = (await page.evaluate(() => window.__ayatsuri.messages())).filter((m) => m.includes('not there')).pop() ?? '';
    expect(last).toMatch(/The current piece is kept\.$/);
    expect(await page.evaluate(() => window.__ayatsuri.piece()?.name)).toBe('my-piece.mid');
    expect(await page.evaluate(() => window.__ayatsuri.playing()), 'and stays paused').toBe(false);
    await context.close();
  });
});
