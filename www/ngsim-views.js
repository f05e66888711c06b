// NGSIM views: the lane's time–space diagram with its vehicles and candidate platoons, the
// platoons and experiment curves taken from it, their collapse onto one curve with the merged
// fit (Figures 3 and 4), that fit as the panels' field reference, and a measured leader
// replayed in a panel.
import { $, drawTarget, fmt, h, sizeCanvas } from './dom.js';
import { ngsimGrowth } from './growth.js';
import { activeFile, busy, canvasPoint, clearError, draw, int, KMH, option, periodInFile, periodLabel, shorten, showError, showNote, st, table } from './ngsim-state.js';
import { extent } from './extents.js';
import { instrument } from './instrument.js';
import { laneFieldSection, refreshLaneField } from './ngsim-field.js';

/** NGSIM's sampling interval, s (the lane diagram zooms no finer than ten of them). */
const NGSIM_DT = 0.1;

/** The lane's whole extent (s, m) as the diagram shows it unzoomed: its data's. */
function laneFull(v) {
  v.full ??= { t: extent(v.data.t), x: extent(v.data.y) };
  return v.full;
}

/** Follows lane vehicle `k` (its index on the lane; undefined: none): highlighted with the
 *  vehicle ahead of it, named by Vehicle_ID, its speed, spacing and acceleration plotted. */
function laneFollow(f, k) {
  const v = f.view;
  v.follow = k;
  // (the field is set here, not at each redraw: a redraw while the user types would undo it)
  const field = /** @type {HTMLInputElement | null} */ ($('.lane-follow-id', st.el));
  if (field) field.value = k === undefined ? '' : String(v.vehicles[k].vehicle_id);
  try {
    v.followLeader = k === undefined ? undefined : draw((w) => w.laneLeader(v.data, k));
  } catch (e) {
    v.followLeader = undefined;
    showError(`Could not find the vehicle ahead: ${e.message}`);
  }
  drawLane();
}

/** The lane vehicle's name: its Vehicle_ID (and part of a reused ID). */
function vehicleName(v, k) {
  const x = v.vehicles[k];
  return `vehicle ${x.vehicle_id}${x.part ? ` (part ${x.part + 1})` : ''}`;
}

/** The followed vehicle and its leader drawn thick on the lane diagram. */
function followHighlights(v) {
  if (v.follow === undefined) return [];
  const out = [{ vehicle: v.follow, colour: 2, label: `${vehicleName(v, v.follow)} (followed)` }];
  if (v.followLeader !== undefined) out.push({ vehicle: v.followLeader, colour: 3, label: `${vehicleName(v, v.followLeader)}, ahead of it` });
  return out;
}

/** The followed vehicle's read-out and plot (the core's drawLaneFollow over the view). */
function drawLaneFollow(f, v) {
  const readout = $('.lane-follow-readout', st.el);
  const box = $('.lane-follow-box', st.el);
  if (!readout || !box) return;
  if (v.follow === undefined) {
    readout.textContent = '';
    box.hidden = true;
    return;
  }
  const me = v.vehicles[v.follow];
  const ahead = v.followLeader === undefined ? 'no vehicle ahead of it on the lane' : `its leader: ${vehicleName(v, v.followLeader)}`;
  readout.textContent = `Following ${vehicleName(v, v.follow)} (${ahead}): mean ${fmt(me.mean_speed * KMH)} km/h, s.d. ${fmt(me.std_speed)} m/s on the lane.`;
  box.hidden = false;
  const canvas = /** @type {HTMLCanvasElement} */ ($('canvas', box));
  const scale = sizeCanvas(canvas);
  const label = vehicleName(v, v.follow);
  const leader = v.followLeader === undefined ? '' : `${vehicleName(v, v.followLeader)}, ahead`;
  const title = `${f.name}: ${label}`;
  const plot = (/** @type {any} */ opts) => draw((w) => w.drawLaneFollow(drawTarget(canvas), v.data, v.follow, label, leader, { scale, title, ...opts }));
  let chart;
  try {
    try {
      chart = plot({ xRange: v.zoom?.t });
    } catch {
      // (fewer than two of its samples in the zoomed window: its whole stay)
      chart = plot({});
    }
  } catch (e) {
    readout.textContent += ` Its plot could not be drawn: ${e.message}`;
    box.hidden = true;
    return;
  }
  st.charts.laneFollow?.free();
  st.charts.laneFollow = chart;
}

