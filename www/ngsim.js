// The NGSIM section of the page: drop (or pick) an NGSIM trajectory file — the original text
// format or the data-portal CSV, detected from the content — and find its oscillations.
//
// The files live in a worker of their own (www/worker.js with www/ngsim-worker.js), which
// streams each file in chunks: a first pass only summarises (nothing is kept), then the user
// picks the location, period and lane to keep and a second, filtered pass keeps only those
// rows. Every view is drawn here on the main thread with the page's wasm instance (src/web/
// ngsim.rs): the lane's time–space diagram coloured by speed (lane changers and short stays in
// blue), each platoon's per-vehicle std of speed (Figure 3), and the horizontal-shift collapse
// of several platoons and experiment curves with the exponential fit of the merged data
// (Figure 4). The merged fit can become the model panels' field reference (Table 1), and a
// platoon's measured leader speed can drive a panel's leader.
//
// Everything read from a file (names, messages) is put on the page as text, never as HTML.
import { $, download, fmt, h, sizeCanvas } from './dom.js';
import { WorkerClient } from './worker-client.js';

const KMH = 3.6;
const MB = 1e6;

const int = (n) => Number(n).toLocaleString('en-US');
function mb(bytes) {
  if (bytes < 1e3) return `${bytes} bytes`;
  if (bytes < MB) return `${fmt(bytes / 1e3, 3)} kB`;
  return `${fmt(bytes / MB, bytes >= 100 * MB ? 4 : 3)} MB`;
}
function duration(s) {
  if (s < 120) return `${fmt(s, 3)} s`;
  if (s < 7200) return `${fmt(s / 60, 3)} min`;
  return `${fmt(s / 3600, 3)} h`;
}

/** The reader's labels for problem kinds, actions and formats, keyed by their JSON names
 *  (the core's ProblemKind::label and friends, through ngsimLabels). */
let LABELS = { kinds: {}, actions: {}, formats: {} };
/** The model of a new panel (the core's default), the sample's model until one is picked. */
let DEFAULT_MODEL = '';

// ------------------------------------------------------------------------------------------
// State

const st = {
  api: null,
  worker: null,
  el: null,
  files: [], // {id, name, size, file, summary, kept: {summary, keptLanes, filter} | null, view}
  active: null,
  nextFileId: 1,
  loading: null, // {promise, name}
  curves: [], // {id, label, kind, std, shift, fixed, include, colour, platoon?, leaderTrace?}
  nextCurveId: 1,
  collapse: null,
  collapseError: null,
  reference: false,
  charts: { lane: null, fig3: null, fig4: null },
  sample: null, // {file, url, info}
  experiment: null, // {file, columns}
  busy: 0,
  timings: {},
  tuning: {}, // {chunk, depth} of the worker's reads (the benchmark tries others)
  platoonOptions: null, // the selection thresholds (PlatoonOptions), from the core's defaults
  nearPending: false,
};

const activeFile = () => st.files.find((f) => f.id === st.active) ?? null;

function draw(f) {
  return st.api.draw(f);
}

function showError(text) {
  const box = $('.ngsim-error', st.el);
  box.replaceChildren(h('span', { class: 'text' }, text),
    h('button', { class: 'close', title: 'dismiss', onclick: () => { box.hidden = true; } }, '×'));
  box.hidden = false;
}

function showNote(text) {
  const box = $('.ngsim-note', st.el);
  box.textContent = text ?? '';
  box.hidden = !text;
}

function clearError() {
  $('.ngsim-error', st.el).hidden = true;
}

/** Runs `f` counting it as busy work (the page tests wait for idle). */
async function busy(f) {
  st.busy += 1;
  st.el.dataset.busy = String(st.busy);
  try {
    return await f();
  } finally {
    st.busy -= 1;
    st.el.dataset.busy = String(st.busy);
  }
}

// ------------------------------------------------------------------------------------------
// Loading: the summary pass, then the filtered pass

function setProgress(p) {
  const box = $('.ngsim-progress', st.el);
  if (!p) {
    box.hidden = true;
    return;
  }
  box.hidden = false;
  $('progress', box).value = p.total ? p.bytes / p.total : 0;
  const rate = p.ms > 0 ? ` · ${fmt(p.bytes / MB / (p.ms / 1000), 3)} MB/s` : '';
  const kept = p.pass === 'keep' ? ` · ${int(p.rowsKept ?? 0)} rows kept` : '';
  $('.progress-text', box).textContent = `${p.label}: ${mb(p.bytes)} of ${mb(p.total)}${rate}${kept}`;
}

/** Streams `file` through the worker with `filter`; resolves to the loaded reply. */
async function stream(file, fileId, filter, pass, expectedRows = null) {
  if (st.loading) {
    st.loading.stop.abort();
    await st.loading.promise.catch(() => {});
  }
  const label = pass === 'summary' ? `Reading ${file.name} (summary pass)` : `Reading ${file.name} (keeping the selection)`;
  const stop = new AbortController();
  const promise = st.worker.request('ngsim-load', { file, fileId, options: { file_name: file.name, filter, expected_rows: expectedRows }, ...st.tuning }, {
    signal: stop.signal,
    onProgress: (p) => setProgress({ ...p, label, pass }),
  });
  st.loading = { promise, stop, name: file.name };
  setProgress({ bytes: 0, total: file.size, label, pass });
  try {
    return await promise;
  } finally {
    if (st.loading?.promise === promise) {
      st.loading = null;
      setProgress(null);
    }
  }
}

function cancelLoad() {
  st.loading?.stop.abort();
}

/** The message of a failed load: the problem's `file:line:column: text`. */
function loadMessage(e, name) {
  if (e.problem?.message) return `${e.problem.message} (load refused; nothing was changed)`;
  return `${name}: ${e.message}`;
}

