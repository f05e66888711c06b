// The parts the panel's Calibrate and Map sections share (www/calib.js, www/calib-map.js): the
// page's hooks, the core's defaults per model, form fields, figures with their hover read-out
// and PNG button, drawing into a figure, errors and the run/cancel state of a section, and
// the request fields both send. Imports nothing of the sections.
import { $, download, drawTarget, exportCanvasPng, exportCanvasSvg, fmt, h, pngButton, sizeCanvas, svgButton } from './dom.js';

/** The page's hooks: {engine(), draw(f), reference(), apply(p, params), saved(), panelName(p)}. */
export let ctx = null;

/** Sets the page's hooks (once, from initCalib). */
export function setHooks(hooks) {
  ctx = hooks;
}

const defaultsCache = new Map();
/** The core's defaults and choices for a model's calibration and maps (cached per model). */
export function defaults(model) {
  if (!defaultsCache.has(model)) defaultsCache.set(model, ctx.draw((w) => w.calibDefaults(model)));
  return defaultsCache.get(model);
}

export function select(p, key, label, choices, value, title, bare = false) {
  const sel = h('select', { dataset: { key }, 'aria-label': label, title },
    choices.map(([v, text]) => h('option', { value: v, selected: v === value }, text)));
  if (bare) return sel;
  return h('label', { class: 'field' }, h('span', { class: 'name', title }, label), sel, h('span'));
}

/** @param {any} p @param {string} key @param {string} label @param {number | string} value
 *  @param {{min?: number, max?: number, step?: number | string, title?: string, bare?: boolean}} [options] */
export function num(p, key, label, value, { min, max, step = 'any', title, bare = false } = {}) {
  const input = h('input', {
    type: 'number', value: String(value), step: String(step), dataset: { key }, 'aria-label': label, title,
    min: min !== undefined ? String(min) : undefined, max: max !== undefined ? String(max) : undefined,
  });
  if (bare) return input;
  return h('label', { class: 'field' }, h('span', { class: 'name', title }, label), input, h('span'));
}

export function field(p, key, label, value, title) {
  const input = h('input', { type: 'text', value: String(value), dataset: { key }, 'aria-label': label, title, placeholder: title });
  return h('label', { class: 'field' }, h('span', { class: 'name', title }, label), input, h('span'));
}

/** The plots' names in their export buttons' accessible names. */
const PLOT_NAMES = { conv: 'convergence', traces: 'parameter traces', best: 'best std curve', gaps: 'gap fit', map: 'parameter map' };

/** A plot's figure: canvas, caption, hover read-out (`readoutAt(chart, x, y)`, device
 *  pixels) and PNG button. */
export function figure(p, key, caption, readoutAt = xyReadout) {
  const canvas = h('canvas', { dataset: { plot: key }, 'aria-label': caption });
  const readout = h('span', { class: 'readout' }, '');
  canvas.addEventListener('mousemove', (e) => hover(p, key, canvas, readout, e, readoutAt));
  canvas.addEventListener('mouseleave', () => { readout.textContent = ''; });
  return h('figure', { class: `plot plot-${key}`, dataset: { plot: key } }, canvas,
    h('figcaption', {}, h('span', { class: 'caption' }, caption), readout,
      pngButton(`the ${PLOT_NAMES[key]} plot of panel #${p.number}`, () => exportPng(p, key)),
      svgButton(`the ${PLOT_NAMES[key]} plot of panel #${p.number}`, () => exportSvg(p, key))));
}

function hover(p, key, canvas, readout, e, readoutAt) {
  const chart = p.cal.charts[key];
  if (!chart) return;
  const dpr = canvas.width / canvas.clientWidth;
  readout.textContent = readoutAt(chart, e.offsetX * dpr, e.offsetY * dpr);
}

/** An XY chart's read-out: the point under the pointer in the axes' units. */
function xyReadout(chart, px, py) {
  const at = chart.at(px, py);
  return at ? `${fmt(at[0], 4)} ${chart.xUnit}, ${fmt(at[1], 4)} ${chart.yUnit}`.trim() : '';
}

export function value(p, key) {
  return $(`[data-key="${key}"]`, p.cal.box).value;
}