/** Makes the lane canvas an instrument (www/instrument.js): wheel, drag, shift-drag,
 *  double-click and the keys zoom and pan it; a click still takes a leader. Once. */
function laneInstrument(canvas) {
  if (canvas.dataset.zoom) return;
  const api = /** @type {any} */ (window).platoonLab;
  /** for the page tests (tests/page/zoom.test.mjs): the lane diagram's view, and its whole extent */
  if (api) api.laneZoom = () => { const v = activeFile()?.view; return v ? { view: v.zoom ?? null, full: laneFull(v) } : null; };
  const note = h('p', { class: 'lane-zoom-note note', role: 'status' }, '');
  canvas.after(note);
  instrument(canvas, {
    chart: () => st.charts.lane,
    full: () => laneFull(activeFile().view),
    saved: () => activeFile()?.view?.zoom,
    dt: () => NGSIM_DT,
    yScale: 1,
    set: (view, text) => {
      const v = activeFile()?.view;
      if (!v) return;
      v.zoom = view;
      note.textContent = text ?? '';
      drawLane();
    },
    core: (view, full, op, dt) => draw((w) => w.trajectoryView(full, view, op, dt)),
    // a click follows the vehicle (and ngsim.js's own listener takes it as a platoon leader)
    click: (e) => {
      const f = activeFile();
      const at = canvasPoint(st.charts.lane, canvas, e);
      if (!f?.view || !at) return;
      st.worker.request('ngsim-near', { fileId: f.id, at }, { quiet: true }).then(({ vehicle }) => {
        if (vehicle) laneFollow(f, f.view.vehicles.findIndex((x) => x.vehicle_id === vehicle.vehicle_id && x.part === vehicle.part));
      }, () => {});
    },
    frame: /** @type {HTMLElement} */ (canvas.parentElement),
  });
  const field = h('input', { type: 'number', min: '0', step: '1', class: 'lane-follow-id', 'aria-label': 'Follow the vehicle with this Vehicle_ID', title: 'Vehicle_ID to follow; empty: none' });
  field.addEventListener('change', () => {
    const f = activeFile();
    if (!f?.view) return;
    const id = field.value.trim();
    if (id === '') return laneFollow(f, undefined);
    const k = f.view.vehicles.findIndex((x) => x.vehicle_id === Number(id));
    if (k < 0) {
      $('.lane-follow-readout', st.el).textContent = `No vehicle ${id} on this lane.`;
      return undefined;
    }
    return laneFollow(f, k);
  });
  const plot = h('canvas', { class: 'lane-follow-plot', 'aria-label': 'Speed, spacing and acceleration of the followed vehicle against time' });
  Object.assign(plot.style, { width: '100%', height: '380px', display: 'block' });
  note.after(h('div', { class: 'lane-follow' }, h('label', {}, 'follow Vehicle_ID ', field),
    h('p', { class: 'lane-follow-readout', role: 'status', 'aria-live': 'polite' }, ''), h('div', { class: 'lane-follow-box', hidden: true }, plot)));
  canvas.setAttribute('aria-label', 'Time–space diagram of the lane, coloured by speed. Zoom: mouse wheel or + and −; pan: drag or the arrow keys; '
    + 'shift-drag zooms to a box; double-click, Escape or 0 shows the whole lane. Click a trajectory to take that vehicle as a platoon leader.');
}

export async function openLane(entry, period, lane) {
  if (lane === undefined || lane === null) return;
  let reply;
  try {
    reply = await st.worker.request('ngsim-lane', { fileId: entry.id, period, lane, options: st.platoonOptions });
  } catch (e) {
    showError(`${entry.name}: ${e.message}`);
    return;
  }
  entry.view = { period, lane, data: reply.data, vehicles: reply.vehicles, candidates: reply.candidates, shortfall: reply.shortfall };
  if (st.active === entry.id) renderLane();
}

export function renderLane() {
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
  laneFieldSection(box);
  refreshLaneField();
}

