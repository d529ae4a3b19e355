import { describe, expect, it } from 'vitest';
import { align } from '../../../src/lesson/align.ts';
import type { NoteOnLike } from '../../../src/lesson/follow.ts';
import { describeTempo, describeTiming, layoutTimeline, makeReport, noteName, reportText, timingColour } from '../../../src/lesson/report.ts';
import { renderReport } from '../../../src/lesson/report-view.ts';
import { alignTake } from '../../../src/lesson/notes.ts';
import { Recorder, toMidiBytes } from '../../../src/lesson/recorder.ts';
import { noteOff, noteOn } from '../../../src/midi/events.ts';
import { parseMidi, writeMidi } from '../../../src/midi/smf/index.ts';
import { pieceFromMidi } from '../../../src/player/piece.ts';
import { seededPiece } from './helpers.ts';

const REF = seededPiece(21, 16);
const MELODY = REF.filter((n) => n.pitch >= 62);

/** Phrase 2 (8–16 s) played 60 ms late throughout, one melody note missed in phrase 1, one wrong key in phrase 4, an extra in phrase 3. */
function take(): NoteOnLike[] {
  const out: NoteOnLike[] = [];
  for (const n of REF) {
    if (n === MELODY[10]) continue;
    const late = n.time >= 8 && n.time < 16 ? 0.06 : 0;
    out.push({ time: 0.5 + n.time + late, pitch: n === MELODY[100] ? n.pitch + 2 : n.pitch, velocity: n.velocity - 5 });
  }
  out.push({ time: 0.5 + 19.1, pitch: 95, velocity: 60 });
  return out;
}

describe('report: what the student reads after a take (issue 5 item 8)', () => {
  const r = makeReport(align(REF, take()));

  it('grades each phrase and names the one to practise', () => {
    expect(r.phrases.map((p) => p.grade)).toEqual(['fair', 'fair', 'fair', 'fair']);
    expect(r.phrases[1].timingMeanMs).toBeGreaterThan(20);
    expect(r.phrases[0].timingMeanMs).toBeLessThan(r.phrases[1].timingMeanMs);
    expect(r.hardest).toBe(1);
    const perfect = makeReport(align(REF, REF.map((n) => ({ time: n.time + 1, pitch: n.pitch, velocity: n.velocity }))));
    expect(perfect.phrases.every((p) => p.grade === 'good')).toBe(true);
    expect(perfect.hardest).toBe(-1);
  });

  it('marks each wrong, missed and extra note where it happened', () => {
    expect(r.markers.map((m) => [m.kind, m.phrase])).toEqual([
      ['missed', 0],
      ['extra', 2],
      ['wrong', 3],
    ]);
    expect(r.markers[0].time).toBe(MELODY[10].time);
    expect(r.markers[1].time).toBeCloseTo(19.1, 1);
    expect(r.markers[2]).toMatchObject({ pitch: MELODY[100].pitch, played: MELODY[100].pitch + 2 });
  });

  it('says it in plain sentences: counts, tempo, timing signs, phrases', () => {
    const text = reportText(r);
    expect(text).toContain(`${REF.length} notes: ${REF.length - 2} played right`);
    expect(text).toContain('1 missed, 1 wrong, 1 extra');
    expect(text).toMatch(/Phrase 2 \(0:08–0:16\): no wrong or missed notes; \d+ ms late on average/);
    expect(text).toContain('5 softer on average');
    expect(text).toContain('Practise phrase 2 most.');
    const slow = makeReport(align(REF, REF.map((n) => ({ time: n.time * 1.1, pitch: n.pitch, velocity: n.velocity }))));
    // Each note 1.1 times as late: a tempo of 1/1.1 of the reference's, 9 % slower.
    expect(reportText(slow)).toContain('9 % slower than the reference; timing below is measured at your tempo');
    expect(reportText(slow)).toContain('Every phrase was good.');
  });

  it('gives a take twice as long as half the tempo, and one in two thirds of the time as 50 % faster', () => {
    expect(describeTempo(2)).toBe('50 % slower than the reference');
    expect(describeTempo(2 / 3)).toBe('50 % faster than the reference');
    expect(describeTempo(1.002)).toBe('at the reference’s tempo');
  });

  it('judges a take practised at ×0.75 against that tempo, not the written one', () => {
    const at = (stretch: number) => align(REF, REF.map((n) => ({ time: n.time * stretch, pitch: n.pitch, velocity: n.velocity })));
    const exact = makeReport(at(1 / 0.75), { practiceRate: 0.75 });
    expect(reportText(exact)).toContain('Tempo: at the practice tempo (×0.75)');
    expect(reportText(makeReport(at(1.5), { practiceRate: 0.75 }))).toContain('11 % slower than the practice tempo (×0.75)');
    expect(reportText(makeReport(at(1 / 0.75))), 'the same take judged at ×1').toContain('25 % slower than the reference');
  });

  it('describes timing with its sign in words', () => {
    expect(describeTiming(12.4)).toBe('12 ms late');
    expect(describeTiming(-80)).toBe('80 ms early');
    expect(describeTiming(0.3)).toBe('on time');
    expect(noteName(60)).toBe('C4');
    expect(noteName(70)).toBe('B♭4');
  });
});

