// Following one car of a panel's time–space diagram (www/zoom.js): its read-out, its
// small plot of speed, gap and acceleration against time (the core's drawFollow, over the
// diagram's view, from the data the diagram draws: the fine re-run where there is one), and
// its point on the panel's std curve.
import { drawTarget, fmt, sizeCanvas } from './dom.js';
import { modelLabel, safe } from './context.js';

/** @typedef {import('./context.js').Panel} Panel */

/** The followed car's read-out. @param {Panel} p */
export function followReadout(p) {
  const car = /** @type {number} */ (p.follow);
  const std = p.result.std.mean[car];
  const who = car > 0 ? ` (its leader: car ${car})` : ' (the platoon leader)';
  return `Following car ${car + 1}${who}: std of speed ${fmt(std)} m/s over the analysis window, ringed on the std plot.`;
}

/** Draws the followed car's plot on `canvas` (the core's drawFollow) from `z`, what the
 *  diagram draws (www/zoom.js trajectoryDraw: its data and view). @param {Panel} p
 *  @param {HTMLCanvasElement} canvas @param {{data: any, opts: any}} z */
export function drawFollow(p, canvas, z) {
  const r = p.result;
  const car = /** @type {number} */ (p.follow);
  const scale = sizeCanvas(canvas);
  const chart = safe((w) => w.drawFollow(drawTarget(canvas), z.data, car, r.summary.vehicle_length, {
    scale, xRange: z.opts.xRange, title: `${modelLabel(r.spec.model)}: car ${car + 1}, seed ${r.summary.seeds[0]}`,
  }));
  p.charts.follow?.free();
  p.charts.follow = chart;
}

/** Rings the followed car's point on the std plot just drawn (`chart` its core Chart). The
 *  core maps the point; this only strokes the ring. @param {Panel} p */
export function markStd(p, canvas, chart) {
  const car = p.follow;
  if (car === undefined || !chart) return;
  const y = p.result.std.mean[car];
  if (!Number.isFinite(y)) return;
  const [px, py] = chart.toPixel(car + 1, y);
  const g = canvas.getContext('2d');
  const dpr = canvas.width / Math.max(1, canvas.clientWidth);
  g.save();
  g.lineWidth = 2.5 * dpr;
  g.strokeStyle = '#000';
  g.beginPath();
  g.arc(px, py, 7 * dpr, 0, 2 * Math.PI);
  g.stroke();
  g.font = `${12 * dpr}px sans-serif`;
  g.fillStyle = '#000';
  g.fillText(`car ${car + 1}`, px + 9 * dpr, py - 9 * dpr);
  g.restore();
}