/** The selection thresholds (the paper's criteria as numbers); a change rebuilds the lane. */
export function thresholdsForm(f) {
  const o = st.platoonOptions;
  // The fields, labels and units are the core's (PlatoonOptions::FIELDS, through ngsimLabels).
  const fields = st.labels.thresholds.map(({ key, label, unit, title, whole }) => {
    const input = h('input', { type: 'number', step: 'any', min: '0', value: String(o[key]), class: `th-${key}`, title, 'aria-label': key });
    input.addEventListener('change', () => {
      const v = Number(input.value);
      if (input.value.trim() === '' || !Number.isFinite(v) || v < 0 || (whole && !Number.isInteger(v))) {
        showError(`${label} ${unit}: ${input.value} is not ${whole ? 'a whole number' : 'a number'} ≥ 0`);
        input.value = String(st.platoonOptions[key]);
        return;
      }
      st.platoonOptions = { ...st.platoonOptions, [key]: v };
      st.api.saved?.();
      busy(() => openLane(f, f.view.period, f.view.lane));
    });
    return h('label', { title }, `${label} `, input, ` ${unit}`);
  });
  const d = h('details', { class: 'thresholds', open: !!st.thresholdsOpen }, h('summary', {}, 'selection thresholds'), h('div', { class: 'th-grid' }, fields));
  d.addEventListener('toggle', () => { st.thresholdsOpen = d.open; });
  return d;
}

export function drawLane() {
  const f = activeFile();
  const v = f?.view;
  if (!v) return;
  const canvas = $('.lane-canvas', st.el);
  const scale = sizeCanvas(canvas);
  try {
    const t0 = performance.now();
    const zoomed = v.zoom ? { xRange: v.zoom.t, yRange: v.zoom.x } : {};
    const chart = draw((w) => w.drawLaneDiagram(drawTarget(canvas), v.data, {
      scale,
      ...zoomed,
      title: `${f.name}: ${periodInFile(f, v.period)}, lane ${v.lane}`,
      flaggedLabel: 'lane changers, short stays',
      highlight: [...laneHighlights(f, v), ...followHighlights(v)],
    }));
    st.timings.laneDrawMs = performance.now() - t0;
    st.charts.lane?.free();
    st.charts.lane = chart;
    canvas.dataset.draws = String(Number(canvas.dataset.draws ?? 0) + 1);
    laneInstrument(canvas);
    drawLaneFollow(f, v);
  } catch (e) {
    showError(`Could not draw the lane diagram: ${e.message}`);
  }
}

/** The leaders of the platoons taken from this lane, in their curves' colours. */
export function laneHighlights(f, v) {
  return st.curves
    .filter((c) => c.platoon && c.platoon.fileId === f.id && c.platoon.period === v.period && c.platoon.lane === v.lane)
    .map((c) => ({ vehicle: c.platoon.leaderLane, colour: c.colour, label: `leader ${c.platoon.leader} (platoon curve)` }));
}

export function laneHover(e) {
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
  st.worker.request('ngsim-near', { fileId: f.id, at }, { quiet: true }).then(({ vehicle: v }) => {
    if (!v || !readout.textContent.startsWith(where)) return;
    const flag = v.changes_lane ? ', changes lanes' : v.short ? ', short stay' : '';
    readout.textContent = `${where}: vehicle ${v.vehicle_id}${v.part ? ` (part ${v.part + 1})` : ''}, mean ${fmt(v.mean_speed * KMH)} km/h, s.d. ${fmt(v.std_speed)} m/s${flag}`;
  }, () => {}).finally(() => { st.nearPending = false; });
}

export async function laneClick(e) {
  const f = activeFile();
  const canvas = e.currentTarget;
  const at = canvasPoint(st.charts.lane, canvas, e);
  if (!f?.view || !at) return;
  await busy(() => addPlatoon(f, { at }));
}

export function renderCandidates(f) {
  const box = $('.ngsim-candidates', st.el);
  const c = f.view.candidates;
  if (c.length === 0) {
    box.replaceChildren(h('p', { class: 'note no-candidates' }, `${f.view.shortfall?.message ?? 'No platoon qualifies on this lane.'} Click a leader on the diagram instead, or lower the selection thresholds.`));
    return;
  }
  box.replaceChildren(h('h4', {}, 'Candidate platoons, ranked'), table(
    ['#', 'leader Vehicle_ID', 'cars', ['leader s.d.', 'the leader\'s std of speed, m/s'], ['growth', 'mean std of the last third minus the leader\'s, m/s'], ['forms at', `car whose std first exceeds the leader's by ${fmt(st.platoonOptions.oscillation_std_mps)} m/s`], ['score', 'growth / (leader s.d. + 0.1 m/s)'], ''],
    c.map((p, i) => [String(i + 1), String(p.chain[0].vehicle_id), String(p.std.length), `${fmt(p.leader_std)} m/s`, `${fmt(p.growth)} m/s`,
      p.formation_car ? `car ${p.formation_car}` : '–', fmt(p.score),
      h('button', { class: 'add-candidate', onclick: () => busy(() => addPlatoon(f, { leader: p.chain[0].lane_vehicle })) }, 'Add')]),
    'candidates'));
}

