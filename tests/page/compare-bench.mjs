// The paired comparison in the page: the four calibrated stochastic models (README's Table 1)
// on 40 common seeds of the paper's platoon, timed from Compare panels to the report (the
// status line's own time), repeated ROUNDS times; the same runs natively:
//   platoon-lab compare --run ... --first-seed 11 --threads 2   (docs/BENCHMARKS.md)
//   node compare-bench.mjs [ROUNDS] [SEEDS]      (after ./lab build)
import { startLab } from './harness.mjs';

const rounds = Number(process.argv[2] ?? 3);
const seeds = Number(process.argv[3] ?? 40);
const runs = [
  ['2d-idm', { t1: 0.467, t2: 1.212, p: 0.0164 }],
  ['sdam', { beta: 0.003, sigma: 0.135, delta: 4.19 }],
  ['kkw', { pa: 0.0034, pc: 0.168, pd: 0.0215 }],
  ['insensitive', { kappa: 0.851, lambda: 0.397, xi: 0.484 }],
];
const lab = await startLab();
try {
  const state = {
    version: 1, sharedAxes: true, reference: null,
    panels: runs.map(([model, params]) => ({ spec: { model, params }, scenario: {}, seed: 1, seeds: 2 })),
  };
  const { page, context } = await lab.open(`#lab=${encodeURIComponent(JSON.stringify(state))}`);
  await page.waitForFunction(() => window.platoonLab && document.getElementById('status')?.dataset.state === 'ready', null, { timeout: 120000 });
  await page.evaluate(() => window.platoonLab.idle());
  const workers = await page.evaluate(() => window.platoonLab.workers());
  await page.fill('#compare-seeds', String(seeds));
  await page.fill('#compare-seed', '11');
  const times = [];
  for (let i = 0; i < rounds; i += 1) {
    await page.click('#compare-run');
    await page.waitForFunction(() => ['done', 'error', 'cancelled'].includes(document.getElementById('compare-status')?.dataset.state ?? ''),
      null, { timeout: 600000, polling: 100 });
    const text = await page.textContent('#compare-status');
    const m = text.match(/in ([\d.]+) s/);
    if (!m) throw new Error(text);
    times.push(Number(m[1]));
  }
  const pairs = await page.$$eval('#compare .compare-pairs tbody tr', (rs) => rs.map((r) => [...r.cells].map((c) => c.textContent)));
  times.sort((a, b) => a - b);
  console.log(JSON.stringify({ workers, seeds, rounds, seconds: times, median: times[Math.floor(times.length / 2)], pairs }));
  await context.close();
} finally {
  await lab.close();
}
