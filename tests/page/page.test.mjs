// Page tests: the static page served locally (server.mjs), driven in Debian's headless Chromium
// by playwright-core. Screenshots go to artifacts/ (look at them).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { ready as pageReady, screenshotPath, startLab } from './harness.mjs';

let lab;
before(async () => {
  lab = await startLab();
});
after(async () => {
  await lab?.close();
});

const panel = (n) => `.panel[data-panel="${n}"]`;

/** The harness's ready(), then the NGSIM section's worker too if the section is there: only
 *  then may a test take the page offline. */
async function ready(page) {
  await pageReady(page);
  await page.evaluate(() => window.platoonLab.ngsim?.workerReady());
}

/** Fraction of a canvas' pixels that are not (near) white, and a hash of its pixels. */
async function ink(page, selector) {
  return page.$eval(selector, (c) => {
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    let h = 2166136261;
    for (let i = 0; i < d.length; i += 4) {
      if (d[i] < 235 || d[i + 1] < 235 || d[i + 2] < 235) n += 1;
      h = Math.imul(h ^ d[i] ^ (d[i + 1] << 8) ^ (d[i + 2] << 16), 16777619);
    }
    return { fraction: n / (c.width * c.height), hash: h >>> 0, width: c.width };
  });
}

/** Counts, from now on, the workers the page makes and their error events
 *  (`window.workerCount`): the counter's listener runs before the page's own `onerror`. */
async function countWorkers(page) {
  await page.evaluate(() => {
    const Native = window.Worker;
    const count = { made: 0, errors: 0 };
    Object.assign(window, { workerCount: count });
    window.Worker = class extends Native {
      constructor(url, options) {
        super(url, options);
        count.made += 1;
        this.addEventListener('error', () => { count.errors += 1; });
      }
    };
  });
}

/** Opens a panel's parameter or scenario section. */
async function openSettings(page, n, which) {
  const details = page.locator(`${panel(n)} details.settings`).nth(which === 'scenario' ? 1 : 0);
  if (!(await details.evaluate((d) => d.open))) await details.locator('summary').click();
}

async function setField(page, n, param, value) {
  const input = page.locator(`${panel(n)} .field[data-param="${param}"] input`).first();
  await input.fill(String(value));
  await input.dispatchEvent('change');
}

test('on load the default scenario runs and its plots appear, with no console error and no foreign request', async () => {
  const { page, context, errors, foreign } = await lab.open();
  await ready(page);
  const panels = await page.evaluate(() => window.platoonLab.panels());
  assert.equal(panels.length, 1);
  assert.equal(panels[0].model, '2d-idm');
  const s = panels[0].summary;
  assert.equal(s.cars, 95);
  assert.equal(s.seeds.length, 5);
  assert.equal(s.collisions.reduce((a, b) => a + b, 0), 0);
  assert.equal(s.concavity.verdict, 'concave');
  for (const plot of ['traj', 'std', 'ss', 'st']) {
    const { fraction } = await ink(page, `${panel(1)} canvas[data-plot="${plot}"]`);
    assert.ok(fraction > 0.03 && fraction < 0.9, `${plot} plot ink ${fraction}`);
  }
  // 2D-IDM is not a dv/dt = f(s, v, v_ahead) model: no |H(jω)| plot.
  assert.equal(await page.locator(`${panel(1)} figure[data-plot="gain"]`).isHidden(), true);
  assert.ok((await ink(page, '#overlay')).fraction > 0.02);
  assert.equal(await page.locator('#table1 tbody tr').count(), 1);
  assert.match(await page.locator('#table1 tbody tr').first().innerText(), /concave/);
  await page.screenshot({ path: screenshotPath('default'), fullPage: true });
  assert.deepEqual(errors, []);
  assert.deepEqual(foreign, []);
  await context.close();
});

