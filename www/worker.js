// The engine worker. It owns its own instance of the wasm module (the page sends it the module
// it compiled, so nothing is fetched twice), runs one panel job at a time in slices of about
// 40 ms, posts progress between slices, and sends the result back with its Float64Array
// buffers transferred (no copy). Cancelling a job is terminating this worker; the page starts
// a new one. The page talks to it through www/worker-client.js.
//
// Its requests are METHODS's (below, with www/ngsim-worker.js's), one dispatch
// (www/worker-bridge.js): `{type: 'init', module}` first, answered `{type: 'ready'}`; then
// `{type, id, ...request}` answered `{type: 'result', id, result}`, `{type: 'progress', id,
// fraction}` while a run runs, or `{type: 'error', id, error: {message, parameter, problem,
// cancelled, panic}}`.
import init, {
  PanelRun, benchRun, checkBytes, compareRun, crashTest, evaluateCandidates, growthAmplitude, growthOccupancy, growthOccupancyMeasured, growthTransfer, parseLabState, readPlatoonRecord, readReferenceCsv, runCandidateSeeds, speedField, sweepCell, trajectoryWindow,
  init as installPanicHook,
} from './pkg/platoon_lab.js';
import { METHODS as NGSIM_METHODS } from './ngsim-worker.js'; // every ngsim-* request (www/ngsim.js)
import { serve, transfer } from './worker-bridge.js';
import { extentsOf } from './extents.js';

/** The worker's global scope (the page's type check knows the DOM's Window only). */
const scope = /** @type {any} */ (self);

/**
 * An analysis the core could not do carries only `error`, the reason (an exponential fit of a
 * flat curve, ...); one it did carries its values and no `error`.
 * @typedef {{error?: string}} Failed
 */

/**
 * Mean and s.d. over seeds.
 * @typedef {{mean: number, sd: number}} MeanSd
 */

/**
 * A panel's run: what `PanelRun.finish()` (src/web/run.rs) returns, with the worker's
 * `timing`. Bulk data are Float64Arrays (transferred, not copied); cars are 1-based, car 1
 * the leader; speeds m/s, positions and spacings m, times s.
 * @typedef {object} PanelResult
 * @property {PanelSummary} summary
 * @property {{model: string, params: Record<string, number>}} spec the model run
 * @property {any} scenario the scenario run (src/sim/scenario.rs, as JSON)
 * @property {{mean: Float64Array, sd: Float64Array, curves: Float64Array, reference: Float64Array, meanSpeed: Float64Array}} std
 *   std of speed per car: mean and s.d. over seeds, every seed's curve (`curves[k * cars + i]`),
 *   the field reference, and each car's mean speed (first seed)
 * @property {Trajectories} trajectories the first seed's decimated trajectories
 * @property {Trace[]} traces the first seed's traced cars, every step
 * @property {{omega: Float64Array, gain: Float64Array} | undefined} gain |H(jω)| on a grid
 *   (rad/s), for the models with a linearisation
 * @property {{runMs: number}} [timing] the run's wall time in the worker, ms
 * @property {import('./extents.js').Extents} [extents] the data ranges of the shared axes
 */

/**
 * @typedef {object} Trajectories
 * @property {number} interval sampling interval, s
 * @property {number} cars
 * @property {Float64Array} t
 * @property {Float64Array} x front positions, `x[sample * cars + car]`
 * @property {Float64Array} v
 * @property {Float64Array} spacing front to front; NaN for the leader
 */

/**
 * @typedef {object} Trace
 * @property {number} car
 * @property {Float64Array} t
 * @property {Float64Array} v
 * @property {Float64Array} vAhead the speed of the car ahead
 * @property {Float64Array} spacing
 * @property {number} windowStart the first sample inside the run's window (the speed–spacing
 *   plane starts there: the samples before it are the start-up)
 */

/**
 * @typedef {object} PanelSummary
 * @property {string} model
 * @property {number[]} seeds
 * @property {number} dt
 * @property {number} steps
 * @property {number} cars
 * @property {[number, number]} window the std window, s
 * @property {number} window_samples
 * @property {number} vehicle_updates over every seed
 * @property {number[]} collisions per seed
 * @property {number} min_spacing
 * @property {number} min_gap
 * @property {number} vehicle_length spacing − gap, m (the model's car length)
 * @property {{car: number, time: number} | null} first_collision
 * @property {{car: number, time: number} | null} non_finite
 * @property {{a?: number, x0?: number, y0?: number, r_squared?: number} & Failed} fit
 *   the exponential fit of the mean curve
 * @property {{verdict?: string, curvature?: number, curvature_se?: number, cars?: number} & Failed} concavity
 *   the concavity of the front of the mean curve
 * @property {{cars?: number, rmse?: MeanSd, rmspe?: MeanSd, rmspe_from_car_2?: MeanSd, mean_curve?: {rmse: number, rmspe: number, rmspe_from_car_2: number}} & Failed} score
 *   Table 1's errors against the field reference
 * @property {({v0?: number, equilibrium_spacing?: number, equilibrium_gap?: number, fd?: number, fv?: number, fl?: number, hinf?: number, omega?: number, string_stable?: boolean} & Failed) | null} stability
 *   the linear stability, for the models with a linearisation
 */

