// A panel's Growth section: the per-link amplification Γᵢ = σᵢ/σᵢ₋₁ of its std
// curves with the seed band and Γ = 1; the empirical transfer from car K − 1 to car K of its
// first seed (Welch's estimate, run on an engine worker) beside the model's linear |H(jω)|,
// with its coherence; the occupancy of a follower's speed–spacing plane and its overlap
// distance to another panel's same follower. Every number, label, default and refusal is the
// core's (src/web/growth.rs); the section is built when first opened.
import { $, download, drawTarget, exportCanvasPng, exportCanvasSvg, fmt, h, pngButton, sizeCanvas, svgButton } from './dom.js';
import { CancelledError } from './engine.js';
import { readNumber } from './calib-form.js';
import { ctx, lab, panelName, safe, saveState } from './context.js';
import { fileStem } from './exports.js';
import { measuredForm, measuredName, measuredRecord } from './growth-measured.js';

/** @typedef {import('./context.js').Panel} Panel */

/** The settings a panel's shown result was computed from (a PanelConfig), or null. */
function shownConfig(p) {
  return p.shown && p.result ? structuredClone(p.shown) : null;
}

/** Adds the Growth section to panel `p`: closed and empty, or as `saved` (the panel's saved
 *  `growth`, checked by the core: src/lab_state/growth.rs) — its fields as typed, open when it
 *  was, the occupancy binned again once the panels it needs have run.
 *  @param {Panel} p @param {any} [saved] */
export function attachGrowth(p, saved) {
  const g = {
    built: false,
    owner: { kind: 'growth', panel: p },
    occOwner: { kind: 'growth-occupancy', panel: p },
    ampOwner: { kind: 'growth-amplitude', panel: p },
    gamma: null,
    transfer: null,
    occupancy: null,
    charts: {},
    shownRun: null,
    el: h('details', { class: 'settings growth', dataset: { section: 'growth' } }, h('summary', {}, 'Growth')),
  };
  /** @type {any} */ (p).growth = g;
  // A click on the summary (the mouse, Enter or Space) builds the section at once, before the
  // click returns, so what is typed next lands in its fields; the `toggle` event, which the
  // browser sends later, refreshes it (and builds it when a script opened it).
  g.el.querySelector('summary').addEventListener('click', () => {
    if (!g.built && !g.el.open) build(p);
  });
  g.el.addEventListener('toggle', () => {
    saveState();
    if (!g.el.open) return;
    if (!g.built) build(p);
    refreshGrowth(p);
  });
  p.el.querySelector('.facts').before(g.el);
  if (saved) {
    build(p);
    const set = (f, v) => { if (v !== undefined && v !== null) f.input.value = String(v); };
    set(g.car, saved.car);
    set(g.segment, saved.segment);
    set(g.occCar, saved.occupancy_car);
    if (saved.measure) g.measure.value = saved.measure;
    g.savedAgainst = saved.against ?? null;
    g.pendingOccupancy = !!saved.occupancy;
    g.el.open = !!saved.open;
  }
}

/** The section as saved (the fields as typed, empty ones left out; the other panel by its
 *  number), or undefined when it holds nothing to keep.
 *  @param {Panel} p */
export function growthState(p) {
  const g = /** @type {any} */ (p).growth;
  if (!g?.built) return undefined;
  const typed = (f) => {
    const v = f.input.value.trim() === '' ? NaN : Number(f.input.value);
    return Number.isFinite(v) ? v : undefined;
  };
  const at = lab.panels.findIndex((q) => String(q.uid) === g.against.value);
  const state = {
    open: g.el.open,
    car: typed(g.car),
    segment: typed(g.segment),
    occupancy_car: typed(g.occCar),
    measure: g.measure.value === g.fields.measures[0].id ? undefined : g.measure.value,
    against: at >= 0 ? at + 1 : (g.savedAgainst ?? undefined),
    occupancy: !!g.occupancy || !!g.pendingOccupancy,
  };
  const kept = Object.fromEntries(Object.entries(state).filter(([, v]) => v !== undefined));
  return kept.open || Object.keys(kept).some((k) => !['open', 'occupancy'].includes(k)) || kept.occupancy ? kept : undefined;
}

