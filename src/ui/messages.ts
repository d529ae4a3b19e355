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

export class Messages {
  readonly history: ShownMessage[] = [];

  constructor(private readonly el: HTMLElement) {}

  show(level: MessageLevel, text: string): void {
    const msg: ShownMessage = { level, text, at: performance.now() };
    this.history.push(msg);
    if (this.history.length > MAX_HISTORY) this.history.shift();
    const item = document.createElement('div');
    item.className = `msg msg-${level}`;
    item.setAttribute('role', level === 'error' ? 'alert' : 'status');
    const span = document.createElement('span');
    span.textContent = text;
    const close = document.createElement('button');
    close.type = 'button';
    close.className = 'msg-close';
    close.setAttribute('aria-label', 'Dismiss');
    close.textContent = '×';
    close.addEventListener('click', () => item.remove());
    item.append(span, close);
    this.el.prepend(item);
    while (this.el.childElementCount > MAX_VISIBLE) this.el.lastElementChild?.remove();
    setTimeout(() => item.remove(), FADE_MS[level]);
  }
}
