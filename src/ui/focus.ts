/**
 * Gives the keyboard back to the piano after a choice made with the mouse or a finger in a
 * drop-down (tempo, lesson mode, puppet build, MIDI input).
 *
 * A <select> keeps the focus after a pick, and while it has it the computer keys must not
 * play (a focused select takes letters: typing "F" would jump the build list to "Female") and
 * the space bar opens the list instead of pausing. Someone who picked with the pointer means
 * to go on playing, so a change that follows a pointer press on the select gives up its
 * focus. A keyboard user (Tab to the list, arrows to change it) pressed no pointer on it and
 * keeps the focus where they put it.
 */
export function releaseSelectsAfterPointerPicks(doc: Document): void {
  let pressed: EventTarget | null = null;
  doc.addEventListener(
    'pointerdown',
    (e) => {
      pressed = e.target;
    },
    true,
  );
  // A key on the select, or leaving it, ends the pointer's claim: a later change is the keyboard's.
  const forget = (e: Event): void => {
    if (e.target === pressed) pressed = null;
  };
  doc.addEventListener('keydown', forget, true);
  doc.addEventListener('focusout', forget, true);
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
}
