/**
 * One measuring process of bench/parse.ts: `tsx bench/parse-child.ts MODE` prints one line of
 * JSON (figures, lines, and for the midi-file race pageUs). It imports only the race and the
 * parsers of its mode, so no race shares its process with another peer (or with vite and
 * playwright, which the parent loads):
 * - `midi-file [extra]`: ours against midi-file at every size (`extra`: and the two extra
 *   cases); nothing else is loaded.
 * - `tonejs`: @tonejs/midi timed alone (it loads midi-file itself). Kept out of the midi-file
 *   race because merely loading @tonejs/midi there made our parser slower in that race: over
 *   8 runs of each, interleaved, the 2k ratio's median was ×2.28 with it loaded and ×2.65
 *   without (midi-file's own time barely moved). We did not find why inside V8; the bench
 *   should not depend on it.
 * PARSE_ONLY=2k (or 20k, 200k) limits either mode to one size.
 */
import { createRequire } from 'node:module';
import { firstTouchUsPerPage, measureParse, measurePeer, type Peer } from './parse-measure.ts';

function tonejs(): Peer {
  // @tonejs/midi ships CommonJS for Node; its named export is not visible to an ES import there.
  const { Midi } = createRequire(import.meta.url)('@tonejs/midi') as typeof import('@tonejs/midi');
  return {
    name: 'tonejs',
    // Its note pairing is quadratic (≈ 40 s for 200k notes): measured only up to this.
    maxNotes: 20_000,
    count: (bytes) => new Midi(bytes).tracks.reduce((a, t) => a + t.notes.length, 0),
    parse: (bytes) => new Midi(bytes),
  };
}

const mode = process.argv[2];
const only = process.env.PARSE_ONLY ?? null;
if (mode === 'midi-file') console.log(JSON.stringify({ ...measureParse(process.argv[3] === 'extra', only), pageUs: firstTouchUsPerPage() }));
else if (mode === 'tonejs') console.log(JSON.stringify(measurePeer(tonejs(), only)));
else throw new Error(`bench/parse-child.ts: unknown mode ${mode ?? '(none)'} (midi-file or tonejs)`);
