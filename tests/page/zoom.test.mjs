// Page tests of the time–space diagram as an instrument: zoom, pan and reset by
// mouse and by keyboard, each read back from the view in the saved state; a link with a view
// reopens at it, a bad one is refused by its field; "link views"; following a car by click and
// by its number; the detail re-run of a fine zoom equals the coarse record bit for bit where
// their samples coincide. Screenshots of a zoomed diagram and the follow plot go to artifacts/.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { ready as pageReady, screenshotPath, startLab } from './harness.mjs';

let lab;
before(async () => {
  lab = await startLab();
});
after(async () => {
  await lab?.close();
});

const panel = (n) => `.panel[data-panel="${n}"]`;
const traj = (n) => `${panel(n)} canvas[data-plot="traj"]`;
const small = { n_vehicles: 30, duration: 600, window: [200, 600], trace_cars: [30], trajectory_interval: 1 };

function link(panels, extra = {}) {
  const state = { version: 1, sharedAxes: true, reference: null, panels, ...extra };
  return `#lab=${encodeURIComponent(JSON.stringify(state))}`;
}
const idm = (more = {}) => ({ spec: { model: 'idm', params: {} }, scenario: small, seed: 1, seeds: 1, ...more });

/** The harness's ready(), then `panels` panels each drawn at least once. */
async function ready(page, panels = 1) {
  await pageReady(page);
  await page.waitForFunction((n) => [...document.querySelectorAll('.panel')].length === n
    && [...document.querySelectorAll('.panel')].every((p) => Number(p.dataset.draws) >= 1), panels, { timeout: 30000 });
}

/** The saved view of panel `i` (from the state the link holds). */
const viewOf = (page, i = 0) => page.evaluate((k) => window.platoonLab.state().panels[k].view ?? null, i);
/** What the diagram of panel `i` shows: `{x: [t0, t1] s, y: [x0, x1] km}`. */
const axes = (page, i = 0) => page.evaluate((k) => window.platoonLab.axes(k, 'traj'), i);

/** Centre of panel `n`'s plotting area in page coordinates, and its size (CSS px). */
async function plotArea(page, n) {
  await page.locator(traj(n)).scrollIntoViewIfNeeded();
  const box = await page.locator(traj(n)).boundingBox();
  const r = await page.evaluate((k) => {
    const c = document.querySelectorAll('.panel')[k].querySelector('canvas[data-plot="traj"]');
    const dpr = c.width / c.clientWidth;
    const chart = window.platoonLab.zoomRect(k);
    return chart.map((v) => v / dpr);
  }, n - 1);
  const [l, t, rr, b] = r;
  return { x: box.x + (l + rr) / 2, y: box.y + (t + b) / 2, w: rr - l, h: b - t, left: box.x + l, top: box.y + t };
}

/** A hash of a canvas' pixels. */
const pixelHash = (page, selector) => page.$eval(selector, (c) => {
  const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  let h = 2166136261;
  for (let i = 0; i < d.length; i += 4) h = Math.imul(h ^ d[i] ^ (d[i + 1] << 8) ^ (d[i + 2] << 16), 16777619);
  return h >>> 0;
});

const close = (a, b, tol, what) => assert.ok(Math.abs(a - b) <= tol, `${what}: ${a} vs ${b} (±${tol})`);

