/**
 * Issue 3 in real headless Chromium: Web MIDI faked at navigator.requestMIDIAccess (and
 * nowhere deeper), the computer keyboard and the on-screen piano, all moving the puppet
 * through the real worker.
 */
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Page } from 'playwright-core';
import { openApp, startHarness, waitFor, type Harness } from './harness.ts';
import { setSettle } from './page-helpers.ts';
import { POSE_STRINGS_OFFSET } from '../../src/physics/layout.ts';

type V3 = [number, number, number];
interface Diag {
  poses(): number;
  frames(): number;
  attach(name: string): V3 | null;
  pose(): number[] | null;
  messages(): string[];
  stats(): { queued: number; dropped: number } | null;
  eventsSent(): number;
  latency(): { eventToPose: { p99: number; count: number }; eventToFrame: { p99: number; count: number } };
}
interface FakeMidi {
  plug(id: string, name: string): void;
  unplug(id: string): void;
  send(id: string, bytes: number[], timeStamp?: number): boolean;
}
declare const window: Window & { __ayatsuri: Diag; __fakeMidi: FakeMidi };

let h: Harness;
beforeAll(async () => {
  h = await startHarness(['--enable-precise-memory-info', '--js-flags=--expose-gc']);
});
afterAll(async () => {
  await h?.close();
});

const KBD = { id: 'kbd-1', name: 'Test Keys 61' };

/**
 * The page is up; the built-in demo (which dances on open) is paused with its button, and the
 * puppet hangs for 2.5 s. `settle`: first set the Settle setting to 1, so the puppet really
 * comes to rest in that time (at the default it swings on after the demo, τ ≈ 16 s).
 */
async function ready(page: Page, settle = false): Promise<void> {
  await waitFor(page, () => window.__ayatsuri?.poses() > 20 && (window.__ayatsuri as unknown as { playing(): boolean }).playing(), 60_000, 'poses and demo');
  if (settle) await setSettle(page, 1);
  await page.locator('.tp-play').click();
  await waitFor(page, () => !(window.__ayatsuri as unknown as { playing(): boolean }).playing(), 5_000, 'demo paused');
  await page.waitForTimeout(2500); // let the puppet settle on its strings
}

async function connect(page: Page, expectName?: string): Promise<void> {
  await page.locator('.ay-midi-connect').click();
  await waitFor(page, () => document.querySelector('.ay-midi')?.getAttribute('data-state') === 'connected' || document.querySelector('.ay-midi')?.getAttribute('data-state') === 'no-devices', 10_000, 'MIDI state');
  if (expectName !== undefined) expect(await page.locator('.ay-midi-status').innerText()).toContain(expectName);
}

const attach = (page: Page, name: string) => page.evaluate((n) => window.__ayatsuri.attach(n)!, name);
const highest = async (page: Page, a: string, b: string) => Math.max((await attach(page, a))[1], (await attach(page, b))[1]);
/**
 * The higher of two attachment points, averaged over `ms`: the puppet swings on its
 * strings for seconds after a move (its comic inertia), so single readings are noisy.
 */
async function meanHighest(page: Page, a: string, b: string, ms = 800): Promise<number> {
  let sum = 0;
  let n = 0;
  const until = Date.now() + ms;
  do {
    sum += await highest(page, a, b);
    n++;
    await page.waitForTimeout(100);
  } while (Date.now() < until);
  return sum / n;
}

