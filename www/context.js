// The lab's shared state and the page's way into the core: the lab (panels, field reference,
// shared axes) and the context every module reads (the engine pool, the core's registry and
// limits); the main thread's wasm instance behind `safe` (a panic in it is reported and a
// fresh instance loaded); saving the lab into the URL hash; the budget check before any run.
import * as glue from './pkg/platoon_lab.js';
import { $, ask, fmt, h } from './dom.js';

/**
 * What every module reads, set once at start (www/main.js) unless said otherwise.
 * @type {{
 *   engine: import('./engine.js').Engine,
 *   calib: any,
 *   growth: any,
 *   field: any,
 *   ngsimHooks: {referenceReplaced(): void, state(): any, restore(saved: any): Promise<void>} | null,
 *   limits: any,
 *   models: {id: string, label: string, name: string, source: string, stochastic: boolean}[],
 *   paper: {seeds: number, experiments: {id: string, title: string, description: string, models: string[], scenario: any, table1: boolean}[]},
 *   leaderChoices: {kind: string, label: string, preset: any}[],
 *   wasmModule: WebAssembly.Module | null,
 *   shownHash: string,
 *   overlayChart: any,
 *   onRestart: () => void,
 * }}
 * `engine`: the engine pool; `calib`: the panels' Calibrate and Map sections (www/calib.js);
 * `ngsimHooks`: what www/ngsim.js offers back; `limits`: the core's limits (src/budget.rs:
 * panels per lab, bytes of a file read whole, seeds, …); `models`, `paper`, `leaderChoices`:
 * the core's registry, the paper's experiments and a panel's leader perturbations;
 * `shownHash`: the hash of the lab on the page (what the address bar must show), kept by
 * saveState; `onRestart`: called once a fresh wasm instance replaced a crashed one.
 */
export const ctx = {
  engine: /** @type {any} */ (null),
  calib: null,
  /** @type {any} the panels' Growth sections (www/growth.js): `{state(p)}` */
  growth: null,
  /** @type {any} the panels' Speed field sections (www/field.js): `{state(p)}` */
  field: null,
  ngsimHooks: null,
  limits: null,
  models: [],
  paper: /** @type {any} */ (null),
  leaderChoices: [],
  wasmModule: null,
  shownHash: '',
  overlayChart: null,
  onRestart: () => {},
};

export const KMH = 3.6;
export const PALETTE_SIZE = 10;
export const PLOTS = [
  { key: 'traj', name: 'trajectories', caption: 'Time–space trajectories, coloured by speed' },
  { key: 'std', name: 'std', caption: 'Std of speed vs car number' },
  { key: 'ss', name: 'speed-spacing', caption: 'Speed–spacing plane of the traced cars over the analysis window (Figure 8c/d)' },
  { key: 'st', name: 'speed-time', caption: 'Speed vs time of the first traced car and the car ahead (Figure 8a/b)' },
  { key: 'gap', name: 'gap-time', caption: 'Gap (bumper to bumper) vs time of the traced cars (Figure 8a/b)' },
  { key: 'gain', name: 'gain', caption: '|H(jω)| of the linearised model (Section 3)' },
];

export const statusEl = $('#status');
export const messagesEl = $('#messages');
export const panelsEl = $('#panels');

/** Shows a message at the top of the page (an error unless `kind` says otherwise). */
export function message(text, kind = 'error') {
  const item = h('div', { class: `message ${kind}`, role: kind === 'error' ? 'alert' : 'status' }, text,
    h('button', { class: 'close', title: 'dismiss', onclick: () => item.remove() }, '×'));
  messagesEl.append(item);
  return item;
}

/** The main thread's instance of the wasm module (replaced after a panic). */
let wasm = glue;
let instances = 1;

export async function freshInstance() {
  instances += 1;
  const mod = await import(`./pkg/platoon_lab.js?instance=${instances}`);
  await mod.default({ module_or_path: ctx.wasmModule });
  mod.init();
  wasm = mod;
}

