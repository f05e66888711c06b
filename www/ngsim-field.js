// The speed field of the NGSIM lane shown: Edie's generalized speed, flow
// and density on a time × space grid of the lane's vehicles (the core's lane_field, through
// NgsimDataset.speedField in the NGSIM worker), drawn by the core with its colour bar
// (drawField), as the panels' Speed field section draws a run's (www/field.js). A closed
// section under the lane diagram; opened, it computes the field of the lane shown, again when
// the lane changes. Labels, units, default cells and refusals are the core's (fieldFields).
import { $, download, drawTarget, exportCanvasPng, exportCanvasSvg, fmt, h, pngButton, sizeCanvas, svgButton } from './dom.js';
import { activeFile, draw, st } from './ngsim-state.js';

/** The section's state: the field shown and the lane it is of. */
const lf = { el: null, field: null, chart: null, of: null, token: 0 };

/** The section (built once), placed under the lane diagram in `box`.
 *  @param {HTMLElement} box */
export function laneFieldSection(box) {
  if (lf.el && box.contains(lf.el)) return lf.el;
  const d = draw((w) => w.fieldFields());
  lf.fields = d;
  const quantity = h('select', { class: 'lane-field-quantity', 'aria-label': 'quantity of the lane\'s speed field' },
    ...d.quantities.map((q) => h('option', { value: q.id }, `${q.label} (${q.display_unit})`)));
  quantity.addEventListener('change', () => drawLaneField());
  const canvas = h('canvas', { class: 'lane-field-canvas', 'aria-label': 'Speed field of the NGSIM lane' });
  const readout = h('span', { class: 'readout lane-field-readout', 'aria-live': 'polite' });
  canvas.addEventListener('mousemove', (e) => {
    const dpr = canvas.width / canvas.clientWidth;
    readout.textContent = lf.chart ? readoutAt(e.offsetX * dpr, e.offsetY * dpr) : '';
  });
  canvas.addEventListener('mouseleave', () => { readout.textContent = ''; });
  const what = 'the NGSIM lane\'s speed field';
  const svg = () => {
    try {
      exportCanvasSvg(canvas, 'ngsim-lane-field.svg', drawLaneField);
    } catch (e) {
      $('.lane-field-note', lf.el).textContent = `Could not save ${what} as SVG: ${e.message}`;
    }
  };
  lf.el = h('details', { class: 'settings speed-field lane-field' }, h('summary', {}, 'Speed field of the lane'),
    h('div', { class: 'field-form' }, h('label', { class: 'field' }, h('span', { class: 'name' }, 'quantity'), quantity)),
    h('p', { class: 'note lane-field-note', 'aria-live': 'polite' }),
    h('figure', { class: 'plot field-plot plot-lane-field', hidden: true }, canvas,
      h('figcaption', {}, h('span', { class: 'caption' }, 'Edie’s field of the lane’s vehicles over time × Local_Y (NGSIM’s 0.1 s frames); a blank cell no vehicle was in'), readout,
        pngButton(what, () => exportCanvasPng(canvas, 'ngsim-lane-field.png', drawLaneField)),
        svgButton(what, svg),
        h('button', { type: 'button', class: 'csv', 'aria-label': `CSV of ${what}`, title: 'Every cell: its edges (s, m), speed (m/s), flow (veh/s), density (veh/m); the CLI’s field --ngsim … --out', onclick: () => {
          if (lf.field) download(new Blob([draw((w) => w.fieldCsv(lf.field))], { type: 'text/csv' }), 'ngsim-lane-field.csv');
        } }, 'CSV'))));
  lf.quantity = quantity;
  lf.canvas = canvas;
  lf.el.addEventListener('toggle', () => refreshLaneField());
  box.append(lf.el);
  return lf.el;
}

/** The field of the lane shown, computed in the NGSIM worker when the section is open and the
 *  lane is not the one drawn; a refusal is said in the section and the plot stays. */
export async function refreshLaneField() {
  const f = activeFile();
  const v = f?.view;
  if (!lf.el?.open || !v) return;
  const of = `${f.id}:${v.period}:${v.lane}`;
  if (lf.of === of) return;
  const token = ++lf.token;
  const note = $('.lane-field-note', lf.el);
  note.textContent = 'Computing the lane’s field…';
  try {
    const reply = await st.worker.request('ngsim-field', { fileId: f.id, period: v.period, lane: v.lane, request: null });
    if (token !== lf.token) return;
    lf.field = reply.field;
    lf.of = of;
    const fd = lf.field;
    note.textContent = `${fd.t_edges.length - 1} × ${fd.x_edges.length - 1} cells of ${fmt(fd.cell[0], 4)} s × ${fmt(fd.cell[1], 4)} m; ${fd.occupied} occupied.`;
    $('figure.plot-lane-field', lf.el).hidden = false;
    drawLaneField();
  } catch (e) {
    if (token === lf.token) note.textContent = `No field: ${e.problem?.message ?? e.message}`;
  }
}

function quantityOf() {
  return lf.fields.quantities.find((q) => q.id === lf.quantity.value) ?? lf.fields.quantities[0];
}

function drawLaneField() {
  if (!lf.field || lf.canvas.closest('[hidden]')) return;
  lf.chart?.free();
  lf.chart = null;
  const scale = sizeCanvas(lf.canvas);
  const q = quantityOf();
  const f = activeFile();
  lf.chart = draw((w) => w.drawField(drawTarget(lf.canvas), lf.field, { scale, quantity: q.id, title: `${f?.name ?? 'NGSIM'} · lane ${f?.view?.lane ?? ''}: ${q.id}` }));
}

/** The cell under canvas pixel (px, py): its edges and its three quantities. */
function readoutAt(px, py) {
  const cell = lf.chart.cellAt(px, py);
  const fd = lf.field;
  if (!cell || !fd) return '';
  const [i, j] = cell;
  if (i + 1 >= fd.t_edges.length || j + 1 >= fd.x_edges.length) return '';
  const values = lf.fields.quantities.map((q) => {
    const v = fd[q.id]?.[i]?.[j];
    return `${q.id} ${v === null || v === undefined ? '–' : `${fmt(v * q.factor, 4)} ${q.display_unit}`}`;
  });
  return `t ${fmt(fd.t_edges[i], 6)}–${fmt(fd.t_edges[i + 1], 6)} s, x ${fmt(fd.x_edges[j], 6)}–${fmt(fd.x_edges[j + 1], 6)} m: ${values.join(', ')}`;
}
