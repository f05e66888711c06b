// Page tests of the figures and Table 1 as the paper shows them: Table 1 at
// 1366 px with the paper's column, the fit formula, the ranking note and its CSV; the verdict
// words; unshared axes fitted to each panel; speed axes from 0; Figure 8's speed and gap plots
// in a 2-car set-up with the traced cars following N. Screenshots go to artifacts/.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { ready, screenshotPath, startLab } from './harness.mjs';

let lab;
before(async () => {
  lab = await startLab();
});
after(async () => {
  await lab?.close();
});

const panel = (n) => `.panel[data-panel="${n}"]`;

/** Table 1's cells by row, as the page shows them. */
async function table(page) {
  return page.$$eval('#table1 tbody tr', (rows) => rows.map((r) => Array.from(r.cells, (c) => c.innerText.trim())));
}

async function headings(page) {
  return page.$$eval('#table1 thead th', (th) => th.map((t) => t.innerText.trim()));
}

test('Figure 7 at 1366 px: Table 1 fits without a scroll bar, FVDM does not grow, unshared axes fit each panel', async () => {
  const { page, context, errors } = await lab.open('', { viewport: { width: 1366, height: 900 } });
  await ready(page);
  await page.click('#figure7');
  await ready(page);
  const heads = await headings(page);
  const front = heads.findIndex((h) => h.startsWith('front'));
  const paper = heads.indexOf('paper');
  const fit = heads.indexOf('fit (m/s)');
  const collisions = heads.indexOf('collisions');
  assert.ok(front > 0 && paper > 0 && fit > 0 && collisions > 0, heads.join(' | '));
  // No horizontal scroll: the table is as wide as its box, and its last columns are on screen.
  const box = await page.$eval('.table-box', (b) => ({ scroll: b.scrollWidth, client: b.clientWidth }));
  assert.ok(box.scroll <= box.client, `Table 1 scrolls: ${box.scroll} > ${box.client}`);
  const page1 = await page.evaluate(() => document.documentElement.scrollWidth);
  assert.ok(page1 <= 1366, `the page is ${page1} px wide`);
  for (const col of [front, collisions]) {
    const right = await page.$eval(`#table1 thead th:nth-child(${col + 1})`, (th) => th.getBoundingClientRect().right);
    assert.ok(right <= 1366, `column ${heads[col]} ends at ${right} px`);
  }
  const rows = await table(page);
  assert.deepEqual(rows.map((r) => r[0]), ['#1 OVM', '#2 FVDM', '#3 IDM']);
  // OVM and IDM grow convexly (q shown with its sign); FVDM stays at the leader's noise level:
  // "no growth", no q beside it, whatever its curvature statistic says.
  assert.match(rows[0][front], /^convex \(q \+\d/);
  assert.match(rows[2][front], /^convex \(q \+\d/);
  assert.match(rows[1][front], /^no growth \([+−]\d+ % of its level\)$/);
  const fvdm = (await page.evaluate(() => window.platoonLab.panels()))[1].summary;
  assert.equal(fvdm.concavity.verdict, 'no-growth');
  assert.doesNotMatch(await page.locator(`${panel(2)} .facts`).innerText(), /q =|q \d|q \+/);
  // The paper has no Table 1 values for the classical models; fits read as formulas.
  for (const r of rows) {
    assert.equal(r[paper], '–');
    assert.doesNotMatch(r[fit], /-|\+ −|−x\/−|exp\(−x\/-/, r[fit]);
    assert.match(r[fit], /^−?\d.*·exp\(−?x\/\d[\d.]*\) [+−] \d/, r[fit]);
  }
  assert.match(await page.locator('#table1-reference').innerText(), /−10\.4·exp\(−x\/94\.29\) \+ 10\.56/);
  await page.locator('#overlay-box').screenshot({ path: screenshotPath('table1-figure7') });

  // Shared axes: every std plot reaches the field curve (7 m/s at car 95); unshared, FVDM's
  // plot fits its own 0.1 m/s curve so its shape can be seen.
  const shared = await page.evaluate(() => window.platoonLab.axes(1, 'std'));
  assert.ok(shared.y[1] >= 7, JSON.stringify(shared));
  await page.uncheck('#shared-axes');
  await page.waitForFunction(() => (window.platoonLab.axes(1, 'std')?.y[1] ?? 99) < 1);
  const own = await page.evaluate(() => window.platoonLab.axes(1, 'std'));
  assert.ok(own.y[1] < 1 && own.y[0] >= 0, JSON.stringify(own));
  // OVM's curve and the field curve are of one size: its axis keeps the field curve in.
  const ovm = await page.evaluate(() => window.platoonLab.axes(0, 'std'));
  assert.ok(ovm.y[1] >= 7, JSON.stringify(ovm));
  // Speed axes start at 0 (a run from standstill pads below 0 no more).
  for (const i of [0, 1, 2]) {
    for (const key of ['st', 'ss']) {
      const a = await page.evaluate(([n, k]) => window.platoonLab.axes(n, k), [i, key]);
      assert.ok(a.y[0] >= -0.5, `panel ${i + 1} ${key}: ${JSON.stringify(a)}`);
    }
  }
  await page.locator(panel(2)).screenshot({ path: screenshotPath('figure7-fvdm-unshared') });
  assert.deepEqual(errors, []);
  await context.close();
});

test('the paper comparison: the paper\'s Table 1 beside the lab\'s, the ranking note, one CSV writer', async () => {
  const { page, context, errors } = await lab.open('', { viewport: { width: 1366, height: 900 } });
  await ready(page);
  await page.click('#paper');
  await ready(page);
  const heads = await headings(page);
  const paper = heads.indexOf('paper');
  const rows = await table(page);
  assert.deepEqual(rows.map((r) => r[paper]), ['0.35 / 0.21', '0.47 / 0.39', '1.26 / 0.51', '0.67 / 0.26']);
  for (const r of rows) assert.match(r[heads.findIndex((h) => h.startsWith('front'))], /^concave \(q −\d/);
  const box = await page.$eval('.table-box', (b) => ({ scroll: b.scrollWidth, client: b.clientWidth }));
  assert.ok(box.scroll <= box.client, `Table 1 scrolls: ${box.scroll} > ${box.client}`);
  // The lab's ranking (seed-mean RMSE) against the paper's: a note exactly when they differ.
  const lab1 = rows.map((r, i) => [Number(r[heads.indexOf('seed-mean curve')].split(' / ')[0]), i]);
  const order = (xs) => xs.slice().sort((a, b) => a[0] - b[0]).map((x) => x[1]).join();
  const paperOrder = order([[0.35, 0], [0.47, 1], [1.26, 2], [0.67, 3]]);
  const note = page.locator('#table1-ranking');
  if (order(lab1) !== paperOrder) {
    assert.match(await note.innerText(), /^Ranked by RMSE, the lab gives .*; the paper #1 2D-IDM 0\.35 < #2 SDAM 0\.47 < #4 Insensitive 0\.67 < #3 KKW 1\.26\./);
    assert.match(await note.innerText(), /rank \d here, \d in the paper; per-seed RMSE \d\.\d\d ± \d\.\d\d m\/s over 20 seeds/);
  } else {
    assert.equal(await note.isHidden(), true);
  }
  await page.locator('#overlay-box').screenshot({ path: screenshotPath('table1-paper') });
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click('#table1-csv')]);
  assert.equal(dl.suggestedFilename(), 'table1.csv');
  const csv = readFileSync(await dl.path(), 'utf8').trim().split('\n');
  assert.equal(csv.length, 5);
  // The CLI's `reproduce --out` writes this header too (one writer: sim::table1_csv).
  assert.equal(csv[0], 'label,model,seeds,rmse,rmspe,rmspe_cars_2_n,rmse_per_seed_mean,rmse_per_seed_sd,rmspe_per_seed_mean,rmspe_per_seed_sd,rmspe_cars_2_n_per_seed_mean,rmspe_cars_2_n_per_seed_sd,verdict,curvature,curvature_se,fit_a,fit_x0,fit_y0,paper_rmse,paper_rmspe,collisions');
  const first = csv[1].split(',');
  assert.equal(first[0], '#1 2D-IDM');
  assert.equal(first[1], '2d-idm');
  assert.equal(first[2], '20');
  const s = (await page.evaluate(() => window.platoonLab.panels()))[0].summary;
  assert.equal(Number(first[3]), s.score.mean_curve.rmse);
  assert.equal(first[12], 'concave');
  assert.deepEqual(first.slice(18, 20), ['0.35', '0.21']);
  assert.deepEqual(errors, []);
  await context.close();
});

test('Figure 8 set-up: two cars, the traced car follows N, speed and gap against time are drawn', async () => {
  const { page, context, errors } = await lab.open('', { viewport: { width: 1366, height: 900 } });
  await ready(page);
  const details = page.locator(`${panel(1)} details.settings`).nth(1);
  await details.locator('summary').click();
  const traced = page.locator(`${panel(1)} .field[data-param="scenario.trace_cars"] input`);
  assert.equal(await traced.inputValue(), '10, 50, 95');
  const n = page.locator(`${panel(1)} .field[data-param="scenario.n_vehicles"] input`);
  await n.fill('2');
  await n.dispatchEvent('change');
  await page.waitForFunction(() => window.platoonLab.panels()[0].summary?.cars === 2);
  await ready(page);
  assert.equal(await traced.inputValue(), '2');
  const state = await page.evaluate(() => window.platoonLab.state());
  assert.deepEqual(state.panels[0].scenario.trace_cars, [2]);
  for (const key of ['st', 'gap', 'ss']) {
    const fig = page.locator(`${panel(1)} figure[data-plot="${key}"]`);
    assert.equal(await fig.isVisible(), true, key);
    const a = await page.evaluate((k) => window.platoonLab.axes(0, k), key);
    assert.ok(a, key);
    if (key !== 'ss') assert.ok(a.x[1] > 1000, `${key}: time axis ${JSON.stringify(a)}`);
  }
  // The gap of the 2D-IDM follower at 38 km/h is some metres to tens of metres, never below 0.
  const gap = await page.evaluate(() => window.platoonLab.axes(0, 'gap'));
  assert.ok(gap.y[0] >= 0 && gap.y[1] > 5 && gap.y[1] < 100, JSON.stringify(gap));
  assert.match(await page.locator(`${panel(1)} figure[data-plot="gap"] figcaption`).innerText(), /Figure 8/);
  await page.locator(`${panel(1)} figure[data-plot="st"]`).screenshot({ path: screenshotPath('figure8-speed') });
  await page.locator(`${panel(1)} figure[data-plot="gap"]`).screenshot({ path: screenshotPath('figure8-gap') });
  // Back to 95 cars: the default traced cars come back.
  await n.fill('95');
  await n.dispatchEvent('change');
  await page.waitForFunction(() => window.platoonLab.panels()[0].summary?.cars === 95);
  await ready(page);
  assert.equal(await traced.inputValue(), '10, 50, 95');
  assert.deepEqual(errors, []);
  await context.close();
});

test('the Figure 8 button: Newell\'s follower keeps one state, SDAM\'s wanders; the tooltip is the core\'s; Back restores the lab', async () => {
  const { page, context, errors } = await lab.open('', { viewport: { width: 1366, height: 900 } });
  await ready(page);
  const before = await page.evaluate(() => location.hash);
  assert.match(await page.getAttribute('#figure8', 'title'), /One follower of Newell and SDAM/);
  assert.match(await page.getAttribute('#paper', 'title'), /^2D-IDM, SDAM, KKW and Insensitive with 20 seeds each/);
  await page.focus('#figure8');
  await page.keyboard.press('Enter');
  await page.waitForFunction(() => window.platoonLab.panels().length === 2 && window.platoonLab.panels()[1].model === 'sdam');
  await ready(page);
  const [newell, sdam] = await page.evaluate(() => window.platoonLab.panels());
  assert.equal(newell.model, 'newell');
  for (const p of [newell, sdam]) {
    assert.equal(p.summary.cars, 2);
    assert.equal(p.summary.seeds.length, 20);
  }
  // Over the window (300–1500 s, after the start-up) Newell's follower drives at the leader's
  // constant speed (a single point in Figure 8c: std 0 up to rounding); SDAM's stochastic term
  // moves it by metres per second (Figure 8d: tests/paper.rs finds speed ranges of 3–6 m/s).
  assert.ok(newell.std[1] < 1e-6, `Newell's follower: std ${newell.std[1]} m/s`);
  assert.ok(sdam.std[1] > 0.3, `SDAM's follower: std ${sdam.std[1]} m/s`);
  const state = await page.evaluate(() => window.platoonLab.state());
  for (const p of state.panels) assert.deepEqual(p.scenario.trace_cars, [2]);
  for (const key of ['st', 'gap', 'ss']) {
    assert.equal(await page.locator(`${panel(2)} figure[data-plot="${key}"]`).isVisible(), true, key);
  }
  // The speed–spacing plane holds the window's states only, not the start-up from standstill:
  // on its own axes Newell's follower is one point, at the leader's 38 km/h and Newell's
  // spacing δ + v·τ ≈ 14 m (with the start-up, both axes would run from 0).
  if (await page.isChecked('#shared-axes')) {
    const draws = await page.evaluate(() => document.querySelector('#panels .panel').dataset.draws);
    await page.uncheck('#shared-axes');
    await page.waitForFunction((d) => document.querySelector('#panels .panel').dataset.draws !== d, draws);
  }
  const plane = await page.evaluate(() => window.platoonLab.axes(0, 'ss'));
  assert.ok(plane.y[0] > 30 && plane.y[1] < 46, `Newell's speed axis ${JSON.stringify(plane)}`);
  assert.ok(plane.x[0] > 10 && plane.x[1] < 20, `Newell's spacing axis ${JSON.stringify(plane)}`);
  await page.locator(`${panel(2)} figure[data-plot="ss"]`).screenshot({ path: screenshotPath('figure8-sdam-speed-spacing') });
  await page.goBack();
  await page.waitForFunction(() => window.platoonLab.panels().length === 1);
  await ready(page);
  assert.equal((await page.evaluate(() => window.platoonLab.panels()))[0].model, '2d-idm');
  assert.equal(await page.evaluate(() => location.hash), before);
  assert.deepEqual(errors, []);
  await context.close();
});

test('parameters in the paper\'s units: the IDM\'s v_max reads 120 km/h, is set and refused in km/h', async () => {
  const { page, context, errors } = await lab.open('', { viewport: { width: 1366, height: 900 } });
  await ready(page);
  await page.selectOption(`${panel(1)} select.model`, 'idm');
  await ready(page);
  await page.locator(`${panel(1)} details.settings`).first().locator('summary').click();
  const row = page.locator(`${panel(1)} .field[data-param="v_max"]`);
  const input = row.locator('input');
  assert.equal(await input.inputValue(), '120');
  assert.match(await row.locator('.unit').innerText(), /^km\/h/);
  await input.fill('100');
  await input.dispatchEvent('change');
  await page.waitForFunction(() => Math.abs(window.platoonLab.state().panels[0].spec.params.v_max - 100 / 3.6) < 1e-12);
  await ready(page);
  // The stored value is SI (the saved lab and the CLI's --set speak m/s); the form km/h.
  await input.fill('400');
  await input.dispatchEvent('change');
  const err = row.locator('.field-error');
  await err.waitFor({ state: 'visible' });
  assert.match(await err.innerText(), /400 km\/h is outside the allowed range 1\.8 to 360 km\/h/);
  assert.ok(Math.abs((await page.evaluate(() => window.platoonLab.state())).panels[0].spec.params.v_max - 100 / 3.6) < 1e-12);
  assert.deepEqual(errors, []);
  await context.close();
});

/** The width and height of a PNG file (its IHDR chunk). @param {Buffer} bytes */
function pngSize(bytes) {
  assert.equal(bytes.subarray(1, 4).toString('latin1'), 'PNG');
  return [bytes.readUInt32BE(16), bytes.readUInt32BE(20)];
}

/** Clicks `button` and gives the download's bytes. */
async function downloaded(page, button) {
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click(button)]);
  return { name: dl.suggestedFilename(), bytes: readFileSync(await dl.path()) };
}

/** The `width` and `height` of an SVG file's root, and its text elements' font sizes (px). */
async function svgSize(page, bytes) {
  return page.evaluate((t) => {
    const d = new DOMParser().parseFromString(t, 'image/svg+xml');
    const fonts = [...d.querySelectorAll('text')].map((e) => parseFloat(e.getAttribute('font-size') ?? 'NaN')).filter(Number.isFinite);
    return { width: Number(d.documentElement.getAttribute('width')), height: Number(d.documentElement.getAttribute('height')), fonts };
  }, bytes.toString('utf8'));
}

test('exports: a PNG at 3× its size on screen, or at the chosen export size (its text scaled, not stretched); SVG too; the choice is remembered', async () => {
  const { page, context, errors } = await lab.open('', { viewport: { width: 1366, height: 900 } });
  await ready(page);
  const std = `${panel(1)} figure[data-plot="std"]`;
  const box = await page.$eval(`${std} canvas`, (c) => [c.clientWidth, c.clientHeight]);
  // at the screen's aspect: 3 × the CSS box (this browser's devicePixelRatio is 1)
  assert.deepEqual(pngSize((await downloaded(page, `${std} button.png`)).bytes), [box[0] * 3, box[1] * 3]);
  const screenSvg = await svgSize(page, (await downloaded(page, `${std} button.svg`)).bytes);
  assert.deepEqual([screenSvg.width, screenSvg.height], box);
  // the overlay's too
  const ov = await page.$eval('#overlay', (c) => [c.clientWidth, c.clientHeight]);
  assert.deepEqual(pngSize((await downloaded(page, '#overlay-png')).bytes), [ov[0] * 3, ov[1] * 3]);
  // a chosen size, by keyboard: 1200 × 800 whatever the screen's box
  await page.focus('#export-size');
  await page.selectOption('#export-size', '1200x800');
  const png = await downloaded(page, `${std} button.png`);
  assert.equal(png.name, 'platoon-lab-1-2d-idm-std.png');
  assert.deepEqual(pngSize(png.bytes), [1200, 800]);
  assert.deepEqual(pngSize((await downloaded(page, '#overlay-png')).bytes), [1200, 800]);
  const chosen = await svgSize(page, (await downloaded(page, `${std} button.svg`)).bytes);
  assert.deepEqual([chosen.width, chosen.height], [1200, 800]);
  // drawn again at that size by the core, its text scaled with it (1200 px on a 600 px layout:
  // twice the screen's font), not a stretched bitmap of the screen's chart
  const big = Math.max(...chosen.fonts);
  const small = Math.max(...screenSvg.fonts);
  assert.ok(Math.abs(big / small - 2) < 0.01, `fonts ${small} px on screen, ${big} px at 1200 × 800`);
  // the screen's chart is back at the screen's size
  assert.deepEqual(await page.$eval(`${std} canvas`, (c) => [c.width, c.height]), box);
  // remembered in this browser
  await page.reload();
  await ready(page);
  assert.equal(await page.inputValue('#export-size'), '1200x800');
  assert.deepEqual(pngSize((await downloaded(page, `${std} button.png`)).bytes), [1200, 800]);
  await page.selectOption('#export-size', 'screen');
  assert.deepEqual(pngSize((await downloaded(page, `${std} button.png`)).bytes), [box[0] * 3, box[1] * 3]);
  assert.deepEqual(errors, []);
  await context.close();
});

test('the parameter map\'s PNG is 3× its size on screen as every plot\'s, its buttons named for it', async () => {
  const state = {
    version: 1, sharedAxes: true, reference: null,
    panels: [{ spec: { model: '2d-idm', params: {} }, scenario: { n_vehicles: 20, duration: 300, window: [100, 300], trace_cars: [20] }, seed: 1, seeds: 2 }],
  };
  const { page, context, errors } = await lab.open(`#lab=${encodeURIComponent(JSON.stringify(state))}`, { viewport: { width: 1366, height: 900 } });
  await ready(page);
  const d = page.locator(`${panel(1)} details[data-section="map"]`);
  await d.locator('summary').click();
  await page.locator(`${panel(1)} select[data-key="map_x"]`).selectOption('t1');
  await page.locator(`${panel(1)} select[data-key="map_y"]`).selectOption('t2');
  for (const [k, v] of [['map_x_lo', 0.3], ['map_x_hi', 0.9], ['map_x_n', 2], ['map_y_lo', 1], ['map_y_hi', 2], ['map_y_n', 2], ['map_seeds', 1]]) {
    await page.fill(`${panel(1)} [data-key="${k}"]`, String(v));
  }
  await page.locator(`${panel(1)} button.map-run`).click();
  await page.waitForFunction(() => window.platoonLab.calib(0)?.map?.status === 'done', null, { timeout: 60000 });
  await ready(page);
  const fig = `${panel(1)} figure[data-plot="map"]`;
  const box = await page.$eval(`${fig} canvas`, (c) => [c.clientWidth, c.clientHeight]);
  const png = page.getByRole('button', { name: 'PNG of the parameter map plot of panel #1', exact: true });
  const [dl] = await Promise.all([page.waitForEvent('download'), png.click()]);
  assert.deepEqual(pngSize(readFileSync(await dl.path())), [box[0] * 3, box[1] * 3]);
  assert.equal(await page.getByRole('button', { name: 'SVG of the parameter map plot of panel #1', exact: true }).count(), 1);
  assert.deepEqual(errors, []);
  await context.close();
});
