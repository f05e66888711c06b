// Platoon Lab's page. The main thread owns the DOM and the canvases: it compiles the wasm
// module once, keeps one instance for validation and drawing (src/web/draw.rs draws the core's
// charts with plotters-canvas, and a canvas can only be drawn where it lives), and hands the
// compiled module to a pool of module workers (www/engine.js, www/worker.js) that run the
// simulations. Nothing is fetched from another origin; the lab's state lives in the URL hash.
import * as glue from './pkg/platoon_lab.js';
import { CancelledError, Engine } from './engine.js';
import { initNgsim } from './ngsim.js';
import { initCalib } from './calib.js';
import { $, ask, download, fmt, h, sizeCanvas } from './dom.js';

const KMH = 3.6;
const PALETTE_SIZE = 10;
const PLOTS = [
  { key: 'traj', name: 'trajectories', caption: 'Time–space trajectories, coloured by speed' },
  { key: 'std', name: 'std', caption: 'Std of speed vs car number' },
  { key: 'ss', name: 'speed-spacing', caption: 'Speed–spacing plane of the traced cars' },
  { key: 'st', name: 'speed-time', caption: 'Speed vs time of the first traced car and its leader' },
  { key: 'gain', name: 'gain', caption: '|H(jω)| of the linearised model (Section 3)' },
];

const statusEl = $('#status');
const messagesEl = $('#messages');
const panelsEl = $('#panels');

function message(text, kind = 'error') {
  const item = h('div', { class: `message ${kind}`, role: kind === 'error' ? 'alert' : 'status' }, text,
    h('button', { class: 'close', title: 'dismiss', onclick: () => item.remove() }, '×'));
  messagesEl.append(item);
  return item;
}

// plotters measures text (axis labels, legends) by appending a <span> whose size and font are
// set with setAttribute('style', …). The page's Content-Security-Policy forbids style
// attributes, but not the CSS object model, so that one call is routed through `style.cssText`
// (same effect, allowed by CSP) instead of being blocked and mis-measured.
{
  const setAttribute = Element.prototype.setAttribute;
  Element.prototype.setAttribute = function setAttributeCspSafe(name, value) {
    if (name === 'style' && this instanceof HTMLSpanElement && !this.isConnected) {
      this.style.cssText = value;
      return undefined;
    }
    return setAttribute.call(this, name, value);
  };
}

// ------------------------------------------------------------------------------------------
// The wasm module: compiled once; the main thread's instance draws and validates. A panic in
// it (which would poison the instance) is reported and a fresh instance is loaded.

let wasmModule;
let wasm = glue;
let instances = 1;

async function compile() {
  const url = new URL('./pkg/platoon_lab_bg.wasm', import.meta.url);
  try {
    return await WebAssembly.compileStreaming(fetch(url));
  } catch {
    // A static host that does not send application/wasm: compile from the bytes.
    const resp = await fetch(url);
    if (!resp.ok) throw new Error(`could not load ${url.pathname}: HTTP ${resp.status}`);
    return WebAssembly.compile(await resp.arrayBuffer());
  }
}

async function freshInstance() {
  instances += 1;
  const mod = await import(`./pkg/platoon_lab.js?instance=${instances}`);
  await mod.default({ module_or_path: wasmModule });
  mod.init();
  wasm = mod;
}

/** Calls the main instance; a wasm panic is reported, the instance replaced, and the error
 *  rethrown as an ordinary one. */
function safe(f) {
  try {
    return f(wasm);
  } catch (e) {
    if (e instanceof WebAssembly.RuntimeError) {
      message(`The drawing module crashed (${e.message}); it has been restarted.`);
      freshInstance().then(redrawAll, (err) => message(`Could not restart the drawing module: ${err.message}`));
      const err = new Error(`internal error: ${e.message}`);
      err.panic = true;
      throw err;
    }
    throw e;
  }
}

// ------------------------------------------------------------------------------------------
// Lab state: panels, each {spec, scenario, seed, seeds}; serialised to the URL hash and JSON.

// `reference`: null for the paper's fit, or {label, std: [m/s of car 1, 2, …]} loaded by the user.
const lab = { panels: [], sharedAxes: true, nextNumber: 1, reference: null };
/** What www/ngsim.js offers back: {referenceReplaced()}. */
let ngsimHooks = null;
/** The panels' Calibrate and Map sections (www/calib.js). */
let calib = null;
const timings = { firstPlots: null, lastRunMs: null, lastDrawMs: null };
let engine;

/** The core's limits (src/budget.rs): panels per lab, bytes of a file read whole, seeds, … */
let LIMITS = null;
/** Work above this many seconds is asked for first (issue 12: "asks before anything that
 *  would take more than ~30 s"). */
const ASK_SECONDS = 30;
/** Vehicle-updates per second of one engine worker until a run has been measured: below the
 *  slowest model's rate in Chromium (README "Performance": 70 M/s), so the first estimates
 *  err on the long side. */
const FALLBACK_RATE = 5e7;

function panelConfig(p) {
  const config = { spec: p.spec, scenario: p.scenario, seed: p.seed, seeds: p.seeds };
  if (lab.reference) config.reference = lab.reference.std;
  return config;
}

/** The panel's own settings, as saved (the reference belongs to the lab). */
function panelState(p) {
  return { spec: p.spec, scenario: p.scenario, seed: p.seed, seeds: p.seeds, calib: calib?.state(p) };
}

function labState() {
  return {
    version: 1,
    sharedAxes: lab.sharedAxes,
    reference: lab.reference,
    panels: lab.panels.map(panelState),
  };
}

/** The hash of the lab on the page: what the address bar must show. */
let shownHash = '';
/** Links longer than this (characters) are read in an engine worker, not on the main thread. */
const LINK_IN_WORKER = 64 * 1024;

function saveState() {
  shownHash = `#lab=${encodeURIComponent(JSON.stringify(labState()))}`;
  if (location.hash !== shownHash) history.replaceState(null, '', shownHash);
}

/** Reads a saved state (a JSON file's text or the hash) with the core (src/lab_state): checked
 *  field by field and complete, or an Error whose `parameter` is the refused field's path. */
function parseState(text) {
  return safe((w) => w.parseLabState(text));
}

/** A complete panel config, checked by the core exactly as a saved panel is, from a partial
 *  one (absent fields take the paper's values). */
function newPanel(partial) {
  return safe((w) => w.parsePanelState(JSON.stringify(partial)));
}

/** Vehicle-updates per second of one engine worker: measured on the last run, else the
 *  cautious FALLBACK_RATE. */
function engineRate() {
  return timings.rate ?? FALLBACK_RATE;
}

