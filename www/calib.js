// Calibration and parameter maps in each panel. The main thread's wasm instance holds
// the core's search (src/calib through src/web/calib.rs: a CalibrationRun asks for a generation
// of candidates and is told their values) and a map's plan (SweepPlan); the candidates and the
// cells are spread over the engine's workers (www/engine.js), each evaluating with the core's
// own function. Labels, units, defaults and ranges come from the core (calibDefaults), the
// charts from src/plot; this file only wires them to the DOM. This file: the Calibrate section
// and the panel's entry points (it adds the Map section of www/calib-map.js); both use the
// shared parts of www/calib-form.js, and neither of those imports this file.
import { $, fmt, h } from './dom.js';
import { CancelledError } from './engine.js';
import {
  applicableSets, leanRequest, restoreForm, trajectoryForm, trajectoryObjective, trajectoryResult,
} from './calib-traj.js';
import {
  ctx, defaults, drawInto, exportFile, field, figure, leanScenario, num, numberOf, paramText, readNumber, referenceField, sectionError, select, setHooks, setRunning, value,
} from './calib-form.js';
import { drawMapPlot, mapSection, restoreMap, savedMap, wireMap } from './calib-map.js';
import { drawProfile, linkProfile, profileCalibration } from './calib-profile.js';
import { queueDraw } from './draws.js';

export function initCalib(hooks) {
  setHooks(hooks);
  return { attach, state, linkState, sized, sizes, cancel, discard, redraw, restore };
}

// ------------------------------------------------------------------------------------------
// The panel's sections

/** Adds the Calibrate and Map sections to panel `p` (restoring `saved`, the panel's saved
 *  `calib` state, when given). Without a saved state their contents are built when one of them
 *  is first opened: they hold two thirds of a panel's form controls, and the browser's form
 *  autofill walks every control of the page after each change (a paper comparison's four
 *  panels have 520). */
function attach(p, saved) {
  p.cal = {
    model: p.spec.model,
    owner: { kind: 'calibrate', panel: p },
    mapOwner: { kind: 'map', panel: p },
    result: null,
    map: null,
    charts: {},
    running: false,
    mapping: false,
    busy: null,
    redrawPlot: (key) => (key === 'map' ? drawMapPlot(p) : drawCalib(p)),
  };
  const box = h('div', { class: 'calib-sections' });
  p.el.querySelector('.facts').before(box);
  p.cal.box = box;
  if (saved) {
    build(p);
    restore(p, saved);
  } else {
    unbuilt(p);
  }
}

/** The two sections closed and empty until one is opened; then built, those opened open (and
 *  a summary that had the focus has it again). A click on a summary (the mouse, Enter or
 *  Space) builds them at once, before the click returns, so what is typed next lands in the
 *  built fields; the `toggle` event, which the browser sends later, builds them when a script
 *  opens a section. */
function unbuilt(p) {
  p.cal.built = false;
  const buildNow = (opening) => {
    const shells = [...p.cal.box.children];
    const open = shells.filter((e) => e.open || e.dataset.section === opening).map((e) => e.dataset.section);
    const focused = opening ?? shells.find((e) => e.contains(document.activeElement))?.dataset.section;
    build(p);
    for (const fresh of p.cal.box.children) {
      fresh.open = open.includes(fresh.dataset.section);
      if (fresh.dataset.section === focused) fresh.querySelector('summary').focus();
    }
    redraw(p);
  };
  const shell = (section, title) => {
    const summary = h('summary', {}, title);
    const d = h('details', { class: `settings ${section === 'calibrate' ? 'calib' : 'map'}`, dataset: { section } }, summary);
    summary.addEventListener('click', (e) => {
      if (p.cal.built || d.open) return;
      e.preventDefault();
      buildNow(section);
    });
    d.addEventListener('toggle', () => {
      if (d.open && !p.cal.built) buildNow(null);
    });
    return d;
  };
  p.cal.box.replaceChildren(shell('calibrate', 'Calibrate'), shell('map', 'Map'));
}

