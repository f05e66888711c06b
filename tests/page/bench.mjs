// `./lab bench`: the engine benchmark in headless Chromium (same workload and loop as the
// native `platoon-lab bench`, run in the page's worker), side by side with the native numbers,
// then page timings and the size of the optimised .wasm.
//
//   node bench.mjs NATIVE_BINARY [ROUNDS] [SECONDS_PER_MODEL_AND_ROUND] [MODELS] [--engine-only]
//
// Native and browser measurements alternate, model by model, for ROUNDS rounds, and each side
// keeps its fastest: on a shared machine whose speed changes from one second to the next, a
// native run in a fast phase against a browser run in a slow one would otherwise make the
// ratio. Natively two copies of the run loop are measured (src/sim/isa.rs): the baseline
// (PLATOON_LAB_INSTRUCTIONS=baseline), which the browser's ratio is taken against — the same
// instructions wasm's simd128 has — and the one the CLI dispatches to for the model (x86-64-v3
// on a CPU with AVX2; x86-64-v4 on one with AVX-512 for the IDM, OVM and FVDM).
import { execFileSync } from 'node:child_process';
import { readFileSync, statSync, writeFileSync } from 'node:fs';
import { gzipSync } from 'node:zlib';
import { join } from 'node:path';
import { ARTIFACTS, ROOT, startLab } from './harness.mjs';

const nativeBinary = process.argv[2];
const rounds = Number(process.argv[3] ?? 6);
const seconds = Number(process.argv[4] ?? 0.3);
const MODELS = (process.argv[5] || 'ovm,fvdm,idm,newell,2d-idm,sdam,kkw,insensitive').split(',');
const engineOnly = process.argv.includes('--engine-only');
const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
const nativeBench = (model, baseline) => {
  const env = { ...process.env };
  if (baseline) env.PLATOON_LAB_INSTRUCTIONS = 'baseline';
  else delete env.PLATOON_LAB_INSTRUCTIONS;
  const out = JSON.parse(execFileSync(nativeBinary, ['bench', '--json', '--seconds', String(seconds), '--models', model], { env }));
  return out.results[0];
};

const lab = await startLab();
const report = { engine: [], page: {}, wasm: {} };
try {
  // Engine: one worker, the page otherwise idle.
  {
    const { page, context } = await lab.open();
    await page.waitForFunction(() => document.getElementById('status')?.dataset.state === 'ready');
    await page.evaluate(() => window.platoonLab.idle());
    const best = new Map(MODELS.map((m) => [m, { native: 0, dispatched: 0, instructions: null, wasm: 0, wasmMedians: [] }]));
    for (let round = 0; round < rounds; round += 1) {
      for (const model of MODELS) {
        const b = best.get(model);
        if (nativeBinary) {
          b.native = Math.max(b.native, nativeBench(model, true).vehicle_updates_per_s);
          const d = nativeBench(model, false);
          b.dispatched = Math.max(b.dispatched, d.vehicle_updates_per_s);
          b.instructions = d.instructions;
        }
        const [w] = await page.evaluate(([m, s]) => window.platoonLab.bench([m], s), [model, seconds]);
        b.wasm = Math.max(b.wasm, w.vehicle_updates_per_s);
        b.wasmMedians.push(w.median_vehicle_updates_per_s);
      }
    }
    for (const [model, b] of best) {
      report.engine.push({
        model,
        native_per_s: nativeBinary ? b.native : null,
        native_dispatched_per_s: nativeBinary ? b.dispatched : null,
        native_dispatched_instructions: b.instructions,
        wasm_per_s: b.wasm,
        wasm_median_per_s: median(b.wasmMedians),
        ratio: nativeBinary ? b.wasm / b.native : null,
      });
    }
    await context.close();
  }

  if (!engineOnly) await pageTimings(lab, report);
  const wasmFile = join(ROOT, 'www/pkg/platoon_lab_bg.wasm');
  const bytes = readFileSync(wasmFile);
  report.wasm = { bytes: statSync(wasmFile).size, gzip_bytes: gzipSync(bytes, { level: 9 }).length };
} finally {
  await lab.close();
}

