// A panel's plots, drawn by the core (src/web/draw.rs, plotters on a canvas): trajectories,
// std of speed, speed–spacing, speed–time and |H(jω)|, on axis ranges shared by every panel;
// the facts line under the title; the hover read-outs.
import { $, drawTarget, fmt, h, sizeCanvas } from './dom.js';
import { queueDraw } from './draws.js';
import { ctx, KMH, lab, modelLabel, panelMessage, panelName, PLOTS, safe, timings } from './context.js';
import { attachZoom, setRedraw, showFollow, trajectoryDraw } from './zoom.js';
import { sharedRanges } from './ranges.js';
import { markStd } from './follow.js';

/** @typedef {import('./context.js').Panel} Panel */

// what the time–space instrument redraws after a zoom or a follow (it does not import this file)
setRedraw((p, key) => drawPlot(p, key, sharedRanges()));

/** drawStd options for the field reference: its fitted curve when it has one, else its
 *  points; nothing for the paper's fit (the default). */
export function referenceOpts() {
  const ref = lab.reference;
  if (!ref) return {};
  const label = `field: ${ref.label}`;
  if (ref.curve) return { reference: { label, a: ref.curve.a, x0: ref.curve.x0, y0: ref.curve.y0 } };
  return { reference: { label, std: Array.from(ref.std) } };
}