/** Builds both sections for the panel's model (again after a model change). */
function build(p) {
  p.cal.built = true;
  const d = defaults(p.spec.model);
  p.cal.model = p.spec.model;
  const kinds = d.objectives.map((o) => [o.id, o.label]);
  const calib = h('details', { class: 'settings calib', dataset: { section: 'calibrate' } },
    h('summary', {}, 'Calibrate'),
    h('p', { class: 'note calib-about' }, d.about),
    freeTable(p, d),
    h('div', { class: 'calib-opts' },
      select(p, 'calib_kind', 'fit to', kinds, kinds[0][0], 'The std-of-speed curve (Table 1) or measured trajectories (a platoon file)')),
    h('div', { class: 'calib-std' },
      h('div', { class: 'calib-opts' },
        select(p, 'objective', 'objective', d.metrics.map((m) => [m.id, m.label]), d.metric,
          'What is minimised: the error of the seed-mean std curve against the field reference'),
        select(p, 'from_car', 'cars', d.from_cars.map((c) => [String(c.id), c.label]), String(d.from_car),
          'Cars the error is taken over'),
        num(p, 'recheck_seeds', 'recheck seeds', d.recheck_seeds, { min: 1, max: d.max_seeds, step: 1, title: 'Fresh seeds the best set is re-checked on' })),
      h('p', { class: 'note calib-reference' })),
    trajectoryForm(p, d, { ...ctx, error: (q, text) => sectionError(q, 'calib', text) }, { select, num, field }),
    h('div', { class: 'calib-opts' },
      num(p, 'seeds', 'seeds K', d.seeds, { min: 1, max: d.max_seeds, step: 1, title: 'Common seeds every candidate runs on (a deterministic model runs once)' }),
      num(p, 'budget', 'evaluations', d.budget, { min: 1, max: d.max_budget, step: 1, title: 'Objective evaluations in all (each runs K seeds); per follower for one set per follower' }),
      num(p, 'search_seed', 'search seed', d.search_seed, { min: 0, step: 1, title: 'Seed of the search’s own random draws' })),
    h('div', { class: 'calib-actions' },
      h('button', { class: 'calibrate', type: 'button', onclick: () => calibrate(p) }, 'Calibrate'),
      h('button', { class: 'calib-cancel', type: 'button', disabled: true, onclick: () => ctx.engine().cancel(p.cal.owner) }, 'Cancel'),
      h('select', { class: 'calib-apply-set', hidden: true, 'aria-label': 'set to apply', title: 'Which follower’s set Apply sets' }),
      h('button', { class: 'calib-apply', type: 'button', disabled: true, title: 'Set the panel’s parameters to the best set and run it', onclick: () => apply(p) }, 'Apply'),
      h('progress', { class: 'calib-progress', max: 1, value: 0, hidden: true, 'aria-label': 'calibration progress' }),
      h('span', { class: 'calib-status', role: 'status' })),
    h('div', { class: 'calib-error', role: 'alert', hidden: true }),
    h('div', { class: 'calib-result' }),
    h('div', { class: 'calib-opts calib-view', hidden: true },
      select(p, 'conv_scale', 'objective axis', [['auto', 'automatic'], ['linear', 'linear'], ['log', 'log']], 'auto',
        'The convergence plot’s objective axis: linear, log, or (automatic) log when the best values span more than a decade')),
    h('div', { class: 'plots calib-plots', hidden: true },
      figure(p, 'conv', 'Convergence: best value and each generation’s spread'),
      figure(p, 'traces', 'The best set’s parameters between their bounds'),
      figure(p, 'best', 'The best set’s std curve over the field reference'),
      figure(p, 'gaps', 'The best set’s simulated gap over the measured gap, fit and check windows')),
    h('footer', { class: 'calib-export', hidden: true },
      h('button', { type: 'button', onclick: () => exportCalib(p, 'csv') }, 'CSV: history'),
      h('button', { type: 'button', onclick: () => exportCalib(p, 'json') }, 'JSON: result')));
  const map = mapSection(p, d);
  p.cal.box.replaceChildren(calib, map);
  $('select[data-key="calib_kind"]', calib).addEventListener('change', () => {
    freeDefaults(p);
    showKind(p);
  });
  $('select[data-key="conv_scale"]', calib).addEventListener('change', () => drawCalib(p));
  showKind(p);
  wireMap(p, map);
  showReference(p);
}

