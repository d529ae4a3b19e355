/**
 * The control bar: slots for MIDI, file and lesson controls, the settings (build, split,
 * hand following, stiffness, settle, sway), stats, and the fold on a phone. Every
 * control writes through one `onChange` with a partial DanceSettings; values shown are
 * always the sanitised ones.
 */
import { glyphDrawn } from './glyph.ts';
import { noteName } from './notes.ts';
import { SPLIT_MAX, SPLIT_MIN, type DanceSettings } from '../sim/settings.ts';

export interface BarHandlers {
  onChange(s: Partial<DanceSettings>): void;
  onToggleStats(): void;
}

function el<K extends keyof HTMLElementTagNameMap>(tag: K, attrs: Record<string, string> = {}, text?: string): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

/** Room (CSS px) the settings panel keeps from the window's edges. */
const PANEL_MARGIN = 8;

export class ControlBar {
  readonly root: HTMLElement;
  /** Slot for the MIDI connect control. */
  readonly midiSlot: HTMLElement;
  /** Slot for file and transport controls. */
  readonly fileSlot: HTMLElement;
  /** Slot for the lesson, share and record controls (before the fold button, in focus order too). */
  readonly lessonSlot: HTMLElement;
  private readonly build: HTMLSelectElement;
  private readonly split: HTMLInputElement;
  private readonly splitLabel: HTMLElement;
  private readonly statsBtn: HTMLElement;
  private readonly follow: HTMLInputElement;
  private readonly stiffness: HTMLInputElement;
  private readonly settle: HTMLInputElement;
  private readonly sway: HTMLInputElement;
  private readonly more: HTMLButtonElement;

