// Opening labs and references: a saved JSON file or a `#lab=` link (read by the core, long ones
// in a worker), the paper's experiments (src/sim/paper.rs), a field reference from a CSV file
// or from the NGSIM section, and a measured leader replayed in a panel.
import { $ } from './dom.js';
import { approve, ctx, keepInHistory, lab, LINK_IN_WORKER, message, newPanel, panelConfig, parseState, safe, saveState } from './context.js';
import { buildScenarioForm, changed, replacePanels, runPanel } from './panels.js';

/** Makes `ref` ({std: m/s per car, car 1 first; curve?: {a, x0, y0}; label}) the field
 *  reference of Table 1 and the std plots, or the paper's fit again with `null`; re-runs the
 *  panels. The NGSIM section's merged data come in here, a loaded CSV through loadReference. */
export function setFieldReference(ref) {
  try {
    lab.reference = ref ? safe((w) => w.checkReference({ label: String(ref.label).slice(0, 60), std: Array.from(ref.std), curve: ref.curve ?? null })) : null;
  } catch (e) {
    message(`The field reference was not used: ${e.message}`);
    return;
  }
  showReference({ byNgsim: true });
  saveState();
  for (const p of lab.panels) runPanel(p);
}

/** Drives panel `number`'s leader with a measured speed series (`t` in s, `v` in m/s) from
 *  the start of its std window, as the core sets it up (replayScenario: resampled, the window
 *  stretched for the disturbance to reach the last car). Returns the panel; throws when the
 *  core refuses. */
export function replayLeader(number, { t, v }) {
  const p = lab.panels.find((q) => q.number === number);
  if (!p) throw new Error(`there is no panel #${number}`);
  const next = structuredClone(panelConfig(p));
  next.scenario = safe((w) => w.replayScenario(next.scenario, Float64Array.from(t), Float64Array.from(v)));
  safe((w) => w.checkPanel(next));
  p.scenario = next.scenario;
  buildScenarioForm(p);
  changed(p);
  return p;
}

/** Opens a saved lab (Open JSON): the size is checked before the file is read, the text by
 *  the core; a refusal names the field and the lab shown stays. */
export async function importState(file) {
  try {
    safe((w) => w.checkBytes(file.name, file.size));
    // Read and checked in an engine worker: a multi-megabyte file must not block the page.
    const state = await ctx.engine.parseState(file);
    await applyState(state, `The lab in ${file.name}`, { push: true });
  } catch (e) {
    message(`${file.name}: ${e.message}`);
  }
}

/** Replaces the lab with a state the core has checked, once the budget allows running it all
 *  (and the user agreed to long work); `push`: keep the lab shown as a history entry first.
 *  Resolves false when nothing changed. */
export async function applyState(state, what, { push = false } = {}) {
  // (the budget is the runs': a panel's saved sections — calibration, map, growth, view — are
  // left out of the check)
  const configs = state.panels.map(({ spec, scenario, seed, seeds }) => ({ spec, scenario, seed, seeds, ...(state.reference ? { reference: state.reference.std } : {}) }));
  if (!(await approve(what, configs, []))) return false;
  // Opening a file keeps the lab it replaces in the history (Back brings it back).
  if (push) keepInHistory();
  lab.sharedAxes = state.sharedAxes;
  $('#shared-axes').checked = lab.sharedAxes;
  lab.reference = state.reference;
  showReference();
  await replacePanels(state.panels);
  // The NGSIM section's work, when the state holds some (after showReference, which tells the
  // section its fit is no longer the reference: the saved section says whether it is).
  if (state.ngsim) await ctx.ngsimHooks?.restore(state.ngsim);
  saveState();
  return true;
}

/** Load CSV: a field std curve from a `car,std` file (the core's reader: the size is checked
 *  before reading, binary data refused on its first line, every refusal with file:line). */
export async function loadReference(file) {
  try {
    safe((w) => w.checkBytes(file.name, file.size));
    lab.reference = await ctx.engine.readReference(file); // in a worker, as Open JSON
  } catch (e) {
    message(e.message.startsWith(file.name) ? e.message : `${file.name}: ${e.message}`);
    return;
  }
  showReference();
  saveState();
  for (const p of lab.panels) runPanel(p);
}

/** Shows the field reference in the header (Table 1 names it in the core's words when its rows
 *  are scored again, overlay.js); unless the NGSIM section set it, tells that section its merged
 *  fit is no longer the reference. */
export function showReference({ byNgsim = false } = {}) {
  if (!byNgsim) ctx.ngsimHooks?.referenceReplaced();
  $('#reference-name').textContent = lab.reference ? `${lab.reference.label} (${lab.reference.std.length} cars)` : 'paper fit';
  $('#reference-reset').hidden = !lab.reference;
}

/** Replaces the panels with `partials` completed and checked by the core. */
export async function loadPanels(what, partials) {
  try {
    const configs = partials.map(newPanel);
    const withRef = configs.map((c) => (lab.reference ? { ...c, reference: lab.reference.std } : c));
    if (!(await approve(what, withRef, []))) return;
    keepInHistory();
    await replacePanels(configs);
  } catch (e) {
    message(`${what}: ${e.message}`);
  }
}

/** Runs one of the paper's experiments (src/sim/paper.rs, through paperExperiments): its
 *  models' presets on its scenario, the paper's seeds each, the cars a new panel traces for its
 *  N (the core's default_trace_cars: 10, 50, 95 of 95 cars; Figure 8's follower of 2). */
export function paperExperiment(id) {
  const { seeds, experiments } = ctx.paper;
  const x = experiments.find((e) => e.id === id);
  const { trace_cars: _, ...scenario } = x.scenario;
  return loadPanels(x.title, x.models.map((m) => ({
    spec: safe((w) => w.preset(m)),
    seeds,
    scenario: structuredClone(scenario),
  })));
}

/** Opens the lab of a `#lab=` link. Refused (the message names the field) or declined, the
 *  lab shown stays and so does its own hash in the address bar; at start-up the default
 *  scenario is shown instead. Resolves true when the link's lab is shown. */
export async function restoreFromHash({ atStart = false, hash = location.hash } = {}) {
  const m = hash.match(/^#lab=(.*)$/s);
  if (!m) return false;
  const instead = atStart ? 'showing the default scenario' : 'the lab shown is unchanged';
  try {
    // The link's length is checked before it is decoded (decoding only shortens it).
    safe((w) => w.checkBytes('the link', m[1].length));
    // A long link is decoded and read in an engine worker, so that it cannot block the page.
    const state = m[1].length > LINK_IN_WORKER ? await ctx.engine.parseState(m[1], true) : parseState(decodeURIComponent(m[1]));
    if (await applyState(state, "The link's lab")) return true;
    message(`The link's lab was not run; ${instead}.`, 'info');
  } catch (e) {
    message(`The link's lab state was refused: ${e.message}; ${instead}.`);
  }
  if (!atStart) history.replaceState(null, '', ctx.shownHash);
  return false;
}