/** Shows the settings of the objective picked (std curve or trajectories). */
function showKind(p) {
  const traj = value(p, 'calib_kind') === 'trajectory';
  const d = defaults(p.spec.model);
  $('.calib-std', p.cal.box).hidden = traj;
  $('.calib-traj', p.cal.box).hidden = !traj;
  $('.calib-about', p.cal.box).textContent = traj ? d.trajectory.about_search : d.about;
}

/** The parameters free by default for the objective picked: a trajectory fit frees the
 *  model's behavioural ones (the core's trajectory_free), the std curve the core's default_free. */
function freeDefaults(p) {
  const d = defaults(p.spec.model);
  const free = value(p, 'calib_kind') === 'trajectory' ? d.trajectory_free : d.default_free;
  for (const row of p.cal.box.querySelectorAll('table.free tbody tr')) $('.free-on', row).checked = free.includes(row.dataset.param);
}

function freeTable(p, d) {
  const rows = d.free.map((f) => h('tr', { dataset: { param: f.name } },
    h('td', {}, h('label', { class: 'check', title: f.doc },
      h('input', { type: 'checkbox', class: 'free-on', checked: d.default_free.includes(f.name), 'aria-label': `${f.name} free` }), f.name)),
    h('td', {}, h('input', { type: 'number', class: 'free-lo', value: String(f.min), step: f.integer ? '1' : 'any', min: String(f.min), max: String(f.max), 'aria-label': `${f.name} lower bound` })),
    h('td', {}, h('input', { type: 'number', class: 'free-hi', value: String(f.max), step: f.integer ? '1' : 'any', min: String(f.min), max: String(f.max), 'aria-label': `${f.name} upper bound` })),
    h('td', { class: 'unit' }, f.unit)));
  return h('table', { class: 'free' },
    h('caption', {}, 'Free parameters and their bounds (the allowed range unless narrowed)'),
    h('thead', {}, h('tr', {}, h('th', {}, 'free'), h('th', {}, 'from'), h('th', {}, 'to'), h('th', {}, 'unit'))),
    h('tbody', {}, rows));
}

function showReference(p) {
  const ref = ctx.reference();
  $('.calib-reference', p.cal.box).textContent = `Reference: ${ref ? `the lab's field data "${ref.label}" (${ref.std.length} cars)` : 'the paper’s fit'}; scenario and fixed parameters: this panel’s.`;
}

// ------------------------------------------------------------------------------------------
// The request: the panel's spec and scenario with the section's settings, as the core reads them

async function calibRequest(p) {
  const typed = [];
  for (const row of p.cal.box.querySelectorAll('table.free tbody tr')) {
    if (!$('.free-on', row).checked) continue;
    const bound = (cls) => {
      const v = readNumber($(cls, row));
      return Number.isNaN(v) ? null : v;
    };
    typed.push({ name: row.dataset.param, lo: bound('.free-lo'), hi: bound('.free-hi') });
  }
  // typed in the shown units (v_max in km/h), sent in the model's: the CLI's --free
  const free = ctx.draw((w) => w.freeToModel(p.spec.model, typed));
  if (value(p, 'calib_kind') === 'trajectory') {
    return {
      spec: structuredClone(p.spec),
      free,
      objective: await trajectoryObjective(p, ctx, numberOf(p, 'seeds'), p.seed),
      budget: numberOf(p, 'budget'),
      seed: numberOf(p, 'search_seed'),
    };
  }
  return {
    spec: structuredClone(p.spec),
    free,
    objective: {
      kind: 'std-curve',
      reference: referenceField(),
      metric: value(p, 'objective'),
      from_car: numberOf(p, 'from_car'),
      seeds: numberOf(p, 'seeds'),
      seed: p.seed,
      scenario: leanScenario(p),
    },
    budget: numberOf(p, 'budget'),
    seed: numberOf(p, 'search_seed'),
    recheck_seeds: numberOf(p, 'recheck_seeds'),
  };
}

// ------------------------------------------------------------------------------------------
// Calibration: ask a generation, spread its candidates over the workers, tell the values

/** How often a running search redraws its plots, ms (drawing takes the main thread, which
 *  on a small machine shares the cores with the workers). */
const DRAW_EVERY_MS = 250;

