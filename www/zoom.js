// The time–space diagram as an instrument: zoom and pan on each panel's trajectories
// by mouse and keyboard, the view saved with the panel (src/lab_state/view.rs), "link views",
// the detail of a fine zoom re-run by the engine (src/sim/window.rs), and following one car.
// The core does the view arithmetic (trajectoryView: zoom about a point, pan, box, kept inside
// the run and no finer than ten model steps) and draws; this file only wires events to it.
import { $, fmt, h } from './dom.js';
import { ctx, lab, panelName, safe, saveState, timings } from './context.js';
import { sharedRanges } from './ranges.js';
import { drawFollow, followReadout } from './follow.js';
import { instrument, viewNow } from './instrument.js';

/** @typedef {import('./context.js').Panel} Panel */
/** @typedef {{t: [number, number], x: [number, number]}} View */

/** The re-run of a fine zoom waits this long after the last change of the view, ms. */
const DETAIL_DELAY = 150;
/** A view with fewer coarse samples than this fraction of its pixel columns is re-run finer. */
const DETAIL_BELOW = 0.5;
/** Samples × cars a detail re-run asks for at most (the core's limit bounds it too). */
const DETAIL_CELLS = 2e6;

export const zoom = { linked: false };

/** Draws plot `key` of panel `p` again: set by www/plots.js (which imports this file, so this
 *  file does not import it). @type {(p: Panel, key: string) => void} */
let redrawPlot = () => {};

/** @param {(p: Panel, key: string) => void} f */
export function setRedraw(f) {
  redrawPlot = f;
}

/** For the page tests (tests/page/zoom.test.mjs): panel `i`'s coarse record and its detail
 *  re-run, as plain arrays. */
function probe(i) {
  const p = lab.panels[i];
  const plain = (/** @type {any} */ d) => d && { interval: d.interval, cars: d.cars, t: Array.from(d.t), x: Array.from(d.x), v: Array.from(d.v), spacing: Array.from(d.spacing) };
  return p?.result ? { coarse: plain(p.result.trajectories), detail: p.detail ? { window: p.detail.window, ms: p.detail.ms, ...plain(p.detail.data) } : null } : null;
}

/** The whole run's view (s, m) as the diagram shows it unzoomed: the shared axes' ranges, else
 *  the run's own extent. @param {Panel} p @returns {View} */
export function fullView(p, ranges) {
  const r = p.result;
  const tr = ranges.traj ?? {};
  const t = r.trajectories.t;
  const x = r.extents?.x;
  return {
    t: tr.xRange ?? [t[0], t[t.length - 1]],
    x: tr.yRange ? [tr.yRange[0] * 1000, tr.yRange[1] * 1000] : [x[0], x[1]],
  };
}

/** What drawPlot draws for the panel's trajectories: the data (the fine re-run where it covers
 *  the view), the ranges of the view and the followed car's highlights. @param {Panel} p */
export function trajectoryDraw(p, ranges) {
  const r = p.result;
  const base = ranges.traj ?? {};
  let data = r.trajectories;
  let opts = {};
  if (p.view) {
    const full = fullView(p, ranges);
    const { view } = safe((w) => w.trajectoryView(full, null, { to: p.view }, r.summary.dt));
    opts = { xRange: view.t, yRange: [view.x[0] / 1000, view.x[1] / 1000] };
    const fine = p.detail;
    if (fine && fine.result === r && fine.window[0] <= view.t[0] && fine.window[1] >= view.t[1]) data = fine.data;
  }
  if (p.view) scheduleDetail(p);
  const car = p.follow;
  const highlight = car === undefined || car >= r.trajectories.cars ? [] : [
    { vehicle: car, colour: 0, label: `car ${car + 1} (followed)` },
    ...(car > 0 ? [{ vehicle: car - 1, colour: 1, label: `car ${car}, its leader` }] : []),
  ];
  return { data, opts: { ...base, ...opts, highlight } };
}

/** Sets panel `p`'s view (undefined: the whole run) and redraws; with "link views", every
 *  panel's. `note`: why the zoom stopped. @param {Panel} p @param {View | undefined} view */
function setView(p, view, note = null) {
  const targets = zoom.linked ? lab.panels.filter((q) => q.result) : [p];
  for (const q of targets) {
    if (view && q !== p) {
      // another panel keeps the window inside its own run (its saved view must be one the
      // core reads back: a shorter run's view starts before its end)
      const d = diagram(q);
      const out = d.core(null, d.full(), { to: view }, d.dt());
      q.view = out.whole ? undefined : out.view;
    } else {
      q.view = view && { t: [view.t[0], view.t[1]], x: [view.x[0], view.x[1]] };
    }
    redraw(q);
    const el = q.el && $('.zoom-note', q.el);
    if (el) el.textContent = note ?? '';
  }
  saveState();
}

