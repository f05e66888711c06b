// NGSIM import: a file streamed through the NGSIM worker (a summary pass, then a filtered pass
// keeping the picked location, period and lane), with progress and cancel; the simulated sample
// file; the file tabs, the summary (the core's problem labels) and the selection form.
import { $, fmt, h } from './dom.js';
import { activeFile, busy, clearError, duration, int, MB, mb, option, periodLabel, showError, showNote, st, table } from './ngsim-state.js';
import { openLane, renderLane } from './ngsim-views.js';

export function setProgress(p) {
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
export async function stream(file, fileId, filter, pass, expectedRows = null) {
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

export function cancelLoad() {
  st.loading?.stop.abort();
}

/** The message of a failed load: the problem's `file:line:column: text`. */
export function loadMessage(e, name) {
  if (e.problem?.message) return `${e.problem.message} (load refused; nothing was changed)`;
  return `${name}: ${e.message}`;
}

/** Loads a file: the summary pass; one location and period kept at once, else the user picks. */
export async function loadFile(file) {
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

export function defaultSelection(entry) {
  const s = entry.summary;
  const location = s.locations[0]?.name ?? null;
  return { location, period: s.periods.length === 1 ? 0 : null, lane: null };
}

/** The filtered pass: keep one location (and optionally one period and one lane). */
export async function keepSelection(entry, sel) {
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
    showError(reply.empty ?? `${entry.name}: the selection keeps no rows.`);
    renderLane();
    return;
  }
  const period = sel.period ?? periods[0];
  const lanes = reply.keptLanes[period] ?? [];
  await openLane(entry, period, sel.lane ?? lanes[0]);
}

export async function forgetFile(entry) {
  st.files = st.files.filter((f) => f !== entry);
  if (st.active === entry.id) st.active = st.files.at(-1)?.id ?? null;
  await st.worker.request('ngsim-forget', { fileId: entry.id }).catch(() => {});
  renderFiles();
  renderSummary();
  renderLane();
}

export async function trySample() {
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

export function renderFiles() {
  const box = $('.ngsim-files', st.el);
  box.replaceChildren(...st.files.map((f) => h('span', { class: `file-tab${f.id === st.active ? ' active' : ''}`, dataset: { file: String(f.id) } },
    h('button', { class: 'file-open', title: 'Show this file', onclick: () => { st.active = f.id; renderFiles(); renderSummary(); renderLane(); } }, f.name),
    h('button', { class: 'file-close', title: 'Forget this file (frees its memory)', onclick: () => forgetFile(f) }, '×'))));
  box.hidden = st.files.length === 0;
}

export function renderSummary() {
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
    ['file', s.file], ['format', st.labels.formats[s.format] ?? s.format], ['size', mb(s.bytes)], ['lines', int(s.lines)],
    ['rows', int(s.rows)], ['vehicles', int(s.vehicles)], ['locations', String(s.locations.length)],
    ['periods', String(s.periods.length)], ['lanes', s.lanes.join(', ')], ['time span', duration(s.time_span_s)],
  ];
  const dl = h('dl', { class: 'facts-list' }, facts.map(([k, v]) => h('div', {}, h('dt', {}, k), h('dd', { dataset: { key: k } }, v))));
  const locs = table(['location', 'rows', 'vehicles', 'lanes', 'periods', ['recorded', 'sum of the periods\' durations'], ['clock', 'epoch ms from Global_Time, or 100 ms · Frame_ID']],
    s.locations.map((l) => [l.name, int(l.rows), int(l.vehicles), l.lanes.join(', '), String(l.periods), duration(l.time_span_s), l.clock === 'frame' ? 'Frame_ID' : 'Global_Time']), 'ngsim-locations');
  const periods = table(['period', 'start', 'duration', 'rows', 'vehicles'],
    s.periods.map((p, i) => [periodLabel(s, i), p.start_utc ? p.start_utc.replace('T', ' ').replace(/\.\d+Z$|Z$/, ' UTC') : `frame ${fmt(p.start_ms / 100, 6)}`, duration(p.duration_s), int(p.rows), int(p.vehicles)]), 'ngsim-periods');
  // The kinds a summary cannot know (the core's not_checked: duplicate and conflicting rows,
  // found among kept rows) come from the keeping pass once rows are kept; until then the list
  // says they are not checked yet.
  const label = (kind) => st.labels.kinds[kind] ?? kind;
  const notChecked = s.not_checked ?? [];
  const k = f.kept?.summary;
  const rows = [...s.problems, ...(k ? k.problems.filter((p) => notChecked.includes(p.kind)) : [])];
  const problems = rows.length === 0
    ? h('p', { class: 'ok' }, notChecked.length && !k ? 'No problems found so far.' : 'No problems found.')
    : table(['problem', 'what was done', 'count', 'first lines', 'first message'],
      rows.map((p) => [label(p.kind), st.labels.actions[p.action] ?? p.action, int(p.count), p.first_lines.join(', '), p.first.message]), 'ngsim-problems');
  const unchecked = notChecked.length === 0 ? null
    : h('p', { class: 'not-checked' }, k
      ? `${notChecked.map(label).join(', ')}: checked among the ${int(k.rows_kept)} kept rows only.`
      : `Not checked yet: ${notChecked.map(label).join(', ')} (found among the rows kept; the summary keeps none).`);
  box.replaceChildren(
    h('h3', {}, 'Summary'), dl,
    h('div', { class: 'ngsim-tables' }, h('div', {}, h('h4', {}, 'Locations'), locs), h('div', {}, h('h4', {}, 'Periods (split at gaps over 60 s)'), periods)),
    h('h4', {}, 'Problems'), problems, unchecked,
    selectionForm(f));
}

export function selectionForm(f) {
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