export async function addPlatoon(f, how) {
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
      // what a saved lab cites: the file, location, period (numbered from 1) and vehicles
      file: f.name, location: f.kept.summary.periods[p.period].location_name,
      periodNumber: f.kept.summary.periods[p.period].index_in_location + 1,
      vehicles: p.chain.filter((c) => c.car !== null).map((c) => c.vehicle_id),
      // where its leader is drawn: file, period, lane and index among the lane's vehicles
      fileId: f.id, period: p.period, lane: p.lane, leaderLane: p.chain[0].lane_vehicle,
    },
    leaderTrace: p.leaderTrace,
  });
  showNote(`Added the platoon led by vehicle ${p.chain[0].vehicle_id}: ${p.std.length} cars${excluded ? `, ${excluded} ${excluded > 1 ? 'lane changers or short stays' : 'lane changer or short stay'} left out` : ''}${p.downstream_jam_at !== null ? `; cut at chain position ${p.downstream_jam_at} (a jam from downstream)` : ''}.`);
}

export function nextColour() {
  const used = new Set(st.curves.map((c) => c.colour));
  for (let i = 0; i < 10; i += 1) if (!used.has(i)) return i;
  return st.curves.length % 10;
}

export function addCurve(c) {
  st.curves.push({ id: st.nextCurveId++, shift: 0, fixed: false, include: true, colour: nextColour(), ...c });
  if (c.platoon) drawLane();
  return recollapse();
}

export const included = () => st.curves.filter((c) => c.include);

/** Runs the collapse of the included curves: the ticked ("fixed") shifts are kept, the others
 *  fitted (the first curve is fixed at 0 when none is). */
export async function recollapse() {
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
  st.api.saved?.();
}

export function renderCurves() {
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
    const fixed = h('input', { type: 'checkbox', checked: c.fixed, class: 'fixed', title: 'Keep this shift (unticked: fitted)', 'aria-label': `keep the shift of ${c.label}`, disabled: !c.include });
    fixed.addEventListener('change', () => { c.fixed = fixed.checked; busy(() => recollapse()); });
    const use = h('input', { type: 'checkbox', checked: c.include, class: 'include', title: 'Include in the collapse and the merged fit', 'aria-label': `include ${c.label} in the collapse` });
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
    fit ? h('span', { class: 'fit' }, `merged fit (Figure 4b): y = ${draw((w) => w.expFormula(fit.a, fit.x0, fit.y0, 4))} m/s, R² ${fmt(fit.r_squared)}, RMSE ${fmt(fit.rmse)} m/s over ${fit.n} points`)
      : h('span', { class: 'bad' }, st.collapseError ? `no merged fit: ${st.collapseError}` : 'no curve included'),
    st.reference ? h('span', { class: 'ref-on' }, ' · the model panels use this fit as their field reference') : '');
  $('.use-reference', box).disabled = !fit;
  $('.use-reference', box).textContent = st.reference ? 'Paper fit as field reference' : 'Use as field reference';
  drawCurves();
}

export function drawCurves() {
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
    const chart = draw((w) => w.drawStd(drawTarget(cv3), all, { scale: sizeCanvas(cv3), title: 'Std of speed per platoon (Figure 3)', reference: 'none' }));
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
      const chart4 = draw((w) => w.drawStd(drawTarget(cv4), shifted, {
        scale: sizeCanvas(cv4),
        title: 'Shifted onto one curve, merged fit (Figure 4)',
        reference: fit ? { label: 'merged fit', a: fit.a, x0: fit.x0, y0: fit.y0 } : 'none',
      }));
      st.charts.fig4?.free();
      st.charts.fig4 = chart4;
    } else {
      cv4.getContext('2d').clearRect(0, 0, cv4.width, cv4.height);
    }
    ngsimGrowth(box, st.curves);
    box.dataset.draws = String(Number(box.dataset.draws ?? 0) + 1);
  } catch (e) {
    showError(`Could not draw the std curves: ${e.message}`);
  }
}

export function applyReference() {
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

export function toggleReference() {
  st.reference = !st.reference && !!st.collapse;
  if (st.reference) applyReference();
  else st.api.setFieldReference(null);
  renderCurves();
}

export function driveLeader(c, panel) {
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
