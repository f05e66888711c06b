// Zoom and pan on a time–space diagram's canvas, for the panels' trajectories
// (www/zoom.js) and the NGSIM lane diagram (www/ngsim-views.js): the wheel zooms at the cursor
// (the page does not scroll while the cursor is over the plotting area), a drag pans,
// shift-drag zooms to a box, double-click resets; on the focused canvas + and − zoom, the
// arrows pan, 0 and Escape reset. Every view is the core's (trajectoryView: zoom about a
// point, pan, box, inside the whole extent, no finer than ten steps of `dt`).
import { h } from './dom.js';

/** @typedef {{t: [number, number], x: [number, number]}} View */

/**
 * What a diagram gives the instrument.
 * @typedef {object} Diagram
 * @property {() => any} chart the core Chart drawn last (null: nothing drawn)
 * @property {() => View} full the whole extent (s, m)
 * @property {() => View | undefined} saved the view shown (undefined: the whole extent)
 * @property {() => number} dt the finest step, s
 * @property {number} yScale metres per unit of the chart's y axis (1000 for km)
 * @property {(view: View | undefined, note?: string | null) => void} set shows a new view
 * @property {(view: any, full: View, op: any, dt: number) => any} core the core's trajectoryView
 * @property {((e: MouseEvent) => void) | null} click a click that did not drag
 * @property {HTMLElement} frame the positioned element the box outline goes in
 */

/** Wheel zoom per 100 px of wheel travel; the keyboard's + and − zoom by KEY_ZOOM. */
const WHEEL_ZOOM = 1.25;
const KEY_ZOOM = 0.8;
/** Arrow keys pan by this fraction of the view. */
const KEY_PAN = 0.1;
/** A drag shorter than this (CSS px) is a click. */
const CLICK_PX = 4;

/** The diagram's view now, clamped by the core, and its whole extent. @param {Diagram} d */
export function viewNow(d) {
  const full = d.full();
  const saved = d.saved();
  return { full, view: saved ? d.core(null, full, { to: saved }, d.dt()).view : full };
}

/** One core view step: the new view, or undefined when it is the whole extent. @param {Diagram} d */
export function viewStep(d, op, from = viewNow(d)) {
  const out = d.core(from.view, from.full, op, d.dt());
  d.set(out.whole ? undefined : out.view, out.note ?? null);
}

/** Wires `canvas` (made focusable) to diagram `d`. Once per canvas. @param {HTMLCanvasElement} canvas
 *  @param {Diagram} d */
export function instrument(canvas, d) {
  if (canvas.dataset.zoom) return;
  canvas.dataset.zoom = 'on';
  canvas.tabIndex = 0;
  const box = h('div', { class: 'zoom-box', hidden: true });
  Object.assign(box.style, { position: 'absolute', border: '1px dashed #222', background: 'rgba(0,90,255,0.08)', pointerEvents: 'none' });
  d.frame.style.position = 'relative';
  d.frame.append(box);
  const dprOf = () => canvas.width / canvas.clientWidth;
  const centre = (v) => [(v.t[0] + v.t[1]) / 2, (v.x[0] + v.x[1]) / 2];

  canvas.addEventListener('wheel', (e) => {
    const at = d.chart()?.at(e.offsetX * dprOf(), e.offsetY * dprOf());
    if (!at) return; // off the plotting area the page scrolls
    e.preventDefault();
    const lines = e.deltaMode === 1 ? 16 : e.deltaMode === 2 ? 400 : 1;
    viewStep(d, { zoom: WHEEL_ZOOM ** ((e.deltaY * lines) / 100), at: [at[0], at[1] * d.yScale] });
  }, { passive: false });

  /** @type {{x: number, y: number, shift: boolean, from: {view: View, full: View}, moved: boolean, rect: number[]} | null} */
  let drag = null;
  let dragged = false;
  canvas.addEventListener('mousedown', (e) => {
    const chart = d.chart();
    if (e.button !== 0 || !chart) return;
    drag = { x: e.offsetX, y: e.offsetY, shift: e.shiftKey, from: viewNow(d), moved: false, rect: Array.from(chart.plotRect) };
    dragged = false;
    e.preventDefault();
    canvas.focus();
  });
  canvas.addEventListener('mousemove', (e) => {
    if (!drag) return;
    const dx = e.offsetX - drag.x;
    const dy = e.offsetY - drag.y;
    if (Math.hypot(dx, dy) >= CLICK_PX) drag.moved = true;
    if (!drag.moved) return;
    dragged = true;
    if (drag.shift) {
      Object.assign(box.style, {
        left: `${canvas.offsetLeft + Math.min(drag.x, e.offsetX)}px`, top: `${canvas.offsetTop + Math.min(drag.y, e.offsetY)}px`,
        width: `${Math.abs(dx)}px`, height: `${Math.abs(dy)}px`,
      });
      box.hidden = false;
      return;
    }
    const [l, t, r, b] = drag.rect;
    const v = drag.from.view;
    const per = [(v.t[1] - v.t[0]) / (r - l), (v.x[1] - v.x[0]) / (b - t)];
    viewStep(d, { pan: [-dx * dprOf() * per[0], dy * dprOf() * per[1]] }, drag.from);
  });
  canvas.addEventListener('mouseup', (e) => {
    if (!drag) return;
    const g = drag;
    drag = null;
    box.hidden = true;
    if (!g.moved) {
      d.click?.(e);
      return;
    }
    if (!g.shift) return;
    const chart = d.chart();
    const [l, t, r, b] = g.rect;
    const within = (/** @type {number} */ v, /** @type {number} */ lo, /** @type {number} */ hi) => Math.min(hi - 1, Math.max(lo + 1, v));
    const a = chart.at(within(g.x * dprOf(), l, r), within(g.y * dprOf(), t, b));
    const z = chart.at(within(e.offsetX * dprOf(), l, r), within(e.offsetY * dprOf(), t, b));
    if (!a || !z) return;
    const k = d.yScale;
    viewStep(d, { to: { t: [Math.min(a[0], z[0]), Math.max(a[0], z[0])], x: [Math.min(a[1], z[1]) * k, Math.max(a[1], z[1]) * k] } }, g.from);
  });
  // a drag is no click for the canvas' other click listeners (the lane's "take as leader")
  canvas.addEventListener('click', (e) => {
    if (dragged) {
      e.stopImmediatePropagation();
      dragged = false;
    }
  }, true);
  canvas.addEventListener('mouseleave', () => {
    drag = null;
    box.hidden = true;
  });
  canvas.addEventListener('dblclick', () => d.set(undefined));
  canvas.addEventListener('keydown', (e) => {
    if (!d.chart() || e.ctrlKey || e.metaKey || e.altKey) return;
    const { view } = viewNow(d);
    const span = [view.t[1] - view.t[0], view.x[1] - view.x[0]];
    const pans = { ArrowLeft: [-1, 0], ArrowRight: [1, 0], ArrowUp: [0, 1], ArrowDown: [0, -1] };
    if (e.key === '+' || e.key === '=') viewStep(d, { zoom: KEY_ZOOM, at: centre(view) });
    else if (e.key === '-' || e.key === '_' || e.key === '−') viewStep(d, { zoom: 1 / KEY_ZOOM, at: centre(view) });
    else if (e.key in pans) viewStep(d, { pan: [pans[e.key][0] * span[0] * KEY_PAN, pans[e.key][1] * span[1] * KEY_PAN] });
    else if (e.key === '0' || e.key === 'Escape') d.set(undefined);
    else return;
    e.preventDefault();
  });
}