/** Loads a file: the summary pass; one location and period kept at once, else the user picks. */
async function loadFile(file) {
  if (!file) return;
  clearError();
  await busy(async () => {
    const id = st.nextFileId++;
    let reply;
    try {
      reply = await stream(file, id, { summary_only: true }, 'summary');
    } catch (e) {
      if (e.cancelled) showNote(`Loading ${file.name} was cancelled; nothing was changed.`);
      else showError(loadMessage(e, file.name));
      return;
    }
    const entry = { id, name: file.name, size: file.size, file, summary: reply.summary, kept: null, view: null, timing: { summary: reply.timing } };
    st.files.push(entry);
    st.active = id;
    showNote(null);
    renderFiles();
    renderSummary();
    const s = reply.summary;
    if (s.locations.length === 1 && s.periods.length === 1) await keepSelection(entry, defaultSelection(entry));
  });
}

function defaultSelection(entry) {
  const s = entry.summary;
  const location = s.locations[0]?.name ?? null;
  return { location, period: s.periods.length === 1 ? 0 : null, lane: null };
}

/** The filtered pass: keep one location (and optionally one period and one lane). */
async function keepSelection(entry, sel) {
  clearError();
  const s = entry.summary;
  const filter = { location: sel.location, lanes: sel.lane === null ? [] : [sel.lane], time_ms: null, summary_only: false };
  if (sel.period !== null) {
    const p = s.periods[sel.period];
    filter.time_ms = [p.start_ms, p.end_ms];
  }
  // Every lane of a period or location: the summary says how many rows will be kept, and the
  // core allocates them once (no doubling columns: about half the worker's memory).
  const expected = sel.lane !== null ? null
    : sel.period !== null ? s.periods[sel.period].rows
      : s.locations.find((l) => l.name === sel.location)?.rows ?? null;
  let reply;
  try {
    reply = await stream(entry.file, entry.id, filter, 'keep', expected);
  } catch (e) {
    if (e.cancelled) showNote(`Keeping the selection of ${entry.name} was cancelled; what was kept before stays.`);
    else showError(loadMessage(e, entry.name));
    return;
  }
  entry.kept = { summary: reply.summary, keptLanes: reply.keptLanes, selection: sel };
  entry.timing.keep = reply.timing;
  entry.view = null;
  renderSummary();
  const periods = Object.keys(reply.keptLanes).map(Number);
  if (periods.length === 0) {
    showError(`${entry.name}: the selection keeps no rows.`);
    renderLane();
    return;
  }
  const period = sel.period ?? periods[0];
  const lanes = reply.keptLanes[period] ?? [];
  await openLane(entry, period, sel.lane ?? lanes[0]);
}

async function forgetFile(entry) {
  st.files = st.files.filter((f) => f !== entry);
  if (st.active === entry.id) st.active = st.files.at(-1)?.id ?? null;
  await st.worker.request('ngsim-forget', { fileId: entry.id }).catch(() => {});
  renderFiles();
  renderSummary();
  renderLane();
}

// ------------------------------------------------------------------------------------------
// The sample file

async function trySample() {
  clearError();
  const seedInput = $('.sample-seed', st.el);
  const seed = Number(seedInput.value);
  const model = $('.sample-model', st.el).value;
  if (!Number.isInteger(seed) || seed < 0) {
    showError(`sample seed: ${seedInput.value} is not a whole number ≥ 0`);
    return;
  }
  await busy(async () => {
    let reply;
    try {
      reply = await st.worker.request('ngsim-sample', { model, seed });
    } catch (e) {
      showError(`Could not make the sample: ${e.message}`);
      return;
    }
    if (st.sample) URL.revokeObjectURL(st.sample.url);
    st.sample = { file: reply.file, url: URL.createObjectURL(reply.file), info: reply.info };
    const link = $('.sample-download', st.el);
    link.href = st.sample.url;
    link.download = reply.file.name;
    link.textContent = `Download the sample (${mb(reply.file.size)})`;
    link.hidden = false;
    const name = $('.sample-model', st.el).selectedOptions[0]?.textContent ?? model;
    $('.sample-info', st.el).textContent = `Sample: ${name} platoon of ${reply.info.stats.vehicles} cars (the paper's scenario, seed ${reply.info.seed}) seen on a ${fmt(reply.info.section[1] - reply.info.section[0])} m section, written in NGSIM text format with measurement noise; cars ${reply.info.lane_changers.join(', ')} change lanes.`;
    await loadFile(reply.file);
  });
}

// ------------------------------------------------------------------------------------------
// Summary and selection

function renderFiles() {
  const box = $('.ngsim-files', st.el);
  box.replaceChildren(...st.files.map((f) => h('span', { class: `file-tab${f.id === st.active ? ' active' : ''}`, dataset: { file: String(f.id) } },
    h('button', { class: 'file-open', title: 'Show this file', onclick: () => { st.active = f.id; renderFiles(); renderSummary(); renderLane(); } }, f.name),
    h('button', { class: 'file-close', title: 'Forget this file (frees its memory)', onclick: () => forgetFile(f) }, '×'))));
  box.hidden = st.files.length === 0;
}

function table(head, rows, cls) {
  return h('table', { class: cls },
    h('thead', {}, h('tr', {}, head.map((c) => h('th', typeof c === 'string' ? {} : { title: c[1] }, typeof c === 'string' ? c : c[0])))),
    h('tbody', {}, rows.map((r) => h('tr', {}, r.map((c) => h('td', {}, c))))));
}

function periodLabel(s, i) {
  const p = s.periods[i];
  return `${p.location_name} period ${p.index_in_location + 1}`;
}

/** The period's label where the file is named too: without the location when that is the
 *  file's own name (a file recorded on none of NGSIM's days is named after the file). */
function periodInFile(f, i) {
  const p = f.kept.summary.periods[i];
  const stem = f.name.replace(/^.*[\\/]/, '').replace(/\.[^.]*$/, '').trim().toLowerCase();
  return p.location_name === stem ? `period ${p.index_in_location + 1}` : periodLabel(f.kept.summary, i);
}