/** Spreads a generation over the workers. Std curve: a candidate is K whole platoon runs, so
 *  each candidate's seeds go out in shares (scoreSeeds), enough of them that every worker has
 *  work when the generation is a single candidate (the polish) and a costly candidate (large
 *  p runs 3× longer) does not leave the others idle at the generation's end. Trajectories: a
 *  candidate is a few milliseconds, so one job per worker with its share of the candidates
 *  (the record is sent to each worker once per generation, and the worker keeps the problem
 *  it built for the next ones, by its key). */
async function evaluateGeneration(engine, owner, problem, candidates, trajectory) {
  const list = candidates.map((x) => Array.from(x));
  if (!trajectory) {
    const shares = engine.size > 1 ? Math.max(2, Math.ceil((4 * engine.size) / list.length)) : 1;
    return Promise.all(list.map((x) => scoreSeeds(engine, owner, problem, x, shares)));
  }
  const jobs = Math.min(list.length, engine.size);
  const parts = Array.from({ length: jobs }, (_, k) => list.filter((_, i) => i % jobs === k));
  const done = await Promise.all(parts.map((part) => engine.evaluate(owner, problem, part)));
  return list.map((_, i) => done[i % jobs][Math.floor(i / jobs)]);
}

/** Candidate `x` run on `problem`'s K seeds in at most `shares` jobs, each a contiguous share
 *  of the seeds in a worker (the core's runCandidateSeeds), in seed order. */
function runShares(engine, owner, problem, x, shares) {
  const k = problem.objective.seeds;
  const n = Math.max(1, Math.min(shares, k));
  const bounds = Array.from({ length: n + 1 }, (_, i) => Math.round((i * k) / n));
  return Promise.all(bounds.slice(1).map((to, i) => engine.runSeeds(owner, problem, x, bounds[i], to)));
}

/** A std-curve candidate `x` scored from at most `shares` jobs, each running a contiguous
 *  share of the objective's K seeds in a worker (the core's runCandidateSeeds); the shares are
 *  scored together on this thread (scoreSeedParts), bit for bit the evaluation one worker
 *  would give (tests/calib_std.rs). A candidate refused before it runs is its refusal. */
async function scoreSeeds(engine, owner, problem, x, shares) {
  const done = await runShares(engine, owner, problem, x, shares);
  const refused = done.find((d) => d.evaluation);
  if (refused) return refused.evaluation;
  return ctx.draw((w) => w.scoreSeedParts(problem, done.map((d) => d.part)));
}

/** The re-check as the section words it: no number reads as the "±" of another. */
function recheckText(rc) {
  const last = rc.first_seed + rc.seeds - 1;
  const ci = rc.rmse_ci95 ? ` (95 % bootstrap interval ${fmt(rc.rmse_ci95[0], 4)} to ${fmt(rc.rmse_ci95[1], 4)})` : '';
  const rmspe = rc.rmspe != null ? `, RMSPE ${fmt(rc.rmspe, 4)}` : '';
  const perSeed = rc.rmse_per_seed
    ? `; each seed’s own RMSE: mean ${fmt(rc.rmse_per_seed.mean, 4)}, s.d. ${fmt(rc.rmse_per_seed.sd, 3)} m/s`
    : rc.rmse_sd != null ? `; s.d. of each seed’s own RMSE ${fmt(rc.rmse_sd, 3)} m/s` : '';
  return `Re-checked on ${rc.seeds} fresh seeds (${rc.first_seed}–${last}): the seed-mean curve’s RMSE `
    + `${fmt(rc.rmse, 4)} m/s${ci}${rmspe}${perSeed}${rc.collisions ? `; ${rc.collisions} collisions` : ''}`;
}

/** The re-check of candidate `x` on `problem`'s fresh seeds, run in shares on the workers and
 *  scored by the core (the seed-mean curve's RMSE with its bootstrap interval, each seed's
 *  RMSE's mean and s.d.); undefined when a run stopped early. */
async function recheckSeeds(engine, owner, problem, x, shares) {
  const done = await runShares(engine, owner, problem, x, shares);
  if (done.some((d) => d.evaluation)) return undefined;
  return ctx.draw((w) => w.recheckSeedParts(problem, done.map((d) => d.part)));
}

/** A refusal as the section shows it: the core's message, after the request field it names
 *  (`fit_window: …`) unless the message names it already (a file's problems name file:line). */