/** A saved occupancy binned again once this panel and the panel it is against have run. */
function runPending(p) {
  const g = /** @type {any} */ (p).growth;
  if (!g?.pendingOccupancy || !g.built || !p.result) return;
  const other = g.savedAgainst ? lab.panels[g.savedAgainst - 1] : null;
  if (other && !other.result) return;
  fillAgainst(p);
  g.pendingOccupancy = false;
  occupancy(p);
}

/** A number field of the section: `{row, input, error}`.
 *  @param {string} key @param {string} label @param {string} unit
 *  @param {{value?: any, min?: any, max?: any, placeholder?: string, title?: string}} o */
function field(key, label, unit, { value = '', min, max, placeholder, title }) {
  const input = h('input', { type: 'number', step: '1', value: String(value), min, max, placeholder, title, 'aria-label': label, dataset: { growth: key } });
  const error = h('small', { class: 'field-error', role: 'alert', hidden: true });
  const row = h('label', { class: 'field growth-field', dataset: { growth: key } },
    h('span', { class: 'name', title }, label), input, h('span', { class: 'unit' }, unit), error);
  return { row, input, error };
}

function figure(p, key, caption, redraw, csv) {
  const canvas = h('canvas', { dataset: { plot: key }, 'aria-label': caption });
  const what = `the ${key} plot of panel #${p.number}`;
  const name = `${fileStem(p)}-${key}`;
  const exportSvg = () => {
    try {
      exportCanvasSvg(canvas, `${name}.svg`, redraw);
    } catch (e) {
      say(p, `Could not save ${what} as SVG: ${e.message}`);
    }
  };
  const readout = h('span', { class: 'readout', 'aria-live': 'polite' }, '');
  canvas.addEventListener('mousemove', (e) => {
    // the occupancy's charts are kept by which histogram they draw (drawOcc)
    const chart = p.growth.charts[{ occupancy: 'occupancy-first', 'occupancy-other': 'occupancy-against' }[key] ?? key];
    const dpr = canvas.width / canvas.clientWidth;
    readout.textContent = chart ? readoutAt(p, key, chart, e.offsetX * dpr, e.offsetY * dpr) : '';
  });
  canvas.addEventListener('mouseleave', () => { readout.textContent = ''; });
  const fig = h('figure', { class: `plot growth-plot plot-${key}`, dataset: { plot: key } }, canvas,
    h('figcaption', {}, h('span', { class: 'caption' }, caption), readout,
      pngButton(what, () => exportCanvasPng(canvas, `${name}.png`, redraw)),
      svgButton(what, exportSvg),
      h('button', { type: 'button', class: 'csv', 'aria-label': `CSV of ${what}`, title: 'The plotted series as CSV', onclick: () => {
        const text = csv();
        if (text) download(new Blob([text], { type: 'text/csv' }), `${name}.csv`);
      } }, 'CSV')));
  return { fig, canvas };
}

/** A message in the section (not at a field). */
function say(p, text) {
  const m = $('.growth-msg', p.growth.el);
  m.textContent = text ?? '';
  m.hidden = !text;
}

function setError(f, text) {
  f.error.textContent = text ?? '';
  f.error.hidden = !text;
  f.input.setAttribute('aria-invalid', text ? 'true' : 'false');
  f.row.classList.toggle('invalid', !!text);
}

