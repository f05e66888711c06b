// The trajectory objective of a panel's Calibrate: a platoon file (an experiment CSV:
// time, speeds leader first, a gap per follower) read by the core in an engine worker
// (readPlatoonRecord, size-checked first), the windows checked by the core (parseWindow), and
// the best set's gaps drawn by the core (drawGapFit). Labels and choices come from the core's
// calibDefaults(model).trajectory; this file only wires them to the DOM.
import { $, filePicker, fmt, h } from './dom.js';
import { detectPlatoon, readPlatoon, recordNote } from './platoon-file.js';

/** The trajectory settings of the Calibrate section (hidden until "trajectories" is picked). */
export function trajectoryForm(p, d, ctx, { select, num, field }) {
  const t = d.trajectory;
  const picker = filePicker({
    text: 'Platoon file (CSV)…', name: 'Choose the platoon file (CSV)', inputClass: 'traj-file', accept: '.csv,.txt,.tsv,text/csv,text/plain',
    onfiles: ([f]) => pickFile(p, ctx, f),
  });
  return h('div', { class: 'calib-traj', hidden: true },
    h('p', { class: 'note' }, t.about),
    picker.el,
    h('p', { class: 'note traj-file-note' }, 'No file yet: pick an experiment CSV with a time column, a speed column per car (leader first) and a gap column per follower.'),
    h('div', { class: 'calib-opts' },
      select(p, 'traj_time', 'time column', [], '', 'The time column, s'),
      field(p, 'traj_speeds', 'speed columns', '', 'Speed columns, leader first: a comma-separated list or a glob (v*)'),
      field(p, 'traj_gaps', 'gap columns', '', 'Gap columns (m, bumper to bumper), one per follower: a list or a glob'),
      field(p, 'traj_positions', 'position columns', '', 'Without gap columns: a position column per car (m)'),
      select(p, 'traj_unit', 'speed unit', t.units.map((u) => [u, u]), t.units[0], 'Unit of the speed columns'),
      field(p, 'traj_fit', 'fit window', '', 'A:B in s; empty: the whole record'),
      field(p, 'traj_check', 'check window', '', 'A:B in s, held out of the fit; empty: none'),
      select(p, 'traj_loop', 'loop', t.loops.map((c) => [c.id, c.label]), t.loop, 'Each follower behind the measured or the simulated car ahead'),
      select(p, 'traj_metric', 'objective', t.metrics.map((m) => [m.id, m.unit ? `${m.label} (${m.unit})` : m.label]), t.metric, 'What is minimised over the fit window'),
      select(p, 'traj_sets', 'parameter sets', t.sets.map((c) => [c.id, c.label]), t.sets_default, 'One set shared by the followers, or one per follower'),
    ));
}

/** A picked file: the core names its columns from its first 64 KiB (refusing a beginning that
 *  is not text); the whole file is read in a worker when the calibration starts. */
async function pickFile(p, ctx, file) {
  const note = $('.traj-file-note', p.cal.box);
  p.cal.platoon = null;
  if (!file) return;
  try {
    // every column's role by the experiment import's detector (the core's platoonRoles)
    const roles = await detectPlatoon(ctx.draw, file);
    p.cal.platoon = { file, columns: roles.columns, record: null, form: null };
    const time = $('select[data-key="traj_time"]', p.cal.box);
    time.replaceChildren(...roles.columns.map((c) => h('option', { value: c, selected: c === roles.time }, c)));
    const set = (key, list) => { $(`[data-key="${key}"]`, p.cal.box).value = list.join(','); };
    set('traj_speeds', roles.speeds);
    set('traj_gaps', roles.gaps);
    set('traj_positions', roles.positions);
    note.textContent = `${roles.note}. Check them before calibrating.`;
  } catch (e) {
    note.textContent = e.problem?.message ?? e.message;
    ctx.error(p, e.problem?.message ?? e.message);
  }
}

function text(p, key) {
  return $(`[data-key="${key}"]`, p.cal.box).value.trim();
}

/** The file-reading settings as the core reads them (PlatoonFileForm). */
function fileForm(p) {
  return {
    time_column: text(p, 'traj_time'),
    speed_columns: text(p, 'traj_speeds'),
    gap_columns: text(p, 'traj_gaps'),
    position_columns: text(p, 'traj_positions'),
    unit: text(p, 'traj_unit'),
  };
}

/** The record of the picked file with the form's columns, read by the core in a worker (again
 *  only when the file or the columns changed). Throws the core's message. */
async function record(p, ctx) {
  const pl = p.cal.platoon;
  if (!pl) {
    const saved = p.cal.result?.request?.objective?.file;
    throw new Error(saved
      ? `The trajectory objective needs its file again to re-run: pick ${saved.name} (the saved results are shown).`
      : 'Pick a platoon file first (trajectories need a measured platoon).');
  }
  const form = fileForm(p);
  const key = JSON.stringify(form);
  if (pl.record && pl.form === key) return pl.record;
  const r = await readPlatoon(ctx.engine(), pl.file, form);
  pl.record = r;
  pl.form = key;
  $('.traj-file-note', p.cal.box).textContent = recordNote(pl.file.name, r);
  return r;
}