/** Calls the main instance; a wasm panic is reported, the instance replaced, and the error
 *  rethrown as an ordinary one. */
export function safe(f) {
  try {
    return f(wasm);
  } catch (e) {
    if (e instanceof WebAssembly.RuntimeError) {
      message(`The drawing module crashed (${e.message}); it has been restarted.`);
      freshInstance().then(() => ctx.onRestart(), (err) => message(`Could not restart the drawing module: ${err.message}`));
      throw Object.assign(new Error(`internal error: ${e.message}`), { panic: true });
    }
    throw e;
  }
}

/** @typedef {import('./worker.js').PanelResult} PanelResult */

/**
 * A panel of the lab: its settings (as the core checked them), its last result and its DOM.
 * @typedef {object} Panel
 * @property {number} uid unique on the page (a number is used again when the panels are replaced)
 * @property {number} number shown as #n
 * @property {number} colour the palette index of its swatch and curves
 * @property {{model: string, params: Record<string, number>}} spec
 * @property {any} scenario src/sim/scenario.rs as JSON
 * @property {number} seed
 * @property {number} seeds
 * @property {PanelResult | null} result
 * @property {Record<string, any>} charts the core's Chart of each plot (hover, free)
 * @property {number} runToken the latest run's number: an older run's result is dropped
 * @property {any} timer the debounced re-run
 * @property {HTMLElement} [el]
 * @property {boolean} [asking] a question about this panel is open
 * @property {boolean} [pending] a re-run is about to start
 * @property {any} [savedCalib] the saved Calibrate and Map state, until www/calib.js takes it
 * @property {any} [savedGrowth] the saved Growth section (www/growth.js attachGrowth)
 * @property {any} [savedField] the saved Speed field section (www/field.js attachField)
 * @property {any} [cal] www/calib.js's state of the panel
 * @property {boolean} [running] a run of the panel is queued or running
 * @property {{spec: any, scenario: any, seed: number, seeds: number} | null} [shown] the
 *   settings of the result shown (what Cancel goes back to)
 * @property {{t: [number, number], x: [number, number]}} [view] the trajectories' zoom (s, m;
 *   www/zoom.js); `follow` the followed car (0 = the leader); `detail` a fine zoom's re-run
 * @property {number} [follow]
 * @property {any} [detail]
 */

/**
 * The lab: its panels, whether they share axes, and the field reference (`null` for the
 * paper's fit, or `{label, std: [m/s of car 1, 2, …], curve?}` loaded by the user).
 * `cancelled`: the last run was cancelled (the status pill says so until a run starts).
 * @type {{panels: Panel[], sharedAxes: boolean, nextNumber: number, reference: any, cancelled: boolean}}
 */
export const lab = { panels: [], sharedAxes: true, nextNumber: 1, reference: null, cancelled: false };
export const timings = { firstPlots: null, lastRunMs: null, lastDrawMs: null };

/** Work above this many seconds is asked for first: the page asks before anything that would
 *  take more than about 30 s. */
export const ASK_SECONDS = 30;
/** Vehicle-updates per second of one engine worker until a run has been measured: below the
 *  slowest model's rate in Chromium (docs/BENCHMARKS.md), so the first estimates err on the
 *  long side. */
export const FALLBACK_RATE = 5e7;

/** @param {Panel} p */
export function panelConfig(p) {
  const config = { spec: p.spec, scenario: p.scenario, seed: p.seed, seeds: p.seeds };
  if (lab.reference) config.reference = lab.reference.std;
  return config;
}

/** The panel's own settings, as saved (the reference belongs to the lab).
 *  @param {Panel} p */
export function panelState(p) {
  return { spec: p.spec, scenario: p.scenario, seed: p.seed, seeds: p.seeds, calib: ctx.calib?.state(p), growth: ctx.growth?.state(p), field: ctx.field?.state(p), view: p.view };
}