/** Builds the section for panel `p` (its fields from the core's growthFields). */
function build(p) {
  const g = p.growth;
  g.built = true;
  const config = shownConfig(p) ?? { spec: p.spec, scenario: p.scenario, seed: p.seed, seeds: p.seeds };
  const d = safe((w) => w.growthFields(config));
  g.fields = d;
  g.gammaFig = figure(p, 'amplification', GAMMA_CAPTIONS.std, () => drawGamma(p), () => g.gamma && safe((w) => w.amplificationCsv(g.gamma)));
  g.transferFig = figure(p, 'transfer', 'Empirical transfer from car K − 1 to car K (Welch), beside the linear |H(jω)|; coherence below', () => drawTransfer(p), () => g.transfer && safe((w) => w.transferCsv(g.transfer)));
  g.measuredFig = figure(p, 'transfer-measured', 'The measured platoon’s transfer from car K − 1 to car K (Welch, its whole record); coherence below', () => drawMeasuredTransfer(p), () => g.measuredTransfer && safe((w) => w.transferCsv(g.measuredTransfer)));
  g.measuredFig.fig.hidden = true;
  g.occFig = figure(p, 'occupancy', 'Occupancy of the follower’s speed–spacing plane over the window (first seed)', () => drawOcc(p, 'first'), () => g.occupancy && safe((w) => w.occupancyCsv(g.occupancy)));
  g.occOtherFig = figure(p, 'occupancy-other', 'The same follower of the other panel or the measured platoon, on the same cells', () => drawOcc(p, 'against'), () => g.occupancy && safe((w) => w.occupancyCsv(g.occupancy)));
  g.occOtherFig.fig.hidden = true;
  g.car = field('car', d.car.label, '', { value: d.car.default, min: d.car.min, max: d.car.max, title: 'The transfer is from car K − 1 to car K (2 = the first follower)' });
  g.segment = field('segment', d.segment.label, d.segment.unit, { placeholder: String(d.segment.default_s), title: d.segment.hint });
  g.segment.input.step = 'any';
  g.occCar = field('occupancy-car', d.occupancy_car.label, '', { value: d.occupancy_car.default, min: d.occupancy_car.min, max: d.occupancy_car.max, title: 'The car whose speed–spacing states are binned (2 = the first follower)' });
  g.measure = h('select', { class: 'growth-measure', 'aria-label': 'amplification of', title: 'What the ratio per link is taken of: the std of speed over the window, or the peak-to-peak speed amplitude in it (the panel\'s seeds run again)' },
    ...d.measures.map((m) => h('option', { value: m.id }, m.label)));
  g.measure.addEventListener('change', () => {
    saveState();
    g.shownRun = null;
    refreshGrowth(p);
  });
  g.against = h('select', { class: 'growth-against', 'aria-label': 'against panel', title: 'Another panel, its same follower binned on the same cells' });
  g.against.addEventListener('focus', () => fillAgainst(p));
  // what is typed or picked is the saved section's (the link and Save JSON)
  for (const el of [g.car.input, g.segment.input, g.occCar.input, g.against]) el.addEventListener('change', () => saveState());
  const transferForm = h('form', { class: 'growth-form', novalidate: true, onsubmit: (e) => { e.preventDefault(); estimate(p); } },
    g.car.row, g.segment.row,
    h('button', { type: 'submit', class: 'growth-estimate' }, 'Estimate'),
    h('small', { class: 'note growth-hint' }, d.segment.hint));
  const occForm = h('form', { class: 'growth-form', novalidate: true, onsubmit: (e) => { e.preventDefault(); occupancy(p); } },
    g.occCar.row, h('label', { class: 'field' }, h('span', { class: 'name' }, 'against'), g.against),
    h('button', { type: 'submit', class: 'growth-occupancy' }, 'Occupancy'));
  g.el.append(
    h('div', { class: 'growth-msg', role: 'alert', hidden: true }),
    h('div', { class: 'growth-form' }, h('label', { class: 'field' }, h('span', { class: 'name' }, 'amplification of'), g.measure)),
    h('p', { class: 'growth-summary', 'aria-live': 'polite' }),
    h('div', { class: 'plots growth-plots' }, g.gammaFig.fig, g.transferFig.fig),
    transferForm,
    h('p', { class: 'note growth-transfer-text', 'aria-live': 'polite' }),
    measuredForm(p, d.measured, () => { fillAgainst(p); estimateMeasured(p); }),
    h('p', { class: 'note growth-measured-text', 'aria-live': 'polite' }),
    h('div', { class: 'plots growth-plots' }, g.measuredFig.fig),
    occForm,
    h('p', { class: 'growth-distance', 'aria-live': 'polite' }),
    h('div', { class: 'plots growth-plots' }, g.occFig.fig, g.occOtherFig.fig));
  fillAgainst(p);
}

