// Page tests of the experiment import (www/ngsim-experiment.js): an
// OpenACC-style file imports with only its speed columns as speeds and a window (the steady
// default, typed, dragged on Figure 5b), several per-vehicle files (headerless, different
// rates) merge on a common time base, and an import error stays visible until the user acts.
// Screenshots go to artifacts/experiment-*.png (look at them).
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

const VIEW = { viewport: { width: 1366, height: 900 } };
const OPENACC = new URL('../data/openacc-astazero-040719-platoon9.csv', import.meta.url);

async function shot(page, selector, name) {
  const box = await page.locator(selector).evaluate((el) => {
    const r = el.getBoundingClientRect();
    return { x: r.left + window.scrollX, y: r.top + window.scrollY, width: r.width, height: r.height };
  });
  await page.screenshot({ path: screenshotPath(name), fullPage: true, clip: box });
}

const idle = (page) => page.evaluate(() => window.platoonLab.ngsim.idle());
const experiment = (page) => page.evaluate(() => window.platoonLab.ngsim.experiment());
const curves = (page) => page.evaluate(() => window.platoonLab.ngsim.curves());

/** OpenACC's layout, Time, X1..3, SpeedDoppler1..3, Accel1..3, Spacing2..3 (bumper-to-bumper
 *  gaps, 4.5 m shorter than X(k−1) − X(k)): the leader drives 5 m/s for 20 s, 15 ± 0.3 m/s to
 *  100 s, then 25 m/s; car k adds k·0.1·sin t. */
function openaccStyle() {
  const rows = ['Time,X1,X2,X3,SpeedDoppler1,SpeedDoppler2,SpeedDoppler3,Accel1,Accel2,Accel3,Spacing2,Spacing3'];
  const x = [100, 80, 60];
  for (let i = 0; i < 1300; i += 1) {
    const t = i / 10;
    const lead = t < 20 ? 5 : t < 100 ? 15 + 0.3 * Math.sin(0.7 * t) : 25;
    const v = [0, 1, 2].map((k) => lead + k * 0.1 * Math.sin(t));
    for (let k = 0; k < 3; k += 1) x[k] += v[k] * 0.1;
    rows.push([t.toFixed(1), ...x.map((p) => p.toFixed(3)), ...v.map((s) => s.toFixed(4)),
      (-0.5 * Math.cos(t)).toFixed(4), '0.1', '-0.1', (x[0] - x[1] - 4.5).toFixed(3), (x[1] - x[2] - 4.5).toFixed(3)].join(','));
  }
  return Buffer.from(`${rows.join('\n')}\n`);
}

/** Car k's speed 10 + k·0.5·sin(0.5t) m/s at `hz`, as `t,x,v` lines without a header. */
function vehicleFile(k, hz, t0) {
  const lines = [];
  for (let i = 0; i <= 120 * hz; i += 1) {
    const t = t0 + i / hz;
    const x = 10 * t + k * (1 - Math.cos(0.5 * t));
    lines.push(`${t.toFixed(5)},${x.toFixed(4)},${(10 + k * 0.5 * Math.sin(0.5 * t)).toFixed(5)}`);
  }
  return Buffer.from(`${lines.join('\n')}\n`);
}

async function pick(page, files) {
  await page.setInputFiles('#ngsim .exp-only input', files);
  await page.waitForSelector('#ngsim .ngsim-experiment:not([hidden]) .exp-role');
  await idle(page);
}

