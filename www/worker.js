// The engine worker. It owns its own instance of the wasm module (the page sends it the module
// it compiled, so nothing is fetched twice), runs one panel job at a time in slices of about
// 40 ms, posts progress between slices, and sends the result back with its Float64Array
// buffers transferred (no copy). Cancelling a job is terminating this worker; the page starts
// a new one. The page talks to it through www/worker-client.js.
//
// Messages in:  {type: 'init', module} | {type: 'run', id, config} | {type: 'bench', id, models, seconds}
//               | {type: 'crash-test', id, message} | {type: 'calib-eval', id, problem, candidates}
//               | {type: 'calib-seeds', id, problem, candidate, from, to}
//               | {type: 'sweep-cell', id, request, index} | {type: 'traj-window', id, config, window, interval}
//               | {type: 'growth-transfer', id, config, car, segment} | {type: 'growth-occupancy', id, config, car, against}
//               | {type: 'growth-amplitude', id, config} | {type: 'growth-occupancy-measured', id, config, car, record}
//               | {type: 'speed-field', id, request} (www/field.js: {field, ms})
//               | {type: 'parse-state', id, source: File | string, encoded} | {type: 'read-reference', id, file}
//               | every ngsim-* message of www/ngsim-worker.js
//               | {type: 'read-platoon', id, file, form} (a calibration's platoon file, www/calib-traj.js)
// Messages out: {type: 'ready'} | {type: 'progress', id, fraction} | {type: 'result', id, result}
//               | {type: 'error', id, error: {message, parameter, panic}}
// A run's `result` is a PanelResult (below).
import init, {
  PanelRun, benchRun, checkBytes, compareRun, crashTest, evaluateCandidates, growthAmplitude, growthOccupancy, growthOccupancyMeasured, growthTransfer, parseLabState, readPlatoonRecord, readReferenceCsv, runCandidateSeeds, speedField, sweepCell, trajectoryWindow,
  init as installPanicHook,
} from './pkg/platoon_lab.js';
import { ngsimMessage } from './ngsim-worker.js'; // every ngsim-* message (www/ngsim.js)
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
  return { message, parameter: e?.parameter ?? null, panic };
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
    scope.postMessage({ type: 'result', id, result }, buffers(result));
  } finally {
    if (!finished) job.free();
  }
}

/** The native `platoon-lab bench` workload and loop, except that runs are timed in batches of
 *  at least 25 ms: a worker's clock ticks in 0.1 ms steps, coarser than one SDAM or KKW run.
 *  At least three batches, then until `seconds` are used; the best and median rates. */
function bench({ id, models, seconds }) {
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
  scope.postMessage({ type: 'result', id, result: results });
}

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
    if (msg.type === 'run') run(msg);
    else if (msg.type === 'bench') bench(msg);
    else if (msg.type === 'crash-test') crashTest(msg.message ?? 'requested');
    else if (msg.type === 'calib-eval') {
      // a calibration's candidates, scored by the core's objective (src/calib)
      scope.postMessage({ type: 'result', id: msg.id, result: evaluateCandidates(msg.problem, msg.candidates) });
    } else if (msg.type === 'calib-seeds') {
      // a share of one std-curve candidate's seeds (www/calib.js scores the shares together)
      scope.postMessage({ type: 'result', id: msg.id, result: runCandidateSeeds(msg.problem, msg.candidate, msg.from, msg.to) });
    } else if (msg.type === 'compare-run') {
      // one panel of a paired comparison on its common seeds (www/compare.js reports them together)
      scope.postMessage({ type: 'result', id: msg.id, result: compareRun(msg.request, msg.index) });
    } else if (msg.type === 'growth-transfer') {
      // a panel's transfer from car K − 1 to K (www/growth.js): its first seed run again
      scope.postMessage({ type: 'result', id: msg.id, result: growthTransfer(msg.config, msg.car, msg.segment ?? undefined) });
    } else if (msg.type === 'growth-amplitude') {
      // a panel's peak-to-peak amplitude ratio per link (www/growth.js): its seeds run again
      scope.postMessage({ type: 'result', id: msg.id, result: growthAmplitude(msg.config) });
    } else if (msg.type === 'growth-occupancy-measured') {
      // a panel's follower against a measured platoon's (www/growth-measured.js)
      scope.postMessage({ type: 'result', id: msg.id, result: growthOccupancyMeasured(msg.config, msg.car, msg.record) });
    } else if (msg.type === 'growth-occupancy') {
      scope.postMessage({ type: 'result', id: msg.id, result: growthOccupancy(msg.config, msg.car, msg.against ?? undefined) });
    } else if (msg.type === 'speed-field') {
      // a panel's speed field (www/field.js): its first seed run again at the model's step, timed
      const t0 = performance.now();
      const field = speedField(msg.request);
      scope.postMessage({ type: 'result', id: msg.id, result: { field, ms: performance.now() - t0 } });
    } else if (msg.type === 'sweep-cell') {
      scope.postMessage({ type: 'result', id: msg.id, result: sweepCell(msg.request, msg.index) });
    }
    else if (msg.type === 'traj-window') {
      // a zoomed diagram's detail: the panel's first seed recorded again inside the window (www/zoom.js)
      const result = trajectoryWindow(msg.config, msg.window, msg.interval);
      scope.postMessage({ type: 'result', id: msg.id, result }, buffers(result));
    }
    else if (msg.type === 'parse-state') scope.postMessage({ type: 'result', id: msg.id, result: await parseState(msg) });
    else if (msg.type === 'read-reference') scope.postMessage({ type: 'result', id: msg.id, result: await readReference(msg) });
    else if (msg.type === 'read-platoon') {
      // a trajectory calibration's platoon file, refused by its size before it is read
      checkBytes(msg.file.name, msg.file.size);
      const bytes = new Uint8Array(await msg.file.arrayBuffer());
      scope.postMessage({ type: 'result', id: msg.id, result: readPlatoonRecord(bytes, msg.file.name, msg.form) });
    }
    else if (msg.type.startsWith('ngsim-')) await ngsimMessage(msg);
    else throw new Error(`unknown message type ${msg.type}`);
  } catch (e) {
    scope.postMessage({ type: 'error', id: msg.id, error: describe(e) });
  }
};