/** The hover read-out of plot `key` at canvas pixel (px, py): the link under the cursor and
 *  its ratio (mean ± s.d.), the estimate at the nearest frequency, or the occupancy's cell. */
function readoutAt(p, key, chart, px, py) {
  const g = p.growth;
  const at = chart.at(px, py);
  if (!at) return '';
  const [x] = at;
  if (key === 'amplification' && g.gamma) {
    const i = g.gamma.cars.indexOf(Math.round(x));
    if (i < 0) return '';
    const sym = g.gamma.measure === 'amplitude' ? 'Aᵢ/Aᵢ₋₁' : 'Γ';
    const sd = g.gamma.sd?.[i];
    return `car ${g.gamma.cars[i]}: ${sym} ${fmt(g.gamma.gamma[i], 4)}${g.gamma.seeds > 1 && Number.isFinite(sd) ? ` ± ${fmt(sd, 2)}` : ''}`;
  }
  const tr = key === 'transfer-measured' ? g.measuredTransfer : g.transfer;
  if (key.startsWith('transfer') && tr) {
    const { omega, gain, coherence, theory_gain: theory } = tr;
    if (!omega?.length || !(x > 0)) return '';
    let best = 0;
    for (let i = 1; i < omega.length; i += 1) if (Math.abs(Math.log(omega[i] / x)) < Math.abs(Math.log(omega[best] / x))) best = i;
    const th = theory?.[best];
    return `ω ${fmt(omega[best], 4)} rad/s: gain ${fmt(gain[best], 4)}, coherence ${fmt(coherence[best], 3)}${th !== undefined ? `, linear |H| ${fmt(th, 4)}` : ''}`;
  }
  if (key.startsWith('occupancy') && g.occupancy) {
    const cell = chart.cellAt(px, py);
    if (!cell) return '';
    const [ix, iy] = cell;
    const o = key === 'occupancy-other' ? g.occupancy.against : g.occupancy;
    const { spacing_edges: se, speed_edges: ve } = g.occupancy;
    const n = o?.counts?.[ix]?.[iy];
    if (n === undefined) return '';
    return `spacing ${fmt(se[ix], 4)}–${fmt(se[ix + 1], 4)} m, speed ${fmt(ve[iy], 3)}–${fmt(ve[iy + 1], 3)} m/s: ${n} sample${n === 1 ? '' : 's'} (${fmt((100 * n) / o.samples, 3)} %)`;
  }
  return '';
}

/** The other panels with results, as the select's options ("none" first). */
function fillAgainst(p) {
  const g = p.growth;
  const saved = g.savedAgainst ? lab.panels[g.savedAgainst - 1] : null;
  const was = saved ? String(saved.uid) : g.against.value;
  const options = [h('option', { value: '' }, 'no other panel')];
  for (const q of lab.panels) if (q !== p && q.result) options.push(h('option', { value: String(q.uid) }, panelName(q)));
  const measured = measuredName(p);
  if (measured) options.push(h('option', { value: 'measured' }, `measured: ${measured}`));
  g.against.replaceChildren(...options);
  if ([...g.against.options].some((o) => o.value === was)) {
    g.against.value = was;
    g.savedAgainst = null;
  }
}

/** After a run of the panel, or when the section is opened: Γ from the new result, and the
 *  transfer estimated again when the result is new.
 *  @param {Panel} p */
export function refreshGrowth(p) {
  for (const q of lab.panels) runPending(q);
  const g = /** @type {any} */ (p).growth;
  if (!g?.built || !g.el.open || !p.result) return;
  if (g.shownRun === p.result) return;
  g.shownRun = p.result;
  if (g.measure.value === 'amplitude') amplitude(p);
  else showGamma(p, safe((w) => w.growthAmplification(p.result)));
  fillAgainst(p);
  estimate(p);
}