function duration(secs) {
  if (secs < 120) return `${Math.round(secs)} s`;
  if (secs < 7200) return `${Math.round(secs / 60)} min`;
  return `${fmt(secs / 3600, 2)} h`;
}

/** Checks a request with the core's budget before anything starts: `run`, the panel configs
 *  that would run, and `kept`, the panels whose results stay. Throws the core's refusal (size
 *  and limit); asks first when the estimate (the core's vehicle-updates at the measured engine
 *  rate) is above ASK_SECONDS; resolves true to go ahead. */
async function approve(what, run, kept) {
  const cost = safe((w) => w.checkRequest(what, run, kept));
  const workers = Math.max(1, Math.min(engine.slots.length, run.length));
  const secs = cost.vehicle_updates / (engineRate() * workers);
  if (secs <= ASK_SECONDS) return true;
  return ask(`${what} would take about ${duration(secs)}. Run it?`, {
    detail: `${fmt(cost.vehicle_updates)} vehicle-updates in ${cost.runs} runs, at ${fmt(engineRate() / 1e6)} M/s per engine worker${timings.rate ? ' (measured on the last run)' : ' (a cautious guess until a run is measured)'} on ${workers} worker${workers > 1 ? 's' : ''}. It shows progress and can be cancelled.`,
    yes: 'Run it',
    no: 'Cancel',
  });
}

// ------------------------------------------------------------------------------------------
// Panels

function nextColour() {
  const used = new Set(lab.panels.map((p) => p.colour));
  for (let i = 0; i < PALETTE_SIZE; i += 1) if (!used.has(i)) return i;
  return lab.panels.length % PALETTE_SIZE;
}

/** A model's short label (the core's registry, src/models). */
function modelLabel(id) {
  return MODELS.find((m) => m.id === id)?.label ?? id;
}

function panelName(p) {
  return `#${p.number} ${modelLabel(p.spec.model)}`;
}

/** Adds a panel from a complete config the core has checked (parseState, newPanel). */
function addPanel(config, { run = true } = {}) {
  const p = {
    number: lab.nextNumber++,
    colour: nextColour(),
    spec: config.spec,
    scenario: config.scenario,
    seed: config.seed,
    seeds: config.seeds,
    result: null,
    charts: {},
    runToken: 0,
    timer: null,
    savedCalib: config.calib,
  };
  lab.panels.push(p);
  buildPanel(p);
  updateAddButton();
  saveState();
  if (run) runPanel(p);
  return p;
}

/** "+ Panel": the last panel's model with the paper's settings, within the core's limits. */
async function addPanelClicked() {
  try {
    const last = lab.panels.at(-1);
    const config = newPanel(last ? { spec: safe((w) => w.preset(last.spec.model)) } : {});
    if (!(await approve('The new panel', [config], lab.panels.map(panelConfig)))) return;
    addPanel(config);
  } catch (e) {
    message(`No panel added: ${e.message}`);
  }
}

/** "+ Panel" is off when the lab holds the core's most panels (so every lab reopens). */
function updateAddButton() {
  const button = $('#add-panel');
  const full = LIMITS && lab.panels.length >= LIMITS.panels;
  button.disabled = !!full;
  button.title = full ? `A lab holds at most ${LIMITS.panels} panels; remove one first` : 'Add a comparison panel';
}

function removePanel(p) {
  engine.cancel(p);
  calib.cancel(p);
  for (const c of Object.values(p.charts)) c?.free?.();
  p.el.remove();
  lab.panels = lab.panels.filter((q) => q !== p);
  updateAddButton();
  saveState();
  redrawAll();
}

function replacePanels(configs) {
  for (const p of [...lab.panels]) {
    engine.cancel(p);
    calib.cancel(p);
    p.el.remove();
  }
  lab.panels = [];
  lab.nextNumber = 1;
  for (const c of configs) addPanel(c);
  updateAddButton();
  saveState();
  redrawAll();
}

function panelMessage(p, text) {
  const el = $('.panel-msg', p.el);
  el.textContent = text ?? '';
  el.hidden = !text;
}

/** A labelled number input whose refusals are shown in place. `param` names what the core
 *  calls it (a model parameter, `scenario.window`, `seeds`), so errors find their input. */
function numberField({ label, unit, value, param, min, max, step = 'any', title, onchange, showRange = false }) {
  const range = showRange && min !== undefined && max !== undefined ? `${fmt(min, 4)} – ${fmt(max, 4)}` : null;
  const input = h('input', {
    type: 'number',
    value: String(value),
    step: String(step),
    min: min !== undefined ? String(min) : undefined,
    max: max !== undefined ? String(max) : undefined,
    title,
    dataset: { param },
    'aria-label': label,
  });
  const err = h('small', { class: 'field-error', role: 'alert', hidden: true });
  const row = h('label', { class: 'field', dataset: { param } },
    h('span', { class: 'name', title }, label), input,
    h('span', { class: 'unit', title: range ?? '' }, unit ?? '', range ? h('small', { class: 'range' }, range) : null), err);
  input.addEventListener('change', () => {
    const v = input.value.trim() === '' ? NaN : Number(input.value);
    onchange(v, input);
  });
  return row;
}

function fieldError(p, param, text) {
  const rows = p.el.querySelectorAll(`.field[data-param="${CSS.escape(param)}"]`);
  for (const row of rows) {
    const err = $('.field-error', row);
    err.textContent = text ?? '';
    err.hidden = !text;
    $('input', row)?.setAttribute('aria-invalid', text ? 'true' : 'false');
    row.classList.toggle('invalid', !!text);
  }
  return rows.length > 0;
}

function clearFieldErrors(p) {
  for (const row of p.el.querySelectorAll('.field.invalid')) {
    row.classList.remove('invalid');
    $('.field-error', row).hidden = true;
    $('input', row)?.setAttribute('aria-invalid', 'false');
  }
}

/** Shows a refusal from the core next to its input (or at the top of the panel). */
function showRefusal(p, e) {
  const param = e.parameter ?? '';
  if (!(param && fieldError(p, param, e.message))) panelMessage(p, e.message);
}

