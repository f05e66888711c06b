// The engine worker. It owns its own instance of the wasm module (the page sends it the module
// it compiled, so nothing is fetched twice), runs one panel job at a time in slices of about
// 40 ms, posts progress between slices, and sends the result back with its Float64Array
// buffers transferred (no copy). Cancelling a job is terminating this worker; the page starts
// a new one.
//
// Messages in:  {type: 'init', module} | {type: 'run', id, config} | {type: 'bench', id, models, seconds}
//               | {type: 'crash-test', id, message}
// Messages out: {type: 'ready'} | {type: 'progress', id, fraction} | {type: 'result', id, result}
//               | {type: 'bench', id, results} | {type: 'error', id, error: {message, parameter, panic}}
import init, { PanelRun, benchRun, crashTest, init as installPanicHook } from './pkg/platoon_lab.js';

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
    let budget = 2e6; // vehicle-updates per slice, tuned to SLICE_MS as we go
    let progress = 0;
    let lastPost = t0;
    while (progress < 1) {
      const s0 = performance.now();
      progress = job.advance(budget);
      const s1 = performance.now();
      budget = Math.min(1e9, Math.max(1e5, (budget * SLICE_MS) / Math.max(s1 - s0, 1)));
      if (s1 - lastPost > 60 && progress < 1) {
        self.postMessage({ type: 'progress', id, fraction: progress });
        lastPost = s1;
      }
    }
    const result = job.finish();
    finished = true;
    result.timing = { runMs: performance.now() - t0 };
    self.postMessage({ type: 'result', id, result }, buffers(result));
  } finally {
    if (!finished) job.free();
  }
}

/** The native `platoon-lab bench` loop: at least two runs, then until `seconds` are used. */
function bench({ id, models, seconds }) {
  const results = [];
  for (const model of models) {
    let updates = 0;
    let seed = 1;
    const t0 = performance.now();
    while (seed <= 2 || performance.now() - t0 < seconds * 1000) {
      updates += benchRun(model, seed);
      seed += 1;
    }
    const s = (performance.now() - t0) / 1000;
    results.push({ model, vehicle_updates_per_s: updates / s, runs: seed - 1, seconds: s });
  }
  self.postMessage({ type: 'bench', id, results });
}

self.onmessage = async (event) => {
  const msg = event.data;
  try {
    if (msg.type === 'init') {
      ready = init({ module_or_path: msg.module }).then(() => installPanicHook());
      await ready;
      self.postMessage({ type: 'ready' });
      return;
    }
    await ready;
    if (msg.type === 'run') run(msg);
    else if (msg.type === 'bench') bench(msg);
    else if (msg.type === 'crash-test') crashTest(msg.message ?? 'requested');
    else throw new Error(`unknown message type ${msg.type}`);
  } catch (e) {
    self.postMessage({ type: 'error', id: msg.id, error: describe(e) });
  }
};
