// Panels: one model each, with its parameter and scenario forms (every value checked by the
// core, a refusal shown next to its input), its run in the engine pool with progress and
// cancel, and its buttons.
import { $, fmt, h, pngButton, svgButton } from './dom.js';
import { CancelledError } from './engine.js';
import { approve, ctx, KMH, lab, message, newPanel, PALETTE_SIZE, panelConfig, panelMessage, panelName, panelsEl, PLOTS, safe, saveState, timings } from './context.js';
import { hover } from './plots.js';
import { redrawAll } from './overlay.js';
import { dropDraws } from './draws.js';
import { show as showStatus } from './status.js';
import { exportCurves, exportPng, exportSvg, exportTrajectories } from './exports.js';
import { attachGrowth, discardGrowth, refreshGrowth } from './growth.js';
import { attachField, discardField, refreshField } from './field.js';

/** @typedef {import('./context.js').Panel} Panel */

export function nextColour() {
  const used = new Set(lab.panels.map((p) => p.colour));
  for (let i = 0; i < PALETTE_SIZE; i += 1) if (!used.has(i)) return i;
  return lab.panels.length % PALETTE_SIZE;
}

/** Panels made on this page (each panel's `uid`). */
let made = 0;

/** Adds a panel from a complete config the core has checked (parseState, newPanel); `save`:
 *  write the lab into the URL now (a replacement writes it once, at its end). */
export function addPanel(config, { run = true, save = true } = {}) {
  const p = {
    uid: ++made,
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
    savedGrowth: config.growth,
    savedField: config.field,
    view: config.view,
  };
  lab.panels.push(p);
  buildPanel(p);
  updateAddButton();
  if (save) saveState();
  if (run) runPanel(p);
  return p;
}

