// Experiment import: one CSV with a column per car, or several CSVs (one per
// vehicle, with or without a header). The core detects each column's role from its names and
// values (detectExperimentColumns), orders the cars (experimentCarOrder, experimentFileOrder),
// reads and merges the files in the NGSIM worker (importExperiment) and draws the leader's
// speed with the std window (drawLeaderSpeed, Figure 5b). This file shows what came back and
// lets the user change the roles, the car order, the unit and the window before the curve is
// added. An import error stays in the section's own box until the user acts again.
import { $, drawTarget, exportCanvasPng, exportCanvasSvg, fmt, h, pngButton, sizeCanvas, svgButton } from './dom.js';
import { busy, canvasPoint, draw, int, option, shorten, showNote, st } from './ngsim-state.js';
import { addCurve } from './ngsim-views.js';

const HEAD_BYTES = 64 * 1024;
const UNITS = ['m/s', 'km/h', 'mph', 'ft/s'];

/** Files picked (one or several): checked by the core against the files and bytes limits,
 *  each file's columns detected from its first 64 KiB, then a first import with the default
 *  window (the longest steady part of the leader's speed). */
export async function pickExperiment(fileList) {
  const files = [...(fileList ?? [])];
  if (!files.length) return;
  let picked;
  try {
    draw((w) => w.checkExperimentFiles(files.map((f) => f.name), files.map((f) => f.size)));
    picked = [];
    for (const file of files) {
      const head = new Uint8Array(await file.slice(0, HEAD_BYTES).arrayBuffer());
      const guess = draw((w) => w.detectExperimentColumns(head, file.name));
      picked.push({ file, guess, columns: guess.columns.map((c) => ({ ...c })) });
    }
  } catch (e) {
    // Nothing is shown for files the core refused, only why.
    st.experiment = { files: [], order: [], unit: 'm/s', windowText: '', result: null, error: e.problem?.message ?? e.message };
    renderExperiment();
    return;
  }
  const order = Array.from(draw((w) => w.experimentFileOrder(picked.map((p) => p.file.name))));
  st.experiment = { files: picked, order: [], unit: 'm/s', windowText: '', result: null, error: null };
  st.experiment.order = order.flatMap((i) => carColumns(picked[i]).map((column) => ({ file: i, column })));
  const reused = reuseSaved(st.experiment);
  renderExperiment();
  await busy(refresh);
  if (reused) showNote(`The settings of the saved curve “${reused}” (time columns, car order, unit and window) are applied to these files: its curve again, bit for bit.`);
}

/** The files of a saved experiment curve picked again (the same names): its time columns, car
 *  order, unit and window are applied, so the import re-runs to the saved curve. Returns the
 *  curve's label, or null when no saved curve has these files or its settings do not fit them
 *  (a column gone): then the detected settings stay. */
function reuseSaved(x) {
  const names = x.files.map((f) => f.file.name);
  const same = (a) => Array.isArray(a) && a.length === names.length && [...a].sort().join('\n') === [...names].sort().join('\n');
  const saved = [...st.curves].reverse().find((c) => c.kind === 'experiment' && same(c.source?.files) && Array.isArray(c.source?.cars));
  if (!saved) return null;
  const src = saved.source;
  const fileOf = (name) => names.indexOf(name);
  const has = (fi, column) => fi >= 0 && x.files[fi].columns.some((c) => c.name === column);
  const times = src.time_columns ?? [];
  if (!src.cars.every(([file, column]) => has(fileOf(file), column))
    || !times.every(([file, column]) => column === '' || has(fileOf(file), column))
    || !UNITS.includes(src.unit) || !Array.isArray(src.window)) return null;
  for (const [file, column] of times) {
    const f = x.files[fileOf(file)];
    for (const c of f.columns) {
      if (c.name === column) [c.role, c.why] = ['time', 'as saved'];
      else if (c.role === 'time') [c.role, c.why] = ['unknown', 'as saved'];
    }
  }
  for (const [file, column] of src.cars) {
    const c = x.files[fileOf(file)].columns.find((k) => k.name === column);
    if (c.role !== 'speed') [c.role, c.why] = ['speed', 'as saved'];
  }
  x.order = src.cars.map(([file, column]) => ({ file: fileOf(file), column }));
  x.unit = src.unit;
  // String(number) is the shortest text that reads back as the same number: the same window
  x.windowText = `${String(src.window[0])}:${String(src.window[1])}`;
  return saved.label;
}

