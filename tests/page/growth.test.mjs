// A panel's Growth section (www/growth.js over src/web/growth.rs), by keyboard: Γ per
// link equals the ratios of the panel's own std curves (each seed's, then their mean and s.d.
// over seeds, as `std --json`), the IDM's Welch estimate matches its linear |H(jω)| within 3 %
// where the coherence is at least 0.99 (tests/growth.rs's tolerance), a refusal is shown at
// its field in the core's words and keeps the previous plot, and the occupancy's overlap
// distance is 0 against an identical panel and positive against another model; an imported
// experiment's Γ (the NGSIM section) is its std curve's ratios.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { execFileSync } from 'node:child_process';
import { nativeCli, ready, screenshotPath, startLab } from './harness.mjs';

let lab;
before(async () => {
  lab = await startLab();
});
after(async () => {
  await lab?.close();
});

/** The scenario: 12 cars, 4000 s, window 300–4000 s, OU leader noise 0.1 m/s, 10 s. */
const scenario = {
  n_vehicles: 12,
  duration: 4000,
  window: [300, 4000],
  perturbation: { kind: 'ornstein-uhlenbeck', sd: 0.1, correlation_time: 10 },
};
function link() {
  const state = {
    version: 1,
    sharedAxes: true,
    reference: null,
    panels: [
      { spec: { model: 'idm', params: {} }, scenario, seed: 1, seeds: 3 },
      { spec: { model: 'idm', params: {} }, scenario, seed: 1, seeds: 3 },
      { spec: { model: 'ovm', params: {} }, scenario, seed: 1, seeds: 1 },
    ],
  };
  return `#lab=${encodeURIComponent(JSON.stringify(state))}`;
}

/** Rows of a CSV text as arrays of numbers (empty cells NaN), header apart. */
function parse(text) {
  const [head, ...rows] = text.trim().split('\n');
  return { head: head.split(','), rows: rows.map((r) => r.split(',').map((c) => (c === '' ? NaN : Number(c)))) };
}

/** The CSV the button `sel` saves. */
async function csv(page, sel) {
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click(sel)]);
  return parse(readFileSync(await dl.path(), 'utf8'));
}

const P1 = '.panel[data-panel="1"] details.growth';
const transferDone = (page) => page.waitForFunction((s) => {
  const d = document.querySelector(s);
  return d && !d.classList.contains('busy') && d.querySelector('.growth-transfer-text')?.textContent;
}, P1, { timeout: 60000 });

