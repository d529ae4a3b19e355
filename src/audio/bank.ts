/**
 * Fetches and decodes the piano samples, a few at a time, the medium layer first and
 * the middle register first, so the sampler can play most music within the first few
 * files and the rest fills in behind (DESIGN.md "Pages and sound": progress indicator,
 * synthesised fallback until then).
 *
 * It needs no running AudioContext: by default it decodes with an OfflineAudioContext
 * (AudioBuffers play in any context), so loading can start with the page, before the
 * user gesture that sound has to wait for.
 */
import { SALAMANDER_LAYERS, SAMPLE_NOTES, servedFile, type SampleLayer } from './salamander.ts';

export interface SamplerProgress {
  /** Files fetched and decoded. */
  readonly loaded: number;
  /** Files wanted. */
  readonly total: number;
  /** Files that could not be fetched or decoded (counted, never thrown). */
  readonly failed: number;
}

/** What the bank needs of a decoded buffer (an AudioBuffer; tests pass plain objects). */
export interface PcmBuffer {
  readonly sampleRate: number;
  readonly length: number;
  readonly duration: number;
  readonly numberOfChannels: number;
  getChannelData(channel: number): Float32Array;
}

export interface SampleDecoder<B> {
  decodeAudioData(data: ArrayBuffer): Promise<B>;
}

export interface FetchedFile {
  readonly ok: boolean;
  readonly status: number;
  arrayBuffer(): Promise<ArrayBuffer>;
}

export type SampleFetch = (url: string, init: { signal?: AbortSignal }) => Promise<FetchedFile>;

export interface DecodedSample<B> {
  readonly buffer: B;
  /**
   * Seconds to skip at the start: the MP3s begin with 2–18 ms of encoder delay and
   * silence before the hammer is heard. Starting there puts the attack on the beat the
   * scheduler asked for (and the puppet, aligned to it: issue 4 item 7).
   */
  readonly offset: number;
}

export interface SampleBankOptions<B> {
  readonly layers?: readonly SampleLayer[];
  /** Files in flight at once (default 4: leaves connections for the rest of the page). */
  readonly concurrency?: number;
  readonly fetch?: SampleFetch;
  readonly decoder?: SampleDecoder<B>;
  /**
   * Applied to each decoded buffer before it is kept (default: kept as decoded). The app
   * passes `limitSample` on a device short of memory.
   */
  readonly reduce?: (buffer: B) => B;
}

/** How `limitSample` trims a sample. */
export interface SampleLimit {
  /** Seconds kept after the start (the onset is within the first 20 ms); the last LIMIT_FADE_S fade out. */
  readonly maxSeconds: number;
  /** Mix the channels down to one. */
  readonly mono: boolean;
}

/** The fade at a cut tail: long enough not to click, and gentle for a bass note still ringing. */
export const LIMIT_FADE_S = 1;
/** The mono mix-down is brought to the stereo's loudness over this much of its start (as SampleLayer.levelDb). */
const LOUDNESS_WINDOW_S = 0.3;
/** At most this gain (12 dB) for a mix-down whose channels cancel out. */
const MAX_MONO_GAIN = 4;

/**
 * A copy of `src` at most `limit.maxSeconds` long, its last LIMIT_FADE_S fading out linearly
 * (a cut tail never clicks), mixed down to mono when `limit.mono`: the channels' mean, then
 * brought back to the stereo's loudness over its first 300 ms, since the two microphones of a
 * recorded piano partly cancel (by 0.5–8.6 dB, median 2.2, in these files), which would make
 * some keys quieter than their neighbours and than SampleLayer.levelDb says. `make(channels, length,
 * sampleRate)` makes the empty buffer, silent (an AudioBuffer in the app). Decoded, the 90
 * Salamander files take 420 MiB as 44.1 kHz stereo floats; capped at 10 s in mono, 129 MiB
 * (docs/audio.md "Memory"). `src` is returned as it is when there is nothing to trim.
 */
