// Identifiability of a finished calibration in a panel's Calibrate section: after
// the fit (and its re-check), the core profiles each free parameter (src/calib/profile.rs
// through src/web/profile.rs: a ProfileRun asks for batches of candidates and is told their
// values); the candidates are scored on the engine's workers like a calibration's generations.
// Shown: a verdict badge beside each fitted value, with the core's advice, and one profile
// plot per parameter drawn by the core (src/plot/profile.rs), exported like every plot. The
// profile is part of the saved result (`result.profile`, checked by src/lab_state/calib.rs).
// www/calib.js calls profileCalibration() after the re-check and drawProfile() where it draws.
import { $, exportCanvasPng, exportCanvasSvg, fmt, h, pngButton, svgButton } from './dom.js';
import { CancelledError } from './engine.js';
import { ctx, defaults, drawInto, num, numberOf, sectionError, select, value } from './calib-form.js';

// the section's styles (badges, the verdicts' table, the plots side by side), this file's own
if (!document.querySelector('link[data-for="calib-profile"]')) {
  document.head.append(h('link', { rel: 'stylesheet', href: new URL('./calib-profile.css', import.meta.url).href, dataset: { for: 'calib-profile' } }));
}

let profileDefaultsCache = null;
/** The core's profile defaults and words (points, modes, verdicts). */
function profileDefaults() {
  if (!profileDefaultsCache) profileDefaultsCache = ctx.draw((w) => w.profileDefaults());
  return profileDefaultsCache;
}

/** The "profile points" and mode fields in the Calibrate section (added once per build; set
 *  from `saved`, a saved profile's options, when they are new). */
function ensureFields(p, saved) {
  const box = p.cal?.box;
  const actions = box && $('.calib-actions', box);
  if (!actions || $('.calib-profile-opts', box)) return;
  const d = profileDefaults();
  const opts = h('div', { class: 'calib-opts calib-profile-opts' },
    num(p, 'profile_points', 'profile points', d.points, { min: 0, step: 1, title: 'Values per free parameter across its bounds at which the fit is profiled after it finishes (0: no profile)' }),
    select(p, 'profile_mode', 'profile mode', d.modes, d.mode, 'Profile: at each value the other parameters are re-optimised by a short local search; slice: they stay at the best set'));
  actions.before(opts);
  if (saved) {
    $('[data-key="profile_points"]', box).value = String(saved.points);
    $('[data-key="profile_mode"]', box).value = saved.mode;
  }
}

/** The profile options of the form (the core checks them). */
function options(p) {
  ensureFields(p);
  return { points: numberOf(p, 'profile_points'), mode: value(p, 'profile_mode') };
}

/** The best set(s) the profile starts from: one per search (per follower, from the report). */
function bestSets(live, run) {
  const names = live.space.map((s) => s.name);
  const score = live.bestScore;
  if (live.follower) {
    const report = ctx.draw(() => run.report());
    return (report?.followers ?? []).map((f) => ({ values: names.map((n) => f.params[n]), value: f.value }));
  }
  return [{
    values: live.best.params.map(([, v]) => v),
    value: live.best.value,
    ...(score ? { rmse_sd: score.rmse_sd, rmse_per_seed_mean: score.rmse_per_seed_mean } : {}),
  }];
}

/** A batch's candidates scored on the workers: std curve, each candidate's seeds in shares
 *  (runCandidateSeeds, scored here by scoreSeedParts, bit for bit one worker's evaluation);
 *  trajectories, one job per worker with its share of the candidates. */
async function evaluateBatch(engine, owner, problem, candidates) {
  const list = candidates.map((x) => Array.from(x));
  if (problem.objective.kind !== 'trajectory') {
    const shares = engine.size > 1 ? Math.max(2, Math.ceil((4 * engine.size) / list.length)) : 1;
    return Promise.all(list.map((x) => scoreSeeds(engine, owner, problem, x, shares)));
  }
  const jobs = Math.min(list.length, engine.size);
  const parts = Array.from({ length: jobs }, (_, k) => list.filter((_, i) => i % jobs === k));
  const done = await Promise.all(parts.map((part) => engine.evaluate(owner, problem, part)));
  return list.map((_, i) => done[i % jobs][Math.floor(i / jobs)]);
}

async function scoreSeeds(engine, owner, problem, x, shares) {
  const k = problem.objective.seeds;
  const n = Math.max(1, Math.min(shares, k));
  const bounds = Array.from({ length: n + 1 }, (_, i) => Math.round((i * k) / n));
  const done = await Promise.all(bounds.slice(1).map((to, i) => engine.runSeeds(owner, problem, x, bounds[i], to)));
  const refused = done.find((d) => d.evaluation);
  if (refused) return refused.evaluation;
  return ctx.draw((w) => w.scoreSeedParts(problem, done.map((d) => d.part)));
}

/** Profiles the finished calibration `live` of `request` (its CalibrationRun `run` still
 *  open): batches of points on the workers until every point is scored; the section's Cancel
 *  stops it and keeps the points finished. Sets `live.profile` ({options, status, report,
 *  seconds}; none when the points are 0). A refusal is shown at the section. */