function buildParamForm(p) {
  const form = $('.params', p.el);
  form.replaceChildren();
  const info = safe((w) => w.paramInfo(p.spec.model));
  for (const pi of info) {
    form.append(numberField({
      label: pi.name,
      unit: pi.unit,
      value: p.spec.params[pi.name],
      param: pi.name,
      min: pi.min,
      max: pi.max,
      step: pi.integer ? 1 : 'any',
      showRange: true,
      title: `${pi.doc} (${pi.min} to ${pi.max} ${pi.unit}${pi.integer ? ', whole number' : ''})`,
      onchange: (v) => {
        if (Number.isNaN(v)) return fieldError(p, pi.name, `${pi.name}: enter a number (${pi.min} to ${pi.max} ${pi.unit})`);
        let next;
        try {
          next = { ...panelConfig(p), spec: safe((w) => w.setParam(p.spec, pi.name, v)) };
        } catch (e) {
          fieldError(p, pi.name, e.message);
          return;
        }
        commitPanel(p, next).then((ok) => {
          if (!ok) return;
          fieldError(p, pi.name, null);
          changed(p);
        });
      },
    }));
  }
  const m = MODELS.find((x) => x.id === p.spec.model);
  $('.model-source', p.el).textContent = m ? `${m.name} — ${m.source}` : '';
}

/** The configs of every panel but `p` (their results stay in memory while `p` runs). */
function otherConfigs(p) {
  return lab.panels.filter((q) => q !== p).map(panelConfig);
}

/** Makes `next` (a checked config) panel p's settings once the budget allows it and, for
 *  long work, the user agreed; otherwise p keeps its settings and its forms show them again.
 *  Resolves true when applied. */
async function commitPanel(p, next) {
  // While the question is open the input loses focus and fires "change" again: one question.
  if (p.asking) return false;
  let ok;
  try {
    p.asking = true;
    ok = await approve(`Panel ${panelName(p)}`, [next], otherConfigs(p));
  } catch (e) {
    showRefusal(p, e);
    return false;
  } finally {
    p.asking = false;
  }
  if (!ok) {
    buildParamForm(p);
    buildScenarioForm(p);
    return false;
  }
  p.spec = next.spec;
  p.scenario = next.scenario;
  p.seed = next.seed;
  p.seeds = next.seeds;
  return true;
}

/** Sets one scenario value (through `update`), checking the whole panel with the core. */
async function scenarioChange(p, param, update) {
  const next = structuredClone(panelConfig(p));
  update(next);
  try {
    safe((w) => w.checkPanel(next));
  } catch (e) {
    showRefusal(p, e);
    return;
  }
  if (!(await commitPanel(p, next))) return;
  clearFieldErrors(p);
  panelMessage(p, null);
  changed(p);
}

function buildScenarioForm(p) {
  const box = $('.scenario', p.el);
  box.replaceChildren();
  const s = p.scenario;
  const num = (label, unit, value, param, set, extra = {}) =>
    numberField({ label, unit, value, param, ...extra, onchange: (v) => scenarioChange(p, param, (c) => set(c, v)) });
  const seedRow = num('seed', '', p.seed, 'seed', (c, v) => { c.seed = v; }, { step: 1, min: 0, title: 'First seed; the seeds are seed, seed+1, …' });
  $('.unit', seedRow).append(h('button', {
    class: 'random-seed',
    type: 'button',
    title: 'A random seed (from the browser\'s cryptographic generator)',
    onclick: (e) => {
      e.preventDefault();
      const seed = glue.randomSeed();
      scenarioChange(p, 'seed', (c) => { c.seed = seed; }).then(() => { $('input', seedRow).value = String(p.seed); });
    },
  }, 'random'));
  box.append(
    seedRow,
    num('seeds', '', p.seeds, 'seeds', (c, v) => { c.seeds = v; }, { step: 1, min: 1, max: LIMITS.seeds, title: 'Number of seeds (runs) averaged' }),
    num('cars N', '', s.n_vehicles, 'scenario.n_vehicles', (c, v) => {
      c.scenario.n_vehicles = v;
      // Keep the traced cars inside the platoon.
      const kept = c.scenario.trace_cars.filter((k) => k <= v);
      c.scenario.trace_cars = kept.length ? kept : Array.from(safe((w) => w.defaultTraceCars(Math.max(1, Math.floor(v) || 1))));
    }, { step: 1, min: 1, title: 'Cars in the platoon, leader included (car 1)' }),
    num('leader v_l', 'km/h', fmt(s.leader_speed * KMH, 6), 'scenario.leader_speed', (c, v) => { c.scenario.leader_speed = v / KMH; }, { title: 'Cruise speed of the leader' }),
    num('duration', 's', s.duration, 'scenario.duration', (c, v) => { c.scenario.duration = v; }, { title: 'Run length' }),
    num('window from', 's', s.window[0], 'scenario.window', (c, v) => { c.scenario.window = [v, c.scenario.window[1]]; }, { title: 'Start of the std window' }),
    num('window to', 's', s.window[1], 'scenario.window', (c, v) => { c.scenario.window = [c.scenario.window[0], v]; }, { title: 'End of the std window' }),
    num('trajectory every', 's', s.trajectory_interval, 'scenario.trajectory_interval', (c, v) => { c.scenario.trajectory_interval = v; }, { min: 0, title: 'Sampling interval of the stored trajectories (0 = none)' }),
  );
  const traced = h('input', { type: 'text', value: s.trace_cars.join(', '), dataset: { param: 'scenario.trace_cars' }, 'aria-label': 'traced cars' });
  traced.addEventListener('change', () => {
    const cars = traced.value.split(/[\s,;]+/).filter(Boolean).map(Number);
    if (cars.some((k) => !Number.isInteger(k))) {
      fieldError(p, 'scenario.trace_cars', 'traced cars: whole car numbers separated by commas');
      return;
    }
    scenarioChange(p, 'scenario.trace_cars', (c) => { c.scenario.trace_cars = cars; });
  });
  box.append(h('label', { class: 'field', dataset: { param: 'scenario.trace_cars' } },
    h('span', { class: 'name', title: 'Cars (1-based) recorded at every step for the speed–spacing and speed–time plots' }, 'traced cars'),
    traced, h('span', { class: 'unit' }, ''), h('small', { class: 'field-error', role: 'alert', hidden: true })));

  const pert = s.perturbation;
  // The core's choices (sim::paper::leader_choices); a replay only when measured data set it.
  const choices = LEADER_CHOICES.filter((c) => c.preset || c.kind === pert.kind);
  const select = h('select', { 'aria-label': 'leader perturbation' },
    choices.map((c) => h('option', { value: c.kind, selected: pert.kind === c.kind }, c.label)));
  select.addEventListener('change', () => {
    const fresh = structuredClone(choices.find((c) => c.kind === select.value).preset);
    scenarioChange(p, 'scenario.perturbation', (c) => { c.scenario.perturbation = fresh; }).then(() => buildScenarioForm(p));
  });
  box.append(h('label', { class: 'field' }, h('span', { class: 'name', title: 'What disturbs the leader after start-up (SPEC: Figure 7 needs a disturbance)' }, 'leader'), select, h('span'), h('small')));
  const pf = (label, unit, key, title) => num(label, unit, pert[key], `scenario.perturbation.${key}`, (c, v) => { c.scenario.perturbation = { ...c.scenario.perturbation, [key]: v }; }, { title });
  if (pert.kind === 'ornstein-uhlenbeck') {
    box.append(pf('noise s.d.', 'm/s', 'sd', 'Stationary s.d. of the OU noise on the target speed'),
      pf('correlation', 's', 'correlation_time', 'Correlation time of the OU noise'));
  } else if (pert.kind === 'pulse') {
    box.append(pf('pulse at', 's', 'start', 'Start of the deceleration pulse'),
      pf('depth', 'm/s', 'depth', 'Speed drop at the middle of the pulse'),
      pf('pulse length', 's', 'duration', 'Duration of the pulse'));
  } else if (pert.kind === 'replay') {
    box.append(h('p', { class: 'note' }, `replaying a measured leader (${pert.speeds?.length ?? 0} samples every ${pert.dt} s)`));
  }
}

