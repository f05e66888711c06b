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
import { $, exportCanvasPng, exportCanvasSvg, filePicker, fmt, h, openOnEnter, pngButton, svgButton } from './dom.js';
import { WorkerClient } from './worker-client.js';
import { activeFile, busy, canvasPoint, draw, option, showError, st } from './ngsim-state.js';
import { addPlatoon, drawCurves, drawLane, included, laneClick, laneHighlights, laneHover, recollapse, renderCurves, renderLane, toggleReference } from './ngsim-views.js';
import { cancelLoad, loadFile, renderSummary, trySample } from './ngsim-import.js';
import { drawLeader, pickExperiment } from './ngsim-experiment.js';
import { exportNgsimCsv, ngsimState, restoreNgsim } from './ngsim-save.js';

function build(root) {
  const picker = filePicker({
    text: 'choose a file…', name: 'choose a file… (an NGSIM trajectory file)', inputClass: 'ngsim-input', onfiles: ([f]) => loadFile(f),
  });
  const expPicker = filePicker({
    text: 'Add experiment CSV files…', name: 'Add experiment CSV files', title: 'One CSV with a speed column per car, or one CSV per vehicle (pick several)',
    inputClass: 'experiment-input', accept: '.csv,.txt,.tsv,text/csv,text/plain', multiple: true,
    onfiles: (files) => pickExperiment(files),
  });
  const drop = h('div', { class: 'ngsim-drop', tabindex: '0', role: 'group', 'aria-label': 'NGSIM file: drop a file here, or press Enter to choose one' },
    h('strong', {}, 'Drop an NGSIM trajectory file here'),
    ' (the original text files or the data-portal CSV, any size; the format is read from the content), or ',
    picker.el,
    h('span', { class: 'sample' }, ' or ',
      h('button', { class: 'try-sample', onclick: trySample }, 'Try the sample file'),
      h('label', { title: 'Model of the simulated sample (the paper\'s parameters)' }, ' of ',
        h('select', { class: 'sample-model', 'aria-label': 'sample model' },
          draw((w) => w.models()).map((m) => option(m.id, m.name, m.id === st.defaultModel)))),
      h('label', { title: 'Seed of the simulated sample' }, ' seed ', h('input', { type: 'number', class: 'sample-seed', value: '1', min: '0', step: '1' })),
      ' ', h('a', { class: 'sample-download', hidden: true }, '')));
  for (const type of ['dragenter', 'dragover']) {
    drop.addEventListener(type, (e) => {
      e.preventDefault();
      drop.classList.add('drag');
    });
  }
  openOnEnter(drop, picker.open);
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
  const redraws = { 'lane-canvas': drawLane, fig3: drawCurves, fig4: drawCurves };
  // The PNG and SVG buttons of a plot: `stem` names the files (stem.png, stem.svg).
  const png = (cls, stem, what) => [
    pngButton(what, () => exportCanvasPng($(`.${cls}`, st.el), `${stem}.png`, redraws[cls])),
    svgButton(what, () => {
      try {
        exportCanvasSvg($(`.${cls}`, st.el), `${stem}.svg`, redraws[cls]);
      } catch (e) {
        showError(`Could not save ${what} as SVG: ${e.message}`);
      }
    }),
  ];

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
          h('span', { class: 'readout lane-readout' }), png('lane-canvas', 'ngsim-lane', 'the NGSIM lane diagram'))),
      h('div', { class: 'ngsim-candidates' })),
    h('div', { class: 'ngsim-curves', hidden: true },
      h('h3', {}, 'Platoons and experiments: std of speed, collapse (Figures 3 and 4)'),
      h('table', { class: 'curves-table' },
        h('thead', {}, h('tr', {}, ['', 'curve', 'cars', ['car 1 std', 'm/s'], ['last std', 'm/s'], ['shift Δ', 'cars: car k is plotted at k + Δ'], ['fixed', 'ticked: the shift is kept; unticked: fitted'], ['use', 'include in the collapse'], ['RMSE', 'against the merged fit, m/s'], 'leader', ''].map((c) => h('th', Array.isArray(c) ? { title: c[1] } : {}, Array.isArray(c) ? c[0] : c)))),
        h('tbody')),
      h('div', { class: 'collapse-row' },
        h('button', { class: 'auto-shift', title: 'Fit every shift again (the first curve stays at 0)', onclick: () => { included().forEach((c, i) => { c.fixed = i === 0; if (i === 0) c.shift = 0; }); busy(() => recollapse()); } }, 'Automatic shifts'),
        h('button', { class: 'use-reference', onclick: toggleReference }, 'Use as field reference'),
        expPicker.el,
        h('button', { class: 'csv-measured', title: 'Every curve\'s std of speed per car, with its file, period, lane, leader and vehicles', onclick: () => exportNgsimCsv('measured') }, 'CSV: std curves'),
        h('button', { class: 'csv-collapse', title: 'Each included curve at car k + Δ with the merged fit there (Figure 4)', onclick: () => exportNgsimCsv('collapse') }, 'CSV: collapse'),
        h('span', { class: 'collapse-facts' })),
      h('div', { class: 'ngsim-experiment', hidden: true }),
      h('div', { class: 'curve-plots' },
        h('figure', { class: 'plot' }, h('canvas', { class: 'fig3', 'aria-label': 'Std of speed per platoon' }),
          h('figcaption', {}, h('span', { class: 'caption' }, 'Each platoon\'s per-vehicle std of speed over its time on the section'), h('span', { class: 'readout fig3-readout' }), png('fig3', 'ngsim-std', 'the platoons\' std curves (Figure 3)'))),
        h('figure', { class: 'plot' }, h('canvas', { class: 'fig4', 'aria-label': 'Shifted std curves with the merged fit' }),
          h('figcaption', {}, h('span', { class: 'caption' }, 'Curves moved along the car axis onto one curve; exponential fit of the merged data'), h('span', { class: 'readout fig4-readout' }), png('fig4', 'ngsim-collapse', 'the collapse (Figure 4)'))))),
  );
  // Shown before any curve, so experiment data can be merged without NGSIM too.
  const expOnly = h('p', { class: 'note exp-only' }, 'Experiment data (one CSV with a speed column per car, or one CSV per vehicle; the columns are detected): ',
    filePicker({
      text: 'add experiment CSV files…', name: 'Add experiment CSV files (without NGSIM)', accept: '.csv,.txt,.tsv,text/csv,text/plain', multiple: true,
      onfiles: (files) => {
        $('.ngsim-curves', st.el).hidden = false;
        pickExperiment(files);
      },
    }).el);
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
    resizeTimer = setTimeout(() => { drawLane(); drawCurves(); drawLeader(); }, 150);
  }).observe(root);
}

