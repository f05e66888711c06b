// The NGSIM half of the worker: its METHODS table, merged into www/worker.js's (one dispatch,
// www/worker-bridge.js). The page starts one worker just for NGSIM (www/ngsim.js) so the
// loaded files stay in its wasm memory between messages; only what each file's filter kept
// is held.
//
// A file is streamed from `File.slice()` reads (the next chunk is read while the current one
// is parsed) into an NgsimLoad, so a 1.5 GB file never sits in memory. A load yields between
// chunks, so an `ngsim-cancel` message is seen and the load stops there; what was loaded
// before stays.
//
// The requests and results are METHODS's (below); a load posts `ngsim-progress {id, bytes,
// total, rowsKept, ms}` between chunks. Errors: {type: 'error', id, error: {message, problem,
// cancelled, panic}} (www/worker.js's words; a wasm panic makes the page start a fresh worker).
import {
  NgsimLoad, checkExperimentFiles, collapseCurves, importExperiment, ngsimBenchText, ngsimSample, wasmMemoryBytes,
} from './pkg/platoon_lab.js';
import { transfer } from './worker-bridge.js';

/** The worker's global scope (the page's type check knows the DOM's Window only). */
const scope = /** @type {any} */ (self);

const CHUNK = 4 << 20;
/** Reads in flight while a chunk is parsed. */
const READ_AHEAD = 2;
const PROGRESS_MS = 100;

/** fileId -> {dataset, lane, laneKey}; the wasm objects are freed when replaced. */
const files = new Map();
/** Ids of loads asked to stop. */
const cancelled = new Set();

class Cancelled extends Error {
  constructor() {
    super('cancelled');
    this.cancelled = true;
  }
}

/** @typedef {[number, number]} At a point of the lane diagram: time s, position m */

async function load({ id, file, fileId, options, chunk = CHUNK, depth = READ_AHEAD }) {
  const total = file.size;
  const loader = new NgsimLoad(options);
  let finished = false;
  try {
    let offset = 0;
    let asked = 0;
    const reads = [];
    const ask = () => {
      while (reads.length < depth && asked < total) {
        reads.push(file.slice(asked, Math.min(asked + chunk, total)).arrayBuffer());
        asked = Math.min(asked + chunk, total);
      }
    };
    ask();
    let lastPost = 0;
    let feedMs = 0;
    const t0 = performance.now();
    while (reads.length) {
      const buf = await reads.shift();
      if (cancelled.has(id)) throw new Cancelled();
      offset += buf.byteLength;
      ask();
      const f0 = performance.now();
      loader.feed(new Uint8Array(buf));
      const now = performance.now();
      feedMs += now - f0;
      if (now - lastPost > PROGRESS_MS) {
        scope.postMessage({ type: 'ngsim-progress', id, bytes: offset, total, rowsKept: loader.rowsKept, ms: now - t0 });
        lastPost = now;
      }
    }
    // Let a cancel sent during the last chunk arrive before the (long) finish.
    await new Promise((resolve) => { setTimeout(resolve, 0); });
    if (cancelled.has(id)) throw new Cancelled();
    finished = true; // finish() takes the loader, whether it succeeds or throws
    const f0 = performance.now();
    const dataset = loader.finish();
    const finishMs = performance.now() - f0;
    const summary = dataset.summary();
    const empty = dataset.emptyFilter() ?? null; // the core's words for a filter that kept nothing
    /** @type {Record<number, number[]>} */
    const keptLanes = {};
    summary.periods.forEach((_, p) => {
      const lanes = Array.from(dataset.keptLanes(p));
      if (lanes.length) keptLanes[p] = lanes;
    });
    const parseMs = performance.now() - t0;
    if (options?.filter?.summary_only) {
      dataset.free();
    } else {
      forget(fileId);
      files.set(fileId, { dataset, lane: null });
    }
    return { summary, keptLanes, empty, timing: { totalMs: parseMs, feedMs, finishMs } };
  } finally {
    cancelled.delete(id);
    if (!finished) loader.free();
  }
}

function forget(fileId) {
  const f = files.get(fileId);
  if (!f) return;
  f.lane?.free();
  f.dataset.free();
  files.delete(fileId);
}

function entry(fileId) {
  const f = files.get(fileId);
  if (!f) throw new Error('that file is no longer loaded; load it again');
  return f;
}

function lane({ fileId, period, lane: laneId, options }) {
  const f = entry(fileId);
  const next = f.dataset.lane(period, laneId, options);
  f.lane?.free();
  f.lane = next;
  const data = next.data();
  const vehicles = next.vehicles();
  f.laneVehicles = vehicles;
  const candidates = next.candidates();
  // Why none qualifies, with the core's counts (src/ngsim/platoon.rs candidate_shortfall).
  const shortfall = candidates.length === 0 ? next.noCandidates() : null;
  return transfer({ data, vehicles, candidates, shortfall },
    [data.t, data.y, data.v, data.start, data.end, data.flags, data.vehicleId, data.laneVehicle].map((a) => a.buffer));
}

/** @param {{fileId: number, leader?: number, at?: At}} msg */
function platoon({ fileId, leader, at }) {
  const f = entry(fileId);
  if (!f.lane) throw new Error('no lane diagram is open for this file');
  let i = leader;
  if (at) {
    i = f.lane.vehicleNear(at[0], at[1]);
    if (i === undefined) throw new Error(`no vehicle on the lane within 0.5 s of t = ${at[0].toFixed(1)} s`);
  }
  const p = f.lane.platoon(i);
  return transfer({ platoon: p }, [p.leaderTrace.t.buffer, p.leaderTrace.v.buffer]);
}

