// The time–space diagram's zoom in headless Chromium: the redraw of a
// 95-car, 1500 s panel (the paper's scenario, trajectories every 1 s) at each wheel step and
// each drag step, and the detail re-run of a 300 s window at the model's step in the engine
// worker (message round trip included).
//
//   node zoom-bench.mjs [MODEL] [STEPS]
//
// Prints JSON: the redraw times' median and 90th percentile (ms) over STEPS wheel zooms in and
// out and STEPS drag steps, and the re-run times of five 300 s windows (ms), with their median.
import { startLab } from './harness.mjs';

const model = process.argv[2] ?? '2d-idm';
const steps = Number(process.argv[3] ?? 40);
const q = (xs, f) => [...xs].sort((a, b) => a - b)[Math.min(xs.length - 1, Math.floor(xs.length * f))];

const lab = await startLab();
try {
  const state = { version: 1, panels: [{ spec: { model, params: {} }, seed: 1, seeds: 1 }] };
  const { page } = await lab.open(`#lab=${encodeURIComponent(JSON.stringify(state))}`);
  await page.waitForFunction(() => window.platoonLab && document.getElementById('status')?.dataset.state !== 'loading', null, { timeout: 30000 });
  await page.evaluate(() => window.platoonLab.idle());
  await page.waitForFunction(() => Number(document.querySelector('.panel')?.dataset.draws) >= 1, null, { timeout: 60000 });
  const canvas = page.locator('.panel canvas[data-plot="traj"]');
  await canvas.scrollIntoViewIfNeeded();
  const box = await canvas.boundingBox();
  const cx = box.x + box.width * 0.45;
  const cy = box.y + box.height * 0.5;
  const frames = () => page.evaluate(() => new Promise((r) => { requestAnimationFrame(() => requestAnimationFrame(r)); }));
  await page.evaluate(() => { window.platoonLab.timings.zoomMs = []; });
  await page.mouse.move(cx, cy);
  for (let i = 0; i < steps; i += 1) {
    await page.mouse.wheel(0, i < steps / 2 ? -100 : 100);
    await frames();
  }
  await page.mouse.wheel(0, -500);
  await frames();
  for (let i = 0; i < steps; i += 1) {
    await page.mouse.move(cx + (i % 2 ? 0 : 10), cy);
    if (i === 0) await page.mouse.down();
    await frames();
  }
  await page.mouse.up();
  const redraw = await page.evaluate(() => window.platoonLab.timings.zoomMs.slice());
  // the re-run of 300 s windows at the model's step, in the worker
  const rerun = await page.evaluate(async (m) => {
    const out = [];
    const p = window.platoonLab.state().panels[0];
    for (const a of [100, 400, 700, 1000, 1200]) {
      const t0 = performance.now();
      const r = await window.platoonLab.zoomRerun({ spec: p.spec, scenario: p.scenario, seed: p.seed, seeds: 1 }, [a, a + 300]);
      out.push({ window: [a, a + 300], ms: performance.now() - t0, samples: r.t.length, cars: r.cars, interval: r.interval });
    }
    void m;
    return out;
  }, model);
  console.log(JSON.stringify({
    model,
    cars: 95,
    redraws: redraw.length,
    redraw_median_ms: q(redraw, 0.5),
    redraw_p90_ms: q(redraw, 0.9),
    rerun_300s: rerun,
    rerun_median_ms: q(rerun.map((r) => r.ms), 0.5),
  }, null, 1));
} finally {
  await lab.close();
}