test('an OpenACC-style file imports with only its speed columns as speeds and the steady window; a typed or dragged window is used', async () => {
  const { page, context, errors } = await lab.open('', VIEW);
  await ready(page, { ngsim: true });
  await pick(page, { name: 'acc.csv', mimeType: 'text/csv', buffer: openaccStyle() });
  let x = await experiment(page);
  const roles = Object.fromEntries(x.files[0].columns.map((c) => [c.name, c.role]));
  assert.deepEqual(roles, {
    Time: 'time', X1: 'position', X2: 'position', X3: 'position',
    SpeedDoppler1: 'speed', SpeedDoppler2: 'speed', SpeedDoppler3: 'speed',
    Accel1: 'acceleration', Accel2: 'acceleration', Accel3: 'acceleration', Spacing2: 'gap', Spacing3: 'gap',
  });
  // The pickers show the same roles.
  assert.equal(await page.inputValue('#ngsim .exp-role[data-column="Accel1"]'), 'acceleration');
  assert.deepEqual(x.order.map((c) => c.column), ['SpeedDoppler1', 'SpeedDoppler2', 'SpeedDoppler3']);
  assert.equal(x.result.window_source, 'steady');
  const [a, b] = x.result.window;
  assert.ok(Math.abs(a - 20) < 0.15 && Math.abs(b - 99.9) < 0.15, `${a}:${b}`);
  // The leader's std over the steady part is that of 0.3·sin(0.7t), about 0.3/√2 m/s.
  assert.ok(Math.abs(x.result.curve.std[0] - 0.3 / Math.SQRT2) < 0.01, `${x.result.curve.std[0]}`);
  assert.ok(await page.locator('#ngsim .exp-plot:not([hidden]) canvas.exp-leader').count());
  await shot(page, '#ngsim .ngsim-experiment', 'experiment-openacc-style');
  // Typed A:B.
  await page.fill('#ngsim .exp-window', '30:60');
  await page.press('#ngsim .exp-window', 'Enter');
  await page.locator('#ngsim .exp-window').blur();
  await idle(page);
  x = await experiment(page);
  assert.deepEqual(x.result.window, [30, 60]);
  assert.equal(x.result.window_source, 'given');
  assert.equal(x.result.curve.samples[0], 301);
  // Dragged across Figure 5b from t = 40 s to t = 80 s.
  await page.locator('#ngsim canvas.exp-leader').scrollIntoViewIfNeeded();
  const px = await page.evaluate(() => {
    const c = document.querySelector('#ngsim canvas.exp-leader');
    const r = c.getBoundingClientRect();
    return { left: r.left, top: r.top, dpr: c.width / c.clientWidth };
  });
  const at = (t) => page.evaluate((t) => window.platoonLab.ngsim.leaderPixel(t, 30), t);
  const [x40, y] = await at(40);
  const [x80] = await at(80);
  await page.mouse.move(px.left + x40 / px.dpr, px.top + y / px.dpr);
  await page.mouse.down();
  await page.mouse.move(px.left + x80 / px.dpr, px.top + y / px.dpr, { steps: 4 });
  await page.mouse.up();
  await idle(page);
  x = await experiment(page);
  assert.ok(Math.abs(x.result.window[0] - 40) < 1 && Math.abs(x.result.window[1] - 80) < 1, `${x.result.window}`);
  assert.match(await page.inputValue('#ngsim .exp-window'), /^\d+(\.\d)?:\d+(\.\d)?$/);
  await page.click('#ngsim .exp-add');
  await idle(page);
  const [c] = await curves(page);
  assert.equal(c.kind, 'experiment');
  assert.equal(c.std.length, 3);
  assert.deepEqual(c.source.files, ['acc.csv']);
  assert.deepEqual(c.source.columns, ['SpeedDoppler1', 'SpeedDoppler2', 'SpeedDoppler3']);
  assert.deepEqual(c.source.window, x.result.window);
  assert.equal(c.source.unit, 'm/s');
  await shot(page, '#ngsim .ngsim-curves', 'experiment-added');
  assert.deepEqual(errors, []);
  await context.close();
});

test('the real OpenACC AstaZero platoon 9 file: five speed columns, the steady part of the leader', async () => {
  const { page, context, errors } = await lab.open('', VIEW);
  await ready(page, { ngsim: true });
  await pick(page, { name: 'openacc-astazero-040719-platoon9.csv', mimeType: 'text/csv', buffer: readFileSync(OPENACC) });
  const x = await experiment(page);
  assert.deepEqual(x.order.map((c) => c.column), [1, 2, 3, 4, 5].map((k) => `SpeedDoppler${k}`));
  assert.deepEqual(x.files[0].columns.filter((c) => c.role === 'gap').map((c) => c.name), ['Spacing2', 'Spacing3', 'Spacing4', 'Spacing5']);
  assert.equal(x.result.window_source, 'steady');
  assert.ok(x.result.window[1] - x.result.window[0] > 250, `${x.result.window}`);
  assert.ok(x.result.curve.std[0] < 0.5);
  await shot(page, '#ngsim .ngsim-experiment', 'experiment-openacc-platoon9');
  assert.deepEqual(errors, []);
  await context.close();
});

