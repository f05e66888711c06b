// Exports: a plot as PNG or SVG, a panel's std curves and trajectories as CSV (the core's layouts,
// src/sim/csv.rs), the lab as JSON. Everything is saved locally; nothing leaves the page.
import { $, download, exportCanvasPng, exportCanvasSvg } from './dom.js';
import { labState, message, panelMessage, PLOTS, safe } from './context.js';
import { drawPlot } from './plots.js';
import { sharedRanges } from './ranges.js';
import { drawOverlay } from './overlay.js';

/** @typedef {import('./context.js').Panel} Panel */

/** @param {Panel} p */
export function fileStem(p) {
  return `platoon-lab-${p.number}-${p.spec.model}`;
}

/** A plot as PNG at PNG_SCALE × its size on screen (drawn again by the core at that scale).
 *  @param {Panel | null} p @param {string} key a PLOTS key, or 'overlay' */
export function exportPng(p, key) {
  if (key === 'overlay') {
    exportCanvasPng($('#overlay'), 'platoon-lab-overlay.png', () => drawOverlay(sharedRanges()));
    return;
  }
  if (!p.result) return panelMessage(p, 'Nothing to export yet: the panel has not run.');
  const canvas = $(`canvas[data-plot="${key}"]`, p.el);
  exportCanvasPng(canvas, `${fileStem(p)}-${PLOTS.find((x) => x.key === key).name}.png`, () => drawPlot(p, key, sharedRanges()));
}

/** A plot as SVG at its size on screen, drawn again by the core into an SVG document; a
 *  failure is said in the panel (or the page's message for the overlay), the plots stay.
 *  @param {Panel | null} p @param {string} key a PLOTS key, or 'overlay' */
export function exportSvg(p, key) {
  if (key === 'overlay') {
    try {
      exportCanvasSvg($('#overlay'), 'platoon-lab-overlay.svg', () => drawOverlay(sharedRanges()));
    } catch (e) {
      message(`Could not save the all-panels plot as SVG: ${e.message}`);
    }
    return;
  }
  if (!p.result) return panelMessage(p, 'Nothing to export yet: the panel has not run.');
  const canvas = $(`canvas[data-plot="${key}"]`, p.el);
  const name = PLOTS.find((x) => x.key === key).name;
  try {
    exportCanvasSvg(canvas, `${fileStem(p)}-${name}.svg`, () => drawPlot(p, key, sharedRanges()));
  } catch (e) {
    panelMessage(p, `Could not save the ${name} plot as SVG: ${e.message}`);
  }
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
  download(new Blob([`${JSON.stringify(labState({ table1: true }), null, 2)}\n`], { type: 'application/json' }), 'platoon-lab-state.json');
}
