import type { PerformanceEvent } from '../midi/events.ts';

/**
 * A bounded, time-ordered queue of events waiting for their time (file playback sends
 * events slightly ahead so the dance lines up with scheduled audio). Bounded so that a
 * flood of MIDI cannot grow memory: when full, the oldest waiting event is taken out
 * and applied at once rather than lost (a note-off must never be dropped, or a string
 * would stay up), and the overflow is counted.
 */
export class EventQueue {
  private readonly items: (PerformanceEvent | undefined)[];
  private head = 0;
  private count = 0;
  overflowed = 0;

  constructor(readonly capacity = 4096) {
    this.items = new Array<PerformanceEvent | undefined>(capacity).fill(undefined);
  }

  get length(): number {
    return this.count;
  }

  private at(i: number): PerformanceEvent {
    return this.items[(this.head + i) % this.capacity] as PerformanceEvent;
  }

  /** Insert keeping time order (stable: equal times stay in arrival order). Returns an event pushed out by overflow, if any. */
  push(ev: PerformanceEvent): PerformanceEvent | undefined {
    let evicted: PerformanceEvent | undefined;
    if (this.count === this.capacity) {
      evicted = this.shift();
      this.overflowed++;
    }
    // Walk back from the tail: events nearly always arrive in order, so this is O(1).
    let i = this.count;
    while (i > 0 && this.at(i - 1).time > ev.time) {
      this.items[(this.head + i) % this.capacity] = this.at(i - 1);
      i--;
    }
    this.items[(this.head + i) % this.capacity] = ev;
    this.count++;
    return evicted;
  }

  peekTime(): number {
    return this.count === 0 ? Infinity : this.at(0).time;
  }

  shift(): PerformanceEvent | undefined {
    if (this.count === 0) return undefined;
    const ev = this.items[this.head];
    this.items[this.head] = undefined;
    this.head = (this.head + 1) % this.capacity;
    this.count--;
    return ev;
  }

  /**
   * Remove every file event later than `time`, keeping the live ones after it in their order
   * (they were played; a piece's future is what a pause or seek takes back). Returns how
   * many were removed.
   */
  dropFileAfter(time: number): number {
    // Time-ordered: the events after `time` are a suffix; keep its live ones.
    let first = this.count;
    while (first > 0 && this.at(first - 1).time > time) first--;
    let w = first;
    for (let r = first; r < this.count; r++) {
      const ev = this.at(r);
      if (ev.source === 'file') continue;
      this.items[(this.head + w) % this.capacity] = ev;
      w++;
    }
    for (let r = w; r < this.count; r++) this.items[(this.head + r) % this.capacity] = undefined;
    const removed = this.count - w;
    this.count = w;
    return removed;
  }

  clear(): void {
    while (this.count > 0) this.shift();
  }
}
