import { describe, expect, it } from 'vitest';
import {
  limitSample,
  LIMIT_FADE_S,
  loadOrder,
  middleOut,
  onsetOffset,
  primaryLayer,
  SampleBank,
  type FetchedFile,
  type PcmBuffer,
  type SamplerProgress,
} from '../../../src/audio/bank.ts';
import { SALAMANDER_LAYERS, SAMPLE_NOTES, SAMPLES_PATH, servedFile } from '../../../src/audio/salamander.ts';

const RATE = 1000;

function pcm(leadingSilence: number, length = 2000, channels = 1): PcmBuffer {
  const data = new Float32Array(length);
  for (let i = leadingSilence; i < length; i++) data[i] = 0.5 * Math.sin(i / 3);
  return {
    sampleRate: RATE,
    length,
    duration: length / RATE,
    numberOfChannels: channels,
    getChannelData: () => data,
  };
}

/** A server holding every file (each body names its file), but `missing` ones answer 404. */
function server(missing: ReadonlySet<string> = new Set()) {
  const requested: string[] = [];
  const fetch = async (url: string, init: { signal?: AbortSignal }): Promise<FetchedFile> => {
    requested.push(url);
    await new Promise((r) => setTimeout(r, 1));
    if (init.signal?.aborted === true) throw new DOMException('aborted', 'AbortError');
    const name = url.slice(url.lastIndexOf('/') + 1);
    return {
      ok: !missing.has(name),
      status: missing.has(name) ? 404 : 200,
      arrayBuffer: async () => new TextEncoder().encode(name).buffer as ArrayBuffer,
    };
  };
  const decoder = {
    decodeAudioData: async (data: ArrayBuffer): Promise<PcmBuffer> => {
      const name = new TextDecoder().decode(data);
      if (name.startsWith('A0')) throw new Error('corrupt');
      return pcm(12);
    },
  };
  return { fetch, decoder, requested };
}

const BASE = `http://app.test/${SAMPLES_PATH}`;

describe('load order (issue 4 item 6: usable early)', () => {
  it('fetches the medium layer first, from middle C outwards, then fills in the other layers', () => {
    const order = loadOrder(SALAMANDER_LAYERS);
    expect(order).toHaveLength(SALAMANDER_LAYERS.length * SAMPLE_NOTES.length);
    const medium = primaryLayer(SALAMANDER_LAYERS);
    expect(SALAMANDER_LAYERS[medium].layer).toBe(10);
    const first = order.slice(0, SAMPLE_NOTES.length);
    expect(first.every((j) => j.layer === medium)).toBe(true);
    expect(SAMPLE_NOTES[first[0].sample]).toBe(60);
    // after 8 files, every key from D#3 to C5 has its own sample
    const early = new Set(first.slice(0, 8).map((j) => SAMPLE_NOTES[j.sample]));
    for (const n of [51, 54, 57, 60, 63, 66, 69, 72]) expect(early.has(n)).toBe(true);
    // each file once
    expect(new Set(order.map((j) => `${j.layer}:${j.sample}`)).size).toBe(order.length);
  });

  it('visits every sampled key once, by distance from middle C', () => {
    const keys = middleOut();
    expect([...keys].sort((a, b) => a - b)).toEqual(SAMPLE_NOTES.map((_, i) => i));
    const dist = keys.map((k) => Math.abs(SAMPLE_NOTES[k] - 60));
    for (let i = 1; i < dist.length; i++) expect(dist[i]).toBeGreaterThanOrEqual(dist[i - 1]);
  });
});

describe('onset', () => {
  it('skips the leading silence of a file, less a millisecond', () => {
    expect(onsetOffset(pcm(12))).toBeCloseTo(0.011, 9);
    expect(onsetOffset(pcm(0))).toBe(0);
    expect(onsetOffset(pcm(2000))).toBe(0); // silent throughout: play from the start
  });
});