test('adding panels and changing a model re-draws only that panel, on shared axes', async () => {
  const { page, context, errors } = await lab.open('', { viewport: { width: 1440, height: 900 } });
  await ready(page);
  await page.click('#add-panel');
  await page.click('#add-panel');
  await page.click('#add-panel');
  await ready(page);
  assert.equal(await page.locator('.panel').count(), 4);
  // Four panels side by side on a laptop screen.
  const tops = await page.locator('.panel').evaluateAll((els) => els.map((e) => e.getBoundingClientRect().top));
  assert.ok(tops.every((t) => Math.abs(t - tops[0]) < 2), `panels in one row: ${tops}`);

  const before2 = await ink(page, `${panel(2)} canvas[data-plot="std"]`);
  const runs1 = await page.getAttribute(panel(1), 'data-runs');
  await page.selectOption(`${panel(2)} select.model`, 'idm');
  await ready(page);
  const after2 = await ink(page, `${panel(2)} canvas[data-plot="std"]`);
  assert.notEqual(after2.hash, before2.hash, 'panel 2 re-drawn');
  assert.match(await page.locator(`${panel(2)} .panel-title`).innerText(), /IDM/);
  assert.equal(await page.getAttribute(panel(1), 'data-runs'), runs1, 'panel 1 not re-run');
  // IDM is deterministic: its |H(jω)| plot is shown with ‖H‖∞ > 1 (string-unstable).
  assert.equal(await page.locator(`${panel(2)} figure[data-plot="gain"]`).isVisible(), true);
  assert.ok((await ink(page, `${panel(2)} canvas[data-plot="gain"]`)).fraction > 0.02);
  assert.match(await page.locator(`${panel(2)} .facts`).innerText(), /string-unstable/);
  await page.selectOption(`${panel(3)} select.model`, 'kkw');
  await ready(page);
  assert.match(await page.locator('#table1 tbody').innerText(), /KKW/);
  assert.equal(await page.locator('#table1 tbody tr').count(), 4);
  const models = (await page.evaluate(() => window.platoonLab.panels())).map((p) => p.model);
  assert.deepEqual(models, ['2d-idm', 'idm', 'kkw', '2d-idm']);
  await page.screenshot({ path: screenshotPath('four-panels'), fullPage: true });

  await page.click(`${panel(4)} button.remove`);
  assert.equal(await page.locator('.panel').count(), 3);
  assert.equal(await page.locator('#table1 tbody tr').count(), 3);
  assert.deepEqual(errors, []);
  await context.close();
});

test('the paper comparison and Figure 7 buttons set up their panels', async () => {
  const { page, context, errors } = await lab.open('', { viewport: { width: 1440, height: 900 } });
  await ready(page);
  await page.click('#paper');
  await ready(page);
  let panels = await page.evaluate(() => window.platoonLab.panels());
  assert.deepEqual(panels.map((p) => p.model), ['2d-idm', 'sdam', 'kkw', 'insensitive']);
  for (const p of panels) {
    assert.equal(p.summary.seeds.length, 20);
    assert.equal(p.summary.concavity.verdict, 'concave', p.model);
  }
  await page.screenshot({ path: screenshotPath('paper-comparison'), fullPage: true });
  await page.click('#figure7');
  await ready(page);
  panels = await page.evaluate(() => window.platoonLab.panels());
  assert.deepEqual(panels.map((p) => p.model), ['ovm', 'fvdm', 'idm']);
  const state = await page.evaluate(() => window.platoonLab.state());
  for (const p of state.panels) {
    assert.deepEqual(p.scenario.perturbation, { kind: 'ornstein-uhlenbeck', sd: 0.1, correlation_time: 10 });
  }
  // OVM and IDM grow convexly at the front under leader noise (Figure 7).
  assert.equal(panels[0].summary.concavity.verdict, 'convex');
  assert.equal(panels[2].summary.concavity.verdict, 'convex');
  await page.screenshot({ path: screenshotPath('figure7'), fullPage: true });
  assert.deepEqual(errors, []);
  await context.close();
});