test('Growth by keyboard: Γ from the std curves, the IDM transfer on its theory, refusals at the field, the overlap distance', async () => {
  const { page, context, errors, foreign } = await lab.open(link());
  await ready(page, { status: 'ready' });
  await page.focus(`${P1} summary`);
  await page.keyboard.press('Enter');
  await transferDone(page);

  // Γ: each seed's σᵢ/σᵢ₋₁ from the panel's own std curves CSV, their mean and s.d.
  const std = parse(await page.evaluate(() => window.platoonLab.curvesCsv(0)));
  const seedCols = std.head.map((h, j) => [h, j]).filter(([h]) => /seed/.test(h)).map(([, j]) => j);
  assert.equal(seedCols.length, 3, std.head.join(','));
  const gamma = await csv(page, `${P1} figure.plot-amplification button.csv`);
  assert.deepEqual(gamma.head, ['car', 'gamma_mean', 'gamma_sd', 'gamma_seed_1', 'gamma_seed_2', 'gamma_seed_3']);
  assert.equal(gamma.rows.length, 11);
  for (const [j, row] of gamma.rows.entries()) {
    assert.equal(row[0], j + 2);
    const ratios = seedCols.map((c) => std.rows[j + 1][c] / std.rows[j][c]);
    ratios.forEach((r, k) => assert.ok(Math.abs(row[3 + k] - r) <= 1e-12 * r, `car ${j + 2} seed ${k + 1}: ${row[3 + k]} vs ${r}`));
    const mean = ratios.reduce((a, b) => a + b) / 3;
    const sd = Math.sqrt(ratios.reduce((a, r) => a + (r - mean) ** 2, 0) / 2);
    assert.ok(Math.abs(row[1] - mean) <= 1e-12 && Math.abs(row[2] - sd) <= 1e-12, `car ${j + 2}: ${row} vs ${mean} ± ${sd}`);
  }
  const summary = await page.textContent(`${P1} .growth-summary`);
  const share = gamma.rows.filter((r) => r[1] > 1).length / 11;
  assert.match(summary, new RegExp(`mean Γ over 11 links ${(gamma.rows.reduce((a, r) => a + r[1], 0) / 11).toFixed(4)}; ${Math.round(100 * share)} % of the links above 1`));

  // The transfer from car 1 to car 2 with 409.6 s segments, typed into the fields.
  await page.focus(`${P1} input[data-growth="car"]`);
  await page.keyboard.press('Control+A');
  await page.keyboard.type('2');
  await page.keyboard.press('Tab');
  await page.keyboard.type('409.6');
  await page.keyboard.press('Enter');
  await transferDone(page);
  assert.match(await page.textContent(`${P1} .growth-transfer-text`), /17 half-overlapping segments of 409\.6 s \(4096 samples of 0\.1 s\)/);
  const tr = await csv(page, `${P1} figure.plot-transfer button.csv`);
  assert.deepEqual(tr.head, ['omega_rad_s', 'gain', 'phase_rad', 'coherence', 'theory_gain']);
  let checked = 0;
  for (const [w, gain, , coh, th] of tr.rows) {
    if (w >= 0.08 && w <= 0.5 && coh >= 0.99) {
      assert.ok(Math.abs(gain - th) / th < 0.03, `ω ${w}: ${gain} vs ${th}`);
      checked += 1;
    }
  }
  assert.ok(checked >= 20, `${checked} coherent frequencies`);
  const drawn = await page.$eval(`${P1} figure.plot-transfer canvas`, (c) => c.toDataURL());

  // Refusals at their field, in the core's words; the plot and its series stay.
  await page.fill(`${P1} input[data-growth="car"]`, '13');
  await page.press(`${P1} input[data-growth="car"]`, 'Enter');
  await page.waitForSelector(`${P1} .field[data-growth="car"] .field-error:not([hidden])`);
  assert.equal(await page.textContent(`${P1} .field[data-growth="car"] .field-error`), 'car 13: the transfer is to a follower, car 2 to 12');
  await page.fill(`${P1} input[data-growth="car"]`, '2');
  await page.fill(`${P1} input[data-growth="segment"]`, '3300');
  await page.press(`${P1} input[data-growth="segment"]`, 'Enter');
  await page.waitForSelector(`${P1} .field[data-growth="segment"] .field-error:not([hidden])`);
  assert.match(await page.textContent(`${P1} .field[data-growth="segment"] .field-error`), /segment/);
  assert.equal(await page.$eval(`${P1} figure.plot-transfer canvas`, (c) => c.toDataURL()), drawn);
  assert.deepEqual((await csv(page, `${P1} figure.plot-transfer button.csv`)).rows, tr.rows);
  // Text the browser cannot read as a number is refused at its field, not run as the default.
  await page.fill(`${P1} input[data-growth="segment"]`, '');
  await page.locator(`${P1} input[data-growth="segment"]`).pressSequentially('1e');
  await page.press(`${P1} input[data-growth="segment"]`, 'Enter');
  await page.waitForFunction((s) => /not a number/.test(document.querySelector(s)?.textContent ?? ''),
    `${P1} .field[data-growth="segment"] .field-error`);
  assert.equal(await page.$eval(`${P1} figure.plot-transfer canvas`, (c) => c.toDataURL()), drawn);

  // The occupancy of car 3: against the identical panel #2, distance 0; against the OVM, > 0.
  const distance = async (against) => {
    await page.selectOption(`${P1} select.growth-against`, { label: against });
    await page.fill(`${P1} input[data-growth="occupancy-car"]`, '3');
    await page.press(`${P1} input[data-growth="occupancy-car"]`, 'Enter');
    await page.waitForFunction(([s, a]) => (document.querySelector(s)?.textContent ?? '').includes(`to ${a} =`), [`${P1} .growth-distance`, against], { timeout: 60000 });
    return page.textContent(`${P1} .growth-distance`);
  };
  const same = await distance('#2 IDM');
  assert.match(same, /overlap distance to #2 IDM = 0\.0000 \(overlap distance 1 − Σ min\(p, q\)/);
  const other = await distance('#3 OVM');
  const d = Number(other.match(/= ([\d.]+)/)[1]);
  assert.ok(d > 0 && d <= 1, other);
  const occ = await csv(page, `${P1} figure.plot-occupancy button.csv`);
  assert.deepEqual(occ.head, ['spacing_lo_m', 'spacing_hi_m', 'speed_lo_m_s', 'speed_hi_m_s', 'count', 'against_count']);
  assert.equal(occ.rows.length, 40 * 40);

  await page.locator(P1).screenshot({ path: screenshotPath('growth') });
  assert.deepEqual(errors, []);
  assert.deepEqual(foreign, []);
  await context.close();
});

test('an imported experiment: Γ per link is its std curve\'s ratios, exported as CSV', async () => {
  const { page, context, errors } = await lab.open('', { viewport: { width: 1600, height: 1000 } });
  await page.waitForFunction(() => window.platoonLab?.ngsim && document.getElementById('status')?.dataset.state !== 'loading', null, { timeout: 20000 });
  await page.evaluate(() => window.platoonLab.ngsim.workerReady());
  const file = new URL('../data/openacc-astazero-040719-platoon9.csv', import.meta.url);
  await page.setInputFiles('#ngsim .exp-only input', { name: 'openacc-astazero-040719-platoon9.csv', mimeType: 'text/csv', buffer: readFileSync(file) });
  await page.waitForSelector('#ngsim .ngsim-experiment:not([hidden]) .exp-role');
  await page.evaluate(() => window.platoonLab.ngsim.idle());
  await page.click('#ngsim .exp-add');
  await page.evaluate(() => window.platoonLab.ngsim.idle());
  await page.waitForSelector('#ngsim figure.plot-ngsim-amplification:not([hidden])');
  const std = (await page.evaluate(() => window.platoonLab.ngsim.curves()))[0].std;
  assert.equal(std.length, 5);
  const g = await csv(page, '#ngsim figure.plot-ngsim-amplification button.csv');
  assert.deepEqual(g.head, ['car', 'gamma_mean', 'gamma_sd', 'gamma_seed_1']);
  assert.deepEqual(g.rows.map((r) => r[0]), [2, 3, 4, 5]);
  g.rows.forEach((r, j) => {
    assert.equal(r[1], std[j + 1] / std[j]);
    assert.ok(Number.isNaN(r[2]), 'one curve: no s.d.');
  });
  const share = g.rows.filter((r) => r[1] > 1).length / 4;
  assert.match(await page.textContent('#ngsim .ngsim-gamma-text'), new RegExp(`over 4 links .*; ${Math.round(100 * share)} % of the links above 1`));
  await page.locator('#ngsim figure.plot-ngsim-amplification').screenshot({ path: screenshotPath('growth-ngsim') });
  assert.deepEqual(errors, []);
  await context.close();
});

test('the Growth section is saved: a link reopens it open, with its fields, and estimates and bins the same numbers; a bad saved field is refused by name', async () => {
  const small = { n_vehicles: 6, duration: 900, window: [100, 900], perturbation: { kind: 'ornstein-uhlenbeck', sd: 0.1, correlation_time: 10 } };
  const state = (growth) => ({
    version: 1,
    sharedAxes: true,
    reference: null,
    panels: [
      { spec: { model: 'idm', params: {} }, scenario: small, seed: 1, seeds: 2, ...(growth ? { growth } : {}) },
      { spec: { model: 'ovm', params: {} }, scenario: small, seed: 1, seeds: 1 },
    ],
  });
  const { page, context, errors } = await lab.open(`#lab=${encodeURIComponent(JSON.stringify(state()))}`);
  await ready(page, { status: 'ready' });
  await page.click(`${P1} summary`);
  await transferDone(page);
  await page.fill(`${P1} input[data-growth="car"]`, '3');
  await page.fill(`${P1} input[data-growth="segment"]`, '204.8');
  await page.press(`${P1} input[data-growth="segment"]`, 'Enter');
  await page.waitForFunction((s) => /to car 3:/.test(document.querySelector(s)?.textContent ?? ''), `${P1} .growth-transfer-text`);
  await transferDone(page);
  await page.selectOption(`${P1} select.growth-against`, { label: '#2 OVM' });
  await page.fill(`${P1} input[data-growth="occupancy-car"]`, '4');
  await page.press(`${P1} input[data-growth="occupancy-car"]`, 'Enter');
  await page.waitForFunction((s) => /to #2 OVM =/.test(document.querySelector(s)?.textContent ?? ''), `${P1} .growth-distance`, { timeout: 60000 });
  const transfer = await csv(page, `${P1} figure.plot-transfer button.csv`);
  const occ = await csv(page, `${P1} figure.plot-occupancy button.csv`);
  const distance = await page.textContent(`${P1} .growth-distance`);
  // the occupancy's hover reads the cell under the cursor: its edges and samples
  const occBox = await page.locator(`${P1} figure.plot-occupancy canvas`).boundingBox();
  await page.mouse.move(occBox.x + occBox.width * 0.5, occBox.y + occBox.height * 0.5);
  assert.match(await page.textContent(`${P1} figure.plot-occupancy .readout`), /^spacing [\d.]+–[\d.]+ m, speed [\d.]+–[\d.]+ m\/s: \d+ samples? \([\d.e-]+ %\)$/);
  await page.waitForFunction(() => !window.platoonLab.savePending?.() && location.hash.includes('growth'));
  const hash = await page.evaluate(() => location.hash);
  const saved = JSON.parse(decodeURIComponent(hash.slice('#lab='.length)));
  assert.deepEqual(saved.panels[0].growth, { open: true, car: 3, segment: 204.8, occupancy_car: 4, against: 2, occupancy: true });
  assert.equal(saved.panels[1].growth, undefined, 'an untouched section is not saved');

  // The link reopens the section open, its fields as typed, and the same numbers.
  const again = await lab.open(hash);
  await ready(again.page, { status: 'ready' });
  await again.page.waitForFunction((s) => /to #2 OVM =/.test(document.querySelector(s)?.textContent ?? ''), `${P1} .growth-distance`, { timeout: 60000 });
  await transferDone(again.page);
  assert.equal(await again.page.$eval(P1, (d) => d.open), true);
  assert.equal(await again.page.inputValue(`${P1} input[data-growth="car"]`), '3');
  assert.equal(await again.page.inputValue(`${P1} input[data-growth="segment"]`), '204.8');
  assert.equal(await again.page.inputValue(`${P1} input[data-growth="occupancy-car"]`), '4');
  assert.deepEqual((await csv(again.page, `${P1} figure.plot-transfer button.csv`)).rows, transfer.rows);
  assert.deepEqual((await csv(again.page, `${P1} figure.plot-occupancy button.csv`)).rows, occ.rows);
  assert.equal(await again.page.textContent(`${P1} .growth-distance`), distance);
  assert.deepEqual(again.errors, []);
  await again.context.close();

  // A saved car outside the platoon, or the panel against itself: refused by JSON path.
  for (const [growth, path] of [[{ car: 7 }, 'panels[0].growth.car'], [{ against: 1 }, 'panels[0].growth.against']]) {
    const bad = await lab.open(`#lab=${encodeURIComponent(JSON.stringify(state(growth)))}`);
    await bad.page.waitForSelector('#messages .message', { timeout: 20000 });
    const text = await bad.page.locator('#messages .message').first().innerText();
    assert.ok(text.includes(path), `${path}: ${text}`);
    await bad.context.close();
  }
  assert.deepEqual(errors, []);
  await context.close();
});

test('Γ of the peak-to-peak speed: the panel\'s seeds run again on a worker, the CLI\'s `std --json` amplitude_ratio bit for bit, its axis and CSV named for it, and saved', async () => {
  const small = { n_vehicles: 6, duration: 900, window: [100, 900], perturbation: { kind: 'ornstein-uhlenbeck', sd: 0.1, correlation_time: 10 } };
  const state = { version: 1, sharedAxes: true, reference: null, panels: [{ spec: { model: 'idm', params: {} }, scenario: small, seed: 1, seeds: 3 }] };
  const { page, context, errors } = await lab.open(`#lab=${encodeURIComponent(JSON.stringify(state))}`);
  await ready(page, { status: 'ready' });
  await page.focus(`${P1} summary`);
  await page.keyboard.press('Enter');
  await transferDone(page);
  const stdGamma = await csv(page, `${P1} figure.plot-amplification button.csv`);
  await page.selectOption(`${P1} select.growth-measure`, 'amplitude');
  await page.waitForFunction((s) => /^Aᵢ\/Aᵢ₋₁: mean/.test(document.querySelector(s)?.textContent ?? ''), `${P1} .growth-summary`, { timeout: 60000 });
  const amp = await csv(page, `${P1} figure.plot-amplification button.csv`);
  assert.deepEqual(amp.head, ['car', 'amplitude_ratio_mean', 'amplitude_ratio_sd', 'amplitude_ratio_seed_1', 'amplitude_ratio_seed_2', 'amplitude_ratio_seed_3']);
  const out = JSON.parse(execFileSync(nativeCli(), ['std', '--model', 'idm', '--n', '6', '--duration', '900', '--window', '100:900',
    '--leader-noise', '0.1,10', '--seeds', '3', '--seed', '1', '--json'], { encoding: 'utf8' }));
  assert.deepEqual(amp.rows.map((r) => r[1]), out.amplitude_ratio);
  assert.deepEqual(amp.rows.map((r) => r[2]), out.amplitude_ratio_sd);
  // and the std's Γ is the CLI's `amplification`, a different series
  assert.deepEqual(stdGamma.rows.map((r) => r[1]), out.amplification);
  assert.notDeepEqual(out.amplitude_ratio, out.amplification);
  assert.match(await page.textContent(`${P1} figure.plot-amplification .caption`), /peak-to-peak/);
  // hovering the plot reads the link under the cursor: its ratio as the CSV has it, ± its s.d.
  const hoverText = async (fig) => {
    const box = await page.locator(`${P1} figure.${fig} canvas`).boundingBox();
    await page.mouse.move(box.x + box.width * 0.55, box.y + box.height * 0.5);
    return page.textContent(`${P1} figure.${fig} .readout`);
  };
  const read = await hoverText('plot-amplification');
  const m = read.match(/^car (\d+): Aᵢ\/Aᵢ₋₁ ([\d.]+) ± ([\d.]+)$/);
  assert.ok(m, read);
  const row = amp.rows.find((r) => r[0] === Number(m[1]));
  assert.equal(Number(m[2]), Number(row[1].toPrecision(4)), read);
  assert.equal(Number(m[3]), Number(row[2].toPrecision(2)), read);
  assert.match(await hoverText('plot-transfer'), /^ω [\d.]+ rad\/s: gain [\d.]+, coherence [\d.]+, linear \|H\| [\d.]+$/);
  await page.locator(`${P1} figure.plot-amplification`).screenshot({ path: screenshotPath('growth-amplitude') });
  await page.waitForFunction(() => location.hash.includes('measure'));
  const saved = JSON.parse(decodeURIComponent((await page.evaluate(() => location.hash)).slice('#lab='.length)));
  assert.equal(saved.panels[0].growth.measure, 'amplitude');
  assert.deepEqual(errors, []);
  await context.close();
});

test('a measured platoon in the Growth section: its transfer beside the panel\'s (the CLI\'s transfer --platoon bit for bit), its follower\'s occupancy against the panel\'s', async () => {
  const small = { n_vehicles: 6, duration: 900, window: [100, 900], perturbation: { kind: 'ornstein-uhlenbeck', sd: 0.1, correlation_time: 10 } };
  const state = { version: 1, sharedAxes: true, reference: null, panels: [{ spec: { model: 'idm', params: {} }, scenario: small, seed: 1, seeds: 1 }] };
  const { page, context, errors } = await lab.open(`#lab=${encodeURIComponent(JSON.stringify(state))}`);
  await ready(page, { status: 'ready' });
  await page.click(`${P1} summary`);
  await transferDone(page);
  const file = new URL('../data/openacc-astazero-040719-platoon9.csv', import.meta.url);
  await page.setInputFiles(`${P1} input.growth-file`, file.pathname);
  await page.waitForFunction((s) => /^Measured transfer from car 1 to car 2/.test(document.querySelector(s)?.textContent ?? ''), `${P1} .growth-measured-text`, { timeout: 60000 });
  assert.match(await page.textContent(`${P1} .growth-measured-note`), /openacc-astazero-040719-platoon9\.csv: 5 cars, 9055 samples/);
  const measured = await csv(page, `${P1} figure.plot-transfer-measured button.csv`);
  assert.deepEqual(measured.head, ['omega_rad_s', 'gain', 'phase_rad', 'coherence']);
  const out = JSON.parse(execFileSync(nativeCli(), ['transfer', '--platoon', file.pathname, '--time-col', 'Time',
    '--speed-cols', 'SpeedDoppler1,SpeedDoppler2,SpeedDoppler3,SpeedDoppler4,SpeedDoppler5', '--car', '2', '--json'], { encoding: 'utf8' }));
  assert.deepEqual(measured.rows.map((r) => r[0]), out.omega);
  assert.deepEqual(measured.rows.map((r) => r[1]), out.gain);
  assert.deepEqual(measured.rows.map((r) => r[3]), out.coherence);
  // the same car typed for the panel is the measured one's too
  await page.fill(`${P1} input[data-growth="car"]`, '3');
  await page.press(`${P1} input[data-growth="car"]`, 'Enter');
  await page.waitForFunction((s) => /^Measured transfer from car 2 to car 3/.test(document.querySelector(s)?.textContent ?? ''), `${P1} .growth-measured-text`, { timeout: 60000 });
  // the occupancy of car 3 against the measured car 3, on the same cells
  await page.selectOption(`${P1} select.growth-against`, { label: 'measured: openacc-astazero-040719-platoon9.csv' });
  await page.fill(`${P1} input[data-growth="occupancy-car"]`, '3');
  await page.press(`${P1} input[data-growth="occupancy-car"]`, 'Enter');
  await page.waitForFunction((s) => /to measured: openacc/.test(document.querySelector(s)?.textContent ?? ''), `${P1} .growth-distance`, { timeout: 60000 });
  const text = await page.textContent(`${P1} .growth-distance`);
  const d = Number(text.match(/= ([\d.]+)/)[1]);
  assert.ok(d > 0 && d <= 1, text);
  assert.match(text, /; \d+ and 9055 samples\./);
  assert.equal(await page.locator(`${P1} figure.plot-occupancy-other`).isVisible(), true);
  await page.locator(P1).screenshot({ path: screenshotPath('growth-measured') });
  assert.deepEqual(errors, []);
  await context.close();
});
