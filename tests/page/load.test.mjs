// The page under load: its main thread keeps answering and the browser's memory stays bounded
// while a paper comparison, a long calibration and a parameter map are started together and
// cancelled, cycle after cycle; and while a link holding a map of 10^4 cells is opened. The
// main thread is watched from inside the page (harness.mjs mainThreadProbe: a setTimeout ping
// every 50 ms and the Long Tasks API); the memory is the browser's, every process summed
// (harness.mjs browserMemory), and the main thread's wasm memory.
//
// Before the page drew in chunks (www/draws.js), took the shared axes' ranges from the worker,
// built a lab's panels one per task (their Calibrate and Map sections once opened) and kept
// long labs out of the address bar, the mixed load's cycles and the 10^4-cell link held the
// main thread for longer than ANSWER_MS (the page's timings are in docs/BENCHMARKS.md).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { browserMemory, favourMainThreads, mainThreadProbe, ready, startLab } from './harness.mjs';

let lab;
before(async () => {
  lab = await startLab();
});
after(async () => {
  await lab?.close();
});

const panel = (n) => `.panel[data-panel="${n}"]`;

/** The longest the main thread may keep the page from answering, ms: no task longer, and no
 *  50 ms ping later than this; the page now stays well inside it (docs/BENCHMARKS.md). */
const ANSWER_MS = 200;

/** Opens the page with the probe and its main thread favoured (harness.mjs favourMainThreads):
 *  on a small machine shared with builds, with the page's own engine workers and the browser's
 *  software raster, the operating system can keep the main thread waiting between and within
 *  tasks, and the test would measure the machine, not the page. */
async function openProbed() {
  const opened = await lab.open('', { init: mainThreadProbe });
  await ready(opened.page);
  favourMainThreads();
  return opened;
}

async function openSection(page, n, section) {
  const d = page.locator(`${panel(n)} details[data-section="${section}"]`);
  if (!(await d.evaluate((e) => e.open))) await d.locator('summary').click();
}

/** The main thread's record since the last call: `{late, longest, tasks}` (ms; `tasks` the
 *  long tasks' durations). */
async function answered(page) {
  // (a long task is reported after it ends: one more turn of the page's event loop)
  await page.evaluate(() => new Promise((resolve) => { setTimeout(resolve, 0); }));
  return page.evaluate(() => {
    const r = window.__probe.read();
    window.__probe.reset();
    return { late: Math.round(r.maxLate), longest: Math.max(0, ...r.tasks.map((t) => t[1])), tasks: r.tasks.map((t) => t[1]) };
  });
}

/** Bytes of the main thread's wasm memories (the page's instance for drawing, plans and
 *  searches; a wasm memory never shrinks, so this is the most it ever held). Found through the
 *  DevTools protocol, which the page need not help (it collects garbage first). */
async function mainWasmBytes(page) {
  const cdp = await page.context().newCDPSession(page);
  const { result: proto } = await cdp.send('Runtime.evaluate', { expression: 'WebAssembly.Memory.prototype' });
  const { objects } = await cdp.send('Runtime.queryObjects', { prototypeObjectId: proto.objectId });
  const { result } = await cdp.send('Runtime.callFunctionOn', {
    objectId: objects.objectId, functionDeclaration: 'function () { return this.reduce((n, m) => n + m.buffer.byteLength, 0); }', returnByValue: true,
  });
  await cdp.detach();
  return result.value;
}

/** The page's workers, once those it stopped have ended (a terminated worker is listed until
 *  its thread is gone): waits up to 10 s for them to close while more than `expected` are. */
async function liveWorkers(page, expected) {
  const deadline = Date.now() + 10000;
  while (page.workers().length > expected && Date.now() < deadline) {
    const closed = page.workers().map((w) => new Promise((resolve) => { w.once('close', resolve); }));
    await Promise.race([...closed, new Promise((resolve) => { setTimeout(resolve, 1000); })]);
  }
  return page.workers().length;
}

/**
 * One cycle of the mixed load: the Paper comparison button (four panels of 95 cars, 20 seeds
 * each), in panel 1 a calibration of 3000 evaluations and in panel 2 a map of 30 cells, all
 * started together; then everything cancelled: at once when `early` (the panels' runs still
 * going: their workers are stopped), else once results came back (the panels drawn, a
 * generation of the calibration and a cell of the map in).
 */