function errorText(e) {
  if (e.problem?.message) return e.problem.message;
  const field = e.parameter;
  return field && field !== 'platoon' && !e.message.includes(field) ? `${field}: ${e.message}` : e.message;
}

async function calibrate(p) {
  const c = p.cal;
  if (c.running) return;
  sectionError(p, 'calib', null);
  c.running = true; // (reading the file takes a moment; a second click must not start twice)
  let request;
  let run;
  try {
    request = await calibRequest(p);
    run = ctx.draw((w) => new w.CalibrationRun(request));
  } catch (e) {
    c.running = false;
    sectionError(p, 'calib', errorText(e));
    return;
  }
  const trajectory = request.objective.kind === 'trajectory';
  const engine = ctx.engine();
  const space = run.space();
  const t0 = performance.now();
  const live = {
    model: request.spec.model,
    request: leanRequest(request, p),
    space,
    history: [],
    traces: { evaluations: [], values: space.map(() => []) },
    best: null,
    bestScore: null,
    bestFit: null,
    follower: null,
    report: null,
    gaps: null,
    recheck: null,
    evaluations: 0,
    budget: run.budget(),
    seconds: 0,
    status: 'running',
  };
  c.result = live;
  setRunning(p, 'calib', true);
  $('.calib-apply', c.box).disabled = true;
  let gapsAt = -1;
  const updateGaps = (force) => {
    // the best set's gaps: one simulation of each window on this thread, when the best changed
    if (!trajectory || (!force && performance.now() - gapsAt < 250)) return;
    live.gaps = run.gapSeries() ?? live.gaps;
    gapsAt = performance.now();
  };
  // The next generation goes to the workers as soon as this one is told, before the plots
  // are drawn (the workers never wait for the drawing); the plots are drawn at most every
  // DRAW_EVERY_MS while a search runs, and once at its end.
  const submit = () => {
    const candidates = run.ask();
    if (candidates.length === 0) return null;
    const job = evaluateGeneration(engine, c.owner, run.problem(), candidates, trajectory);
    job.catch(() => {}); // awaited below; a cancelled job left behind by an error is no error
    return job;
  };
  let drawnAt = -Infinity;
  try {
    for (let job = submit(); job;) {
      const evals = await job;
      const before = live.best?.value;
      run.tell(Float64Array.from(evals.map((e) => e.value)));
      const best = run.best();
      const hit = evals.find((e) => e.value === best.value);
      if (hit) {
        live.bestScore = hit.std ?? live.bestScore;
        live.bestFit = hit.fit ?? live.bestFit;
      }
      live.best = best;
      live.follower = run.follower() ?? null;
      live.history = run.history();
      live.evaluations = run.evaluations();
      live.traces.evaluations.push(live.evaluations);
      best.params.forEach(([, v], k) => live.traces.values[k].push(v));
      live.seconds = (performance.now() - t0) / 1000;
      if (best.value !== before) updateGaps(false);
      job = submit();
      progress(p, live, live.budget);
      if (!job || performance.now() - drawnAt >= DRAW_EVERY_MS) {
        queueDraw(`${p.uid}:calib`, () => drawCalib(p));
        drawnAt = performance.now();
      }
    }
    if (!trajectory) {
      $('.calib-status', c.box).textContent = `re-checking on ${request.recheck_seeds} fresh seeds…`;
      const rc = run.recheckProblem();
      if (rc) {
        live.recheck = await recheckSeeds(engine, c.owner, rc.problem, rc.candidate, engine.size) ?? null;
      }
    }
    await profileCalibration(p, request, live, run);
    live.status = 'done';
  } catch (e) {
    if (e instanceof CancelledError) live.status = 'cancelled';
    else {
      live.status = 'failed';
      engine.cancel(c.owner); // the next generation, already on the workers
      sectionError(p, 'calib', `Calibration failed: ${e.message}${live.best ? ' (the best so far is kept)' : ''}`);
    }
  } finally {
    if (trajectory && live.best) {
      try {
        const { history, ...report } = ctx.draw(() => run.report());
        live.report = report;
        updateGaps(true);
      } catch (e) {
        sectionError(p, 'calib', `The report could not be made: ${e.message}`);
      }
    }
    run.free();
    live.seconds = (performance.now() - t0) / 1000;
    c.running = false;
    setRunning(p, 'calib', false);
    $('.calib-apply', c.box).disabled = !live.best;
    if (!live.best) c.result = null;
    progress(p, live, live.budget);
    drawCalib(p);
    ctx.saved();
  }
}

