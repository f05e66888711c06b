// A panel's Map section: a 1D or 2D grid of the core's SweepPlan, one job per cell
// over the engine's workers, the heatmap filling in as cells arrive; its export and saved
// state. Imported by www/calib.js (which adds the section to the panel); imports only the
// shared parts (www/calib-form.js).
import { $, fmt, h } from './dom.js';
import { CancelledError } from './engine.js';
import {
  ctx, defaults, drawInto, exportFile, figure, leanScenario, num, numberOf, referenceField, sectionError, select, setRunning, shownValue, value,
} from './calib-form.js';
import { queueDraw } from './draws.js';

/** The Map section of panel `p` for the model's defaults `d` (wire it with wireMap). */
export function mapSection(p, d) {
  const axisRow = (axis, optional) => {
    const names = d.free.map((f) => f.name);
    const first = optional ? '' : names[0];
    const choices = optional ? [['', '— (1D sweep)'], ...names.map((n) => [n, n])] : names.map((n) => [n, n]);
    const row = h('div', { class: 'map-axis', dataset: { axis } },
      h('span', { class: 'name' }, `${axis} axis`),
      select(p, `map_${axis}`, `${axis} parameter`, choices, optional && names.length > 1 ? names[1] : first, `Parameter on the ${axis} axis`, true),
      num(p, `map_${axis}_lo`, `${axis} from`, '', { step: 'any', bare: true }),
      num(p, `map_${axis}_hi`, `${axis} to`, '', { step: 'any', bare: true }),
      num(p, `map_${axis}_n`, `${axis} values`, d.map_values, { min: 1, max: d.max_axis_values, step: 1, bare: true, title: 'Number of values, from LO to HI inclusive' }));
    return row;
  };
  return h('details', { class: 'settings map', dataset: { section: 'map' } },
    h('summary', {}, 'Map'),
    h('p', { class: 'note' }, d.map_about),
    h('div', { class: 'map-axes' }, axisRow('x', false), axisRow('y', true)),
    h('div', { class: 'calib-opts' },
      num(p, 'map_seeds', 'seeds', d.seeds, { min: 1, max: d.max_seeds, step: 1, title: 'Seeds per cell' }),
      select(p, 'map_measure', 'colour by', d.measures.map((m) => [m.id, m.unit ? `${m.label} (${m.unit})` : m.label]), d.measures[0].id, 'What the cells show')),
    h('div', { class: 'calib-actions' },
      h('button', { class: 'map-run', type: 'button', onclick: () => runMap(p) }, 'Map'),
      h('button', { class: 'map-cancel', type: 'button', disabled: true, onclick: () => ctx.engine().cancel(p.cal.mapOwner) }, 'Cancel'),
      h('progress', { class: 'map-progress', max: 1, value: 0, hidden: true, 'aria-label': 'map progress' }),
      h('span', { class: 'map-status', role: 'status' })),
    h('div', { class: 'map-error', role: 'alert', hidden: true }),
    h('div', { class: 'plots map-plots', hidden: true },
      figure(p, 'map', 'Parameter map (hover a cell for its values)', (chart, px, py) => mapReadout(p, chart, px, py))),
    h('footer', { class: 'map-export', hidden: true },
      h('button', { type: 'button', onclick: () => exportMap(p, 'csv') }, 'CSV: cells'),
      h('button', { type: 'button', onclick: () => exportMap(p, 'json') }, 'JSON: map')));
}

/** The axis pickers' listeners and their first ranges. */
export function wireMap(p, map) {
  for (const axis of ['x', 'y']) {
    const sel = $(`select[data-key="map_${axis}"]`, map);
    sel.addEventListener('change', () => axisDefaults(p, axis));
    axisDefaults(p, axis);
  }
}

/** A map axis' range: the parameter's allowed range from the core, or the calibration's bounds
 *  when it is free there. */
function axisDefaults(p, axis) {
  const name = $(`select[data-key="map_${axis}"]`, p.cal.box).value;
  const info = defaults(p.spec.model).free.find((f) => f.name === name);
  for (const k of ['lo', 'hi', 'n']) $(`input[data-key="map_${axis}_${k}"]`, p.cal.box).disabled = !info;
  if (!info) return;
  $(`input[data-key="map_${axis}_lo"]`, p.cal.box).value = String(info.default_lo);
  $(`input[data-key="map_${axis}_hi"]`, p.cal.box).value = String(info.default_hi);
}

/** The map's request as the core reads it: the axes typed in the shown units (v_max in km/h)
 *  sent in the model's (the core's toModel); a field the browser cannot read refused by name. */