function buildPanel(p) {
  const select = h('select', { class: 'model', 'aria-label': 'model' },
    MODELS.map((m) => h('option', { value: m.id, selected: m.id === p.spec.model }, `${m.label} — ${m.name}`)));
  select.addEventListener('change', async () => {
    const next = { ...panelConfig(p), spec: safe((w) => w.preset(select.value)) };
    try {
      safe((w) => w.checkPanel(next));
    } catch (e) {
      select.value = p.spec.model;
      showRefusal(p, e);
      return;
    }
    if (!(await commitPanel(p, next))) {
      select.value = p.spec.model;
      return;
    }
    calib.cancel(p);
    buildParamForm(p);
    $('.panel-title', p.el).textContent = panelName(p);
    changed(p);
  });
  const plots = PLOTS.map(({ key, caption }) => {
    const canvas = h('canvas', { dataset: { plot: key }, 'aria-label': caption });
    const readout = h('span', { class: 'readout' }, '');
    const fig = h('figure', { class: `plot plot-${key}`, dataset: { plot: key } }, canvas,
      h('figcaption', {}, h('span', { class: 'caption' }, caption), readout,
        h('button', { class: 'png', title: 'Save this plot as PNG', onclick: () => exportPng(p, key) }, 'PNG')));
    canvas.addEventListener('mousemove', (e) => hover(p, key, canvas, readout, e));
    canvas.addEventListener('mouseleave', () => { readout.textContent = ''; });
    return fig;
  });
  p.el = h('section', { class: 'panel', dataset: { panel: String(p.number), draws: '0', runs: '0' } },
    h('header', {},
      h('span', { class: 'swatch', dataset: { colour: String(p.colour) } }),
      h('span', { class: 'panel-title' }, panelName(p)),
      select,
      h('button', { class: 'run', title: 'Run this panel again', onclick: () => runPanel(p) }, 'Run'),
      h('button', { class: 'remove', title: 'Remove this panel', onclick: () => removePanel(p) }, '×')),
    h('div', { class: 'progress', hidden: true },
      h('progress', { max: 1, value: 0 }), h('span', { class: 'progress-text' }, ''),
      h('button', { class: 'cancel', onclick: () => cancelPanel(p) }, 'Cancel')),
    h('div', { class: 'panel-msg', role: 'alert', hidden: true }),
    h('details', { class: 'settings' }, h('summary', {}, 'Parameters'),
      h('p', { class: 'model-source' }), h('div', { class: 'params' })),
    h('details', { class: 'settings' }, h('summary', {}, 'Scenario, seeds'), h('div', { class: 'scenario' })),
    h('div', { class: 'facts' }),
    h('div', { class: 'plots' }, plots),
    h('footer', {},
      h('button', { class: 'csv-curves', onclick: () => exportCurves(p) }, 'CSV: std curves'),
      h('button', { class: 'csv-traj', onclick: () => exportTrajectories(p) }, 'CSV: trajectories')));
  buildParamForm(p);
  buildScenarioForm(p);
  panelsEl.append(p.el);
  calib.attach(p, p.savedCalib);
}

/** Sets the panel's parameters to `params` ([[name, value], …], a calibration's best set) and
 *  re-runs it; the core refuses a value outside its range. */
function applyParams(p, params) {
  let spec = p.spec;
  for (const [name, v] of params) spec = safe((w) => w.setParam(spec, name, v));
  p.spec = spec;
  buildParamForm(p);
  changed(p);
}

// ------------------------------------------------------------------------------------------
// Running

/** Re-runs a changed panel: at once when it is idle; after a short pause when it is already
 *  running, so that a burst of edits (spinner clicks) restarts the engine once, not per click. */
function changed(p) {
  saveState();
  clearTimeout(p.timer);
  p.pending = true;
  p.timer = setTimeout(() => runPanel(p), engine.isRunning(p) ? 150 : 0);
}

function setProgress(p, fraction) {
  const box = $('.progress', p.el);
  if (fraction === null) {
    box.hidden = true;
    return;
  }
  box.hidden = false;
  $('progress', box).value = fraction;
  $('.progress-text', box).textContent = `${Math.round(fraction * 100)} %`;
}

function cancelPanel(p) {
  p.runToken += 1;
  engine.cancel(p);
  setProgress(p, null);
  panelMessage(p, 'Run cancelled; the previous results are kept.');
  updateStatus();
}

async function runPanel(p) {
  clearTimeout(p.timer);
  p.pending = false;
  const token = ++p.runToken;
  engine.cancel(p); // whatever this panel was running is obsolete
  const config = panelConfig(p);
  try {
    safe((w) => w.checkPanel(config));
  } catch (e) {
    showRefusal(p, e);
    updateStatus();
    return;
  }
  panelMessage(p, null);
  setProgress(p, 0);
  p.el.classList.add('running');
  updateStatus();
  try {
    const result = await engine.run(p, structuredClone(config), (f) => {
      if (token === p.runToken) setProgress(p, f);
    });
    if (token !== p.runToken) return;
    p.result = result;
    p.el.dataset.runs = String(Number(p.el.dataset.runs) + 1);
    const d0 = performance.now();
    redrawAll(p);
    timings.lastRunMs = result.timing?.runMs ?? null;
    // The engine rate for the next estimates, from runs long enough to time.
    if (timings.lastRunMs > 200) timings.rate = result.summary.vehicle_updates / (timings.lastRunMs / 1000);
    timings.lastDrawMs = performance.now() - d0;
  } catch (e) {
    if (token !== p.runToken || e instanceof CancelledError) return;
    const reason = e.panic ? e.message : `Run failed: ${e.message}`;
    panelMessage(p, p.result ? `${reason} (the previous results are kept)` : reason);
    if (e.parameter) fieldError(p, e.parameter, e.message);
  } finally {
    if (token === p.runToken) {
      setProgress(p, null);
      p.el.classList.remove('running');
    }
    updateStatus();
  }
}

