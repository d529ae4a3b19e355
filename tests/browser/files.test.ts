/**
 * Issue 4 in real headless Chromium: the demo dances on first open, a dropped .mid plays
 * and moves the puppet, a dropped PNG is explained while the current piece plays on.
 */
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Page } from 'playwright-core';
import { openApp, startHarness, waitFor, type Harness } from './harness.ts';
import { dropFile, dropFiles, motion, twoHandRun } from './page-helpers.ts';

type V3 = [number, number, number];
interface Diag {
  poses(): number;
  attach(name: string): V3 | null;
  pose(): number[] | null;
  messages(): string[];
  piece(): { name: string; notes: number } | null;
  playing(): boolean;
  position(): number;
}
declare const window: Window & { __ayatsuri: Diag };

let h: Harness;
beforeAll(async () => {
  h = await startHarness();
});
afterAll(async () => {
  await h?.close();
});


// Two hands: a right-hand run high up and left-hand single notes low down, 6 s long.
const scale = (): Uint8Array => twoHandRun(24, 0.25);

describe('files and the demo (issue 4)', () => {
  it('dances the built-in demo on first open, with no input at all', async () => {
    const { page, context, errors } = await openApp(h);
    await waitFor(page, () => window.__ayatsuri?.playing() === true && window.__ayatsuri.position() > 1, 60_000, 'demo playing');
    expect((await page.evaluate(() => window.__ayatsuri.piece()))!.name).toMatch(/demo/i);
    expect(await motion(page, 3000), 'the puppet dances').toBeGreaterThan(0.03);
    await waitFor(page, () => document.querySelector('.ay-piano [data-on="file"]') !== null, 10_000, 'the on-screen piano lights the playing notes');
    expect(errors).toEqual([]);
    await context.close();
  });

  it('plays a dropped .mid file and the puppet moves to it', async () => {
    const { page, context } = await openApp(h);
    await waitFor(page, () => window.__ayatsuri?.piece() !== null, 60_000, 'demo loaded');
    // A loop begun on the demo (A pressed, no B yet) is the demo's, not the next piece's.
    await page.locator('.tp-loop-a').click();
    await waitFor(page, () => /–…$/.test(document.querySelector('.tp-loop-label')?.textContent ?? ''), 5_000, 'A set');
    await dropFile(page, scale(), 'scale.mid', 'audio/midi');
    await waitFor(page, () => window.__ayatsuri.piece()?.name === 'scale.mid' && window.__ayatsuri.playing(), 20_000, 'dropped piece playing');
    await waitFor(page, () => document.querySelector('.tp-loop-label')?.textContent === '', 5_000, 'the half-set loop gone');
    expect(await page.locator('.tp-loop-off').isHidden()).toBe(true);
    // The file picker offers every kind of MIDI file the page opens, RIFF (.rmi) ones too.
    expect(await page.locator('.tp-file-input').getAttribute('accept')).toContain('.rmi');
    expect((await page.evaluate(() => window.__ayatsuri.piece()))!.notes).toBe(36);
    expect(await motion(page, 2500)).toBeGreaterThan(0.03);
    await context.close();
  });

  it('explains a dropped PNG and keeps the current piece playing', async () => {
    const { page, context } = await openApp(h);
    await waitFor(page, () => window.__ayatsuri?.playing() === true, 60_000, 'demo playing');
    const png = new Uint8Array([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0, 0, 0, 13, 0x49, 0x48, 0x44, 0x52, 0, 0, 0, 1, 0, 0, 0, 1, 8, 2, 0, 0, 0]);
    const before = await page.evaluate(() => window.__ayatsuri.piece()!.name);
    await dropFile(page, png, 'photo.png', 'image/png');
    await waitFor(page, () => window.__ayatsuri.messages().some((m) => m.includes('photo.png')), 10_000, 'message');
    const msg = (await page.evaluate(() => window.__ayatsuri.messages())).find((m) => m.includes('photo.png'))!;
    expect(msg).toMatch(/could not be opened/);
    expect(msg).toMatch(/PNG|not a MIDI/i);
    expect(msg, 'it says what happens to the piece playing').toMatch(/The current piece plays on\.$/);
    expect(await page.locator('#messages').innerText()).toContain('photo.png');
    expect(await page.evaluate(() => window.__ayatsuri.piece()!.name)).toBe(before);
    const p0 = await page.evaluate(() => window.__ayatsuri.position());
    await page.waitForTimeout(1000);
    expect(await page.evaluate(() => window.__ayatsuri.playing())).toBe(true);
    expect(await page.evaluate(() => window.__ayatsuri.position())).toBeGreaterThan(p0);
    // A photo and a piece dropped together: the piece is the one meant, and the page says that
    // only one was opened.
    await dropFiles(page, [
      { bytes: png, name: 'holiday.png', type: 'image/png' },
      { bytes: twoHandRun(8, 0.5), name: 'song.mid', type: 'audio/midi' },
    ]);
    await waitFor(page, () => window.__ayatsuri.piece()?.name === 'song.mid', 10_000, 'the .mid among the files opened');
    const said = await page.evaluate(() => window.__ayatsuri.messages());
    expect(said.some((m) => /2 files were dropped/.test(m) && m.includes('song.mid'))).toBe(true);
    expect(said.some((m) => m.includes('holiday.png')), 'the photo was not tried').toBe(false);
    await context.close();
  });

  it('names a too-big file’s real size, and plays the last file dropped though an earlier one takes longer to read', async () => {
    // A slow disk, at the File API: reading a file whose name starts with "slow-" takes 1.5 s.
    const slowReads = `(() => {
      const read = Blob.prototype.arrayBuffer;
      Blob.prototype.arrayBuffer = function () {
        const r = read.call(this);
        if (!(this instanceof File) || !this.name.startsWith('slow-')) return r;
        return new Promise((done) => setTimeout(() => { window.__slowReadDone = true; done(r); }, 1500));
      };
    })();`;
    const { page, context, errors } = await openApp(h, { initScript: slowReads });
    await waitFor(page, () => window.__ayatsuri?.playing() === true, 60_000, 'demo playing');
    // 20.5 MB, made in the page (not sent through the test's channel).
    await page.evaluate(() => {
      const dt = new DataTransfer();
      dt.items.add(new File([new Uint8Array(20.5 * 1048576)], 'huge.mid', { type: 'audio/midi' }));
      for (const kind of ['dragenter', 'dragover', 'drop']) document.body.dispatchEvent(new DragEvent(kind, { dataTransfer: dt, bubbles: true, cancelable: true }));
    });
    await waitFor(page, () => window.__ayatsuri.messages().some((m) => m.includes('huge.mid')), 10_000, 'the too-big message');
    const big = (await page.evaluate(() => window.__ayatsuri.messages())).find((m) => m.includes('huge.mid'))!;
    expect(big).toContain('is 20.5 MB: too big');
    expect(big).toContain('the limit is 16 MB');
    expect(await page.evaluate(() => window.__ayatsuri.piece()!.name)).toMatch(/demo/i);

    await dropFile(page, twoHandRun(16, 0.5), 'slow-first.mid');
    await dropFile(page, scale(), 'second.mid');
    await waitFor(page, () => window.__ayatsuri.piece()?.name === 'second.mid', 20_000, 'the second file playing');
    await waitFor(page, () => (window as unknown as { __slowReadDone?: boolean }).__slowReadDone === true, 10_000, 'the first file read');
    await page.evaluate(() => new Promise((r) => setTimeout(r, 200)));
    expect(await page.evaluate(() => window.__ayatsuri.piece()!.name), 'the last file dropped').toBe('second.mid');
    expect(errors).toEqual([]);
    await context.close();
  });

  it('hands over to live playing: a key press pauses the piece', async () => {
    const { page, context } = await openApp(h);
    await waitFor(page, () => window.__ayatsuri?.playing() === true, 60_000, 'demo playing');
    await page.keyboard.down('KeyA');
    await waitFor(page, () => window.__ayatsuri.playing() === false, 5_000, 'paused by live input');
    await page.keyboard.up('KeyA');
    await context.close();
  });

  it('on a phone keeps the piano samples in mono and at most 10 s long, a third of the memory', async () => {
    type Samples = { loaded: number; pcmBytes: number; largestSampleBytes: number; lowMemory: boolean };
    const samples = (page: Page) => page.evaluate(() => (window.__ayatsuri as unknown as { samples(): Samples }).samples());
    // Ten samples loaded, in the same order everywhere (the medium layer from middle C out).
    const tenLoaded = (page: Page) => waitFor(page, () => ((window.__ayatsuri as unknown as { samples(): Samples } | undefined)?.samples().loaded ?? 0) >= 10, 60_000, 'ten samples');
    const capBytes = 10 * 44_100 * 4; // 10 s of one 32-bit channel at the files' rate
    // Both pages say 8 GB, whatever this host has: the phone is told by its pointer and screen.
    const eightGb = "Object.defineProperty(Navigator.prototype, 'deviceMemory', { get: () => 8, configurable: true });";
    const phone = await openApp(h, { viewport: { width: 390, height: 740 }, mobile: true, initScript: eightGb });
    await tenLoaded(phone.page);
    const small = await samples(phone.page);
    expect(small.lowMemory).toBe(true);
    expect(small.largestSampleBytes, 'the largest sample on a phone').toBeLessThanOrEqual(capBytes);
    // The mono, shortened samples play: a tap on C4 (the sound starts with it) raises no error.
    const c4 = (await phone.page.locator('[data-note="60"]').boundingBox())!;
    await phone.page.mouse.click(c4.x + c4.width / 2, c4.y + c4.height * 0.8);
    await phone.page.waitForTimeout(800);
    expect(phone.errors).toEqual([]);
    await phone.context.close();
    const desk = await openApp(h, { initScript: eightGb });
    await tenLoaded(desk.page);
    const full = await samples(desk.page);
    expect(full.lowMemory).toBe(false);
    // As decoded: stereo, and the middle register rings for longer than 10 s.
    expect(full.pcmBytes / full.loaded, 'bytes per sample on a desktop').toBeGreaterThan(2 * capBytes);
    await desk.context.close();
  });
});
