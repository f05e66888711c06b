// The axis ranges the panels share, so the panels compare by eye: from each run's extents (found
// by the worker, www/extents.js) and the core's nice ranges. Used by the panels' plots
// (www/plots.js), the time–space instrument (www/zoom.js), the overlay and the exports.
import { extent, extentsOf } from './extents.js';
import { KMH, lab, safe } from './context.js';

export function nice(lo, hi) {
  if (!(Number.isFinite(lo) && Number.isFinite(hi))) return undefined;
  return Array.from(safe((w) => w.niceRange(lo, hi)));
}

/** Axis ranges shared by every panel with results, so the panels compare by eye (from each
 *  run's extents, found by the worker). */
export function sharedRanges() {
  const done = lab.panels.filter((p) => p.result);
  if (!lab.sharedAxes || done.length === 0) return {};
  /** @type {Record<string, [number, number]>} */
  const at = { t: [0, -Infinity], x: [Infinity, -Infinity], v: [0, -Infinity], std: [0, -Infinity], spacing: [0, -Infinity], gap: [0, -Infinity], vTrace: [0, -Infinity], gain: [0, 1] };
  let cars = 1;
  for (const p of done) {
    const r = p.result;
    r.extents ??= extentsOf(r);
    at.t = extent([0, r.scenario.duration], at.t);
    cars = Math.max(cars, r.std.mean.length);
    for (const k of ['x', 'v', 'std', 'spacing', 'gap', 'vTrace', 'gain']) if (r.extents[k]) at[k] = extent(r.extents[k], at[k]);
  }
  const { t, x, v, std, spacing, gap, vTrace, gain } = at;
  return {
    traj: {
      xRange: nice(t[0], t[1]) && [t[0], t[1]],
      yRange: nice(x[0] / 1000, x[1] / 1000),
      speedRangeKmh: nice(0, Math.max(1, v[1] * KMH)),
    },
    std: { xRange: nice(0, cars), yRange: nice(0, std[1] * 1.04) },
    ss: { xRange: nice(0, spacing[1] * 1.04), yRange: nice(0, vTrace[1] * KMH * 1.04) },
    st: { xRange: [t[0], t[1]], yRange: nice(0, vTrace[1] * KMH * 1.04) },
    gap: { xRange: [t[0], t[1]], yRange: nice(Math.min(0, gap[0]), Math.max(1, gap[1]) * 1.04) },
    gain: { yRange: nice(0, gain[1] * 1.3) },
  };
}