function updateStatus() {
  const running = lab.panels.filter((p) => engine?.isRunning(p)).length;
  statusEl.textContent = running ? `running ${running} panel${running > 1 ? 's' : ''}…` : 'ready';
  statusEl.dataset.state = running ? 'running' : 'ready';
}

// ------------------------------------------------------------------------------------------
// Drawing

function extent(values, init = [Infinity, -Infinity]) {
  let [lo, hi] = init;
  for (const v of values) {
    if (Number.isFinite(v)) {
      if (v < lo) lo = v;
      if (v > hi) hi = v;
    }
  }
  return [lo, hi];
}

function nice(lo, hi) {
  if (!(Number.isFinite(lo) && Number.isFinite(hi))) return undefined;
  return Array.from(safe((w) => w.niceRange(lo, hi)));
}

/** Axis ranges shared by every panel with results, so the panels compare by eye. */
function sharedRanges() {
  const done = lab.panels.filter((p) => p.result);
  if (!lab.sharedAxes || done.length === 0) return {};
  let t = [0, -Infinity];
  let x = [Infinity, -Infinity];
  let v = [0, -Infinity];
  let cars = 1;
  let std = [0, -Infinity];
  let spacing = [0, -Infinity];
  let vTrace = [0, -Infinity];
  let gain = [0, 1];
  for (const p of done) {
    const r = p.result;
    t = extent([0, r.scenario.duration], t);
    x = extent(r.trajectories.x, x);
    v = extent(r.trajectories.v, v);
    cars = Math.max(cars, r.std.mean.length);
    const up = r.std.mean.map((m, i) => m + r.std.sd[i]);
    std = extent(up, std);
    std = extent(r.std.reference, std);
    for (const tr of r.traces) {
      spacing = extent(tr.spacing, spacing);
      vTrace = extent(tr.v, vTrace);
      vTrace = extent(tr.vAhead, vTrace);
    }
    if (r.gain) gain = extent(r.gain.gain, gain);
  }
  return {
    traj: {
      xRange: nice(t[0], t[1]) && [t[0], t[1]],
      yRange: nice(x[0] / 1000, x[1] / 1000),
      speedRangeKmh: nice(0, Math.max(1, v[1] * KMH)),
    },
    std: { xRange: nice(0, cars), yRange: nice(0, std[1] * 1.04) },
    ss: { xRange: nice(0, spacing[1] * 1.04), yRange: nice(0, vTrace[1] * KMH * 1.04) },
    st: { xRange: [t[0], t[1]], yRange: nice(0, vTrace[1] * KMH * 1.04) },
    gain: { yRange: nice(0, gain[1] * 1.3) },
  };
}

/** drawStd options for the field reference: its fitted curve when it has one, else its
 *  points; nothing for the paper's fit (the default). */
function referenceOpts() {
  const ref = lab.reference;
  if (!ref) return {};
  const label = `field: ${ref.label}`;
  if (ref.curve) return { reference: { label, a: ref.curve.a, x0: ref.curve.x0, y0: ref.curve.y0 } };
  return { reference: { label, std: Array.from(ref.std) } };
}

function stdSeries(p) {
  const r = p.result;
  const fit = r.summary.fit && 'a' in r.summary.fit ? r.summary.fit : undefined;
  return {
    label: `${modelLabel(r.spec.model)} (${r.summary.seeds.length} seed${r.summary.seeds.length > 1 ? 's' : ''})`,
    mean: r.std.mean,
    sd: r.summary.seeds.length > 1 ? r.std.sd : undefined,
    fit,
    colour: p.colour,
  };
}

function drawPlot(p, key, ranges) {
  const fig = $(`figure[data-plot="${key}"]`, p.el);
  const canvas = $('canvas', fig);
  const r = p.result;
  const name = modelLabel(r.spec.model);
  fig.hidden = key === 'gain' && !r.gain;
  if (fig.hidden || (key === 'traj' && r.trajectories.t.length < 2) || ((key === 'ss' || key === 'st') && r.traces.length === 0)) {
    p.charts[key]?.free();
    p.charts[key] = null;
    if (!fig.hidden) {
      const ctx = canvas.getContext('2d');
      ctx.clearRect(0, 0, canvas.width, canvas.height);
    }
    return;
  }
  const scale = sizeCanvas(canvas);
  const opts = { scale, ...(ranges[key] ?? {}) };
  let chart;
  if (key === 'traj') {
    const n = r.trajectories.cars;
    chart = safe((w) => w.drawTrajectories(canvas, r.trajectories, {
      ...opts, title: `${name}: trajectories (seed ${r.summary.seeds[0]})`, carStride: Math.max(1, Math.ceil(n / 100)),
    }));
  } else if (key === 'std') {
    chart = safe((w) => w.drawStd(canvas, [stdSeries(p)], { ...opts, ...referenceOpts(), title: `${name}: std of speed` }));
  } else if (key === 'ss') {
    const series = r.traces.map((tr, i) => ({ label: `car ${tr.car}`, spacing: tr.spacing, v: tr.v, colour: i }));
    const usable = series.filter((s) => s.spacing.every(Number.isFinite));
    if (usable.length === 0) return;
    chart = safe((w) => w.drawSpeedSpacing(canvas, usable, { ...opts, title: `${name}: speed–spacing` }));
  } else if (key === 'st') {
    const tr = r.traces[0];
    const series = [{ label: `car ${tr.car}`, t: tr.t, v: tr.v, colour: 0 }];
    if (tr.car > 1) series.push({ label: `car ${tr.car - 1} (ahead)`, t: tr.t, v: tr.vAhead, colour: 1 });
    chart = safe((w) => w.drawSpeedTime(canvas, series, { ...opts, title: `${name}: speed of car ${tr.car}` }));
  } else if (key === 'gain') {
    const st = r.summary.stability;
    chart = safe((w) => w.drawGain(canvas, [{
      label: `${name} at ${fmt(r.scenario.leader_speed * KMH)} km/h`, omega: r.gain.omega, gain: r.gain.gain,
      hinf: st?.hinf, peakOmega: st?.omega, colour: p.colour,
    }], { ...opts, title: `${name}: |H(jω)|` }));
  }
  p.charts[key]?.free();
  p.charts[key] = chart;
}