export function limitSample<B extends PcmBuffer>(src: B, limit: SampleLimit, make: (channels: number, length: number, sampleRate: number) => B): B {
  const length = Math.min(src.length, Math.max(1, Math.round(limit.maxSeconds * src.sampleRate)));
  const channels = limit.mono ? 1 : src.numberOfChannels;
  if (length === src.length && channels === src.numberOfChannels) return src;
  const out = make(channels, length, src.sampleRate);
  // Only a cut tail fades: a sample that already ends within the limit ends as recorded.
  const fade = length < src.length ? Math.min(length, Math.round(LIMIT_FADE_S * src.sampleRate)) : 0;
  const fadeFrom = length - fade;
  const perFadeStep = fade > 0 ? 1 / fade : 0;
  const count = src.numberOfChannels;
  const ins: Float32Array[] = [];
  for (let k = 0; k < count; k++) ins.push(src.getChannelData(k));
  if (!limit.mono) {
    for (let c = 0; c < channels; c++) {
      const d = out.getChannelData(c);
      d.set(ins[c].subarray(0, length));
      for (let i = fadeFrom; i < length; i++) d[i] *= (length - i) * perFadeStep;
    }
    return out;
  }
  // The gain that gives the channels' mean the loudness of the channels themselves, over the
  // first LOUDNESS_WINDOW_S; then one pass writes the scaled mean and the fade. This runs on
  // the main thread once per sample (a few ms for a 26 s one), so it reads each input once.
  const span = Math.min(length, Math.round(LOUDNESS_WINDOW_S * src.sampleRate));
  let channelPower = 0;
  let meanPower = 0;
  for (let i = 0; i < span; i++) {
    let sum = 0;
    for (let k = 0; k < count; k++) {
      const x = ins[k][i];
      sum += x;
      channelPower += x * x;
    }
    meanPower += sum * sum;
  }
  channelPower /= count;
  meanPower /= count * count;
  const gain = meanPower > 0 ? Math.min(MAX_MONO_GAIN, Math.sqrt(channelPower / meanPower)) : 1;
  const scale = gain / count;
  const d = out.getChannelData(0);
  if (count === 2) {
    const l = ins[0];
    const r = ins[1];
    for (let i = 0; i < fadeFrom; i++) d[i] = (l[i] + r[i]) * scale;
    for (let i = fadeFrom; i < length; i++) d[i] = (l[i] + r[i]) * scale * (length - i) * perFadeStep;
  } else {
    for (let i = 0; i < length; i++) {
      let sum = 0;
      for (let k = 0; k < count; k++) sum += ins[k][i];
      d[i] = sum * scale * (i < fadeFrom ? 1 : (length - i) * perFadeStep);
    }
  }
  return out;
}

/** The onset threshold: −50 dBFS, well under any strike, well over MP3 noise. */
const ONSET_THRESHOLD = 0.003;
/** Start this much before the onset, so the attack's first wave is not cut. */
const ONSET_LEAD_S = 0.001;

/** Seconds of leading silence in `buf` before the first sample above −50 dBFS, less 1 ms. */
export function onsetOffset(buf: PcmBuffer): number {
  let first = buf.length;
  for (let c = 0; c < buf.numberOfChannels; c++) {
    const d = buf.getChannelData(c);
    const n = first < d.length ? first : d.length;
    for (let i = 0; i < n; i++) {
      if (d[i] > ONSET_THRESHOLD || d[i] < -ONSET_THRESHOLD) {
        first = i;
        break;
      }
    }
  }
  if (first >= buf.length) return 0;
  const s = first / buf.sampleRate - ONSET_LEAD_S;
  return s > 0 ? s : 0;
}

/** Index of the layer that loads first: the one nearest velocity 0.5, what most music plays. */
export function primaryLayer(layers: readonly SampleLayer[]): number {
  let best = 0;
  for (let i = 1; i < layers.length; i++) {
    if (Math.abs(layers[i].velocity - 0.5) < Math.abs(layers[best].velocity - 0.5)) best = i;
  }
  return best;
}

/** Sample indices from middle C outwards: C4, D#4, A3, F#4, F#3, … */
export function middleOut(): number[] {
  const c4 = SAMPLE_NOTES.indexOf(60);
  const out: number[] = [c4];
  for (let k = 1; out.length < SAMPLE_NOTES.length; k++) {
    if (c4 + k < SAMPLE_NOTES.length) out.push(c4 + k);
    if (c4 - k >= 0) out.push(c4 - k);
  }
  return out;
}

export interface LoadJob {
  readonly layer: number;
  readonly sample: number;
}

/** The order files are fetched in: the primary layer middle-out, then the others, key by key middle-out. */
export function loadOrder(layers: readonly SampleLayer[]): LoadJob[] {
  const p = primaryLayer(layers);
  const keys = middleOut();
  const jobs: LoadJob[] = keys.map((sample) => ({ layer: p, sample }));
  for (const sample of keys) {
    for (let l = 0; l < layers.length; l++) if (l !== p) jobs.push({ layer: l, sample });
  }
  return jobs;
}

type OfflineCtor = new (channels: number, length: number, sampleRate: number) => BaseAudioContext;

function defaultDecoder(): SampleDecoder<AudioBuffer> | null {
  const g = globalThis as { OfflineAudioContext?: OfflineCtor; webkitOfflineAudioContext?: OfflineCtor };
  const Ctor = g.OfflineAudioContext ?? g.webkitOfflineAudioContext;
  if (Ctor === undefined) return null;
  try {
    // 44.1 kHz: the files' own rate, so decoding does not resample them.
    return new Ctor(2, 1, 44100);
  } catch {
    return null;
  }
}

function rethrowLater(e: unknown): void {
  // A broken progress callback must not stop the loading; let the console show it.
  setTimeout(() => {
    throw e;
  }, 0);
}