function metricOf(r) {
  const d = defaults(r.model);
  const list = r.request.objective.kind === 'trajectory' ? d.trajectory.metrics : d.metrics;
  return list.find((m) => m.id === r.request.objective.metric);
}

function progress(p, r, budget) {
  const box = p.cal.box;
  $('.calib-progress', box).value = Math.min(1, r.evaluations / budget);
  const m = metricOf(r);
  const unit = m?.unit ? ` ${m.unit}` : '';
  const best = r.best ? `best ${m?.label ?? ''} ${fmt(r.best.value, 4)}${unit}` : '';
  const state = { running: 'running', done: 'done', cancelled: 'cancelled, the best so far is kept', failed: 'failed' }[r.status];
  const who = r.follower ? `, car ${r.follower[0] + 1} (follower ${r.follower[0]} of ${r.follower[1]})` : '';
  $('.calib-status', box).textContent = `${r.evaluations} / ${budget} evaluations${who}, ${fmt(r.seconds, 3)} s, ${best} (${state})`;
  const result = $('.calib-result', box);
  if (!r.best) {
    result.replaceChildren();
    return;
  }
  applyChoices(p, r);
  if (r.request.objective.kind === 'trajectory') {
    result.replaceChildren(...trajectoryResult(r, paramText));
    return;
  }
  const parts = [h('div', {}, h('b', {}, 'Best: '), paramText(r.model, r.best.params))];
  if (r.bestScore) parts.push(h('div', {}, `RMSE ${fmt(r.bestScore.rmse, 4)} m/s, RMSPE ${fmt(r.bestScore.rmspe, 4)} on the ${r.request.objective.seeds} fit seeds`));
  if (r.recheck) parts.push(h('div', { class: 'recheck' }, recheckText(r.recheck)));
  result.replaceChildren(...parts);
}

/** The Apply choice of set: one per follower (per-follower results), else hidden. */
function applyChoices(p, r) {
  const sel = $('.calib-apply-set', p.cal.box);
  const sets = applicableSets(r);
  const labels = sets.map((x) => x.label).join('|');
  if (sel.dataset.labels !== labels) {
    sel.replaceChildren(...sets.map((x, i) => h('option', { value: String(i) }, `Apply ${x.label}`)));
    sel.dataset.labels = labels;
  }
  sel.hidden = sets.length < 2;
}

function apply(p) {
  const r = p.cal.result;
  if (!r?.best) return;
  if (r.model !== p.spec.model) {
    sectionError(p, 'calib', `The result is for ${r.model}; the panel now shows ${p.spec.model}.`);
    return;
  }
  const sets = applicableSets(r);
  const pick = sets[Number($('.calib-apply-set', p.cal.box).value) || 0] ?? sets[0];
  ctx.apply(p, pick.params);
}

// ------------------------------------------------------------------------------------------
// Drawing