/** The speed field of a lane of a loaded file (the core's lane_field): the CLI's
 *  `field --ngsim … --json` document. */
function field({ fileId, period, lane, request }) {
  const f = entry(fileId);
  return { field: f.dataset.speedField(period, lane, request ?? undefined) };
}

function near({ fileId, at }) {
  const f = files.get(fileId);
  const i = f?.lane?.vehicleNear(at[0], at[1]);
  return { vehicle: i === undefined ? null : f.laneVehicles[i] };
}

async function experiment({ files, options }) {
  // Experiment files are read whole: their count and sizes are checked by the core first.
  checkExperimentFiles(files.map((f) => f.name), files.map((f) => f.size));
  const bytes = [];
  for (const f of files) bytes.push(new Uint8Array(await f.arrayBuffer()));
  const result = importExperiment(bytes, options);
  return transfer({ result }, [result.time.buffer, result.leader.buffer]);
}

function sample({ model, seed }) {
  const s = ngsimSample(model, seed);
  const { text, ...info } = s;
  const file = new File([text], `ngsim-sample-${model}-seed-${seed}.txt`, { type: 'text/plain' });
  return { file, info };
}

/** Parser throughput on the benchmark's text file, fed from JS in `chunk`-byte pieces as a
 *  load is (the copy into wasm memory included): best of `runs`. */
function bench({ megabytes, chunk = CHUNK, runs = 3 }) {
  const text = ngsimBenchText(megabytes * 1e6);
  const times = [];
  let rows = 0;
  for (let r = 0; r < runs; r += 1) {
    const t0 = performance.now();
    const loader = new NgsimLoad({ file_name: 'bench.txt' });
    for (let off = 0; off < text.length; off += chunk) loader.feed(text.subarray(off, off + chunk));
    const ds = loader.finish();
    times.push(performance.now() - t0);
    rows = ds.summary().rows;
    ds.free();
  }
  const best = Math.min(...times);
  return {
    result: {
      bytes: text.length, rows, chunk, runs_ms: times, best_ms: best, mb_per_s: text.length / 1e6 / (best / 1000),
      wasm_memory_bytes: wasmMemoryBytes(),
    },
  };
}

/**
 * The NGSIM worker's methods, by request type: each takes the request (`id` and the fields
 * named) and returns the result the page receives.
 */
export const METHODS = {
  /** A file streamed into the worker's memory (the page's filter applied); progress between chunks.
   *  @param {{id: number, file: File, fileId: number, options: any, chunk?: number, depth?: number}} msg
   *  @returns {Promise<{summary: any, keptLanes: Record<number, number[]>, empty: any, timing: {totalMs: number, feedMs: number, finishMs: number}}>} */
  'ngsim-load': (msg) => load(msg),
  /** Stops load `target` at its next chunk (a message without `id`: no reply).
   *  @param {{target: number}} msg */
  'ngsim-cancel': (msg) => { cancelled.add(msg.target); },
  /** Frees a loaded file. @param {{fileId: number}} msg @returns {{}} */
  'ngsim-forget': (msg) => { forget(msg.fileId); return {}; },
  /** A lane's diagram: typed arrays (transferred), its vehicles and platoon candidates.
   *  @param {{fileId: number, period: number, lane: number, options: any}} msg
   *  @returns {{data: any, vehicles: any[], candidates: any[], shortfall: any}} */
  'ngsim-lane': (msg) => lane(msg),
  /** The platoon led by vehicle `leader`, or by the vehicle nearest `at`, of the open lane.
   *  @param {{fileId: number, leader?: number, at?: At}} msg @returns {{platoon: any}} */
  'ngsim-platoon': (msg) => platoon(msg),
  /** The open lane's vehicle near `at`, or null (a hover read-out).
   *  @param {{fileId: number, at: At}} msg @returns {{vehicle: any}} */
  'ngsim-near': (msg) => near(msg),
  /** A lane's speed field (the CLI's `field --ngsim … --json` document).
   *  @param {{fileId: number, period: number, lane: number, request: any}} msg @returns {{field: any}} */
  'ngsim-field': (msg) => field(msg),
  /** Platoon curves collapsed onto one (the core's collapseCurves).
   *  @param {{curves: any, fixed?: (number | null)[], shifts?: any}} msg @returns {{collapse: any}} */
  'ngsim-collapse': (msg) => ({ collapse: collapseCurves(msg.curves, msg.fixed, msg.shifts) }),
  /** An experiment's platoon files read by the core (importExperiment).
   *  @param {{files: File[], options: any}} msg @returns {Promise<{result: any}>} */
  'ngsim-experiment': (msg) => experiment(msg),
  /** A simulated NGSIM-format file of `model` (the sample), with what it holds.
   *  @param {{model: string, seed: number}} msg @returns {{file: File, info: any}} */
  'ngsim-sample': (msg) => sample(msg),
  /** The parser's throughput. @param {{megabytes: number, chunk?: number, runs?: number}} msg @returns {{result: any}} */
  'ngsim-bench': (msg) => bench(msg),
  /** The worker's wasm memory, bytes. @param {object} [_msg] @returns {{bytes: number}} */
  'ngsim-memory': (_msg) => ({ bytes: wasmMemoryBytes() }),
};
