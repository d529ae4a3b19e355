/**
 * When the piano samples are kept small (docs/audio.md "Memory"). Pure: the page passes what
 * it reads from `navigator`, `matchMedia` and `screen`.
 */
import type { SampleLimit } from './bank.ts';

/**
 * Mono, cut at 10 s and faded over the last 1 s: 129 MiB decoded instead of 420. At 10 s a
 * sample is a median 33 dB below its attack (the lowest octaves 21–29 dB, where a phone's
 * speaker plays little).
 */
export const LOW_MEMORY_LIMIT: SampleLimit = { maxSeconds: 10, mono: true };

export interface DeviceHints {
  /** `navigator.deviceMemory` in GB (Chromium only, rounded to a power of two, at most 8); undefined elsewhere. */
  readonly deviceMemory: number | undefined;
  /** The primary pointer is coarse (a finger): `matchMedia('(pointer: coarse)')`. */
  readonly coarsePointer: boolean;
  /** The screen's short side in CSS pixels. */
  readonly shortSidePx: number;
}

/**
 * A device that says it has 4 GB or less; or a touch-first one (a coarse primary pointer:
 * phones and tablets, not touch laptops, whose mouse or pad is primary) that is a phone
 * (short side under 600 px) or does not say (Safari and Firefox give no deviceMemory: an iPad
 * with 3 GB is as much at risk as a phone).
 */
export function shortOfMemory(d: DeviceHints): boolean {
  if (d.deviceMemory !== undefined && d.deviceMemory <= 4) return true;
  return d.coarsePointer && (d.deviceMemory === undefined || d.shortSidePx < 600);
}
