// The overlay of every panel's std curve and Table 1's error tests, and the redraw of the whole
// lab when the shared axis ranges move.
import { $, download, drawTarget, h, sizeCanvas } from './dom.js';
import { ctx, lab, message, panelName, safe } from './context.js';
import { queueDraw } from './draws.js';
import { initCompare } from './compare.js';
import { queuePanel, referenceOpts, stdSeries } from './plots.js';
import { sharedRanges } from './ranges.js';

let lastRangesKey = '';
/** The shared ranges of the last redraw (queued drawings take them when they run). */
let ranges = {};
const currentRanges = () => ranges;

/** Redraws `changedPanel`, and every other panel when the shared ranges moved: each plot is
 *  queued (www/draws.js), so the page answers between them; Table 1 (a few milliseconds) is
 *  laid out at once. */
export function redrawAll(changedPanel) {
  ranges = sharedRanges();
  const key = JSON.stringify(ranges);
  const all = key !== lastRangesKey || !changedPanel;
  lastRangesKey = key;
  for (const p of lab.panels) if (all || p === changedPanel) queuePanel(p, currentRanges);
  if (all) for (const p of lab.panels) ctx.calib.redraw(p);
  queueDraw('overlay', () => drawOverlay(ranges));
  updateTable();
}

export function drawOverlay(ranges) {
  const canvas = $('#overlay');
  const done = lab.panels.filter((p) => p.result);
  $('#overlay-box').hidden = done.length === 0;
  if (done.length === 0) return;
  const scale = sizeCanvas(canvas);
  const series = done.map((p) => ({ ...stdSeries(p), label: panelName(p), sd: undefined, fit: undefined }));
  try {
    const chart = safe((w) => w.drawStd(drawTarget(canvas), series, {
      scale, markers: false, ...(ranges.std ?? {}), ...referenceOpts(), title: 'Std of speed: every panel',
    }));
    ctx.overlayChart?.free();
    ctx.overlayChart = chart;
  } catch (e) {
    message(`Could not draw the overlay: ${e.message}`);
  }
}

/** The last Table 1 the core laid out (its CSV is what the export saves). @type {any} */
let lastTable = null;

/** Table 1 as the core lays it out (src/sim/table1.rs through the binding's table1View): the
 *  lab's errors beside the paper's values, the fit formula, the verdict in words, the ranking
 *  note and the CSV the export button saves. */
export function updateTable() {
  const done = lab.panels.filter((p) => p.result);
  const panels = done.map((p) => {
    const s = p.result.summary;
    return {
      label: panelName(p), model: p.result.spec.model, seeds: s.seeds.length,
      score: s.score, concavity: s.concavity, fit: s.fit, collisions: Array.from(s.collisions),
    };
  });
  let view;
  try {
    view = safe((w) => w.table1View(panels, lab.reference ? lab.reference.label : undefined));
  } catch (e) {
    message(`Could not lay out Table 1: ${e.message}`);
    return;
  }
  lastTable = view;
  initCompare();
  $('#table1 thead').replaceChildren(h('tr', {}, view.columns.map(([head, title], j) => h('th', { title, class: `c${j}` }, head))));
  const rows = view.rows.map((row, i) => {
    const p = done[i];
    const [name, ...rest] = row.cells;
    return h('tr', { dataset: { panel: String(p.number) }, title: row.error ?? undefined },
      h('td', {}, h('span', { class: 'swatch', dataset: { colour: String(p.colour) } }), name),
      rest.map((c, j) => h('td', { class: `c${j + 1}` }, c)));
  });
  $('#table1 tbody').replaceChildren(...rows);
  $('#table1-reference').textContent = view.reference;
  const note = $('#table1-ranking');
  note.textContent = view.note ?? '';
  note.hidden = !view.note;
}

/** Saves Table 1 as CSV, written by the core (the CLI's `reproduce --out` writes the same). */
export function exportTable1() {
  if (lastTable) download(new Blob([lastTable.csv], { type: 'text/csv' }), 'table1.csv');
}
$('#table1-csv').addEventListener('click', exportTable1);
