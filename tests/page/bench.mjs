// `./lab bench`: the engine benchmark in headless Chromium (same workload and loop as the
// native `platoon-lab bench`, run in the page's worker), side by side with the native numbers,
// then page timings, the size of the optimised .wasm and the peers (bench-peers.mjs).
//
//   node bench.mjs NATIVE_BINARY [ROUNDS] [SECONDS_PER_MODEL_AND_ROUND] [MODELS] [--engine-only]
//        [--no-peers] [--peers-repeats N] [--write] [--command "WHAT WAS RUN"]
//
// Native and browser measurements alternate, model by model, for ROUNDS rounds, and each side
// keeps its fastest: on a shared machine whose speed changes from one second to the next, a
// native run in a fast phase against a browser run in a slow one would otherwise make the
// ratio. Natively two copies of the run loop are measured (src/sim/isa.rs): the baseline
// (PLATOON_LAB_INSTRUCTIONS=baseline), which the browser's ratio is taken against — the same
// instructions wasm's simd128 has — and the one the CLI dispatches to for the model (x86-64-v3
// on a CPU with AVX2; x86-64-v4 on one with AVX-512 for the IDM, OVM and FVDM).
//
// The report (with the host's CPU, the date, the commit and the load average at the start and
// the end) goes to artifacts/bench.json; with --write (what `./lab bench` passes) also into
// docs/BENCHMARKS.md and the README's speed tables, between their markers (bench-report.mjs).
import { execFileSync } from 'node:child_process';
import { readFileSync, statSync, writeFileSync } from 'node:fs';
import { cpus, loadavg } from 'node:os';
import { gzipSync } from 'node:zlib';
import { join } from 'node:path';
import { ARTIFACTS, ROOT, startLab } from './harness.mjs';
import { runPeers } from './bench-peers.mjs';
import { writeBenchDocs } from './bench-report.mjs';

const positional = [];
const flags = new Map();
for (let i = 2; i < process.argv.length; i += 1) {
  const a = process.argv[i];
  if (['--peers-repeats', '--command'].includes(a)) flags.set(a, process.argv[(i += 1)]);
  else if (a.startsWith('--')) flags.set(a, true);
  else positional.push(a);
}
const nativeBinary = positional[0];
const rounds = Number(positional[1] || 6);
const seconds = Number(positional[2] || 0.3);
const MODELS = (positional[3] || 'ovm,fvdm,idm,newell,2d-idm,sdam,kkw,insensitive').split(',');
const engineOnly = flags.has('--engine-only');
const peersRepeats = Number(flags.get('--peers-repeats') ?? 3);
if (!(rounds >= 1 && seconds > 0 && peersRepeats >= 1)) {
  throw new Error(`rounds ${positional[1]}, seconds ${positional[2]}, --peers-repeats ${peersRepeats}: each above 0 (rounds and repeats at least 1)`);
}
const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
const nativeBench = (model, baseline) => {
  const env = { ...process.env };
  if (baseline) env.PLATOON_LAB_INSTRUCTIONS = 'baseline';
  else delete env.PLATOON_LAB_INSTRUCTIONS;
  const out = JSON.parse(execFileSync(nativeBinary, ['bench', '--json', '--seconds', String(seconds), '--models', model], { env }));
  return out.results[0];
};

/** The host: the CPU's model name, its CPUs, and the run-loop copies the CLI runs on it (each
 *  copy forced in turn: the CLI falls back to the widest when the CPU lacks the one named). */
function host() {
  const info = readFileSync('/proc/cpuinfo', 'utf8');
  const cpu = /^model name\s*:\s*(.*)$/m.exec(info)?.[1]?.trim() || cpus()[0]?.model || 'unknown CPU';
  const instructions = !nativeBinary ? ['– (no native binary)'] : ['baseline', 'x86-64-v3', 'x86-64-v4'].filter((name) => {
    const out = JSON.parse(execFileSync(nativeBinary, ['bench', '--json', '--seconds', '0.001', '--models', 'newell'],
      { env: { ...process.env, PLATOON_LAB_INSTRUCTIONS: name }, encoding: 'utf8' }));
    return out.instructions === name;
  });
  return { cpu, cpus: cpus().length, instructions };
}

function commit() {
  try {
    const head = execFileSync('git', ['rev-parse', '--short', 'HEAD'], { cwd: ROOT, encoding: 'utf8' }).trim();
    const dirty = execFileSync('git', ['status', '--porcelain'], { cwd: ROOT, encoding: 'utf8' }).trim();
    return dirty ? `${head} + changes` : head;
  } catch {
    return 'unknown (not a git checkout)';
  }
}

const startLoad = loadavg();
const started = new Date();
const lab = await startLab();
/** @type {import('./bench-report.mjs').Report} */
const report = {
  engine: [], page: {}, wasm: { bytes: 0, gzip_bytes: 0 }, host: host(),
  date: `${started.toISOString().slice(0, 16).replace('T', ' ')} UTC`, commit: commit(),
  load: { start: startLoad, end: startLoad }, command: String(flags.get('--command') ?? `node bench.mjs ${process.argv.slice(2).join(' ')}`),
  rounds, seconds, peers: null,
};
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

if (flags.has('--no-peers') || engineOnly || !nativeBinary) {
  report.peers_skipped = flags.has('--no-peers') ? 'BENCH_PEERS=0' : engineOnly ? '--engine-only' : 'no native binary';
} else {
  console.log(`\npeers, the paper's 95-car IDM platoon (${peersRepeats} run(s) each, medians):`);
  try {
    report.peers = runPeers(nativeBinary, peersRepeats);
  } catch (e) { // the engine's and the page's figures are still written, with the reason
    report.peers_skipped = `failed: ${String(e.message).slice(0, 200)}`;
    console.log(`peers ${report.peers_skipped}`);
  }
}
if (report.peers) {
  console.log(`platoon-lab ${(report.peers.lab.per_s / 1e6).toFixed(2)} M/s (${report.peers.lab.what})`);
  for (const p of report.peers.rows) {
    console.log(`${p.name.padEnd(60)} ${p.per_s === null ? p.status : `${(p.per_s / 1e6).toFixed(3)} M/s, platoon-lab ${(report.peers.lab.per_s / p.per_s).toFixed(1)}x`}`);
  }
}
report.load.end = loadavg();
console.log(`\n${report.host.cpu}, ${report.host.cpus} CPUs (${report.host.instructions.join(', ')}); ${report.date}; commit ${report.commit}; load average ${startLoad.map((x) => x.toFixed(2)).join(' ')} at the start, ${report.load.end.map((x) => x.toFixed(2)).join(' ')} at the end`);
writeFileSync(join(ARTIFACTS, 'bench.json'), `${JSON.stringify(report, null, 2)}\n`);
console.log(`(written to artifacts/bench.json)`);
if (flags.has('--write')) {
  for (const f of writeBenchDocs(report, ROOT)) console.log(`(written to ${f.slice(ROOT.length + 1)})`);
}