function renderSummary() {
  const box = $('.ngsim-summary', st.el);
  const f = activeFile();
  if (!f) {
    box.replaceChildren();
    box.hidden = true;
    return;
  }
  box.hidden = false;
  const s = f.summary;
  const facts = [
    ['file', s.file], ['format', LABELS.formats[s.format] ?? s.format], ['size', mb(s.bytes)], ['lines', int(s.lines)],
    ['rows', int(s.rows)], ['vehicles', int(s.vehicles)], ['locations', String(s.locations.length)],
    ['periods', String(s.periods.length)], ['lanes', s.lanes.join(', ')], ['time span', duration(s.time_span_s)],
  ];
  const dl = h('dl', { class: 'facts-list' }, facts.map(([k, v]) => h('div', {}, h('dt', {}, k), h('dd', { dataset: { key: k } }, v))));
  const locs = table(['location', 'rows', 'vehicles', 'lanes', 'periods', ['recorded', 'sum of the periods\' durations'], ['clock', 'epoch ms from Global_Time, or 100 ms · Frame_ID']],
    s.locations.map((l) => [l.name, int(l.rows), int(l.vehicles), l.lanes.join(', '), String(l.periods), duration(l.time_span_s), l.clock === 'frame' ? 'Frame_ID' : 'Global_Time']), 'ngsim-locations');
  const periods = table(['period', 'start', 'duration', 'rows', 'vehicles'],
    s.periods.map((p, i) => [periodLabel(s, i), p.start_utc ? p.start_utc.replace('T', ' ').replace(/\.\d+Z$|Z$/, ' UTC') : `frame ${fmt(p.start_ms / 100, 6)}`, duration(p.duration_s), int(p.rows), int(p.vehicles)]), 'ngsim-periods');
  const problems = s.problems.length === 0
    ? h('p', { class: 'ok' }, 'No problems found.')
    : table(['problem', 'what was done', 'count', 'first lines', 'first message'],
      s.problems.map((p) => [LABELS.kinds[p.kind] ?? p.kind, LABELS.actions[p.action] ?? p.action, int(p.count), p.first_lines.join(', '), p.first.message]), 'ngsim-problems');
  box.replaceChildren(
    h('h3', {}, 'Summary'), dl,
    h('div', { class: 'ngsim-tables' }, h('div', {}, h('h4', {}, 'Locations'), locs), h('div', {}, h('h4', {}, 'Periods (split at gaps over 60 s)'), periods)),
    h('h4', {}, 'Problems'), problems,
    selectionForm(f));
}

function option(value, text, selected) {
  return h('option', { value: String(value), selected: !!selected }, text);
}

function selectionForm(f) {
  const s = f.summary;
  const sel = f.kept?.selection ?? defaultSelection(f);
  const loc = h('select', { class: 'keep-location', 'aria-label': 'location to keep' },
    s.locations.map((l) => option(l.name, l.name, l.name === sel.location)));
  const period = h('select', { class: 'keep-period', 'aria-label': 'period to keep' });
  const lane = h('select', { class: 'keep-lane', 'aria-label': 'lane to keep' });
  const fill = () => {
    const name = loc.value;
    period.replaceChildren(option('all', 'all periods', sel.period === null),
      ...s.periods.map((p, i) => (p.location_name === name ? option(i, periodLabel(s, i), sel.period === i) : null)).filter(Boolean));
    const l = s.locations.find((x) => x.name === name);
    lane.replaceChildren(option('all', 'all lanes', sel.lane === null), ...(l?.lanes ?? []).map((k) => option(k, `lane ${k}`, sel.lane === k)));
  };
  loc.addEventListener('change', () => { sel.period = null; sel.lane = null; fill(); });
  fill();
  const keep = h('button', {
    class: 'keep',
    onclick: () => busy(() => keepSelection(f, {
      location: loc.value,
      period: period.value === 'all' ? null : Number(period.value),
      lane: lane.value === 'all' ? null : Number(lane.value),
    })),
  }, 'Keep selection');
  const k = f.kept?.summary;
  const keptText = k
    ? `Kept ${int(k.rows_kept)} rows of ${int(k.vehicles_kept)} vehicles (${sel.location}, ${sel.period === null ? 'all periods' : periodLabel(s, sel.period)}, ${sel.lane === null ? 'all lanes' : `lane ${sel.lane}`}).`
    : 'Nothing kept yet: pick what to keep (only that stays in memory; the file is read again).';
  return h('div', { class: 'ngsim-keep' },
    h('label', {}, 'location ', loc), h('label', {}, 'period ', period), h('label', {}, 'lane ', lane), keep,
    h('span', { class: 'kept-text' }, keptText));
}

// ------------------------------------------------------------------------------------------
// The lane's time–space diagram and its platoons

async function openLane(entry, period, lane) {
  if (lane === undefined || lane === null) return;
  let reply;
  try {
    reply = await st.worker.request('ngsim-lane', { fileId: entry.id, period, lane, options: st.platoonOptions });
  } catch (e) {
    showError(`${entry.name}: ${e.message}`);
    return;
  }
  entry.view = { period, lane, data: reply.data, vehicles: reply.vehicles, candidates: reply.candidates };
  if (st.active === entry.id) renderLane();
}