/** What the page tests and the benchmark read and do. */
const testApi = {
  idle: () => new Promise((resolve) => {
    const check = () => (st.busy === 0 && st.worker.busy === 0 ? resolve() : setTimeout(check, 20));
    setTimeout(check, 0);
  }),
  files: () => st.files.map((f) => ({ id: f.id, name: f.name, summary: f.summary, timing: f.timing, kept: f.kept?.summary ?? null, view: f.view ? { period: f.view.period, lane: f.view.lane, vehicles: f.view.vehicles.length, samples: f.view.data.t.length, candidates: f.view.candidates.length } : null })),
  curves: () => st.curves.map((c) => ({ label: c.label, kind: c.kind, std: Array.from(c.std), shift: c.shift, fixed: c.fixed, include: c.include, platoon: c.platoon ?? null, source: c.source ?? null })),
  /** The experiment import being set up: roles, car order, the last result's window and curve. */
  experiment: () => { const x = st.experiment; return x && { files: x.files.map((f) => ({ name: f.file.name, headerless: f.guess.headerless, columns: f.columns })), order: x.order, error: x.error, result: x.result && { window: x.result.window, window_source: x.result.window_source, steady: x.result.steady, notes: x.result.notes, curve: x.result.curve, resampled: x.result.resampled } }; },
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
  /** Canvas pixel of (t s, v km/h) on the leader's speed plot (Figure 5b). */
  leaderPixel: (t, v) => Array.from(st.charts.leader.toPixel(t, v)),
  bench: (megabytes, chunk) => st.worker.request('ngsim-bench', { megabytes, chunk }).then((r) => r.result),
  memory: () => st.worker.request('ngsim-memory').then((r) => r.bytes),
  /** Makes the NGSIM worker panic on purpose (worker.js's crash self-test). */
  crashTest: (text) => st.worker.request('crash-test', { message: text }).catch((e) => e.message),
};

/** Builds the NGSIM section in `#ngsim`. `api`: {module (the compiled WebAssembly.Module),
 *  draw(f) (calls f with the page's wasm instance), panels() ([{number, name}]),
 *  setFieldReference({std, curve, label} | null), replayLeader(number, {t, v}) (the measured leader's times, s, and speeds, m/s),
 *  saved() (the section changed: the lab saves its state)}.
 *  Returns the hooks the lab calls back ({referenceReplaced(), state(), restore(saved)}), or null without `#ngsim`. */
export function initNgsim(api) {
  const root = document.getElementById('ngsim');
  if (!root) return null;
  st.api = api;
  st.el = root;
  st.platoonOptions = api.draw((w) => w.platoonDefaults());
  st.defaultOptions = structuredClone(st.platoonOptions);
  st.labels = api.draw((w) => w.ngsimLabels());
  st.defaultModel = api.draw((w) => w.parsePanelState('{}')).spec.model;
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
    /** The section as a saved lab holds it (www/ngsim-save.js), or undefined when empty. */
    state: ngsimState,
    /** Puts a saved section back (checked by the core); resolves when drawn. */
    restore: restoreNgsim,
  };
}