function drawPanel(p, ranges) {
  if (!p.result) return;
  timings.plotMs = {};
  for (const { key } of PLOTS) {
    try {
      const t0 = performance.now();
      drawPlot(p, key, ranges);
      timings.plotMs[key] = performance.now() - t0;
    } catch (e) {
      panelMessage(p, `Could not draw the ${key} plot: ${e.message}`);
    }
  }
  showFacts(p);
  p.el.dataset.draws = String(Number(p.el.dataset.draws) + 1);
}

let lastRangesKey = '';
/** Redraws `changedPanel`, and every other panel when the shared ranges moved. */
function redrawAll(changedPanel) {
  const ranges = sharedRanges();
  const key = JSON.stringify(ranges);
  const all = key !== lastRangesKey || !changedPanel;
  lastRangesKey = key;
  for (const p of lab.panels) if (all || p === changedPanel) drawPanel(p, ranges);
  if (all) for (const p of lab.panels) calib.redraw(p);
  drawOverlay(ranges);
  updateTable();
  if (timings.firstPlots === null && lab.panels.some((p) => p.result)) {
    timings.firstPlots = performance.now();
    performance.mark('first-plots');
  }
}

function showFacts(p) {
  const s = p.result.summary;
  const facts = [];
  const collisions = s.collisions.reduce((a, b) => a + b, 0);
  facts.push(h('span', { class: collisions ? 'bad' : '' },
    collisions ? `${collisions} collision${collisions > 1 ? 's' : ''} (first: car ${s.first_collision?.car} at ${fmt(s.first_collision?.time)} s)` : 'no collision'));
  // Below a micrometre the gap is float rounding of a car stopped exactly at its jam spacing.
  facts.push(h('span', {}, `min gap ${fmt(Math.abs(s.min_gap) < 1e-6 ? 0 : s.min_gap)} m`));
  if (s.non_finite) facts.push(h('span', { class: 'bad' }, `stopped: non-finite state of car ${s.non_finite.car} at ${fmt(s.non_finite.time)} s`));
  if (s.concavity?.verdict) facts.push(h('span', { class: 'verdict' }, `front (cars 1–${s.concavity.cars}): ${s.concavity.verdict}, q = ${fmt(s.concavity.curvature, 2)} ± ${fmt(s.concavity.curvature_se, 2)}`));
  if (s.fit?.a !== undefined) facts.push(h('span', {}, `fit: ${fmt(s.fit.a)}·exp(−x/${fmt(s.fit.x0)}) + ${fmt(s.fit.y0)}, R² ${fmt(s.fit.r_squared)}`));
  else if (s.fit?.error) facts.push(h('span', { class: 'muted', title: s.fit.error }, 'no exponential fit'));
  if (s.stability?.hinf !== undefined) facts.push(h('span', {}, `‖H‖∞ = ${fmt(s.stability.hinf, 5)} at ω ${fmt(s.stability.omega)} rad/s (${s.stability.string_stable ? 'string-stable' : 'string-unstable'})`));
  const secs = (p.result.timing?.runMs ?? 0) / 1000;
  facts.push(h('span', { class: 'muted' }, `${fmt(s.vehicle_updates / 1e6)} M vehicle-updates in ${fmt(secs, 2)} s`));
  $('.facts', p.el).replaceChildren(...facts);
}

function hover(p, key, canvas, readout, e) {
  const chart = key === 'overlay' ? overlayChart : p?.charts[key];
  if (!chart) return;
  const dpr = canvas.width / canvas.clientWidth;
  const at = chart.at(e.offsetX * dpr, e.offsetY * dpr);
  if (!at) {
    readout.textContent = '';
    return;
  }
  const [x, y] = at;
  let text = `${fmt(x, 4)} ${chart.xUnit}, ${fmt(y, 4)} ${chart.yUnit}`;
  if (key === 'std' || key === 'overlay') {
    const car = Math.round(x);
    const parts = [];
    for (const q of key === 'overlay' ? lab.panels.filter((r) => r.result) : [p]) {
      const m = q.result.std.mean[car - 1];
      if (m === undefined) continue;
      const sd = q.result.std.sd[car - 1];
      parts.push(`${key === 'overlay' ? `${panelName(q)} ` : ''}${fmt(m)}${q.result.summary.seeds.length > 1 ? ` ± ${fmt(sd, 2)}` : ''}`);
    }
    const ref = (key === 'overlay' ? lab.panels.find((q) => q.result) : p)?.result.std.reference[car - 1];
    text = `car ${car}: ${parts.join(', ')} m/s${ref !== undefined ? ` (field ${fmt(ref)})` : ''}`;
  } else if (key === 'traj') {
    const hit = chart.nearestVehicle(x, y);
    if (hit) text = `car ${hit.vehicle + 1} at ${fmt(hit.t, 4)} s: x ${fmt(hit.x / 1000, 4)} km, ${fmt(hit.v * KMH, 3)} km/h`;
  } else if (key === 'gain') {
    const { omega, gain } = p.result.gain;
    let best = 0;
    for (let i = 1; i < omega.length; i += 1) if (Math.abs(Math.log(omega[i] / x)) < Math.abs(Math.log(omega[best] / x))) best = i;
    text = `ω ${fmt(omega[best], 4)} rad/s: |H| = ${fmt(gain[best], 6)}`;
  }
  readout.textContent = text;
}

// ------------------------------------------------------------------------------------------
// Overlay and Table 1

let overlayChart = null;

function drawOverlay(ranges) {
  const canvas = $('#overlay');
  const done = lab.panels.filter((p) => p.result);
  $('#overlay-box').hidden = done.length === 0;
  if (done.length === 0) return;
  const scale = sizeCanvas(canvas);
  const series = done.map((p) => ({ ...stdSeries(p), label: panelName(p), sd: undefined, fit: undefined }));
  try {
    const chart = safe((w) => w.drawStd(canvas, series, {
      scale, markers: false, ...(ranges.std ?? {}), ...referenceOpts(), title: 'Std of speed: every panel',
    }));
    overlayChart?.free();
    overlayChart = chart;
  } catch (e) {
    message(`Could not draw the overlay: ${e.message}`);
  }
}

