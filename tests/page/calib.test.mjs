// Page tests of the panels' Calibrate and Map sections (issue 8): small scenarios and budgets
// so the whole file takes seconds. Screenshots go to artifacts/ (look at them).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startLab, screenshotPath } from './harness.mjs';

let lab;
before(async () => {
  lab = await startLab();
});
after(async () => {
  await lab?.close();
});

const panel = (n) => `.panel[data-panel="${n}"]`;

/** A lab link with one 2D-IDM panel: `scenario` overrides the paper's, `seeds` per run. */
function link(scenario = {}, seeds = 2) {
  const state = {
    version: 1,
    sharedAxes: true,
    reference: null,
    panels: [{ spec: { model: '2d-idm', params: {} }, scenario, seed: 1, seeds }],
  };
  return `#lab=${encodeURIComponent(JSON.stringify(state))}`;
}

async function ready(page) {
  await page.waitForFunction(() => window.platoonLab && document.getElementById('status')?.dataset.state !== 'loading',
    null, { timeout: 15000 });
  await page.evaluate(() => window.platoonLab.idle());
}

async function open(page, section) {
  const d = page.locator(`${panel(1)} details[data-section="${section}"]`);
  if (!(await d.evaluate((e) => e.open))) await d.locator('summary').click();
}

async function fill(page, key, value) {
  const input = page.locator(`${panel(1)} [data-key="${key}"]`);
  await input.fill(String(value));
}

/** Fraction of a canvas' pixels that are not (near) white. */
async function ink(page, selector) {
  return page.$eval(selector, (c) => {
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] < 235 || d[i + 1] < 235 || d[i + 2] < 235) n += 1;
    return n / (c.width * c.height);
  });
}