function showGamma(p, gamma) {
  const g = p.growth;
  g.gamma = gamma;
  g.gamma.colour = p.colour;
  const amp = g.measure.value === 'amplitude';
  $('.growth-summary', g.el).textContent = `${amp ? 'Aᵢ/Aᵢ₋₁' : 'Γ'}: ${g.gamma.text}.`;
  const caption = amp ? GAMMA_CAPTIONS.amplitude : GAMMA_CAPTIONS.std;
  $('.caption', g.gammaFig.fig).textContent = caption;
  g.gammaFig.canvas.setAttribute('aria-label', caption);
  drawGamma(p);
}

const GAMMA_CAPTIONS = {
  std: 'Per-link amplification Γᵢ = σᵢ/σᵢ₋₁ of the std of speed, mean ± s.d. over the seeds',
  amplitude: 'Per-link ratio Aᵢ/Aᵢ₋₁ of the peak-to-peak speed in the window, mean ± s.d. over the seeds',
};

/** The amplitude ratio per link: the panel's seeds run again on an engine worker with the
 *  peak-to-peak speeds recorded; the Γ plot shows it once it is back. */
async function amplitude(p) {
  const g = p.growth;
  const config = shownConfig(p);
  if (!config) return;
  const token = (g.ampToken = (g.ampToken ?? 0) + 1);
  ctx.engine.cancel(g.ampOwner);
  $('.growth-summary', g.el).textContent = 'Aᵢ/Aᵢ₋₁: running the seeds again with their peak-to-peak speeds…';
  try {
    const a = await ctx.engine.submit({ type: 'growth-amplitude', config }, g.ampOwner);
    if (token !== g.ampToken || g.measure.value !== 'amplitude') return;
    showGamma(p, a);
  } catch (e) {
    if (e instanceof CancelledError || token !== g.ampToken) return;
    say(p, `No amplitude ratio: ${e.message}`);
  }
}

function drawChart(p, key, canvas, draw) {
  const g = p.growth;
  g.charts[key]?.free();
  g.charts[key] = null;
  const scale = sizeCanvas(canvas);
  g.charts[key] = safe((w) => draw(w, drawTarget(canvas), { scale }));
}

function drawGamma(p) {
  const g = p.growth;
  if (!g.gamma) return;
  drawChart(p, 'amplification', g.gammaFig.canvas, (w, t, o) => w.drawAmplification(t, g.gamma, { ...o, title: `${panelName(p)}: amplification per link` }));
}

function drawTransfer(p) {
  const g = p.growth;
  if (!g.transfer) return;
  drawChart(p, 'transfer', g.transferFig.canvas, (w, t, o) => w.drawTransfer(t, g.transfer, { ...o, title: `${panelName(p)}: transfer to car ${g.transfer.car}` }));
}

function drawOcc(p, which) {
  const g = p.growth;
  if (!g.occupancy || (which === 'against' && !g.occupancy.against)) return;
  const fig = which === 'against' ? g.occOtherFig : g.occFig;
  const title = which === 'against' ? `${g.occAgainstName}: car ${g.occupancy.car}` : `${panelName(p)}: car ${g.occupancy.car}`;
  drawChart(p, `occupancy-${which}`, fig.canvas, (w, t, o) => w.drawOccupancy(t, g.occupancy, which, { ...o, title }));
}

/** A whole number from a field, or NaN (the core refuses it at the field). */
/** A field's number, undefined when empty (the core's default); text the browser cannot read
 *  as a number ("1e", "-") is refused at the field (readNumber) and gives null. */
function value(f) {
  try {
    const v = readNumber(f.input);
    return Number.isNaN(v) ? undefined : v;
  } catch (e) {
    setError(f, e.message);
    return null;
  }
}

/** The transfer from the fields, on an engine worker; a refusal is shown at its field and the
 *  previous plot stays. */