/** Default plots visible after navigation (5 fresh loads, median); one panel's re-run and
 *  redraw after a parameter change; the paper comparison. */
async function pageTimings(lab, report) {
  const first = [];
  for (let i = 0; i < 5; i += 1) {
    const { page, context } = await lab.open();
    await page.waitForFunction(() => window.platoonLab?.timings.firstPlots !== null, null, { timeout: 20000 });
    first.push(await page.evaluate(() => window.platoonLab.timings.firstPlots));
    await context.close();
  }
  report.page.default_plots_ms = { median: median(first), all: first };

  // One panel re-run and redraw after a parameter change; then the paper comparison.
  {
    const { page, context } = await lab.open('', { viewport: { width: 1440, height: 900 } });
    await page.waitForFunction(() => document.getElementById('status')?.dataset.state === 'ready');
    await page.evaluate(() => window.platoonLab.idle());
    await page.click('.panel details.settings summary');
    const rerun = [];
    for (const p of [0.02, 0.025, 0.015, 0.03, 0.012]) {
      rerun.push(await page.evaluate((value) => new Promise((resolve) => {
        const panel = document.querySelector('.panel');
        const input = panel.querySelector('.field[data-param="p"] input');
        const draws = panel.dataset.draws;
        const t0 = performance.now();
        new MutationObserver((_, obs) => {
          if (panel.dataset.draws !== draws) {
            obs.disconnect();
            resolve(performance.now() - t0);
          }
        }).observe(panel, { attributes: true, attributeFilter: ['data-draws'] });
        input.value = String(value);
        input.dispatchEvent(new Event('change'));
      }), p));
    }
    report.page.rerun_one_panel_ms = { median: median(rerun), all: rerun, what: '2D-IDM, 95 cars, 1500 s, 5 seeds' };
    const comparison = [];
    for (let i = 0; i < 3; i += 1) {
      const t0 = Date.now();
      await page.click(i % 2 ? '#figure7' : '#paper');
      await page.evaluate(() => window.platoonLab.idle());
      if (i % 2 === 0) comparison.push(Date.now() - t0);
    }
    report.page.paper_comparison_20_seeds_ms = { median: median(comparison), all: comparison, what: '2D-IDM, SDAM, KKW, Insensitive: 20 seeds each, run and drawn' };
    await context.close();
  }
}

const m = (v) => (v === null ? '   –   ' : `${(v / 1e6).toFixed(1).padStart(7)}`);
console.log(`model        native baseline M/s   native dispatched M/s (copy)   wasm M/s   wasm/native baseline   (fastest of ${rounds} alternating rounds of ${seconds} s each)`);
for (const r of report.engine) {
  const copy = (r.native_dispatched_instructions ?? '–').padEnd(10);
  console.log(`${r.model.padEnd(12)} ${m(r.native_per_s)}               ${m(r.native_dispatched_per_s)} ${copy}          ${m(r.wasm_per_s)}    ${r.ratio === null ? '–' : r.ratio.toFixed(2)}`);
}
console.log();
if (!engineOnly) {
  console.log(`default plots visible after navigation: ${report.page.default_plots_ms.median.toFixed(0)} ms (median of 5)`);
  console.log(`one panel re-run + redraw after a parameter change: ${report.page.rerun_one_panel_ms.median.toFixed(0)} ms (median of 5)`);
  console.log(`paper comparison, 4 models x 20 seeds, run + drawn: ${report.page.paper_comparison_20_seeds_ms.median.toFixed(0)} ms`);
}
console.log(`optimised .wasm: ${report.wasm.bytes} bytes, ${report.wasm.gzip_bytes} bytes gzipped`);
writeFileSync(join(ARTIFACTS, 'bench.json'), `${JSON.stringify(report, null, 2)}\n`);
console.log(`(written to artifacts/bench.json)`);