function updateTable() {
  const body = $('#table1 tbody');
  const rows = lab.panels.filter((p) => p.result).map((p) => {
    const s = p.result.summary;
    const sc = s.score;
    const ms = (m) => (m ? `${fmt(m.mean)} ± ${fmt(m.sd, 2)}` : '–');
    const cells = sc?.rmse
      ? [ms(sc.rmse), ms(sc.rmspe), ms(sc.rmspe_from_car_2),
        `${fmt(sc.mean_curve.rmse)} / ${fmt(sc.mean_curve.rmspe)} / ${fmt(sc.mean_curve.rmspe_from_car_2)}`]
      : [h('span', { title: sc?.error ?? '' }, 'n/a'), '–', '–', '–'];
    const verdict = s.concavity?.verdict
      ? `${s.concavity.verdict} (q ${fmt(s.concavity.curvature, 2)})`
      : h('span', { title: s.concavity?.error ?? '' }, 'n/a');
    return h('tr', { dataset: { panel: String(p.number) } },
      h('td', {}, h('span', { class: 'swatch', dataset: { colour: String(p.colour) } }), panelName(p)),
      h('td', {}, String(s.seeds.length)),
      ...cells.map((c) => h('td', {}, c)),
      h('td', {}, verdict),
      h('td', {}, String(s.collisions.reduce((a, b) => a + b, 0))));
  });
  body.replaceChildren(...rows);
}

// ------------------------------------------------------------------------------------------
// The field reference (the paper's fit unless www/ngsim.js sets the user's merged data) and the
// measured-leader replay: the NGSIM section's hooks into the panels.

/** Makes `ref` ({std: m/s per car, car 1 first; curve?: {a, x0, y0}; label}) the field
 *  reference of Table 1 and the std plots, or the paper's fit again with `null`; re-runs the
 *  panels. The NGSIM section's merged data come in here, a loaded CSV through loadReference. */
function setFieldReference(ref) {
  try {
    lab.reference = ref ? safe((w) => w.checkReference({ label: String(ref.label).slice(0, 60), std: Array.from(ref.std), curve: ref.curve ?? null })) : null;
  } catch (e) {
    message(`The field reference was not used: ${e.message}`);
    return;
  }
  showReference({ byNgsim: true });
  saveState();
  for (const p of lab.panels) runPanel(p);
}

/** Drives panel `number`'s leader with a measured speed series (`t` in s, `v` in m/s) from
 *  the start of its std window, as the core sets it up (replayScenario: resampled, the window
 *  stretched for the disturbance to reach the last car). Returns the panel; throws when the
 *  core refuses. */
function replayLeader(number, { t, v }) {
  const p = lab.panels.find((q) => q.number === number);
  if (!p) throw new Error(`there is no panel #${number}`);
  const next = structuredClone(panelConfig(p));
  next.scenario = safe((w) => w.replayScenario(next.scenario, Float64Array.from(t), Float64Array.from(v)));
  safe((w) => w.checkPanel(next));
  p.scenario = next.scenario;
  buildScenarioForm(p);
  changed(p);
  return p;
}

// ------------------------------------------------------------------------------------------
// Export

function fileStem(p) {
  return `platoon-lab-${p.number}-${p.spec.model}`;
}

function exportPng(p, key) {
  const canvas = key === 'overlay' ? $('#overlay') : $(`canvas[data-plot="${key}"]`, p.el);
  const name = key === 'overlay' ? 'platoon-lab-overlay.png' : `${fileStem(p)}-${PLOTS.find((x) => x.key === key).name}.png`;
  canvas.toBlob((blob) => blob && download(blob, name), 'image/png');
}

/** Per-car curves: car, mean and s.d. over seeds, the field reference, each seed's curve
 *  (the core's layout, src/sim/csv.rs). */
function curvesCsv(p) {
  return safe((w) => w.stdCurvesCsv(p.result));
}

/** Decimated trajectories of the first seed, as the CLI's `simulate --out` writes them (one
 *  core function, src/sim/csv.rs). */
function trajectoriesCsv(p) {
  return safe((w) => w.trajectoriesCsv(p.result.trajectories));
}

function exportCurves(p) {
  if (!p.result) return panelMessage(p, 'Nothing to export yet: the panel has not run.');
  download(new Blob([curvesCsv(p)], { type: 'text/csv' }), `${fileStem(p)}-std.csv`);
}

function exportTrajectories(p) {
  if (!p.result) return panelMessage(p, 'Nothing to export yet: the panel has not run.');
  download(new Blob([trajectoriesCsv(p)], { type: 'text/csv' }), `${fileStem(p)}-trajectories.csv`);
}

function exportState() {
  download(new Blob([`${JSON.stringify(labState(), null, 2)}\n`], { type: 'application/json' }), 'platoon-lab-state.json');
}

/** Opens a saved lab (Open JSON): the size is checked before the file is read, the text by
 *  the core; a refusal names the field and the lab shown stays. */
async function importState(file) {
  try {
    safe((w) => w.checkBytes(file.name, file.size));
    // Read and checked in an engine worker: a multi-megabyte file must not block the page.
    const state = await engine.parseState(file);
    await applyState(state, `The lab in ${file.name}`);
  } catch (e) {
    message(`${file.name}: ${e.message}`);
  }
}

/** Replaces the lab with a state the core has checked, once the budget allows running it all
 *  (and the user agreed to long work). Resolves false when nothing changed. */
async function applyState(state, what) {
  const configs = state.panels.map((c) => (state.reference ? { ...c, reference: state.reference.std } : c));
  if (!(await approve(what, configs, []))) return false;
  lab.sharedAxes = state.sharedAxes;
  $('#shared-axes').checked = lab.sharedAxes;
  lab.reference = state.reference;
  showReference();
  replacePanels(state.panels);
  return true;
}

/** Load CSV: a field std curve from a `car,std` file (the core's reader: the size is checked
 *  before reading, binary data refused on its first line, every refusal with file:line). */
async function loadReference(file) {
  try {
    safe((w) => w.checkBytes(file.name, file.size));
    lab.reference = await engine.readReference(file); // in a worker, as Open JSON
  } catch (e) {
    message(e.message.startsWith(file.name) ? e.message : `${file.name}: ${e.message}`);
    return;
  }
  showReference();
  saveState();
  for (const p of lab.panels) runPanel(p);
}

/** Shows the field reference in the header and Table 1; unless the NGSIM section set it, tells
 *  that section its merged fit is no longer the reference. */
function showReference({ byNgsim = false } = {}) {
  if (!byNgsim) ngsimHooks?.referenceReplaced();
  $('#reference-name').textContent = lab.reference ? `${lab.reference.label} (${lab.reference.std.length} cars)` : 'paper fit';
  $('#reference-reset').hidden = !lab.reference;
  $('#table1-reference').textContent = lab.reference ? `field data "${lab.reference.label}"` : 'the paper fit';
}

// ------------------------------------------------------------------------------------------
// Start

/** The core's model registry ([{id, label, name, source, stochastic}]), the paper's
 *  experiments ({seeds, experiments}) and a panel's leader perturbations. */