test('the wheel zooms at the cursor, a drag pans, shift-drag zooms to a box, double-click resets: each in the saved view', async () => {
  const { page, errors } = await lab.open(link([idm()]));
  await ready(page);
  assert.equal(await viewOf(page), null, 'the whole run at first');
  const whole = await axes(page);
  const a = await plotArea(page, 1);
  // the data under a point a quarter in from the left and the bottom
  const at = { x: a.left + a.w * 0.25, y: a.top + a.h * 0.75 };
  const t0 = whole.x[0] + (whole.x[1] - whole.x[0]) * 0.25;
  const x0 = whole.y[0] + (whole.y[1] - whole.y[0]) * 0.25;
  await page.mouse.move(at.x, at.y);
  const scrolled = await page.evaluate(() => window.scrollY);
  await page.mouse.wheel(0, -200);
  await page.waitForFunction(() => window.platoonLab.state().panels[0].view);
  const v = await viewOf(page);
  assert.equal(await page.evaluate(() => window.scrollY), scrolled, 'the page did not scroll');
  // 1.25^-2: the windows are 0.64 of the whole, the point under the cursor stays
  close((v.t[1] - v.t[0]) / (whole.x[1] - whole.x[0]), 0.64, 0.02, 'time zoom');
  close((v.x[1] - v.x[0]) / 1000 / (whole.y[1] - whole.y[0]), 0.64, 0.02, 'position zoom');
  close(v.t[0] + (v.t[1] - v.t[0]) * 0.25, t0, (whole.x[1] - whole.x[0]) * 0.01, 'the time under the cursor');
  close(v.x[0] / 1000 + (v.x[1] - v.x[0]) / 1000 * 0.25, x0, (whole.y[1] - whole.y[0]) * 0.01, 'the position under the cursor');
  // the axes are the view's (drawn again by the core)
  // (axes() reads the data a pixel inside the plot's edges: a few pixels' tolerance)
  const tPx = (v.t[1] - v.t[0]) / a.w;
  const xPx = (v.x[1] - v.x[0]) / a.h;
  await page.waitForFunction(([t, tol]) => Math.abs(window.platoonLab.axes(0, 'traj').x[0] - t) < tol, [v.t[0], 3 * tPx]);
  const shown = await axes(page);
  close(shown.x[1], v.t[1], 3 * tPx, 'the drawn time axis');
  close(shown.y[0] * 1000, v.x[0], 3 * xPx, 'the drawn position axis');

  // drag 100 px to the left: the view moves 100 px of time later
  const perPx = (v.t[1] - v.t[0]) / a.w;
  await page.mouse.move(a.x, a.y);
  await page.mouse.down();
  await page.mouse.move(a.x - 50, a.y, { steps: 3 });
  await page.mouse.move(a.x - 100, a.y, { steps: 3 });
  await page.mouse.up();
  const panned = await viewOf(page);
  close(panned.t[0], v.t[0] + 100 * perPx, perPx * 3, 'panned time');
  close(panned.t[1] - panned.t[0], v.t[1] - v.t[0], 1e-6, 'a pan keeps the width');
  close(panned.x[0], v.x[0], 1e-6, 'no vertical drag, no vertical pan');

  // shift-drag a box over the middle: the view becomes the box
  const sh = await axes(page);
  const dataAt = (fx, fy) => [sh.x[0] + (sh.x[1] - sh.x[0]) * fx, (sh.y[0] + (sh.y[1] - sh.y[0]) * fy) * 1000];
  await page.keyboard.down('Shift');
  await page.mouse.move(a.left + a.w * 0.4, a.top + a.h * 0.3);
  await page.mouse.down();
  await page.mouse.move(a.left + a.w * 0.5, a.top + a.h * 0.5, { steps: 3 });
  await page.mouse.move(a.left + a.w * 0.6, a.top + a.h * 0.7, { steps: 3 });
  await page.mouse.up();
  await page.keyboard.up('Shift');
  const boxed = await viewOf(page);
  const [tb0, xb1] = dataAt(0.4, 0.7);
  const [tb1, xb0] = dataAt(0.6, 0.3);
  close(boxed.t[0], tb0, (sh.x[1] - sh.x[0]) * 0.01, 'box start');
  close(boxed.t[1], tb1, (sh.x[1] - sh.x[0]) * 0.01, 'box end');
  close(boxed.x[0], xb0, (sh.y[1] - sh.y[0]) * 10, 'box bottom');
  close(boxed.x[1], xb1, (sh.y[1] - sh.y[0]) * 10, 'box top');
  await page.evaluate(() => new Promise((r) => { requestAnimationFrame(() => requestAnimationFrame(r)); }));
  await page.locator(traj(1)).screenshot({ path: screenshotPath('zoom-box') });

  // double-click: the whole run again, and the saved state has no view
  await page.mouse.dblclick(a.x, a.y);
  await page.waitForFunction(() => !window.platoonLab.state().panels[0].view);
  await page.waitForFunction((t) => Math.abs(window.platoonLab.axes(0, 'traj').x[1] - t) < 1, whole.x[1]);
  assert.deepEqual(errors, []);
  await page.context().close();
});

