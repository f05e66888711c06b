// The overlay of every panel's std curve and Table 1's error tests, and the redraw of the whole
// lab when the shared axis ranges move.
import { $, fmt, h, sizeCanvas } from './dom.js';
import { ctx, lab, message, panelName, safe, timings } from './lab.js';
import { drawPanel, referenceOpts, sharedRanges, stdSeries } from './plots.js';

let lastRangesKey = '';
/** Redraws `changedPanel`, and every other panel when the shared ranges moved. */
export function redrawAll(changedPanel) {
  const ranges = sharedRanges();
  const key = JSON.stringify(ranges);
  const all = key !== lastRangesKey || !changedPanel;
  lastRangesKey = key;
  for (const p of lab.panels) if (all || p === changedPanel) drawPanel(p, ranges);
  if (all) for (const p of lab.panels) ctx.calib.redraw(p);
  drawOverlay(ranges);
  updateTable();
  if (timings.firstPlots === null && lab.panels.some((p) => p.result)) {
    timings.firstPlots = performance.now();
    performance.mark('first-plots');
  }
}


export function drawOverlay(ranges) {
  const canvas = $('#overlay');
  const done = lab.panels.filter((p) => p.result);
  $('#overlay-box').hidden = done.length === 0;
  if (done.length === 0) return;
  const scale = sizeCanvas(canvas);
  const series = done.map((p) => ({ ...stdSeries(p), label: panelName(p), sd: undefined, fit: undefined }));
  try {
    const chart = safe((w) => w.drawStd(canvas, series, {
      scale, markers: false, ...(ranges.std ?? {}), ...referenceOpts(), title: 'Std of speed: every panel',
    }));
    ctx.overlayChart?.free();
    ctx.overlayChart = chart;
  } catch (e) {
    message(`Could not draw the overlay: ${e.message}`);
  }
}

export function updateTable() {
  const body = $('#table1 tbody');
  const rows = lab.panels.filter((p) => p.result).map((p) => {
    const s = p.result.summary;
    const sc = s.score;
    const ms = (m) => (m ? `${fmt(m.mean)} ± ${fmt(m.sd, 2)}` : '–');
    const cells = sc?.rmse
      ? [ms(sc.rmse), ms(sc.rmspe), ms(sc.rmspe_from_car_2),
        `${fmt(sc.mean_curve.rmse)} / ${fmt(sc.mean_curve.rmspe)} / ${fmt(sc.mean_curve.rmspe_from_car_2)}`]
      : [h('span', { title: sc?.error ?? '' }, 'n/a'), '–', '–', '–'];
    const verdict = s.concavity?.verdict
      ? `${s.concavity.verdict} (q ${fmt(s.concavity.curvature, 2)})`
      : h('span', { title: s.concavity?.error ?? '' }, 'n/a');
    return h('tr', { dataset: { panel: String(p.number) } },
      h('td', {}, h('span', { class: 'swatch', dataset: { colour: String(p.colour) } }), panelName(p)),
      h('td', {}, String(s.seeds.length)),
      ...cells.map((c) => h('td', {}, c)),
      h('td', {}, verdict),
      h('td', {}, String(s.collisions.reduce((a, b) => a + b, 0))));
  });
  body.replaceChildren(...rows);
}