test('exports: CSV of curves and trajectories with the right columns, PNG, JSON state', async () => {
  const { page, context, errors } = await lab.open();
  await ready(page);
  const [curves] = await Promise.all([page.waitForEvent('download'), page.click(`${panel(1)} button.csv-curves`)]);
  assert.match(curves.suggestedFilename(), /^platoon-lab-1-2d-idm-std\.csv$/);
  const rows = readFileSync(await curves.path(), 'utf8').trim().split('\n').map((l) => l.split(','));
  assert.deepEqual(rows[0], ['car', 'std_mean_m_s', 'std_sd_m_s', 'reference_m_s', 'mean_speed_m_s',
    'std_seed_1_m_s', 'std_seed_2_m_s', 'std_seed_3_m_s', 'std_seed_4_m_s', 'std_seed_5_m_s']);
  assert.equal(rows.length, 1 + 95);
  assert.equal(rows[1][0], '1');
  assert.equal(Number(rows[1][1]), 0, 'the leader holds v_l: std 0');
  const car50 = rows[50].map(Number);
  const seedMean = car50.slice(5).reduce((a, b) => a + b, 0) / 5;
  assert.ok(Math.abs(seedMean - car50[1]) < 1e-12, 'mean column is the mean of the seed columns');
  // The reference is the paper's fit −10.4·exp(−x/94.29) + 10.56 (m/s).
  assert.ok(Math.abs(car50[3] - (-10.4 * Math.exp(-50 / 94.29) + 10.56)) < 1e-12);

  const [traj] = await Promise.all([page.waitForEvent('download'), page.click(`${panel(1)} button.csv-traj`)]);
  const lines = readFileSync(await traj.path(), 'utf8').trim().split('\n');
  assert.equal(lines[0], 't,car,x,v,spacing');
  assert.equal(lines.length, 1 + 1501 * 95);
  const [t, car, x, v, spacing] = lines[2].split(',');
  assert.deepEqual([t, car, x, v], ['0', '2', String(Number(x)), '0']);
  assert.ok(Number(spacing) > 5, 'cars start at rest, a standing spacing apart');
  assert.equal(lines[1].split(',')[4], '', 'the leader has no spacing');

  const [png] = await Promise.all([page.waitForEvent('download'), page.click(`${panel(1)} figure[data-plot="std"] button.png`)]);
  const bytes = readFileSync(await png.path());
  assert.deepEqual([...bytes.subarray(1, 4)].map((b) => String.fromCharCode(b)).join(''), 'PNG');
  assert.ok(bytes.length > 5000);

  const [json] = await Promise.all([page.waitForEvent('download'), page.click('#export-state')]);
  const state = JSON.parse(readFileSync(await json.path(), 'utf8'));
  assert.equal(state.panels.length, 1);
  assert.equal(state.panels[0].spec.model, '2d-idm');
  assert.equal(state.panels[0].scenario.n_vehicles, 95);
  assert.deepEqual(errors, []);
  await context.close();
});