/** @type {Set<Panel>} */
const pending = new Set();
let frame = 0;

/** Redraws the panel's trajectories at the next animation frame (a burst of wheel events
 *  draws once), and asks for the detail of a fine view. @param {Panel} p */
function redraw(p) {
  pending.add(p);
  if (!frame) frame = requestAnimationFrame(drawPending);
  scheduleDetail(p);
}

function drawPending() {
  frame = 0;
  for (const p of [...pending]) {
    pending.delete(p);
    if (!p.result || !p.el?.isConnected) continue;
    const t0 = performance.now();
    try {
      redrawPlot(p, 'traj');
    } catch (e) {
      const el = $('.zoom-note', p.el);
      if (el) el.textContent = `Could not draw the zoomed trajectories: ${e.message}`;
    }
    const ms = performance.now() - t0;
    (timings.zoomMs ??= []).push(ms);
    if (timings.zoomMs.length > 200) timings.zoomMs.shift();
  }
}

/** The current view of panel `p` (its saved one, or the whole run). @param {Panel} p */
function current(p) {
  return viewNow(diagram(p));
}

/** Panel `p`'s diagram for the instrument (www/instrument.js). @param {Panel} p */
function diagram(p, canvas = null, fig = null) {
  return {
    chart: () => p.charts.traj,
    full: () => fullView(p, sharedRanges()),
    saved: () => p.view,
    dt: () => p.result.summary.dt,
    yScale: 1000,
    set: (view, note) => setView(p, view, note),
    core: (view, full, op, dt) => safe((w) => w.trajectoryView(full, view, op, dt)),
    click: canvas ? (e) => pick(p, canvas, e) : null,
    frame: fig,
  };
}

/** Makes the panel's trajectory canvas an instrument (www/instrument.js: wheel, drag,
 *  shift-drag, double-click, the keys), named for screen readers; a click follows a car; the
 *  follow field, the whole-run button and the note under it. Once per canvas.
 *  @param {Panel} p @param {HTMLCanvasElement} canvas @param {HTMLElement} fig */
export function attachZoom(p, canvas, fig) {
  if (canvas.dataset.zoom) return;
  const api = /** @type {any} */ (window).platoonLab;
  if (api && !api.zoom) {
    api.zoom = probe;
    api.zoomRect = (/** @type {number} */ i) => Array.from(lab.panels[i]?.charts.traj?.plotRect ?? []);
    /** the detail re-run of `window` at the model's step (tests/page/zoom-bench.mjs) */
    api.zoomRerun = (/** @type {any} */ config, /** @type {number[]} */ window) => ctx.engine.submit({ type: 'traj-window', config, window, interval: 0 }, 'zoom-bench');
  }
  instrument(canvas, diagram(p, canvas, fig));
  canvas.setAttribute('aria-label', `Time–space trajectories of panel ${panelName(p)}, coloured by speed. `
    + 'Zoom: mouse wheel or + and −; pan: drag or the arrow keys; shift-drag zooms to a box; '
    + 'double-click, Escape or 0 shows the whole run. Click a trajectory, or type a car number in the field below, to follow that car.');
  linkViewsBox();
  const note = h('p', { class: 'zoom-note note', role: 'status' }, '');
  const field = h('input', {
    type: 'number', min: '1', step: '1', class: 'follow-car', 'aria-label': `Follow car number (panel ${panelName(p)})`,
    title: 'The car to follow (1 = the platoon leader); empty: none',
  });
  field.addEventListener('change', () => {
    const v = field.value.trim();
    if (v === '') follow(p, undefined);
    else follow(p, Number(v) - 1);
  });
  const followBox = h('div', { class: 'follow', hidden: true },
    h('p', { class: 'follow-readout', role: 'status', 'aria-live': 'polite' }, ''),
    h('canvas', { class: 'follow-plot', 'aria-label': 'Speed, gap and acceleration of the followed car against time' }));
  Object.assign(/** @type {HTMLElement} */ ($('canvas', followBox)).style, { width: '100%', height: '380px', display: 'block' });
  fig.append(h('div', { class: 'zoom-bar' },
    h('label', {}, 'follow car ', field),
    h('button', { type: 'button', class: 'zoom-reset', 'aria-label': `Show the whole run (panel ${panelName(p)})`, onclick: () => setView(p, undefined) }, 'whole run'),
    note), followBox);
}

/** The "link views" box beside "shared axes" (once). */
function linkViewsBox() {
  if (document.getElementById('link-views')) return;
  const input = h('input', { type: 'checkbox', id: 'link-views' });
  input.addEventListener('change', () => {
    zoom.linked = input.checked;
    const from = lab.panels.find((q) => q.result && q.view) ?? lab.panels.find((q) => q.result);
    if (zoom.linked && from) setView(from, from.view);
  });
  const label = h('label', { class: 'check', title: 'Zoom and pan every panel\'s time–space diagram together, to compare them over the same window' }, input, ' link views');
  $('#shared-axes').closest('label')?.after(label);
}

