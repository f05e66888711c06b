// The NGSIM section's state and small helpers, shared by its modules (www/ngsim.js builds the
// section; ngsim-import.js, ngsim-views.js and ngsim-experiment.js fill it).
import { $, fmt, h } from './dom.js';

export const KMH = 3.6;
export const MB = 1e6;

export const int = (n) => Number(n).toLocaleString('en-US');
export function mb(bytes) {
  if (bytes < 1e3) return `${bytes} bytes`;
  if (bytes < MB) return `${fmt(bytes / 1e3, 3)} kB`;
  return `${fmt(bytes / MB, bytes >= 100 * MB ? 4 : 3)} MB`;
}
export function duration(s) {
  if (s < 120) return `${fmt(s, 3)} s`;
  if (s < 7200) return `${fmt(s / 60, 3)} min`;
  return `${fmt(s / 3600, 3)} h`;
}


export const st = {
  api: null,
  /** the NGSIM worker's client (www/ngsim.js); its requests are www/ngsim-worker.js's METHODS
   *  @type {import('./worker-client.js').WorkerClient} */
  worker: null,
  el: null,
  files: [], // {id, name, size, file, summary, kept: {summary, keptLanes, filter} | null, view}
  active: null,
  nextFileId: 1,
  loading: null, // {promise, name}
  /** The measured std curves: {id, label, short, kind: 'platoon' | 'experiment', std (m/s, car 1
   *  first), shift, fixed, include, colour, platoon?, leaderTrace?, source?}. An experiment
   *  curve's `source` says where it came from, for Save JSON and a citation: {files: [file
   *  names], columns: [the speed columns in car order, 'file:column' when several files],
   *  unit ('m/s' | 'km/h' | 'mph' | 'ft/s', of the columns), window: [A, B] (s, the std
   *  window), window_source: 'given' | 'steady' | 'whole'}. */
  curves: [],
  nextCurveId: 1,
  collapse: null,
  collapseError: null,
  reference: false,
  charts: { lane: null, fig3: null, fig4: null, leader: null },
  sample: null, // {file, url, info}
  /** The experiment import being set up (www/ngsim-experiment.js): {files: [{file, guess,
   *  columns}], order: [{file, column}] (car order), unit, windowText, result, error}. */
  experiment: null,
  busy: 0,
  timings: {},
  tuning: {}, // {chunk, depth} of the worker's reads (the benchmark tries others)
  platoonOptions: null, // the selection thresholds (PlatoonOptions), from the core's defaults
  defaultOptions: null, // the core's defaults of the thresholds
  nearPending: false,
  thresholdsOpen: false,
  /** The reader's labels for problem kinds, actions and formats, keyed by their JSON names,
   *  and the selection thresholds' form fields (the core's ProblemKind::label and friends,
   *  PlatoonOptions::FIELDS, through ngsimLabels).
   *  @type {{kinds: Record<string, string>, actions: Record<string, string>, formats: Record<string, string>,
   *    thresholds: {key: string, label: string, unit: string, title: string, whole: boolean}[]}} */
  labels: { kinds: {}, actions: {}, formats: {}, thresholds: [] },
  /** The model of a new panel (the core's default), the sample's model until one is picked. */
  defaultModel: '',
};

export const activeFile = () => st.files.find((f) => f.id === st.active) ?? null;

export function draw(f) {
  return st.api.draw(f);
}

export function showError(text) {
  const box = $('.ngsim-error', st.el);
  box.replaceChildren(h('span', { class: 'text' }, text),
    h('button', { class: 'close', title: 'dismiss', onclick: () => { box.hidden = true; } }, '×'));
  box.hidden = false;
}

export function showNote(text) {
  const box = $('.ngsim-note', st.el);
  box.textContent = text ?? '';
  box.hidden = !text;
}

export function clearError() {
  $('.ngsim-error', st.el).hidden = true;
}

/** Runs `f` counting it as busy work (the page tests wait for idle). */
export async function busy(f) {
  st.busy += 1;
  st.el.dataset.busy = String(st.busy);
  try {
    return await f();
  } finally {
    st.busy -= 1;
    st.el.dataset.busy = String(st.busy);
  }
}

export function table(head, rows, cls) {
  return h('table', { class: cls },
    h('thead', {}, h('tr', {}, head.map((c) => h('th', typeof c === 'string' ? {} : { title: c[1] }, typeof c === 'string' ? c : c[0])))),
    h('tbody', {}, rows.map((r) => h('tr', {}, r.map((c) => h('td', {}, c))))));
}

export function option(value, text, selected) {
  return h('option', { value: String(value), selected: !!selected }, text);
}

export function periodLabel(s, i) {
  const p = s.periods[i];
  return `${p.location_name} period ${p.index_in_location + 1}`;
}

/** The period's label where the file is named too: without the location when that is the
 *  file's own name (a file recorded on none of NGSIM's days is named after the file). */
export function periodInFile(f, i) {
  const p = f.kept.summary.periods[i];
  const stem = f.name.replace(/^.*[\\/]/, '').replace(/\.[^.]*$/, '').trim().toLowerCase();
  return p.location_name === stem ? `period ${p.index_in_location + 1}` : periodLabel(f.kept.summary, i);
}

export function shorten(text, n) {
  return text.length > n ? `${text.slice(0, n - 1)}…` : text;
}

export function canvasPoint(chart, canvas, e) {
  const dpr = canvas.width / canvas.clientWidth;
  return chart?.at(e.offsetX * dpr, e.offsetY * dpr);
}
