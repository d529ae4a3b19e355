/**
 * Real headless Chromium against the app as built (`dist/`), served by vite's
 * programmatic preview server on 127.0.0.1, port 0, inside the test process.
 */
import { existsSync } from 'node:fs';
import { resolve } from 'node:path';
import { chromium, type Browser, type BrowserContext, type Page } from 'playwright-core';
import { preview, type PreviewServer } from 'vite';
import { installFakeMidi, type FakeMidiMode } from './fake-midi.ts';

export const CHROMIUM = process.env.CHROMIUM_PATH ?? '/usr/bin/chromium';

export const CHROMIUM_ARGS = [
  '--headless',
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--use-angle=swiftshader',
  '--enable-unsafe-swiftshader',
  '--autoplay-policy=no-user-gesture-required',
];

export interface Harness {
  readonly url: string;
  readonly browser: Browser;
  close(): Promise<void>;
}

export async function startHarness(extraArgs: string[] = []): Promise<Harness> {
  const root = resolve(import.meta.dirname, '../..');
  if (!existsSync(resolve(root, 'dist/index.html'))) {
    throw new Error('dist/ is missing: browser tests run against the built app (npm test builds it first)');
  }
  if (!existsSync(CHROMIUM)) throw new Error(`Chromium not found at ${CHROMIUM} (apt-get install -y chromium)`);
  const server: PreviewServer = await preview({
    root,
    logLevel: 'silent',
    preview: { host: '127.0.0.1', port: 0, strictPort: false, open: false },
  });
  const addr = server.httpServer.address();
  if (addr === null || typeof addr === 'string') throw new Error('preview server has no port');
  const url = `http://127.0.0.1:${addr.port}/`;
  const browser = await chromium.launch({ executablePath: CHROMIUM, args: [...CHROMIUM_ARGS, ...extraArgs], headless: true });
  return {
    url,
    browser,
    async close() {
      await browser.close();
      await new Promise<void>((res) => server.httpServer.close(() => res()));
    },
  };
}

export interface OpenedPage {
  readonly page: Page;
  readonly context: BrowserContext;
  /** Console errors and uncaught exceptions seen so far. */
  readonly errors: string[];
}

export interface OpenOptions {
  readonly hash?: string;
  readonly midi?: { mode: FakeMidiMode; devices: { id: string; name: string }[] };
  readonly viewport?: { width: number; height: number };
  /** A phone: touch and the mobile viewport (Chromium then matches `pointer: coarse`). */
  readonly mobile?: boolean;
  /** Extra script run before the app (e.g. to break WebGL). */
  readonly initScript?: string;
}

export async function openApp(h: Harness, opts: OpenOptions = {}): Promise<OpenedPage> {
  const context = await h.browser.newContext({ viewport: opts.viewport ?? { width: 800, height: 500 }, ...(opts.mobile === true ? { hasTouch: true, isMobile: true } : {}) });
  context.setDefaultNavigationTimeout(90_000);
  context.setDefaultTimeout(60_000);
  const page = await context.newPage();
  const errors: string[] = [];
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(m.text());
  });
  page.on('pageerror', (e) => errors.push(String(e)));
  const midi: { mode: FakeMidiMode; devices: { id: string; name: string }[] } = opts.midi ?? { mode: 'grant', devices: [] };
  // Serialised as source: transpilers may wrap functions in helpers (esbuild's __name)
  // that do not exist in the page, so give the page a harmless stand-in.
  await page.addInitScript({ content: `var __name = (f) => f; (${installFakeMidi.toString()})(${JSON.stringify(midi)});` });
  if (opts.initScript !== undefined) await page.addInitScript(opts.initScript);
  await page.goto(h.url + (opts.hash ?? ''));
  return { page, context, errors };
}

/** Poll a page expression until it is truthy; fails with the last value after `timeoutMs`. */
export async function waitFor<T>(page: Page, fn: () => T, timeoutMs = 60_000, label = 'condition'): Promise<T> {
  const handle = await page.waitForFunction(fn, undefined, { timeout: timeoutMs, polling: 100 }).catch(async (e: unknown) => {
    throw new Error(`timed out waiting for ${label}: ${String(e)}`);
  });
  return (await handle.jsonValue()) as T;
}
