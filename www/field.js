// A panel's Speed field section: Edie's speed, flow or density (Edie 1963:
// distance travelled over time spent, distance over the cell's area, time over the area) of
// the panel's shown run (its first seed, at the model's step) on a time × space grid, computed
// on an engine worker by the core (src/web/field.rs speedField: the CLI's `field --json`) and
// drawn by it with its colour bar (drawField). The cell DT:DX and an optional window are typed;
// the quantities' labels and units, the default cell, every refusal and the CSV (the CLI's
// `field --out`) are the core's. The section is built when first opened.
import { $, download, drawTarget, exportCanvasPng, exportCanvasSvg, fmt, h, pngButton, sizeCanvas, svgButton } from './dom.js';
import { CancelledError } from './engine.js';
import { readNumber } from './calib-form.js';
import { ctx, panelName, safe, saveState } from './context.js';
import { fileStem } from './exports.js';

/** @typedef {import('./context.js').Panel} Panel */

/** The section of panel `p` (its `fieldSection`). @param {Panel} p @returns {any} */
const sectionOf = (p) => /** @type {any} */ (p).fieldSection;

/** Adds the Speed field section to panel `p`: closed and empty, or as `saved` (the panel's
 *  saved `field`, checked by the core: src/lab_state/field.rs) — its quantity, cell and window,
 *  open when it was (the field computed again once the panel has run).
 *  @param {Panel} p @param {any} [saved] */
export function attachField(p, saved) {
  const g = {
    built: false,
    owner: { kind: 'speed-field', panel: p },
    field: null,
    chart: null,
    shownRun: null,
    request: { cell: saved?.cell ?? null, window: saved?.window ?? null },
    el: h('details', { class: 'settings speed-field', dataset: { section: 'field' } }, h('summary', {}, 'Speed field')),
  };
  /** @type {any} */ (p).fieldSection = g;
  // As the Growth section: a click on the summary builds it at once (what is typed next lands
  // in its fields); the later `toggle` computes the field.
  g.el.querySelector('summary').addEventListener('click', () => {
    if (!g.built && !g.el.open) build(p);
  });
  g.el.addEventListener('toggle', () => {
    saveState();
    if (!g.el.open) return;
    if (!g.built) build(p);
    refreshField(p);
  });
  p.el.querySelector('.facts').before(g.el);
  if (saved) {
    build(p);
    const set = (input, v) => { if (v !== undefined && v !== null) input.value = String(v); };
    set(g.dt.input, saved.cell?.[0]);
    set(g.dx.input, saved.cell?.[1]);
    set(g.from.input, saved.window?.[0]);
    set(g.to.input, saved.window?.[1]);
    if (saved.quantity) g.quantity.value = saved.quantity;
    g.el.open = !!saved.open;
  }
}

/** The section as saved: open or not, the quantity, and the cell and window of the field last
 *  computed (absent: the core's default); undefined when it holds nothing to keep.
 *  @param {Panel} p */
export function fieldState(p) {
  const g = sectionOf(p);
  if (!g?.built) return undefined;
  const state = {
    open: g.el.open,
    quantity: g.quantity.value === g.fields.quantities[0].id ? undefined : g.quantity.value,
    cell: g.request.cell ?? undefined,
    window: g.request.window ?? undefined,
  };
  const kept = Object.fromEntries(Object.entries(state).filter(([, v]) => v !== undefined));
  return kept.open || Object.keys(kept).length > 1 ? kept : undefined;
}

/** A number field of the section: `{row, input, error}`. */
function numberField(key, label, unit, placeholder, title) {
  const input = h('input', { type: 'number', step: 'any', placeholder, title, 'aria-label': label, dataset: { field: key } });
  const error = h('small', { class: 'field-error', role: 'alert', hidden: true });
  const row = h('label', { class: 'field field-cell', dataset: { field: key } },
    h('span', { class: 'name', title }, label), input, h('span', { class: 'unit' }, unit), error);
  return { row, input, error };
}

function setError(f, text) {
  f.error.textContent = text ?? '';
  f.error.hidden = !text;
  f.input.setAttribute('aria-invalid', text ? 'true' : 'false');
  f.row.classList.toggle('invalid', !!text);
}

/** A message in the section (not at a field). */
function say(p, text) {
  const m = $('.field-msg', sectionOf(p).el);
  m.textContent = text ?? '';
  m.hidden = !text;
}

