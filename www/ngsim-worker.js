// The NGSIM half of the worker (imported by www/worker.js, which routes every `ngsim-*` message
// here). The page starts one worker just for NGSIM (www/ngsim.js) so the loaded files stay in
// its wasm memory between messages; only what each file's filter kept is held.
//
// A file is streamed from `File.slice()` reads (the next chunk is read while the current one
// is parsed) into an NgsimLoad, so a 1.5 GB file never sits in memory. A load yields between
// chunks, so an `ngsim-cancel` message is seen and the load stops there; what was loaded
// before stays.
//
// Messages in (each with `id`; the reply has the same id):
//   ngsim-load {file, fileId, options}        -> ngsim-progress {bytes, total, rowsKept, ms}...,
//                                                ngsim-loaded {summary, keptLanes: {period: [lanes]}, empty,
//                                                timing: {totalMs, feedMs, finishMs}}
//   ngsim-cancel {target}                     (the id of the load to stop; no reply)
//   ngsim-forget {fileId}                     -> ngsim-done
//   ngsim-lane {fileId, period, lane, options} -> ngsim-lane {data (typed arrays, transferred),
//                                                vehicles, candidates}
//   ngsim-platoon {fileId, leader | at: [t, y]} -> ngsim-platoon {platoon}
//   ngsim-collapse {curves, fixed?, shifts?}  -> ngsim-collapse {collapse}
//   ngsim-experiment {files, options}         -> ngsim-experiment {result} (importExperiment's)
//   ngsim-sample {model, seed}                -> ngsim-sample {file: File, info}
//   ngsim-near {fileId, at: [t, y]}           -> ngsim-near {vehicle: LaneVehicle | null}
//   ngsim-field {fileId, period, lane, request} -> ngsim-field {field} (the lane's speed field)
//   ngsim-bench {megabytes, chunk}            -> ngsim-bench {result}
// Errors: {type: 'error', id, error: {message, problem?, cancelled?}}; a wasm panic is rethrown
// to worker.js, which reports it (the page then starts a fresh worker).
import {
  NgsimLoad, checkExperimentFiles, collapseCurves, importExperiment, ngsimBenchText, ngsimSample, wasmMemoryBytes,
} from './pkg/platoon_lab.js';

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

function reply(id, type, body, transfer = []) {
  scope.postMessage({ type, id, ...body }, transfer);
}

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
        reply(id, 'ngsim-progress', { bytes: offset, total, rowsKept: loader.rowsKept, ms: now - t0 });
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
    reply(id, 'ngsim-loaded', { summary, keptLanes, empty, timing: { totalMs: parseMs, feedMs, finishMs } });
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

function lane({ id, fileId, period, lane: laneId, options }) {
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
  reply(id, 'ngsim-lane', { data, vehicles, candidates, shortfall },
    [data.t, data.y, data.v, data.start, data.end, data.flags, data.vehicleId, data.laneVehicle].map((a) => a.buffer));
}

function platoon({ id, fileId, leader, at }) {
  const f = entry(fileId);
  if (!f.lane) throw new Error('no lane diagram is open for this file');
  let i = leader;
  if (at) {
    i = f.lane.vehicleNear(at[0], at[1]);
    if (i === undefined) throw new Error(`no vehicle on the lane within 0.5 s of t = ${at[0].toFixed(1)} s`);
  }
  const p = f.lane.platoon(i);
  reply(id, 'ngsim-platoon', { platoon: p }, [p.leaderTrace.t.buffer, p.leaderTrace.v.buffer]);
}

/** The speed field of a lane of a loaded file (the core's lane_field): the CLI's
 *  `field --ngsim … --json` document. */
function field({ id, fileId, period, lane, request }) {
  const f = entry(fileId);
  reply(id, 'ngsim-field', { field: f.dataset.speedField(period, lane, request ?? undefined) });
}

function near({ id, fileId, at }) {
  const f = files.get(fileId);
  const i = f?.lane?.vehicleNear(at[0], at[1]);
  reply(id, 'ngsim-near', { vehicle: i === undefined ? null : f.laneVehicles[i] });
}

async function experiment({ id, files, options }) {
  // Experiment files are read whole: their count and sizes are checked by the core first.
  checkExperimentFiles(files.map((f) => f.name), files.map((f) => f.size));
  const bytes = [];
  for (const f of files) bytes.push(new Uint8Array(await f.arrayBuffer()));
  const result = importExperiment(bytes, options);
  reply(id, 'ngsim-experiment', { result }, [result.time.buffer, result.leader.buffer]);
}

function sample({ id, model, seed }) {
  const s = ngsimSample(model, seed);
  const { text, ...info } = s;
  const file = new File([text], `ngsim-sample-${model}-seed-${seed}.txt`, { type: 'text/plain' });
  reply(id, 'ngsim-sample', { file, info });
}

/** Parser throughput on the benchmark's text file, fed from JS in `chunk`-byte pieces as a
 *  load is (the copy into wasm memory included): best of `runs`. */
function bench({ id, megabytes, chunk = CHUNK, runs = 3 }) {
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
  reply(id, 'ngsim-bench', {
    result: {
      bytes: text.length, rows, chunk, runs_ms: times, best_ms: best, mb_per_s: text.length / 1e6 / (best / 1000),
      wasm_memory_bytes: wasmMemoryBytes(),
    },
  });
}

/** Handles one `ngsim-*` message. */
export async function ngsimMessage(msg) {
  try {
    switch (msg.type) {
      case 'ngsim-load': await load(msg); break;
      case 'ngsim-cancel': cancelled.add(msg.target); break;
      case 'ngsim-forget': forget(msg.fileId); reply(msg.id, 'ngsim-done', {}); break;
      case 'ngsim-lane': lane(msg); break;
      case 'ngsim-platoon': platoon(msg); break;
      case 'ngsim-near': near(msg); break;
      case 'ngsim-field': field(msg); break;
      case 'ngsim-collapse':
        reply(msg.id, 'ngsim-collapse', { collapse: collapseCurves(msg.curves, msg.fixed, msg.shifts) });
        break;
      case 'ngsim-experiment': await experiment(msg); break;
      case 'ngsim-sample': sample(msg); break;
      case 'ngsim-bench': bench(msg); break;
      case 'ngsim-memory': reply(msg.id, 'ngsim-memory', { bytes: wasmMemoryBytes() }); break;
      default: throw new Error(`unknown message type ${msg.type}`);
    }
  } catch (e) {
    if (e instanceof WebAssembly.RuntimeError) throw e;
    reply(msg.id, 'error', {
      error: { message: e?.message ?? String(e), problem: e?.problem ?? null, cancelled: !!e?.cancelled, panic: false },
    });
  }
}