/** Follows car `car` (0 = the leader; undefined: none) of panel `p`: the diagram highlights it
 *  and its leader, the read-out and the small plot show it. @param {Panel} p */
export function follow(p, car) {
  const n = p.result?.trajectories.cars ?? 0;
  const field = /** @type {HTMLInputElement | null} */ ($('.follow-car', p.el));
  const out = $('.follow-readout', p.el);
  if (car !== undefined && !(Number.isInteger(car) && car >= 0 && car < n)) {
    if (out) out.textContent = `There is no car ${car + 1}: the platoon has cars 1 to ${n}.`;
    $('.follow', p.el).hidden = false;
    return;
  }
  p.follow = car;
  if (field) field.value = car === undefined ? '' : String(car + 1);
  redraw(p);
  showFollow(p);
  redrawPlot(p, 'std');
}

/** The followed car's read-out and plot (or nothing). @param {Panel} p */
export function showFollow(p) {
  const boxEl = p.el && $('.follow', p.el);
  if (!boxEl) return;
  // a re-run with fewer cars drops a followed car it no longer has
  if (p.follow !== undefined && p.result && p.follow >= p.result.trajectories.cars) p.follow = undefined;
  if (p.follow === undefined || !p.result) {
    boxEl.hidden = true;
    return;
  }
  boxEl.hidden = false;
  const out = $('.follow-readout', p.el);
  out.textContent = followReadout(p);
  try {
    drawFollow(p, /** @type {HTMLCanvasElement} */ ($('.follow-plot', p.el)), trajectoryDraw(p, sharedRanges()));
  } catch (e) {
    out.textContent += ` Its plot could not be drawn: ${e.message}`;
  }
}

/** A click on the diagram: the car whose trajectory is nearest follows. @param {Panel} p */
function pick(p, canvas, e) {
  const chart = p.charts.traj;
  const dpr = canvas.width / canvas.clientWidth;
  const at = chart?.at(e.offsetX * dpr, e.offsetY * dpr);
  if (!at) return;
  const hit = chart.nearestVehicle(at[0], at[1]);
  if (hit) follow(p, hit.vehicle);
}

/** @type {WeakMap<Panel, any>} */
const detailTimers = new WeakMap();

/** After the view settles: when it holds fewer coarse samples than DETAIL_BELOW of its pixel
 *  columns, the engine re-runs the panel's first seed recording the view (and half a view on
 *  either side) at the model's step. @param {Panel} p */
function scheduleDetail(p) {
  clearTimeout(detailTimers.get(p));
  detailTimers.set(p, setTimeout(() => detail(p), DETAIL_DELAY));
}

/** @param {Panel} p */
async function detail(p) {
  const r = p.result;
  const chart = p.charts.traj;
  if (!r || !p.view || !chart || !ctx.engine) return;
  const { view } = current(p);
  const span = view.t[1] - view.t[0];
  const [l, , right] = chart.plotRect;
  const columns = right - l;
  const interval = r.trajectories.interval;
  if (span / interval >= columns * DETAIL_BELOW) return;
  const have = p.detail;
  if (have && have.result === r && have.window[0] <= view.t[0] && have.window[1] >= view.t[1]) return;
  const window = [Math.max(0, view.t[0] - span / 2), Math.min(r.scenario.duration, view.t[1] + span / 2)];
  const dt = r.summary.dt;
  const cells = ((window[1] - window[0]) / dt) * r.trajectories.cars;
  const every = cells > DETAIL_CELLS ? ((window[1] - window[0]) * r.trajectories.cars) / DETAIL_CELLS : 0;
  const config = { spec: r.spec, scenario: r.scenario, seed: r.summary.seeds[0], seeds: 1 };
  const t0 = performance.now();
  try {
    const data = await ctx.engine.submit({ type: 'traj-window', config, window, interval: every }, `zoom:${p.uid}`, undefined, true);
    if (p.result !== r) return;
    p.detail = { result: r, window, data, ms: performance.now() - t0 };
    timings.detailMs = p.detail.ms;
    redraw(p);
    showFollow(p);
    const el = $('.zoom-note', p.el);
    if (el && !el.textContent) el.textContent = `Detail: re-run ${fmt(window[0], 5)}–${fmt(window[1], 5)} s every ${fmt(data.interval, 3)} s (the record keeps every ${fmt(interval, 3)} s).`;
  } catch (e) {
    const el = $('.zoom-note', p.el);
    if (el) el.textContent = `The detail of this zoom could not be re-run: ${e.message}`;
  }
}