function sweepRequest(p) {
  const model = p.spec.model;
  const axis = (a) => {
    const name = value(p, `map_${a}`);
    const typed = (k) => ctx.draw((w) => w.toModel(model, name, numberOf(p, `map_${a}_${k}`)));
    return { name, lo: typed('lo'), hi: typed('hi'), n: numberOf(p, `map_${a}_n`) };
  };
  return {
    spec: structuredClone(p.spec),
    x: axis('x'),
    y: value(p, 'map_y') ? axis('y') : null,
    seeds: numberOf(p, 'map_seeds'),
    seed: p.seed,
    reference: referenceField(),
    scenario: leanScenario(p),
  };
}

// ------------------------------------------------------------------------------------------
// One job per cell, all workers busy; the heatmap fills in as cells arrive

async function runMap(p) {
  const c = p.cal;
  if (c.mapping) return;
  sectionError(p, 'map', null);
  let request;
  let plan;
  try {
    request = sweepRequest(p);
    plan = ctx.draw((w) => new w.SweepPlan(request));
  } catch (e) {
    sectionError(p, 'map', e.message);
    return;
  }
  const engine = ctx.engine();
  const n = plan.cells();
  const m = {
    model: request.spec.model,
    request,
    x: { name: request.x.name, values: Array.from(plan.xs()) },
    y: request.y ? { name: request.y.name, values: Array.from(plan.ys()) } : null,
    cells: new Array(n).fill(null),
    done: 0,
    seconds: 0,
    status: 'running',
    busy: { samples: 0, busy: 0, workers: engine.size },
  };
  plan.free();
  c.map = m;
  c.mapping = true;
  setRunning(p, 'map', true);
  const t0 = performance.now();
  // Worker occupancy while the map runs: busy workers / all, sampled every 50 ms.
  const sampler = setInterval(() => {
    m.busy.samples += 1;
    m.busy.busy += engine.running / engine.size;
  }, 50);
  const redrawSoon = () => queueDraw(`${p.uid}:map`, () => drawMapPlot(p));
  try {
    await Promise.all(m.cells.map((_, i) => engine.sweepCell(c.mapOwner, request, i).then((cell) => {
      m.cells[i] = cell;
      m.done += 1;
      m.seconds = (performance.now() - t0) / 1000;
      $('.map-progress', c.box).value = m.done / n;
      mapStatus(p);
      redrawSoon();
    })));
    m.status = 'done';
  } catch (e) {
    if (e instanceof CancelledError) m.status = 'cancelled';
    else {
      m.status = 'failed';
      sectionError(p, 'map', `Map failed: ${e.message}`);
    }
    engine.cancel(c.mapOwner);
  } finally {
    clearInterval(sampler);
    m.seconds = (performance.now() - t0) / 1000;
    c.mapping = false;
    setRunning(p, 'map', false);
    mapStatus(p);
    drawMapPlot(p);
    ctx.saved();
  }
}

function mapStatus(p) {
  const m = p.cal.map;
  const busy = m.busy.samples ? ` · workers busy ${Math.round((100 * m.busy.busy) / m.busy.samples)} %` : '';
  const state = m.status === 'running' ? '' : ` (${m.status})`;
  if (!m.cells.length) {
    const n = m.x.values.length * (m.y?.values.length ?? 1);
    const best = m.best ? `; lowest RMSE ${fmt(m.best.rmse, 4)} m/s at ${[[m.x, m.best.x], [m.y, m.best.y]].filter(([a]) => a).map(([a, v]) => `${a.name} = ${fmt(shownValue(m.model, a.name, v), 4)}${unitOf(m.model, a.name)}`).join(', ')}` : '';
    $('.map-status', p.cal.box).textContent = `${m.done} / ${n} cells${state}${best} (the link keeps the settings and the best cell; Save JSON keeps every cell: Map again to see them)`;
    return;
  }
  $('.map-status', p.cal.box).textContent = `${m.done} / ${m.cells.length} cells, ${fmt(m.seconds, 3)} s${busy}${state}`;
}

/** ` unit` of parameter `name` as shown (" km/h"), or "". */
function unitOf(model, name) {
  const u = defaults(model).free.find((f) => f.name === name)?.unit;
  return u ? ` ${u}` : '';
}

export function drawMapPlot(p) {
  const m = p.cal.map;
  const box = p.cal.box;
  $('.map-plots', box).hidden = !m?.cells.length;
  $('.map-export', box).hidden = !m?.cells.length || m.done === 0;
  if (!m?.cells.length) return;
  const measure = value(p, 'map_measure');
  const pick = (cell) => {
    if (!cell) return NaN;
    const v = cell[measure];
    return typeof v === 'number' ? v : NaN;
  };
  const preset = ctx.draw((w) => w.preset(m.model)).params;
  const point = (params) => {
    if (!params) return undefined;
    const xv = params[m.x.name];
    const yv = m.y ? params[m.y.name] : 0;
    return xv === undefined || yv === undefined ? undefined : (m.y ? [xv, yv] : [xv]);
  };
  const r = p.cal.result;
  const calibrated = r?.best && r.model === m.model ? point(Object.fromEntries(r.best.params)) : undefined;
  const data = {
    model: m.model,
    x: m.x,
    y: m.y ?? undefined,
    values: Float64Array.from(m.cells, pick),
    sd: !m.y && measure === 'rmse' ? Float64Array.from(m.cells, (c) => c?.rmse_sd ?? NaN) : undefined,
    pending: m.cells.map((c) => c === null),
    collided: m.cells.map((c) => (c?.collisions ?? 0) > 0),
    measure,
    preset: point(preset),
    calibrated,
  };
  const title = m.y ? `${ctx.panelName(p)}: map over ${m.x.name}, ${m.y.name}` : `${ctx.panelName(p)}: sweep of ${m.x.name}`;
  drawInto(p, 'map', (w, canvas, scale) => w.drawMap(canvas, data, { scale, title }));
}