/** Everything the lab holds, as the URL keeps it and Save JSON writes it (read back by the
 *  core, src/lab_state): the panels, the field reference, the NGSIM section's work; with
 *  `table1` (Save JSON only), Table 1 as shown, for citing (derived from the results: the
 *  panels re-run on opening, so a link, saved as settings change, does not carry it). */
export function labState({ table1 = false } = {}) {
  return {
    version: 1,
    sharedAxes: lab.sharedAxes,
    reference: lab.reference,
    panels: lab.panels.map(panelState),
    ngsim: ctx.ngsimHooks?.state(),
    table1: table1 ? table1State() : undefined,
  };
}

/** Table 1's numbers, one row per panel that has run, or undefined before any has. */
function table1State() {
  const rows = lab.panels.filter((p) => p.result).map((p) => {
    const s = p.result.summary;
    const c = s.concavity;
    return {
      panel: p.number,
      model: p.spec.model,
      seeds: s.seeds.length,
      score: s.score?.error ? { error: String(s.score.error).slice(0, 200) } : s.score,
      concavity: c?.verdict ? { verdict: c.verdict, curvature: c.curvature, curvature_se: c.curvature_se, cars: c.cars } : { error: String(c?.error ?? '').slice(0, 200) },
      collisions: s.collisions.reduce((a, b) => a + b, 0),
    };
  });
  return rows.length ? rows : undefined;
}

/** Links longer than this (characters) are read in an engine worker, not on the main thread. */
export const LINK_IN_WORKER = 64 * 1024;

let saveQueued = false;

/** Writes the lab into the URL hash once the code running now is done (a microtask): many
 *  changes in a row write it once. */
export function saveState() {
  if (saveQueued) return;
  saveQueued = true;
  queueMicrotask(writeState);
}

/** The longest lab state the page writes into the address bar, characters. Writing a URL is the
 *  browser's work on this thread, and it grows with the URL: a link of megabytes blocks the
 *  page for seconds, one within this cap too briefly to notice. */
export const LINK_MAX = 64 * 1024;

/** The parts left out of the address bar that the user was told of (results and maps). */
const untold = new WeakSet();

/** The address bar's state: the lab's, without the largest calibration results and parameter
 *  maps while it is longer than LINK_MAX (Save JSON keeps them; the user is told once). */
function linkState() {
  const state = labState();
  // a panel's calibration and map as settings and summaries only (www/calib.js linkState)
  state.panels.forEach((c, i) => {
    c.calib = ctx.calib?.linkState(lab.panels[i]);
  });
  // the NGSIM curves without their leaders' measured speed series (what "Drive leader"
  // replays: thousands of samples each); Save JSON keeps them
  if (state.ngsim?.curves?.some((c) => c.leaderTrace)) {
    state.ngsim = { ...state.ngsim, curves: state.ngsim.curves.map(({ leaderTrace: _, ...c }) => c) };
  }
  const parts = [];
  lab.panels.forEach((p, i) => {
    for (const [key, chars] of Object.entries(ctx.calib?.sizes(p) ?? {})) parts.push({ p, i, key, chars });
  });
  let chars = encodeURIComponent(JSON.stringify({ ...state, panels: state.panels.map(({ calib: _, ...rest }) => rest) })).length
    + parts.reduce((n, q) => n + q.chars, 0);
  parts.sort((a, b) => b.chars - a.chars);
  for (const q of parts) {
    if (chars <= LINK_MAX) break;
    const calib = state.panels[q.i].calib;
    delete calib[q.key];
    if (Object.keys(calib).length === 0) delete state.panels[q.i].calib;
    chars -= q.chars;
    const what = q.key === 'map' ? q.p.cal.map : q.p.cal.result;
    if (!untold.has(what)) {
      untold.add(what);
      message(`The address bar holds this lab without the ${q.key === 'map' ? 'parameter map' : 'calibration result'} of panel ${panelName(q.p)} `
        + `(${fmt(q.chars / 1e6, 2)} MB of link: the browser's writing of a link stops the page about a second per MB, at every change); Save JSON keeps it.`, 'info');
    }
  }
  return state;
}