describe('loading', () => {
  it('loads every file, reporting progress after each, and counts failures without throwing', async () => {
    const { fetch, decoder, requested } = server(new Set([servedFile(16, 5)]));
    const bank = new SampleBank<PcmBuffer>(BASE, { fetch, decoder, concurrency: 3 });
    const seen: SamplerProgress[] = [];
    const done = await bank.load((p) => seen.push(p));
    const total = SALAMANDER_LAYERS.length * SAMPLE_NOTES.length;
    // one 404 (C3v16 … index 5) and three corrupt A0 files
    expect(done).toEqual({ loaded: total - 4, total, failed: 4 });
    expect(requested).toHaveLength(total);
    expect(requested[0]).toBe(`${BASE}C4v10.mp3`);
    expect(seen[0]).toEqual({ loaded: 0, total, failed: 0 });
    for (let i = 1; i < seen.length; i++) {
      expect(seen[i].loaded + seen[i].failed).toBe(seen[i - 1].loaded + seen[i - 1].failed + 1);
    }
    expect(bank.has(1, SAMPLE_NOTES.indexOf(60))).toBe(true);
    expect(bank.sample(1, SAMPLE_NOTES.indexOf(60))?.offset).toBeCloseTo(0.011, 9);
    expect(bank.has(2, 5)).toBe(false);
    expect(bank.covers(0)).toBe(false); // every A0 failed
    expect(bank.ready).toBe(false);
  });

  it('is ready when every key has a layer, and a second load is the same load', async () => {
    const { fetch, requested } = server();
    const layers = SALAMANDER_LAYERS.slice(1, 2);
    const okDecoder = { decodeAudioData: async (): Promise<PcmBuffer> => pcm(0) };
    const bank = new SampleBank<PcmBuffer>(BASE, { fetch, decoder: okDecoder, layers });
    expect(bank.ready).toBe(false);
    const a = bank.load();
    expect(bank.load()).toBe(a);
    await a;
    expect(bank.ready).toBe(true);
    expect(requested).toHaveLength(SAMPLE_NOTES.length);
  });

  it('stops when aborted, without counting the aborted files as failures', async () => {
    const { fetch, decoder, requested } = server();
    const bank = new SampleBank<PcmBuffer>(BASE, { fetch, decoder, concurrency: 2 });
    const ac = new AbortController();
    const done = await bank.load((p) => {
      if (p.loaded === 5) ac.abort();
    }, ac.signal);
    expect(done.failed).toBe(0);
    expect(done.loaded).toBeGreaterThanOrEqual(5);
    expect(done.loaded).toBeLessThan(8);
    expect(requested.length).toBeLessThan(10);
  });

  it('counts every file as failed when there is no network at all', async () => {
    const fetch = async (): Promise<FetchedFile> => {
      throw new TypeError('Failed to fetch');
    };
    const bank = new SampleBank<PcmBuffer>(BASE, { fetch, decoder: { decodeAudioData: async () => pcm(0) } });
    const done = await bank.load();
    expect(done.failed).toBe(done.total);
    expect(done.loaded).toBe(0);
  });
});

/** A buffer with its own data per channel (a silent one, as AudioBuffer makes, when `fill` is omitted). */
function buffer(channels: number, length: number, rate: number, fill?: (channel: number, i: number) => number): PcmBuffer {
  const data = Array.from({ length: channels }, (_, c) => Float32Array.from({ length }, (_, i) => (fill === undefined ? 0 : fill(c, i))));
  return { sampleRate: rate, length, duration: length / rate, numberOfChannels: channels, getChannelData: (c) => data[c] };
}

