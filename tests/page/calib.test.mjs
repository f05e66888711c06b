// Page tests of the panels' Calibrate and Map sections: small scenarios and budgets
// so the whole file takes seconds. Screenshots go to artifacts/ (look at them).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { ready, screenshotPath, startLab } from './harness.mjs';

/** The form shows a parameter as the core's shownParams does: in the paper's unit (v_max of
 *  the IDM family in km/h) to 12 significant digits; the panel keeps the exact value. */
function assertShown(shown, name, v) {
  const k = name === 'v_max' ? 3.6 : 1;
  const want = Number((v * k).toPrecision(12));
  assert.equal(Number(shown), want, `${name} in the form: ${shown} for ${v}`);
}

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

/** Clicks a plot's SVG button (by its name) and parses the download in the browser:
 *  `{name, error, root, texts}` (error null when the SVG is well-formed). */
async function svgDownload(page, button) {
  const [download] = await Promise.all([page.waitForEvent('download'), page.getByRole('button', { name: button, exact: true }).click()]);
  const chunks = [];
  for await (const c of await download.createReadStream()) chunks.push(c);
  const text = Buffer.concat(chunks).toString('utf8');
  const doc = await page.evaluate((t) => {
    const d = new DOMParser().parseFromString(t, 'image/svg+xml');
    return {
      error: d.querySelector('parsererror')?.textContent ?? null,
      root: d.documentElement.nodeName,
      texts: [...d.querySelectorAll('text')].map((e) => e.textContent.trim()),
    };
  }, text);
  return { name: download.suggestedFilename(), ...doc };
}

