// Exports: a plot as PNG, a panel's std curves and trajectories as CSV (the core's layouts,
// src/sim/csv.rs), the lab as JSON. Everything is saved locally; nothing leaves the page.
import { $, download } from './dom.js';
import { labState, panelMessage, PLOTS, safe } from './lab.js';

/** @typedef {import('./lab.js').Panel} Panel */

/** @param {Panel} p */
export function fileStem(p) {
  return `platoon-lab-${p.number}-${p.spec.model}`;
}

/** @param {Panel} p */
export function exportPng(p, key) {
  const canvas = key === 'overlay' ? $('#overlay') : $(`canvas[data-plot="${key}"]`, p.el);
  const name = key === 'overlay' ? 'platoon-lab-overlay.png' : `${fileStem(p)}-${PLOTS.find((x) => x.key === key).name}.png`;
  canvas.toBlob((blob) => blob && download(blob, name), 'image/png');
}

/** Per-car curves: car, mean and s.d. over seeds, the field reference, each seed's curve
 *  (the core's layout, src/sim/csv.rs).
 *  @param {Panel} p */
export function curvesCsv(p) {
  return safe((w) => w.stdCurvesCsv(p.result));
}

/** Decimated trajectories of the first seed, as the CLI's `simulate --out` writes them (one
 *  core function, src/sim/csv.rs).
 *  @param {Panel} p */
export function trajectoriesCsv(p) {
  return safe((w) => w.trajectoriesCsv(p.result.trajectories));
}

/** @param {Panel} p */
export function exportCurves(p) {
  if (!p.result) return panelMessage(p, 'Nothing to export yet: the panel has not run.');
  download(new Blob([curvesCsv(p)], { type: 'text/csv' }), `${fileStem(p)}-std.csv`);
}

/** @param {Panel} p */
export function exportTrajectories(p) {
  if (!p.result) return panelMessage(p, 'Nothing to export yet: the panel has not run.');
  download(new Blob([trajectoriesCsv(p)], { type: 'text/csv' }), `${fileStem(p)}-trajectories.csv`);
}

export function exportState() {
  download(new Blob([`${JSON.stringify(labState(), null, 2)}\n`], { type: 'application/json' }), 'platoon-lab-state.json');
}
