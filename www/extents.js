// The data ranges of a panel's run that the lab's shared axes take (www/plots.js sharedRanges).
// The engine worker finds them once, beside the run (www/worker.js): scanning every sample of
// every panel on the page's main thread at each redraw was too slow for a paper comparison.

/** `[lo, hi]` of the finite values of `values`, widening `init`.
 *  @param {ArrayLike<number>} values @param {[number, number]} [init] @returns {[number, number]} */
export function extent(values, init = [Infinity, -Infinity]) {
  let [lo, hi] = init;
  for (let i = 0; i < values.length; i += 1) {
    const v = values[i];
    if (Number.isFinite(v)) {
      if (v < lo) lo = v;
      if (v > hi) hi = v;
    }
  }
  return [lo, hi];
}

/**
 * A run's extents: positions `x` (m) and speeds `v` (m/s) of its trajectories; `std`, the
 * top of its std band (mean + s.d.) and of the field reference (m/s); the traced cars'
 * spacings over the analysis window, their gaps (followers only) and their speeds and those of
 * the cars ahead; the gain. Each `[lo, hi]`, `[Infinity, -Infinity]` when empty.
 * @typedef {{x: [number, number], v: [number, number], std: [number, number], spacing: [number, number],
 *   gap: [number, number], vTrace: [number, number], gain: [number, number] | null}} Extents
 */

/** @param {import('./worker.js').PanelResult} r @returns {Extents} */
export function extentsOf(r) {
  const { mean, sd, reference } = r.std;
  const top = new Float64Array(mean.length);
  for (let i = 0; i < mean.length; i += 1) top[i] = mean[i] + sd[i];
  /** @type {[number, number]} */
  let spacing = [Infinity, -Infinity];
  /** @type {[number, number]} */
  let gap = [Infinity, -Infinity];
  /** @type {[number, number]} */
  let vTrace = [Infinity, -Infinity];
  for (const tr of r.traces) {
    spacing = extent(tr.spacing.subarray(tr.windowStart), spacing);
    if (tr.car > 1) {
      // (a shift by the car length keeps the order: the gaps' extent is the spacings' less it)
      const [lo, hi] = extent(tr.spacing);
      gap = extent([lo - r.summary.vehicle_length, hi - r.summary.vehicle_length], gap);
    }
    vTrace = extent(tr.v, vTrace);
    vTrace = extent(tr.vAhead, vTrace);
  }
  return {
    x: extent(r.trajectories.x),
    v: extent(r.trajectories.v),
    std: extent(reference, extent(top)),
    spacing,
    gap,
    vTrace,
    gain: r.gain ? extent(r.gain.gain) : null,
  };
}
