/** Page-level helpers shared by the browser tests: a user's drop, and how much the puppet moves. */
import type { Page } from 'playwright-core';
import { writeMidi } from '../../src/midi/smf/index.ts';

declare const window: Window & { __ayatsuri: { attach(name: string): [number, number, number] | null } };

/** Largest movement of any hand or foot attachment point between readings over `ms`. */
export async function motion(page: Page, ms: number): Promise<number> {
  const names = ['handL', 'handR', 'footL', 'footR'];
  const read = () => page.evaluate((ns) => ns.map((n) => window.__ayatsuri.attach(n)!), names);
  let max = 0;
  let prev = await read();
  const until = Date.now() + ms;
  while (Date.now() < until) {
    await page.waitForTimeout(150);
    const cur = await read();
    for (let i = 0; i < cur.length; i++) max = Math.max(max, Math.hypot(cur[i][0] - prev[i][0], cur[i][1] - prev[i][1], cur[i][2] - prev[i][2]));
    prev = cur;
  }
  return max;
}

/** Drop a file on the page as a user would: dragenter, dragover, drop with a real DataTransfer. */
export async function dropFile(page: Page, bytes: Uint8Array, name: string, type = 'audio/midi'): Promise<void> {
  await dropFiles(page, [{ bytes, name, type }]);
}

/** Drop several files at once (a selection dragged from the desktop). */
export async function dropFiles(page: Page, files: readonly { bytes: Uint8Array; name: string; type: string }[]): Promise<void> {
  await page.evaluate(
    (list) => {
      const dt = new DataTransfer();
      for (const f of list) dt.items.add(new File([new Uint8Array(f.data)], f.name, { type: f.type }));
      for (const kind of ['dragenter', 'dragover', 'drop']) {
        document.body.dispatchEvent(new DragEvent(kind, { dataTransfer: dt, bubbles: true, cancelable: true }));
      }
    },
    files.map((f) => ({ data: Array.from(f.bytes), name: f.name, type: f.type })),
  );
}

/**
 * A two-hand .mid: `steps` right-hand notes running up an octave from C5, one every `step`
 * seconds and 0.8 step long, and a low left-hand note (1.6 steps long) on every other one,
 * on two tracks at 120 bpm.
 */
export function twoHandRun(steps: number, step: number): Uint8Array {
  const notes = [];
  for (let i = 0; i < steps; i++) {
    notes.push({ track: 0, channel: 0, pitch: 72 + (i % 12), velocity: 100, start: i * step, end: i * step + 0.8 * step });
    if (i % 2 === 0) notes.push({ track: 1, channel: 1, pitch: 36 + (i % 7), velocity: 90, start: i * step, end: i * step + 1.6 * step });
  }
  return writeMidi({ tracks: [{ name: 'Right hand' }, { name: 'Left hand' }], tempos: [{ time: 0, bpm: 120 }], notes });
}

/** Sets the Settle slider (the puppet's damping) through the settings panel, as a user would. */
export async function setSettle(page: Page, value: number): Promise<void> {
  await page.locator('#bar .settings summary').click();
  await page.locator('#set-settle').fill(String(value));
  await page.locator('#bar .settings summary').click();
}