function renderLane() {
  const box = $('.ngsim-lane', st.el);
  const f = activeFile();
  const v = f?.view;
  if (!v) {
    box.hidden = true;
    st.charts.lane?.free();
    st.charts.lane = null;
    return;
  }
  box.hidden = false;
  const s = f.kept.summary;
  const periodSel = h('select', { class: 'lane-period', 'aria-label': 'period' },
    Object.keys(f.kept.keptLanes).map((p) => option(p, periodLabel(s, Number(p)), Number(p) === v.period)));
  const laneSel = h('select', { class: 'lane-lane', 'aria-label': 'lane' },
    (f.kept.keptLanes[v.period] ?? []).map((k) => option(k, `lane ${k}`, k === v.lane)));
  periodSel.addEventListener('change', () => {
    const p = Number(periodSel.value);
    busy(() => openLane(f, p, f.kept.keptLanes[p][0]));
  });
  laneSel.addEventListener('change', () => busy(() => openLane(f, v.period, Number(laneSel.value))));
  const changers = v.vehicles.filter((x) => x.changes_lane).length;
  const short = v.vehicles.filter((x) => x.short && !x.changes_lane).length;
  $('.lane-controls', box).replaceChildren(h('label', {}, 'period ', periodSel), h('label', {}, 'lane ', laneSel), thresholdsForm(f),
    h('span', { class: 'lane-facts' }, `${int(v.vehicles.length)} vehicles on the lane, ${changers} change lanes, ${short} stay only shortly; section ${fmt(v.data.section[0], 4)}–${fmt(v.data.section[1], 4)} m. Click a trajectory to take that vehicle as a platoon leader.`));
  drawLane();
  renderCandidates(f);
}

const THRESHOLDS = [
  ['min_time_on_lane_s', 'short stay: under', 's on the lane', 'A vehicle on the lane for less time is left out of platoons (drawn blue)'],
  ['min_section_fraction', 'or covering under', '× the section', 'A vehicle covering less of the section length is left out'],
  ['min_cars', 'candidates: at least', 'cars', 'Fewest cars of a proposed platoon'],
  ['oscillation_std_mps', 'formed at std above the leader\'s by', 'm/s', 'The oscillation has formed at the first car whose std exceeds the leader\'s by this'],
  ['jam_speed_ratio', 'jam from downstream: exit speed under', '× the leader\'s', 'A car leaving the section slower than this fraction of the leader\'s mean speed met a jam from downstream; the platoon is cut before it'],
  ['max_cars', 'longest chain', 'cars', 'Most vehicles followed along the Preceding chain'],
];

/** The selection thresholds (the paper's criteria as numbers); a change rebuilds the lane. */
function thresholdsForm(f) {
  const o = st.platoonOptions;
  const fields = THRESHOLDS.map(([key, label, unit, title]) => {
    const input = h('input', { type: 'number', step: 'any', min: '0', value: String(o[key]), class: `th-${key}`, title, 'aria-label': key });
    input.addEventListener('change', () => {
      const v = Number(input.value);
      const whole = key === 'min_cars' || key === 'max_cars';
      if (input.value.trim() === '' || !Number.isFinite(v) || v < 0 || (whole && !Number.isInteger(v))) {
        showError(`${label} ${unit}: ${input.value} is not ${whole ? 'a whole number' : 'a number'} ≥ 0`);
        input.value = String(st.platoonOptions[key]);
        return;
      }
      st.platoonOptions = { ...st.platoonOptions, [key]: v };
      busy(() => openLane(f, f.view.period, f.view.lane));
    });
    return h('label', { title }, `${label} `, input, ` ${unit}`);
  });
  const d = h('details', { class: 'thresholds', open: !!st.thresholdsOpen }, h('summary', {}, 'selection thresholds'), h('div', { class: 'th-grid' }, fields));
  d.addEventListener('toggle', () => { st.thresholdsOpen = d.open; });
  return d;
}

function drawLane() {
  const f = activeFile();
  const v = f?.view;
  if (!v) return;
  const canvas = $('.lane-canvas', st.el);
  const scale = sizeCanvas(canvas);
  try {
    const t0 = performance.now();
    const chart = draw((w) => w.drawLaneDiagram(canvas, v.data, {
      scale,
      title: `${f.name}: ${periodInFile(f, v.period)}, lane ${v.lane}`,
      flaggedLabel: 'lane changers, short stays',
      highlight: laneHighlights(f, v),
    }));
    st.timings.laneDrawMs = performance.now() - t0;
    st.charts.lane?.free();
    st.charts.lane = chart;
    canvas.dataset.draws = String(Number(canvas.dataset.draws ?? 0) + 1);
  } catch (e) {
    showError(`Could not draw the lane diagram: ${e.message}`);
  }
}

/** The leaders of the platoons taken from this lane, in their curves' colours. */
function laneHighlights(f, v) {
  return st.curves
    .filter((c) => c.platoon && c.platoon.fileId === f.id && c.platoon.period === v.period && c.platoon.lane === v.lane)
    .map((c) => ({ vehicle: c.platoon.leaderLane, colour: c.colour, label: `leader ${c.platoon.leader} (platoon curve)` }));
}

function canvasPoint(chart, canvas, e) {
  const dpr = canvas.width / canvas.clientWidth;
  return chart?.at(e.offsetX * dpr, e.offsetY * dpr);
}

function laneHover(e) {
  const canvas = e.currentTarget;
  const at = canvasPoint(st.charts.lane, canvas, e);
  const readout = $('.lane-readout', st.el);
  if (!at) {
    readout.textContent = '';
    return;
  }
  const where = `t ${fmt(at[0], 4)} s, Local_Y ${fmt(at[1], 4)} m`;
  readout.textContent = where;
  const f = activeFile();
  if (!f?.view || st.nearPending) return;
  st.nearPending = true;
  st.worker.request('ngsim-near', { fileId: f.id, at }).then(({ vehicle: v }) => {
    if (!v || !readout.textContent.startsWith(where)) return;
    const flag = v.changes_lane ? ', changes lanes' : v.short ? ', short stay' : '';
    readout.textContent = `${where}: vehicle ${v.vehicle_id}${v.part ? ` (part ${v.part + 1})` : ''}, mean ${fmt(v.mean_speed * KMH)} km/h, s.d. ${fmt(v.std_speed)} m/s${flag}`;
  }, () => {}).finally(() => { st.nearPending = false; });
}

async function laneClick(e) {
  const f = activeFile();
  const canvas = e.currentTarget;
  const at = canvasPoint(st.charts.lane, canvas, e);
  if (!f?.view || !at) return;
  await busy(() => addPlatoon(f, { at }));
}