/** Builds the section for panel `p` (its labels from the core's fieldFields). */
function build(p) {
  const g = sectionOf(p);
  g.built = true;
  const d = safe((w) => w.fieldFields());
  g.fields = d;
  const [dt, dx] = d.default_cell;
  const cellHint = `The cell's duration DT and length DX; empty: ${dt} s × ${dx} m, widened in 1–2–5 steps to at most 200 cells along an axis. At most ${d.max_cells} cells (the ${d.limit} limit: ${d.why})`;
  g.dt = numberField('dt', 'cell DT', 's', String(dt), cellHint);
  g.dx = numberField('dx', 'cell DX', 'm', String(dx), cellHint);
  g.from = numberField('from', 'window from', 's', '0', 'The time window of the grid; empty: the whole run');
  g.to = numberField('to', 'window to', 's', '', 'The time window of the grid; empty: the whole run');
  g.quantity = h('select', { class: 'field-quantity', 'aria-label': 'quantity drawn', title: 'Edie’s generalized definitions: d(A) the distance travelled and t(A) the time spent in cell A of area |A|' },
    ...d.quantities.map((q) => h('option', { value: q.id }, `${q.label} (${q.display_unit})`)));
  g.quantity.addEventListener('change', () => {
    saveState();
    draw(p);
  });
  const canvas = h('canvas', { dataset: { plot: 'field' }, 'aria-label': `Speed field of panel #${p.number}` });
  g.canvas = canvas;
  const what = `the speed field plot of panel #${p.number}`;
  const name = `${fileStem(p)}-field`;
  const readout = h('span', { class: 'readout', 'aria-live': 'polite' }, '');
  canvas.addEventListener('mousemove', (e) => {
    const dpr = canvas.width / canvas.clientWidth;
    readout.textContent = g.chart ? readoutAt(p, e.offsetX * dpr, e.offsetY * dpr) : '';
  });
  canvas.addEventListener('mouseleave', () => { readout.textContent = ''; });
  const exportSvg = () => {
    try {
      exportCanvasSvg(canvas, `${name}.svg`, () => draw(p));
    } catch (e) {
      say(p, `Could not save ${what} as SVG: ${e.message}`);
    }
  };
  g.fig = h('figure', { class: 'plot field-plot plot-field', dataset: { plot: 'field' } }, canvas,
    h('figcaption', {}, h('span', { class: 'caption' }, 'Edie’s field of the first seed over time × position (the model’s step); a blank cell no vehicle was in'), readout,
      pngButton(what, () => exportCanvasPng(canvas, `${name}.png`, () => draw(p))),
      svgButton(what, exportSvg),
      h('button', { type: 'button', class: 'csv', 'aria-label': `CSV of ${what}`, title: 'Every cell: its edges (s, m), speed (m/s), flow (veh/s), density (veh/m); the CLI’s field --out', onclick: () => {
        if (g.field) download(new Blob([safe((w) => w.fieldCsv(g.field))], { type: 'text/csv' }), `${name}.csv`);
      } }, 'CSV')));
  g.fig.hidden = true;
  for (const f of [g.dt, g.dx, g.from, g.to]) f.input.addEventListener('change', () => saveState());
  const form = h('form', { class: 'field-form', novalidate: true, onsubmit: (e) => { e.preventDefault(); compute(p); } },
    g.dt.row, g.dx.row, g.from.row, g.to.row,
    h('label', { class: 'field' }, h('span', { class: 'name' }, 'quantity'), g.quantity),
    h('button', { type: 'submit', class: 'field-compute' }, 'Compute'));
  g.el.append(
    h('div', { class: 'field-msg', role: 'alert', hidden: true }),
    form,
    h('p', { class: 'note field-summary', 'aria-live': 'polite' }),
    h('div', { class: 'plots field-plots' }, g.fig));
}

/** The quantity shown, as fieldFields gives it. */
function quantity(g) {
  return g.fields.quantities.find((q) => q.id === g.quantity.value) ?? g.fields.quantities[0];
}

/** The read-out of the cell under canvas pixel (px, py): its time and space edges and its
 *  three quantities in their display units. */
function readoutAt(p, px, py) {
  const g = sectionOf(p);
  const cell = g.chart.cellAt(px, py);
  if (!cell || !g.field) return '';
  const [i, j] = cell;
  const f = g.field;
  const te = f.t_edges;
  const xe = f.x_edges;
  if (i + 1 >= te.length || j + 1 >= xe.length) return '';
  const values = g.fields.quantities.map((q) => {
    const v = f[q.id]?.[i]?.[j];
    return `${q.id} ${v === null || v === undefined ? '–' : `${fmt(v * q.factor, 4)} ${q.display_unit}`}`;
  });
  const empty = f.speed[i][j] === null ? ' (no vehicle)' : '';
  return `t ${fmt(te[i], 6)}–${fmt(te[i + 1], 6)} s, x ${fmt(xe[j], 6)}–${fmt(xe[j + 1], 6)} m: ${values.join(', ')}${empty}`;
}