async function cycle(page, early) {
  await page.evaluate(() => { for (const el of document.querySelectorAll('.panel')) el.dataset.old = '1'; });
  await page.click('#paper');
  await page.locator(`${panel(4)}:not([data-old]), dialog.ask`).first().waitFor();
  if (await page.locator('dialog.ask').count()) await page.click('dialog.ask .ask-yes');
  await page.locator(`${panel(4)}:not([data-old])`).waitFor();
  await openSection(page, 1, 'calibrate');
  await page.locator(`${panel(1)} [data-key="budget"]`).fill('3000');
  // (2 seeds per evaluation: 3000 of 10 would be over the core's budget for one request)
  await page.locator(`${panel(1)} [data-key="seeds"]`).fill('2');
  await page.locator(`${panel(1)} button.calibrate`).click();
  await openSection(page, 2, 'map');
  await page.locator(`${panel(2)} select[data-key="map_y"]`).selectOption('');
  await page.locator(`${panel(2)} [data-key="map_x_n"]`).fill('30');
  await page.locator(`${panel(2)} button.map-run`).click();
  await page.waitForFunction(() => window.platoonLab.calib(0)?.running && window.platoonLab.calib(1)?.mapping);
  if (!early) {
    await page.waitForFunction(() => (window.platoonLab.calib(0)?.result?.evaluations ?? 0) > 0
      && (window.platoonLab.calib(1)?.map?.done ?? 0) > 0, null, { timeout: 60000 });
  }
  for (const b of await page.locator('.panel .progress:not([hidden]) button.cancel').all()) await b.click().catch(() => {});
  await page.locator(`${panel(1)} button.calib-cancel`).click();
  await page.locator(`${panel(2)} button.map-cancel:not([disabled])`).click().catch(() => {});
  await ready(page);
}

/**
 * Cycles after the warm-up one (which starts the workers and tiers up the code): each is 3.5–5 s
 * here (up to 18 s with builds beside), so not the 20 of the report that found the growth; six
 * show what grew there. Before the fixes the main thread's wasm memory grew from 14.0 to 40.8 MB
 * over these six (the charts of the replaced panels, freed only once the garbage collector came
 * round) and the browser's memory by 49–124 MB; since, the wasm memory grows by 1.2 MB (then
 * stays), and the browser's by 24–32 MB with no trend from cycle to cycle (garbage collected at
 * the engine's pace: with a collection forced before each reading it is flat within ±15 MB, and
 * was before the fixes too).
 */
const CYCLES = 6;
/** The browser's memory after each cycle, MB (the warm-up's first). */
const memory = [];
/** The main thread's wasm memory after the warm-up and after the last cycle, MB. */
const wasm = [];
/** The page's workers after each cycle, and how many it keeps (the engine's and the NGSIM
 *  section's). */
const workers = [];
let pool = 0;

test('a paper comparison, a 3000-evaluation calibration and a 30-cell map, started together and cancelled: the page keeps answering', async () => {
  const { page, context, errors } = await openProbed();
  pool = (await page.evaluate(() => window.platoonLab.workers())) + 1;
  await cycle(page, false);
  await answered(page);
  memory.push(browserMemory().total);
  wasm.push((await mainWasmBytes(page)) / 1e6);
  workers.push(await liveWorkers(page, pool));
  const records = [];
  for (let k = 0; k < CYCLES; k += 1) {
    await cycle(page, k % 2 === 0);
    records.push(await answered(page));
    memory.push(browserMemory().total);
    workers.push(await liveWorkers(page, pool));
  }
  wasm.push((await mainWasmBytes(page)) / 1e6);
  const shown = records.map((r, k) => `cycle ${k + 1}: ping ${r.late} ms late, longest task ${r.longest} ms`).join('; ');
  console.log(shown);
  console.log(`browser memory (MB): ${memory.map(Math.round).join(', ')}; main thread's wasm (MB): ${wasm.map((m) => m.toFixed(1)).join(' → ')}; workers: ${workers.join(', ')}`);
  for (const [k, r] of records.entries()) {
    assert.ok(r.late <= ANSWER_MS, `cycle ${k + 1}: a ping was ${r.late} ms late (${shown})`);
    assert.ok(r.longest <= ANSWER_MS, `cycle ${k + 1}: a task of ${r.longest} ms (${shown})`);
  }
  assert.deepEqual(errors, []);
  await context.close();
});

test('over the cycles the memory stays bounded and the workers stay the page\'s', () => {
  assert.equal(memory.length, CYCLES + 1, 'the cycles ran (the test above)');
  // 6 MB: above the 1.2–2.4 MB the page's instance grows by now, below the 27 MB of before
  const grew = wasm[1] - wasm[0];
  assert.ok(grew < 6, `the main thread's wasm memory grew by ${grew.toFixed(1)} MB over ${CYCLES} cycles (${wasm.map((m) => m.toFixed(1)).join(' → ')} MB)`);
  // 150 MB: above the 24–69 MB that the collector's pace leaves now (69 on a loaded machine),
  // below the 216 MB that the report's 36 MB per cycle would give
  const browser = Math.max(...memory.slice(1)) - memory[0];
  assert.ok(browser < 150, `the browser's memory grew by ${Math.round(browser)} MB (${memory.map(Math.round).join(', ')} MB)`);
  for (const [k, n] of workers.entries()) assert.ok(n <= pool, `${n} workers after cycle ${k}, the page keeps ${pool}`);
});