test('the keyboard on the focused diagram: + zooms, arrows pan, − zooms out, 0 and Escape reset', async () => {
  const { page, errors } = await lab.open(link([idm()]));
  await ready(page);
  const canvas = page.locator(traj(1));
  assert.equal(await canvas.getAttribute('tabindex'), '0');
  assert.match(await canvas.getAttribute('aria-label'), /\+ and −.*arrow keys.*Escape or 0/);
  const whole = await axes(page);
  const w = whole.x[1] - whole.x[0];
  await canvas.focus();
  await page.keyboard.press('+');
  const v = await viewOf(page);
  close(v.t[1] - v.t[0], 0.8 * w, w * 0.005, '+ zooms to 0.8');
  close((v.t[0] + v.t[1]) / 2, (whole.x[0] + whole.x[1]) / 2, w * 0.005, 'about the centre');
  await page.keyboard.press('ArrowLeft');
  const left = await viewOf(page);
  close(left.t[0], v.t[0] - 0.1 * (v.t[1] - v.t[0]), 1e-6, '← pans a tenth earlier');
  await page.keyboard.press('ArrowUp');
  const up = await viewOf(page);
  close(up.x[0], left.x[0] + 0.1 * (left.x[1] - left.x[0]), 1e-6, '↑ pans a tenth further');
  await page.keyboard.press('0');
  assert.equal(await viewOf(page), null, '0 resets');
  await page.keyboard.press('+');
  await page.keyboard.press('+');
  assert.ok(await viewOf(page));
  await page.keyboard.press('Escape');
  assert.equal(await viewOf(page), null, 'Escape resets');
  await page.keyboard.press('+');
  await page.keyboard.press('-');
  assert.equal(await viewOf(page), null, '− back out to the whole run is the whole run');
  // the page still scrolls with the arrows elsewhere: the keys belong to the focused plot only
  assert.deepEqual(errors, []);
  await page.context().close();
});