  constructor(container: HTMLElement, initial: DanceSettings, private readonly handlers: BarHandlers) {
    this.root = container;
    const brand = el('div', { class: 'brand', title: 'Ayatsuri (操り): to work the strings' }, 'Ayatsuri');
    // 操 ("to work the strings") only where a font draws it, never as a missing-glyph box.
    if (glyphDrawn('操', `600 40px ${getComputedStyle(container).fontFamily || 'sans-serif'}`)) brand.prepend(el('span', { lang: 'ja' }, '操'), ' ');
    this.midiSlot = el('div', { class: 'slot slot-midi' });
    this.fileSlot = el('div', { class: 'slot slot-file' });
    this.lessonSlot = el('div', { class: 'slot slot-lesson' });

    const settings = el('details', { class: 'settings' });
    settings.append(el('summary', {}, 'Settings'));
    const grid = el('div', { class: 'settings-grid' });

    this.build = el('select', { id: 'set-build', 'aria-label': 'Puppet build' });
    for (const [v, label] of [['female', 'Female build (12 parts)'], ['male', 'Male build (14 parts)']] as const) {
      this.build.append(el('option', { value: v }, label));
    }
    this.build.addEventListener('change', () => handlers.onChange({ build: this.build.value === 'male' ? 'male' : 'female' }));

    this.split = el('input', { id: 'set-split', type: 'range', min: String(SPLIT_MIN), max: String(SPLIT_MAX), step: '1' });
    this.splitLabel = el('output', { for: 'set-split' });
    this.split.addEventListener('input', () => {
      this.splitLabel.textContent = noteName(Number(this.split.value));
      handlers.onChange({ split: Number(this.split.value) });
    });
    this.follow = el('input', { id: 'set-follow', type: 'checkbox' });
    this.follow.addEventListener('change', () => handlers.onChange({ followHands: this.follow.checked }));
    this.stiffness = el('input', { id: 'set-stiffness', type: 'range', min: '0', max: '1', step: '0.05' });
    this.stiffness.addEventListener('input', () => handlers.onChange({ stiffness: Number(this.stiffness.value) }));
    this.settle = el('input', { id: 'set-settle', type: 'range', min: '0', max: '1', step: '0.05', title: 'Left: the puppet swings on after each move. Right: it comes to rest at once.' });
    this.settle.addEventListener('input', () => handlers.onChange({ settle: Number(this.settle.value) }));
    this.sway = el('input', { id: 'set-sway', type: 'range', min: '0', max: '1', step: '0.05' });
    this.sway.addEventListener('input', () => handlers.onChange({ sway: Number(this.sway.value) }));

    const row = (label: string, forId: string, ...controls: HTMLElement[]): HTMLElement => {
      const r = el('div', { class: 'row' });
      r.append(el('label', { for: forId }, label), ...controls);
      return r;
    };
    grid.append(
      row('Puppet', 'set-build', this.build),
      row('Split point', 'set-split', this.split, this.splitLabel),
      row('Follow the hands', 'set-follow', this.follow),
      row('Stiffness', 'set-stiffness', this.stiffness),
      row('Settle', 'set-settle', this.settle),
      row('Sway', 'set-sway', this.sway),
    );
    settings.append(grid);
    // The panel opens under its summary, wherever the bar's wrapping put it; near the right
    // edge (at 1280 px the summary can sit at the bar's end) it moves left to stay in the window.
    const place = (): void => {
      if (!settings.open) return;
      grid.style.left = '0px';
      const r = grid.getBoundingClientRect();
      const over = r.right - (document.documentElement.clientWidth - PANEL_MARGIN);
      if (over > 0) grid.style.left = `${-Math.max(0, Math.min(over, r.left - PANEL_MARGIN))}px`;
    };
    settings.addEventListener('toggle', place);
    // Escape closes the panel and gives the focus back to its summary (a keyboard user's way
    // out; on a phone the open panel covers the buttons after it).
    settings.addEventListener('keydown', (e) => {
      if (e.key !== 'Escape' || !settings.open) return;
      e.preventDefault();
      e.stopPropagation();
      settings.open = false;
      (settings.querySelector('summary') as HTMLElement | null)?.focus();
    });
    window.addEventListener('resize', place);
    // The bar reflows as the samples' progress comes and goes: the summary moves, the panel with it.
    if (typeof ResizeObserver !== 'undefined') new ResizeObserver(place).observe(container);

    const statsBtn = el('button', { type: 'button', id: 'toggle-stats', 'aria-pressed': 'false', title: 'Show frame rate and latency (` key)' }, 'Stats');
    this.statsBtn = statsBtn;
    statsBtn.addEventListener('click', () => handlers.onToggleStats());

    // In a narrow or short window (a phone) the bar would wrap into rows that cover a third of
    // the stage: it opens folded to the play and sound buttons, and this disclosure button
    // (aria-expanded says which way; its dots are drawn by CSS, so no font can show a
    // missing-glyph box) unfolds it. Elsewhere the button is not shown and the fold changes
    // nothing (app.css).
    const more = el('button', { type: 'button', class: 'bar-more', 'aria-expanded': 'false', 'aria-label': 'All controls', title: 'Show all the controls' });
    more.addEventListener('click', () => this.setFolded(!container.classList.contains('folded')));
    this.more = more;
    // A button the fold hides once it is used (Record, when a take stops) would leave the
    // keyboard's focus nowhere: it moves to the fold button instead.
    container.addEventListener('click', (e) => {
      const target = e.target;
      if (!(target instanceof HTMLElement)) return;
      requestAnimationFrame(() => {
        if (document.activeElement === target && target.getClientRects().length === 0) more.focus();
      });
    });
    container.classList.add('folded');
    container.append(brand, this.midiSlot, this.fileSlot, settings, statsBtn, this.lessonSlot, more);
    this.show(initial);
  }

  /** The Stats button shows whether the stats are on (button or ` key). */
  setStatsShown(shown: boolean): void {
    this.statsBtn.setAttribute('aria-pressed', shown ? 'true' : 'false');
  }

  /**
   * Folds the bar to its play and sound buttons (`true`) or shows every control. Only a
   * narrow or short window shows the fold (app.css); elsewhere every control is always shown.
   */
  setFolded(folded: boolean): void {
    this.root.classList.toggle('folded', folded);
    this.more.setAttribute('aria-expanded', String(!folded));
    this.more.title = folded ? 'Show all the controls' : 'Fold the controls away';
  }

  /**
   * Reflect settings (after sanitising, a share link, or a keyboard shortcut; every change made
   * here comes back through App.changeSettings too, so the sliders' spoken text is set here).
   */
  show(s: DanceSettings): void {
    this.build.value = s.build;
    this.split.value = String(s.split);
    const split = noteName(s.split);
    this.splitLabel.textContent = split;
    // A screen reader reads the note ("E4"), not the MIDI number the slider holds.
    this.split.setAttribute('aria-valuetext', split);
    this.follow.checked = s.followHands;
    this.stiffness.value = String(s.stiffness);
    this.settle.value = String(s.settle);
    this.sway.value = String(s.sway);
    for (const r of [this.stiffness, this.settle, this.sway]) percentText(r);
  }
}

/** A 0–1 slider is read as "70 %", not "0.7". */
function percentText(range: HTMLInputElement): void {
  range.setAttribute('aria-valuetext', `${Math.round(Number(range.value) * 100)} %`);
}