/** A file's speed columns in car order, as the core orders them. */
function carColumns(f) {
  return draw((w) => w.experimentCarOrder(f.columns));
}

/** After a role edit: cars that are still speeds keep their place, new speed columns follow
 *  in the core's car order. */
function reorder(x) {
  const isSpeed = (c) => x.files[c.file].columns.some((k) => k.name === c.column && k.role === 'speed');
  const kept = x.order.filter(isSpeed);
  const added = x.files.flatMap((f, i) => carColumns(f)
    .filter((column) => !kept.some((c) => c.file === i && c.column === column))
    .map((column) => ({ file: i, column })));
  x.order = [...kept, ...added];
}

function setError(text) {
  st.experiment.error = text;
  const box = $('.exp-error', st.el);
  if (!box) return;
  box.hidden = !text;
  box.replaceChildren(text ? h('span', { class: 'text' }, text) : '');
}

/** The options the core reads ({files, cars, unit, window}); the window typed A:B is checked by
 *  the core (parseWindow), naming the field. */
function options(x) {
  const window = draw((w) => w.parseWindow('window', x.windowText)) ?? null;
  return {
    files: x.files.map((f) => ({ file_name: f.file.name, time_column: f.columns.find((c) => c.role === 'time')?.name ?? '' })),
    cars: x.order,
    unit: x.unit,
    window,
  };
}

/** Imports with the current settings in the worker and redraws; a refusal keeps the last
 *  plot off and says why until the next action. */
async function refresh() {
  const x = st.experiment;
  if (!x?.files.length) return;
  x.result = null;
  setError(null);
  try {
    const reply = await st.worker.request('ngsim-experiment', { files: x.files.map((f) => f.file), options: options(x) });
    if (st.experiment !== x) return;
    x.result = reply.result;
  } catch (e) {
    if (st.experiment !== x) return;
    setError(e.problem?.message ?? e.message);
  }
  renderResult();
}

const WINDOW_WORDS = {
  given: 'as typed',
  steady: 'the longest steady part of the leader\'s speed',
  whole: 'the whole record: the leader has no steady part',
};

function renderResult() {
  const x = st.experiment;
  const box = $('.ngsim-experiment', st.el);
  const r = x.result;
  $('.exp-add', box).disabled = !r;
  $('.exp-plot', box).hidden = !r;
  const facts = $('.exp-facts', box);
  if (!r) {
    facts.replaceChildren();
    st.charts.leader?.free();
    st.charts.leader = null;
    return;
  }
  const [a, b] = r.window;
  facts.replaceChildren(
    h('p', {}, `${r.curve.cars} car${r.curve.cars > 1 ? 's' : ''} (${r.curve.columns.join(', ')}), window ${fmt(a, 5)}–${fmt(b, 5)} s (${WINDOW_WORDS[r.window_source]}), ${int(r.curve.samples[0])} samples of the leader; std of speed ${r.curve.std.map((s) => fmt(s)).join(', ')} m/s.`),
    ...r.notes.map((n) => h('p', { class: 'note' }, n)));
  drawLeader();
}

export function drawLeader() {
  const x = st.experiment;
  const r = x?.result;
  const canvas = $('.exp-leader', st.el);
  if (!r || !canvas || canvas.closest('[hidden]')) return;
  try {
    const chart = draw((w) => w.drawLeaderSpeed(drawTarget(canvas), { t: r.time, v: r.leader }, {
      scale: sizeCanvas(canvas),
      title: 'Speed of the leader (Figure 5b): drag across it to choose the std window',
      window: r.window,
      steady: r.steady,
    }));
    st.charts.leader?.free();
    st.charts.leader = chart;
  } catch (e) {
    setError(`Could not draw the leader's speed: ${e.message}`);
  }
}

