// Page tests of a calibration's identifiability: after a small 2D-IDM calibration the
// page profiles the fitted parameters on its workers; the verdicts, intervals and profiles are
// the CLI's `calibrate --json` for the same request bit for bit (the same core), each
// parameter has a badge and a profile plot, Cancel keeps the finished points, the saved lab
// reopens with the badges, and it all works from the keyboard. Screenshots go to artifacts/.
// The native CLI is built by `cargo build --bin platoon-lab` (PLATOON_LAB_BIN, or the target
// dirs tried below); without it the CLI comparison fails naming the path.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { nativeCli, ready, screenshotPath, startLab } from './harness.mjs';

let lab;
before(async () => {
  lab = await startLab();
});
after(async () => {
  await lab?.close();
});

const panel = (n) => `.panel[data-panel="${n}"]`;

/** A lab link with one 2D-IDM panel on the paper's scenario (the CLI's calibrate runs it). */
function link(seeds = 2) {
  const state = { version: 1, sharedAxes: true, reference: null, panels: [{ spec: { model: '2d-idm', params: {} }, scenario: {}, seed: 1, seeds }] };
  return `#lab=${encodeURIComponent(JSON.stringify(state))}`;
}

async function openCalibrate(page) {
  const d = page.locator(`${panel(1)} details[data-section="calibrate"]`);
  if (!(await d.evaluate((e) => e.open))) await d.locator('summary').click();
  await page.locator(`${panel(1)} [data-key="profile_points"]`).waitFor();
}