describe('report timeline layout', () => {
  const r = makeReport(align(REF, take()));
  const layout = layoutTimeline(r);

  it('lays the phrase bars side by side across the full width, in order', () => {
    expect(layout.bars.length).toBe(4);
    expect(layout.bars[0].left).toBe(0);
    for (let k = 1; k < 4; k++) expect(layout.bars[k].left).toBeCloseTo(layout.bars[k - 1].left + layout.bars[k - 1].width, 6);
    const last = layout.bars[3];
    expect(last.left + last.width).toBeCloseTo(100, 6);
  });

  it('draws a late phrase taller and redder than one on time', () => {
    const [onTime, late] = layout.bars;
    expect(late.late).toBe(true);
    expect(late.height).toBeGreaterThan(onTime.height);
    expect(late.label).toMatch(/^\+\d+ ms$/);
    const hue = (c: string): number => Number(/hsl\((\d+)/.exec(c)![1]);
    expect(hue(late.colour)).toBeLessThan(hue(onTime.colour));
    // Early turns blue, late red, on time green.
    expect(hue(timingColour(0))).toBe(140);
    expect(hue(timingColour(150))).toBe(0);
    expect(hue(timingColour(-150))).toBe(220);
  });

  it('puts the markers where their notes are, labelled with the notes', () => {
    expect(layout.marks.map((m) => m.kind)).toEqual(['missed', 'extra', 'wrong']);
    expect(layout.marks[0].left).toBeCloseTo(((MELODY[10].time - r.start) / (r.end - r.start)) * 100, 6);
    expect(layout.marks[2].label).toMatch(/ instead of /);
  });
});

/** Just enough of a DOM for the view: elements with class, text, title, attributes, style, children. */
class FakeElement {
  className = '';
  title = '';
  textContent: string | null = null;
  readonly style: Record<string, string> = {};
  readonly attributes = new Map<string, string>();
  children: FakeElement[] = [];
  constructor(
    readonly tagName: string,
    readonly ownerDocument: FakeDocument,
  ) {}
  setAttribute(k: string, v: string): void {
    this.attributes.set(k, v);
  }
  appendChild(c: FakeElement): FakeElement {
    this.children.push(c);
    return c;
  }
  replaceChildren(...c: FakeElement[]): void {
    this.children = c;
  }
  all(): FakeElement[] {
    return [this, ...this.children.flatMap((c) => c.all())];
  }
}
class FakeDocument {
  createElement(tag: string): FakeElement {
    return new FakeElement(tag, this);
  }
}

describe('report view', () => {
  it('draws one bar per phrase and one mark per error, all text as textContent, replacing what was there', () => {
    const doc = new FakeDocument();
    const container = doc.createElement('section');
    container.appendChild(doc.createElement('p'));
    const r = makeReport(align(REF, take()));
    renderReport(container as unknown as HTMLElement, r);
    expect(container.children.length).toBe(1);
    const all = container.all();
    expect(all.filter((e) => e.className === 'lesson-report-bar').length).toBe(4);
    expect(all.filter((e) => e.className.startsWith('lesson-report-mark')).map((e) => e.className)).toEqual([
      'lesson-report-mark lesson-report-missed',
      'lesson-report-mark lesson-report-extra',
      'lesson-report-mark lesson-report-wrong',
    ]);
    const summary = all.find((e) => e.className === 'lesson-report-summary')!;
    expect(summary.textContent).toBe(reportText(r));
    const bar = all.find((e) => e.className === 'lesson-report-bar')!;
    expect(bar.style.left).toBe('0%');
    expect(bar.title).toMatch(/^Phrase 1: /);
  });
});

describe('a whole lesson, end to end', () => {
  it('records a try at a piece, writes it as a file, and reports its errors', () => {
    const file = parseMidi(writeMidi({ tempos: [{ time: 0, bpm: 120 }], notes: REF.map((n) => ({ track: 0, channel: 0, pitch: n.pitch, velocity: n.velocity, start: n.time, end: n.end })) }));
    if (!file.ok) throw new Error(file.error.message);
    const piece = pieceFromMidi(file.file);
    const rec = new Recorder();
    rec.arm(100, { countInBeats: 4, bpm: 120 });
    // The student: 10 % slower, one note left out, from the downbeat on.
    for (const n of REF) {
      if (n === MELODY[30]) continue;
      rec.add(noteOn(102 + n.time * 1.1, n.pitch, n.velocity, 'midi'));
      rec.add(noteOff(102 + n.end * 1.1, n.pitch, 'midi'));
    }
    const take = rec.stop(102 + 36);
    const back = parseMidi(toMidiBytes(take));
    if (!back.ok) throw new Error(back.error.message);
    expect(back.file.notes.count).toBe(REF.length - 1);
    const r = makeReport(alignTake(piece, take));
    expect(r.tempoScale).toBeCloseTo(1.1, 3);
    expect(r.totals).toMatchObject({ missed: 1, wrong: 0, extra: 0, matched: REF.length - 1 });
    expect(Math.abs(r.totals.timingMaxMs)).toBeLessThan(2);
    expect(r.markers).toEqual([expect.objectContaining({ kind: 'missed', pitch: MELODY[30].pitch })]);
    expect(r.phrases.length).toBe(4);
  });
});
