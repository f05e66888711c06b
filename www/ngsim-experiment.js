// Experiment import: a CSV with a time column and one speed column per car (platoon order),
// its columns named by the core, read in the NGSIM worker into one std curve.
import { $, fmt, h } from './dom.js';
import { busy, clearError, draw, int, option, shorten, showError, showNote, st } from './ngsim-state.js';
import { addCurve } from './ngsim-views.js';

export async function pickExperiment(file) {
  if (!file) return;
  clearError();
  let columns;
  try {
    // Read whole later: refused by its size now, before any of it is read.
    draw((w) => w.checkBytes(file.name, file.size));
    const head = new Uint8Array(await file.slice(0, 64 * 1024).arrayBuffer());
    // The core refuses a beginning that is not text, then names the columns as it will read them.
    columns = draw((w) => w.experimentColumns(head, file.name));
  } catch (e) {
    showError(e.problem?.message ?? `${file.name}: ${e.message}`);
    return;
  }
  st.experiment = { file, columns };
  renderExperiment();
}

export function renderExperiment() {
  const box = $('.ngsim-experiment', st.el);
  const x = st.experiment;
  if (!x) {
    box.hidden = true;
    return;
  }
  box.hidden = false;
  const timeGuess = x.columns.findIndex((c) => /^(t|time|time_s|t_s|time \(s\))$/i.test(c));
  const time = h('select', { class: 'exp-time', 'aria-label': 'time column' },
    x.columns.map((c, i) => option(i, c, i === Math.max(0, timeGuess))));
  const speeds = h('div', { class: 'exp-speeds' });
  const fillSpeeds = () => {
    const ti = Number(time.value);
    speeds.replaceChildren(...x.columns.map((c, i) => (i === ti ? null
      : h('label', { class: 'check' }, h('input', { type: 'checkbox', checked: true, value: String(i) }), c))).filter(Boolean));
  };
  time.addEventListener('change', fillSpeeds);
  fillSpeeds();
  const unit = h('select', { class: 'exp-unit', 'aria-label': 'speed unit' }, ['m/s', 'km/h', 'mph', 'ft/s'].map((u) => option(u, u)));
  box.replaceChildren(
    h('h4', {}, `Experiment CSV: ${x.file.name}`),
    h('div', { class: 'exp-row' }, h('label', {}, 'time column ', time), h('label', {}, 'speed unit ', unit)),
    h('p', { class: 'note' }, 'Speed columns, in platoon order (car 1 = leader first):'), speeds,
    h('div', { class: 'exp-row' },
      h('button', { class: 'exp-add', onclick: () => busy(() => addExperiment(x, Number(time.value), [...speeds.querySelectorAll('input:checked')].map((el) => x.columns[Number(el.value)]), unit.value)) }, 'Add std curve'),
      h('button', { class: 'exp-close', onclick: () => { st.experiment = null; renderExperiment(); } }, 'Close')));
}

export async function addExperiment(x, timeIndex, names, unit) {
  clearError();
  if (names.length === 0) {
    showError(`${x.file.name}: tick at least one speed column`);
    return;
  }
  let reply;
  try {
    reply = await st.worker.request('ngsim-experiment', {
      file: x.file,
      options: { file_name: x.file.name, time_column: x.columns[timeIndex], speed_columns: { names }, unit, window: null },
    });
  } catch (e) {
    showError(e.problem?.message ?? `${x.file.name}: ${e.message}`);
    return;
  }
  const r = reply.result;
  await addCurve({ kind: 'experiment', label: `${x.file.name} (${r.curve.cars} cars, ${unit})`, short: `${shorten(x.file.name, 28)} (experiment)`, std: r.curve.std });
  showNote(`Added the experiment platoon ${x.file.name}: ${r.curve.cars} cars, ${int(r.samples)} samples over ${fmt(r.duration)} (time column '${r.time_column}').`);
}