async function estimate(p) {
  const g = p.growth;
  const config = shownConfig(p);
  if (!config) return say(p, 'The panel has not run yet.');
  setError(g.car, null);
  setError(g.segment, null);
  say(p, null);
  const [carTyped, segment] = [value(g.car), value(g.segment)];
  if (carTyped === null || segment === null) return;
  const car = carTyped ?? g.fields.car.default;
  const token = (g.transferToken = (g.transferToken ?? 0) + 1);
  ctx.engine.cancel(g.owner);
  g.el.classList.add('busy');
  try {
    const t = await ctx.engine.submit({ type: 'growth-transfer', config, car, segment: segment ?? null }, g.owner);
    if (token !== g.transferToken) return;
    t.colour = p.colour;
    g.transfer = t;
    $('.growth-transfer-text', g.el).textContent = `Transfer from car ${t.car - 1} to car ${t.car}: ${t.text}.${t.theory_label ? '' : ` ${t.model} has no linear |H(jω)|: the estimate alone.`}`;
    drawTransfer(p);
    await estimateMeasured(p);
  } catch (e) {
    if (e instanceof CancelledError || token !== g.transferToken) return;
    const at = e.parameter === 'car' ? g.car : e.parameter === 'segment' || e.parameter === 'window' ? g.segment : null;
    if (at) setError(at, e.message);
    else say(p, `No transfer: ${e.message}`);
  } finally {
    if (token === g.transferToken) g.el.classList.remove('busy');
  }
}

/** The measured platoon's transfer to the same car with the same segment (main thread: a
 *  Welch estimate of a record takes milliseconds); its refusal is said under its plot. */
async function estimateMeasured(p) {
  const g = p.growth;
  const note = $('.growth-measured-text', g.el);
  if (!measuredName(p)) return;
  const [carTyped, segment] = [value(g.car), value(g.segment)];
  if (carTyped === null || segment === null) return;
  const car = carTyped ?? g.fields.car.default;
  try {
    const record = await measuredRecord(p);
    const t = safe((w) => w.measuredTransfer(record, measuredName(p), car, segment ?? undefined));
    t.colour = p.colour + 1;
    g.measuredTransfer = t;
    g.measuredFig.fig.hidden = false;
    note.textContent = `Measured transfer from car ${t.car - 1} to car ${t.car}: ${t.text}.`;
    drawMeasuredTransfer(p);
  } catch (e) {
    note.textContent = `No measured transfer: ${e.problem?.message ?? e.message}`;
  }
}

function drawMeasuredTransfer(p) {
  const g = p.growth;
  if (!g.measuredTransfer || g.measuredFig.fig.hidden) return;
  drawChart(p, 'transfer-measured', g.measuredFig.canvas, (w, t, o) => w.drawTransfer(t, g.measuredTransfer, { ...o, title: `measured: transfer to car ${g.measuredTransfer.car}` }));
}

/** The occupancy of the chosen follower (and the other panel's), on an engine worker. */
async function occupancy(p) {
  const g = p.growth;
  const config = shownConfig(p);
  if (!config) return say(p, 'The panel has not run yet.');
  setError(g.occCar, null);
  say(p, null);
  const other = lab.panels.find((q) => String(q.uid) === g.against.value);
  const against = other ? shownConfig(other) : null;
  const carTyped = value(g.occCar);
  if (carTyped === null) return;
  const car = carTyped ?? g.fields.occupancy_car.default;
  const token = (g.occToken = (g.occToken ?? 0) + 1);
  ctx.engine.cancel(g.occOwner);
  try {
    const measured = g.against.value === 'measured' ? await measuredRecord(p) : null;
    const o = measured
      ? await ctx.engine.submit({ type: 'growth-occupancy-measured', config, car, record: measured }, g.occOwner)
      : await ctx.engine.submit({ type: 'growth-occupancy', config, car, against }, g.occOwner);
    if (token !== g.occToken) return;
    g.occupancy = o;
    saveState();
    g.occAgainstName = measured ? `measured: ${measuredName(p)}` : other ? panelName(other) : '';
    g.occOtherFig.fig.hidden = !o.against;
    $('.growth-distance', g.el).textContent = o.distance
      ? `Car ${o.car}: ${o.distance.kind} distance to ${g.occAgainstName} = ${o.distance.value.toFixed(4)} (${o.definition}); ${o.samples} and ${o.against.samples} samples.`
      : `Car ${o.car}: ${o.samples} samples over ${o.window[0]}–${o.window[1]} s (pick another panel for the ${o.definition}).`;
    drawOcc(p, 'first');
    drawOcc(p, 'against');
  } catch (e) {
    if (e instanceof CancelledError || token !== g.occToken) return;
    if (e.parameter === 'car') setError(g.occCar, e.message);
    else say(p, `No occupancy: ${e.message}`);
  }
}