export async function profileCalibration(p, request, live, run) {
  const c = p.cal;
  const opts = options(p);
  let prof;
  try {
    prof = ctx.draw((w) => w.profileNew(request, bestSets(live, run), opts));
  } catch (e) {
    sectionError(p, 'calib', `profile points: ${e.message}`);
    return;
  }
  if (!prof) return;
  const engine = ctx.engine();
  const t0 = performance.now();
  const prog = { options: opts, status: 'running', report: prof.report(), seconds: 0 };
  live.profile = prog;
  // a few points at a time, so that they finish group by group (Cancel keeps those finished)
  // with enough candidates in a batch to keep every worker busy
  const most = Math.max(4, 2 * engine.size);
  const status = $('.calib-status', c.box);
  const bar = $('.calib-progress', c.box);
  let drawnAt = -Infinity;
  try {
    for (let batches = prof.askPoints(most); batches.length > 0; batches = prof.askPoints(most)) {
      const values = await Promise.all(batches.map(async (b) => (await evaluateBatch(engine, c.owner, b.problem, b.candidates)).map((e) => e.value)));
      prof.tell(values);
      const [done, total] = prof.progress();
      prog.seconds = (performance.now() - t0) / 1000;
      bar.value = total > 0 ? Math.min(1, done / total) : 1;
      status.textContent = `profiling: ${done} / ${total} evaluations, ${fmt(prog.seconds, 3)} s`;
      if (performance.now() - drawnAt > 500) {
        prog.report = prof.report();
        drawProfile(p, live);
        drawnAt = performance.now();
      }
    }
    prog.status = 'done';
  } catch (e) {
    if (e instanceof CancelledError) prog.status = 'cancelled';
    else {
      prog.status = 'failed';
      engine.cancel(c.owner);
      sectionError(p, 'calib', `The profile failed: ${e.message} (the points finished are kept)`);
    }
  } finally {
    prog.report = prof.report();
    prog.seconds = (performance.now() - t0) / 1000;
    prof.free();
  }
}

/** A saved profile as a link holds it: the options, verdicts, intervals, thresholds and advice,
 *  without the profiles' points (Save JSON keeps them; src/lab_state reads either). */
export function linkProfile(profile) {
  const { report, ...rest } = profile;
  const { profile: _points, follower_profiles: followers, ...summary } = report;
  const out = { ...summary };
  if (followers) out.follower_profiles = followers.map(({ profile: _p, ...f }) => f);
  return { ...rest, report: out };
}

// ------------------------------------------------------------------------------------------
// Showing a profile: badges and plots

/** The searches of a report: `[{label, id: {threshold, identifiability, profile, best_improved}, advice}]`. */
function searches(report) {
  if (report.follower_profiles) {
    return report.follower_profiles.map((f, k) => ({ label: `car ${f.car}`, key: `f${f.follower}`, id: f, advice: report.advice[k] ?? [] }));
  }
  if (!report.identifiability) return [];
  return [{ label: '', key: 's', id: report, advice: report.advice[0] ?? [] }];
}

function unitOf(model, name) {
  return defaults(model).free.find((f) => f.name === name)?.unit ?? '';
}

function badgeClass(verdict) {
  return `verdict-badge verdict-${verdict.replace(/ /g, '-')}`;
}

function metricId(r) {
  return r.request.objective.metric;
}

/** The identifiability table: each fitted value with its interval, badge and advice. */
function badges(r) {
  const prog = r.profile;
  const d = profileDefaults();
  const meaning = new Map(d.verdicts);
  const rep = prog.report;
  const points = rep.profile_evaluations;
  const state = {
    done: '', running: ' (running)', cancelled: ' (cancelled: the points finished are kept)', failed: ' (failed: the points finished are kept)',
  }[prog.status];
  const parts = [h('div', { class: 'profile-head' }, h('b', {}, 'Identifiability'),
    ` — ${prog.options.mode === 'slice' ? 'slices' : 'profiles'} of ${prog.options.points} points per parameter, `
    + `${rep.profile_budget} evaluation${rep.profile_budget === 1 ? '' : 's'} per point, ${points} / ${rep.evaluations_total} evaluations in ${fmt(prog.seconds, 3)} s${state}`)];
  for (const s of searches(rep)) {
    const t = s.id.threshold;
    parts.push(h('div', { class: 'note profile-threshold' },
      `${s.label ? `${s.label}: ` : ''}threshold Δ ${fmt(t.value, 3)} (${t.what}); level ${fmt(t.level, 4)}`));
    if (s.id.best_improved) {
      parts.push(h('div', { class: 'note profile-warning', role: 'note' },
        `The profiles found ${fmt(t.lowest, 4)}, below the best ${fmt(t.best, 4)} by more than Δ: the search had not converged (a larger budget).`));
    }
    const rows = s.id.identifiability.map((q, i) => {
      const unit = unitOf(r.model, q.name);
      const u = unit ? ` ${unit}` : '';
      const advice = s.advice[i];
      return h('tr', { dataset: { param: q.name, verdict: q.verdict } },
        h('th', { scope: 'row' }, q.name),
        h('td', { class: 'num' }, `${fmt(q.best, 4)}${u}`),
        h('td', { class: 'num' }, `${fmt(q.interval[0], 4)} to ${fmt(q.interval[1], 4)}${u}`),
        h('td', {}, h('span', { class: badgeClass(q.verdict), title: meaning.get(q.verdict) ?? '', tabindex: '0' }, q.verdict)),
        h('td', { class: 'profile-advice' }, advice ?? ''));
    });
    parts.push(h('table', { class: 'profile-table' },
      h('caption', {}, `${s.label ? `${s.label}: ` : ''}fitted values, the interval within the threshold, verdict`),
      h('thead', {}, h('tr', {}, h('th', {}, 'parameter'), h('th', {}, 'best'), h('th', {}, 'interval'), h('th', {}, 'verdict'), h('th', {}, 'what to do'))),
      h('tbody', {}, rows)));
  }
  return parts;
}

