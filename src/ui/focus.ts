/**
 * Gives the keyboard back to the piano after a control was used with the mouse or a finger:
 * a pick in a drop-down (tempo, lesson mode, puppet build, MIDI input), a click on a button
 * (Stats, A / B, Lesson), a summary (Settings) or a checkbox (Follow the hands).
 *
 * Such a control keeps the focus, and while it has it the computer keys must not play (a
 * focused select takes letters: typing "F" would jump the build list to "Female") and the
 * space bar presses the control again instead of pausing: after a click on B, Space moved B
 * to now; after a click on Lesson, it closed the lesson. Someone who used the control with
 * the pointer means to go on playing, so it gives up its focus once used. A keyboard user
 * (Tab to the control, Space, Enter or the arrows to use it) pressed no pointer on it and keeps
 * the focus where they put it.
 */
export function releaseFocusAfterPointerUse(doc: Document): void {
  let pressed: EventTarget | null = null;
  doc.addEventListener(
    'pointerdown',
    (e) => {
      pressed = e.target;
    },
    true,
  );
  // A key, or the control losing the focus, ends the pointer's claim: a later change or click
  // is the keyboard's.
  doc.addEventListener(
    'keydown',
    (e) => {
      // Not a held key's repeats (a note or Shift held while the pointer clicks B): they are no
      // keyboard use of the control.
      if (e.repeat) return;
      pressed = null;
    },
    true,
  );
  doc.addEventListener(
    'focusout',
    (e) => {
      if (e.target === pressed) pressed = null;
    },
    true,
  );
  doc.addEventListener(
    'change',
    (e) => {
      const t = e.target;
      if (t === pressed && t instanceof HTMLSelectElement && doc.activeElement === t) {
        pressed = null;
        t.blur();
      }
    },
    true,
  );
  // Bubbling, so the control's own click handlers have run: one that moved the focus on
  // (Share's link field) keeps it there.
  doc.addEventListener('click', () => {
    const a = doc.activeElement;
    const p = pressed;
    if (!(a instanceof HTMLElement) || !(p instanceof Node) || !pressesLikeAButton(a)) return;
    const byLabel = a instanceof HTMLInputElement && a.labels !== null && Array.from(a.labels).some((l) => l.contains(p));
    if (!a.contains(p) && !byLabel) return;
    pressed = null;
    a.blur();
  });
}

/** A control the space bar presses (a button, summary, checkbox or radio button). */
function pressesLikeAButton(e: HTMLElement): boolean {
  if (e instanceof HTMLButtonElement || e.tagName === 'SUMMARY') return true;
  return e instanceof HTMLInputElement && (e.type === 'checkbox' || e.type === 'radio');
}

/**
 * Escape inside `panel` closes it (`close`) and gives the focus back to `opener`, the button
 * that opened it: a keyboard user's way out of the lesson or the share panel.
 */
export function closeOnEscape(panel: HTMLElement, close: () => void, opener: HTMLElement): void {
  panel.addEventListener('keydown', (e) => {
    if (e.key !== 'Escape' || panel.hidden) return;
    e.preventDefault();
    e.stopPropagation();
    close();
    opener.focus();
  });
}
