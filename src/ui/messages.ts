/**
 * Short messages in the page: faults, bad files, broken links, device changes. Text only
 * (textContent, never markup), newest first, each with a close button and gone after a while
 * (FADE_MS: info 4 s, warnings 8 s, errors 15 s: long enough to read a parser's sentence, and
 * the page never fills up with old ones). The list is kept for tests and the stats overlay.
 */
export type MessageLevel = 'info' | 'warn' | 'error';

export interface ShownMessage {
  readonly level: MessageLevel;
  readonly text: string;
  readonly at: number;
}

const MAX_VISIBLE = 4;
const MAX_HISTORY = 50;
const FADE_MS: Record<MessageLevel, number> = { info: 4000, warn: 8000, error: 15000 };
/** A list's each further line keeps it this much longer, up to MAX_FADE_MS. */
const EXTRA_MS = 2500;
const MAX_FADE_MS = 30000;

export class Messages {
  readonly history: ShownMessage[] = [];

  constructor(private readonly el: HTMLElement) {}

  show(level: MessageLevel, text: string): void {
    this.showItem(level, [text], null);
  }

  /**
   * Several messages from one cause (a link with many bad parts) as one item: a heading and
   * a list, so none of them is pushed off the page by the others (at most MAX_VISIBLE items
   * are shown). It stays longer, EXTRA_MS a line, for reading. One message is shown alone.
   */
  showList(level: MessageLevel, heading: string, texts: readonly string[]): void {
    if (texts.length === 0) return;
    if (texts.length === 1) this.show(level, texts[0]);
    else this.showItem(level, texts, heading);
  }

  private showItem(level: MessageLevel, texts: readonly string[], heading: string | null): void {
    const at = performance.now();
    for (const text of texts) {
      this.history.push({ level, text, at });
      if (this.history.length > MAX_HISTORY) this.history.shift();
    }
    const item = document.createElement('div');
    item.className = `msg msg-${level}`;
    item.setAttribute('role', level === 'error' ? 'alert' : 'status');
    const body = document.createElement(heading === null ? 'span' : 'div');
    body.className = 'msg-text';
    if (heading === null) body.textContent = texts[0];
    else {
      body.textContent = heading;
      const list = document.createElement('ul');
      for (const text of texts) {
        const li = document.createElement('li');
        li.textContent = text;
        list.append(li);
      }
      body.append(list);
    }
    const close = document.createElement('button');
    close.type = 'button';
    close.className = 'msg-close';
    close.setAttribute('aria-label', 'Dismiss');
    close.textContent = '×';
    close.addEventListener('click', () => item.remove());
    item.append(body, close);
    this.el.prepend(item);
    while (this.el.childElementCount > MAX_VISIBLE) this.el.lastElementChild?.remove();
    setTimeout(() => item.remove(), Math.min(MAX_FADE_MS, FADE_MS[level] + EXTRA_MS * (texts.length - 1)));
  }
}