test('a URL with lab state restores its panels and parameters; a saved JSON file does too', async () => {
  const state = {
    version: 1,
    sharedAxes: true,
    panels: [
      { spec: { model: 'sdam', params: { sigma: 0.5 } }, scenario: { n_vehicles: 40, duration: 600, window: [200, 600], trace_cars: [2, 40] }, seed: 7, seeds: 3 },
      { spec: { model: 'idm', params: { t: 1.2 } }, scenario: { n_vehicles: 30 }, seed: 1, seeds: 1 },
    ],
  };
  const { page, context, errors } = await lab.open(`#lab=${encodeURIComponent(JSON.stringify(state))}`);
  await ready(page);
  const panels = await page.evaluate(() => window.platoonLab.panels());
  assert.deepEqual(panels.map((p) => p.model), ['sdam', 'idm']);
  assert.deepEqual(panels[0].summary.seeds, [7, 8, 9]);
  assert.equal(panels[0].summary.cars, 40);
  assert.equal(panels[1].summary.cars, 30);
  await openSettings(page, 1, 'params');
  assert.equal(await page.inputValue(`${panel(1)} .field[data-param="sigma"] input`), '0.5');
  await openSettings(page, 2, 'scenario');
  assert.equal(await page.inputValue(`${panel(2)} .field[data-param="scenario.n_vehicles"] input`), '30');
  const restored = await page.evaluate(() => window.platoonLab.state());
  assert.equal(restored.panels[1].spec.params.t, 1.2);
  assert.deepEqual(restored.panels[0].scenario.window, [200, 600]);
  // The hash now holds the complete state; reopening it gives the same panels.
  const url = page.url();
  assert.ok(decodeURIComponent(new URL(url).hash).includes('"sigma":0.5'));
  await page.screenshot({ path: screenshotPath('restored'), fullPage: true });

  const { page: fresh, context: c2 } = await lab.open();
  await ready(fresh);
  await fresh.setInputFiles('#import-state', {
    name: 'saved.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(restored)),
  });
  await fresh.waitForFunction(() => window.platoonLab.panels().length === 2);
  await ready(fresh);
  // Everything the file holds comes back, not only the models: the whole state, the runs it
  // asks for (seeds, cars, the parameter), and the same results as the link's page gave.
  assert.deepEqual(await fresh.evaluate(() => window.platoonLab.state()), restored);
  const again = await fresh.evaluate(() => window.platoonLab.panels());
  assert.deepEqual(again.map((p) => p.model), ['sdam', 'idm']);
  assert.deepEqual(again.map((p) => [p.summary.seeds, p.summary.cars]), [[[7, 8, 9], 40], [[1], 30]]);
  assert.deepEqual(again.map((p) => p.std), panels.map((p) => p.std), 'the same std curves');
  await openSettings(fresh, 1, 'params');
  assert.equal(await fresh.inputValue(`${panel(1)} .field[data-param="sigma"] input`), '0.5');
  await fresh.setInputFiles('#import-state', { name: 'broken.json', mimeType: 'application/json', buffer: Buffer.from('{"panels": 3') });
  const broken = fresh.locator('#messages .message', { hasText: 'broken.json' });
  await broken.waitFor();
  assert.match(await broken.innerText(), /broken\.json: panels: invalid type: integer `3`, expected a sequence/);
  assert.equal((await fresh.evaluate(() => window.platoonLab.panels())).length, 2, 'a bad file changes nothing');
  assert.deepEqual(errors, []);
  await context.close();
  await c2.close();
});

test('invalid parameters are refused in place with the reason, and the previous results stay', async () => {
  const { page, context, errors } = await lab.open();
  await ready(page);
  const runs = await page.getAttribute(panel(1), 'data-runs');
  const plot = await ink(page, `${panel(1)} canvas[data-plot="std"]`);
  await openSettings(page, 1, 'params');
  await setField(page, 1, 'b', -1);
  const err = page.locator(`${panel(1)} .field[data-param="b"] .field-error`);
  await err.waitFor({ state: 'visible' });
  assert.match(await err.innerText(), /-1 m\/s² is outside the allowed range 0\.01 to 20 m\/s²/);
  await openSettings(page, 1, 'scenario');
  await setField(page, 1, 'scenario.window', 9999);
  const werr = page.locator(`${panel(1)} .field[data-param="scenario.window"] .field-error`).first();
  await werr.waitFor({ state: 'visible' });
  assert.match(await werr.innerText(), /must lie inside the run/);
  await setField(page, 1, 'seeds', 0);
  assert.match(await page.locator(`${panel(1)} .field[data-param="seeds"] .field-error`).innerText(), /number of seeds/);
  await page.screenshot({ path: screenshotPath('invalid-parameter'), fullPage: true });
  await ready(page);
  assert.equal(await page.getAttribute(panel(1), 'data-runs'), runs, 'nothing re-ran');
  assert.equal((await ink(page, `${panel(1)} canvas[data-plot="std"]`)).hash, plot.hash, 'previous plot kept');
  // A valid value clears the message and re-runs this panel.
  await setField(page, 1, 'b', 3);
  await ready(page);
  assert.equal(await page.locator(`${panel(1)} .field[data-param="b"] .field-error`).isHidden(), true);
  assert.equal(await page.getAttribute(panel(1), 'data-runs'), String(Number(runs) + 1));
  assert.equal((await page.evaluate(() => window.platoonLab.state())).panels[0].spec.params.b, 3);
  assert.deepEqual(errors, []);
  await context.close();
});