describe('limitSample (the samples on a device short of memory)', () => {
  const make = (channels: number, length: number, rate: number) => buffer(channels, length, rate);
  const rate = 100;
  // Stereo, 20 s: left 0.4, right 0.2 (so the mix-down is 0.3), each with a slow wave on top.
  const long = buffer(2, 20 * rate, rate, (c, i) => (c === 0 ? 0.4 : 0.2) + 0.1 * Math.sin(i / 7));

  const rms = (x: Float32Array, n: number) => Math.sqrt(x.subarray(0, n).reduce((a, v) => a + v * v, 0) / n);
  const window = 0.3 * rate;

  it('keeps the first 10 s in mono, the two channels mixed down at the stereo loudness, and fades the cut tail out', () => {
    const out = limitSample(long, { maxSeconds: 10, mono: true }, make);
    expect(out.numberOfChannels).toBe(1);
    expect(out.length).toBe(10 * rate);
    const d = out.getChannelData(0);
    // The channels' mean, scaled by one gain…
    const gain = d[0] / 0.3;
    const fadeFrom = out.length - LIMIT_FADE_S * rate;
    for (let i = 0; i < fadeFrom; i += 37) expect(d[i]).toBeCloseTo(gain * (0.3 + 0.1 * Math.sin(i / 7)), 6);
    // …that gives it the loudness the two channels had over the first 300 ms.
    const stereo = Math.sqrt((rms(long.getChannelData(0), window) ** 2 + rms(long.getChannelData(1), window) ** 2) / 2);
    expect(rms(d, window)).toBeCloseTo(stereo, 6);
    expect(gain).toBeGreaterThan(1);
    // The fade: linear from full level to nothing, so the cut never clicks.
    for (let i = fadeFrom; i < out.length; i++) {
      const full = gain * (0.3 + 0.1 * Math.sin(i / 7));
      expect(d[i]).toBeCloseTo((full * (out.length - i)) / (LIMIT_FADE_S * rate), 6);
    }
    expect(Math.abs(d[out.length - 1])).toBeLessThan(0.01);
  });

  it('brings back a mix-down whose channels cancel, up to 12 dB, and leaves silence silent', () => {
    // Two microphones out of phase: their mean is a tenth of either.
    const opposed = buffer(2, 2 * rate, rate, (c, i) => (c === 0 ? 1 : -0.8) * Math.sin(i / 5));
    const out = limitSample(opposed, { maxSeconds: 10, mono: true }, make);
    expect(rms(out.getChannelData(0), window) / rms(opposed.getChannelData(0).map((v, i) => (v + opposed.getChannelData(1)[i]) / 2), window)).toBeCloseTo(4, 6);
    const silent = limitSample(buffer(2, rate, rate), { maxSeconds: 10, mono: true }, make);
    expect(silent.getChannelData(0).every((v) => v === 0)).toBe(true);
  });

  it('keeps both channels when only the length is limited, and leaves a short sample whole', () => {
    const stereo = limitSample(long, { maxSeconds: 10, mono: false }, make);
    expect(stereo.numberOfChannels).toBe(2);
    expect(stereo.getChannelData(0)[5]).toBeCloseTo(0.4 + 0.1 * Math.sin(5 / 7), 6);
    expect(stereo.getChannelData(1)[5]).toBeCloseTo(0.2 + 0.1 * Math.sin(5 / 7), 6);
    const short = buffer(2, 3 * rate, rate, () => 0.5);
    const mono = limitSample(short, { maxSeconds: 10, mono: true }, make);
    expect(mono.length).toBe(short.length);
    // Not cut, so not faded: it ends as recorded (equal channels: the mean needs no gain).
    expect(mono.getChannelData(0)[short.length - 1]).toBeCloseTo(0.5, 6);
    expect(limitSample(short, { maxSeconds: 10, mono: false }, make), 'nothing to trim: the same buffer').toBe(short);
  });

  it('is what the bank keeps and counts when it is given as `reduce`', async () => {
    const { fetch } = server();
    const decoder = { decodeAudioData: async () => buffer(2, 20 * rate, rate, () => 0.25) };
    const full = new SampleBank<PcmBuffer>(BASE, { fetch, decoder });
    const small = new SampleBank<PcmBuffer>(BASE, { fetch, decoder, reduce: (b) => limitSample(b, { maxSeconds: 10, mono: true }, make) });
    await Promise.all([full.load(), small.load()]);
    expect(small.sample(0, 0)!.buffer.numberOfChannels).toBe(1);
    expect(small.sample(0, 0)!.buffer.length).toBe(10 * rate);
    expect(full.pcmBytes).toBe(90 * 4 * 2 * 20 * rate);
    expect(small.pcmBytes).toBe(90 * 4 * 10 * rate);
  });
});