/** The map's read-out: the cell under the pointer. */
function mapReadout(p, chart, px, py) {
  const m = p.cal.map;
  const at = chart.cellAt(px, py);
  if (!at) return '';
  const i = at[1] * m.x.values.length + at[0];
  return cellText(p, m, i);
}

function cellText(p, m, i) {
  const units = new Map(defaults(m.model).free.map((f) => [f.name, f.unit]));
  const ix = i % m.x.values.length;
  const iy = Math.floor(i / m.x.values.length);
  const at = (axis, k) => `${axis.name} = ${fmt(shownValue(m.model, axis.name, axis.values[k]), 4)} ${units.get(axis.name) ?? ''}`.trim();
  const where = [at(m.x, ix)];
  if (m.y) where.push(at(m.y, iy));
  const c = m.cells[i];
  if (!c) return `${where.join(', ')}: not computed yet`;
  const q = c.q === null || c.q === undefined ? 'q n/a' : `q ${fmt(c.q, 3)}${c.verdict ? ` (${c.verdict})` : ''}`;
  return `${where.join(', ')}: RMSE ${fmt(c.rmse, 4)} ± ${fmt(c.rmse_sd, 3)} m/s, RMSPE ${fmt(c.rmspe, 3)}, ${q}, ${c.collisions} collision${c.collisions === 1 ? '' : 's'}`;
}

// ------------------------------------------------------------------------------------------
// Export and saved state

/** The cells as the CLI's `sweep --out` writes them: the axes' parameter names in the header
 *  (`t1,t2,rmse,…`; `y` for a 1D sweep) and their values in the model's units. */
function mapCsv(m) {
  const lines = [`${m.x.name},${m.y?.name ?? 'y'},rmse,rmspe,rmse_sd,q,verdict,collisions`];
  for (const c of m.cells) {
    if (!c) continue;
    lines.push([c.x, c.y ?? '', c.rmse ?? '', c.rmspe ?? '', c.rmse_sd ?? '', c.q ?? '', c.verdict ?? '', c.collisions].join(','));
  }
  return `${lines.join('\n')}\n`;
}

function exportMap(p, kind) {
  const m = p.cal.map;
  if (!m) return;
  exportFile(p, 'map', kind, () => mapCsv(m), () => savedMap(m));
}

/** A map as saved: the cells without their mean curves (the URL stays short). */
export function savedMap(m) {
  const { model, request, x, y, done, seconds, status, best } = m;
  // a map reopened from a link has its best cell only
  if (!m.cells.length) return { model, request, x, y, done, seconds, status, ...(best ? { best } : {}) };
  return { model, request, x, y, done, seconds, status, cells: m.cells.map((c) => (c ? { ...c, mean: undefined } : null)) };
}

/** Shows a saved map (`saved.map` of the panel's `calib` state) when it fits the panel's model. */
export function restoreMap(p, saved) {
  if (saved.map?.model === p.spec.model && saved.map.x) {
    // a link's map has no cells (Save JSON's has): its settings and best cell are shown
    p.cal.map = { ...saved.map, cells: Array.isArray(saved.map.cells) ? saved.map.cells : [], busy: { samples: 0, busy: 0 } };
    restoreAxes(p, saved.map.request);
    mapStatus(p);
  }
}

/** Puts a saved map request's axes (the model's units, shown in the form's) and seeds back
 *  into the Map section. */
function restoreAxes(p, request) {
  if (!request?.x) return;
  const box = p.cal.box;
  const set = (key, v) => {
    const el = $(`[data-key="${key}"]`, box);
    if (el && v !== undefined && v !== null) el.value = String(v);
  };
  for (const [a, axis] of [['x', request.x], ['y', request.y]]) {
    set(`map_${a}`, axis?.name ?? '');
    axisDefaults(p, a);
    if (!axis) continue;
    set(`map_${a}_lo`, shownValue(p.spec.model, axis.name, axis.lo));
    set(`map_${a}_hi`, shownValue(p.spec.model, axis.name, axis.hi));
    set(`map_${a}_n`, axis.n);
  }
  set('map_seeds', request.seeds);
}