test('long runs show progress and can be cancelled, keeping the previous results', async () => {
  const { page, context, errors } = await lab.open();
  await ready(page);
  const plot = await ink(page, `${panel(1)} canvas[data-plot="std"]`);
  await openSettings(page, 1, 'scenario');
  // Typed and Tab: the browser fires "change" once (a dispatched event leaves the edit pending,
  // and the click on Cancel would commit it again, restarting the run).
  await page.locator(`${panel(1)} .field[data-param="seeds"] input`).fill('400');
  await page.locator(`${panel(1)} .field[data-param="seeds"] input`).press('Tab');
  // On a slow machine the estimate passes 30 s and the page asks first (www/main.js approve).
  await page.locator(`${panel(1)} .progress:not([hidden]), dialog.ask`).first().waitFor();
  if (await page.locator('dialog.ask').count()) await page.click('dialog.ask .ask-yes');
  await page.locator(`${panel(1)} .progress`).waitFor({ state: 'visible' });
  await page.waitForFunction((sel) => Number(document.querySelector(`${sel} progress`).value) > 0, panel(1));
  // Cancel in the same task that sees the run still going (a click from here could land
  // after the run had finished, and then there is nothing to cancel). The run is long by a
  // bound: 400 × 95 cars × 15000 steps = 5.7e8 vehicle-updates, seconds on the page's
  // workers, and the read comes one poll (a frame) after its first progress; a run that had
  // ended is reported below, not passed.
  const cancelled = await page.evaluate((sel) => {
    const bar = document.querySelector(`${sel} .progress`);
    const fraction = Number(bar.querySelector('progress').value);
    if (bar.hidden || fraction >= 1) return `not running (progress ${fraction})`;
    /** @type {HTMLButtonElement} */ (document.querySelector(`${sel} button.cancel`)).click();
    return 'cancelled while running';
  }, panel(1));
  assert.equal(cancelled, 'cancelled while running');
  assert.equal(await page.locator(`${panel(1)} .progress`).isHidden(), true);
  assert.match(await page.locator(`${panel(1)} .panel-msg`).innerText(), /cancelled; the previous results are kept/);
  assert.equal((await ink(page, `${panel(1)} canvas[data-plot="std"]`)).hash, plot.hash);
  // The engine works after the cancel (its worker was replaced).
  await setField(page, 1, 'seeds', 2);
  await ready(page);
  assert.equal((await page.evaluate(() => window.platoonLab.panels()))[0].summary.seeds.length, 2);
  assert.deepEqual(errors, []);
  await context.close();
});

test('a wasm panic in the engine is reported and the engine restarted, not a dead page', async () => {
  const { page, context } = await lab.open();
  await ready(page);
  const reply = await page.evaluate(() => window.platoonLab.crashTest('on purpose'));
  assert.match(reply, /crashed: crash test: on purpose/);
  assert.match(await page.locator('#messages').innerText(), /crash test: on purpose.*restarted/s);
  await openSettings(page, 1, 'scenario');
  await setField(page, 1, 'seed', 11);
  await ready(page);
  assert.deepEqual((await page.evaluate(() => window.platoonLab.panels()))[0].summary.seeds, [11, 12, 13, 14, 15]);
  await context.close();
});