function stemOf(p, what) {
  return `platoon-lab-${p.number}-${p.spec.model}-${what}`;
}

/** The figure of one profile plot: canvas, caption, PNG and SVG buttons named for the plot. */
function profileFigure(p, key, name, caption) {
  const canvas = h('canvas', { dataset: { plot: key }, 'aria-label': caption });
  const what = `the ${name} profile plot of panel #${p.number}`;
  const file = stemOf(p, `profile-${key.replace(/^profile-/, '')}`);
  const redraw = () => drawProfile(p, p.cal.result, key);
  return h('figure', { class: 'plot plot-profile', dataset: { plot: key } }, canvas,
    h('figcaption', {}, h('span', { class: 'caption' }, caption),
      pngButton(what, () => exportCanvasPng(canvas, `${file}.png`, redraw)),
      svgButton(what, () => {
        try {
          exportCanvasSvg(canvas, `${file}.svg`, redraw);
        } catch (e) {
          sectionError(p, 'calib', `Could not save the ${name} profile plot as SVG: ${e.message}`);
        }
      })));
}

/** Shows `r`'s profile in the section (the badges under the result, a plot per parameter
 *  under the calibration's plots), or nothing when it has none; `only`, a plot key, draws
 *  that plot alone (an export). Adds the profile fields when the section has none. */
export function drawProfile(p, r, only) {
  const box = p.cal?.box;
  if (!box) return;
  ensureFields(p, r?.profile?.options);
  let table = $('.calib-profile', box);
  let plots = $('.calib-profile-plots', box);
  if (!table) {
    table = h('div', { class: 'calib-profile', role: 'region', 'aria-label': 'identifiability' });
    $('.calib-result', box)?.after(table);
    plots = h('div', { class: 'plots calib-profile-plots' });
    $('.calib-plots', box)?.after(plots);
  }
  const prog = r?.best ? r.profile : null;
  table.hidden = !prog?.report;
  plots.hidden = !prog?.report;
  if (!prog?.report) {
    table.replaceChildren();
    plots.replaceChildren();
    return;
  }
  const list = searches(prog.report);
  if (!only) table.replaceChildren(...badges(r));
  const keys = [];
  // (a link's profile has no points: its verdicts are shown, its plots are Save JSON's)
  for (const s of list) {
    (s.id.profile ?? []).forEach((pr, i) => keys.push({ key: `profile-${s.key}-${pr.name}`, s, pr, q: s.id.identifiability[i] }));
  }
  plots.hidden = keys.length === 0;
  const shown = [...plots.children].map((f) => f.dataset.plot).join('|');
  if (shown !== keys.map((k) => k.key).join('|')) {
    for (const k of keys) p.cal.charts[k.key]?.free?.();
    plots.replaceChildren(...keys.map((k) => profileFigure(p, k.key, `${k.s.label ? `${k.s.label} ` : ''}${k.pr.name}`,
      `Profile of ${k.pr.name}${k.s.label ? ` (${k.s.label})` : ''}: ${metricLabel(r)} against ${k.pr.name}; shaded the interval, dashed the threshold level, dotted the bounds, the large dot the best`)));
  }
  for (const k of keys) {
    if (only && only !== k.key) continue;
    const unit = unitOf(r.model, k.pr.name);
    drawInto(p, k.key, (w, canvas, scale) => w.drawProfile(canvas, {
      model: r.model,
      name: k.pr.name,
      measure: metricId(r),
      values: k.pr.values,
      objective: k.pr.objective,
      bounds: [k.pr.lo, k.pr.hi],
      best: [k.q.best, k.s.id.threshold.best],
      interval: k.q.interval,
      level: k.s.id.threshold.level,
    }, { scale, title: `${k.pr.name}${unit ? ` (${unit})` : ''}: ${k.q.verdict}` }));
  }
}

function metricLabel(r) {
  const d = defaults(r.model);
  const list = r.request.objective.kind === 'trajectory' ? d.trajectory.metrics : d.metrics;
  return list.find((m) => m.id === metricId(r))?.label ?? metricId(r);
}