function renderCandidates(f) {
  const box = $('.ngsim-candidates', st.el);
  const c = f.view.candidates;
  if (c.length === 0) {
    box.replaceChildren(h('p', { class: 'note' }, `No candidate platoon on this lane by the paper's criteria (formation inside the section, growth behind a steady leader, at least ${st.platoonOptions.min_cars} cars); click a leader on the diagram instead.`));
    return;
  }
  box.replaceChildren(h('h4', {}, 'Candidate platoons, ranked'), table(
    ['#', 'leader Vehicle_ID', 'cars', ['leader s.d.', 'the leader\'s std of speed, m/s'], ['growth', 'mean std of the last third minus the leader\'s, m/s'], ['forms at', `car whose std first exceeds the leader's by ${fmt(st.platoonOptions.oscillation_std_mps)} m/s`], ['score', 'growth / (leader s.d. + 0.1 m/s)'], ''],
    c.map((p, i) => [String(i + 1), String(p.chain[0].vehicle_id), String(p.std.length), `${fmt(p.leader_std)} m/s`, `${fmt(p.growth)} m/s`,
      p.formation_car ? `car ${p.formation_car}` : '–', fmt(p.score),
      h('button', { class: 'add-candidate', onclick: () => busy(() => addPlatoon(f, { leader: p.chain[0].lane_vehicle })) }, 'Add')]),
    'candidates'));
}

async function addPlatoon(f, how) {
  clearError();
  let reply;
  try {
    reply = await st.worker.request('ngsim-platoon', { fileId: f.id, ...how });
  } catch (e) {
    showError(`${f.name}: ${e.message}`);
    return;
  }
  const p = reply.platoon;
  if (p.std.length < 2) {
    showError(`${f.name}: the platoon led by vehicle ${p.chain[0].vehicle_id} has ${p.std.length} car on the lane; a std curve needs at least 2.`);
    return;
  }
  const excluded = p.chain.filter((c) => c.car === null).length;
  await addCurve({
    kind: 'platoon',
    label: `${f.name} · ${periodInFile(f, p.period)} · lane ${p.lane} · leader ${p.chain[0].vehicle_id}`,
    short: `${shorten(f.name, 28)} · lane ${p.lane} · leader ${p.chain[0].vehicle_id}`,
    std: p.std,
    platoon: {
      leader: p.chain[0].vehicle_id, excluded, growth: p.growth, leaderStd: p.leader_std, jam: p.downstream_jam_at,
      // where its leader is drawn: file, period, lane and index among the lane's vehicles
      fileId: f.id, period: p.period, lane: p.lane, leaderLane: p.chain[0].lane_vehicle,
    },
    leaderTrace: p.leaderTrace,
  });
  showNote(`Added the platoon led by vehicle ${p.chain[0].vehicle_id}: ${p.std.length} cars${excluded ? `, ${excluded} ${excluded > 1 ? 'lane changers or short stays' : 'lane changer or short stay'} left out` : ''}${p.downstream_jam_at !== null ? `; cut at chain position ${p.downstream_jam_at} (a jam from downstream)` : ''}.`);
}

// ------------------------------------------------------------------------------------------
// Curves: platoons and experiment CSVs, the collapse, the field reference

function shorten(text, n) {
  return text.length > n ? `${text.slice(0, n - 1)}…` : text;
}

function nextColour() {
  const used = new Set(st.curves.map((c) => c.colour));
  for (let i = 0; i < 10; i += 1) if (!used.has(i)) return i;
  return st.curves.length % 10;
}

function addCurve(c) {
  st.curves.push({ id: st.nextCurveId++, shift: 0, fixed: false, include: true, colour: nextColour(), ...c });
  if (c.platoon) drawLane();
  return recollapse();
}

const included = () => st.curves.filter((c) => c.include);

/** Runs the collapse of the included curves: the ticked ("fixed") shifts are kept, the others
 *  fitted (the first curve is fixed at 0 when none is). */
async function recollapse() {
  const cs = included();
  st.collapse = null;
  st.collapseError = null;
  if (cs.length > 0) {
    if (!cs.some((c) => c.fixed)) {
      cs[0].fixed = true;
      cs[0].shift = 0;
    }
    const curves = cs.map((c) => ({ std: Array.from(c.std) }));
    try {
      const reply = await st.worker.request('ngsim-collapse', { curves, fixed: cs.map((c) => (c.fixed ? c.shift : null)) });
      st.collapse = reply.collapse;
      cs.forEach((c, i) => { c.shift = reply.collapse.shifts[i]; });
    } catch (e) {
      st.collapseError = e.message;
    }
  }
  if (st.reference) applyReference();
  renderCurves();
}

