// A panel's Speed field section (www/field.js over src/web/field.rs), by
// keyboard: opened, the field of the panel's first seed is computed on an engine worker and
// drawn; its CSV is the CLI's `field --out` text and its cells the CLI's `field --json`
// numbers, bit for bit, for the paper's 95-car, 1500 s IDM run; the page's time for it is
// measured against the CLI's; the hover reads the cell under the cursor; a cell of 0 and a
// grid past the cells limit are refused at the field in the core's words and the plot stays;
// the section is saved with the lab, a link reopens it with the same field, and a tampered
// saved field is refused by its JSON path.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, readFileSync } from 'node:fs';
import { execFileSync } from 'node:child_process';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { nativeCli, ready, screenshotPath, startLab } from './harness.mjs';

let lab;
before(async () => {
  lab = await startLab();
});
after(async () => {
  await lab?.close();
});

/** The paper's run (every scenario setting its default: 95 cars, 1500 s), one seed. */
const state = (field) => ({
  version: 1,
  sharedAxes: true,
  reference: null,
  panels: [{ spec: { model: 'idm', params: {} }, scenario: {}, seed: 1, seeds: 1, ...(field ? { field } : {}) }],
});
const link = (field) => `#lab=${encodeURIComponent(JSON.stringify(state(field)))}`;

const F = '.panel[data-panel="1"] details.speed-field';
/** Waits until the section shows a field (not busy) whose summary matches `re`. */
const drawn = (page, re = /cells of/) => page.waitForFunction(([s, r]) => {
  const d = document.querySelector(s);
  return d && !d.classList.contains('busy') && new RegExp(r).test(d.querySelector('.field-summary')?.textContent ?? '')
    && !d.querySelector('figure.plot-field').hidden;
}, [F, re.source], { timeout: 60000 });

/** The text the button `sel` saves. */
async function saved(page, sel) {
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click(sel)]);
  return readFileSync(await dl.path(), 'utf8');
}

const median = (v) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)];