function hashState(url) {
  return JSON.parse(decodeURIComponent(new URL(url).hash.replace(/^#lab=/, '')));
}

test('a click on a closed section builds its fields before it returns, so typing next cannot be lost (Calibrate, Map, Growth)', async () => {
  // The browser sends `toggle` after the click; a section built only then had no fields when a
  // fast user (or a test) typed into it, and the calibration ran the default bounds.
  const { page, context, errors } = await lab.open(link({ cars: 8, duration: 120, window: [20, 120] }));
  await ready(page);
  const counts = await page.evaluate((sel) => ['calibrate', 'map', 'growth'].map((section) => {
    const d = document.querySelector(`${sel} details[data-section="${section}"]`);
    d.querySelector('summary').click();
    const now = document.querySelector(`${sel} details[data-section="${section}"]`);
    return [section, [now.open, now.querySelectorAll('input').length > 0]];
  }), panel(1));
  assert.deepEqual(counts, [['calibrate', [true, true]], ['map', [true, true]], ['growth', [true, true]]]);
  // the fields typed at once are the request's
  const row = page.locator(`${panel(1)} table.free tbody tr[data-param="v_max"]`);
  await row.locator('.free-on').setChecked(true);
  await row.locator('.free-lo').fill('40');
  assert.equal(await row.locator('.free-lo').inputValue(), '40');
  assert.deepEqual(errors, []);
  await context.close();
});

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
  assert.ok(r.recheck && r.recheck.seeds === 3 && Number.isFinite(r.recheck.rmse), JSON.stringify(r.recheck));
  // Named for what they are: the seed-mean curve's RMSE with its bootstrap interval, each
  // seed's own RMSE's mean (at least the seed-mean curve's: the mean of RMSEs bounds the RMSE
  // of the mean, by the triangle inequality) and s.d.; worded without a "±".
  const rc = r.recheck;
  assert.ok(rc.rmse_ci95[0] > 0 && rc.rmse_ci95[0] <= rc.rmse_ci95[1], JSON.stringify(rc));
  assert.ok(rc.rmse_per_seed.mean >= rc.rmse - 1e-12 && rc.rmse_per_seed.sd >= 0, JSON.stringify(rc));
  const line = await page.textContent(`${panel(1)} .recheck`);
  assert.match(line, /^Re-checked on 3 fresh seeds \(\d+–\d+\): the seed-mean curve’s RMSE [\d.]+ m\/s \(95 % bootstrap interval [\d.]+ to [\d.]+\).*each seed’s own RMSE: mean [\d.]+, s\.d\. [\d.]+ m\/s/, line);
  assert.ok(!line.includes('±'), line);
  assert.match(await page.locator(`${panel(1)} .calib-status`).innerText(), /30 evaluations|\d+ \/ 30 evaluations.*done/);
  assert.match(await page.locator(`${panel(1)} .calib-result`).innerText(), /Re-checked on 3 fresh seeds \(/);
  for (const plot of ['conv', 'traces', 'best']) {
    const f = await ink(page, `${panel(1)} canvas[data-plot="${plot}"]`);
    assert.ok(f > 0.02 && f < 0.9, `${plot} ink ${f}`);
  }
  // the convergence plot saves as SVG, its axes titled
  const conv = await svgDownload(page, 'SVG of the convergence plot of panel #1');
  assert.equal(conv.name, 'platoon-lab-1-2d-idm-conv.svg');
  assert.equal(conv.error, null);
  assert.equal(conv.root, 'svg');
  assert.ok(conv.texts.some((t) => /evaluations/i.test(t)), conv.texts.join(' | '));
  const saved = hashState(page.url()).panels[0].calib.result;
  assert.deepEqual(saved.best, r.best);
  // the link holds the result's summary, not its history (Save JSON does: units.test.mjs)
  assert.equal(saved.history, undefined);
  assert.equal(r.history.length >= 2, true);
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
    assertShown(shown, name, v);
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
  // the heatmap saves as SVG with both parameters' axes and its colour bar's title
  const svg = await svgDownload(page, 'SVG of the parameter map plot of panel #1');
  assert.equal(svg.name, 'platoon-lab-1-2d-idm-map.svg');
  assert.equal(svg.error, null);
  assert.equal(svg.root, 'svg');
  for (const want of [/^t1\b/, /^t2\b/, /RMSE/]) assert.ok(svg.texts.some((t) => want.test(t)), `${want} in ${svg.texts.join(' | ')}`);
  // the link holds the map's settings and its best cell, not the cells (Save JSON does)
  const saved = hashState(page.url()).panels[0].calib.map;
  assert.equal(saved.cells, undefined);
  assert.equal(saved.best.rmse, Math.min(...m.cells.map((c) => c.rmse)));
  assert.equal((await page.evaluate(() => window.platoonLab.state())).panels[0].calib.map.cells[4].rmse, m.cells[4].rmse);
  await page.locator(`${panel(1)}`).screenshot({ path: screenshotPath('calib-map') });
  assert.deepEqual(errors, []);
  await context.close();
});

// ---- the trajectory objective ----

/** A platoon CSV written here: two IDM followers (the lab's IDM equations, T 1.2 s and 1.8 s)
 *  behind a leader whose speed is two sines around 12 m/s, 10 Hz for 600 s; speeds and
 *  positions by the trapezoid rule, so the gaps agree with the speeds. */
function platoonCsv() {
  const dt = 0.1;
  const n = 6001;
  const idm = { v0: 33.3, a: 1.0, b: 1.5, s0: 2.0, len: 5 };
  const T = [1.2, 1.8];
  const v = [[], [], []];
  const x = [[], [], []];
  const lead = (t) => 12 + 3 * Math.sin(t / 12) + 1.5 * Math.sin(t / 4.3);
  const vs = [lead(0), 12, 12];
  let xs = [0, -(idm.len + idm.s0 + 12 * T[0]) / Math.sqrt(1 - (12 / idm.v0) ** 4), 0];
  xs[2] = xs[1] - (idm.len + idm.s0 + 12 * T[1]) / Math.sqrt(1 - (12 / idm.v0) ** 4);
  for (let j = 0; j < n; j += 1) {
    for (let c = 0; c < 3; c += 1) { v[c].push(vs[c]); x[c].push(xs[c]); }
    const next = [lead((j + 1) * dt)];
    for (let f = 1; f < 3; f += 1) {
      const s = xs[f - 1] - xs[f] - idm.len;
      const dv = vs[f] - vs[f - 1];
      const star = idm.s0 + Math.max(0, vs[f] * T[f - 1] + (vs[f] * dv) / (2 * Math.sqrt(idm.a * idm.b)));
      const acc = idm.a * (1 - (vs[f] / idm.v0) ** 4 - (star / s) ** 2);
      next.push(Math.max(0, vs[f] + acc * dt));
    }
    for (let c = 0; c < 3; c += 1) xs[c] += 0.5 * (vs[c] + next[c]) * dt;
    for (let c = 0; c < 3; c += 1) vs[c] = next[c];
  }
  const lines = ['t,v1,v2,v3,gap2,gap3'];
  for (let j = 0; j < n; j += 1) {
    lines.push([(j * dt).toFixed(1), v[0][j], v[1][j], v[2][j], x[0][j] - x[1][j] - idm.len, x[1][j] - x[2][j] - idm.len].join(','));
  }
  return Buffer.from(`${lines.join('\n')}\n`);
}

function idmLink() {
  const state = { version: 1, sharedAxes: true, reference: null, panels: [{ spec: { model: 'idm', params: {} }, scenario: { n_vehicles: 10, duration: 100, window: [20, 100], trace_cars: [10] }, seed: 1, seeds: 1 }] };
  return `#lab=${encodeURIComponent(JSON.stringify(state))}`;
}

/** Opens Calibrate on trajectories with the generated file and the form filled. */
async function trajectoryForm(page, { sets = 'shared', budget = 3000, fit = '5:400', check = '400:590' } = {}) {
  await open(page, 'calibrate');
  await page.locator(`${panel(1)} select[data-key="calib_kind"]`).selectOption('trajectory');
  await page.locator(`${panel(1)} input.traj-file`).setInputFiles({ name: 'platoon.csv', mimeType: 'text/csv', buffer: platoonCsv() });
  await page.waitForFunction(() => /6 columns/.test(document.querySelector('.panel[data-panel="1"] .traj-file-note').textContent));
  assert.equal(await page.locator(`${panel(1)} select[data-key="traj_time"]`).inputValue(), 't', 'the core guesses the time column');
  await fill(page, 'traj_speeds', 'v1,v2,v3');
  await fill(page, 'traj_gaps', 'gap2,gap3');
  await fill(page, 'traj_fit', fit);
  await fill(page, 'traj_check', check);
  await page.locator(`${panel(1)} select[data-key="traj_sets"]`).selectOption(sets);
  for (const name of ['d0', 't']) await page.locator(`${panel(1)} tr[data-param="${name}"] .free-on`).check();
  await fill(page, 'budget', budget);
}

test('trajectories: the platoon file is read in a worker, progress and the gap plot show, Cancel keeps the best, Apply sets the parameters, the saved state holds no file', async () => {
  const { page, context, errors, foreign } = await lab.open(idmLink());
  await ready(page);
  await trajectoryForm(page);
  await page.locator(`${panel(1)} button.calibrate`).click();
  await page.waitForFunction(() => (window.platoonLab.calib(0)?.result?.evaluations ?? 0) >= 60, null, { timeout: 60000 })
    .catch(async (e) => {
      await page.screenshot({ path: screenshotPath('calib-traj-timeout'), fullPage: true });
      throw new Error(`${e.message}: ${await page.locator(`${panel(1)} .calib-sections`).innerText()}`);
    });
  assert.equal(await page.locator(`${panel(1)} .calib-progress`).isVisible(), true);
  assert.match(await page.locator(`${panel(1)} .calib-status`).innerText(), /\d+ \/ 3000 evaluations, .* best RMSE of the gap [\d.]+ m \(running\)/);
  assert.ok(await ink(page, `${panel(1)} canvas[data-plot="conv"]`) > 0.02, 'convergence plot while running');
  await page.waitForFunction(() => document.querySelector('.panel[data-panel="1"] .plot-gaps')?.hidden === false);
  await page.locator(`${panel(1)} button.calib-cancel`).click();
  await page.waitForFunction(() => window.platoonLab.calib(0)?.running === false);
  const r = await page.evaluate(() => window.platoonLab.calib(0).result);
  assert.equal(r.status, 'cancelled');
  assert.ok(r.best && r.evaluations >= 60 && r.evaluations < 3000, `${r.evaluations}`);
  assert.match(await page.locator(`${panel(1)} .calib-status`).innerText(), /cancelled, the best so far is kept/);
  // the kept best is the report's, with fit and check errors on the record's two followers
  assert.deepEqual(r.report.best.params, Object.fromEntries(r.best.params));
  assert.equal(r.report.best.value, r.best.value);
  assert.ok(r.report.best.fit.gap_rmse > 0 && r.report.best.check.gap_rmse > 0, JSON.stringify(r.report.best));
  assert.equal(r.report.best.fit.samples, 2 * 3950, 'two followers over 5:400 s at the model step of 0.1 s');
  assert.match(await page.locator(`${panel(1)} .calib-result`).innerText(), /fit window: gap RMSE [\d.]+ m.*\n.*check window: gap RMSE [\d.]+ m/s);
  const gaps = `${panel(1)} canvas[data-plot="gaps"]`;
  const f = await ink(page, gaps);
  assert.ok(f > 0.05 && f < 0.9, `gap plot ink ${f}`);
  await page.locator(`${panel(1)} figure.plot-gaps`).screenshot({ path: screenshotPath('calib-gaps') });
  // Apply: the best set in the panel's inputs
  const runs = Number(await page.locator(panel(1)).getAttribute('data-runs'));
  await page.locator(`${panel(1)} button.calib-apply`).click();
  await page.waitForFunction((n) => Number(document.querySelector('.panel[data-panel="1"]').dataset.runs) > n, runs, { timeout: 30000 });
  for (const [name, v] of r.best.params) {
    const shown = await page.locator(`${panel(1)} .params .field[data-param="${name}"] input`).inputValue();
    assertShown(shown, name, v);
  }
  // saved: the settings and the result, not the record
  await page.evaluate(() => window.platoonLab.idle());
  const hash = new URL(page.url()).hash;
  // (a trajectory calibration's link was 130 858 characters with its history and traces)
  assert.ok(hash.length <= 8192, `the link is ${hash.length} characters`);
  const saved = hashState(page.url()).panels[0].calib.result;
  assert.equal(saved.request.objective.record, undefined);
  assert.equal(saved.request.objective.file.name, 'platoon.csv');
  assert.equal(saved.request.objective.file.samples, 6001);
  assert.deepEqual(saved.best, r.best);
  const again = await lab.open(hash);
  await ready(again.page);
  await open(again.page, 'calibrate');
  assert.match(await again.page.locator(`${panel(1)} .traj-file-note`).innerText(), /needs its file again to re-run: pick platoon\.csv/);
  assert.match(await again.page.locator(`${panel(1)} .calib-result`).innerText(), /fit window: gap RMSE/);
  assert.equal(await again.page.locator(`${panel(1)} [data-key="traj_fit"]`).inputValue(), '5:400');
  // the form that ran: the columns' roles, the windows, the sets, evaluations and bounds
  const form = await Promise.all(['calib_kind', 'traj_time', 'traj_speeds', 'traj_gaps', 'traj_check', 'traj_sets', 'budget']
    .map((k) => again.page.locator(`${panel(1)} [data-key="${k}"]`).inputValue()));
  assert.deepEqual(form, ['trajectory', 't', 'v1,v2,v3', 'gap2,gap3', '400:590', 'shared', '3000']);
  const bounds = await again.page.$$eval(`${panel(1)} table.free tbody tr`, (rows) => rows.filter((row) => row.querySelector('.free-on').checked)
    .map((row) => row.dataset.param));
  assert.deepEqual(bounds, r.request.free.map((f) => f.name));
  await again.page.locator(`${panel(1)} button.calibrate`).click();
  assert.match(await again.page.locator(`${panel(1)} .calib-error`).innerText(), /needs its file again/);
  await again.context.close();
  assert.deepEqual(errors, []);
  assert.deepEqual(foreign, []);
  await context.close();
});

test('trajectories: one set per follower gives each car its own set, and Apply takes the chosen car’s', async () => {
  const { page, context, errors } = await lab.open(idmLink());
  await ready(page);
  await trajectoryForm(page, { sets: 'per-follower', budget: 40 });
  await page.locator(`${panel(1)} button.calibrate`).click();
  await page.waitForFunction(() => window.platoonLab.calib(0)?.result?.status === 'done', null, { timeout: 60000 });
  const r = await page.evaluate(() => window.platoonLab.calib(0).result);
  assert.equal(r.evaluations, 80, '40 per follower');
  assert.deepEqual(r.report.followers.map((f) => f.car), [2, 3]);
  // T of the second car (1.8 s in the file) is above the first one's (1.2 s)
  assert.ok(r.report.followers[1].params.t > r.report.followers[0].params.t, JSON.stringify(r.report.followers.map((f) => f.params)));
  assert.match(await page.locator(`${panel(1)} .calib-result`).innerText(), /Car 2: .*\n.*fit: gap RMSE.*Car 3: /s);
  // identifiability of a trajectory fit, one set per follower: each car's search profiled on
  // the workers (the core's default 15 points), a threshold from the relative tolerance and a
  // verdict per free parameter, a badge for each in the page
  assert.equal(r.profile?.status, 'done', JSON.stringify(r.profile?.status));
  const fp = r.profile.report.follower_profiles;
  assert.deepEqual(fp.map((f) => f.car), [2, 3]);
  const free = Object.keys(r.report.followers[0].params).sort();
  for (const f of fp) {
    assert.deepEqual(f.identifiability.map((q) => q.name).sort(), free, JSON.stringify(f.identifiability));
    assert.ok(f.threshold.value > 0 && /tolerance/.test(f.threshold.what), JSON.stringify(f.threshold));
    for (const q of f.identifiability) assert.ok(q.interval[0] <= q.best && q.best <= q.interval[1], JSON.stringify(q));
    for (const pr of f.profile) assert.equal(pr.values.length, 15);
  }
  const shown = await page.$$eval(`${panel(1)} .calib-profile .verdict-badge`, (bs) => bs.map((b) => b.textContent));
  assert.deepEqual(shown, fp.flatMap((f) => f.identifiability.map((q) => q.verdict)));
  await page.locator(`${panel(1)} details[data-section="calibrate"]`).screenshot({ path: screenshotPath('calib-traj-form') });
  const choice = page.locator(`${panel(1)} select.calib-apply-set`);
  assert.equal(await choice.isVisible(), true);
  await choice.selectOption({ label: 'Apply car 3' });
  await page.locator(`${panel(1)} button.calib-apply`).click();
  await page.evaluate(() => window.platoonLab.idle());
  const t = await page.locator(`${panel(1)} .params .field[data-param="t"] input`).inputValue();
  assertShown(t, 't', r.report.followers[1].params.t);
  assert.deepEqual(errors, []);
  await context.close();
});

test('trajectories: a bad window is refused naming the field, and nothing runs', async () => {
  const { page, context, errors } = await lab.open(idmLink());
  await ready(page);
  await trajectoryForm(page, { fit: '5-400', budget: 20 });
  await page.locator(`${panel(1)} button.calibrate`).click();
  await page.waitForFunction(() => !document.querySelector('.panel[data-panel="1"] .calib-error').hidden);
  assert.match(await page.locator(`${panel(1)} .calib-error`).innerText(), /fit_window: '5-400' is not a window A:B/);
  await fill(page, 'traj_fit', '5:400');
  await fill(page, 'traj_check', '400:900');
  await page.locator(`${panel(1)} button.calibrate`).click();
  await page.waitForFunction(() => /check_window/.test(document.querySelector('.panel[data-panel="1"] .calib-error').textContent));
  assert.match(await page.locator(`${panel(1)} .calib-error`).innerText(), /check_window: 400:900 s must lie inside the record 0:600 s/);
  assert.equal(await page.evaluate(() => window.platoonLab.calib(0).result), null);
  // a gap column the file does not have: the core's reader names it
  await fill(page, 'traj_check', '');
  await fill(page, 'traj_gaps', 'gap2,gap4');
  await page.locator(`${panel(1)} button.calibrate`).click();
  await page.waitForFunction(() => /gap4/.test(document.querySelector('.panel[data-panel="1"] .calib-error').textContent));
  assert.deepEqual(errors, []);
  await context.close();
});

test('a reopened link re-runs its calibration and its map to the same numbers, bit for bit', async () => {
  const small = { n_vehicles: 20, duration: 300, window: [100, 300], trace_cars: [20] };
  const { page, context, errors } = await lab.open(link(small));
  await ready(page);
  await open(page, 'calibrate');
  await fill(page, 'budget', 20);
  await fill(page, 'recheck_seeds', 2);
  await fill(page, 'profile_points', 0);
  await page.locator(`${panel(1)} button.calibrate`).click();
  await page.waitForFunction(() => window.platoonLab.calib(0)?.result?.status === 'done', null, { timeout: 60000 });
  await open(page, 'map');
  await page.locator(`${panel(1)} select[data-key="map_x"]`).selectOption('t1');
  await page.locator(`${panel(1)} select[data-key="map_y"]`).selectOption('p');
  await fill(page, 'map_x_lo', 0.4);
  await fill(page, 'map_x_hi', 0.8);
  await fill(page, 'map_x_n', 2);
  await fill(page, 'map_y_lo', 0.01);
  await fill(page, 'map_y_hi', 0.03);
  await fill(page, 'map_y_n', 2);
  await fill(page, 'map_seeds', 2);
  await page.locator(`${panel(1)} button.map-run`).click();
  await page.waitForFunction(() => window.platoonLab.calib(0)?.map?.status === 'done', null, { timeout: 60000 });
  await page.evaluate(() => window.platoonLab.idle());
  const first = await page.evaluate(() => window.platoonLab.calib(0));
  const hash = new URL(page.url()).hash;
  await context.close();

  // A fresh page from the link: the forms as they were; Calibrate and Map run again.
  const again = await lab.open(hash);
  await ready(again.page);
  await open(again.page, 'calibrate');
  assert.equal(await again.page.locator(`${panel(1)} [data-key="budget"]`).inputValue(), '20');
  await again.page.locator(`${panel(1)} button.calibrate`).click();
  await again.page.waitForFunction((n) => window.platoonLab.calib(0)?.result?.status === 'done'
    && window.platoonLab.calib(0).result.evaluations === n && window.platoonLab.calib(0).result.history, first.result.evaluations, { timeout: 60000 });
  await open(again.page, 'map');
  await again.page.locator(`${panel(1)} button.map-run`).click();
  await again.page.waitForFunction(() => window.platoonLab.calib(0)?.map?.status === 'done' && window.platoonLab.calib(0).map.cells, null, { timeout: 60000 });
  const second = await again.page.evaluate(() => window.platoonLab.calib(0));
  assert.deepEqual(second.result.best, first.result.best);
  assert.deepEqual(second.result.history, first.result.history);
  assert.deepEqual(second.result.recheck, first.result.recheck);
  assert.deepEqual(second.map.cells, first.map.cells);
  assert.deepEqual([second.map.x, second.map.y], [first.map.x, first.map.y]);
  assert.deepEqual(errors, []);
  assert.deepEqual(again.errors, []);
  await again.context.close();
});