test('a link with a view reopens at it; a bad view is refused by its field', async () => {
  const view = { t: [100, 160], x: [400, 1400] };
  const { page, errors } = await lab.open(link([idm({ view })]));
  await ready(page);
  assert.deepEqual(await viewOf(page), view);
  const shown = await axes(page);
  close(shown.x[0], 100, 0.5, 'time from');
  close(shown.x[1], 160, 0.5, 'time to');
  close(shown.y[0], 0.4, 0.01, 'position from (km)');
  close(shown.y[1], 1.4, 0.01, 'position to (km)');
  const refused = await page.evaluate((text) => window.platoonLab.openLink(text),
    encodeURIComponent(JSON.stringify({ panels: [idm({ view: { t: [100, 100.2], x: [0, 100] } })] })));
  assert.equal(refused, false);
  const msg = await page.locator('#messages .message.error').last().textContent();
  assert.match(msg, /panels\[0\]\.view\.t: \[100, 100\.2\] is 0\.2 s long; the narrowest view is 10 model steps \(1 s/);
  assert.deepEqual(await viewOf(page), view, 'the lab shown stays');
  assert.deepEqual(errors.filter((e) => !/refused/.test(e)), []);
  await page.context().close();
});

test('"link views" zooms every panel together', async () => {
  const { page, errors } = await lab.open(link([idm(), idm({ spec: { model: 'ovm', params: {} } })]));
  await ready(page, 2);
  await page.locator('#link-views').check();
  await page.locator(traj(1)).focus();
  await page.keyboard.press('+');
  await page.keyboard.press('ArrowRight');
  const [a, b] = [await viewOf(page, 0), await viewOf(page, 1)];
  assert.ok(a && b);
  for (const k of ['t', 'x']) for (const i of [0, 1]) close(b[k][i], a[k][i], 1e-9 * Math.abs(a[k][i]) + 1e-9, `the second panel's ${k}[${i}]`);
  await page.waitForFunction(() => {
    const [p, q] = [window.platoonLab.axes(0, 'traj'), window.platoonLab.axes(1, 'traj')];
    return Math.abs(p.x[0] - q.x[0]) < 1e-6 && Math.abs(p.y[1] - q.y[1]) < 1e-9;
  });
  await page.locator('#link-views').uncheck();
  await page.locator(traj(2)).focus();
  await page.keyboard.press('0');
  assert.equal(await viewOf(page, 1), null);
  assert.deepEqual(await viewOf(page, 0), a, 'unlinked, the first keeps its view');
  assert.deepEqual(errors, []);
  await page.context().close();
});

test('linked views of runs of different lengths save views the core reads back', async () => {
  const short = { ...small, duration: 300, window: [100, 300] };
  const { page, errors } = await lab.open(link([idm(), idm({ scenario: short })]));
  await ready(page, 2);
  await page.locator('#link-views').check();
  await page.locator(traj(1)).focus();
  for (let i = 0; i < 4; i += 1) await page.keyboard.press('+');
  for (let i = 0; i < 12; i += 1) await page.keyboard.press('ArrowRight');
  const [a, b] = [await viewOf(page, 0), await viewOf(page, 1)];
  assert.ok(a.t[0] > 300, `the first panel's view is past the second's run: ${a.t}`);
  // shared axes: the shorter run's diagram spans the longer one's time, and so may its view
  close(b.t[0], a.t[0], 1e-6, 'the same window');
  const text = await page.evaluate(() => JSON.stringify(window.platoonLab.state()));
  assert.equal(await page.evaluate((t) => window.platoonLab.openLink(encodeURIComponent(t)), text), true, 'the link reopens');
  await ready(page, 2);
  close((await viewOf(page, 1)).t[0], b.t[0], 1e-9, 'the second panel reopens at its view');
  assert.deepEqual(errors, []);
  await page.context().close();
});

test('a click on a trajectory follows that car, and so does its number typed in the field', async () => {
  const { page, errors } = await lab.open(link([idm()]));
  await ready(page);
  const a = await plotArea(page, 1);
  const stdBefore = await pixelHash(page, `${panel(1)} canvas[data-plot="std"]`);
  await page.mouse.click(a.x, a.y);
  await page.waitForFunction(() => /Following car \d+/.test(document.querySelector('.follow-readout')?.textContent ?? ''));
  const text = await page.locator(`${panel(1)} .follow-readout`).textContent();
  const car = Number(text.match(/Following car (\d+)/)[1]);
  // the hover read-out at the same point names the same car
  await page.mouse.move(a.x + 1, a.y);
  await page.mouse.move(a.x, a.y);
  const hover = await page.locator(`${panel(1)} figure[data-plot="traj"] .readout`).textContent();
  assert.match(hover, new RegExp(`^car ${car} at`), hover);
  assert.equal(await page.locator(`${panel(1)} .follow-car`).inputValue(), String(car));
  // its point is ringed on the std plot (drawn again), and the follow plot has ink
  assert.notEqual(await pixelHash(page, `${panel(1)} canvas[data-plot="std"]`), stdBefore);
  assert.ok(await page.locator(`${panel(1)} .follow`).isVisible());
  const ink = await page.$eval(`${panel(1)} canvas.follow-plot`, (c) => {
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] < 200 || d[i + 1] < 200 || d[i + 2] < 200) n += 1;
    return n / (c.width * c.height);
  });
  assert.ok(ink > 0.01 && ink < 0.5, `the follow plot's ink ${ink}`);
  // by keyboard: the car number
  await page.locator(`${panel(1)} .follow-car`).fill('7');
  await page.locator(`${panel(1)} .follow-car`).press('Enter');
  await page.waitForFunction(() => /Following car 7 \(its leader: car 6\)/.test(document.querySelector('.follow-readout').textContent));
  await page.locator(`${panel(1)} .follow-car`).fill('31');
  await page.locator(`${panel(1)} .follow-car`).press('Enter');
  await page.waitForFunction(() => /There is no car 31: the platoon has cars 1 to 30/.test(document.querySelector('.follow-readout').textContent));
  assert.deepEqual(errors, []);
  await page.context().close();
});