describe('live play moves the puppet (issue 3)', () => {
  it('a high note lifts a hand, a low note lifts a foot, and a release lets them down', async () => {
    const { page, context, errors } = await openApp(h, { midi: { mode: 'grant', devices: [KBD] } });
    await ready(page);
    await connect(page, KBD.name);
    const hand0 = await meanHighest(page, 'handL', 'handR');
    const foot0 = await meanHighest(page, 'footL', 'footR');
    await page.evaluate((id) => window.__fakeMidi.send(id, [0x90, 88, 110]), KBD.id);
    await page.waitForTimeout(400);
    const hand1 = await meanHighest(page, 'handL', 'handR');
    expect(hand1 - hand0, 'a high note (E6) lifts a hand').toBeGreaterThan(0.1);
    await page.evaluate((id) => window.__fakeMidi.send(id, [0x80, 88, 64]), KBD.id);
    await page.waitForTimeout(2500);
    await page.evaluate((id) => window.__fakeMidi.send(id, [0x90, 31, 110]), KBD.id);
    await page.waitForTimeout(400);
    const foot1 = await meanHighest(page, 'footL', 'footR');
    expect(foot1 - foot0, 'a low note (G1) lifts a foot').toBeGreaterThan(0.08);
    await page.evaluate((id) => window.__fakeMidi.send(id, [0x90, 31, 0]), KBD.id); // velocity 0 = note-off
    await page.waitForTimeout(2000);
    const foot2 = await meanHighest(page, 'footL', 'footR', 1500);
    expect(foot2 - foot0, 'released: the foot comes back down').toBeLessThan(0.4 * (foot1 - foot0));
    expect(errors).toEqual([]);
    await context.close();
  });

  it('the note that takes over from the demo lifts a hand and keeps it up while held', async () => {
    const { page, context, errors } = await openApp(h, { midi: { mode: 'grant', devices: [KBD] } });
    await ready(page, true);
    await connect(page, KBD.name);
    const rest = await meanHighest(page, 'handL', 'handR');
    await page.locator('.tp-play').click(); // the demo dances again
    await waitFor(page, () => (window.__ayatsuri as unknown as { position(): number }).position() > 1, 10_000, 'demo playing again');
    // Played over the demo: the piece gives way, releasing every string it held, and the
    // note that made it give way must not go with them.
    await page.evaluate((id) => window.__fakeMidi.send(id, [0x90, 96, 120]), KBD.id); // C7, held
    await waitFor(page, () => !(window.__ayatsuri as unknown as { playing(): boolean }).playing(), 5_000, 'demo gave way');
    await page.waitForTimeout(1500); // the demo's strings let go; the held note's stays up
    const held = await meanHighest(page, 'handL', 'handR', 1200);
    expect(held - rest, 'the held C7 keeps a hand raised after the demo let go').toBeGreaterThan(0.15);
    await page.evaluate((id) => window.__fakeMidi.send(id, [0x80, 96, 64]), KBD.id);
    expect(errors).toEqual([]);
    await context.close();
  });

  it('an octave chord in the right hand spreads both arms far apart', async () => {
    const { page, context } = await openApp(h, { midi: { mode: 'grant', devices: [KBD] } });
    // At rest means at rest: one clean-clone run read the hands 0.31 m apart, still swinging
    // from the demo, and an octave's spread hardly showed beside it.
    await ready(page, true);
    await connect(page);
    /**
     * Widest horizontal distance between the hands over 1.2 s: the arms swing in and out
     * around the pose the strings hold, and the widest reach shows the spread most clearly.
     */
    const gap = async () => {
      let widest = 0;
      const until = Date.now() + 1200;
      do {
        const l = await attach(page, 'handL');
        const r = await attach(page, 'handR');
        widest = Math.max(widest, Math.hypot(l[0] - r[0], l[2] - r[2]));
        await page.waitForTimeout(60);
      } while (Date.now() < until);
      return widest;
    };
    const third = async (lo: number, hi: number) => {
      await page.evaluate(([id, a, b]) => {
        window.__fakeMidi.send(id as string, [0x90, a as number, 100]);
        window.__fakeMidi.send(id as string, [0x90, b as number, 100]);
      }, [KBD.id, lo, hi]);
      await page.waitForTimeout(500);
      const g = await gap();
      await page.evaluate(([id, a, b]) => {
        window.__fakeMidi.send(id as string, [0x80, a as number, 64]);
        window.__fakeMidi.send(id as string, [0x80, b as number, 64]);
      }, [KBD.id, lo, hi]);
      await page.waitForTimeout(2500);
      return g;
    };
    const rest = await gap();
    // High in the right part, far from anything the demo's left hand played, so the hand
    // tracker gives both notes of each chord to the right hand whatever it heard before.
    const narrow = await third(79, 81); // a major second
    const octave = await third(79, 91); // §4.3.4: one octave opens to 180°
    const seen = `rest ${rest.toFixed(3)}, second ${narrow.toFixed(3)}, octave ${octave.toFixed(3)} m`;
    console.log(seen);
    expect(octave - rest, seen).toBeGreaterThan(0.12);
    expect(octave, seen).toBeGreaterThan(narrow + 0.05);
    await context.close();
  });

  it('picks up a keyboard plugged in later, and unplugging it mid-note lets the strings return', async () => {
    const { page, context } = await openApp(h, { midi: { mode: 'grant', devices: [] } });
    await ready(page);
    await connect(page);
    expect(await page.locator('.ay-midi').getAttribute('data-state')).toBe('no-devices');
    await page.evaluate((d) => window.__fakeMidi.plug(d.id, d.name), KBD);
    await waitFor(page, () => document.querySelector('.ay-midi')?.getAttribute('data-state') === 'connected', 10_000, 'hot plug');
    expect(await page.locator('.ay-midi-status').innerText()).toContain(KBD.name);
    const hand0 = await meanHighest(page, 'handL', 'handR');
    expect(await page.evaluate((id) => window.__fakeMidi.send(id, [0x90, 91, 120]), KBD.id)).toBe(true);
    await page.waitForTimeout(400);
    const hand1 = await meanHighest(page, 'handL', 'handR');
    expect(hand1 - hand0).toBeGreaterThan(0.1);
    await page.evaluate((id) => window.__fakeMidi.unplug(id), KBD.id);
    await page.waitForTimeout(2000);
    const hand2 = await meanHighest(page, 'handL', 'handR', 1500);
    expect(hand2 - hand0, 'strings returned after unplug').toBeLessThan(0.4 * (hand1 - hand0));
    const msgs = await page.evaluate(() => window.__ayatsuri.messages());
    expect(msgs.some((m) => /disconnected/i.test(m) && m.includes(KBD.name))).toBe(true);
    await context.close();
  });

  it('the computer keys, the on-screen piano and a MIDI keyboard share keys and pedal: one lets go, the others still hold', async () => {
    const { page, context, errors } = await openApp(h, { midi: { mode: 'grant', devices: [KBD] } });
    await ready(page, true);
    await connect(page, KBD.name);
    const send = (bytes: number[]) => page.evaluate(([id, b]) => window.__fakeMidi.send(id as string, b as number[]), [KBD.id, bytes] as const);
    // How far the mapping pulls a string above where it hangs (its top: the dance's own target, no swing).
    const rest = (await page.evaluate(() => window.__ayatsuri.pose()))!;
    const lift = (names: readonly number[]) =>
      page.evaluate(([r, off, idx]) => {
        const p = window.__ayatsuri.pose()!;
        let m = -Infinity;
        for (const i of idx as number[]) m = Math.max(m, p[(off as number) + i * 6 + 1] - (r as number[])[(off as number) + i * 6 + 1]);
        return m;
      }, [rest, POSE_STRINGS_OFFSET, names] as const);
    const HANDS = [1, 2];
    const FEET = [3, 4];
    const up = async (names: readonly number[], label: string): Promise<void> => {
      const until = Date.now() + 10_000;
      while ((await lift(names)) < 0.05) {
        if (Date.now() > until) throw new Error(`timed out waiting for ${label}`);
        await page.waitForTimeout(100);
      }
    };

    // K (C5) held, the on-screen C5 tapped: the hand stays up until K lets go.
    await page.keyboard.down('KeyK');
    await up(HANDS, 'K to lift a hand');
    const c5 = page.locator('[data-note="72"]');
    const box = (await c5.boundingBox())!;
    await page.mouse.move(box.x + box.width / 2, box.y + box.height * 0.9);
    await page.mouse.down();
    await page.waitForTimeout(300);
    await page.mouse.up();
    await page.waitForTimeout(1500);
    expect(await lift(HANDS), 'K still holds C5 after the screen let it go').toBeGreaterThan(0.05);
    expect(await c5.getAttribute('data-on'), 'and C5 is lit').not.toBeNull();
    await page.keyboard.up('KeyK');
    await waitFor(page, () => document.querySelector('[data-note="72"]')?.getAttribute('data-on') === null, 5_000, 'C5 dark');

    // The MIDI pedal holds D2; Shift tapped on the computer keyboard does not lift it.
    await send([0xb0, 64, 127]);
    await send([0x90, 38, 100]);
    await up(FEET, 'D2 to lift a foot');
    await send([0x80, 38, 64]);
    await page.keyboard.down('Shift');
    await page.keyboard.up('Shift');
    await page.waitForTimeout(1500);
    expect(await lift(FEET), 'the MIDI pedal still holds D2').toBeGreaterThan(0.05);
    await send([0xb0, 64, 0]);

    // The computer keys hold a chord; a panic from the MIDI keyboard ends only its own notes.
    await page.keyboard.down('KeyK');
    await page.keyboard.down('Semicolon');
    await up(HANDS, 'the chord to lift the hands');
    await send([0xb0, 123, 0]);
    await page.waitForTimeout(1500);
    expect(await lift(HANDS), 'the computer keys still hold their chord').toBeGreaterThan(0.05);
    await page.keyboard.up('KeyK');
    await page.keyboard.up('Semicolon');

    // A note let go on the screen while Shift holds the pedal shows as held by the pedal.
    await page.keyboard.down('Shift');
    await page.mouse.move(box.x + box.width / 2, box.y + box.height * 0.9);
    await page.mouse.down();
    await page.mouse.up();
    await waitFor(page, () => document.querySelector('[data-note="72"]')?.getAttribute('data-on') !== null, 5_000, 'C5 shown');
    expect(await c5.getAttribute('data-on'), 'held by the pedal').toMatch(/pedal/);
    await page.keyboard.up('Shift');
    await waitFor(page, () => document.querySelector('[data-note="72"]')?.getAttribute('data-on') === null, 5_000, 'C5 dark when Shift lifts');
    expect(errors).toEqual([]);
    await context.close();
  });

  it('Space plays and pauses the piece while the computer keys hold a chord, which keeps sounding and dancing', async () => {
    const { page, context, errors } = await openApp(h);
    await ready(page, true);
    type Voices = { voices(): { live: number; piece: number }; playing(): boolean };
    const voices = () => page.evaluate(() => (window.__ayatsuri as unknown as Voices).voices());
    const rest = (await page.evaluate(() => window.__ayatsuri.pose()))!;
    const handLift = () =>
      page.evaluate(([r, off]) => {
        const p = window.__ayatsuri.pose()!;
        const o = off as number;
        return Math.max(p[o + 6 + 1] - (r as number[])[o + 6 + 1], p[o + 12 + 1] - (r as number[])[o + 12 + 1]);
      }, [rest, POSE_STRINGS_OFFSET] as const);
    await page.keyboard.down('KeyK'); // C5
    await page.keyboard.down('Semicolon'); // E5
    await waitFor(page, () => (window.__ayatsuri as unknown as Voices).voices().live >= 2, 10_000, 'the chord sounding');
    await page.keyboard.press('Space');
    await waitFor(page, () => (window.__ayatsuri as unknown as Voices).playing(), 10_000, 'the piece playing');
    await waitFor(page, () => (window.__ayatsuri as unknown as Voices).voices().piece > 0, 10_000, 'the piece sounding');
    await page.keyboard.press('Space');
    await waitFor(page, () => !(window.__ayatsuri as unknown as Voices).playing(), 10_000, 'the piece paused');
    await page.waitForTimeout(1500);
    expect((await voices()).live, 'the chord still sounds').toBeGreaterThanOrEqual(2);
    expect(await handLift(), 'and still holds a hand up').toBeGreaterThan(0.05);
    await page.keyboard.up('KeyK');
    await page.keyboard.up('Semicolon');
    expect(errors).toEqual([]);
    await context.close();
  });

  it('with one of two keyboards picked, says so when it is plugged back in and the other stops being heard', async () => {
    const KBD2 = { id: 'kbd-2', name: 'Second Keys 88' };
    const { page, context, errors } = await openApp(h, { midi: { mode: 'grant', devices: [KBD, KBD2] } });
    await ready(page);
    await connect(page);
    await page.selectOption('.ay-midi-select', KBD.id);
    await page.evaluate((id) => window.__fakeMidi.unplug(id), KBD.id);
    await waitFor(page, () => window.__ayatsuri.messages().some((m) => m.startsWith('MIDI keyboard disconnected')), 10_000, 'the unplug said');
    await page.evaluate((d) => window.__fakeMidi.plug(d.id, d.name), KBD);
    await page.waitForFunction((name) => window.__ayatsuri.messages().some((m) => m.includes(`Listening to ${name} only again`)), KBD.name, { timeout: 10_000 });
    // And it is so: the second keyboard's notes no longer reach the dance.
    const sent = await page.evaluate(() => window.__ayatsuri.eventsSent());
    await page.evaluate((id) => window.__fakeMidi.send(id, [0x90, 72, 100]), KBD2.id);
    await page.waitForTimeout(300);
    expect(await page.evaluate(() => window.__ayatsuri.eventsSent())).toBe(sent);
    expect(errors).toEqual([]);
    await context.close();
  });

  it('the computer keyboard and a click on the on-screen piano move the puppet too', async () => {
    const { page, context } = await openApp(h);
    await ready(page);
    const hand0 = await meanHighest(page, 'handL', 'handR');
    const status = page.locator('.ay-piano-status');
    expect(await status.isVisible(), 'no keyboard status before the keys are used').toBe(false);
    await page.keyboard.down('Shift');
    await page.keyboard.up('Shift');
    expect(await status.isVisible(), 'nor for Shift alone (Shift-Tab, a Shift-click)').toBe(false);
    // The digit of the loudness already set changes nothing, but the player asked: show it.
    await page.keyboard.press('Digit7');
    expect(await status.innerText()).toBe('Loudness 7 of 9');
    await page.keyboard.down('KeyK'); // K = C5 on the default octave
    await page.waitForTimeout(400);
    expect((await meanHighest(page, 'handL', 'handR')) - hand0, 'computer key K lifts a hand').toBeGreaterThan(0.08);
    await page.keyboard.up('KeyK');
    // The piano shows the keyboard's loudness and pedal from then on.
    expect(await status.innerText()).toBe('Loudness 7 of 9');
    await page.keyboard.press('Digit9');
    await page.keyboard.down('Shift');
    expect(await status.innerText()).toBe('Loudness 9 of 9 · Pedal down');
    await page.keyboard.up('Shift');
    expect(await status.innerText()).toBe('Loudness 9 of 9');
    await page.waitForTimeout(2500);
    const foot0 = await meanHighest(page, 'footL', 'footR');
    const key = page.locator('[data-note="36"]');
    const box = await key.boundingBox();
    expect(box).not.toBeNull();
    await page.mouse.move(box!.x + box!.width / 2, box!.y + box!.height * 0.9);
    await page.mouse.down();
    await page.waitForTimeout(400);
    expect((await meanHighest(page, 'footL', 'footR')) - foot0, 'on-screen C2 lifts a foot').toBeGreaterThan(0.06);
    expect(await key.getAttribute('data-on')).not.toBeNull();
    await page.mouse.up();
    await context.close();
  });

  it('on a phone held upright, the on-screen piano shows its four octaves in two rows of wider keys, and both rows play', async () => {
    const { page, context, errors } = await openApp(h, { viewport: { width: 390, height: 740 } });
    await ready(page);
    expect(await page.locator('.ay-piano').getAttribute('data-rows')).toBe('2');
    expect(await page.locator('.ay-piano').getAttribute('aria-label')).toBe('On-screen piano, C2 to C6, in 2 rows');
    const c4 = (await page.locator('[data-note="60"]').boundingBox())!;
    const c2 = (await page.locator('[data-note="36"]').boundingBox())!;
    // In one row the 29 white keys would be 13 px wide here.
    expect(c4.width, 'a white key of the upper row').toBeGreaterThan(24);
    expect(c2.width, 'a white key of the lower row').toBeGreaterThan(24);
    expect(c4.y + c4.height, 'C4 starts the upper row').toBeLessThanOrEqual(c2.y + 1);
    const rowHeights = await page.locator('.ay-piano-row').evaluateAll((rows) => rows.map((r) => r.getBoundingClientRect().height));
    expect(rowHeights.length).toBe(2);
    expect(Math.abs(rowHeights[0] - rowHeights[1]), 'rows of equal height, as the hit test assumes').toBeLessThan(1);
    // The split (C4 by default, §4.1.2) falls between the rows: its marker stands at the left
    // edge of the upper row, its tag turned inward. (With Follow the hands off: followed, the
    // marker moves with the demo's last notes before the pause, as it should, and the place
    // checked here would depend on where the pause fell.)
    await page.locator('#bar .bar-more').click();
    await page.locator('#bar .settings summary').click();
    await page.locator('#set-follow').setChecked(false);
    await page.locator('#bar .settings summary').click();
    await page.locator('#bar .bar-more').click();
    await page.waitForFunction(() => document.querySelector<HTMLElement>('.ay-piano-split')?.style.left === '0%', undefined, { timeout: 5_000 }).catch(() => {});
    const split = await page.evaluate(() => {
      const m = document.querySelector<HTMLElement>('.ay-piano-split')!;
      return { hidden: m.hidden, inUpperRow: m.parentElement === document.querySelector('.ay-piano-row'), left: m.style.left, atStart: m.classList.contains('at-row-start') };
    });
    expect(split).toEqual({ hidden: false, inUpperRow: true, left: '0%', atStart: true });
    // A press near the front of C5 (upper row) and of C2 (lower row): each lights its own key
    // and goes to the dance.
    for (const note of [72, 36]) {
      const key = page.locator(`[data-note="${note}"]`);
      const box = (await key.boundingBox())!;
      const sent = await page.evaluate(() => window.__ayatsuri.eventsSent());
      await page.mouse.move(box.x + box.width / 2, box.y + box.height * 0.85);
      await page.mouse.down();
      await page.waitForFunction((n) => document.querySelector(`[data-note="${n}"]`)?.getAttribute('data-on') === 'live', note, { timeout: 5_000 });
      await page.waitForFunction((before) => window.__ayatsuri.eventsSent() > before, sent, { timeout: 5_000 });
      expect(await page.locator('.ay-key[data-on]').count(), `only key ${note} is lit`).toBe(1);
      await page.mouse.up();
      await waitFor(page, () => document.querySelector('.ay-key[data-on]') === null, 5_000, 'released');
    }
    // A wider window goes back to one row.
    await page.setViewportSize({ width: 1000, height: 700 });
    await page.waitForFunction(() => document.querySelector('.ay-piano')?.getAttribute('data-rows') === '1', null, { timeout: 10_000 });
    expect(errors).toEqual([]);
    await context.close();
  });

  it('after a pick with the mouse in a drop-down, the space bar and the computer keys play again; Escape closes Settings', async () => {
    const { page, context, errors } = await openApp(h);
    await ready(page);
    type More = { playing(): boolean; settings(): { build: string } };
    await page.locator('#bar .settings summary').click();
    await page.locator('#set-build').click();
    await page.selectOption('#set-build', 'male');
    await waitFor(page, () => (window.__ayatsuri as unknown as { settings(): { build: string } }).settings().build === 'male', 10_000, 'the male build chosen');
    // A list that kept the focus would open on the space bar, and jump to "Female" on F.
    await page.keyboard.press('Space');
    await waitFor(page, () => (window.__ayatsuri as unknown as { playing(): boolean }).playing(), 5_000, 'the space bar plays the demo');
    const sent = await page.evaluate(() => window.__ayatsuri.eventsSent());
    await page.keyboard.down('KeyF');
    await page.waitForFunction((before) => window.__ayatsuri.eventsSent() > before, sent, { timeout: 5_000 });
    await page.keyboard.up('KeyF');
    expect(await page.evaluate(() => (window.__ayatsuri as unknown as More).settings().build), 'F played a note, and left the build alone').toBe('male');
    expect(await page.evaluate(() => document.activeElement?.tagName)).not.toBe('SELECT');
    // Escape, from a control inside the open panel, closes it and gives the focus to its summary.
    const open = () => page.evaluate(() => (document.querySelector('#bar .settings') as HTMLDetailsElement).open);
    expect(await open()).toBe(true);
    // A screen reader reads the split as a note, and hears whether Stats is on.
    expect(await page.locator('#set-split').getAttribute('aria-valuetext')).toMatch(/^[A-G][♯#]?\d$/);
    expect(await page.locator('#toggle-stats').getAttribute('aria-pressed')).toBe('false');
    await page.locator('#toggle-stats').click();
    expect(await page.locator('#toggle-stats').getAttribute('aria-pressed')).toBe('true');
    await page.keyboard.press('Backquote');
    expect(await page.locator('#toggle-stats').getAttribute('aria-pressed'), 'the ` key too').toBe('false');
    // On a German keyboard the same key is a dead key (^): key 'Dead', code 'Backquote'.
    await page.evaluate(() => window.dispatchEvent(new KeyboardEvent('keydown', { key: 'Dead', code: 'Backquote', bubbles: true })));
    expect(await page.locator('#toggle-stats').getAttribute('aria-pressed'), 'that key where ` is a dead key').toBe('true');
    // A Japanese keyboard's 半角/全角 key sits there too; it switches the input mode, not the stats.
    await page.evaluate(() => window.dispatchEvent(new KeyboardEvent('keydown', { key: 'Zenkaku', code: 'Backquote', bubbles: true })));
    expect(await page.locator('#toggle-stats').getAttribute('aria-pressed'), 'not the 半角/全角 key').toBe('true');
    await page.keyboard.press('Backquote');
    await page.locator('#set-stiffness').focus();
    await page.keyboard.press('ArrowRight');
    const stiff = await page.locator('#set-stiffness').inputValue();
    expect(await page.locator('#set-stiffness').getAttribute('aria-valuetext'), 'a 0–1 slider reads as a percentage').toBe(`${Math.round(Number(stiff) * 100)} %`);
    await page.keyboard.press('Escape');
    expect(await open(), 'Escape closed Settings').toBe(false);
    expect(await page.evaluate(() => document.activeElement?.tagName)).toBe('SUMMARY');
    expect(errors).toEqual([]);
    await context.close();
  });

  it('after a click on a button, the space bar plays and pauses instead of pressing the button again', async () => {
    const { page, context, errors } = await openApp(h);
    await ready(page);
    type More = { playing(): boolean };
    const playing = () => page.evaluate(() => (window.__ayatsuri as unknown as More).playing());
    const statsShown = () => page.locator('#stats').isVisible();
    await page.locator('#toggle-stats').click();
    expect(await statsShown(), 'the click showed the stats').toBe(true);
    await page.keyboard.press('Space');
    await waitFor(page, () => (window.__ayatsuri as unknown as More).playing(), 5_000, 'the space bar plays the demo');
    expect(await statsShown(), 'and the stats stay up').toBe(true);
    // The loop buttons, clicked while it plays: Space pauses, and B stays where it was set.
    await page.locator('.tp-loop-a').click();
    await page.waitForTimeout(1500);
    await page.locator('.tp-loop-b').click();
    const loop = await page.locator('.tp-loop-label').innerText();
    await page.keyboard.press('Space');
    await waitFor(page, () => !(window.__ayatsuri as unknown as More).playing(), 5_000, 'the space bar pauses');
    expect(await page.locator('.tp-loop-label').innerText(), 'Space did not set B again').toBe(loop);
    // A keyboard user's button keeps the focus: Space presses it, as everywhere.
    await page.locator('#toggle-stats').focus();
    await page.keyboard.press('Space');
    await waitFor(page, () => document.getElementById('stats')?.hidden === true, 5_000, 'Space on the focused Stats button hides the stats');
    expect(await playing(), 'and leaves the playback alone').toBe(false);
    expect(errors).toEqual([]);
    await context.close();
  });

  it('remembers the settings, the keyboard and the MIDI keyboard across a reload', async () => {
    const KBD2 = { id: 'kbd-2', name: 'Second Keys 88' };
    const { page, context, errors } = await openApp(h, { midi: { mode: 'grant', devices: [KBD, KBD2] } });
    await context.grantPermissions(['midi'], { origin: new URL(h.url).origin });
    type More = { settings(): { build: string; stiffness: number } };
    await ready(page);
    await page.locator('#bar .settings summary').click();
    await page.selectOption('#set-build', 'male');
    await page.locator('#set-stiffness').fill('1');
    await page.locator('#bar .settings summary').click();
    await page.keyboard.press('KeyX'); // an octave up: A plays C5
    await page.keyboard.press('Digit3');
    await connect(page);
    await page.selectOption('.ay-midi-select', KBD2.id);
    await page.reload();
    await waitFor(page, () => window.__ayatsuri?.poses() > 5, 60_000, 'poses after the reload');
    const s = await page.evaluate(() => (window.__ayatsuri as unknown as More).settings());
    expect(s.build).toBe('male');
    expect(s.stiffness).toBe(1);
    // Connected again without a click (the page has MIDI already), on the input picked.
    await waitFor(page, () => document.querySelector('.ay-midi')?.getAttribute('data-state') === 'connected', 10_000, 'MIDI connected again');
    expect(await page.locator('.ay-midi-select').inputValue()).toBe(KBD2.id);
    await page.keyboard.down('KeyA');
    await waitFor(page, () => document.querySelector('[data-note="72"]')?.hasAttribute('data-on') === true, 5_000, 'A plays C5, an octave up');
    await page.keyboard.up('KeyA');
    expect(await page.locator('.ay-piano-status').innerText()).toBe('Loudness 3 of 9');
    expect(errors).toEqual([]);
    await context.close();
  });

  it('a MIDI keyboard without speakers gets the piano sound when the player ticks Sound, and keeps it after a reload; Connect from the keyboard keeps the focus near', async () => {
    const { page, context, errors } = await openApp(h, { midi: { mode: 'grant', devices: [KBD] } });
    await context.grantPermissions(['midi'], { origin: new URL(h.url).origin });
    await ready(page); // its click on the play button is the gesture that lets sound start
    // Sounds are counted where they begin, at the Web Audio API (samples and synth alike).
    const countStarts = () =>
      page.evaluate(() => {
        const w = window as unknown as { __starts?: number };
        if (w.__starts !== undefined) return;
        w.__starts = 0;
        // A buffer source has a start of its own (with an offset); oscillators inherit theirs.
        for (const proto of [AudioBufferSourceNode.prototype, AudioScheduledSourceNode.prototype]) {
          const start = proto.start;
          proto.start = function (this: AudioScheduledSourceNode, ...a: unknown[]): void {
            w.__starts = (w.__starts ?? 0) + 1;
            Reflect.apply(start, this, a);
          };
        }
      });
    const starts = () => page.evaluate(() => (window as unknown as { __starts: number }).__starts);
    await countStarts();
    // Connected from the keyboard: the button goes away, and the focus goes to the status line
    // beside it (not back to the top of the page).
    await page.locator('.ay-midi-connect').focus();
    await page.keyboard.press('Enter');
    await waitFor(page, () => document.querySelector('.ay-midi')?.getAttribute('data-state') === 'connected', 10_000, 'MIDI connected');
    expect(await page.evaluate(() => document.activeElement?.className)).toBe('ay-midi-status');
    expect(await page.locator('.ay-midi-status').innerText()).toContain(KBD.name);
    const box = page.locator('#midi-sound');
    expect(await box.isVisible(), 'Sound shows beside the MIDI status once connected').toBe(true);
    expect(await box.isChecked(), 'off by default: a digital piano makes its own sound').toBe(false);
    const msgs = await page.evaluate(() => window.__ayatsuri.messages());
    expect(msgs.some((m) => m.includes('tick Sound')), 'the first connection says how to get sound').toBe(true);

    const strike = async (note: number) => {
      await page.evaluate((n) => window.__fakeMidi.send('kbd-1', [0x90, n, 100]), note);
      await page.waitForFunction((n) => document.querySelector(`[data-note="${n}"]`)?.hasAttribute('data-on') === true, note, { timeout: 5_000 });
      await page.waitForTimeout(300);
      await page.evaluate((n) => window.__fakeMidi.send('kbd-1', [0x80, n, 64]), note);
    };
    await strike(60);
    expect(await starts(), 'with Sound off a MIDI note makes no sound of ours').toBe(0);
    await box.click();
    await strike(64);
    expect(await starts(), 'with Sound on it does').toBeGreaterThan(0);

    await page.reload();
    await waitFor(page, () => document.querySelector('.ay-midi')?.getAttribute('data-state') === 'connected', 30_000, 'MIDI connected again');
    expect(await page.locator('#midi-sound').isChecked(), 'the choice is remembered').toBe(true);
    expect(await page.evaluate(() => window.__ayatsuri.messages().some((m) => m.includes('tick Sound'))), 'and the hint is not repeated').toBe(false);
    expect(errors).toEqual([]);
    await context.close();
  });

  it('with Follow the hands on, the split marker moves with a left hand played above middle C', async () => {
    const { page, context, errors } = await openApp(h, { midi: { mode: 'grant', devices: [KBD] } });
    await ready(page);
    await connect(page, KBD.name);
    const marker = page.locator('.ay-piano-split');
    expect(await marker.getAttribute('title')).toMatch(/^Split at C4/);
    // The left hand around E4–A4 (62–69), the right hand two octaves up, for a few seconds.
    for (let i = 0; i < 16; i++) {
      const left = [62, 65, 69, 65][i % 4];
      const right = [86, 91, 88, 93][i % 4];
      await page.evaluate(([id, l, r]) => {
        window.__fakeMidi.send(id as string, [0x90, l as number, 80]);
        window.__fakeMidi.send(id as string, [0x90, r as number, 80]);
      }, [KBD.id, left, right] as const);
      await page.waitForTimeout(250);
      await page.evaluate(([id, l, r]) => {
        window.__fakeMidi.send(id as string, [0x80, l as number, 64]);
        window.__fakeMidi.send(id as string, [0x80, r as number, 64]);
      }, [KBD.id, left, right] as const);
    }
    // Once the passage ends, the dance gives E4 and above, up to where the right hand played,
    // to the left hand (mapping.md, the hand tracker): the marker says so, dashed (tracked).
    const between = ['F4', 'F♯4', 'G4', 'G♯4', 'A4', 'A♯4', 'B4', 'C5', 'C♯5', 'D5', 'D♯5', 'E5', 'F5', 'F♯5', 'G5', 'G♯5', 'A5', 'A♯5', 'B5', 'C6'];
    await page
      .waitForFunction((names) => names.includes(/^Split at (\S+):/.exec(document.querySelector('.ay-piano-split')?.getAttribute('title') ?? '')?.[1] ?? ''), between, { timeout: 10_000, polling: 100 })
      .catch(async (e: unknown) => {
        throw new Error(`the marker did not move between the hands (${String(e)}); it reads ${await marker.getAttribute('title')}`);
      });
    expect(await marker.getAttribute('class')).toContain('is-tracked');
    // Another setting changed meanwhile leaves the marker on the split the dance uses (tracked),
    // not the fixed setting drawn solid.
    await page.locator('#bar .settings summary').click();
    await page.locator('#set-stiffness').fill('0.9');
    await page.waitForTimeout(100);
    expect(await marker.getAttribute('class'), 'still the tracked split').toContain('is-tracked');
    expect(errors).toEqual([]);
    await context.close();
  });

  it('in a browser without Web MIDI says so from the start, with no Connect button to press', async () => {
    const { page, context, errors } = await openApp(h, { midi: { mode: 'unsupported', devices: [] } });
    await waitFor(page, () => window.__ayatsuri?.poses() > 5, 60_000, 'poses');
    expect(await page.locator('.ay-midi').getAttribute('data-state')).toBe('unsupported');
    expect(await page.locator('.ay-midi-status').innerText()).toMatch(/no Web MIDI/);
    expect(await page.locator('.ay-midi-connect').isVisible(), 'nothing to connect').toBe(false);
    expect(errors).toEqual([]);
    await context.close();
  });

  it('does not play notes while typing in a form field', async () => {
    const { page, context } = await openApp(h);
    await ready(page);
    await page.evaluate(() => {
      const i = document.createElement('input');
      i.id = 'typing';
      document.body.append(i);
    });
    await page.locator('#typing').focus();
    const sent0 = await page.evaluate(() => window.__ayatsuri.eventsSent());
    await page.keyboard.type('asdfghjk');
    await page.waitForTimeout(200);
    expect(await page.evaluate(() => window.__ayatsuri.eventsSent())).toBe(sent0);
    await context.close();
  });

  it('survives a flood of 2,000 MIDI messages a second for 10 s: responsive, bounded, flat memory, finite', async () => {
    const { page, context } = await openApp(h, { midi: { mode: 'grant', devices: [KBD] } });
    await ready(page);
    await connect(page);
    const heap = () => page.evaluate(() => {
      (globalThis as { gc?: () => void }).gc?.();
      return (performance as unknown as { memory: { usedJSHeapSize: number } }).memory.usedJSHeapSize;
    });
    // Warm up for a second so one-time allocations are not counted as growth.
    const flood = (seconds: number) =>
      page.evaluate(
        ([id, secs]) =>
          new Promise<number>((resolve) => {
            let sent = 0;
            let i = 0;
            const start = performance.now();
            const timer = setInterval(() => {
              const due = Math.min(2000 * secs, Math.floor(((performance.now() - start) / 1000) * 2000));
              while (sent < due) {
                const note = 36 + (i++ % 60);
                window.__fakeMidi.send(id as string, sent % 2 === 0 ? [0x90, note, 1 + (i % 127)] : [0x80, note, 64]);
                sent++;
              }
              if (sent >= 2000 * (secs as number)) {
                clearInterval(timer);
                resolve(sent);
              }
            }, 5);
          }),
        [KBD.id, seconds] as const,
      );
    // The piano samples decode in the background (hundreds of MB of PCM): measure after.
    await waitFor(page, () => {
      const p = (window.__ayatsuri as unknown as { samples(): { loaded: number; failed: number; total: number } }).samples();
      return p.loaded + p.failed >= p.total;
    }, 90_000, 'samples loaded');
    await flood(1);
    await page.waitForTimeout(500);
    const heap0 = await heap();
    const frames0 = await page.evaluate(() => window.__ayatsuri.frames());
    const floodDone = flood(10);
    // While flooding, the page answers quickly.
    let worstRoundTrip = 0;
    for (let k = 0; k < 8; k++) {
      await page.waitForTimeout(1000);
      const t0 = Date.now();
      await page.evaluate(() => 1);
      worstRoundTrip = Math.max(worstRoundTrip, Date.now() - t0);
    }
    expect(await floodDone).toBe(20_000);
    await page.waitForTimeout(1000);
    const heap1 = await heap();
    const stats = await page.evaluate(() => window.__ayatsuri.stats());
    expect(worstRoundTrip, 'page stays responsive').toBeLessThan(500);
    expect(await page.evaluate(() => window.__ayatsuri.frames())).toBeGreaterThan(frames0 + 10);
    expect(stats).not.toBeNull();
    expect(stats!.queued, 'event queue bounded').toBeLessThan(64);
    expect(heap1 - heap0, 'memory flat (< 4 MB growth)').toBeLessThan(4 * 1024 * 1024);
    const pose = await page.evaluate(() => window.__ayatsuri.pose());
    expect(pose!.every((v) => Number.isFinite(v))).toBe(true);
    // 1,000 note-ons a second is past the guard's 600: the stats overlay says how many it
    // dropped (the worker's own queue dropped none).
    await page.locator('#toggle-stats').click();
    await waitFor(page, () => /dropped by the flood guard [1-9]/.test(document.getElementById('stats')?.textContent ?? ''), 5_000, 'the flood guard’s count in the stats');
    expect(await page.locator('#stats').innerText()).toMatch(/MIDI received \d+ · dropped by the flood guard \d+/);
    await context.close();
  });
});