function renderCurves() {
  const box = $('.ngsim-curves', st.el);
  box.hidden = st.curves.length === 0;
  if (box.hidden) return;
  const panels = st.api.panels();
  const rows = st.curves.map((c) => {
    const shift = h('input', { type: 'number', step: '0.1', value: fmt(c.shift, 4), class: 'shift', 'aria-label': `shift of ${c.label}`, disabled: !c.include });
    shift.addEventListener('change', () => {
      const v = Number(shift.value);
      if (shift.value.trim() === '' || !Number.isFinite(v)) {
        showError(`shift of ${c.label}: enter a number of cars`);
        return;
      }
      c.shift = v;
      c.fixed = true;
      busy(() => recollapse());
    });
    const fixed = h('input', { type: 'checkbox', checked: c.fixed, class: 'fixed', title: 'Keep this shift (unticked: fitted)', disabled: !c.include });
    fixed.addEventListener('change', () => { c.fixed = fixed.checked; busy(() => recollapse()); });
    const use = h('input', { type: 'checkbox', checked: c.include, class: 'include', title: 'Include in the collapse and the merged fit' });
    use.addEventListener('change', () => { c.include = use.checked; busy(() => recollapse()); });
    const drive = c.leaderTrace
      ? h('span', { class: 'drive' },
        h('select', { class: 'drive-panel', 'aria-label': 'panel to drive' }, panels.map((p) => option(p.number, p.name))),
        h('button', { class: 'drive-button', title: 'Replace that panel\'s leader with this platoon\'s measured leader speed', onclick: (e) => driveLeader(c, Number($('.drive-panel', e.target.parentNode).value)) }, 'Drive leader'))
      : '';
    const i = included().indexOf(c);
    const rmse = i >= 0 && st.collapse ? fmt(st.collapse.dataset_rmse[i]) : '–';
    return h('tr', { dataset: { curve: String(c.id) } },
      h('td', {}, h('span', { class: 'swatch', dataset: { colour: String(c.colour) } })),
      h('td', { class: 'label' }, c.label),
      h('td', {}, String(c.std.length)),
      h('td', {}, fmt(c.std[0])),
      h('td', {}, fmt(c.std[c.std.length - 1])),
      h('td', {}, shift), h('td', {}, fixed), h('td', {}, use), h('td', {}, rmse),
      h('td', {}, drive),
      h('td', {}, h('button', { class: 'remove-curve', title: 'Remove', onclick: () => { st.curves = st.curves.filter((x) => x !== c); if (c.platoon) drawLane(); busy(() => recollapse()); } }, '×')));
  });
  $('.curves-table tbody', box).replaceChildren(...rows);
  const fit = st.collapse?.fit;
  $('.collapse-facts', box).replaceChildren(
    fit ? h('span', { class: 'fit' }, `merged fit (Figure 4b): ${fmt(fit.a, 4)}·exp(−x/${fmt(fit.x0, 4)}) + ${fmt(fit.y0, 4)} m/s, R² ${fmt(fit.r_squared)}, RMSE ${fmt(fit.rmse)} m/s over ${fit.n} points`)
      : h('span', { class: 'bad' }, st.collapseError ? `no merged fit: ${st.collapseError}` : 'no curve included'),
    st.reference ? h('span', { class: 'ref-on' }, ' · the model panels use this fit as their field reference') : '');
  $('.use-reference', box).disabled = !fit;
  $('.use-reference', box).textContent = st.reference ? 'Paper fit as field reference' : 'Use as field reference';
  drawCurves();
}

function drawCurves() {
  const box = $('.ngsim-curves', st.el);
  if (box.hidden) return;
  const cv3 = $('.fig3', box);
  const cv4 = $('.fig4', box);
  const all = st.curves.map((c) => ({ label: c.short ?? c.label, mean: Array.from(c.std), colour: c.colour }));
  if (!all.length) {
    // Nothing measured yet (e.g. an experiment file picked, columns not chosen): blank plots, no error.
    for (const cv of [cv3, cv4]) cv.getContext('2d').clearRect(0, 0, cv.width, cv.height);
    for (const key of ['fig3', 'fig4']) {
      st.charts[key]?.free();
      st.charts[key] = null;
    }
    return;
  }
  try {
    const chart = draw((w) => w.drawStd(cv3, all, { scale: sizeCanvas(cv3), title: 'Std of speed per platoon (Figure 3)', reference: 'none' }));
    st.charts.fig3?.free();
    st.charts.fig3 = chart;
    const inc = included();
    const fit = st.collapse?.fit;
    const shifted = inc.map((c) => ({
      label: `${c.short ?? c.label} (Δ ${fmt(c.shift, 3)})`,
      mean: Array.from(c.std),
      cars: Array.from(c.std, (_, k) => k + 1 + c.shift),
      colour: c.colour,
    }));
    if (shifted.length) {
      const chart4 = draw((w) => w.drawStd(cv4, shifted, {
        scale: sizeCanvas(cv4),
        title: 'Shifted onto one curve, merged fit (Figure 4)',
        reference: fit ? { label: 'merged fit', a: fit.a, x0: fit.x0, y0: fit.y0 } : 'none',
      }));
      st.charts.fig4?.free();
      st.charts.fig4 = chart4;
    } else {
      cv4.getContext('2d').clearRect(0, 0, cv4.width, cv4.height);
    }
    box.dataset.draws = String(Number(box.dataset.draws ?? 0) + 1);
  } catch (e) {
    showError(`Could not draw the std curves: ${e.message}`);
  }
}

function applyReference() {
  const c = st.collapse;
  if (!c) {
    st.reference = false;
    st.api.setFieldReference(null);
    return;
  }
  const n = included().length;
  st.api.setFieldReference({
    std: c.reference,
    curve: { a: c.fit.a, x0: c.fit.x0, y0: c.fit.y0 },
    label: `your data (${n} curve${n > 1 ? 's' : ''}, merged fit)`,
  });
}

function toggleReference() {
  st.reference = !st.reference && !!st.collapse;
  if (st.reference) applyReference();
  else st.api.setFieldReference(null);
  renderCurves();
}

function driveLeader(c, panel) {
  if (!Number.isInteger(panel)) {
    showError('Add a model panel first: there is no panel to drive.');
    return;
  }
  try {
    const p = st.api.replayLeader(panel, { t: c.leaderTrace.t, v: c.leaderTrace.v });
    const { dt, speeds } = p.scenario.perturbation;
    showNote(`Panel #${p.number}'s leader now replays the measured leader of ${c.label} (${fmt(speeds.length * dt, 3)} s, mean ${fmt(speeds.reduce((a, b) => a + b, 0) / speeds.length * KMH)} km/h) from t = ${fmt(p.scenario.perturbation.start)} s; std window ${fmt(p.scenario.window[0])}–${fmt(p.scenario.window[1])} s.`);
  } catch (e) {
    showError(`Could not drive panel #${panel}: ${e.message}`);
  }
}

// ------------------------------------------------------------------------------------------
// Experiment CSV: a time column and one speed column per car (platoon order)

