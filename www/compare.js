// The paired comparison of the panels on common seeds (the core's calib::compare, the CLI's
// `compare`): every panel's model and parameters run on the same K seeds of one scenario, one
// run per worker; the core scores them against the field reference and compares every pair
// with a paired bootstrap interval and a verdict. Shown under Table 1; the previous result
// stays when a request is refused or cancelled.
import { $, fmt, h } from './dom.js';
import { readNumber } from './calib-form.js';
import { CancelledError } from './engine.js';
import { ctx, lab, panelName, safe } from './context.js';

const OWNER = 'compare';
/** @type {{box: HTMLElement, seeds: HTMLInputElement, seed: HTMLInputElement, run: HTMLButtonElement, cancel: HTMLButtonElement, status: HTMLElement, out: HTMLElement} | null} */
let ui = null;
let running = false;

/** Builds the section once, after Table 1's box. */
export function initCompare() {
  if (ui) return;
  const d = safe((w) => w.compareDefaults());
  const number = (id, value, min, label, title) => h('label', { title }, label,
    h('input', { id, type: 'number', min: String(min), step: '1', value: String(value), inputmode: 'numeric' }));
  const box = h('div', { class: 'compare-box', id: 'compare', role: 'region', 'aria-labelledby': 'compare-title' },
    h('h3', { id: 'compare-title' }, 'Paired comparison on common seeds'),
    h('p', { class: 'note' }, 'Every panel runs on the same seeds of one scenario; each pair’s difference of RMSE '
      + '(per seed, and of the seed-mean curves as in Table 1) comes with its 95 % paired bootstrap interval: '
      + '“tie” when the interval holds 0.'),
    h('div', { class: 'compare-form' },
      number('compare-seeds', d.seeds, d.min_seeds, 'common seeds ', 'K, the seeds every panel runs on'),
      number('compare-seed', d.seed, 0, 'first seed ', 'Seeds S, S+1, …, S+K−1'),
      h('button', { id: 'compare-run', type: 'button', onclick: () => { void compare(); } }, 'Compare panels'),
      h('button', { id: 'compare-cancel', type: 'button', disabled: true, onclick: cancel }, 'Cancel')),
    h('p', { id: 'compare-status', class: 'note', role: 'status' }),
    h('div', { id: 'compare-out' }));
  $('#table1').closest('.table-box').after(box);
  ui = {
    box,
    seeds: /** @type {HTMLInputElement} */ ($('#compare-seeds', box)),
    seed: /** @type {HTMLInputElement} */ ($('#compare-seed', box)),
    run: /** @type {HTMLButtonElement} */ ($('#compare-run', box)),
    cancel: /** @type {HTMLButtonElement} */ ($('#compare-cancel', box)),
    status: $('#compare-status', box),
    out: $('#compare-out', box),
  };
}

/** A whole number typed in `input`, or a refusal naming the field (text the browser cannot
 *  read as a number, "1e" or "-", by readNumber). */
function whole(input, name) {
  const v = readNumber(input, name);
  if (!Number.isInteger(v) || v < 0) throw new Error(`${name}: “${input.value}” is not a whole number`);
  return v;
}

/** The request of the panels as they are now (their scenario with no trajectories). */
function request() {
  const panels = lab.panels;
  if (panels.length < 2) throw new Error(`${panels.length} panel${panels.length === 1 ? '' : 's'}: a comparison needs at least two`);
  const key = (p) => JSON.stringify({ ...p.scenario, trajectory_interval: 0 });
  const other = panels.find((p) => key(p) !== key(panels[0]));
  if (other) {
    throw new Error(`${panelName(other)}’s scenario differs from ${panelName(panels[0])}’s: `
      + 'the panels are compared on one scenario; give them the same set-up');
  }
  return {
    runs: panels.map((p) => ({ label: panelName(p), spec: p.spec })),
    reference: lab.reference ? { curve: Array.from(lab.reference.std) } : 'paper',
    seeds: whole(ui.seeds, 'common seeds'),
    seed: whole(ui.seed, 'first seed'),
    scenario: { ...panels[0].scenario, trajectory_interval: 0 },
  };
}

/** A refusal said at its field: the core's `seeds` and `seed` are the form's inputs (marked
 * invalid), `runs[i]…` the panel's name; the message as the core words it. */
function refuse(e) {
  const parameter = /** @type {{parameter?: string}} */ (e).parameter ?? '';
  const field = { seeds: ui.seeds, seed: ui.seed }[parameter];
  const run = parameter.match(/^runs\[(\d+)\]/);
  const name = field ? field.parentElement?.firstChild?.textContent?.trim()
    : run ? panelName(lab.panels[Number(run[1])]) : '';
  for (const input of [ui.seeds, ui.seed]) input.removeAttribute('aria-invalid');
  field?.setAttribute('aria-invalid', 'true');
  ui.status.textContent = `Refused: ${name ? `${name}: ` : ''}${e.message}`;
  ui.status.dataset.state = 'error';
}