/** Whether the address bar is about to be written. */
export function savePending() {
  return saveQueued;
}

/** Writes the address bar (at once when `now`; else the link length of a new result or map,
 *  a stringify of it all, is found in this task and the address written in the next). */
function writeState(now = false) {
  saveQueued = false;
  if (!now && lab.panels.some((p) => ctx.calib && !ctx.calib.sized(p))) {
    for (const p of lab.panels) ctx.calib.sizes(p);
    saveQueued = true;
    setTimeout(() => writeState(), 0);
    return;
  }
  const hash = `#lab=${encodeURIComponent(JSON.stringify(linkState()))}`;
  if (hash === ctx.shownHash && location.hash === hash) return;
  ctx.shownHash = hash;
  history.replaceState(null, '', hash);
}

/** Keeps the lab shown as a history entry of its own before it is replaced (Paper comparison,
 *  Figure 7, Open JSON): Back brings it back (the `hashchange` handler reopens it). */
export function keepInHistory() {
  writeState(true);
  history.pushState(null, '', ctx.shownHash);
}

/** Reads a saved state (a JSON file's text or the hash) with the core (src/lab_state): checked
 *  field by field and complete, or an Error whose `parameter` is the refused field's path. */
export function parseState(text) {
  return safe((w) => w.parseLabState(text));
}

/** A complete panel config, checked by the core exactly as a saved panel is, from a partial
 *  one (absent fields take the paper's values). */
export function newPanel(partial) {
  return safe((w) => w.parsePanelState(JSON.stringify(partial)));
}

/** Vehicle-updates per second of one engine worker: measured on the last run, else the
 *  cautious FALLBACK_RATE. */
export function engineRate() {
  return timings.rate ?? FALLBACK_RATE;
}

export function duration(secs) {
  if (secs < 120) return `${Math.round(secs)} s`;
  if (secs < 7200) return `${Math.round(secs / 60)} min`;
  return `${fmt(secs / 3600, 2)} h`;
}

/** Checks a request with the core's budget before anything starts: `run`, the panel configs
 *  that would run, and `kept`, the panels whose results stay. Throws the core's refusal (size
 *  and limit); asks first when the estimate (the core's vehicle-updates at the measured engine
 *  rate) is above ASK_SECONDS; resolves true to go ahead. */
export async function approve(what, run, kept) {
  const cost = safe((w) => w.checkRequest(what, run, kept));
  const workers = Math.max(1, Math.min(ctx.engine.slots.length, run.length));
  const secs = cost.vehicle_updates / (engineRate() * workers);
  if (secs <= ASK_SECONDS) return true;
  return ask(`${what} would take about ${duration(secs)}. Run it?`, {
    detail: `${fmt(cost.vehicle_updates)} vehicle-updates in ${cost.runs} runs, at ${fmt(engineRate() / 1e6)} M/s per engine worker${timings.rate ? ' (measured on the last run)' : ' (a cautious guess until a run is measured)'} on ${workers} worker${workers > 1 ? 's' : ''}. It shows progress and can be cancelled.`,
    yes: 'Run it',
    no: 'Cancel',
  });
}

/** A model's short label (the core's registry, src/models). */
export function modelLabel(id) {
  return ctx.models.find((m) => m.id === id)?.label ?? id;
}

/** @param {Panel} p */
export function panelName(p) {
  return `#${p.number} ${modelLabel(p.spec.model)}`;
}

/** @param {Panel} p */
export function panelMessage(p, text) {
  const el = $('.panel-msg', p.el);
  el.textContent = text ?? '';
  el.hidden = !text;
}

