// The paired comparison under Table 1 (www/compare.js over the core's calib::compare): by
// keyboard, each panel's per-seed RMSE equals Table 1's for the same seeds (two independent
// paths: the panels' ensembles and the comparison's batch), the calibrated 2D-IDM beats the
// preset on both measures, a refusal and a cancel keep the last comparison.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { ready, screenshotPath, startLab } from './harness.mjs';

let lab;
before(async () => {
  lab = await startLab();
});
after(async () => {
  await lab?.close();
});

/** The paper's scenario, 6 seeds from 1: the preset 2D-IDM and the calibrated one (README). */
function link() {
  const panel = (params) => ({ spec: { model: '2d-idm', params }, scenario: {}, seed: 1, seeds: 6 });
  const state = {
    version: 1,
    sharedAxes: true,
    reference: null,
    panels: [panel({}), panel({ t1: 0.467, t2: 1.212, p: 0.0164 })],
  };
  return `#lab=${encodeURIComponent(JSON.stringify(state))}`;
}

const state = (page) => page.$eval('#compare-status', (e) => e.dataset.state);
async function finished(page) {
  await page.waitForFunction(() => ['done', 'error', 'cancelled'].includes(document.getElementById('compare-status')?.dataset.state ?? ''),
    null, { timeout: 120000 });
}
const rows = (page, table) => page.$$eval(`#compare .${table} tbody tr`, (rs) => rs.map((r) => [...r.cells].map((c) => c.textContent)));

test('by keyboard: each panel scored as Table 1 scores it, the calibrated set better on both measures', async () => {
  const { page, context, errors, foreign } = await lab.open(link());
  await ready(page, { status: 'ready' });
  await page.focus('#compare-seeds');
  await page.keyboard.press('Control+A');
  await page.keyboard.type('6');
  await page.keyboard.press('Tab'); // first seed: 1
  await page.keyboard.press('Tab');
  assert.equal(await page.evaluate(() => document.activeElement?.id), 'compare-run');
  await page.keyboard.press('Enter');
  await finished(page);
  assert.equal(await state(page), 'done', await page.textContent('#compare-status'));
  assert.match(await page.textContent('#compare-status'), /2 panels on seeds 1\.\.6 against paper, cars 1\.\.95/);
  const runs = await rows(page, 'compare-runs');
  assert.deepEqual(runs.map((r) => r[0]), ['#1 2D-IDM', '#2 2D-IDM']);
  const table1 = await page.$$eval('#table1 tbody tr', (rs) => rs.map((r) => [...r.cells].map((c) => c.textContent)));
  for (let i = 0; i < 2; i += 1) {
    // Table 1's per-seed RMSE "mean ± s.d." (2 decimals) against the comparison's (4).
    const [m1, s1] = table1[i][2].split('±').map(Number);
    const [, m2, s2] = runs[i][3].match(/mean ([\d.]+), s\.d\. ([\d.]+)/).map(Number);
    assert.ok(Math.abs(m1 - m2) <= 0.0051 && Math.abs(s1 - s2) <= 0.0051, `${table1[i][2]} vs ${runs[i][3]}`);
    assert.equal(runs[i][4], '0', 'collisions');
  }
  // The seed-mean RMSE: preset ≈ 0.48 m/s, calibrated ≈ 0.06 m/s (README's Table 1).
  assert.ok(Number(runs[0][1]) > 0.3 && Number(runs[1][1]) < 0.15, JSON.stringify(runs));
  const pairs = await rows(page, 'compare-pairs');
  assert.equal(pairs.length, 1);
  assert.equal(pairs[0][0], '#1 2D-IDM vs #2 2D-IDM');
  for (const cell of pairs[0].slice(1)) {
    const m = cell.match(/^\+([\d.]+) m\/s \[\+([\d.]+), \+([\d.]+)\], #2 2D-IDM better$/);
    assert.ok(m, cell);
    const [, d, lo, hi] = m.map(Number);
    assert.ok(lo <= d && d <= hi && lo > 0, cell);
  }
  await page.locator('#compare').screenshot({ path: screenshotPath('compare') });

  // A refusal names the field; the last comparison stays.
  await page.fill('#compare-seeds', '1');
  await page.click('#compare-run');
  assert.equal(await state(page), 'error');
  assert.match(await page.textContent('#compare-status'), /seeds.*at least 2/);
  assert.deepEqual(await rows(page, 'compare-pairs'), pairs);
  // Text the browser cannot read as a number ("1e") is refused by name, not read as empty.
  await page.fill('#compare-seeds', '');
  await page.locator('#compare-seeds').pressSequentially('1e');
  await page.click('#compare-run');
  assert.equal(await state(page), 'error');
  assert.match(await page.textContent('#compare-status'), /common seeds: not a number/);
  assert.deepEqual(await rows(page, 'compare-pairs'), pairs);

  // Cancel stops the workers; the last comparison stays.
  await page.fill('#compare-seeds', '400');
  await page.click('#compare-run');
  await page.waitForFunction(() => document.getElementById('compare-status')?.dataset.state === 'running');
  await page.click('#compare-cancel');
  await finished(page);
  assert.equal(await state(page), 'cancelled');
  assert.deepEqual(await rows(page, 'compare-pairs'), pairs);
  assert.deepEqual(errors, []);
  assert.deepEqual(foreign, []);
  await context.close();
});

test('panels of different scenarios are refused by name', async () => {
  const state0 = {
    version: 1,
    sharedAxes: true,
    reference: null,
    panels: [
      { spec: { model: 'idm', params: {} }, scenario: { n_vehicles: 12, duration: 400 }, seed: 1, seeds: 2 },
      { spec: { model: 'idm', params: {} }, scenario: { n_vehicles: 13, duration: 400 }, seed: 1, seeds: 2 },
    ],
  };
  const { page, context, errors } = await lab.open(`#lab=${encodeURIComponent(JSON.stringify(state0))}`);
  await ready(page, { status: 'ready' });
  await page.click('#compare-run');
  assert.equal(await state(page), 'error');
  assert.match(await page.textContent('#compare-status'), /#2 IDM’s scenario differs from #1 IDM’s/);
  assert.equal(await page.$$eval('#compare .compare-pairs', (t) => t.length), 0);
  assert.deepEqual(errors, []);
  await context.close();
});
