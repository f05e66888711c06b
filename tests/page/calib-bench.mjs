// Calibration in the page: the 2D-IDM with T1, T2 and p free against the paper's fit,
// 10 seeds, 400 evaluations, the paper's scenario, timed from Calibrate to the re-check; then a
// map (default 5 × 5, 10 seeds) with the share of time its workers were busy.
//   node calib-bench.mjs [BUDGET] [MAP_N]      (after ./lab build)
import { startLab } from './harness.mjs';

const budget = Number(process.argv[2] ?? 400);
const mapN = Number(process.argv[3] ?? 5);
const lab = await startLab();
try {
  const state = { version: 1, sharedAxes: true, reference: null, panels: [{ spec: { model: '2d-idm', params: {} }, seed: 1, seeds: 1 }] };
  const { page, context } = await lab.open(`#lab=${encodeURIComponent(JSON.stringify(state))}`);
  await page.waitForFunction(() => window.platoonLab && document.getElementById('status')?.dataset.state !== 'loading', null, { timeout: 30000 });
  await page.evaluate(() => window.platoonLab.idle());
  const workers = await page.evaluate(() => window.platoonLab.workers());
  const p = '.panel[data-panel="1"]';
  await page.locator(`${p} details[data-section="calibrate"] summary`).click();
  await page.locator(`${p} [data-key="budget"]`).fill(String(budget));
  const t0 = Date.now();
  await page.locator(`${p} button.calibrate`).click();
  await page.waitForFunction(() => ['done', 'failed'].includes(window.platoonLab.calib(0)?.result?.status), null, { timeout: 3600e3, polling: 500 });
  const wall = (Date.now() - t0) / 1000;
  const r = await page.evaluate(() => window.platoonLab.calib(0).result);
  console.log(JSON.stringify({
    calibration: {
      workers, budget, evaluations: r.evaluations, seconds: wall, best: r.best, recheck: r.recheck, status: r.status,
    },
  }));
  await page.locator(`${p} details[data-section="map"] summary`).click();
  await page.locator(`${p} select[data-key="map_y"]`).selectOption('t2');
  await page.locator(`${p} [data-key="map_x_n"]`).fill(String(mapN));
  await page.locator(`${p} [data-key="map_y_n"]`).fill(String(mapN));
  await page.locator(`${p} button.map-run`).click();
  await page.waitForFunction(() => ['done', 'failed'].includes(window.platoonLab.calib(0)?.map?.status), null, { timeout: 3600e3, polling: 500 });
  const m = await page.evaluate(() => window.platoonLab.calib(0).map);
  console.log(JSON.stringify({
    map: { workers, cells: m.cells.length, seconds: m.seconds, busy: m.busy.samples ? m.busy.busy / m.busy.samples : null, status: m.status },
  }));
  await context.close();
} finally {
  await lab.close();
}