/** @param {Panel} p */
export function stdSeries(p) {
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

/** @param {Panel} p */
export function drawPlot(p, key, ranges) {
  const fig = $(`figure[data-plot="${key}"]`, p.el);
  const canvas = $('canvas', fig);
  const r = p.result;
  const name = modelLabel(r.spec.model);
  fig.hidden = key === 'gain' && !r.gain;
  const followers = r.traces.filter((tr) => tr.car > 1);
  if (fig.hidden || (key === 'traj' && r.trajectories.t.length < 2) || ((key === 'ss' || key === 'st') && r.traces.length === 0)
    || (key === 'gap' && followers.length === 0)) {
    p.charts[key]?.free();
    p.charts[key] = null;
    if (!fig.hidden) {
      const ctx = canvas.getContext('2d');
      ctx.clearRect(0, 0, canvas.width, canvas.height);
    }
    return;
  }
  const scale = sizeCanvas(canvas);
  const target = drawTarget(canvas);
  const opts = { scale, ...(ranges[key] ?? {}) };
  let chart;
  if (key === 'traj') {
    const n = r.trajectories.cars;
    // the view, the fine re-run where it covers the view, the followed car (www/zoom.js)
    const z = trajectoryDraw(p, ranges);
    chart = safe((w) => w.drawTrajectories(target, z.data, {
      ...opts, ...z.opts, title: `${name}: trajectories (seed ${r.summary.seeds[0]})`, carStride: Math.max(1, Math.ceil(n / 100)),
    }));
    attachZoom(p, canvas, fig);
  } else if (key === 'std') {
    chart = safe((w) => w.drawStd(target, [stdSeries(p)], { ...opts, ...referenceOpts(), title: `${name}: std of speed` }));
    markStd(p, canvas, chart);
  } else if (key === 'ss') {
    // The window's states only (Figure 8 c/d): the start-up from standstill is not a state of
    // the plane, and would draw Newell's single point as a line from the origin.
    const series = r.traces.map((tr, i) => ({
      label: `car ${tr.car}`, spacing: tr.spacing.subarray(tr.windowStart), v: tr.v.subarray(tr.windowStart), colour: i,
    }));
    const usable = series.filter((s) => s.spacing.every(Number.isFinite));
    if (usable.length === 0) return;
    chart = safe((w) => w.drawSpeedSpacing(target, usable, { ...opts, title: `${name}: speed–spacing` }));
  } else if (key === 'st') {
    const tr = r.traces[0];
    const series = [{ label: `car ${tr.car}`, t: tr.t, v: tr.v, colour: 0 }];
    if (tr.car > 1) series.push({ label: `car ${tr.car - 1} (ahead)`, t: tr.t, v: tr.vAhead, colour: 1 });
    chart = safe((w) => w.drawSpeedTime(target, series, { ...opts, title: `${name}: speed of car ${tr.car}` }));
  } else if (key === 'gap') {
    const series = followers.map((tr, i) => ({ label: `car ${tr.car}`, t: tr.t, spacing: tr.spacing, colour: i }));
    chart = safe((w) => w.drawGapTime(target, series, r.summary.vehicle_length, { ...opts, title: `${name}: gap of the traced cars` }));
  } else if (key === 'gain') {
    const st = r.summary.stability;
    chart = safe((w) => w.drawGain(target, [{
      label: `${name} at ${fmt(r.scenario.leader_speed * KMH)} km/h`, omega: r.gain.omega, gain: r.gain.gain,
      hinf: st?.hinf, peakOmega: st?.omega, colour: p.colour,
    }], { ...opts, title: `${name}: |H(jω)|` }));
  }
  p.charts[key]?.free();
  p.charts[key] = chart;
}

/** Draw time of each panel's plots since its last facts line, ms. @type {WeakMap<Panel, number>} */
const drawMs = new WeakMap();

/** Queues panel `p`'s plots, each drawn in a task of its own on the ranges `ranges()` gives
 *  then, and after them its facts line (the panel's `data-draws` counts these).
 *  @param {Panel} p @param {() => any} ranges */
export function queuePanel(p, ranges) {
  if (!p.result) return;
  const shown = () => p.result && p.el.isConnected;
  for (const { key } of PLOTS) {
    queueDraw(`${p.uid}:plot:${key}`, () => {
      if (!shown()) return;
      const t0 = performance.now();
      try {
        drawPlot(p, key, ranges());
      } catch (e) {
        panelMessage(p, `Could not draw the ${key} plot: ${e.message}`);
      }
      const ms = performance.now() - t0;
      (timings.plotMs ??= {})[key] = ms;
      drawMs.set(p, (drawMs.get(p) ?? 0) + ms);
    });
  }
  queueDraw(`${p.uid}:facts`, () => {
    if (!shown()) return;
    showFacts(p);
    showFollow(p);
    timings.lastDrawMs = drawMs.get(p) ?? 0;
    drawMs.delete(p);
    p.el.dataset.draws = String(Number(p.el.dataset.draws) + 1);
    if (timings.firstPlots === null) {
      timings.firstPlots = performance.now();
      performance.mark('first-plots');
    }
  });
}

/** @param {Panel} p */
export function showFacts(p) {
  const s = p.result.summary;
  const facts = [];
  const collisions = s.collisions.reduce((a, b) => a + b, 0);
  facts.push(h('span', { class: collisions ? 'bad' : '' },
    collisions ? `${collisions} collision${collisions > 1 ? 's' : ''} (first: car ${s.first_collision?.car} at ${fmt(s.first_collision?.time)} s)` : 'no collision'));
  // Below a micrometre the gap is float rounding of a car stopped exactly at its jam spacing.
  facts.push(h('span', {}, `min gap ${fmt(Math.abs(s.min_gap) < 1e-6 ? 0 : s.min_gap)} m`));
  if (s.non_finite) facts.push(h('span', { class: 'bad' }, `stopped: non-finite state of car ${s.non_finite.car} at ${fmt(s.non_finite.time)} s`));
  if (s.concavity?.verdict) facts.push(h('span', { class: 'verdict' }, `front (cars 1–${s.concavity.cars}): ${safe((w) => w.verdictText(s.concavity))}`));
  if (s.fit?.a !== undefined) facts.push(h('span', {}, `fit: y = ${safe((w) => w.expFormula(s.fit.a, s.fit.x0, s.fit.y0, 3))} m/s, R² ${fmt(s.fit.r_squared)}`));
  else if (s.fit?.error) facts.push(h('span', { class: 'muted', title: s.fit.error }, 'no exponential fit'));
  if (s.stability?.hinf !== undefined) facts.push(h('span', {}, `‖H‖∞ = ${fmt(s.stability.hinf, 5)} at ω ${fmt(s.stability.omega)} rad/s (${s.stability.string_stable ? 'string-stable' : 'string-unstable'})`));
  const secs = (p.result.timing?.runMs ?? 0) / 1000;
  facts.push(h('span', { class: 'muted' }, `${fmt(s.vehicle_updates / 1e6)} M vehicle-updates in ${fmt(secs, 2)} s`));
  $('.facts', p.el).replaceChildren(...facts);
}

/** @param {Panel} p */
export function hover(p, key, canvas, readout, e) {
  const chart = key === 'overlay' ? ctx.overlayChart : p?.charts[key];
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