function drawCalib(p) {
  const r = p.cal.result;
  const box = p.cal.box;
  drawProfile(p, r);
  $('.calib-plots', box).hidden = !r?.best;
  $('.calib-view', box).hidden = !r?.best;
  $('.calib-export', box).hidden = !r?.best;
  if (!r?.best) return;
  // a link's result has no history: its numbers are shown, its plots are Save JSON's
  const plotted = Array.isArray(r.history) && r.traces;
  $('.calib-plots', box).hidden = !plotted;
  $('.calib-view', box).hidden = !plotted;
  if (!plotted) return;
  const m = metricOf(r);
  const budget = r.budget ?? r.request.budget;
  drawInto(p, 'conv', (w, canvas, scale) => w.drawConvergence(canvas, {
    measure: m.id,
    scale: value(p, 'conv_scale'),
    best: r.history.map((q) => [q.evaluations, q.best]),
    generations: r.history.map((q) => ({ evaluations: q.evaluations, min: q.generation_min, max: q.generation_max })),
  }, { scale, xRange: [0, budget], title: `${ctx.panelName(p)}: calibration` }));
  drawInto(p, 'traces', (w, canvas, scale) => w.drawTraces(canvas, {
    model: r.model,
    evaluations: r.traces.evaluations,
    params: r.space.map((s, k) => ({ name: s.name, bounds: [s.lo, s.hi], values: r.traces.values[k] })),
  }, { scale, xRange: [0, budget], title: 'Best parameters' }));
  const trajectory = r.request.objective.kind === 'trajectory';
  $('.plot-best', box).hidden = trajectory;
  $('.plot-gaps', box).hidden = !trajectory || !r.gaps;
  if (trajectory && r.gaps) {
    const g = r.gaps;
    drawInto(p, 'gaps', (w, canvas, scale) => w.drawGapFit(canvas, g, { scale, title: `${ctx.panelName(p)}: gap, measured and simulated` }));
  }
  if (!trajectory && r.bestScore?.mean) {
    const ref = ctx.reference();
    const reference = ref ? { label: `field: ${ref.label}`, std: Array.from(ref.std) } : undefined;
    drawInto(p, 'best', (w, canvas, scale) => w.drawStd(canvas, [{
      label: `best set (${r.request.objective.seeds} seeds)`, mean: r.bestScore.mean, colour: p.colour,
    }], { scale, title: 'Best std curve', ...(reference ? { reference } : {}) }));
  }
}


/** Queues the sections' plots (www/draws.js). */
function redraw(p) {
  if (!p.cal?.built) return;
  showReference(p);
  queueDraw(`${p.uid}:calib`, () => drawCalib(p));
  queueDraw(`${p.uid}:map`, () => drawMapPlot(p));
}

// ------------------------------------------------------------------------------------------
// Export and saved state

function historyCsv(r) {
  const names = r.space.map((s) => s.name);
  const lines = [['evaluations', 'best', 'generation_min', 'generation_max', 'phase', ...names.map((n) => `best_${n}`)].join(',')];
  (r.history ?? []).forEach((q, k) => {
    lines.push([q.evaluations, q.best, q.generation_min, q.generation_max, q.phase, ...names.map((_, j) => r.traces.values[j][k] ?? '')].join(','));
  });
  return `${lines.join('\n')}\n`;
}

function exportCalib(p, kind) {
  const r = p.cal.result;
  if (!r) return;
  exportFile(p, 'calibration', kind, () => historyCsv(r), () => savedCalib(r));
}

/** A result as saved: without the trajectory's gap series and record (a saved state never
 *  holds the platoon file; reopened, the numbers are shown and the file is asked for again). */
function savedCalib(r) {
  const { model, request, space, history, traces, best, bestScore, bestFit, report, recheck, evaluations, budget, seconds, status, profile } = r;
  return { model, request, space, history, traces, best, bestScore, bestFit, report, recheck, evaluations, budget, seconds, status, ...(profile ? { profile } : {}) };
}

/** The panel's `calib` state for Save JSON and the URL, or undefined when it has none. */
function state(p) {
  const c = p.cal;
  if (!c || (!c.result && !c.map)) return undefined;
  const out = {};
  if (c.result && c.result.status !== 'running') out.result = savedCalib(c.result);
  if (c.map && c.map.status !== 'running') out.map = savedMap(c.map);
  return Object.keys(out).length ? out : undefined;
}

/** A result as a link holds it: the settings and the summary, without the history and the
 *  traces (Save JSON keeps them; the core reads a result without them, src/lab_state). */
function linkCalib(r) {
  const { history, traces, profile, ...rest } = savedCalib(r);
  return profile ? { ...rest, profile: linkProfile(profile) } : rest;
}

/** A map as a link holds it: the settings and the best cell (lowest RMSE, without its mean
 *  curve), without the cells (Save JSON keeps them). */
function linkMap(m) {
  const { cells, ...rest } = savedMap(m);
  let best = m.best ?? null;
  for (const c of cells ?? []) if (c && Number.isFinite(c.rmse) && (!best || c.rmse < best.rmse)) best = c;
  return best ? { ...rest, best } : rest;
}

/** The panel's `calib` state for the address bar (settings and summaries only: a link stays
 *  under 8 kB whatever was run), or undefined when it has none. */