/** A number input's value: NaN when empty; text the browser cannot read as a number ("1e",
 *  "-": `validity.badInput`, whose value reads as empty) refused naming the field. */
export function readNumber(input, name = input.getAttribute('aria-label') ?? input.dataset.key) {
  if (input.validity?.badInput) throw Object.assign(new Error(`${name}: not a number (the field's text cannot be read as one)`), { parameter: name });
  const v = input.value.trim();
  return v === '' ? NaN : Number(v);
}

export function numberOf(p, key) {
  return readNumber($(`[data-key="${key}"]`, p.cal.box));
}

/** A parameter's value in the unit the page shows it in (v_max in km/h), by the core's one
 *  conversion (toShown; the map's axes and hover, the result, the bounds). */
export function shownValue(model, name, stored) {
  return ctx.draw((w) => w.toShown(model, name, stored));
}

/** `name = value unit` for each `[name, stored value]`, in the shown units, 4 digits. */
export function paramText(model, params) {
  const units = new Map(defaults(model).free.map((f) => [f.name, f.unit]));
  return params.map(([n, v]) => `${n} = ${fmt(shownValue(model, n, v), 4)}${units.get(n) ? ` ${units.get(n)}` : ''}`).join(', ');
}

export function sectionError(p, which, text) {
  const el = $(`.${which}-error`, p.cal.box);
  el.textContent = text ?? '';
  el.hidden = !text;
}

export function setRunning(p, which, on) {
  const box = p.cal.box;
  const [run, cancelBtn, bar] = which === 'calib'
    ? ['.calibrate', '.calib-cancel', '.calib-progress'] : ['.map-run', '.map-cancel', '.map-progress'];
  $(run, box).disabled = on;
  $(cancelBtn, box).disabled = !on;
  $(bar, box).hidden = !on;
}

export function leanScenario(p) {
  return { ...structuredClone(p.scenario), trajectory_interval: 0, trace_cars: [] };
}

export function referenceField() {
  const ref = ctx.reference();
  return ref ? { curve: Array.from(ref.std) } : 'paper';
}

export function drawInto(p, key, f) {
  const canvas = $(`canvas[data-plot="${key}"]`, p.cal.box);
  if (!canvas || canvas.closest('[hidden]') || canvas.clientWidth === 0) return;
  const scale = sizeCanvas(canvas);
  try {
    const chart = ctx.draw((w) => f(w, drawTarget(canvas), scale));
    p.cal.charts[key]?.free();
    p.cal.charts[key] = chart;
  } catch (e) {
    sectionError(p, key === 'map' ? 'map' : 'calib', `Could not draw the ${key} plot: ${e.message}`);
  }
}

function stem(p, what) {
  return `platoon-lab-${p.number}-${p.spec.model}-${what}`;
}

/** A plot as PNG at 3× its size on screen or the chosen export size (drawn again by the core
 *  through the section's `p.cal.redrawPlot(key)`, see www/dom.js). */
function exportPng(p, key) {
  const canvas = $(`canvas[data-plot="${key}"]`, p.cal.box);
  exportCanvasPng(canvas, `${stem(p, key)}.png`, () => p.cal.redrawPlot(key));
}

/** A plot as SVG at its size on screen (drawn again by the core through the section's
 *  `p.cal.redrawPlot(key)`); a failure is said in the section. */
function exportSvg(p, key) {
  const canvas = $(`canvas[data-plot="${key}"]`, p.cal.box);
  try {
    exportCanvasSvg(canvas, `${stem(p, key)}.svg`, () => p.cal.redrawPlot(key));
  } catch (e) {
    sectionError(p, key === 'map' ? 'map' : 'calib', `Could not save the ${PLOT_NAMES[key]} plot as SVG: ${e.message}`);
  }
}


/** Saves a section's result as CSV (`csv()`, text) or JSON (`saved()`, the object saved). */
export function exportFile(p, what, kind, csv, saved) {
  if (kind === 'csv') download(new Blob([csv()], { type: 'text/csv' }), `${stem(p, what)}.csv`);
  else download(new Blob([`${JSON.stringify(saved(), null, 2)}\n`], { type: 'application/json' }), `${stem(p, what)}.json`);
}