/** Runs the comparison: one job per panel on the engine's workers, then the core's report. */
export async function compare() {
  initCompare();
  if (running) return;
  let req;
  try {
    req = request();
    safe((w) => w.checkComparison(req));
  } catch (e) {
    refuse(e);
    return;
  }
  running = true;
  for (const input of [ui.seeds, ui.seed]) input.removeAttribute('aria-invalid');
  ui.run.disabled = true;
  ui.cancel.disabled = false;
  ui.status.dataset.state = 'running';
  const n = req.runs.length;
  let done = 0;
  const t0 = performance.now();
  const say = () => { ui.status.textContent = `running: ${done} of ${n} panels on ${req.seeds} seeds…`; };
  say();
  try {
    const curves = await Promise.all(req.runs.map((_, index) =>
      ctx.engine.submit({ type: 'compare-run', request: req, index }, OWNER).then((c) => { done += 1; say(); return c; })));
    const report = safe((w) => w.compareReport(req, curves));
    show(report, (performance.now() - t0) / 1000);
    ui.status.textContent = `${n} panels on seeds ${report.seeds.first}..${report.seeds.first + report.seeds.count - 1} `
      + `against ${report.reference}, cars ${report.from_car}..${report.to_car}, in ${fmt((performance.now() - t0) / 1000)} s`;
    ui.status.dataset.state = 'done';
  } catch (e) {
    const cancelled = e instanceof CancelledError;
    ui.status.textContent = cancelled ? 'cancelled: the table shows the last finished comparison' : `Could not compare: ${e.message}`;
    ui.status.dataset.state = cancelled ? 'cancelled' : 'error';
  } finally {
    running = false;
    ui.run.disabled = false;
    ui.cancel.disabled = true;
  }
}

function cancel() {
  ctx.engine.cancel(OWNER);
}

/** m/s with a sign, 4 decimals. */
const signed = (v) => `${v >= 0 ? '+' : '−'}${Math.abs(v).toFixed(4)}`;

function verdict(report, pair, v) {
  if (v === 'tie') return 'tie';
  return `${report.runs[v === 'a better' ? pair.a : pair.b].label} better`;
}

/** The report as two tables: each panel's scores, every pair's differences and verdicts. */
function show(report, seconds) {
  const th = (text, title) => h('th', { title }, text);
  const runs = h('table', { class: 'compare-runs' },
    h('thead', {}, h('tr', {}, th('panel'), th('RMSE (m/s)', 'RMSE of the seed-mean curve (Table 1’s)'),
      th('RMSPE', 'RMSPE of the seed-mean curve'), th('per-seed RMSE (m/s)', 'mean and s.d. over the seeds of each seed’s own RMSE'),
      th('collisions'))),
    h('tbody', {}, report.runs.map((r) => h('tr', {}, h('td', {}, r.label), h('td', {}, r.rmse.toFixed(4)),
      h('td', {}, Number.isFinite(r.rmspe) ? `${(100 * r.rmspe).toFixed(1)} %` : '–'),
      h('td', {}, `mean ${r.rmse_per_seed_summary.mean.toFixed(4)}, s.d. ${r.rmse_per_seed_summary.sd.toFixed(4)}`),
      h('td', {}, String(r.collisions))))));
  const pairs = h('table', { class: 'compare-pairs' },
    h('thead', {}, h('tr', {}, th('pair (a vs b)'),
      th('per seed: RMSE(a) − RMSE(b)', 'mean over the seeds, 95 % paired bootstrap interval, verdict'),
      th('seed-mean curves (Table 1)', 'RMSE of a’s seed-mean curve − b’s, 95 % paired bootstrap interval, verdict'))),
    h('tbody', {}, report.pairs.map((p) => h('tr', {},
      h('td', {}, `${report.runs[p.a].label} vs ${report.runs[p.b].label}`),
      h('td', { dataset: { verdict: p.verdict } }, `${signed(p.diff_mean)} m/s [${signed(p.ci95[0])}, ${signed(p.ci95[1])}], ${verdict(report, p, p.verdict)}`),
      h('td', { dataset: { verdict: p.table1.verdict } }, `${signed(p.table1.diff)} m/s [${signed(p.table1.ci95[0])}, ${signed(p.table1.ci95[1])}], ${verdict(report, p, p.table1.verdict)}`)))));
  const how = h('p', { class: 'note' }, `${report.interval.kind}, ${report.interval.resamples} resamples (seed ${report.interval.seed}), `
    + `${report.seeds.count} common seeds; ${fmt(seconds)} s.`);
  ui.out.replaceChildren(h('div', { class: 'table-box', tabindex: '0', role: 'region', 'aria-label': 'The comparison’s scores and pairs' }, runs, pairs, how));
}