export class SampleBank<B extends PcmBuffer = AudioBuffer> {
  readonly layers: readonly SampleLayer[];
  private readonly samples: (DecodedSample<B> | null)[];
  private readonly concurrency: number;
  private readonly fetchFile: SampleFetch | null;
  private decoder: SampleDecoder<B> | null;
  private readonly reduce: ((buffer: B) => B) | null;
  private loaded = 0;
  private bytes = 0;
  private largest = 0;
  private failed = 0;
  private loading: Promise<SamplerProgress> | null = null;

  /** `baseUrl` ends with "/" and holds the served files (`new URL(SAMPLES_PATH, document.baseURI).href`). */
  constructor(
    readonly baseUrl: string,
    options: SampleBankOptions<B> = {},
  ) {
    this.layers = options.layers ?? SALAMANDER_LAYERS;
    this.samples = new Array<DecodedSample<B> | null>(this.layers.length * SAMPLE_NOTES.length).fill(null);
    this.concurrency = Math.max(1, Math.round(options.concurrency ?? 4));
    const f = options.fetch ?? (typeof globalThis.fetch === 'function' ? (globalThis.fetch.bind(globalThis) as SampleFetch) : null);
    this.fetchFile = f;
    this.decoder = options.decoder ?? null;
    this.reduce = options.reduce ?? null;
  }

  /** Bytes of decoded audio held (32-bit samples): what the loaded samples cost in memory. */
  get pcmBytes(): number {
    return this.bytes;
  }

  /** Bytes of the largest sample held. */
  get largestSampleBytes(): number {
    return this.largest;
  }

  get progress(): SamplerProgress {
    return { loaded: this.loaded, total: this.samples.length, failed: this.failed };
  }

  /** Every sampled key has at least one layer: the whole keyboard plays from samples. */
  get ready(): boolean {
    for (let s = 0; s < SAMPLE_NOTES.length; s++) if (!this.covers(s)) return false;
    return true;
  }

  /** Has any layer of sample `sampleIndex` loaded? */
  covers(sampleIndex: number): boolean {
    for (let l = 0; l < this.layers.length; l++) if (this.has(l, sampleIndex)) return true;
    return false;
  }

  has(layerIndex: number, sampleIndex: number): boolean {
    return this.samples[layerIndex * SAMPLE_NOTES.length + sampleIndex] !== null;
  }

  sample(layerIndex: number, sampleIndex: number): DecodedSample<B> | null {
    return this.samples[layerIndex * SAMPLE_NOTES.length + sampleIndex] ?? null;
  }

  url(layerIndex: number, sampleIndex: number): string {
    return this.baseUrl + servedFile(this.layers[layerIndex].layer, sampleIndex);
  }

  /**
   * Fetch and decode every file; resolves (never rejects) when all have loaded or
   * failed, or when `signal` aborts. Calling it again returns the same promise.
   */
  load(onProgress?: (p: SamplerProgress) => void, signal?: AbortSignal): Promise<SamplerProgress> {
    this.loading ??= this.run(onProgress, signal);
    return this.loading;
  }

  private async run(onProgress: ((p: SamplerProgress) => void) | undefined, signal: AbortSignal | undefined): Promise<SamplerProgress> {
    const jobs = loadOrder(this.layers);
    const tell = (): void => {
      if (onProgress === undefined) return;
      try {
        onProgress(this.progress);
      } catch (e) {
        rethrowLater(e);
      }
    };
    tell();
    let next = 0;
    const worker = async (): Promise<void> => {
      while (next < jobs.length && signal?.aborted !== true) {
        const job = jobs[next++];
        const ok = await this.loadOne(job, signal);
        if (ok === null) return; // aborted
        if (ok) this.loaded++;
        else this.failed++;
        tell();
      }
    };
    const workers: Promise<void>[] = [];
    for (let i = 0; i < this.concurrency; i++) workers.push(worker());
    await Promise.all(workers);
    return this.progress;
  }

  /** True when loaded, false when failed, null when aborted. */
  private async loadOne(job: LoadJob, signal: AbortSignal | undefined): Promise<boolean | null> {
    try {
      if (this.fetchFile === null) return false;
      const res = await this.fetchFile(this.url(job.layer, job.sample), signal === undefined ? {} : { signal });
      if (!res.ok) return false;
      const data = await res.arrayBuffer();
      this.decoder ??= defaultDecoder() as SampleDecoder<B> | null;
      if (this.decoder === null) return false;
      const decoded = await this.decoder.decodeAudioData(data);
      if (signal?.aborted === true) return null;
      const buffer = this.reduce === null ? decoded : this.reduce(decoded);
      // The onset from the buffer as decoded: a mix-down whose channels cancel could cross the
      // threshold a little later. Reducing never moves the start.
      this.samples[job.layer * SAMPLE_NOTES.length + job.sample] = { buffer, offset: onsetOffset(decoded) };
      const bytes = 4 * buffer.length * buffer.numberOfChannels;
      this.bytes += bytes;
      if (bytes > this.largest) this.largest = bytes;
      return true;
    } catch {
      // Network error, 404, bad data, or the abort itself: counted, not thrown.
      return signal?.aborted === true ? null : false;
    }
  }
}