/** The user changed something: the error they saw has been acted on; import again. */
function acted(change) {
  return () => {
    change();
    setError(null);
    busy(refresh);
  };
}

function rolesTable(x, f, fi) {
  const roles = draw((w) => w.experimentRoles());
  return h('table', { class: 'exp-roles' },
    h('caption', {}, `${f.file.name}${f.guess.headerless ? ' — no header: the columns are numbered and their roles read from the values' : ''}`),
    h('thead', {}, h('tr', {}, h('th', {}, 'column'), h('th', {}, 'role'), h('th', {}, 'why'))),
    h('tbody', {}, f.columns.map((c) => {
      const sel = h('select', { class: 'exp-role', 'aria-label': `role of column ${c.name} of ${f.file.name}`, dataset: { file: String(fi), column: c.name } },
        roles.map((r) => option(r.id, r.label, r.id === c.role)));
      sel.addEventListener('change', acted(() => {
        if (sel.value === 'time') for (const o of f.columns) if (o.role === 'time') o.role = 'unknown';
        c.role = sel.value;
        c.why = 'set by you';
        reorder(x);
        renderExperiment();
      }));
      return h('tr', {}, h('td', {}, c.name), h('td', {}, sel), h('td', { class: 'note' }, c.why));
    })));
}

function carList(x) {
  const name = (c) => (x.files.length > 1 ? `${x.files[c.file].file.name}: ${c.column}` : c.column);
  const move = (i, d) => acted(() => {
    const o = x.order;
    [o[i], o[i + d]] = [o[i + d], o[i]];
    renderExperiment();
    $(`.exp-car:nth-child(${i + d + 1}) ${d < 0 ? '.exp-up' : '.exp-down'}`, st.el)?.focus();
  });
  return h('ol', { class: 'exp-cars' }, x.order.map((c, i) => h('li', { class: 'exp-car' },
    h('span', { class: 'exp-car-name' }, `car ${i + 1}${i === 0 ? ' (leader)' : ''}: ${name(c)}`), ' ',
    h('button', { class: 'exp-up', disabled: i === 0, 'aria-label': `move ${name(c)} one car forward`, onclick: move(i, -1) }, '↑'),
    h('button', { class: 'exp-down', disabled: i === x.order.length - 1, 'aria-label': `move ${name(c)} one car back`, onclick: move(i, 1) }, '↓'))));
}