/** A lab of one small 2D-IDM panel holding a finished 2D map of 100 × 100 cells over T1 and
 *  T2 (an axis has at most 1000 values; rounded to 4 digits, so that the link stays under a
 *  browser's 2 MB). The cells are row by row, x fastest, as the core's sweep orders them. */
function bigMapState(nx = 100, ny = 100) {
  const r4 = (v) => Math.round(v * 1e4) / 1e4;
  const scenario = { n_vehicles: 20, duration: 300, window: [100, 300], trace_cars: [20] };
  const axis = (lo, hi, n) => Array.from({ length: n }, (_, i) => r4(lo + ((hi - lo) * i) / (n - 1)));
  const xs = axis(0.2, 2, nx);
  const ys = axis(0.5, 3, ny);
  const cells = Array.from({ length: nx * ny }, (_, i) => ({
    x: xs[i % nx], y: ys[Math.floor(i / nx)],
    rmse: r4(0.3 + 0.2 * Math.sin(i / 300) + (0.05 * ((i * 7919) % 13)) / 13), rmspe: 0.2, rmse_sd: 0.03, q: 0.5, verdict: 'concave',
    collisions: i % 997 === 0 ? 1 : 0,
  }));
  const request = {
    spec: { model: '2d-idm', params: {} }, x: { name: 't1', lo: 0.2, hi: 2, n: nx }, y: { name: 't2', lo: 0.5, hi: 3, n: ny },
    seeds: 2, seed: 1, reference: 'paper',
    scenario: { ...scenario, trajectory_interval: 0, trace_cars: [] },
  };
  return {
    version: 1,
    sharedAxes: true,
    reference: null,
    panels: [{
      spec: { model: '2d-idm', params: {} }, scenario, seed: 1, seeds: 2,
      calib: { map: { model: '2d-idm', request, x: { name: 't1', values: xs }, y: { name: 't2', values: ys }, done: nx * ny, seconds: 100, status: 'done', cells } },
    }],
  };
}

test('a link holding a map of 10^4 cells opens and its map draws while the page keeps answering; the address bar keeps its settings and best cell', async () => {
  const { page, context, errors } = await openProbed();
  const text = encodeURIComponent(JSON.stringify(bigMapState()));
  assert.ok(text.length < 2e6, `a link of ${text.length} characters`);
  // The link is followed as when pasted into the address bar; the record starts at its
  // hashchange (the browser's own taking of a 1.9 MB address comes before, not the page's).
  await page.evaluate((t) => {
    window.__link = `#lab=${t}`;
    window.addEventListener('hashchange', () => window.__probe.reset(), { capture: true, once: true });
  }, text);
  await page.evaluate(() => { location.hash = window.__link; });
  await page.waitForFunction(() => window.platoonLab.calib(0)?.map?.done === 10000, null, { timeout: 60000 });
  await ready(page);
  await openSection(page, 1, 'map');
  // drawn at the open section's size
  await page.waitForFunction(() => {
    const c = document.querySelector('.panel[data-panel="1"] canvas[data-plot="map"]');
    if (!c || c.clientWidth === 0 || c.width < c.clientWidth) return false;
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let ink = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] < 200) ink += 1;
    return ink > 2000;
  }, null, { timeout: 60000, polling: 100 });
  await ready(page);
  const r = await answered(page);
  console.log(`the 10^4-cell link: ping ${r.late} ms late, longest task ${r.longest} ms (long tasks: ${r.tasks.join(', ') || 'none'})`);
  assert.match(await page.locator(`${panel(1)} .map-status`).innerText(), /^10000 \/ 10000 cells/);
  assert.equal((await page.evaluate(() => window.platoonLab.state())).panels[0].calib.map.cells.length, 10000, 'Save JSON keeps the map');
  // writing a 1.9 MB address takes the browser 1.6–3.4 s of this thread: the address holds the
  // map's settings and best cell only (www/calib.js linkState), Save JSON every cell
  const hash = await page.evaluate(() => location.hash);
  assert.ok(hash.length < 8 * 1024, `an address of ${hash.length} characters`);
  const inLink = JSON.parse(decodeURIComponent(hash.replace(/^#lab=/, ''))).panels[0].calib.map;
  assert.equal(inLink.cells, undefined);
  assert.ok(Number.isFinite(inLink.best.rmse), JSON.stringify(inLink.best));
  assert.ok(r.late <= ANSWER_MS, `a ping was ${r.late} ms late`);
  assert.ok(r.longest <= ANSWER_MS, `a task of ${r.longest} ms`);
  assert.deepEqual(errors, []);
  await context.close();
});
