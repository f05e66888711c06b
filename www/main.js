// Platoon Lab's page. The main thread owns the DOM and the canvases: it compiles the wasm
// module once, keeps one instance for validation and drawing (src/web/draw.rs draws the core's
// charts with plotters-canvas, and a canvas can only be drawn where it lives), and hands the
// compiled module to a pool of module workers (www/engine.js, www/worker.js) that run the
// simulations. Nothing is fetched from another origin; the lab's state lives in the URL hash.
//
// The page by feature: context.js (state, the core's instance, budget), panels.js, plots.js,
// overlay.js (overlay and Table 1), draws.js (drawing spread over tasks), exports.js, state.js
// (saved labs, links, references, the paper's experiments), ngsim*.js (the NGSIM section),
// calib.js (Calibrate and Map); this file starts them and wires the header's controls.
import * as glue from './pkg/platoon_lab.js';
import { $, filePicker, initExportSize } from './dom.js';
import { Engine } from './engine.js';
import { initNgsim } from './ngsim.js';
import { initCalib } from './calib.js';
import { growthState } from './growth.js';
import { fieldState } from './field.js';
import { ctx, lab, labState, message, newPanel, panelName, panelsEl, safe, savePending, saveState, statusEl, timings } from './context.js';
import { hover } from './plots.js';
import { redrawAll } from './overlay.js';
import { curvesCsv, exportPng, exportState, exportSvg, trajectoriesCsv } from './exports.js';
import { addPanel, addPanelClicked, applyParams, isBuilding, runPanel, updateStatus } from './panels.js';
import { drawsPending } from './draws.js';
import * as status from './status.js';
import { importState, loadReference, paperExperiment, replayLeader, restoreFromHash, setFieldReference, showReference } from './state.js';

// plotters measures text (axis labels, legends) by appending a <span> whose size and font are
// set with setAttribute('style', …), then reading its offsetHeight and offsetWidth. The page's
// Content-Security-Policy forbids style attributes, but not the CSS object model, so that one
// call is routed through `style.cssText` (same effect, allowed by CSP) instead of being blocked
// and mis-measured. Each reading forces the page's layout, and every drawing measures the same
// tick labels and axis names again: the sizes are kept per text and style (the page loads no
// fonts, so they do not change), and a span measured before answers from them.
{
  const setAttribute = Element.prototype.setAttribute;
  const width = Object.getOwnPropertyDescriptor(HTMLElement.prototype, 'offsetWidth').get;
  const height = Object.getOwnPropertyDescriptor(HTMLElement.prototype, 'offsetHeight').get;
  /** @type {Map<string, [number, number]>} */
  const sizes = new Map();
  Element.prototype.setAttribute = function setAttributeCspSafe(name, value) {
    if (name === 'style' && this instanceof HTMLSpanElement && !this.isConnected) {
      this.style.cssText = value;
      const key = `${value}\n${this.textContent}`;
      const size = () => {
        if (!sizes.has(key)) {
          if (sizes.size > 10000) sizes.clear();
          sizes.set(key, [width.call(this), height.call(this)]);
        }
        return sizes.get(key);
      };
      Object.defineProperty(this, 'offsetWidth', { get: () => size()[0] });
      Object.defineProperty(this, 'offsetHeight', { get: () => size()[1] });
      return undefined;
    }
    return setAttribute.call(this, name, value);
  };
}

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

// ------------------------------------------------------------------------------------------
// Start

/** Resolves once no run is queued, running or about to start (a debounced edit), no worker
 *  has work (the status pill is not busy), no panel is being built, no drawing is queued and
 *  the address bar is written. */
function whenIdle() {
  return new Promise((resolve) => {
    const idle = () => ctx.engine.busy === 0 && !status.busy() && !lab.panels.some((p) => p.pending) && !isBuilding()
      && !drawsPending() && !savePending();
    const check = () => (idle() ? resolve() : setTimeout(check, 20));
    setTimeout(check, 0);
  });
}