export function renderExperiment() {
  const box = $('.ngsim-experiment', st.el);
  const x = st.experiment;
  if (!x) {
    box.hidden = true;
    box.replaceChildren();
    return;
  }
  box.hidden = false;
  const close = h('button', { class: 'exp-close', onclick: () => { st.experiment = null; renderExperiment(); } }, 'Close');
  const error = h('div', { class: 'exp-error message error', role: 'alert', hidden: !x.error }, x.error ? h('span', { class: 'text' }, x.error) : '');
  if (!x.files.length) {
    box.replaceChildren(h('h4', {}, 'Experiment import'), error, h('div', { class: 'exp-row' }, close));
    return;
  }
  const unit = h('select', { class: 'exp-unit', 'aria-label': 'speed unit' }, UNITS.map((u) => option(u, u, u === x.unit)));
  unit.addEventListener('change', acted(() => { x.unit = unit.value; }));
  const windowInput = h('input', { class: 'exp-window', type: 'text', value: x.windowText, placeholder: 'steady part', size: 14, 'aria-label': 'std window A:B in seconds (empty: the longest steady part of the leader\'s speed)' });
  windowInput.addEventListener('change', acted(() => { x.windowText = windowInput.value.trim(); }));
  const canvas = h('canvas', { class: 'exp-leader', 'aria-label': 'Speed of the leader against time, the std window shaded; drag across it to choose the window' });
  let dragFrom = null;
  canvas.addEventListener('mousedown', (e) => { dragFrom = canvasPoint(st.charts.leader, canvas, e)?.[0] ?? null; });
  canvas.addEventListener('mouseup', (e) => {
    const to = canvasPoint(st.charts.leader, canvas, e)?.[0];
    const from = dragFrom;
    dragFrom = null;
    if (from === null || to === undefined || Math.abs(to - from) < 1e-9) return;
    const [a, b] = [Math.min(from, to), Math.max(from, to)];
    const digits = (v) => Number(v.toFixed(1));
    acted(() => { x.windowText = `${digits(a)}:${digits(b)}`; $('.exp-window', box).value = x.windowText; })();
  });
  canvas.addEventListener('mousemove', (e) => {
    const at = canvasPoint(st.charts.leader, canvas, e);
    $('.exp-readout', box).textContent = at ? `t ${fmt(at[0], 4)} s, ${fmt(at[1], 3)} km/h` : '';
  });
  const n = x.files.length;
  box.replaceChildren(
    h('h4', {}, n > 1 ? `Experiment: ${n} files, one per vehicle, merged on a common time base` : `Experiment CSV: ${x.files[0].file.name}`),
    h('p', { class: 'note' }, 'Roles as detected from the names and values; only speed columns make the std curve. Change a role if it is wrong.'),
    h('div', { class: 'exp-tables' }, x.files.map((f, i) => rolesTable(x, f, i))),
    h('p', { class: 'note' }, 'Car order (car 1 = the leader):'), carList(x),
    h('div', { class: 'exp-row' },
      h('label', {}, 'speed unit ', unit),
      h('label', {}, 'std window (s) ', windowInput),
      h('button', { class: 'exp-steady', title: 'The longest steady part of the leader\'s speed', onclick: acted(() => { x.windowText = ''; $('.exp-window', box).value = ''; }) }, 'Steady part')),
    error,
    h('div', { class: 'exp-facts' }),
    h('figure', { class: 'plot exp-plot', hidden: true }, canvas,
      h('figcaption', {}, h('span', { class: 'caption' }, 'The leader\'s speed (Figure 5b); the std curve is taken over the shaded window only. Type the window as A:B or drag across the plot.'),
        h('span', { class: 'readout exp-readout' }),
        pngButton('the leader\'s speed (Figure 5b)', () => exportCanvasPng(canvas, 'experiment-leader-speed.png', drawLeader)),
        svgButton('the leader\'s speed (Figure 5b)', () => {
          try {
            exportCanvasSvg(canvas, 'experiment-leader-speed.svg', drawLeader);
          } catch (e) {
            setError(`Could not save the leader's speed as SVG: ${e.message}`);
          }
        }))),
    h('div', { class: 'exp-row' },
      h('button', { class: 'exp-add', disabled: !x.result, onclick: () => busy(() => addExperiment(x)) }, 'Add std curve'),
      close));
  renderResult();
}

/** Adds the last import's curve, with where it came from (`source`, saved by Save JSON). */
export async function addExperiment(x) {
  if (!x.result) await refresh();
  const r = x.result;
  if (!r) return;
  const names = x.files.map((f) => f.file.name);
  const label = `${names.length > 1 ? `${names.length} files` : names[0]} (${r.curve.cars} cars, ${fmt(r.window[0], 5)}–${fmt(r.window[1], 5)} s)`;
  await addCurve({
    kind: 'experiment',
    label,
    short: `${shorten(names.length > 1 ? `${names[0]} +${names.length - 1}` : names[0], 24)} (experiment)`,
    std: r.curve.std,
    // what re-runs it on the same files (reuseSaved): each car's file and column, each file's
    // time column, the unit and the window
    source: {
      files: names,
      columns: r.curve.columns,
      cars: x.order.map((c) => [names[c.file], c.column]),
      time_columns: x.files.map((f) => [f.file.name, f.columns.find((c) => c.role === 'time')?.name ?? '']),
      unit: r.curve.unit,
      window: r.window,
      window_source: r.window_source,
    },
  });
  showNote(`Added the experiment ${label}: std over ${fmt(r.window[0], 5)}–${fmt(r.window[1], 5)} s of ${r.curve.columns.join(', ')}.`);
}
