import { App } from './ui/app.ts';
import { attachLiveInputs } from './ui/inputs.ts';
import { LessonView } from './ui/lesson-view.ts';
import { attachPlayback } from './ui/playback.ts';
import { PrefsStore, pageStorage } from './ui/prefs.ts';
import { DEFAULT_RECORD_BPM, RecordUI } from './ui/record-ui.ts';
import { ShareUI } from './ui/share-ui.ts';
import { Sound } from './ui/sound.ts';

function need(id: string): HTMLElement {
  const e = document.getElementById(id);
  if (e === null) throw new Error(`index.html lacks #${id}`);
  return e;
}

const prefs = new PrefsStore(pageStorage());
const app = new App({
  stage: need('stage'),
  bar: need('bar'),
  messages: need('messages'),
  stats: need('stats'),
  keys: need('keys'),
}, prefs.prefs.settings);
app.onSettingsChosen((s) => prefs.setSettings(s));
const sound = new Sound(app.bar.fileSlot);
const inputs = attachLiveInputs(app, need('keys'), sound, prefs);
// The demo waits for the share link (if any) to be read: a link's piece replaces it cleanly.
const playback = attachPlayback(app, inputs, sound, { demo: false });

// Issue 5: lesson view, recording, share links (docs/lesson-ui.md).
const panels = need('panels');
app.followPanels(panels);
const lessonSlot = app.bar.lessonSlot;
const lesson = new LessonView(app, playback, lessonSlot, panels, (notes) => inputs.piano.setAwaited(notes));
const share = new ShareUI({ app, playback, lesson }, lessonSlot, panels);
const record = new RecordUI(
  app,
  playback,
  sound,
  {
    // A lesson counts in at its piece's tempo (and the transport's rate), so take and piece share a beat.
    bpm: () => lesson.countInBpm() ?? DEFAULT_RECORD_BPM,
    onArm: (t) => lesson.startAtDownbeat(t),
    onStop: (take) => lesson.takeFinished(take),
    share: (bytes, name) => share.shareBytes(bytes, name),
  },
  lessonSlot,
  panels,
);

function fromLink(hash: string, first: boolean): void {
  void share.apply(hash).then(
    (found) => {
      if (found) return;
      if (first) void playback.playDemo();
      // Back past a link (even one whose piece still downloads): the page as its address opens.
      else if (share.linked) void share.plain(prefs.prefs.settings);
    },
    () => {
      if (first) void playback.playDemo();
    },
  );
}
if (location.hash.length > 1) fromLink(location.hash, true);
else void playback.playDemo();
window.addEventListener('hashchange', () => fromLink(location.hash, false));

(window as unknown as { __ayatsuri: unknown }).__ayatsuri = {
  ...app.diagnostics(),
  piece: () => {
    const c = playback.current();
    return c === null ? null : { name: c.name, notes: c.file.notes.count };
  },
  playing: () => playback.player.playing,
  samples: () => ({ ...sound.bank.progress, pcmBytes: sound.bank.pcmBytes, largestSampleBytes: sound.bank.largestSampleBytes, lowMemory: sound.lowMemory }),
  position: () => playback.player.position(),
  rate: () => playback.player.rate,
  voices: () => ({ live: sound.voice?.activeVoices ?? 0, piece: playback.pieceVoice()?.activeVoices ?? 0 }),
  loop: () => playback.player.loop,
  camera: () => app.getCamera(),
  shareLink: () => share.link,
  lesson: () => lesson.diagnostics(),
  lessonReport: () => lesson.report(),
  recorder: () => {
    const now = performance.now() / 1000;
    const r = record.recorder;
    const take = record.currentTake;
    return {
      state: r.state(now),
      beatsLeft: r.beatsLeft(now),
      elapsed: r.elapsed(now),
      startTime: r.startTime,
      events: r.eventCount,
      take: take === null ? null : { notes: take.notes.length, duration: take.duration, reason: take.stopReason },
      download: record.downloadUrl,
    };
  },
};