function wireControls() {
  $('#add-panel').addEventListener('click', addPanelClicked);
  // The paper's experiments: each button names one of the core's (its tooltip is the core's).
  for (const button of /** @type {NodeListOf<HTMLButtonElement>} */ (document.querySelectorAll('button[data-experiment]'))) {
    const x = ctx.paper.experiments.find((e) => e.id === button.dataset.experiment);
    button.title = x.description;
    button.addEventListener('click', () => paperExperiment(x.id));
  }
  $('#export-state').addEventListener('click', exportState);
  $('#import-picker').replaceWith(filePicker({
    text: 'Open JSON', name: 'Open JSON: a saved lab state', title: 'Open a saved lab state', inputId: 'import-state',
    accept: 'application/json,.json', onfiles: ([f]) => importState(f),
  }).el);
  $('#reference-picker').replaceWith(filePicker({
    text: 'Load CSV', name: 'Load CSV: a field std curve', title: 'CSV of car,std (m/s) rows for cars 1, 2, 3, …, or one std per line', inputId: 'reference-file',
    accept: '.csv,.txt,text/csv,text/plain', onfiles: ([f]) => loadReference(f),
  }).el);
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
  $('#overlay-svg').addEventListener('click', () => exportSvg(null, 'overlay'));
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
    if (location.hash !== ctx.shownHash) restoreFromHash();
  });
}

async function start() {
  timings.moduleStart = performance.now();
  ctx.wasmModule = await compile();
  timings.compiled = performance.now();
  await glue.default({ module_or_path: ctx.wasmModule });
  glue.init();
  ctx.models = glue.models();
  ctx.paper = glue.paperExperiments();
  ctx.leaderChoices = glue.leaderChoices();
  ctx.limits = glue.limits();
  ctx.onRestart = () => redrawAll();
  status.setCancelled(() => lab.cancelled);
  const size = Math.max(1, Math.min(4, navigator.hardwareConcurrency || 2));
  ctx.engine = new Engine(ctx.wasmModule, size, { onCrash: (text) => message(`${text}; the engine was restarted.`) });
  ctx.calib = initCalib({
    engine: () => ctx.engine, draw: safe, reference: () => lab.reference, apply: applyParams, saved: saveState, panelName,
  });
  ctx.growth = { state: growthState };
  ctx.field = { state: fieldState };
  wireControls();
  ctx.ngsimHooks = initNgsim({
    module: ctx.wasmModule,
    draw: safe,
    panels: () => lab.panels.map((p) => ({ number: p.number, name: panelName(p) })),
    setFieldReference,
    replayLeader,
    saved: saveState,
  });
  if (!(await restoreFromHash({ atStart: true }))) addPanel(newPanel({}));
  updateStatus();
}

/** The introduction (index.html's #intro): shown until its button hides it, which this browser
 *  remembers (localStorage; where storage is refused it is hidden for this visit only). */
const INTRO_KEY = 'platoon-lab:intro-hidden';
function initIntro() {
  const intro = $('#intro');
  if (!intro) return;
  let hidden = false;
  try {
    hidden = localStorage.getItem(INTRO_KEY) === '1';
  } catch { /* storage refused: shown */ }
  intro.hidden = hidden;
  $('#intro-close').addEventListener('click', () => {
    intro.hidden = true;
    try {
      localStorage.setItem(INTRO_KEY, '1');
    } catch { /* not remembered */ }
    // The focus goes on to the first of the header's controls, not back to the page's top.
    $('#add-panel').focus();
  });
}
initIntro();
initExportSize();

window.addEventListener('error', (e) => message(`Unexpected error: ${e.message}`));
window.addEventListener('unhandledrejection', (e) => message(`Unexpected error: ${e.reason?.message ?? e.reason}`));

// For the page tests and the benchmark (tests/page/): read-only views and a few actions.
window.platoonLab = {
  state: labState,
  timings,
  idle: whenIdle,
  panels: () => lab.panels.map((p) => ({
    number: p.number, model: p.spec.model, summary: p.result?.summary ?? null, std: p.result ? Array.from(p.result.std.mean) : null,
  })),
  /** The data ranges a panel's plot shows: `{x: [lo, hi], y: [lo, hi]}` at its plot rectangle's edges. */
  axes: (i, key) => {
    const c = lab.panels[i]?.charts[key];
    if (!c) return null;
    const [l, t, r, b] = c.plotRect;
    const lo = c.at(l + 1, b - 1);
    const hi = c.at(r - 1, t + 1);
    return lo && hi ? { x: [lo[0], hi[0]], y: [lo[1], hi[1]] } : null;
  },
  limits: () => ctx.limits,
  /** Opens `text` as a `#lab=` link would be (a browser cuts real URLs at 2 MB). */
  openLink: (text) => restoreFromHash({ hash: `#lab=${text}` }),
  curvesCsv: (i) => curvesCsv(lab.panels[i]),
  trajectoriesCsv: (i) => trajectoriesCsv(lab.panels[i]),
  bench: (models, seconds) => ctx.engine.bench(models, seconds),
  crashTest: (text) => ctx.engine.crashTest(text).catch((e) => e.message),
  workers: () => ctx.engine.size,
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

