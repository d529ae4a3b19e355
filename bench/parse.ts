/**
 * `npm run bench` (issue 4 item 3): MIDI file parse time, ours against midi-file raced in one
 * process on the same bytes (and @tonejs/midi, timed alone in another): seeded two-hand
 * pieces of 2k, 20k and 200k notes written by our writer (tests/fixtures/midi/generate.ts).
 * The race itself (warm-up, ≥ 50 ms batches, ABBA order, medians) is in
 * bench/parse-measure.ts; the Node processes are bench/parse-child.ts, which loads only the
 * parsers of its race.
 *
 * What each side does:
 * - midi-file: bytes → one object per event (delta ticks; no note pairing, no seconds).
 * - ours: bytes → notes paired on/off, in seconds, sorted, in a fresh NoteTable the caller
 *   owns (22 bytes per note) + tempo map + sustain pedal + programs + warnings.
 * - @tonejs/midi: bytes → paired notes in seconds (quadratic pairing: up to 20k only).
 * So midi-file does less work than we do; every ratio is theirs / ours.
 *
 * Where it is measured, and why three times:
 * 1. Node, glibc keeping freed memory (the `parse.ratio_vs_midi_file.*` figures). Each of our
 *    parses returns a fresh 22-byte-per-note buffer from malloc; midi-file's objects live in
 *    V8's heap, which keeps its pages. glibc gives freed memory back to the system as soon as
 *    more than 128 KiB lies free at the top of its heap, and on this VM a page the system
 *    gets back costs about 10 µs to fault in again (`parse.first_touch_us_per_page`, measured
 *    in the run; a desktop pays 0.1–0.5 µs): at 2k notes that can be more than the whole
 *    parse, and it came and went from batch to batch. So this run is made in a child process
 *    with glibc told to keep freed memory (RESIDENT_MALLOC: keep up to 256 MiB, map only
 *    blocks over 32 MiB), as jemalloc and tcmalloc do: it changes where memory comes from,
 *    not what either parser does.
 * 2. Node with glibc's defaults: `parse.default_malloc.*`.
 * 3. Headless Chromium, the app's own runtime: `parse.chromium.*`. Its allocator gives the
 *    pages of freed ArrayBuffers back too, so on this VM that run mostly measures page faults
 *    on our fresh tables (see docs/smf.md "Measured").
 */
import { spawnSync } from 'node:child_process';
import { dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { build } from 'vite';
import { CHROMIUM, CHROMIUM_ARGS } from '../tests/browser/harness.ts';
import type { Measured } from './parse-measure.ts';

/** glibc keeps freed memory (see the header); other C libraries ignore the variable. */
const RESIDENT_MALLOC = 'glibc.malloc.trim_threshold=268435456:glibc.malloc.top_pad=16777216:glibc.malloc.mmap_threshold=33554432';

/** Prefixes every figure with `prefix` and prints the lines. */
function report(prefix: string, m: Measured, out: Record<string, number>): void {
  for (const line of m.lines) console.log(line);
  for (const [k, v] of Object.entries(m.figures)) out[prefix + k] = v;
}

/**
 * Runs one race in a fresh Node process (bench/parse-child.ts: `mode` is the peer, `extra`
 * adds the two extra cases) with `malloc` as GLIBC_TUNABLES, or glibc's defaults for null.
 */
function inChild(malloc: string | null, mode: 'midi-file' | 'tonejs', extra = false): Measured & { pageUs?: number } {
  const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
  const env = { ...process.env };
  if (malloc === null) delete env.GLIBC_TUNABLES;
  else env.GLIBC_TUNABLES = malloc;
  const r = spawnSync(process.execPath, ['--import', 'tsx', resolve(root, 'bench/parse-child.ts'), mode, ...(extra ? ['extra'] : [])], {
    cwd: root,
    env,
    encoding: 'utf8',
    stdio: ['ignore', 'pipe', 'inherit'],
    maxBuffer: 1 << 20,
  });
  const last = (r.stdout ?? '').trim().split('\n').pop() ?? '';
  if (r.status !== 0 || !last.startsWith('{')) throw new Error(`bench parse: the measuring process failed (${r.status}): ${r.error?.message ?? last}`);
  return JSON.parse(last) as Measured & { pageUs?: number };
}

/** The same race in headless Chromium: bench/parse-page.ts bundled by vite, run on about:blank. */
async function inChromium(): Promise<Measured & { pageUs: number }> {
  const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
  const bundle = await build({
    configFile: false,
    root,
    logLevel: 'warn',
    build: { write: false, minify: true, lib: { entry: resolve(root, 'bench/parse-page.ts'), formats: ['iife'], name: 'AyatsuriParseBench' } },
  });
  const outputs = Array.isArray(bundle) ? bundle : [bundle];
  const chunk = outputs.flatMap((o) => ('output' in o ? o.output : [])).find((c) => c.type === 'chunk');
  if (chunk === undefined || chunk.type !== 'chunk') throw new Error('bench parse: vite produced no bundle for the Chromium page');
  const browser = await chromium.launch({ executablePath: CHROMIUM, args: CHROMIUM_ARGS, headless: true });
  try {
    const page = await browser.newPage();
    await page.goto('about:blank');
    await page.addScriptTag({ content: chunk.code });
    return await page.evaluate(() => {
      const w = globalThis as unknown as { ayatsuriParseBench: () => Measured & { pageUs: number } };
      return w.ayatsuriParseBench();
    });
  } finally {
    await browser.close();
  }
}

export async function run(): Promise<Record<string, number>> {
  const out: Record<string, number> = {};
  console.log('MIDI parse: ms per file, median of ≥ 50 ms batches, batches alternating (ABBA).');
  console.log('midi-file: bytes → events. ours: bytes → paired notes in seconds (own table) + tempo map + pedals + warnings.');
  console.log('Node, glibc keeping freed memory (see bench/parse.ts):');
  const kept = inChild(RESIDENT_MALLOC, 'midi-file', true);
  report('parse.', kept, out);
  console.log('@tonejs/midi, timed alone in a process of its own (bench/parse-child.ts), against ours above:');
  const tone = inChild(RESIDENT_MALLOC, 'tonejs');
  report('parse.', tone, out);
  for (const [k, ms] of Object.entries(tone.figures)) {
    const label = k.slice(k.indexOf('.') + 1);
    const ours = kept.figures[`ms.${label}`];
    out[`parse.ratio_vs_tonejs.${label}`] = ms / ours;
    console.log(`${label.padStart(4)} notes: tonejs ${ms.toFixed(3)} ms, ×${(ms / ours).toFixed(2)} ours`);
  }
  console.log("Node, glibc's defaults (freed memory goes back to the system and is faulted in again):");
  const plain = inChild(null, 'midi-file');
  report('parse.default_malloc.', plain, out);
  const pageUs = plain.pageUs ?? NaN;
  out['parse.first_touch_us_per_page'] = pageUs;
  console.log(`  first write to a fresh 4 KiB page: ${pageUs.toFixed(2)} µs here (a desktop: 0.1–0.5 µs)`);
  console.log('Headless Chromium (the app\'s runtime):');
  const web = await inChromium();
  report('parse.chromium.', web, out);
  out['parse.chromium.first_touch_us_per_page'] = web.pageUs;
  console.log(`  first write to a fresh 4 KiB page in the page: ${web.pageUs.toFixed(2)} µs`);
  return out;
}

if (import.meta.url === `file://${process.argv[1]}`) {
  console.log(await run());
}
