// The worker entry: a thin shell around the tested WorkerHost (STYLE.md).
import { WorkerHost } from './host.ts';
import type { FromWorker } from './protocol.ts';

interface WorkerScope {
  postMessage(msg: FromWorker, transfer: Transferable[]): void;
  addEventListener(type: 'message', fn: (e: MessageEvent<unknown>) => void): void;
}
const scope = self as unknown as WorkerScope;
let pageTimeOrigin = performance.timeOrigin;

const host = new WorkerHost({
  now: () => (performance.timeOrigin - pageTimeOrigin + performance.now()) / 1000,
  cpuNow: () => performance.now(),
  post: (msg, transfer) => scope.postMessage(msg, transfer ?? []),
  schedule: (fn, ms) => {
    setTimeout(fn, ms);
  },
});

scope.addEventListener('message', (e) => {
  const d = e.data as { type?: unknown; pageTimeOrigin?: unknown };
  if (d !== null && typeof d === 'object' && d.type === 'init' && typeof d.pageTimeOrigin === 'number' && Number.isFinite(d.pageTimeOrigin)) {
    pageTimeOrigin = d.pageTimeOrigin;
  }
  host.handleMessage(e.data);
});