/** The trajectory objective of the form (the core's TrajectoryObjective), with the record. */
export async function trajectoryObjective(p, ctx, seeds, seed) {
  const rec = await record(p, ctx);
  const win = (key, field) => {
    const w = ctx.draw((m) => m.parseWindow(field, text(p, key)));
    return w ? Array.from(w) : null;
  };
  return {
    kind: 'trajectory',
    record: rec,
    metric: text(p, 'traj_metric'),
    fit_window: win('traj_fit', 'fit_window'),
    check_window: win('traj_check', 'check_window'),
    loop: text(p, 'traj_loop'),
    sets: text(p, 'traj_sets'),
    seeds,
    seed,
  };
}

/** The request as saved (Save JSON, URL): the record replaced by what names its file, so a
 *  saved state never holds the file itself. */
export function leanRequest(request, p) {
  const o = request.objective;
  if (o?.kind !== 'trajectory' || !o.record) return request;
  const pl = p.cal.platoon;
  const { record, ...rest } = o;
  return {
    ...request,
    objective: {
      ...rest,
      file: { name: pl?.file?.name ?? 'platoon file', size: pl?.file?.size ?? null, samples: record.time.length, cars: record.speeds.length, columns: record.columns, form: pl ? fileForm(p) : null },
    },
  };
}

/** Puts a saved trajectory request's settings back into the form and says the file is needed
 *  to re-run. */
export function restoreForm(p, request) {
  const o = request?.objective;
  if (o?.kind !== 'trajectory') return;
  const set = (key, v) => {
    const el = $(`[data-key="${key}"]`, p.cal.box);
    if (!el || v === undefined || v === null) return;
    if (el.tagName === 'SELECT' && ![...el.options].some((x) => x.value === String(v))) el.append(h('option', { value: String(v) }, String(v)));
    el.value = String(v);
  };
  const win = (w) => (Array.isArray(w) ? `${w[0]}:${w[1]}` : '');
  set('calib_kind', 'trajectory');
  const f = o.file?.form ?? {};
  set('traj_time', f.time_column);
  set('traj_speeds', f.speed_columns);
  set('traj_gaps', f.gap_columns);
  set('traj_positions', f.position_columns);
  set('traj_unit', f.unit);
  set('traj_fit', win(o.fit_window));
  set('traj_check', win(o.check_window));
  set('traj_loop', o.loop);
  set('traj_metric', o.metric);
  set('traj_sets', o.sets);
  $('.traj-file-note', p.cal.box).textContent = `The trajectory objective needs its file again to re-run: pick ${o.file?.name ?? 'the platoon file'} (the saved results are shown).`;
}

/** The result's text: each follower's best set (per-follower) or the shared one, with the fit
 *  and check errors. */
export function trajectoryResult(r, paramText) {
  const errs = (e) => (e ? `gap RMSE ${fmt(e.gap_rmse, 4)} m, speed RMSE ${fmt(e.speed_rmse, 4)} m/s, gap RMSPE ${fmt(e.gap_rmspe, 3)}, Theil U ${fmt(e.theil_u, 3)}` : '–');
  const out = [];
  const rep = r.report;
  if (rep?.followers) {
    for (const f of rep.followers) {
      out.push(h('div', { class: 'follower' }, h('b', {}, `Car ${f.car}: `), paramText(r.model, Object.entries(f.params)),
        h('div', {}, `fit: ${errs(f.fit)}`), f.check ? h('div', {}, `check: ${errs(f.check)}`) : null));
    }
    if (rep.best.fit) {
      out.push(h('div', { class: 'recheck' }, `Whole platoon, each with its own set: fit ${errs(rep.best.fit)}`));
      if (rep.best.check) out.push(h('div', { class: 'recheck' }, `check ${errs(rep.best.check)}`));
    }
    return out;
  }
  out.push(h('div', {}, h('b', {}, 'Best: '), paramText(r.model, r.best.params)));
  const fit = rep?.best?.fit ?? r.bestFit;
  if (fit) out.push(h('div', {}, `fit window: ${errs(fit)}`));
  if (rep?.best?.check) out.push(h('div', { class: 'recheck' }, `check window: ${errs(rep.best.check)}`));
  return out;
}

/** The best set(s) per follower as [[name, value], …] lists for Apply: one for a shared set,
 *  one per car for per-follower. */
export function applicableSets(r) {
  if (r.report?.followers) return r.report.followers.map((f) => ({ label: `car ${f.car}`, params: Object.entries(f.params) }));
  return r.best ? [{ label: 'shared set', params: r.best.params }] : [];
}