/** "+ Panel": the last panel's model with the paper's settings, within the core's limits. */
export async function addPanelClicked() {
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
export function updateAddButton() {
  const button = $('#add-panel');
  const full = ctx.limits && lab.panels.length >= ctx.limits.panels;
  button.disabled = !!full;
  button.title = full ? `A lab holds at most ${ctx.limits.panels} panels; remove one first` : 'Add a comparison panel';
}

/** Stops what panel `p` runs and lets go of what it holds, now rather than at the page's next
 *  garbage collection: its charts (in the core's memory), its canvases' bitmaps, its queued
 *  drawings and its element.
 *  @param {Panel} p */
function discardPanel(p) {
  clearTimeout(p.timer);
  p.running = false;
  p.runToken += 1;
  ctx.engine.cancel(p);
  ctx.calib.discard(p);
  discardGrowth(p);
  discardField(p);
  for (const c of Object.values(p.charts)) c?.free?.();
  p.charts = {};
  dropDraws(`${p.uid}:`);
  for (const canvas of p.el.querySelectorAll('canvas')) {
    canvas.width = 0;
    canvas.height = 0;
  }
  p.el.remove();
}

/** @param {Panel} p */
export function removePanel(p) {
  discardPanel(p);
  lab.panels = lab.panels.filter((q) => q !== p);
  updateAddButton();
  saveState();
  redrawAll();
}

/** Replacements of the panels begun (a newer one stops an older one still building). */
let replacing = 0;
/** A replacement is building its panels. */
let building = false;

/** Whether panels are being built (www/main.js: the page is not idle meanwhile). */
export function isBuilding() {
  return building;
}

/** Replaces the panels with `configs`, each panel built in a task of its own (a panel's forms
 *  and sections are tens of milliseconds of work: four at once kept the page from answering);
 *  each starts its run as soon as it is built. Resolves once all are there, or once a newer
 *  replacement took over. */
export async function replacePanels(configs) {
  const token = ++replacing;
  for (const p of lab.panels) discardPanel(p);
  lab.panels = [];
  lab.nextNumber = 1;
  lab.cancelled = false;
  building = true;
  const nextTask = () => new Promise((resolve) => { setTimeout(resolve, 0); });
  try {
    for (const c of configs) {
      await nextTask();
      if (token !== replacing) return;
      addPanel(c, { save: false });
    }
    // the address bar in a task of its own too (a long link takes long to replace)
    await nextTask();
    if (token !== replacing) return;
  } finally {
    if (token === replacing) building = false;
  }
  updateAddButton();
  saveState();
  redrawAll();
}

/** A labelled number input whose refusals are shown in place. `param` names what the core
 *  calls it (a model parameter, `scenario.window`, `seeds`), so errors find their input.
 *  @param {{label: string, unit?: string, value: number | string, param: string, min?: number,
 *    max?: number, step?: number | string, title?: string, showRange?: boolean,
 *    onchange: (value: number, input: HTMLInputElement) => void}} field */
export function numberField({ label, unit, value, param, min, max, step = 'any', title, onchange, showRange = false }) {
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

/** @param {Panel} p */
export function fieldError(p, param, text) {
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

/** @param {Panel} p */
export function clearFieldErrors(p) {
  for (const row of p.el.querySelectorAll('.field.invalid')) {
    row.classList.remove('invalid');
    $('.field-error', row).hidden = true;
    $('input', row)?.setAttribute('aria-invalid', 'false');
  }
}

/** Shows a refusal from the core next to its input (or at the top of the panel).
 *  @param {Panel} p */
export function showRefusal(p, e) {
  const param = e.parameter ?? '';
  if (!(param && fieldError(p, param, e.message))) panelMessage(p, e.message);
}

/** @param {Panel} p */
export function buildParamForm(p) {
  const form = $('.params', p.el);
  form.replaceChildren();
  // In the units the paper writes them (the core's choice: 120 km/h for the IDM's v_max).
  const info = safe((w) => w.shownParams(p.spec));
  for (const pi of info) {
    const unit = pi.unit ? ` ${pi.unit}` : '';
    form.append(numberField({
      label: pi.name,
      unit: pi.unit,
      value: pi.value,
      param: pi.name,
      min: pi.min,
      max: pi.max,
      step: pi.integer ? 1 : 'any',
      showRange: true,
      title: `${pi.doc} (${pi.min} to ${pi.max}${unit}${pi.integer ? ', whole number' : ''})`,
      onchange: (v) => {
        if (Number.isNaN(v)) return fieldError(p, pi.name, `${pi.name}: enter a number (${pi.min} to ${pi.max}${unit})`);
        let next;
        try {
          next = { ...panelConfig(p), spec: safe((w) => w.setShownParam(p.spec, pi.name, v)) };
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
  const m = ctx.models.find((x) => x.id === p.spec.model);
  $('.model-source', p.el).textContent = m ? `${m.name} — ${m.source}` : '';
}

/** The configs of every panel but `p` (their results stay in memory while `p` runs).
 *  @param {Panel} p */
export function otherConfigs(p) {
  return lab.panels.filter((q) => q !== p).map(panelConfig);
}

/** Makes `next` (a checked config) panel p's settings once the budget allows it and, for
 *  long work, the user agreed; otherwise p keeps its settings and its forms show them again.
 *  Resolves true when applied.
 *  @param {Panel} p */
export async function commitPanel(p, next) {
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

/** Sets one scenario value (through `update`), checking the whole panel with the core.
 *  @param {Panel} p */
export async function scenarioChange(p, param, update) {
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

/** @param {Panel} p */
export function buildScenarioForm(p) {
  const box = $('.scenario', p.el);
  box.replaceChildren();
  const s = p.scenario;
  const num = (label, unit, value, param, set, extra = {}) =>
    numberField({ label, unit, value, param, ...extra, onchange: (v) => scenarioChange(p, param, (c) => set(c, v)) });
  const seedRow = num('seed', '', p.seed, 'seed', (c, v) => { c.seed = v; }, { step: 1, min: 0, title: 'First seed; the seeds are seed, seed+1, …' });
  $('.unit', seedRow).append(h('button', {
    class: 'random-seed',
    type: 'button',
    'aria-label': `random seed for panel #${p.number}`,
    title: 'A random seed (from the browser\'s cryptographic generator)',
    onclick: (e) => {
      e.preventDefault();
      const seed = safe((w) => w.randomSeed());
      scenarioChange(p, 'seed', (c) => { c.seed = seed; }).then(() => { $('input', seedRow).value = String(p.seed); });
    },
  }, 'random'));
  box.append(
    seedRow,
    num('seeds', '', p.seeds, 'seeds', (c, v) => { c.seeds = v; }, { step: 1, min: 1, max: ctx.limits.seeds, title: 'Number of seeds (runs) averaged' }),
    numberField({
      label: 'cars N', unit: '', value: s.n_vehicles, param: 'scenario.n_vehicles', step: 1, min: 1,
      title: 'Cars in the platoon, leader included (car 1); the traced cars follow it',
      // The traced cars follow N (the core's rule), and the form shows the ones now traced.
      onchange: (v) => scenarioChange(p, 'scenario.n_vehicles', (c) => {
        c.scenario.trace_cars = Array.from(safe((w) => w.traceCarsFor(c.scenario.n_vehicles, v, Uint32Array.from(c.scenario.trace_cars))));
        c.scenario.n_vehicles = v;
      }).then(() => { traced.value = p.scenario.trace_cars.join(', '); }),
    }),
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
  const choices = ctx.leaderChoices.filter((c) => c.preset || c.kind === pert.kind);
  const select = h('select', { 'aria-label': 'leader perturbation' },
    choices.map((c) => h('option', { value: c.kind, selected: pert.kind === c.kind }, c.label)));
  select.addEventListener('change', () => {
    const fresh = structuredClone(choices.find((c) => c.kind === select.value).preset);
    scenarioChange(p, 'scenario.perturbation', (c) => { c.scenario.perturbation = fresh; }).then(() => buildScenarioForm(p));
  });
  box.append(h('label', { class: 'field' }, h('span', { class: 'name', title: 'What disturbs the leader after start-up (Figure 7 needs a disturbance the paper does not state)' }, 'leader'), select, h('span'), h('small')));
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

/** @param {Panel} p */
export function buildPanel(p) {
  const select = h('select', { class: 'model', 'aria-label': 'model' },
    ctx.models.map((m) => h('option', { value: m.id, selected: m.id === p.spec.model }, `${m.label} — ${m.name}`)));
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
    ctx.calib.cancel(p);
    buildParamForm(p);
    $('.panel-title', p.el).textContent = panelName(p);
    changed(p);
  });
  const plots = PLOTS.map(({ key, name, caption }) => {
    const canvas = h('canvas', { dataset: { plot: key }, 'aria-label': caption });
    const readout = h('span', { class: 'readout' }, '');
    const fig = h('figure', { class: `plot plot-${key}`, dataset: { plot: key } }, canvas,
      h('figcaption', {}, h('span', { class: 'caption' }, caption), readout,
        pngButton(`the ${name} plot of panel #${p.number}`, () => exportPng(p, key)),
        svgButton(`the ${name} plot of panel #${p.number}`, () => exportSvg(p, key))));
    canvas.addEventListener('mousemove', (e) => hover(p, key, canvas, readout, e));
    canvas.addEventListener('mouseleave', () => { readout.textContent = ''; });
    return fig;
  });
  p.el = h('section', { class: 'panel', dataset: { panel: String(p.number), draws: '0', runs: '0' } },
    h('header', {},
      h('span', { class: 'swatch', dataset: { colour: String(p.colour) } }),
      h('span', { class: 'panel-title' }, panelName(p)),
      select,
      h('button', { class: 'run', title: 'Run this panel again', 'aria-label': `Run panel #${p.number} again`, onclick: () => runPanel(p) }, 'Run'),
      h('button', { class: 'remove', title: 'Remove this panel', 'aria-label': `Remove panel #${p.number}`, onclick: () => removePanel(p) }, '×')),
    h('div', { class: 'progress', hidden: true },
      h('progress', { max: 1, value: 0 }), h('span', { class: 'progress-text' }, ''),
      h('button', { class: 'cancel', 'aria-label': `Cancel the run of panel #${p.number}`, onclick: () => cancelPanel(p) }, 'Cancel')),
    h('div', { class: 'panel-msg', role: 'alert', hidden: true }),
    h('details', { class: 'settings' }, h('summary', {}, 'Parameters'),
      h('p', { class: 'model-source' }), h('div', { class: 'params' })),
    h('details', { class: 'settings' }, h('summary', {}, 'Scenario, seeds'), h('div', { class: 'scenario' })),
    h('div', { class: 'facts' }),
    h('div', { class: 'plots' }, plots),
    h('footer', {},
      h('button', { class: 'csv-curves', 'aria-label': `CSV: std curves of panel #${p.number}`, onclick: () => exportCurves(p) }, 'CSV: std curves'),
      h('button', { class: 'csv-traj', 'aria-label': `CSV: trajectories of panel #${p.number}`, onclick: () => exportTrajectories(p) }, 'CSV: trajectories')));
  buildParamForm(p);
  buildScenarioForm(p);
  panelsEl.append(p.el);
  ctx.calib.attach(p, p.savedCalib);
  attachGrowth(p, p.savedGrowth);
  attachField(p, p.savedField);
}

/** Sets the panel's parameters to `params` ([[name, value], …], a calibration's best set) and
 *  re-runs it; the core refuses a value outside its range.
 *  @param {Panel} p */
export function applyParams(p, params) {
  let spec = p.spec;
  for (const [name, v] of params) spec = safe((w) => w.setParam(spec, name, v));
  p.spec = spec;
  buildParamForm(p);
  changed(p);
}

/** Re-runs a changed panel: at once when it is idle; after a short pause when it is already
 *  running, so that a burst of edits (spinner clicks) restarts the engine once, not per click.
 *  @param {Panel} p */
export function changed(p) {
  saveState();
  clearTimeout(p.timer);
  p.pending = true;
  p.timer = setTimeout(() => runPanel(p), ctx.engine.isRunning(p) ? 150 : 0);
}

/** @param {Panel} p */
export function setProgress(p, fraction) {
  const box = $('.progress', p.el);
  if (fraction === null) {
    box.hidden = true;
    return;
  }
  box.hidden = false;
  $('progress', box).value = fraction;
  $('.progress-text', box).textContent = `${Math.round(fraction * 100)} %`;
}

/** Cancel: the run stops, the previous results stay, and the panel's settings (its forms, the
 *  URL, Save JSON) go back to those of the results shown, so that nothing claims settings the
 *  plots do not show (and reopening the link does not restart the cancelled run).
 *  @param {Panel} p */
export function cancelPanel(p) {
  p.runToken += 1;
  p.running = false;
  ctx.engine.cancel(p);
  setProgress(p, null);
  p.el.classList.remove('running');
  const back = p.shown && JSON.stringify(settingsOf(p)) !== JSON.stringify(p.shown);
  if (back) restoreSettings(p, p.shown);
  panelMessage(p, p.shown
    ? `Run cancelled; the previous results are kept${back ? ` and the settings are back to theirs (${p.seeds} seed${p.seeds > 1 ? 's' : ''})` : ''}.`
    : 'Run cancelled; nothing has run yet with these settings.');
  lab.cancelled = true;
  updateStatus();
}

/** A panel's own settings (what a result was computed from).
 *  @param {Panel} p */
function settingsOf(p) {
  return { spec: p.spec, scenario: p.scenario, seed: p.seed, seeds: p.seeds };
}

/** Puts saved settings back into panel `p` and its forms, and into the URL.
 *  @param {Panel} p */
function restoreSettings(p, s) {
  const modelChanged = s.spec.model !== p.spec.model;
  const copy = structuredClone(s);
  p.spec = copy.spec;
  p.scenario = copy.scenario;
  p.seed = copy.seed;
  p.seeds = copy.seeds;
  if (modelChanged) ctx.calib.cancel(p);
  $('select.model', p.el).value = p.spec.model;
  $('.panel-title', p.el).textContent = panelName(p);
  clearFieldErrors(p);
  buildParamForm(p);
  buildScenarioForm(p);
  saveState();
}

/** @param {Panel} p */
export async function runPanel(p) {
  clearTimeout(p.timer);
  p.pending = false;
  const token = ++p.runToken;
  ctx.engine.cancel(p); // whatever this panel was running is obsolete
  p.running = false;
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
  p.running = true;
  lab.cancelled = false;
  updateStatus();
  try {
    const result = await ctx.engine.run(p, structuredClone(config), (f) => {
      if (token === p.runToken) setProgress(p, f);
    });
    if (token !== p.runToken) return;
    p.result = result;
    p.shown = structuredClone({ spec: config.spec, scenario: config.scenario, seed: config.seed, seeds: config.seeds });
    p.el.dataset.runs = String(Number(p.el.dataset.runs) + 1);
    redrawAll(p);
    refreshGrowth(p);
    refreshField(p);
    timings.lastRunMs = result.timing?.runMs ?? null;
    // The engine rate for the next estimates, from runs long enough to time.
    if (timings.lastRunMs > 200) timings.rate = result.summary.vehicle_updates / (timings.lastRunMs / 1000);
  } catch (e) {
    if (token !== p.runToken || e instanceof CancelledError) return;
    const reason = e.panic ? e.message : `Run failed: ${e.message}`;
    panelMessage(p, p.result ? `${reason} (the previous results are kept)` : reason);
    if (e.parameter) fieldError(p, e.parameter, e.message);
  } finally {
    if (token === p.runToken) {
      setProgress(p, null);
      p.el.classList.remove('running');
      p.running = false;
    }
    updateStatus();
  }
}

/** The status pill, shown now (www/status.js: running while any worker has work, cancelled
 *  after a cancelled run, else ready). */
export function updateStatus() {
  showStatus();
}