test('an engine worker that cannot load is not restarted in a loop, and runs go on', async () => {
  const { page, context } = await lab.open();
  await ready(page);
  // From now on the worker script does not load (as if the page had gone offline).
  let fetches = 0;
  await context.route('**/www/worker.js*', (route) => { fetches += 1; return route.abort(); });
  await countWorkers(page);
  const reply = await page.evaluate(() => window.platoonLab.crashTest('on purpose'));
  assert.match(reply, /crashed: crash test: on purpose/);
  // The replacement's error event (the page has handled the failure once it is counted: the
  // counter listens before the page's own handler, which runs in the same dispatch).
  await page.waitForFunction(() => window.workerCount.errors >= 1);
  assert.deepEqual(await page.evaluate(() => window.workerCount), { made: 1, errors: 1 }, 'one replacement attempt, not a loop');
  // A run still goes through (on the worker that is left, or a fresh one). Each job starts a
  // worker that failed once more, no more: by the end of the run (hundreds of ms of the page's
  // event loop), a restart loop would have made many.
  await openSettings(page, 1, 'scenario');
  await setField(page, 1, 'seed', 21);
  await ready(page);
  assert.deepEqual((await page.evaluate(() => window.platoonLab.panels()))[0].summary.seeds, [21, 22, 23, 24, 25]);
  const count = await page.evaluate(() => window.workerCount);
  assert.ok(count.made <= 2 && count.made === count.errors && fetches === count.made, `${JSON.stringify(count)}, ${fetches} fetches`);
  await context.unroute('**/www/worker.js*');
  await setField(page, 1, 'seed', 31);
  await ready(page);
  assert.deepEqual((await page.evaluate(() => window.platoonLab.panels()))[0].summary.seeds, [31, 32, 33, 34, 35]);
  await context.close();
});

test('hovering a plot reads out the value under the cursor', async () => {
  const { page, context, errors } = await lab.open();
  await ready(page);
  const canvas = page.locator(`${panel(1)} canvas[data-plot="std"]`);
  const box = await canvas.boundingBox();
  await page.mouse.move(box.x + box.width * 0.55, box.y + box.height * 0.5);
  assert.match(await page.locator(`${panel(1)} figure[data-plot="std"] .readout`).innerText(), /^car \d+: [\d.]+ ± [\d.]+ m\/s \(field [\d.]+\)$/);
  const traj = page.locator(`${panel(1)} canvas[data-plot="traj"]`);
  const tb = await traj.boundingBox();
  await page.mouse.move(tb.x + tb.width * 0.4, tb.y + tb.height * 0.5);
  assert.match(await page.locator(`${panel(1)} figure[data-plot="traj"] .readout`).innerText(), /^car \d+ at [\d.]+ s: x [-\d.]+ km, [\d.]+ km\/h$/);
  assert.deepEqual(errors, []);
  await context.close();
});

test('once loaded the page works offline', async () => {
  const { page, context, errors, foreign } = await lab.open();
  await ready(page);
  const runs = Number(await page.getAttribute(panel(1), 'data-runs'));
  const plot = await ink(page, `${panel(1)} canvas[data-plot="std"]`);
  await context.setOffline(true);
  await openSettings(page, 1, 'params');
  await setField(page, 1, 'p', 0.03);
  await ready(page);
  assert.equal(Number(await page.getAttribute(panel(1), 'data-runs')), runs + 1);
  assert.notEqual((await ink(page, `${panel(1)} canvas[data-plot="std"]`)).hash, plot.hash);
  assert.equal((await page.evaluate(() => window.platoonLab.state())).panels[0].spec.params.p, 0.03);
  assert.deepEqual(errors, []);
  assert.deepEqual(foreign, []);
  await context.close();
});