test('a zoom finer than the record re-runs its window: the samples equal the coarse record where they coincide', async () => {
  const view = { t: [300, 330], x: [2000, 3000] };
  const { page, errors } = await lab.open(link([idm({ view })]));
  await ready(page);
  await page.waitForFunction(() => window.platoonLab.zoom?.(0)?.detail, null, { timeout: 20000 });
  const { coarse, detail } = await page.evaluate(() => window.platoonLab.zoom(0));
  assert.equal(coarse.interval, 1);
  assert.equal(detail.interval, 0.1, 'the IDM\'s step');
  // the window: the view and half a view on either side
  assert.deepEqual(detail.window, [285, 345]);
  assert.equal(detail.t.length, 601);
  const n = coarse.cars;
  let matched = 0;
  coarse.t.forEach((t, i) => {
    if (t < 285 || t > 345) return;
    const j = detail.t.indexOf(t);
    assert.ok(j >= 0, `coarse time ${t} in the re-run`);
    for (const k of ['x', 'v']) {
      for (let c = 0; c < n; c += 1) assert.ok(Object.is(coarse[k][i * n + c], detail[k][j * n + c]), `${k} of car ${c + 1} at ${t} s`);
    }
    matched += 1;
  });
  assert.equal(matched, 61);
  // the note says what was re-run
  await page.waitForFunction(() => /Detail: re-run 285–345 s every 0\.1 s/.test(document.querySelector('.zoom-note').textContent));
  // follow a car on the detailed view and look at it
  await page.locator(`${panel(1)} .follow-car`).fill('12');
  await page.locator(`${panel(1)} .follow-car`).press('Enter');
  await page.evaluate(() => new Promise((r) => { requestAnimationFrame(() => requestAnimationFrame(r)); }));
  await page.locator(`${panel(1)} figure[data-plot="traj"]`).screenshot({ path: screenshotPath('zoom-detail-follow') });
  // zooming in past ten model steps stops there, with a note
  await page.locator(traj(1)).focus();
  for (let i = 0; i < 20; i += 1) await page.keyboard.press('+');
  const v = await viewOf(page);
  close(v.t[1] - v.t[0], 1, 1e-9, 'ten steps of 0.1 s');
  assert.match(await page.locator(`${panel(1)} .zoom-note`).textContent(), /Zoom limit: the time axis stops at 1 s: 10 steps of the model's 0\.1 s/);
  assert.deepEqual(errors, []);
  await page.context().close();
});

test('the NGSIM lane diagram zooms and pans too; a drag takes no leader, a click still does', async () => {
  const { page, errors } = await lab.open('', { viewport: { width: 1500, height: 1000 } });
  await page.waitForFunction(() => window.platoonLab?.ngsim && document.getElementById('status')?.dataset.state !== 'loading', null, { timeout: 20000 });
  await page.evaluate(() => window.platoonLab.idle());
  await page.click('#ngsim .try-sample');
  await page.waitForFunction(() => window.platoonLab.ngsim.files()[0]?.view, null, { timeout: 60000 });
  await page.evaluate(() => window.platoonLab.ngsim.idle());
  const canvas = page.locator('#ngsim .lane-canvas');
  await page.waitForFunction(() => window.platoonLab.laneZoom);
  assert.match(await canvas.getAttribute('aria-label'), /\+ and −.*arrow keys.*Escape or 0/);
  const { full } = await page.evaluate(() => window.platoonLab.laneZoom());
  // the plot's left edge: where the whole lane's first time is drawn
  const [left] = await page.evaluate(([t]) => window.platoonLab.ngsim.laneChartPixel(t, 100), [full.t[0]]);
  await canvas.focus();
  await page.keyboard.press('+');
  let z = await page.evaluate(() => window.platoonLab.laneZoom().view);
  close(z.t[1] - z.t[0], 0.8 * (full.t[1] - full.t[0]), 1e-6, 'lane + zooms to 0.8');
  await page.keyboard.press('ArrowRight');
  const right = await page.evaluate(() => window.platoonLab.laneZoom().view);
  close(right.t[0], z.t[0] + 0.1 * (z.t[1] - z.t[0]), 1e-6, '→ pans a tenth later');
  // the diagram is drawn on the view: a data point's pixel moves with it
  await page.waitForFunction(([t, l]) => Math.abs(window.platoonLab.ngsim.laneChartPixel(t, 100)[0] - l) <= 1, [right.t[0], left]);
  // a drag pans and adds no platoon; the wheel zooms; Escape resets
  await canvas.scrollIntoViewIfNeeded();
  const box = await canvas.boundingBox();
  const cx = box.x + box.width / 2;
  const cy = box.y + box.height / 2;
  await page.mouse.move(cx, cy);
  await page.mouse.down();
  await page.mouse.move(cx - 60, cy, { steps: 4 });
  await page.mouse.up();
  z = await page.evaluate(() => window.platoonLab.laneZoom().view);
  assert.ok(z.t[0] > right.t[0], 'dragged left: later');
  await page.evaluate(() => window.platoonLab.ngsim.idle());
  assert.equal((await page.evaluate(() => window.platoonLab.ngsim.curves())).length, 0, 'a drag takes no leader');
  const scrolled = await page.evaluate(() => window.scrollY);
  await page.mouse.wheel(0, -100);
  const w = await page.evaluate(() => window.platoonLab.laneZoom().view);
  close(w.t[1] - w.t[0], (z.t[1] - z.t[0]) / 1.25, 1e-6, 'the wheel zooms');
  assert.equal(await page.evaluate(() => window.scrollY), scrolled);
  await page.locator('#ngsim .lane-canvas').screenshot({ path: screenshotPath('zoom-ngsim-lane') });
  await canvas.focus();
  await page.keyboard.press('Escape');
  assert.equal(await page.evaluate(() => window.platoonLab.laneZoom().view), null);
  // the click takes the vehicle as a leader and follows it, named by its Vehicle_ID as the
  // hover read-out names it
  await page.mouse.move(cx + 1, cy);
  await page.mouse.move(cx, cy);
  await page.waitForFunction(() => /vehicle \d+/.test(document.querySelector('#ngsim .lane-readout').textContent));
  const hovered = (await page.textContent('#ngsim .lane-readout')).match(/vehicle (\d+)/)[1];
  await page.mouse.click(cx, cy);
  await page.waitForFunction(() => window.platoonLab.ngsim.curves().length === 1, null, { timeout: 30000 });
  await page.waitForFunction((id) => new RegExp(`^Following vehicle ${id} \\(its leader: vehicle \\d+\\)`).test(document.querySelector('#ngsim .lane-follow-readout').textContent), hovered);
  assert.equal(await page.locator('#ngsim .lane-follow-id').inputValue(), hovered);
  // by keyboard: a Vehicle_ID typed in the field
  await page.locator('#ngsim .lane-follow-id').fill('30');
  await page.locator('#ngsim .lane-follow-id').press('Enter');
  await page.waitForFunction(() => /^Following vehicle 30 \(its leader: vehicle 29\)/.test(document.querySelector('#ngsim .lane-follow-readout').textContent), null, { timeout: 10000 })
    .catch(async (e) => { throw new Error(`${e.message}: the read-out says "${await page.textContent('#ngsim .lane-follow-readout')}"`); });
  await page.locator('#ngsim .lane-follow-id').fill('99999');
  await page.locator('#ngsim .lane-follow-id').press('Enter');
  await page.waitForFunction(() => /No vehicle 99999 on this lane/.test(document.querySelector('#ngsim .lane-follow-readout').textContent));
  await page.locator('#ngsim .lane-follow-id').fill('30');
  await page.locator('#ngsim .lane-follow-id').press('Enter');
  await page.evaluate(() => new Promise((r) => { requestAnimationFrame(() => requestAnimationFrame(r)); }));
  await page.locator('#ngsim .lane-follow').screenshot({ path: screenshotPath('zoom-ngsim-follow') });
  assert.deepEqual(errors, []);
  await page.context().close();
});