/** Sets the section for a fit of T1 and T2 (p fixed at the preset): K seeds, the budget. */
async function setUp(page, { seeds, budget, points, mode }) {
  const row = page.locator(`${panel(1)} table.free tr[data-param="p"] .free-on`);
  if (await row.isChecked()) await row.uncheck();
  for (const [key, v] of [['seeds', seeds], ['budget', budget], ['search_seed', 1], ['recheck_seeds', 2]]) {
    await page.locator(`${panel(1)} [data-key="${key}"]`).fill(String(v));
  }
  // the profile's fields from the keyboard: type the points, Tab to the mode, pick it
  const pts = page.locator(`${panel(1)} [data-key="profile_points"]`);
  await pts.focus();
  await page.keyboard.press('Control+A');
  await page.keyboard.type(String(points));
  await page.keyboard.press('Tab');
  const modeSel = page.locator(`${panel(1)} [data-key="profile_mode"]`);
  assert.equal(await modeSel.evaluate((e) => e === document.activeElement), true, 'Tab reaches the profile mode');
  await modeSel.selectOption(mode);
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

async function readDownload(download) {
  const chunks = [];
  for await (const c of await download.createReadStream()) chunks.push(c);
  return Buffer.concat(chunks).toString('utf8');
}

function hashState(url) {
  return JSON.parse(decodeURIComponent(new URL(url).hash.replace(/^#lab=/, '')));
}

test('a 2D-IDM fit is profiled on the workers: badges, one plot per parameter, the CLI’s verdicts bit for bit', async () => {
  const { page, context, errors, foreign } = await lab.open(link());
  await ready(page);
  await openCalibrate(page);
  // the core's defaults in the form
  assert.equal(await page.locator(`${panel(1)} [data-key="profile_points"]`).inputValue(), '15');
  await setUp(page, { seeds: 2, budget: 12, points: 4, mode: 'profile' });
  // Calibrate from the keyboard
  await page.locator(`${panel(1)} button.calibrate`).focus();
  await page.keyboard.press('Enter');
  await page.waitForFunction(() => window.platoonLab.calib(0)?.result?.status === 'done', null, { timeout: 240000 });
  const r = await page.evaluate(() => window.platoonLab.calib(0).result);
  assert.equal(r.profile.status, 'done');
  const rep = r.profile.report;
  // 2 parameters × 4 points × (1 + 5 × 1) evaluations
  assert.equal(rep.profile_budget, 6);
  assert.equal(rep.evaluations_total, 48);
  assert.ok(rep.profile_evaluations > 0 && rep.profile_evaluations <= 48, String(rep.profile_evaluations));
  assert.deepEqual(rep.identifiability.map((q) => q.name), ['t1', 't2']);
  for (const pr of rep.profile) assert.equal(pr.values.length, 4);
  // the CLI on the same request: the same calibration and the same profiles, bit for bit
  const out = JSON.parse(execFileSync(nativeCli(), ['calibrate', '--model', '2d-idm', '--reference', 'paper', '--free', 't1,t2',
    '--seeds', '2', '--budget', '12', '--seed', '1', '--recheck-seeds', '2', '--profile', '4', '--profile-mode', 'profile', '--json'],
  { maxBuffer: 1 << 26 }).toString());
  assert.deepEqual(r.best.params.map(([n, v]) => [n, v]), Object.entries(out.best.params));
  assert.equal(r.best.value, out.best.value);
  assert.deepEqual(rep.identifiability, out.identifiability);
  assert.deepEqual(rep.profile, out.profile);
  assert.deepEqual(rep.threshold, out.threshold);
  assert.equal(rep.profile_evaluations, out.profile_evaluations);
  // a badge beside each fitted value, its verdict the core's; advice where the core has one
  const rows = await page.$$eval(`${panel(1)} .calib-profile tbody tr`, (trs) => trs.map((tr) => ({
    name: tr.dataset.param, badge: tr.querySelector('.verdict-badge').textContent, advice: tr.querySelector('.profile-advice').textContent,
  })));
  assert.deepEqual(rows.map((x) => [x.name, x.badge]), rep.identifiability.map((q) => [q.name, q.verdict]));
  rows.forEach((x, i) => {
    const want = rep.advice[0][i];
    assert.equal(x.advice, want ?? '');
    if (x.badge === 'at bound') assert.match(x.advice, /widen .* or fix|fix .* off the bound/);
  });
  // one profile plot per parameter, drawn
  for (const name of ['t1', 't2']) {
    const f = await ink(page, `${panel(1)} canvas[data-plot="profile-s-${name}"]`);
    assert.ok(f > 0.02 && f < 0.9, `${name} profile ink ${f}`);
  }
  // exported like every plot: SVG named for the plot, its axes labelled with units
  const [download] = await Promise.all([page.waitForEvent('download'),
    page.getByRole('button', { name: 'SVG of the t1 profile plot of panel #1', exact: true }).click()]);
  assert.equal(download.suggestedFilename(), 'platoon-lab-1-2d-idm-profile-s-t1.svg');
  const chunks = [];
  for await (const c of await download.createReadStream()) chunks.push(c);
  const svg = Buffer.concat(chunks).toString('utf8');
  // (a small multiple's legend is left out: its caption says what the marks are)
  for (const want of ['t1 (s)', `t1 (s): ${rep.identifiability[0].verdict}`]) assert.ok(svg.includes(want), `${want} in the SVG`);
  assert.match(svg, /RMSE[^<]*\(m\/s\)/);
  assert.match(await page.locator(`${panel(1)} figure[data-plot="profile-s-t1"] .caption`).innerText(), /shaded the interval, dashed the threshold level, dotted the bounds/);
  const [png] = await Promise.all([page.waitForEvent('download'),
    page.getByRole('button', { name: 'PNG of the t2 profile plot of panel #1', exact: true }).click()]);
  assert.equal(png.suggestedFilename(), 'platoon-lab-1-2d-idm-profile-s-t2.png');
  // the badges are reachable from the keyboard, each with its meaning
  const badge = page.locator(`${panel(1)} .calib-profile .verdict-badge`).first();
  await badge.focus();
  assert.ok((await badge.getAttribute('title')).length > 10);
  // the profile is part of the saved result: Save JSON keeps its points, the link its verdicts
  const saved = hashState(page.url()).panels[0].calib.result;
  assert.deepEqual(saved.profile.report.identifiability, rep.identifiability);
  assert.deepEqual(saved.profile.report.threshold, rep.threshold);
  assert.equal(saved.profile.report.profile, undefined);
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click('#export-state')]);
  const file = await readDownload(dl);
  assert.deepEqual(JSON.parse(file).panels[0].calib.result.profile.report.profile, rep.profile);
  await page.locator(`${panel(1)} details[data-section="calibrate"]`).screenshot({ path: screenshotPath('calib-profile') });
  // the link reopens with the badges; the saved file with the badges and the plots
  const again = await lab.open(new URL(page.url()).hash);
  await ready(again.page);
  await openCalibrate(again.page);
  const badgesOf = (pg) => pg.$$eval(`${panel(1)} .calib-profile .verdict-badge`, (b) => b.map((e) => e.textContent));
  assert.deepEqual(await badgesOf(again.page), rep.identifiability.map((q) => q.verdict));
  assert.equal(await again.page.locator(`${panel(1)} [data-key="profile_points"]`).inputValue(), '4');
  assert.equal(await again.page.locator(`${panel(1)} .calib-profile-plots`).isHidden(), true);
  assert.deepEqual(again.errors, []);
  await again.context.close();
  const fromFile = await lab.open(`#lab=${encodeURIComponent(file)}`);
  await ready(fromFile.page);
  await openCalibrate(fromFile.page);
  assert.deepEqual(await badgesOf(fromFile.page), rep.identifiability.map((q) => q.verdict));
  assert.ok(await ink(fromFile.page, `${panel(1)} canvas[data-plot="profile-s-t2"]`) > 0.02);
  assert.deepEqual(fromFile.errors, []);
  await fromFile.context.close();
  assert.deepEqual(errors, []);
  assert.deepEqual(foreign, []);
  await context.close();
});

test('Cancel during the profile keeps the points finished; the calibration stays done', async () => {
  const { page, context, errors } = await lab.open(link());
  await ready(page);
  await openCalibrate(page);
  await setUp(page, { seeds: 2, budget: 10, points: 12, mode: 'profile' });
  await page.locator(`${panel(1)} button.calibrate`).click();
  // wait until some points of t1 are finished, then Cancel from the keyboard
  await page.waitForFunction(() => (window.platoonLab.calib(0)?.result?.profile?.report?.profile?.[0]?.values.length ?? 0) >= 4, null, { timeout: 240000 });
  const seen = await page.evaluate(() => window.platoonLab.calib(0).result.profile.report.profile[0].values.length);
  await page.locator(`${panel(1)} button.calib-cancel`).focus();
  await page.keyboard.press('Enter');
  await page.waitForFunction(() => window.platoonLab.calib(0)?.running === false, null, { timeout: 60000 });
  const r = await page.evaluate(() => window.platoonLab.calib(0).result);
  assert.equal(r.status, 'done');
  assert.equal(r.profile.status, 'cancelled');
  const kept = r.profile.report.profile.map((p) => p.values.length);
  assert.ok(kept[0] >= seen, `${kept[0]} points of t1 kept, ${seen} seen finished`);
  assert.ok(kept[0] + kept[1] < 24, `stopped before the end: ${kept}`);
  assert.ok(r.profile.report.profile_evaluations < r.profile.report.evaluations_total);
  assert.match(await page.locator(`${panel(1)} .calib-profile`).innerText(), /cancelled: the points finished are kept/);
  assert.equal((await page.locator(`${panel(1)} .calib-profile .verdict-badge`).count()), 2);
  // saved with the points kept (Save JSON)
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click('#export-state')]);
  const saved = JSON.parse(await readDownload(dl)).panels[0].calib.result.profile;
  assert.equal(saved.status, 'cancelled');
  assert.deepEqual(saved.report.profile.map((p) => p.values.length), kept);
  assert.deepEqual(errors, []);
  await context.close();
});