const SLICE_MS = 40;
let ready = null;

// console_error_panic_hook writes the panic message with console.error just before the wasm
// trap: keep it so the page can say what went wrong, not just "unreachable".
let lastConsoleError = '';
const consoleError = console.error.bind(console);
console.error = (...args) => {
  lastConsoleError = args.map(String).join(' ');
  consoleError(...args);
};

function describe(e) {
  const panic = e instanceof WebAssembly.RuntimeError;
  let message = e?.message ?? String(e);
  if (panic && lastConsoleError) {
    // "panicked at src/…rs:L:C:\n<message>\n\nStack: …"
    message = lastConsoleError.replace(/^panicked at [^\n]*:\d+:\d+:\s*/, '').split('\n')[0] || message;
  }
  return { message, parameter: e?.parameter ?? null, problem: e?.problem ?? null, cancelled: !!e?.cancelled, panic };
}

/** A saved lab state read and checked by the core (parseLabState), here rather than on the
 *  page's main thread, which a multi-megabyte text would block: `source` is a File (Open JSON)
 *  or a link's text, still URI-encoded when `encoded`. */
async function parseState({ source, encoded }) {
  let text = source;
  if (typeof source !== 'string') {
    checkBytes(source.name, source.size);
    text = await source.text();
  } else if (encoded) {
    text = decodeURIComponent(source);
  }
  return parseLabState(text);
}

/** A field reference from a `car,std` CSV File, read by the core (readReferenceCsv). */
async function readReference({ file }) {
  checkBytes(file.name, file.size);
  return readReferenceCsv(new Uint8Array(await file.arrayBuffer()), file.name);
}

/** Every ArrayBuffer under `value` (typed arrays of the result), for the transfer list. */
function buffers(value, out = []) {
  if (ArrayBuffer.isView(value)) out.push(value.buffer);
  else if (Array.isArray(value)) value.forEach((v) => buffers(v, out));
  else if (value && typeof value === 'object') Object.values(value).forEach((v) => buffers(v, out));
  return out;
}

/** @param {{id: number, config: object}} msg @returns {PanelResult} */
function run({ id, config }) {
  const t0 = performance.now();
  const job = new PanelRun(config);
  let finished = false;
  try {
    // Vehicle-updates per slice, tuned to SLICE_MS as we go. The first slices are short: V8
    // switches a function to its optimised code only when the function is called again.
    let budget = 1e5;
    let progress = 0;
    let lastPost = t0;
    while (progress < 1) {
      const s0 = performance.now();
      progress = job.advance(budget);
      const s1 = performance.now();
      budget = Math.min(1e9, Math.max(1e4, Math.min(4 * budget, (budget * SLICE_MS) / Math.max(s1 - s0, 1))));
      if (s1 - lastPost > 60 && progress < 1) {
        scope.postMessage({ type: 'progress', id, fraction: progress });
        lastPost = s1;
      }
    }
    const result = job.finish();
    finished = true;
    result.timing = { runMs: performance.now() - t0 };
    result.extents = extentsOf(result);
    return transfer(result, buffers(result));
  } finally {
    if (!finished) job.free();
  }
}

/** The native `platoon-lab bench` workload and loop, except that runs are timed in batches of
 *  at least 25 ms: a worker's clock ticks in 0.1 ms steps, coarser than one SDAM or KKW run.
 *  At least three batches, then until `seconds` are used; the best and median rates. */
function bench({ models, seconds }) {
  const results = [];
  for (const model of models) {
    const rates = [];
    const t0 = performance.now();
    let seed = 1;
    while (rates.length < 3 || performance.now() - t0 < seconds * 1000) {
      const t = performance.now();
      let updates = 0;
      let elapsed = 0;
      while (elapsed < 25) {
        updates += benchRun(model, seed);
        seed += 1;
        elapsed = performance.now() - t;
      }
      rates.push(updates / (elapsed / 1000));
    }
    rates.sort((a, b) => a - b);
    results.push({
      model,
      vehicle_updates_per_s: rates[rates.length - 1],
      median_vehicle_updates_per_s: rates[Math.floor(rates.length / 2)],
      runs: seed - 1,
    });
  }
  return results;
}

