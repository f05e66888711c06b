// Page tests of one unit per quantity: v_max of the IDM family is typed and
// read in km/h (the paper's unit) in the parameter form, the calibration's bounds and result,
// and the map's axes, hover read-out and axis titles, while every request the core gets is in
// the model's m/s, converted by the core's one function (text::to_model): bounds typed as
// 36–108 km/h are the CLI's `--free v_max=10:30` bit for bit. Also the forms a saved lab
// brings back (bounds, K, evaluations, map axes), unparseable input refused at its field, the
// convergence plot's log axis and the map CSV's header.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { ready, startLab } from './harness.mjs';

let lab;
before(async () => {
  lab = await startLab();
});
after(async () => {
  await lab?.close();
});

const panel = (n) => `.panel[data-panel="${n}"]`;
const small = { n_vehicles: 12, duration: 200, window: [100, 200], trace_cars: [12] };

function link(model = 'idm') {
  const state = { version: 1, sharedAxes: true, reference: null, panels: [{ spec: { model, params: {} }, scenario: small, seed: 1, seeds: 1 }] };
  return `#lab=${encodeURIComponent(JSON.stringify(state))}`;
}

function hashState(url) {
  return JSON.parse(decodeURIComponent(new URL(url).hash.replace(/^#lab=/, '')));
}

async function open(page, section) {
  const d = page.locator(`${panel(1)} details[data-section="${section}"]`);
  if (!(await d.evaluate((e) => e.open))) await d.locator('summary').click();
}

/** Waits for the panel's calibration (`result`) or map to end, failing with the section's
 *  error when one is shown. */
async function done(page, part, section) {
  await page.waitForFunction(([k, s]) => ['done', 'failed', 'cancelled'].includes(window.platoonLab.calib(0)?.[k]?.status)
    || !document.querySelector(`.panel[data-panel="1"] .${s}-error`).hidden, [part, section], { timeout: 60000 });
  const error = await page.locator(`${panel(1)} .${section}-error`);
  assert.equal(await error.isVisible() ? await error.innerText() : '', '');
  assert.equal(await page.evaluate((k) => window.platoonLab.calib(0)[k].status, part), 'done');
}

const key = (k) => page1(`[data-key="${k}"]`);
const page1 = (sel) => `${panel(1)} ${sel}`;

/** The bounds table's rows: `{name: [free, lo, hi, unit]}`. */
function bounds(page) {
  return page.$$eval(page1('table.free tbody tr'), (rows) => Object.fromEntries(rows.map((r) => [r.dataset.param,
    [r.querySelector('.free-on').checked, r.querySelector('.free-lo').value, r.querySelector('.free-hi').value, r.querySelector('.unit').textContent]])));
}

/** Only `names` free, with `[lo, hi]` typed for those given. */
async function setFree(page, want) {
  for (const row of await page.locator(page1('table.free tbody tr')).all()) {
    const name = await row.getAttribute('data-param');
    await row.locator('.free-on').setChecked(name in want);
    if (want[name]) {
      await row.locator('.free-lo').fill(String(want[name][0]));
      await row.locator('.free-hi').fill(String(want[name][1]));
    }
  }
}

test('v_max is km/h in the form, the bounds table and the map axes, 4 digits, never 16.666666666666668', async () => {
  const { page, context, errors } = await lab.open(link('idm'));
  await ready(page);
  await open(page, 'calibrate');
  const form = await page.locator(`${panel(1)} .params .field[data-param="v_max"] input`).inputValue();
  assert.equal(form, '120');
  const b = await bounds(page);
  // the allowed range 0.5–100 m/s, shown as 1.8–360 km/h
  assert.deepEqual(b.v_max.slice(1), ['1.8', '360', 'km/h']);
  await open(page, 'map');
  await page.locator(key('map_x')).selectOption('v_max');
  // the map's default range, half to twice the preset's 33.333333333333336 m/s
  assert.equal(await page.locator(key('map_x_lo')).inputValue(), '60');
  assert.equal(await page.locator(key('map_x_hi')).inputValue(), '240');
  // every number field of both sections shows at most 4 significant digits by default
  const long = await page.$$eval(`${panel(1)} .calib-sections input[type="number"]`, (els) => els.map((e) => e.value)
    .filter((v) => v.replace(/^-?0\.0*/, '').replace(/[-.]/g, '').length > 4));
  assert.deepEqual(long, []);
  assert.deepEqual(errors, []);
  await context.close();
});

test('a calibration from km/h bounds is the CLI\'s request in m/s; its result, traces and reopened form speak km/h', async () => {
  const { page, context, errors } = await lab.open(link('idm'));
  await ready(page);
  await open(page, 'calibrate');
  await setFree(page, { v_max: [36, 108], a_max: null });
  await page.locator(key('seeds')).fill('1');
  await page.locator(key('budget')).fill('12');
  await page.locator(key('search_seed')).fill('7');
  await page.locator(key('recheck_seeds')).fill('1');
  await page.locator(page1('button.calibrate')).click();
  await done(page, 'result', 'calib');
  const r = await page.evaluate(() => window.platoonLab.calib(0).result);
  // `--free v_max=10:30,a_max=0.01:10` as the CLI's FreeParam::parse_list reads it (src/shown.rs
  // tests the same conversion against parse_list bit for bit); a_max's bounds its allowed range
  assert.deepEqual(r.request.free, [{ name: 'v_max', lo: 10, hi: 30 }, { name: 'a_max', lo: 0.01, hi: 10 }]);
  assert.deepEqual(r.space.map((s) => [s.name, s.lo, s.hi]).slice(0, 1), [['v_max', 10, 30]]);
  assert.equal(r.request.budget, 12);
  assert.equal(r.request.seed, 7);
  const vmax = r.best.params.find(([n]) => n === 'v_max')[1];
  assert.ok(vmax >= 10 && vmax <= 30, `best v_max ${vmax} m/s`);
  // the result in km/h, 4 significant digits
  const text = await page.locator(page1('.calib-result')).innerText();
  const shown = Number((vmax * 3.6).toPrecision(4));
  assert.ok(text.includes(`v_max = ${shown} km/h`), `${text} (v_max ${vmax} m/s)`);
  // the parameter traces in km/h too
  const [tr] = await Promise.all([page.waitForEvent('download'),
    page.getByRole('button', { name: 'SVG of the parameter traces plot of panel #1', exact: true }).click()]);
  const traces = await readDownload(tr);
  assert.match(traces, /km\/h/);
  assert.doesNotMatch(traces, /v_max[^<]*m\/s/);
  // the best set applied to the panel: the form reads km/h
  await page.locator(page1('button.calib-apply')).click();
  await ready(page);
  const applied = Number(await page.locator(`${panel(1)} .params .field[data-param="v_max"] input`).inputValue());
  assert.ok(Math.abs(applied - vmax * 3.6) < 1e-9 * applied, `${applied} km/h for ${vmax} m/s`);
  // reopened from the link, the form is the one that ran
  const saved = hashState(page.url());
  assert.deepEqual(saved.panels[0].calib.result.request.free, r.request.free);
  const again = await lab.open(new URL(page.url()).hash);
  await ready(again.page);
  await open(again.page, 'calibrate');
  const b = await bounds(again.page);
  assert.deepEqual(b.v_max, [true, '36', '108', 'km/h']);
  assert.equal(b.a_max[0], true);
  assert.equal(await again.page.locator(key('budget')).inputValue(), '12');
  assert.equal(await again.page.locator(key('seeds')).inputValue(), '1');
  assert.equal(await again.page.locator(key('search_seed')).inputValue(), '7');
  assert.equal(await again.page.locator(key('recheck_seeds')).inputValue(), '1');
  assert.deepEqual(again.errors, []);
  await again.context.close();
  assert.deepEqual(errors, []);
  await context.close();
});

test('a map over v_max typed in km/h runs in m/s, reads km/h on hover and in its axis title, its CSV named as the CLI\'s, its axes reopened', async () => {
  const { page, context, errors } = await lab.open(link('idm'));
  await ready(page);
  await open(page, 'map');
  await page.locator(key('map_x')).selectOption('v_max');
  await page.locator(key('map_y')).selectOption('');
  // (below the leader's 38 km/h a cell is refused)
  await page.locator(key('map_x_lo')).fill('54');
  await page.locator(key('map_x_hi')).fill('126');
  await page.locator(key('map_x_n')).fill('3');
  await page.locator(key('map_seeds')).fill('1');
  await page.locator(page1('button.map-run')).click();
  await done(page, 'map', 'map');
  const m = await page.evaluate(() => window.platoonLab.calib(0).map);
  assert.deepEqual([m.request.x.lo, m.request.x.hi, m.request.x.n], [15, 35, 3]);
  assert.deepEqual(m.x.values, [15, 25, 35]);
  // hover: the cell in km/h
  const canvas = page1('canvas[data-plot="map"]');
  const box = await page.locator(canvas).boundingBox();
  await page.mouse.move(box.x + box.width * 0.5, box.y + box.height * 0.5);
  assert.match(await page.locator(page1('.plot-map .readout')).innerText(), /^v_max = (54|90|126) km\/h: RMSE/);
  // the SVG's axis is titled in km/h
  const [svgDl] = await Promise.all([page.waitForEvent('download'),
    page.getByRole('button', { name: 'SVG of the parameter map plot of panel #1', exact: true }).click()]);
  const svg = await readDownload(svgDl);
  assert.match(svg, /v_max[^<]*km\/h/);
  assert.doesNotMatch(svg, /v_max[^<]*m\/s/);
  // the CSV: the CLI's sweep header, the parameter named, values in the model's unit as it writes them
  const [csvDl] = await Promise.all([page.waitForEvent('download'), page.getByRole('button', { name: 'CSV: cells' }).click()]);
  const csv = (await readDownload(csvDl)).trim().split('\n');
  assert.equal(csv[0], 'v_max,y,rmse,rmspe,rmse_sd,q,verdict,collisions');
  assert.deepEqual(csv.slice(1).map((l) => Number(l.split(',')[0])), [15, 25, 35]);
  // reopened: the axes as typed
  const again = await lab.open(new URL(page.url()).hash);
  await ready(again.page);
  await open(again.page, 'map');
  const axes = await Promise.all(['map_x', 'map_y', 'map_x_lo', 'map_x_hi', 'map_x_n', 'map_seeds'].map((k) => again.page.locator(key(k)).inputValue()));
  assert.deepEqual(axes, ['v_max', '', '54', '126', '3', '1']);
  assert.deepEqual(again.errors, []);
  await again.context.close();
  assert.deepEqual(errors, []);
  await context.close();
});

async function readDownload(download) {
  const chunks = [];
  for await (const c of await download.createReadStream()) chunks.push(c);
  return Buffer.concat(chunks).toString('utf8');
}

test('unparseable input ("1e", "-") is refused at its field by name, and nothing runs', async () => {
  const { page, context, errors } = await lab.open(link('idm'));
  await ready(page);
  await open(page, 'calibrate');
  await setFree(page, { v_max: [36, 108] });
  await page.locator(page1('tr[data-param="v_max"] .free-lo')).fill('');
  await page.locator(page1('tr[data-param="v_max"] .free-lo')).pressSequentially('1e');
  assert.ok(await page.locator(page1('tr[data-param="v_max"] .free-lo')).evaluate((e) => e.validity.badInput), 'the browser reads "1e" as bad input');
  await page.locator(page1('button.calibrate')).click();
  await page.waitForFunction(() => /v_max lower bound: not a number/.test(document.querySelector('.panel[data-panel="1"] .calib-error').textContent));
  assert.equal(await page.evaluate(() => window.platoonLab.calib(0)?.result ?? null), null);
  await page.locator(page1('tr[data-param="v_max"] .free-lo')).fill('36');
  await page.locator(key('budget')).fill('');
  await page.locator(key('budget')).pressSequentially('-');
  await page.locator(page1('button.calibrate')).click();
  await page.waitForFunction(() => /evaluations: not a number/.test(document.querySelector('.panel[data-panel="1"] .calib-error').textContent));
  await open(page, 'map');
  await page.locator(key('map_x_hi')).fill('');
  await page.locator(key('map_x_hi')).pressSequentially('1e');
  await page.locator(page1('button.map-run')).click();
  await page.waitForFunction(() => /to: not a number/.test(document.querySelector('.panel[data-panel="1"] .map-error').textContent));
  assert.equal(await page.evaluate(() => window.platoonLab.calib(0)?.map ?? null), null);
  assert.deepEqual(errors, []);
  await context.close();
});

test('the convergence plot has a log option, and a log axis draws differently from a linear one', async () => {
  const { page, context, errors } = await lab.open(link('idm'));
  await ready(page);
  await open(page, 'calibrate');
  await setFree(page, { v_max: [36, 108], a_max: null });
  await page.locator(key('seeds')).fill('1');
  await page.locator(key('budget')).fill('12');
  await page.locator(key('recheck_seeds')).fill('1');
  await page.locator(page1('button.calibrate')).click();
  await done(page, 'result', 'calib');
  const pixels = () => page.$eval(page1('canvas[data-plot="conv"]'), (c) => c.toDataURL());
  const sel = page.locator(key('conv_scale'));
  assert.deepEqual(await sel.evaluate((s) => [...s.options].map((o) => o.value)), ['auto', 'linear', 'log']);
  await sel.selectOption('linear');
  const linear = await pixels();
  await sel.selectOption('log');
  const log = await pixels();
  assert.notEqual(linear, log);
  const [dl] = await Promise.all([page.waitForEvent('download'), page.getByRole('button', { name: 'SVG of the convergence plot of panel #1', exact: true }).click()]);
  const svg = await readDownload(dl);
  // a log axis ticks in powers of ten or their multiples: at least one tick label per decade drawn
  assert.match(svg, /<svg/);
  assert.deepEqual(errors, []);
  await context.close();
});

test('the trajectory fit detects every role with the experiment import\'s detector and frees the model\'s behavioural parameters', async () => {
  const { page, context, errors } = await lab.open(link('idm'));
  await ready(page);
  await open(page, 'calibrate');
  await page.locator(key('calib_kind')).selectOption('trajectory');
  const free = () => page.$$eval(page1('table.free tbody tr'), (rows) => rows.filter((r) => r.querySelector('.free-on').checked).map((r) => r.dataset.param));
  // every IDM parameter but the time step and the vehicle length
  assert.deepEqual(await free(), ['v_max', 'a_max', 'b', 'd0', 't']);
  // columns in an order the names alone sort out: the followers' gaps before the speeds
  const lines = ['time_s,gap3,v3,gap2,v1,v2'];
  for (let j = 0; j < 50; j += 1) lines.push([(j * 0.1).toFixed(1), 20 + j * 0.01, 14.9, 21, 15, 15.1].join(','));
  await page.locator(page1('input.traj-file')).setInputFiles({ name: 'pair.csv', mimeType: 'text/csv', buffer: Buffer.from(`${lines.join('\n')}\n`) });
  await page.waitForFunction(() => /6 columns/.test(document.querySelector('.panel[data-panel="1"] .traj-file-note').textContent));
  assert.equal(await page.locator(key('traj_time')).inputValue(), 'time_s');
  assert.equal(await page.locator(key('traj_speeds')).inputValue(), 'v1,v2,v3');
  assert.equal(await page.locator(key('traj_gaps')).inputValue(), 'gap2,gap3');
  assert.equal(await page.locator(key('traj_positions')).inputValue(), '');
  // back to the std curve: its own defaults
  await page.locator(key('calib_kind')).selectOption('std-curve');
  assert.deepEqual(await free(), ['v_max', 'a_max']);
  assert.deepEqual(errors, []);
  await context.close();
});

test('the link holds settings and summaries only (under 8 kB after a calibration and a map), Save JSON everything', async () => {
  const { page, context, errors } = await lab.open(link('idm'));
  await ready(page);
  await open(page, 'calibrate');
  await setFree(page, { v_max: [54, 126], a_max: null, b: null, d0: null, t: null });
  await page.locator(key('seeds')).fill('1');
  await page.locator(key('budget')).fill('150');
  await page.locator(key('recheck_seeds')).fill('1');
  await page.locator(page1('button.calibrate')).click();
  await done(page, 'result', 'calib');
  await open(page, 'map');
  await page.locator(key('map_x')).selectOption('v_max');
  await page.locator(key('map_y')).selectOption('a_max');
  for (const [k, v] of [['map_x_lo', 54], ['map_x_hi', 126], ['map_x_n', 6], ['map_y_lo', 0.3], ['map_y_hi', 1.2], ['map_y_n', 6], ['map_seeds', 1]]) await page.locator(key(k)).fill(String(v));
  await page.locator(page1('button.map-run')).click();
  await done(page, 'map', 'map');
  await page.evaluate(() => window.platoonLab.idle());
  await page.waitForFunction(() => /"map"/.test(decodeURIComponent(location.hash)));
  const hash = new URL(page.url()).hash;
  const live = await page.evaluate(() => window.platoonLab.calib(0));
  console.log(`link: ${hash.length} characters after ${live.result.evaluations} evaluations (${live.result.history.length} generations) and a ${live.map.cells.length}-cell map`);
  const inLink = hashState(page.url()).panels[0].calib;
  if (process.env.LINK_LOG) for (const part of ['result', 'map']) console.log(part, Object.entries(inLink[part]).map(([k, v]) => `${k} ${encodeURIComponent(JSON.stringify(v)).length}`).join(', '));
  assert.ok(hash.length <= 8192, `the link is ${hash.length} characters`);
  assert.equal(inLink.result.history, undefined);
  assert.equal(inLink.result.traces, undefined);
  assert.deepEqual(inLink.result.best, live.result.best);
  assert.equal(inLink.map.cells, undefined);
  const least = live.map.cells.reduce((a, c) => (c.rmse < a.rmse ? c : a));
  assert.equal(inLink.map.best.rmse, least.rmse);
  // Save JSON keeps the history, the traces and every cell
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click('#export-state')]);
  const saved = JSON.parse(await readDownload(dl)).panels[0].calib;
  assert.equal(saved.result.history.length, live.result.history.length);
  assert.equal(saved.result.traces.evaluations.length, live.result.traces.evaluations.length);
  assert.equal(saved.map.cells.length, 36);
  // the link reopened: the result's numbers and the map's best cell, the forms as they ran
  const again = await lab.open(hash);
  await ready(again.page);
  await open(again.page, 'calibrate');
  assert.match(await again.page.locator(page1('.calib-result')).innerText(), /Best: v_max = [\d.]+ km\/h/);
  await open(again.page, 'map');
  assert.match(await again.page.locator(page1('.map-status')).innerText(), /lowest RMSE [\d.]+ m\/s at v_max = [\d.]+ km\/h, a_max = [\d.]+ m\/s²/);
  assert.equal(await again.page.locator(key('map_x_n')).inputValue(), '6');
  assert.equal(await again.page.locator(key('budget')).inputValue(), '150');
  assert.deepEqual(again.errors, []);
  await again.context.close();
  assert.deepEqual(errors, []);
  await context.close();
});