function hashState(url) {
  return JSON.parse(decodeURIComponent(new URL(url).hash.replace(/^#lab=/, '')));
}

test('a small calibration runs to the end with progress, convergence plot and re-check, and is saved in the URL', async () => {
  const small = { n_vehicles: 20, duration: 300, window: [100, 300], trace_cars: [20] };
  const { page, context, errors, foreign } = await lab.open(link(small));
  await ready(page);
  await open(page, 'calibrate');
  // the core's defaults: 2D-IDM's T1, T2 and p free, bounds their allowed ranges
  const free = await page.$$eval(`${panel(1)} table.free tbody tr`, (rows) => rows
    .filter((r) => r.querySelector('.free-on').checked).map((r) => [r.dataset.param, r.querySelector('.free-lo').value, r.querySelector('.free-hi').value]));
  assert.deepEqual(free, [['t1', '0', '10'], ['t2', '0', '10'], ['p', '0', '1']]);
  await fill(page, 'budget', 30);
  await fill(page, 'recheck_seeds', 3);
  await page.locator(`${panel(1)} button.calibrate`).click();
  await page.waitForFunction(() => window.platoonLab.calib(0)?.result?.status === 'done', null, { timeout: 60000 });
  const r = await page.evaluate(() => window.platoonLab.calib(0).result);
  assert.ok(r.evaluations >= 25 && r.evaluations <= 30, `${r.evaluations} evaluations of a budget of 30`);
  assert.ok(r.history.length >= 2, 'one history point per generation');
  // the best so far never rises, and it is the least value told
  for (let i = 1; i < r.history.length; i += 1) assert.ok(r.history[i].best <= r.history[i - 1].best);
  assert.equal(r.best.value, r.history.at(-1).best);
  assert.ok(r.recheck && r.recheck.seeds === 3 && Number.isFinite(r.recheck.rmse_mean), JSON.stringify(r.recheck));
  assert.match(await page.locator(`${panel(1)} .calib-status`).innerText(), /30 evaluations|\d+ \/ 30 evaluations.*done/);
  assert.match(await page.locator(`${panel(1)} .calib-result`).innerText(), /Re-checked on 3 fresh seeds: RMSE [\d.]+ ± [\d.]+ m\/s/);
  for (const plot of ['conv', 'traces', 'best']) {
    const f = await ink(page, `${panel(1)} canvas[data-plot="${plot}"]`);
    assert.ok(f > 0.02 && f < 0.9, `${plot} ink ${f}`);
  }
  const saved = hashState(page.url()).panels[0].calib.result;
  assert.deepEqual(saved.best, r.best);
  assert.equal(saved.history.length, r.history.length);
  // a link with the result shows it again
  const again = await lab.open(new URL(page.url()).hash);
  await ready(again.page);
  // (the section is closed: its text is there, not rendered)
  assert.match(await again.page.locator(`${panel(1)} .calib-result`).textContent(), /Re-checked on 3 fresh seeds/);
  await again.context.close();
  assert.deepEqual(errors, []);
  assert.deepEqual(foreign, []);
  await context.close();
});

test('Cancel keeps the best so far; Apply sets the panel’s parameters, re-runs it and updates the URL', async () => {
  // a budget the small scenario cannot spend before the Cancel
  const small = { n_vehicles: 30, duration: 400, window: [100, 400], trace_cars: [30] };
  const { page, context, errors } = await lab.open(link(small, 2));
  await ready(page);
  await open(page, 'calibrate');
  await fill(page, 'seeds', 4);
  await fill(page, 'budget', 3000);
  await page.locator(`${panel(1)} button.calibrate`).click();
  await page.waitForFunction(() => (window.platoonLab.calib(0)?.result?.evaluations ?? 0) >= 20, null, { timeout: 60000 })
    .catch(async (e) => {
      await page.screenshot({ path: screenshotPath('calib-cancel-timeout'), fullPage: true });
      throw new Error(`${e.message}: ${await page.locator(`${panel(1)} .calib-sections`).innerText()}`);
    });
  assert.equal(await page.locator(`${panel(1)} .calib-progress`).isVisible(), true);
  assert.match(await page.locator(`${panel(1)} .calib-status`).innerText(), /\d+ \/ 3000 evaluations/);
  assert.ok(await ink(page, `${panel(1)} canvas[data-plot="conv"]`) > 0.02, 'convergence plot while running');
  await page.locator(`${panel(1)} button.calib-cancel`).click();
  await page.waitForFunction(() => window.platoonLab.calib(0)?.running === false);
  const r = await page.evaluate(() => window.platoonLab.calib(0).result);
  assert.equal(r.status, 'cancelled');
  assert.ok(r.best && r.evaluations >= 20 && r.evaluations < 3000);
  assert.match(await page.locator(`${panel(1)} .calib-status`).innerText(), /cancelled, the best so far is kept/);
  const runs = Number(await page.locator(panel(1)).getAttribute('data-runs'));
  await page.locator(`${panel(1)} button.calib-apply`).click();
  await page.waitForFunction((n) => Number(document.querySelector('.panel[data-panel="1"]').dataset.runs) > n, runs, { timeout: 30000 });
  await page.evaluate(() => window.platoonLab.idle());
  const params = hashState(page.url()).panels[0].spec.params;
  for (const [name, v] of r.best.params) {
    assert.equal(params[name], v, `${name} in the URL`);
    const shown = await page.locator(`${panel(1)} .params .field[data-param="${name}"] input`).inputValue();
    assert.equal(Number(shown), v, `${name} in the form`);
  }
  assert.deepEqual(errors, []);
  await context.close();
});

test('a 3 × 3 map draws its heatmap cell by cell, hover reads a cell, and the map is saved', async () => {
  const small = { n_vehicles: 20, duration: 300, window: [100, 300], trace_cars: [20] };
  const { page, context, errors } = await lab.open(link(small));
  await ready(page);
  await open(page, 'map');
  await page.locator(`${panel(1)} select[data-key="map_x"]`).selectOption('t1');
  await page.locator(`${panel(1)} select[data-key="map_y"]`).selectOption('t2');
  await fill(page, 'map_x_lo', 0.3);
  await fill(page, 'map_x_hi', 0.9);
  await fill(page, 'map_x_n', 3);
  await fill(page, 'map_y_lo', 1);
  await fill(page, 'map_y_hi', 2);
  await fill(page, 'map_y_n', 3);
  await fill(page, 'map_seeds', 2);
  await page.locator(`${panel(1)} button.map-run`).click();
  await page.waitForFunction(() => window.platoonLab.calib(0)?.map?.status === 'done', null, { timeout: 60000 });
  const m = await page.evaluate(() => window.platoonLab.calib(0).map);
  // LO:HI:N is N values from LO to HI inclusive (the core's rounding: 0.3 + 0.3 is not 0.6)
  const close = (a, b) => a.length === b.length && a.every((v, i) => Math.abs(v - b[i]) < 1e-12);
  assert.ok(close(m.x.values, [0.3, 0.6, 0.9]), String(m.x.values));
  assert.ok(close(m.y.values, [1, 1.5, 2]), String(m.y.values));
  assert.equal(m.cells.filter(Boolean).length, 9);
  for (const [i, c] of m.cells.entries()) {
    assert.equal(c.x, m.x.values[i % 3]);
    assert.equal(c.y, m.y.values[Math.floor(i / 3)]);
    assert.ok(Number.isFinite(c.rmse) && c.rmse > 0, `cell ${i} rmse ${c.rmse}`);
  }
  const canvas = `${panel(1)} canvas[data-plot="map"]`;
  const f = await ink(page, canvas);
  assert.ok(f > 0.3, `heatmap ink ${f}`);
  // hover the centre of the canvas' plotting area: the readout names a cell with its RMSE
  const box = await page.locator(canvas).boundingBox();
  await page.mouse.move(box.x + box.width * 0.45, box.y + box.height * 0.5);
  assert.match(await page.locator(`${panel(1)} .plot-map .readout`).innerText(), /t1 = [\d.]+ s, t2 = [\d.]+ s: RMSE [\d.]+ ± [\d.]+ m\/s/);
  const saved = hashState(page.url()).panels[0].calib.map;
  assert.equal(saved.cells.length, 9);
  assert.equal(saved.cells[4].rmse, m.cells[4].rmse);
  await page.locator(`${panel(1)}`).screenshot({ path: screenshotPath('calib-map') });
  assert.deepEqual(errors, []);
  await context.close();
});