/** Frees the section's charts and stops its jobs (the panel is removed).
 *  @param {Panel} p */
export function discardGrowth(p) {
  const g = /** @type {any} */ (p).growth;
  if (!g) return;
  ctx.engine.cancel(g.owner);
  ctx.engine.cancel(g.occOwner);
  ctx.engine.cancel(g.ampOwner);
  for (const c of Object.values(g.charts)) c?.free();
  g.charts = {};
}

/** The NGSIM section's Γ plot (www/ngsim-views.js): the per-link amplification of one
 *  measured curve (an NGSIM platoon or an imported experiment) chosen in a select, with Γ = 1
 *  and the summary, exported like the other plots. */
const ngsim = { fig: null, canvas: null, select: null, text: null, data: null, chart: null };

function drawNgsimGamma() {
  if (!ngsim.data) return;
  ngsim.chart?.free();
  ngsim.chart = null;
  const scale = sizeCanvas(ngsim.canvas);
  ngsim.chart = safe((w) => w.drawAmplification(drawTarget(ngsim.canvas), ngsim.data, { scale, title: 'Amplification per link of a measured platoon' }));
}

/** Builds (once) and draws the NGSIM Γ plot in the curves `box` for `curves` (each `{id,
 *  label, short?, std, colour}`).
 *  @param {HTMLElement} box @param {any[]} curves */
export function ngsimGrowth(box, curves) {
  if (!ngsim.fig || !box.contains(ngsim.fig)) {
    ngsim.canvas = h('canvas', { class: 'ngsim-gamma', 'aria-label': 'Per-link amplification of a measured curve' });
    ngsim.select = h('select', { class: 'ngsim-gamma-curve', 'aria-label': 'curve whose amplification is drawn' });
    ngsim.select.addEventListener('change', () => ngsimGrowth(box, ngsim.curves));
    ngsim.text = h('span', { class: 'ngsim-gamma-text', 'aria-live': 'polite' });
    const what = 'the measured amplification plot';
    ngsim.fig = h('figure', { class: 'plot growth-plot plot-ngsim-amplification' }, ngsim.canvas,
      h('figcaption', {}, h('span', { class: 'caption' }, 'Per-link amplification Γᵢ = σᵢ/σᵢ₋₁ of ', ngsim.select, ': ', ngsim.text),
        pngButton(what, () => exportCanvasPng(ngsim.canvas, 'platoon-lab-ngsim-amplification.png', drawNgsimGamma)),
        svgButton(what, () => exportCanvasSvg(ngsim.canvas, 'platoon-lab-ngsim-amplification.svg', drawNgsimGamma)),
        h('button', { type: 'button', class: 'csv', 'aria-label': `CSV of ${what}`, title: 'The plotted series as CSV', onclick: () => {
          if (ngsim.data) download(new Blob([safe((w) => w.amplificationCsv(ngsim.data))], { type: 'text/csv' }), 'platoon-lab-ngsim-amplification.csv');
        } }, 'CSV')));
    (box.querySelector('.curve-plots') ?? box).append(ngsim.fig);
  }
  ngsim.curves = curves;
  ngsim.fig.hidden = curves.length === 0;
  if (!curves.length) return;
  const was = ngsim.select.value;
  ngsim.select.replaceChildren(...curves.map((c) => h('option', { value: String(c.id) }, c.short ?? c.label)));
  if (curves.some((c) => String(c.id) === was)) ngsim.select.value = was;
  const c = curves.find((x) => String(x.id) === ngsim.select.value) ?? curves[0];
  ngsim.data = safe((w) => w.curveAmplification(Float64Array.from(c.std), c.short ?? c.label));
  ngsim.data.colour = c.colour;
  ngsim.text.textContent = `${ngsim.data.text}.`;
  drawNgsimGamma();
}