async function pickExperiment(file) {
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

function renderExperiment() {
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

async function addExperiment(x, timeIndex, names, unit) {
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

// ------------------------------------------------------------------------------------------
// Building the section

function build(root) {
  const fileInput = h('input', { type: 'file', class: 'ngsim-input', 'aria-label': 'NGSIM file' });
  fileInput.addEventListener('change', () => {
    const f = fileInput.files?.[0];
    fileInput.value = '';
    if (f) loadFile(f);
  });
  const expInput = h('input', { type: 'file', class: 'experiment-input', accept: '.csv,.txt,.tsv,text/csv,text/plain', 'aria-label': 'experiment CSV' });
  expInput.addEventListener('change', () => {
    const f = expInput.files?.[0];
    expInput.value = '';
    if (f) pickExperiment(f);
  });
  const drop = h('div', { class: 'ngsim-drop', tabindex: '0' },
    h('strong', {}, 'Drop an NGSIM trajectory file here'),
    ' (the original text files or the data-portal CSV, any size; the format is read from the content), or ',
    h('label', { class: 'file' }, 'choose a file…', fileInput),
    h('span', { class: 'sample' }, ' or ',
      h('button', { class: 'try-sample', onclick: trySample }, 'Try the sample file'),
      h('label', { title: 'Model of the simulated sample (the paper\'s parameters)' }, ' of ',
        h('select', { class: 'sample-model', 'aria-label': 'sample model' },
          draw((w) => w.models()).map((m) => option(m.id, m.name, m.id === DEFAULT_MODEL)))),
      h('label', { title: 'Seed of the simulated sample' }, ' seed ', h('input', { type: 'number', class: 'sample-seed', value: '1', min: '0', step: '1' })),
      ' ', h('a', { class: 'sample-download', hidden: true }, '')));
  for (const type of ['dragenter', 'dragover']) {
    drop.addEventListener(type, (e) => {
      e.preventDefault();
      drop.classList.add('drag');
    });
  }
  drop.addEventListener('dragleave', () => drop.classList.remove('drag'));
  drop.addEventListener('drop', (e) => {
    e.preventDefault();
    drop.classList.remove('drag');
    const f = e.dataTransfer?.files?.[0];
    if (f) loadFile(f);
  });
  // A file dropped anywhere else on the page is taken as an NGSIM file too (instead of the
  // browser navigating away to it).
  document.addEventListener('dragover', (e) => { if (e.dataTransfer?.types?.includes('Files')) e.preventDefault(); });
  document.addEventListener('drop', (e) => {
    if (e.defaultPrevented) return;
    const f = e.dataTransfer?.files?.[0];
    if (!f) return;
    e.preventDefault();
    loadFile(f);
  });

  const laneCanvas = h('canvas', { class: 'lane-canvas', 'aria-label': 'Time–space diagram of the lane, coloured by speed' });
  laneCanvas.addEventListener('mousemove', laneHover);
  laneCanvas.addEventListener('mouseleave', () => { $('.lane-readout', st.el).textContent = ''; });
  laneCanvas.addEventListener('click', laneClick);
  const png = (cls, name) => h('button', { class: 'png', title: 'Save this plot as PNG', onclick: () => savePng($(`.${cls}`, st.el), name) }, 'PNG');

  root.replaceChildren(
    h('h2', { id: 'ngsim-title' }, 'NGSIM field data: oscillation growth in your own trajectories'),
    drop,
    h('p', { class: 'sample-info note' }),
    h('div', { class: 'ngsim-progress progress', hidden: true },
      h('progress', { max: 1, value: 0 }), h('span', { class: 'progress-text' }),
      h('button', { class: 'ngsim-cancel cancel', onclick: cancelLoad }, 'Cancel')),
    h('div', { class: 'ngsim-error message error', role: 'alert', hidden: true }),
    h('div', { class: 'ngsim-note message info', role: 'status', hidden: true }),
    h('div', { class: 'ngsim-files', hidden: true }),
    h('div', { class: 'ngsim-summary', hidden: true }),
    h('div', { class: 'ngsim-lane', hidden: true },
      h('h3', {}, 'Time–space diagram of the lane'),
      h('div', { class: 'lane-controls' }),
      h('figure', { class: 'plot' }, laneCanvas,
        h('figcaption', {}, h('span', { class: 'caption' }, 'Local_Y against time, coloured by speed; lane changers and short stays in blue, the leaders of the platoons taken in their curves\' colours (Figure 2)'),
          h('span', { class: 'readout lane-readout' }), png('lane-canvas', 'ngsim-lane.png'))),
      h('div', { class: 'ngsim-candidates' })),
    h('div', { class: 'ngsim-curves', hidden: true },
      h('h3', {}, 'Platoons and experiments: std of speed, collapse (Figures 3 and 4)'),
      h('table', { class: 'curves-table' },
        h('thead', {}, h('tr', {}, ['', 'curve', 'cars', ['car 1 std', 'm/s'], ['last std', 'm/s'], ['shift Δ', 'cars: car k is plotted at k + Δ'], ['fixed', 'ticked: the shift is kept; unticked: fitted'], ['use', 'include in the collapse'], ['RMSE', 'against the merged fit, m/s'], 'leader', ''].map((c) => h('th', Array.isArray(c) ? { title: c[1] } : {}, Array.isArray(c) ? c[0] : c)))),
        h('tbody')),
      h('div', { class: 'collapse-row' },
        h('button', { class: 'auto-shift', title: 'Fit every shift again (the first curve stays at 0)', onclick: () => { included().forEach((c, i) => { c.fixed = i === 0; if (i === 0) c.shift = 0; }); busy(() => recollapse()); } }, 'Automatic shifts'),
        h('button', { class: 'use-reference', onclick: toggleReference }, 'Use as field reference'),
        h('label', { class: 'file' }, 'Add an experiment CSV…', expInput),
        h('span', { class: 'collapse-facts' })),
      h('div', { class: 'ngsim-experiment', hidden: true }),
      h('div', { class: 'curve-plots' },
        h('figure', { class: 'plot' }, h('canvas', { class: 'fig3', 'aria-label': 'Std of speed per platoon' }),
          h('figcaption', {}, h('span', { class: 'caption' }, 'Each platoon\'s per-vehicle std of speed over its time on the section'), h('span', { class: 'readout fig3-readout' }), png('fig3', 'ngsim-std.png'))),
        h('figure', { class: 'plot' }, h('canvas', { class: 'fig4', 'aria-label': 'Shifted std curves with the merged fit' }),
          h('figcaption', {}, h('span', { class: 'caption' }, 'Curves moved along the car axis onto one curve; exponential fit of the merged data'), h('span', { class: 'readout fig4-readout' }), png('fig4', 'ngsim-collapse.png'))))),
  );
  // Shown before any curve, so experiment data can be merged without NGSIM too.
  const expOnly = h('p', { class: 'note exp-only' }, 'Experiment data (a time column and one speed column per car): ',
    h('label', { class: 'file' }, 'add an experiment CSV…', (() => {
      const input = h('input', { type: 'file', accept: '.csv,.txt,.tsv,text/csv,text/plain', 'aria-label': 'experiment CSV (without NGSIM)' });
      input.addEventListener('change', () => {
        const f = input.files?.[0];
        input.value = '';
        if (f) {
          $('.ngsim-curves', st.el).hidden = false;
          pickExperiment(f);
        }
      });
      return input;
    })()));
  root.insertBefore(expOnly, $('.ngsim-progress', root));
  for (const [cls, key] of [['fig3', 'fig3'], ['fig4', 'fig4']]) {
    const canvas = $(`.${cls}`, root);
    canvas.addEventListener('mousemove', (e) => {
      const at = canvasPoint(st.charts[key], canvas, e);
      $(`.${cls}-readout`, root).textContent = at ? `car ${fmt(at[0], 3)}, ${fmt(at[1], 3)} m/s` : '';
    });
  }
  let resizeTimer;
  new ResizeObserver(() => {
    clearTimeout(resizeTimer);
    resizeTimer = setTimeout(() => { drawLane(); drawCurves(); }, 150);
  }).observe(root);
}

function savePng(canvas, name) {
  canvas.toBlob((blob) => blob && download(blob, name), 'image/png');
}

/** What the page tests and the benchmark read and do. */
const testApi = {
  idle: () => new Promise((resolve) => {
    const check = () => (st.busy === 0 && st.worker.busy === 0 ? resolve() : setTimeout(check, 20));
    setTimeout(check, 0);
  }),
  files: () => st.files.map((f) => ({ id: f.id, name: f.name, summary: f.summary, timing: f.timing, kept: f.kept?.summary ?? null, view: f.view ? { period: f.view.period, lane: f.view.lane, vehicles: f.view.vehicles.length, samples: f.view.data.t.length, candidates: f.view.candidates.length } : null })),
  curves: () => st.curves.map((c) => ({ label: c.label, kind: c.kind, std: Array.from(c.std), shift: c.shift, fixed: c.fixed, include: c.include })),
  collapse: () => st.collapse,
  sampleFile: () => st.sample?.file ?? null,
  laneHighlights: () => { const f = activeFile(); return f?.view ? laneHighlights(f, f.view) : []; },
  /** Resolves once the NGSIM worker has loaded (the page then works offline). */
  workerReady: () => st.worker.ready.then(() => true),
  timings: () => ({ ...st.timings }),
  tune: (t) => { st.tuning = Object.fromEntries(Object.entries(t).filter(([, v]) => v !== undefined)); },
  addCandidate: (i) => {
    const f = activeFile();
    return busy(() => addPlatoon(f, { leader: f.view.candidates[i].chain[0].lane_vehicle }));
  },
  addLeader: (vehicleId) => {
    const f = activeFile();
    const i = f.view.vehicles.findIndex((v) => v.vehicle_id === vehicleId);
    return busy(() => addPlatoon(f, { leader: i }));
  },
  laneChartPixel: (t, y) => Array.from(st.charts.lane.toPixel(t, y)),
  bench: (megabytes, chunk) => st.worker.request('ngsim-bench', { megabytes, chunk }).then((r) => r.result),
  memory: () => st.worker.request('ngsim-memory').then((r) => r.bytes),
  /** Makes the NGSIM worker panic on purpose (worker.js's crash self-test). */
  crashTest: (text) => st.worker.request('crash-test', { message: text }).catch((e) => e.message),
};

/** Builds the NGSIM section in `#ngsim`. `api`: {module (the compiled WebAssembly.Module),
 *  draw(f) (calls f with the page's wasm instance), panels() ([{number, name}]),
 *  setFieldReference({std, curve, label} | null), replayLeader(number, {t, v}) (the measured leader's times, s, and speeds, m/s)}.
 *  Returns the hooks the lab calls back ({referenceReplaced()}), or null without `#ngsim`. */
export function initNgsim(api) {
  const root = document.getElementById('ngsim');
  if (!root) return null;
  st.api = api;
  st.el = root;
  st.platoonOptions = api.draw((w) => w.platoonDefaults());
  LABELS = api.draw((w) => w.ngsimLabels());
  DEFAULT_MODEL = api.draw((w) => w.parsePanelState('{}')).spec.model;
  root.dataset.busy = '0';
  st.worker = new WorkerClient(api.module, {
    name: 'the NGSIM worker',
    // A load yields between chunks and stops at this message (www/ngsim-worker.js).
    stop: (id) => ({ type: 'ngsim-cancel', target: id }),
    onCrash: (message) => {
      // The worker's memory is gone: every file must be loaded again.
      for (const f of st.files) { f.kept = null; f.view = null; }
      renderSummary();
      renderLane();
      showError(`${message}; it was restarted — load the files again.`);
    },
  });
  build(root);
  if (window.platoonLab) window.platoonLab.ngsim = testApi;
  else window.platoonLab = { ngsim: testApi };
  return {
    /** The lab's field reference was reset, loaded or restored elsewhere: the merged fit is no
     *  longer it. */
    referenceReplaced() {
      if (!st.reference) return;
      st.reference = false;
      renderCurves();
    },
  };
}