function linkState(p) {
  const c = p.cal;
  if (!c || (!c.result && !c.map)) return undefined;
  const out = {};
  if (c.result && c.result.status !== 'running') out.result = linkCalib(c.result);
  if (c.map && c.map.status !== 'running') out.map = linkMap(c.map);
  return Object.keys(out).length ? out : undefined;
}

/** Characters of each part of the panel's `calib` state in a link (URI-encoded JSON), worked
 *  out once per result or map: a finished one does not change. @type {WeakMap<object, number>} */
const linkChars = new WeakMap();

/** Whether the link length of every part `state(p)` holds is known. */
function sized(p) {
  const c = p.cal;
  return [c?.result, c?.map].every((live) => !live || live.status === 'running' || linkChars.has(live));
}

/** `{result?, map?}`: the link length of each part `linkState(p)` holds. */
function sizes(p) {
  const c = p.cal;
  const out = {};
  for (const [key, live, saved] of [['result', c?.result, linkCalib], ['map', c?.map, linkMap]]) {
    if (!live || live.status === 'running') continue;
    if (!linkChars.has(live)) linkChars.set(live, encodeURIComponent(JSON.stringify(saved(live))).length);
    out[key] = linkChars.get(live);
  }
  return out;
}

/** Shows a saved `calib` state (from Save JSON or a link); a part that does not fit the panel's
 *  model is dropped with a message. */
function restore(p, saved) {
  if (!saved || typeof saved !== 'object') return;
  const c = p.cal;
  const model = p.spec.model;
  if (saved.result?.model === model && saved.result.best) {
    c.result = saved.result;
    restoreSettings(p, c.result.request);
    restoreForm(p, c.result.request);
    showKind(p);
    progress(p, c.result, c.result.budget ?? c.result.request.budget);
    $('.calib-apply', c.box).disabled = false;
  }
  restoreMap(p, saved);
  redraw(p);
}

/** Puts a saved request's settings back into the Calibrate section: which parameters are free
 *  and their bounds (saved in the model's units, shown in the form's: the core's freeToShown),
 *  the objective, K, evaluations, the search seed and the re-check seeds. */
function restoreSettings(p, request) {
  if (!request) return;
  const box = p.cal.box;
  const set = (key, v) => {
    const el = $(`[data-key="${key}"]`, box);
    if (el && v !== undefined && v !== null) el.value = String(v);
  };
  const o = request.objective ?? {};
  set('calib_kind', o.kind === 'trajectory' ? 'trajectory' : 'std-curve');
  const shown = new Map(ctx.draw((w) => w.freeToShown(p.spec.model, request.free ?? [])).map((f) => [f.name, f]));
  for (const f of defaults(p.spec.model).free) {
    const row = box.querySelector(`table.free tr[data-param="${f.name}"]`);
    if (!row) continue;
    const saved = shown.get(f.name);
    $('.free-on', row).checked = Boolean(saved);
    $('.free-lo', row).value = String(saved?.lo ?? f.min);
    $('.free-hi', row).value = String(saved?.hi ?? f.max);
  }
  set('seeds', o.seeds);
  set('budget', request.budget);
  set('search_seed', request.seed);
  if (o.kind !== 'trajectory') {
    set('objective', o.metric);
    set('from_car', o.from_car);
    set('recheck_seeds', request.recheck_seeds);
  }
}

/** Stops the panel's calibration and map and frees their charts (the panel goes away). */
function discard(p) {
  if (!p.cal) return;
  const engine = ctx.engine();
  engine.cancel(p.cal.owner);
  engine.cancel(p.cal.mapOwner);
  for (const ch of Object.values(p.cal.charts)) ch?.free?.();
  p.cal.charts = {};
}

/** Stops the panel's calibration and map (the panel changes model). */
function cancel(p) {
  if (!p.cal) return;
  const engine = ctx.engine();
  engine.cancel(p.cal.owner);
  engine.cancel(p.cal.mapOwner);
  if (p.cal.model !== p.spec.model) {
    for (const ch of Object.values(p.cal.charts)) ch?.free?.();
    p.cal.charts = {};
    p.cal.result = null;
    p.cal.map = null;
    p.cal.model = p.spec.model;
    if (p.cal.built) build(p);
  }
}