test('several per-vehicle files (headerless, 30, 10 and 25 Hz) merge on a common time base, car order from the names and editable', async () => {
  const { page, context, errors } = await lab.open('', VIEW);
  await ready(page, { ngsim: true });
  await pick(page, [
    { name: 'car1.csv', mimeType: 'text/csv', buffer: vehicleFile(1, 30, 0) },
    { name: 'car3.csv', mimeType: 'text/csv', buffer: vehicleFile(3, 25, 0.2) },
    { name: 'car2.csv', mimeType: 'text/csv', buffer: vehicleFile(2, 10, 0.1) },
  ]);
  let x = await experiment(page);
  assert.ok(x.files.every((f) => f.headerless));
  for (const f of x.files) assert.deepEqual(f.columns.map((c) => c.role), ['time', 'position', 'speed'], f.name);
  assert.deepEqual(x.order.map((c) => x.files[c.file].name), ['car1.csv', 'car2.csv', 'car3.csv']);
  assert.ok(x.result.resampled);
  assert.match(x.result.notes.join(' '), /coarsest rate, car2\.csv's/);
  assert.match(await page.textContent('#ngsim .exp-facts'), /car1\.csv \(30 Hz\)/);
  // whole periods of sin(0.5t) in the window: car k's std is k·0.5/√2
  await page.fill('#ngsim .exp-window', `10:${(10 + 16 * Math.PI).toFixed(4)}`);
  await page.locator('#ngsim .exp-window').blur();
  await idle(page);
  x = await experiment(page);
  x.result.curve.std.forEach((s, i) => {
    const want = (i + 1) * 0.5 / Math.SQRT2;
    assert.ok(Math.abs(s - want) < 0.01 * want, `car ${i + 1}: ${s} vs ${want}`);
  });
  await shot(page, '#ngsim .ngsim-experiment', 'experiment-merged');
  // Car 3 moved forward by keyboard: Tab to its button, Enter.
  await page.focus('#ngsim .exp-car:nth-child(3) .exp-up');
  await page.keyboard.press('Enter');
  await idle(page);
  x = await experiment(page);
  assert.deepEqual(x.order.map((c) => x.files[c.file].name), ['car1.csv', 'car3.csv', 'car2.csv']);
  assert.deepEqual(x.result.curve.columns, ['car1.csv:3', 'car3.csv:3', 'car2.csv:3']);
  await page.click('#ngsim .exp-add');
  await idle(page);
  const [c] = await curves(page);
  assert.equal(c.std.length, 3);
  assert.deepEqual(c.source.files, ['car1.csv', 'car3.csv', 'car2.csv']);
  assert.deepEqual(errors, []);
  await context.close();
});

test('an import error stays visible until the user acts, and nothing else replaces it', async () => {
  const { page, context, errors } = await lab.open('', VIEW);
  await ready(page, { ngsim: true });
  await pick(page, { name: 'acc.csv', mimeType: 'text/csv', buffer: openaccStyle() });
  // Accel1 taken as a speed: refused with its line and column.
  await page.selectOption('#ngsim .exp-role[data-column="Accel1"]', 'speed');
  await idle(page);
  const text = () => page.textContent('#ngsim .exp-error .text');
  const first = await text();
  assert.match(first, /^acc\.csv:\d+:8: negative speed -0\.\d+ in column 'Accel1'/);
  // Every change to the two message boxes is recorded from here until the user acts: no
  // fixed wait, the record covers the whole time between (the checks, the screenshot, and
  // the page's own idle state twice over).
  await page.evaluate(() => {
    const seen = [];
    Object.assign(window, { messageChanges: seen });
    const watch = new MutationObserver((records) => {
      for (const r of records) seen.push(`${r.type} in ${/** @type {Element} */ (r.target).className || r.target.nodeName}`);
    });
    for (const sel of ['#ngsim .exp-error', '#ngsim .ngsim-error']) {
      watch.observe(document.querySelector(sel), { attributes: true, childList: true, subtree: true, characterData: true });
    }
  });
  await idle(page);
  assert.equal(await text(), first, 'still there, unchanged');
  assert.ok(await page.locator('#ngsim .exp-error:not([hidden])').count());
  assert.equal(await page.locator('#ngsim .ngsim-error:not([hidden])').count(), 0, 'no other message over it');
  assert.ok(await page.locator('#ngsim .exp-add[disabled]').count(), 'nothing to add');
  await shot(page, '#ngsim .ngsim-experiment', 'experiment-error');
  await idle(page);
  assert.deepEqual(await page.evaluate(() => window.messageChanges), [], 'nothing touched the messages before the user acted');
  // The user acts: Accel1 back to acceleration, and the error goes.
  await page.selectOption('#ngsim .exp-role[data-column="Accel1"]', 'acceleration');
  await idle(page);
  assert.equal(await page.locator('#ngsim .exp-error:not([hidden])').count(), 0);
  assert.equal((await experiment(page)).result.curve.cars, 3);
  // A window outside the record is refused naming the field, and stays too.
  await page.fill('#ngsim .exp-window', '500:600');
  await page.locator('#ngsim .exp-window').blur();
  await idle(page);
  assert.match(await text(), /^window: 500:600 s must lie inside the record 0:129\.9 s with start before end/);
  assert.deepEqual(errors, []);
  await context.close();
});

test('a reopened experiment curve re-runs on its files picked again: the saved roles, car order, unit and window, the same curve bit for bit', async () => {
  const files = [
    { name: 'car1.csv', mimeType: 'text/csv', buffer: vehicleFile(1, 30, 0) },
    { name: 'car2.csv', mimeType: 'text/csv', buffer: vehicleFile(2, 10, 0.1) },
    { name: 'car3.csv', mimeType: 'text/csv', buffer: vehicleFile(3, 25, 0.2) },
  ];
  const { page, context, errors } = await lab.open('', VIEW);
  await ready(page, { ngsim: true });
  await pick(page, files);
  // settings away from the detected ones: car 3 second, km/h, a typed window
  await page.focus('#ngsim .exp-car:nth-child(3) .exp-up');
  await page.keyboard.press('Enter');
  await idle(page);
  await page.selectOption('#ngsim .exp-unit', 'km/h');
  await idle(page);
  await page.fill('#ngsim .exp-window', '10.25:57.125');
  await page.locator('#ngsim .exp-window').blur();
  await idle(page);
  await page.click('#ngsim .exp-add');
  await idle(page);
  const [saved] = await curves(page);
  assert.deepEqual(saved.source.cars, [['car1.csv', '3'], ['car3.csv', '3'], ['car2.csv', '3']]);
  assert.equal(saved.source.unit, 'km/h');
  await page.waitForFunction(() => location.hash.includes('exp') || location.hash.length > 10);
  const hash = await page.evaluate(() => location.hash);

  // a fresh page from the link, the files picked again in another order
  const again = await lab.open(hash, VIEW);
  await ready(again.page, { ngsim: true });
  await again.page.waitForFunction(() => window.platoonLab.ngsim.curves().length === 1, null, { timeout: 20000 });
  await pick(again.page, [files[2], files[0], files[1]]);
  const x = await experiment(again.page);
  assert.deepEqual(x.order.map((c) => [x.files[c.file].name, c.column]), saved.source.cars);
  assert.equal(await again.page.inputValue('#ngsim .exp-unit'), 'km/h');
  assert.equal(await again.page.inputValue('#ngsim .exp-window'), '10.25:57.125');
  assert.deepEqual(x.result.window, saved.source.window);
  assert.deepEqual(x.result.curve.std, saved.std);
  assert.match(await again.page.textContent('#ngsim .ngsim-note'), /settings of the saved curve/);
  // other files keep the detected settings
  await pick(again.page, [files[0], files[1]]);
  const other = await experiment(again.page);
  assert.deepEqual(other.order.map((c) => other.files[c.file].name), ['car1.csv', 'car2.csv']);
  assert.equal(await again.page.inputValue('#ngsim .exp-window'), '');
  assert.deepEqual(errors, []);
  assert.deepEqual(again.errors, []);
  await again.context.close();
  await context.close();
});