/**
 * The engine worker's methods, by request type (and the NGSIM worker's): each takes the
 * request (`id` and the fields named) and returns the `result` the page receives.
 */
const METHODS = {
  /** A panel run, in slices with progress between them. @param {{id: number, config: object}} msg */
  run: (msg) => run(msg),
  /** The engine benchmark. @param {{models: string[], seconds: number}} msg
   *  @returns {{model: string, vehicle_updates_per_s: number, median_vehicle_updates_per_s: number, runs: number}[]} */
  bench: (msg) => bench(msg),
  /** A panic on purpose (the crash self-test). @param {{message?: string}} msg @returns {void} */
  'crash-test': (msg) => crashTest(msg.message ?? 'requested'),
  /** A calibration's candidates, scored by the core's objective (src/calib).
   *  @param {{problem: any, candidates: number[][]}} msg @returns {any[]} */
  'calib-eval': (msg) => evaluateCandidates(msg.problem, msg.candidates),
  /** A share of one std-curve candidate's seeds (www/calib.js scores the shares together).
   *  @param {{problem: any, candidate: number[], from: number, to: number}} msg @returns {any} */
  'calib-seeds': (msg) => runCandidateSeeds(msg.problem, msg.candidate, msg.from, msg.to),
  /** One panel of a paired comparison on its common seeds (www/compare.js reports them together).
   *  @param {{request: any, index: number}} msg @returns {any} */
  'compare-run': (msg) => compareRun(msg.request, msg.index),
  /** A panel's transfer from car K − 1 to K (www/growth.js): its first seed run again.
   *  @param {{config: any, car: number, segment?: any}} msg @returns {any} */
  'growth-transfer': (msg) => growthTransfer(msg.config, msg.car, msg.segment ?? undefined),
  /** A panel's peak-to-peak amplitude ratio per link (www/growth.js): its seeds run again.
   *  @param {{config: any}} msg @returns {any} */
  'growth-amplitude': (msg) => growthAmplitude(msg.config),
  /** A panel's follower against a measured platoon's (www/growth-measured.js).
   *  @param {{config: any, car: number, record: any}} msg @returns {any} */
  'growth-occupancy-measured': (msg) => growthOccupancyMeasured(msg.config, msg.car, msg.record),
  /** A panel's occupancy of car `car` (against another panel's, when given).
   *  @param {{config: any, car: number, against?: any}} msg @returns {any} */
  'growth-occupancy': (msg) => growthOccupancy(msg.config, msg.car, msg.against ?? undefined),
  /** A panel's speed field (www/field.js): its first seed run again at the model's step, timed.
   *  @param {{request: any}} msg @returns {{field: any, ms: number}} */
  'speed-field': (msg) => {
    const t0 = performance.now();
    const field = speedField(msg.request);
    return { field, ms: performance.now() - t0 };
  },
  /** Cell `index` of a parameter map. @param {{request: any, index: number}} msg @returns {any} */
  'sweep-cell': (msg) => sweepCell(msg.request, msg.index),
  /** A zoomed diagram's detail: the panel's first seed recorded again inside the window (www/zoom.js).
   *  @param {{config: any, window: number[], interval: number}} msg @returns {any} */
  'traj-window': (msg) => {
    const result = trajectoryWindow(msg.config, msg.window, msg.interval);
    return transfer(result, buffers(result));
  },
  /** A saved lab state, checked by the core. @param {{source: File | string, encoded: boolean}} msg @returns {Promise<any>} */
  'parse-state': (msg) => parseState(msg),
  /** A field reference CSV. @param {{file: File}} msg @returns {Promise<any>} */
  'read-reference': (msg) => readReference(msg),
  /** A trajectory calibration's platoon file (www/calib-traj.js), refused by its size before it is read.
   *  @param {{file: File, form: any}} msg @returns {Promise<any>} */
  'read-platoon': async (msg) => {
    checkBytes(msg.file.name, msg.file.size);
    const bytes = new Uint8Array(await msg.file.arrayBuffer());
    return readPlatoonRecord(bytes, msg.file.name, msg.form);
  },
  ...NGSIM_METHODS,
};

/** @typedef {typeof METHODS} Methods every request the page can send, by type */

scope.onmessage = async (event) => {
  const msg = event.data;
  try {
    if (msg.type === 'init') {
      ready = init({ module_or_path: msg.module }).then(() => installPanicHook());
      await ready;
      scope.postMessage({ type: 'ready' });
      return;
    }
    await ready;
    await serve(scope, METHODS, msg);
  } catch (e) {
    scope.postMessage({ type: 'error', id: msg.id, error: describe(e) });
  }
};