/** Draws the field's chosen quantity (the previous drawing stays when there is none). */
function draw(p) {
  const g = sectionOf(p);
  if (!g?.field || g.fig.hidden) return;
  g.chart?.free();
  g.chart = null;
  const scale = sizeCanvas(g.canvas);
  const q = quantity(g);
  g.chart = safe((w) => w.drawField(drawTarget(g.canvas), g.field, { scale, quantity: q.id, title: `${panelName(p)}: ${q.id}, seed ${g.field.source.seed}` }));
}

/** After a run of the panel, or when the section is opened: the field of the new result.
 *  @param {Panel} p */
export function refreshField(p) {
  const g = sectionOf(p);
  if (!g?.built || !g.el.open || !p.result || g.shownRun === p.result) return;
  g.shownRun = p.result;
  const set = (input, v) => { if (input.value.trim() === '' && v !== null && v !== undefined) input.value = String(v); };
  // a saved cell or window the fields do not show yet (the section restored before it ran)
  set(g.dt.input, g.request.cell?.[0]);
  set(g.dx.input, g.request.cell?.[1]);
  set(g.from.input, g.request.window?.[0]);
  set(g.to.input, g.request.window?.[1]);
  compute(p);
}

/** A field's number: undefined when empty, null when its text is not a number (refused at
 *  the field). */
function value(f) {
  try {
    const v = readNumber(f.input);
    return Number.isNaN(v) ? undefined : v;
  } catch (e) {
    setError(f, e.message);
    return null;
  }
}

/** The field of the typed cell and window, on an engine worker; a refusal is shown at its
 *  field in the core's words and the previous plot stays. */
async function compute(p) {
  const g = sectionOf(p);
  const config = p.shown && p.result ? structuredClone(p.shown) : null;
  if (!config) return say(p, 'The panel has not run yet.');
  for (const f of [g.dt, g.dx, g.from, g.to]) setError(f, null);
  say(p, null);
  const [dt, dx, from, to] = [value(g.dt), value(g.dx), value(g.from), value(g.to)];
  if ([dt, dx, from, to].includes(null)) return;
  // One side of the cell typed: the other is the last field's (or the core's default cell).
  const last = g.field?.cell ?? g.fields.default_cell;
  const cell = dt === undefined && dx === undefined ? null : [dt ?? last[0], dx ?? last[1]];
  const window = from === undefined && to === undefined ? null : [from ?? 0, to ?? config.scenario.duration];
  const request = { spec: config.spec, scenario: config.scenario, seed: config.seed, ...(cell ? { cell } : {}), ...(window ? { window } : {}) };
  const token = (g.token = (g.token ?? 0) + 1);
  ctx.engine.cancel(g.owner);
  g.el.classList.add('busy');
  try {
    const { field, ms } = await ctx.engine.submit({ type: 'speed-field', request }, g.owner);
    if (token !== g.token) return;
    g.field = field;
    g.ms = ms;
    g.request = { cell, window };
    saveState();
    const [nt, nx] = [field.t_edges.length - 1, field.x_edges.length - 1];
    if (!cell) {
      g.dt.input.placeholder = String(field.cell[0]);
      g.dx.input.placeholder = String(field.cell[1]);
    }
    $('.field-summary', g.el).textContent = `Seed ${field.source.seed}, paths every ${field.source.interval} s: ${nt} × ${nx} cells of ${field.cell[0]} s × ${field.cell[1]} m over ${field.t_edges[0]}–${field.t_edges[nt]} s and ${field.x_edges[0]}–${field.x_edges[nx]} m, ${field.occupied} occupied (run and field ${Math.round(ms)} ms on an engine worker).`;
    g.fig.hidden = false;
    draw(p);
  } catch (e) {
    if (e instanceof CancelledError || token !== g.token) return;
    const at = e.parameter === 'cell' ? (/the cell's DX is/.test(e.message) ? g.dx : g.dt)
      : e.parameter === 'window' || e.parameter === 'scenario.window' ? g.from : null;
    if (at) setError(at, e.message);
    else say(p, `No speed field: ${e.message}`);
  } finally {
    if (token === g.token) g.el.classList.remove('busy');
  }
}

/** Frees the section's chart and stops its job (the panel is removed).
 *  @param {Panel} p */
export function discardField(p) {
  const g = sectionOf(p);
  if (!g) return;
  ctx.engine.cancel(g.owner);
  g.chart?.free();
  g.chart = null;
}