test('Speed field by keyboard: the CLI\'s field bit for bit, timed, the cell read out, refusals at the field', async () => {
  const { page, context, errors, foreign } = await lab.open(link());
  await ready(page, { status: 'ready' });
  await page.focus(`${F} summary`);
  await page.keyboard.press('Enter');
  await drawn(page);
  assert.equal(await page.$eval(F, (d) => d.open), true);

  // The CLI on the same run: its --out CSV text, and its --json cells.
  const dir = mkdtempSync(join(tmpdir(), 'field-'));
  const out = join(dir, 'cells.csv');
  const json = JSON.parse(execFileSync(nativeCli(), ['field', '--model', 'idm', '--seed', '1', '--json', '--out', out], { encoding: 'utf8', maxBuffer: 1 << 28 }));
  const csv = await saved(page, `${F} figure.plot-field button.csv`);
  assert.equal(csv, readFileSync(out, 'utf8'), 'the page\'s CSV is the CLI\'s field --out');
  const [head, ...rows] = csv.trim().split('\n');
  assert.equal(head, 't_start,t_end,x_start,x_end,speed,flow,density');
  const nt = json.t_edges.length - 1;
  const nx = json.x_edges.length - 1;
  assert.deepEqual([nt, json.cell], [150, [10, 100]]);
  assert.equal(rows.length, nt * nx);
  let occupied = 0;
  rows.forEach((r, k) => {
    const [i, j] = [Math.floor(k / nx), k % nx];
    const c = r.split(',');
    assert.deepEqual(c.slice(0, 4).map(Number), [json.t_edges[i], json.t_edges[i + 1], json.x_edges[j], json.x_edges[j + 1]]);
    ['speed', 'flow', 'density'].forEach((q, m) => {
      const v = json[q][i][j];
      assert.equal(c[4 + m] === '' ? null : Number(c[4 + m]), v, `${q}[${i}][${j}]`);
    });
    if (c[4] === '') return;
    occupied += 1;
    // Edie's q = k·v in every occupied cell
    const [speed, flow, density] = c.slice(4).map(Number);
    assert.ok(Math.abs(flow - density * speed) <= 1e-12 * Math.max(1, flow), `q = k·v in cell [${i}][${j}]: ${r}`);
  });
  assert.equal(occupied, json.occupied);
  assert.ok(occupied > 1000, `${occupied} occupied cells`);
  assert.match(await page.textContent(`${F} .field-summary`), new RegExp(`150 × ${nx} cells of 10 s × 100 m over 0–1500 s .* ${json.occupied} occupied`));
  assert.equal(await page.getAttribute(`${F} input[data-field="dt"]`, 'placeholder'), '10');

  // The page's time for the run and its field (on the worker) against the CLI's, each the
  // median of 5, measured one after the other: printed for docs/BENCHMARKS.md, not asserted
  // (a timing depends on the machine's load; the benchmark reports it).
  const page_ms = [];
  for (let k = 0; k < 5; k += 1) {
    await page.click(`${F} button.field-compute`);
    await drawn(page);
    page_ms.push(Number((await page.textContent(`${F} .field-summary`)).match(/run and field (\d+) ms/)[1]));
  }
  const native_ms = [];
  for (let k = 0; k < 5; k += 1) {
    const text = execFileSync(nativeCli(), ['field', '--model', 'idm', '--seed', '1'], { encoding: 'utf8', maxBuffer: 1 << 26 });
    const [, run, field] = text.match(/run ([\d.]+) s, field ([\d.]+) s/);
    native_ms.push(1000 * (Number(run) + Number(field)));
  }
  const ratio = median(page_ms) / median(native_ms);
  console.log(`speed field, 95 cars 1500 s IDM (run + field): page ${median(page_ms)} ms (${page_ms.join(', ')}), native ${median(native_ms).toFixed(1)} ms (${native_ms.map((v) => v.toFixed(1)).join(', ')}): ${ratio.toFixed(2)}×`);

  // The hover reads the cell under the cursor: its edges and its three quantities.
  const box = await page.locator(`${F} figure.plot-field canvas`).boundingBox();
  await page.mouse.move(box.x + box.width * 0.4, box.y + box.height * 0.5);
  const read = await page.textContent(`${F} figure.plot-field .readout`);
  assert.match(read, /^t [\d.]+–[\d.]+ s, x [\d.]+–[\d.]+ m: speed ([\d.]+ km\/h|–), flow ([\d.]+ veh\/h|–), density ([\d.]+ veh\/km|–)/);
  const [, t0, t1] = read.match(/^t ([\d.]+)–([\d.]+) s/).map(Number);
  assert.equal(t1 - t0, 10);
  const i = json.t_edges.indexOf(t0);
  const [, x0] = read.match(/x ([\d.]+)–/).map(Number);
  const j = json.x_edges.indexOf(x0);
  assert.ok(i >= 0 && j >= 0, read);
  const v = json.speed[i][j];
  if (v !== null) assert.ok(read.includes(`speed ${Number((v * 3.6).toPrecision(4))} km/h`), `${read} (${v} m/s)`);

  // Flow drawn instead: the plot changes, the CSV does not.
  const speedPlot = await page.$eval(`${F} canvas`, (c) => c.toDataURL());
  await page.selectOption(`${F} select.field-quantity`, 'flow');
  const flowPlot = await page.$eval(`${F} canvas`, (c) => c.toDataURL());
  assert.notEqual(flowPlot, speedPlot);
  assert.ok((await page.$$eval(`${F} select.field-quantity option`, (o) => o.map((x) => x.textContent))).join('|').includes('flow q = d(A)/|A| (veh/h)'));

  // A cell of 0 s, then a grid past the cells limit: refused at DT in the core's words, the
  // plot kept.
  await page.fill(`${F} input[data-field="dt"]`, '0');
  await page.press(`${F} input[data-field="dt"]`, 'Enter');
  const dtError = `${F} .field[data-field="dt"] .field-error`;
  await page.waitForFunction((s) => /the cell's DT is 0 s/.test(document.querySelector(s)?.textContent ?? ''), dtError);
  assert.equal(await page.textContent(dtError), "0:100: the cell's DT is 0 s; a cell's duration DT (s) and length DX (m) are finite numbers above 0");
  assert.equal(await page.$eval(`${F} canvas`, (c) => c.toDataURL()), flowPlot);
  await page.fill(`${F} input[data-field="dt"]`, '0.001');
  await page.press(`${F} input[data-field="dt"]`, 'Enter');
  await page.waitForFunction((s) => /1500000 time cells of 0.001 s/.test(document.querySelector(s)?.textContent ?? ''), dtError);
  assert.match(await page.textContent(dtError), /is more than the limit of 1000000 speed-field cells \(a 1000 × 1000 grid/);
  assert.equal(await page.$eval(`${F} canvas`, (c) => c.toDataURL()), flowPlot);

  await page.selectOption(`${F} select.field-quantity`, 'speed');
  await page.locator(F).screenshot({ path: screenshotPath('field') });
  assert.deepEqual(errors, []);
  assert.deepEqual(foreign, []);
  await context.close();
});

test('the Speed field section is saved: a link reopens it with the same field; a tampered saved field is refused by name', async () => {
  const { page, context, errors } = await lab.open(link());
  await ready(page, { status: 'ready' });
  await page.click(`${F} summary`);
  await drawn(page);
  await page.fill(`${F} input[data-field="dt"]`, '20');
  await page.fill(`${F} input[data-field="dx"]`, '250');
  await page.fill(`${F} input[data-field="from"]`, '300');
  await page.press(`${F} input[data-field="from"]`, 'Enter');
  await drawn(page, /cells of 20 s × 250 m over 300–1500 s/);
  await page.selectOption(`${F} select.field-quantity`, 'density');
  const csv = await saved(page, `${F} figure.plot-field button.csv`);
  const cells = csv.trim().split('\n').slice(1).map((r) => r.split(',').map(Number));
  assert.deepEqual([cells[0][0], cells.at(-1)[1], cells[0][1] - cells[0][0], cells[0][3] - cells[0][2]], [300, 1500, 20, 250]);
  assert.equal(cells.length % 60, 0, '60 time cells of 20 s in 300–1500 s');
  await page.waitForFunction(() => !window.platoonLab.savePending?.() && location.hash.includes('density'));
  const hash = await page.evaluate(() => location.hash);
  const s = JSON.parse(decodeURIComponent(hash.slice('#lab='.length)));
  assert.deepEqual(s.panels[0].field, { open: true, quantity: 'density', cell: [20, 250], window: [300, 1500] });

  const again = await lab.open(hash);
  await ready(again.page, { status: 'ready' });
  await drawn(again.page, /cells of 20 s × 250 m over 300–1500 s/);
  assert.equal(await again.page.$eval(F, (d) => d.open), true);
  assert.equal(await again.page.inputValue(`${F} input[data-field="dt"]`), '20');
  assert.equal(await again.page.inputValue(`${F} input[data-field="dx"]`), '250');
  assert.equal(await again.page.inputValue(`${F} select.field-quantity`), 'density');
  assert.equal(await saved(again.page, `${F} figure.plot-field button.csv`), csv);
  assert.deepEqual(again.errors, []);
  await again.context.close();

  for (const [field, path, words] of [
    [{ cell: [0, 100] }, 'panels[0].field.cell', "the cell's DT is 0 s"],
    [{ window: [0, 2000] }, 'panels[0].field.window', 'must lie inside the run 0:1500 s'],
    [{ quantity: 'occupancy' }, 'panels[0].field.quantity', 'not a quantity of the field'],
  ]) {
    const bad = await lab.open(link(field));
    await bad.page.waitForSelector('#messages .message', { timeout: 20000 });
    const text = await bad.page.locator('#messages .message').first().innerText();
    assert.ok(text.includes(path) && text.includes(words), `${path}: ${text}`);
    await bad.context.close();
  }
  assert.deepEqual(errors, []);
  await context.close();
});

test('at 390 px the open Speed field section runs off nothing: its fields wrap, the plot fits', async () => {
  const { page, context, errors } = await lab.open(link({ open: true }), { viewport: { width: 390, height: 800 } });
  await ready(page, { status: 'ready' });
  await drawn(page);
  const over = await page.evaluate(() => document.documentElement.scrollWidth - document.documentElement.clientWidth);
  assert.ok(over <= 0, `${over} px of horizontal overflow`);
  const box = await page.locator(`${F} figure.plot-field canvas`).boundingBox();
  assert.ok(box.x >= 0 && box.x + box.width <= 390, JSON.stringify(box));
  await page.locator(F).screenshot({ path: screenshotPath('field-390') });
  assert.deepEqual(errors, []);
  await context.close();
});

test('the NGSIM lane\'s speed field: a section under the lane diagram, the CLI\'s field --ngsim bit for bit, again for another lane', async () => {
  const dir = mkdtempSync(join(tmpdir(), 'platoon-lane-field-'));
  const file = join(dir, 'sample.txt');
  execFileSync(nativeCli(), ['export-ngsim', '--out', file]);
  const { page, context, errors } = await lab.open('', { viewport: { width: 1500, height: 1000 } });
  await ready(page, { status: 'ready' });
  await page.setInputFiles('#ngsim input.ngsim-input', file);
  await page.waitForFunction(() => window.platoonLab.ngsim.files()[0]?.view, null, { timeout: 60000 });
  await page.evaluate(() => window.platoonLab.ngsim.idle());
  const lane = async () => (await page.evaluate(() => window.platoonLab.ngsim.files()))[0].view.lane;
  const S = '#ngsim details.lane-field';
  await page.focus(`${S} summary`);
  await page.keyboard.press('Enter');
  const done = (l) => page.waitForFunction(([s, k]) => /cells of .* occupied/.test(document.querySelector(`${s} .lane-field-note`)?.textContent ?? '')
    && document.querySelector('#ngsim .lane-lane')?.value === String(k), [S, l], { timeout: 60000 });
  const check = async (l) => {
    await done(l);
    const csv = await saved(page, `${S} button.csv`);
    const json = JSON.parse(execFileSync(nativeCli(), ['field', '--ngsim', file, '--lane', String(l), '--json'], { encoding: 'utf8', maxBuffer: 1 << 26 }));
    const rows = csv.trim().split('\n').slice(1).map((r) => r.split(','));
    assert.equal(rows.length, (json.t_edges.length - 1) * (json.x_edges.length - 1));
    let occupied = 0;
    for (const c of rows) {
      const i = json.t_edges.indexOf(Number(c[0]));
      const j = json.x_edges.indexOf(Number(c[2]));
      ['speed', 'flow', 'density'].forEach((q, m) => assert.equal(c[4 + m] === '' ? null : Number(c[4 + m]), json[q][i][j], `lane ${l} ${q}[${i}][${j}]`));
      if (c[4] !== '') occupied += 1;
    }
    assert.equal(occupied, json.occupied);
    assert.ok(occupied > 10, `lane ${l}: ${occupied} occupied cells`);
    assert.match(await page.textContent(`${S} .lane-field-note`), new RegExp(`; ${json.occupied} occupied`));
  };
  const first = await lane();
  await check(first);
  await page.locator(`${S} figure`).screenshot({ path: screenshotPath('ngsim-lane-field') });
  // another lane: the open section follows it
  const lanes = await page.$$eval('#ngsim .lane-lane option', (o) => o.map((x) => Number(x.value)));
  const other = lanes.find((l) => l !== first);
  assert.ok(other !== undefined, `lanes ${lanes}`);
  await page.selectOption('#ngsim .lane-lane', String(other));
  await page.waitForFunction((k) => window.platoonLab.ngsim.files()[0]?.view?.lane === k, other, { timeout: 60000 });
  await check(other);
  assert.deepEqual(errors, []);
  await context.close();
});