test('a loaded field reference replaces the paper fit in the plots and in Table 1', async () => {
  const { page, context, errors } = await lab.open();
  await ready(page);
  const before = (await page.evaluate(() => window.platoonLab.panels()))[0].summary.score.rmse.mean;
  const plot = await ink(page, `${panel(1)} canvas[data-plot="std"]`);
  // A field curve of 95 cars: half the paper's fit.
  const rows = ['car,std_m_s'];
  for (let k = 1; k <= 95; k += 1) rows.push(`${k},${0.5 * (-10.4 * Math.exp(-k / 94.29) + 10.56)}`);
  await page.setInputFiles('#reference-file', { name: 'half-fit.csv', mimeType: 'text/csv', buffer: Buffer.from(rows.join('\n')) });
  await page.waitForFunction(() => document.getElementById('reference-name').textContent.includes('half-fit'));
  await ready(page);
  const s = (await page.evaluate(() => window.platoonLab.panels()))[0].summary;
  assert.notEqual(s.score.rmse.mean, before);
  assert.match(await page.locator('#table1-reference').innerText(), /half-fit/);
  assert.notEqual((await ink(page, `${panel(1)} canvas[data-plot="std"]`)).hash, plot.hash);
  const csv = await page.evaluate(() => window.platoonLab.curvesCsv(0));
  const car50 = csv.split('\n')[50].split(',').map(Number);
  assert.ok(Math.abs(car50[3] - 0.5 * (-10.4 * Math.exp(-50 / 94.29) + 10.56)) < 1e-12);
  // It is part of the saved state.
  assert.equal((await page.evaluate(() => window.platoonLab.state())).reference.std.length, 95);
  // A bad file is refused with the line, and changes nothing.
  await page.setInputFiles('#reference-file', { name: 'bad.csv', mimeType: 'text/csv', buffer: Buffer.from('car,std\n1,0\n3,1.2\n') });
  const msg = page.locator('#messages .message', { hasText: 'bad.csv' });
  await msg.waitFor();
  assert.match(await msg.innerText(), /bad\.csv:3:1: car 3, expected car 2/);
  assert.match(await page.locator('#reference-name').innerText(), /half-fit/);
  await page.screenshot({ path: screenshotPath('field-reference'), fullPage: true });
  await page.click('#reference-reset');
  await ready(page);
  assert.equal((await page.evaluate(() => window.platoonLab.panels()))[0].summary.score.rmse.mean, before);
  assert.deepEqual(errors, []);
  await context.close();
});

test('the random seed button draws a new seed and re-runs', async () => {
  const { page, context, errors } = await lab.open();
  await ready(page);
  await openSettings(page, 1, 'scenario');
  const seedInput = `${panel(1)} .field[data-param="seed"] input`;
  const drawn = [Number(await page.inputValue(seedInput))];
  const runs = [Number(await page.getAttribute(panel(1), 'data-runs'))];
  const std = [(await page.evaluate(() => window.platoonLab.panels()))[0].std];
  // Two presses: each draws a new seed (a repeat among 2^32 has odds ~1e-9), re-runs the
  // panel with it (seeds seed..seed+4, a new curve) and saves it in the lab state.
  for (let i = 1; i <= 2; i += 1) {
    await page.click(`${panel(1)} button.random-seed`);
    await page.waitForFunction(([sel, n]) => Number(document.querySelector(sel).getAttribute('data-runs')) > n, [panel(1), runs[i - 1]]);
    await ready(page);
    const [p] = await page.evaluate(() => window.platoonLab.panels());
    const seed = Number(await page.inputValue(seedInput));
    assert.ok(Number.isInteger(seed) && seed >= 0 && seed < 2 ** 32, `${seed}`);
    assert.ok(!drawn.includes(seed), `seed ${seed} after ${drawn}`);
    assert.deepEqual(p.summary.seeds, [0, 1, 2, 3, 4].map((k) => seed + k));
    assert.notDeepEqual(p.std, std[i - 1], 'a new run');
    assert.equal((await page.evaluate(() => window.platoonLab.state())).panels[0].seed, seed);
    runs.push(Number(await page.getAttribute(panel(1), 'data-runs')));
    assert.equal(runs[i], runs[i - 1] + 1, 'one run per press');
    drawn.push(seed);
    std.push(p.std);
  }
  assert.deepEqual(errors, []);
  await context.close();
});