let MODELS = [];
let PAPER = null;
let LEADER_CHOICES = [];

/** Replaces the panels with `partials` completed and checked by the core. */
async function loadPanels(what, partials) {
  try {
    const configs = partials.map(newPanel);
    const withRef = configs.map((c) => (lab.reference ? { ...c, reference: lab.reference.std } : c));
    if (await approve(what, withRef, [])) replacePanels(configs);
  } catch (e) {
    message(`${what}: ${e.message}`);
  }
}

/** Runs one of the paper's experiments (src/sim/paper.rs, through paperExperiments): its
 *  models' presets on its leader perturbation, the paper's seeds each; the other scenario
 *  settings are a new panel's. */
function paperExperiment(id) {
  const { seeds, experiments } = PAPER;
  const x = experiments.find((e) => e.id === id);
  return loadPanels(x.title, x.models.map((m) => ({
    spec: safe((w) => w.preset(m)),
    seeds,
    scenario: { perturbation: structuredClone(x.scenario.perturbation) },
  })));
}

/** Resolves once no run is queued, running or about to start (a debounced edit). */
function whenIdle() {
  return new Promise((resolve) => {
    const check = () => (engine.busy === 0 && !lab.panels.some((p) => p.pending) ? resolve() : setTimeout(check, 20));
    setTimeout(check, 0);
  });
}

function wireControls() {
  $('#add-panel').addEventListener('click', addPanelClicked);
  $('#paper').addEventListener('click', () => paperExperiment('section5'));
  $('#figure7').addEventListener('click', () => paperExperiment('figure7'));
  $('#export-state').addEventListener('click', exportState);
  $('#import-state').addEventListener('change', (e) => {
    const f = e.target.files?.[0];
    if (f) importState(f);
    e.target.value = '';
  });
  $('#reference-file').addEventListener('change', (e) => {
    const f = e.target.files?.[0];
    if (f) loadReference(f);
    e.target.value = '';
  });
  $('#reference-reset').addEventListener('click', () => {
    lab.reference = null;
    showReference();
    saveState();
    for (const p of lab.panels) runPanel(p);
  });
  $('#shared-axes').addEventListener('change', (e) => {
    lab.sharedAxes = e.target.checked;
    saveState();
    redrawAll();
  });
  $('#overlay-png').addEventListener('click', () => exportPng(null, 'overlay'));
  const oc = $('#overlay');
  const ro = $('#overlay-readout');
  oc.addEventListener('mousemove', (e) => hover(null, 'overlay', oc, ro, e));
  oc.addEventListener('mouseleave', () => { ro.textContent = ''; });
  let resizeTimer;
  new ResizeObserver(() => {
    clearTimeout(resizeTimer);
    resizeTimer = setTimeout(() => redrawAll(), 150);
  }).observe(panelsEl);
  window.addEventListener('hashchange', () => {
    if (location.hash !== shownHash) restoreFromHash();
  });
}

/** Opens the lab of a `#lab=` link. Refused (the message names the field) or declined, the
 *  lab shown stays and so does its own hash in the address bar; at start-up the default
 *  scenario is shown instead. Resolves true when the link's lab is shown. */
async function restoreFromHash({ atStart = false, hash = location.hash } = {}) {
  const m = hash.match(/^#lab=(.*)$/s);
  if (!m) return false;
  const instead = atStart ? 'showing the default scenario' : 'the lab shown is unchanged';
  try {
    // The link's length is checked before it is decoded (decoding only shortens it).
    safe((w) => w.checkBytes('the link', m[1].length));
    // A long link is decoded and read in an engine worker, so that it cannot block the page.
    const state = m[1].length > LINK_IN_WORKER ? await engine.parseState(m[1], true) : parseState(decodeURIComponent(m[1]));
    if (await applyState(state, "The link's lab")) return true;
    message(`The link's lab was not run; ${instead}.`, 'info');
  } catch (e) {
    message(`The link's lab state was refused: ${e.message}; ${instead}.`);
  }
  if (!atStart) history.replaceState(null, '', shownHash);
  return false;
}

async function start() {
  timings.moduleStart = performance.now();
  wasmModule = await compile();
  timings.compiled = performance.now();
  await glue.default({ module_or_path: wasmModule });
  glue.init();
  MODELS = glue.models();
  PAPER = glue.paperExperiments();
  LEADER_CHOICES = glue.leaderChoices();
  LIMITS = glue.limits();
  const size = Math.max(1, Math.min(4, navigator.hardwareConcurrency || 2));
  engine = new Engine(wasmModule, size, { onCrash: (text) => message(`${text}; the engine was restarted.`) });
  calib = initCalib({
    engine: () => engine, draw: safe, reference: () => lab.reference, apply: applyParams, saved: saveState, panelName,
  });
  wireControls();
  ngsimHooks = initNgsim({
    module: wasmModule,
    draw: safe,
    panels: () => lab.panels.map((p) => ({ number: p.number, name: panelName(p) })),
    setFieldReference,
    replayLeader,
  });
  if (!(await restoreFromHash({ atStart: true }))) addPanel(newPanel({}));
  updateStatus();
}

window.addEventListener('error', (e) => message(`Unexpected error: ${e.message}`));
window.addEventListener('unhandledrejection', (e) => message(`Unexpected error: ${e.reason?.message ?? e.reason}`));

// For the page tests and the benchmark (tests/page/): read-only views and a few actions.
window.platoonLab = {
  state: labState,
  timings,
  idle: whenIdle,
  panels: () => lab.panels.map((p) => ({ number: p.number, model: p.spec.model, summary: p.result?.summary ?? null })),
  limits: () => LIMITS,
  /** Opens `text` as a `#lab=` link would be (a browser cuts real URLs at 2 MB). */
  openLink: (text) => restoreFromHash({ hash: `#lab=${text}` }),
  curvesCsv: (i) => curvesCsv(lab.panels[i]),
  trajectoriesCsv: (i) => trajectoriesCsv(lab.panels[i]),
  bench: (models, seconds) => engine.bench(models, seconds),
  crashTest: (text) => engine.crashTest(text).catch((e) => e.message),
  workers: () => engine.size,
  calib: (i) => {
    const c = lab.panels[i]?.cal;
    return c ? { running: c.running, mapping: c.mapping, result: c.result && { ...c.result }, map: c.map && { ...c.map } } : null;
  },
};

start().catch((e) => {
  statusEl.textContent = `failed to start: ${e.message}`;
  statusEl.dataset.state = 'failed';
  message(`Platoon Lab could not start: ${e.message}`);
});
