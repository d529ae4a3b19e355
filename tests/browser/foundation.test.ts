/**
 * Issue 2 in real headless Chromium: the built app, its real worker, real WebGL
 * (SwiftShader). Waits on counters, never on frame rates.
 */
import { mkdirSync, writeFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { openApp, startHarness, waitFor, type Harness } from './harness.ts';
import { decodePng } from './png.ts';
import { setSettle } from './page-helpers.ts';
import { POSE_BODIES_OFFSET, POSE_CONTROL_OFFSET } from '../../src/physics/layout.ts';

interface Diag {
  frames(): number;
  poses(): number;
  bodyCount(): number;
  attach(name: string): [number, number, number] | null;
  project(x: number, y: number, z: number): [number, number] | null;
  messages(): string[];
  injectFault(kind: 'exception' | 'nonFinite'): void;
  pose(): number[] | null;
  settings(): { settle: number };
}
declare const window: Window & { __ayatsuri: Diag };

let h: Harness;
beforeAll(async () => {
  h = await startHarness();
});
afterAll(async () => {
  await h?.close();
});

describe('the stage in Chromium (issue 2)', () => {
  it('loads with no console errors, keeps receiving poses, and draws the puppet where it hangs', async () => {
    const { page, context, errors } = await openApp(h);
    await waitFor(page, () => window.__ayatsuri?.frames() > 10 && window.__ayatsuri.poses() > 10, 60_000, 'first frames');
    const p0 = await page.evaluate(() => window.__ayatsuri.poses());
    await page.waitForTimeout(1500);
    const p1 = await page.evaluate(() => window.__ayatsuri.poses());
    expect(p1 - p0, 'pose frames keep arriving from the worker').toBeGreaterThan(10);
    expect(await page.evaluate(() => window.__ayatsuri.bodyCount())).toBe(12);

    // The brand shows 操 only where a font draws it: never the empty box of a missing glyph
    // (this machine has no CJK font). Drawn or not is read from pixels: the character against
    // a private-use code point that no font has.
    const brand = await page.evaluate(() => {
      const el = document.querySelector('#bar .brand')!;
      const g = document.createElement('canvas').getContext('2d', { willReadFrequently: true })!;
      g.canvas.width = g.canvas.height = 64;
      const ink = (s: string) => {
        g.clearRect(0, 0, 64, 64);
        g.font = `600 40px ${getComputedStyle(el).fontFamily}`;
        g.textBaseline = 'middle';
        g.fillText(s, 4, 32);
        return Array.from(g.getImageData(0, 0, 64, 64).data).join();
      };
      return { text: el.textContent ?? '', drawn: ink('操') !== ink(String.fromCodePoint(0x10fffd)) };
    });
    expect(brand.text.includes('操'), `brand "${brand.text}"`).toBe(brand.drawn);
    expect(brand.text).toMatch(/Ayatsuri$/);

    // Pause the demo that dances on open so the picture and the pose read agree.
    await waitFor(page, () => document.querySelector('.tp-play[aria-label="Pause"]') !== null, 30_000, 'demo playing');
    await page.locator('.tp-play').click();
    await page.waitForTimeout(2500);
    // Where the puppet hangs: project its head and waist into the canvas.
    const shot = await page.locator('#stage canvas').screenshot();
    const png = decodePng(shot);
    const spots = await page.evaluate(() => {
      const p = window.__ayatsuri.pose();
      if (p === null) return null;
      const body = (i: number) => window.__ayatsuri.project(p[8 + i * 7], p[8 + i * 7 + 1], p[8 + i * 7 + 2]);
      const n = window.__ayatsuri.bodyCount();
      const pts: [number, number][] = [];
      for (let i = 0; i < n; i++) {
        const s = body(i);
        if (s !== null) pts.push(s);
      }
      return pts;
    });
    expect(spots).not.toBeNull();
    expect(spots!.length).toBe(12);
    // The image is not blank or one colour …
    const colours = new Set<number>();
    for (let y = 0; y < png.height; y += 4) for (let x = 0; x < png.width; x += 4) colours.add(png.rgb(x, y) >> 3);
    expect(colours.size).toBeGreaterThan(50);
    // … and at the puppet's body centres the pixels differ from the backdrop beside the puppet.
    let onPuppet = 0;
    for (const [x, y] of spots!) {
      const c = png.rgb(Math.round(x), Math.round(y));
      const far = png.rgb(Math.min(png.width - 1, Math.round(x) + Math.round(png.width * 0.3)), Math.round(y));
      if (colourDistance(c, far) > 40) onPuppet++;
    }
    expect(onPuppet, 'body centres drawn in a colour unlike the backdrop').toBeGreaterThanOrEqual(8);
    const out = process.env.UPDATE_SCREENSHOT === '1' ? resolve(import.meta.dirname, '../../docs') : resolve(import.meta.dirname, 'artifacts');
    mkdirSync(out, { recursive: true });
    writeFileSync(resolve(out, 'screenshot.png'), await page.screenshot());
    expect(errors).toEqual([]);
    await context.close();
  });

  it('rebuilds the puppet with 14 bodies when the male build is chosen', async () => {
    const { page, context, errors } = await openApp(h);
    await waitFor(page, () => window.__ayatsuri?.bodyCount() === 12, 60_000, 'female puppet');
    await page.locator('.settings summary').click();
    await page.selectOption('#set-build', 'male');
    await waitFor(page, () => window.__ayatsuri.bodyCount() === 14 && window.__ayatsuri.pose()?.[1] === 14, 30_000, 'male puppet');
    const f0 = await page.evaluate(() => window.__ayatsuri.frames());
    await waitFor(page, () => window.__ayatsuri.frames() > 0, 5_000);
    await page.waitForTimeout(500);
    expect(await page.evaluate(() => window.__ayatsuri.frames())).toBeGreaterThan(f0);
    expect(errors).toEqual([]);
    await context.close();
  });

  it('shows a short message and restarts the puppet after a worker exception or a non-finite state', async () => {
    const { page, context } = await openApp(h);
    await waitFor(page, () => window.__ayatsuri?.poses() > 5, 60_000, 'poses');
    for (const kind of ['exception', 'nonFinite'] as const) {
      const before = await page.evaluate(() => window.__ayatsuri.messages().length);
      await page.evaluate((k) => window.__ayatsuri.injectFault(k), kind);
      await waitFor(page, () => document.querySelectorAll('#messages .msg').length > 0, 10_000, 'fault message');
      const msgs = await page.evaluate(() => window.__ayatsuri.messages());
      expect(msgs.length).toBe(before + 1);
      expect(msgs[msgs.length - 1]).toMatch(/restarted/i);
      const p0 = await page.evaluate(() => window.__ayatsuri.poses());
      await page.waitForTimeout(800);
      const after = await page.evaluate(() => window.__ayatsuri.pose());
      expect(await page.evaluate(() => window.__ayatsuri.poses())).toBeGreaterThan(p0);
      expect(after!.every((v) => Number.isFinite(v))).toBe(true);
    }
    await context.close();
  });

  it('explains, instead of a blank page, when WebGL is unavailable', async () => {
    const noWebGL = `HTMLCanvasElement.prototype.getContext = function () { return null; };`;
    const { page, context } = await openApp(h, { initScript: noWebGL });
    await page.waitForSelector('.no-webgl', { timeout: 30_000 });
    const text = await page.locator('.no-webgl').innerText();
    expect(text).toMatch(/cannot draw the 3D stage/);
    expect(text).toMatch(/WebGL/);
    // The rest of the page still works: the controls are there.
    expect(await page.locator('#bar button').count()).toBeGreaterThan(0);
    await context.close();
  });

  it('follows the window size with the canvas', async () => {
    const { page, context } = await openApp(h, { viewport: { width: 800, height: 600 } });
    await waitFor(page, () => window.__ayatsuri?.frames() > 3, 60_000, 'frames');
    const w0 = await page.evaluate(() => document.querySelector('#stage canvas')!.getBoundingClientRect().width);
    await page.setViewportSize({ width: 640, height: 480 });
    await waitFor(page, () => Math.abs(document.querySelector('#stage canvas')!.getBoundingClientRect().width - 640) < 2, 10_000, 'resize');
    expect(w0).toBeGreaterThan(700);
    await context.close();
  });

  it('folds the control bar on a phone, and frames the puppet below the bar, folded or not', async () => {
    const { page, context, errors } = await openApp(h, { viewport: { width: 390, height: 740 } });
    await waitFor(page, () => window.__ayatsuri?.pose() !== null && window.__ayatsuri.frames() > 3, 60_000, 'a pose');
    // Where the bar ends, the canvas's height, and where the control (the wooden cross the
    // strings hang from) and the first body are drawn, all in canvas pixels. The control is
    // taken where it rests, above the stage centre at its height (it never moves up or down;
    // its sway would only blur the margin), which is what the framing fits.
    const look = () =>
      page.evaluate(([control, body]) => {
        const p = window.__ayatsuri.pose()!;
        const canvas = document.querySelector('#stage canvas')!.getBoundingClientRect();
        return {
          bar: document.getElementById('bar')!.getBoundingClientRect().bottom - canvas.top,
          height: canvas.height,
          control: window.__ayatsuri.project(0, p[control + 1], 0),
          body: window.__ayatsuri.project(p[body], p[body + 1], p[body + 2]),
        };
      }, [POSE_CONTROL_OFFSET, POSE_BODIES_OFFSET] as const);
    const settle = () => page.waitForTimeout(600);
    const at = async (width: number, height: number) => {
      await page.setViewportSize({ width, height });
      await page.waitForFunction((w) => Math.abs(document.querySelector('#stage canvas')!.getBoundingClientRect().width - w) < 2, width, { timeout: 10_000 });
      await settle();
      return look();
    };
    const more = page.locator('#bar .bar-more');
    const open = page.locator('#bar .tp-open');
    // A phone held upright: the bar opens folded to one row (play/pause, the sound button and
    // the button that unfolds it), and the puppet is framed below it.
    const folded = await look();
    expect(folded.bar, 'the folded bar is one row').toBeLessThan(0.1 * folded.height);
    expect(await page.locator('#bar .tp-play').isVisible(), 'play/pause stays in the folded bar').toBe(true);
    expect(await open.isVisible(), 'Open .mid is folded away').toBe(false);
    expect(await more.getAttribute('aria-expanded')).toBe('false');
    expect(folded.control![1], 'the control is drawn below the folded bar').toBeGreaterThan(folded.bar);
    expect(folded.body![1]).toBeLessThan(folded.height);
    // The README's phone picture (UPDATE_SCREENSHOT=1 writes it to docs/, as for the first test).
    const out = process.env.UPDATE_SCREENSHOT === '1' ? resolve(import.meta.dirname, '../../docs') : resolve(import.meta.dirname, 'artifacts');
    mkdirSync(out, { recursive: true });
    writeFileSync(resolve(out, 'screenshot-phone.png'), await page.screenshot());
    // Unfolded, it wraps into rows that cover a third of the stage, and the framing follows.
    await more.click();
    await settle();
    const tall = await look();
    expect(await more.getAttribute('aria-expanded')).toBe('true');
    expect(await open.isVisible(), 'Open .mid is back').toBe(true);
    expect(tall.bar, 'the unfolded bar covers the top of the stage').toBeGreaterThan(0.3 * tall.height);
    expect(tall.control![1], 'the control is drawn below the unfolded bar').toBeGreaterThan(tall.bar);
    expect(tall.body![1]).toBeLessThan(tall.height);
    // A take being recorded keeps its button and count in the folded bar, so it can be stopped.
    const rec = page.locator('#bar .rec-button');
    await rec.click();
    await more.click();
    await settle();
    expect((await look()).bar, 'folded again').toBeLessThan(0.1 * folded.height);
    expect(await rec.isVisible(), 'Record stays while recording').toBe(true);
    expect(await page.locator('#bar .rec-status').isVisible(), 'and its count').toBe(true);
    // Stopped from the keyboard (a pointer's click gives the focus up anyway: focus.ts).
    await rec.focus();
    await page.keyboard.press('Enter');
    await page.waitForFunction(() => !document.querySelector('#bar .rec-button')!.classList.contains('recording'));
    expect(await rec.isVisible(), 'folded away once stopped').toBe(false);
    // The keyboard's focus, on the Record button that was just hidden, moves to the fold button.
    await page.waitForFunction(() => document.activeElement?.classList.contains('bar-more') === true, null, { timeout: 5_000 });
    // A desktop window: nothing folds (no button, every control shown, folded or not), and
    // the control is below the bar's one or two rows.
    const wide = await at(1280, 720);
    expect(await more.isVisible(), 'no fold button on a desktop').toBe(false);
    expect(await open.isVisible(), 'every control on a desktop').toBe(true);
    expect(wide.control![1]).toBeGreaterThan(wide.bar);
    // A phone on its side folds too; unfolded, the bar and the piano are compact, so that the
    // stage below the bar keeps at least 40 % of the window (at full size they left it 25 %),
    // and the whole puppet, control included, is drawn there.
    const side = await at(740, 390);
    expect(await more.isVisible()).toBe(true);
    expect(side.bar, 'folded on its side').toBeLessThan(0.15 * 390);
    await more.click();
    await settle();
    const short = await look();
    expect(short.height - short.bar, 'the stage below the unfolded bar').toBeGreaterThan(0.4 * 390);
    expect(short.control![1], 'the control is drawn below the bar').toBeGreaterThan(short.bar);
    expect(short.body![1]).toBeLessThan(short.height);
    expect(errors).toEqual([]);
    await context.close();
  });

  it('opens the settings inside the window and over the stats, at every common width, the stats in the window too', async () => {
    const { page, context, errors } = await openApp(h);
    await waitFor(page, () => window.__ayatsuri?.poses() > 5, 60_000, 'poses');
    await page.locator('#toggle-stats').click();
    await page.locator('#bar .settings summary').click();
    for (const [w, hgt] of [[1280, 800], [1920, 1080], [1100, 800], [1366, 768], [1024, 768], [390, 740]] as const) {
      await page.setViewportSize({ width: w, height: hgt });
      // A phone's bar opens folded: unfold it to reach the settings.
      if (await page.locator('.bar-more').isVisible() && (await page.locator('.bar-more').getAttribute('aria-expanded')) === 'false') await page.locator('.bar-more').click();
      // The bar may reflow a frame later (its wrapping); poll until the panel has been placed.
      await page.waitForFunction(
        (width) => {
          const r = document.querySelector('#bar .settings-grid')!.getBoundingClientRect();
          return r.width > 0 && r.left >= 0 && r.right <= width;
        },
        w,
        { timeout: 5_000 },
      ).catch(() => undefined);
      const r = await page.evaluate(() => {
        const g = document.querySelector('#bar .settings-grid')!;
        const b = g.getBoundingClientRect();
        // What is drawn over the panel, at points all across it: the panel, not the stats (which
        // take no pointer, so they are made to for the look) or a message.
        const stats = document.getElementById('stats')!;
        stats.style.pointerEvents = 'auto';
        let onTop = true;
        for (let i = 0; i <= 4; i++) {
          for (let j = 0; j <= 4; j++) {
            const x = b.left + 4 + ((b.width - 8) * i) / 4;
            const y = b.top + 4 + ((b.height - 8) * j) / 4;
            if (!g.contains(document.elementFromPoint(x, y))) onTop = false;
          }
        }
        stats.style.pointerEvents = '';
        return { left: b.left, right: b.right, onTop, statsRight: stats.getBoundingClientRect().right };
      });
      expect(r.left, `${w}×${hgt}: the panel's left edge is in the window`).toBeGreaterThanOrEqual(0);
      expect(r.right, `${w}×${hgt}: the panel's right edge is in the window`).toBeLessThanOrEqual(w);
      expect(r.onTop, `${w}×${hgt}: the panel is drawn over the stats`).toBe(true);
      expect(r.statsRight, `${w}×${hgt}: the stats stay in the window`).toBeLessThanOrEqual(w);
    }
    expect(errors).toEqual([]);
    await context.close();
  });

  it('moves the puppet when it is nudged with a click, far more than it drifts on its own', async () => {
    const { page, context } = await openApp(h);
    await waitFor(page, () => window.__ayatsuri?.poses() > 30 && document.querySelector('.tp-play[aria-label="Pause"]') !== null, 60_000, 'poses and demo');
    // Settle set high (the solver's damping, a setting of its own), then the demo paused: the
    // puppet comes to rest, so its own drift is small beside the flick.
    await setSettle(page, 1);
    await waitFor(page, () => window.__ayatsuri.settings().settle === 1, 5_000, 'settle applied');
    await page.locator('.tp-play').click();
    await page.waitForTimeout(2500);
    const CHEST = 1; // body 1 is the top torso cylinder in both builds
    // Chest position with the pose's simulated time: velocities come out exact whatever the page's timing.
    const sample = () => page.evaluate((b) => {
      const p = window.__ayatsuri.pose()!;
      return [p[0], p[8 + b * 7], p[8 + b * 7 + 1], p[8 + b * 7 + 2]];
    }, CHEST);
    const velocity = async (): Promise<number[]> => {
      const a = await sample();
      await page.waitForTimeout(80);
      let b = await sample();
      while (b[0] - a[0] < 0.05) b = await sample();
      const dt = b[0] - a[0];
      return [(b[1] - a[1]) / dt, (b[2] - a[2]) / dt, (b[3] - a[3]) / dt];
    };
    const change = (u: number[], v: number[]) => Math.hypot(u[0] - v[0], u[1] - v[1], u[2] - v[2]);
    // How much the chest's velocity changes on its own between two readings, at worst, while it swings.
    let drift = 0;
    let prev = await velocity();
    for (let i = 0; i < 4; i++) {
      const v = await velocity();
      drift = Math.max(drift, change(prev, v));
      prev = v;
    }
    const s = await page.evaluate((b) => {
      const p = window.__ayatsuri.pose()!;
      return window.__ayatsuri.project(p[8 + b * 7], p[8 + b * 7 + 1], p[8 + b * 7 + 2]);
    }, CHEST);
    expect(s).not.toBeNull();
    const box = await page.locator('#stage canvas').boundingBox();
    const v0 = await velocity();
    await page.mouse.click(box!.x + s![0], box!.y + s![1]);
    // The flick reaches the worker at some point in the first reading, which then averages
    // over a window only partly after it (one run read 0.10 m/s so); the next readings lie
    // wholly after it. The largest of three is the kick, a little decayed by the damping.
    let kick = 0;
    for (let i = 0; i < 3; i++) kick = Math.max(kick, change(v0, await velocity()));
    console.log(`nudge: kick ${kick.toFixed(3)} m/s, drift ${drift.toFixed(3)} m/s`);
    // Read so, the kick was 0.27–0.81 m/s over ten runs (the flick itself: about 0.7 m/s on the
    // whole puppet), the drift 0.002–0.032 m/s; without a nudge both are the drift.
    expect(kick, 'the flick changes the chest velocity (m/s)').toBeGreaterThan(0.15);
    expect(kick).toBeGreaterThan(1.5 * drift);
    // Left at the default Settle this drift reached 0.34 m/s in one run, 2.5 s after the pause.
    expect(drift, 'with Settle at 1 the paused puppet is nearly still: the setting reaches the worker').toBeLessThan(0.1);
    await context.close();
  });
});

function colourDistance(a: number, b: number): number {
  const dr = ((a >> 16) & 255) - ((b >> 16) & 255);
  const dg = ((a >> 8) & 255) - ((b >> 8) & 255);
  const db = (a & 255) - (b & 255);
  return Math.sqrt(dr * dr + dg * dg + db * db);
}
