// Hostile and oversized input for the page: links, saved JSON files, reference and
// experiment CSVs. For each, the page stays responsive (a setTimeout ping measured in the page
// stays under 200 ms throughout), shows a refusal naming the field, keeps the lab it showed,
// and its address bar holds the state actually shown. Also: the security headers of the
// served files, and that the policy reaches the Web Workers.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { closeSync, ftruncateSync, mkdirSync, openSync, readFileSync, rmSync, writeFileSync, writeSync } from 'node:fs';
import { join } from 'node:path';
import { ARTIFACTS, ROOT, ready, screenshotPath, startLab } from './harness.mjs';
import { CSP, SECURITY_HEADERS } from './server.mjs';

let lab;
const TMP = join(ARTIFACTS, 'hostile-tmp');
before(async () => {
  lab = await startLab();
  mkdirSync(TMP, { recursive: true });
});
after(async () => {
  await lab?.close();
  rmSync(TMP, { recursive: true, force: true });
});

const panel = (n) => `.panel[data-panel="${n}"]`;
/** No task of the page's main thread may run longer than this (ms) while it refuses input:
 *  the page would not answer a ping for that long. Measured with the Long Tasks API (every
 *  main-thread task over 50 ms, with its duration) rather than a timer's lateness, which on a
 *  busy shared machine can reach hundreds of milliseconds with the page idle: the operating
 *  system's scheduling, not the page. */
const PING_MS = 200;

/** Starts recording the page's long tasks: `window.__lag` is the longest so far (ms). */
async function startPing(page) {
  await page.evaluate(() => {
    if (window.__lag !== undefined) return;
    window.__lag = 0;
    const watch = new PerformanceObserver((list) => {
      for (const e of list.getEntries()) window.__lag = Math.max(window.__lag, e.duration);
    });
    watch.observe({ type: 'longtask' });
    Object.assign(window, { lagObserver: watch });
  });
}

/** Lets the page settle before measuring: the plots redraw 150 ms after the last resize of
 *  #panels (www/main.js); the test watches the same resizes and waits for that debounce to
 *  pass since the last one (no fixed wait), then for the page to be idle. */
async function settle(page) {
  await page.evaluate(() => {
    if (window.resizes) return;
    const seen = { last: performance.now() };
    new ResizeObserver(() => { seen.last = performance.now(); }).observe(document.getElementById('panels'));
    Object.assign(window, { resizes: seen });
  });
  await page.waitForFunction(() => performance.now() - window.resizes.last > 150 + 50, null, { polling: 50, timeout: 30000 });
  await ready(page);
}

/** The longest main-thread task since the record was last reset, once the page is idle (the
 *  work the input started has ended). A long task's entry is queued for the observer when the
 *  task ends, before this evaluation's task runs; takeRecords() hands over the entries not yet
 *  delivered to its callback, so none is missed (no wait for the observer's turn). */
async function lag(page) {
  await page.evaluate(() => window.platoonLab.idle());
  return page.evaluate(() => {
    for (const e of window.lagObserver.takeRecords()) window.__lag = Math.max(window.__lag, e.duration);
    return window.__lag;
  });
}

/** Starts the record afresh (the entries of earlier tasks taken and dropped). */
async function measureIdle(page) {
  await startPing(page);
  await page.evaluate(() => { window.lagObserver.takeRecords(); window.__lag = 0; });
}

/** The lab in the address bar, decoded. */
async function hashState(page) {
  return page.evaluate(() => JSON.parse(decodeURIComponent(location.hash.replace(/^#lab=/, ''))));
}

/** Waits for a new error message (the count of messages grows) and returns its text. */
async function nextMessage(page, count) {
  await page.waitForFunction((n) => document.querySelectorAll('#messages .message').length > n, count);
  return page.locator('#messages .message').last().innerText();
}

const messageCount = (page) => page.locator('#messages .message').count();

// Hostile lab states: [name, state text, the field the refusal must name, words it must say].
const many = (n, v = '1') => new Array(n).fill(v).join(',');
const STATES = [
  ['t = 99', '{"panels":[{"spec":{"model":"idm","params":{"t":99}}}]}', 'panels[0].spec.params.t', /99 s is outside the allowed range 0 to 10 s/],
  ['t = -5 in panel 3', '{"panels":[{},{},{"spec":{"model":"idm","params":{"t":-5}}}]}', 'panels[2].spec.params.t', /-5 s is outside/],
  ['"NaN" for a number', '{"panels":[{"spec":{"model":"idm","params":{"t":"NaN"}}}]}', 'panels[0].spec.params.t', /invalid type: string "NaN", expected f64/],
  ['v_max = 1e308', '{"panels":[{"spec":{"model":"idm","params":{"v_max":1e308}}}]}', 'panels[0].spec.params.v_max', /1e308 m\/s is outside/],
  ['unknown model', '{"panels":[{"spec":{"model":"<script>window.pwned=1</script>","params":{}}}]}', 'panels[0].spec.model', /unknown variant `<script>window.pwned=1<\/script>`/],
  ['unknown parameter', '{"panels":[{"spec":{"model":"idm","params":{"t2":1}}}]}', 'panels[0].spec.params.t2', /unknown field `t2`/],
  ['unknown panel field', '{"panels":[{"colour":3}]}', 'panels[0].colour', /unknown field `colour`/],
  ['__proto__', '{"__proto__":{"polluted":1},"panels":[]}', '__proto__', /unknown field `__proto__`/],
  ['__proto__ in a scenario', '{"panels":[{"scenario":{"__proto__":{"polluted":1}}}]}', 'panels[0].scenario.__proto__', /unknown field/],
  ['markup for a window', '{"panels":[{"scenario":{"window":"<img src=x onerror=window.pwned=1>"}}]}', 'panels[0].scenario.window', /invalid type: string/],
  ['panels not a list', '{"panels":3}', 'panels', /expected a sequence/],
  ['13 panels', `{"panels":[${many(13, '{}')}]}`, 'panels', /a list of 13 entries; at most 12 allowed here/],
  ['deep nesting', `{"panels":${'['.repeat(50000)}${']'.repeat(50000)}}`, `panels${'[0]'.repeat(15)}`, /nested deeper than 16 levels/],
  ['100 000 traced cars', `{"panels":[{"scenario":{"trace_cars":[${many(100000)}]}}]}`, 'panels[0].scenario.trace_cars', /a list of 100000 entries; at most 100 allowed here/],
  ['200 000 reference values', `{"reference":{"std":[${many(200000, '0.5')}]},"panels":[]}`, 'reference.std', /a list of 200000 entries; at most 100000 allowed here/],
  ['1001 seeds', '{"panels":[{"seeds":1001}]}', 'panels[0].seeds', /1001 seeds is more than the limit of 1000 seeds/],
  ['a heavy lab', `{"panels":[${many(12, '{"scenario":{"n_vehicles":100000,"duration":1980,"window":[300,1980],"trajectory_interval":10,"trace_cars":[]}}')}]}`, 'panels[0].scenario.trajectory_interval', /recorded samples \(trajectories of 100000 cars every 10 s.* is more than the limit of 10000000 recorded samples/],
];

async function openWithLab(viewport) {
  const base = {
    version: 1,
    sharedAxes: false,
    panels: [
      { spec: { model: 'sdam', params: { sigma: 0.5 } }, scenario: { n_vehicles: 30, duration: 400, window: [100, 400] }, seed: 3, seeds: 2 },
      { spec: { model: 'idm', params: { t: 1.2 } }, scenario: { n_vehicles: 20, duration: 300, window: [100, 300] }, seed: 1, seeds: 1 },
    ],
  };
  const opened = await lab.open(`#lab=${encodeURIComponent(JSON.stringify(base))}`, viewport ? { viewport } : undefined);
  await ready(opened.page);
  return opened;
}

test('hostile links are refused naming the field; the lab shown and its address stay; the page keeps answering', async () => {
  const { page, context, errors, foreign } = await openWithLab();
  const shown = await page.evaluate(() => window.platoonLab.state());
  assert.deepEqual(shown.panels.map((p) => p.spec.model), ['sdam', 'idm']);
  const hash = await page.evaluate(() => location.hash);
  await settle(page);
  await measureIdle(page);
  for (const [name, text, field, words] of STATES) {
    const link = `#lab=${encodeURIComponent(text)}`;
    // Chrome itself spends 0.2–0.7 s of the main thread on any same-page navigation to, or
    // replaceState away from, a URL of 0.3–1.2 MB (measured here with no page code running):
    // those links are followed for real but pinged through openLink, which runs the page's
    // same code on the same text without the browser's URL work.
    const big = link.length > 100000;
    const check = async (msg, how) => {
      assert.ok(msg.includes(`${field}: `), `${name} (${how}): ${msg}`);
      assert.match(msg, words, name);
      assert.match(msg, /the lab shown is unchanged/, name);
      assert.doesNotMatch(msg, /default scenario/, name);
      assert.doesNotMatch(msg, /--limit/, `${name}: the page cannot raise a limit`);
      await ready(page);
      assert.deepEqual(await page.evaluate(() => window.platoonLab.state()), shown, `${name}: the lab stays`);
      assert.equal(await page.evaluate(() => location.hash), hash, `${name}: the address bar shows the lab shown`);
    };
    let n = await messageCount(page);
    await page.evaluate((h) => { location.hash = h; }, link);
    await check(await nextMessage(page, n), 'link');
    if (big) {
      await page.evaluate(() => { window.lagObserver.takeRecords(); window.__lag = 0; });
      n = await messageCount(page);
      await page.evaluate((t) => window.platoonLab.openLink(encodeURIComponent(t)), text);
      await check(await nextMessage(page, n), 'openLink');
    }
    if (process.env.LAG_LOG) console.log('link', name, await lag(page));
    // The texts of a megabyte and more too: long links are read in an engine worker (for the
    // big ones the record covers openLink only, without Chrome's own URL work).
    assert.ok(await lag(page) < PING_MS, `${name}: the page answered within ${PING_MS} ms (worst ${await lag(page)} ms)`);
    await page.evaluate(() => { window.lagObserver.takeRecords(); window.__lag = 0; });
  }
  assert.equal(await page.evaluate(() => window.pwned), undefined);
  assert.equal(await page.evaluate(() => ({}).polluted), undefined);
  assert.equal(await page.locator('#messages img, #messages script').count(), 0);
  await page.screenshot({ path: screenshotPath('hostile-links'), fullPage: false });
  // A link's text is checked for length before it is decoded.
  const n = await messageCount(page);
  await page.evaluate(() => window.platoonLab.openLink('x'.repeat(70 << 20)));
  assert.match(await nextMessage(page, n), /refused: (73400320|7\.34e7) bytes is more than the limit of [\d.e]+ bytes/);
  if (process.env.LAG_LOG) console.log('70 MB link', await lag(page));
  assert.deepEqual(errors, []);
  assert.deepEqual(foreign, []);
  await context.close();
});

test('hostile and oversized JSON files are refused before or while reading, and the lab stays', async () => {
  const { page, context, errors } = await openWithLab();
  const shown = await page.evaluate(() => window.platoonLab.state());
  await settle(page);
  await measureIdle(page);
  for (const [name, text, field, words] of STATES) {
    const n = await messageCount(page);
    // From a file on disk: an in-memory buffer would be decoded on the page's main thread by
    // the test driver itself.
    writeFileSync(join(TMP, 'edited.json'), text);
    await page.setInputFiles('#import-state', join(TMP, 'edited.json'));
    const msg = await nextMessage(page, n);
    assert.ok(msg.startsWith(`edited.json: ${field}: `), `${name}: ${msg}`);
    assert.match(msg, words, name);
    assert.deepEqual(await page.evaluate(() => window.platoonLab.state()), shown, `${name}: the lab stays`);
    assert.deepEqual(await hashState(page), JSON.parse(JSON.stringify(shown)), `${name}: the hash is the lab shown (as JSON: no undefined fields)`);
    if (process.env.LAG_LOG) console.log('file', name, await lag(page));
    // Every size: Open JSON reads and checks the file in an engine worker.
    assert.ok(await lag(page) < PING_MS, `${name}: worst ${await lag(page)} ms`);
    await page.evaluate(() => { window.lagObserver.takeRecords(); window.__lag = 0; });
  }
  // Traced cars 1, 2, …, 25 000 000: 214 MB of JSON. Refused by its size
  // before it is read.
  const big = join(TMP, 'trace-cars-25M.json');
  const fd = openSync(big, 'w');
  writeSync(fd, '{"version":1,"panels":[{"scenario":{"trace_cars":[1');
  for (let i = 0; i < 25; i += 1) {
    const part = [];
    for (let k = i * 1000000 + 2; k <= (i + 1) * 1000000; k += 1) part.push(k);
    writeSync(fd, `,${part.join(',')}`);
  }
  writeSync(fd, ']}}]}');
  closeSync(fd);
  let n = await messageCount(page);
  await page.setInputFiles('#import-state', big);
  assert.match(await nextMessage(page, n), /^trace-cars-25M\.json: [\d.e]+ bytes is more than the limit of [\d.e]+ bytes/);
  // 5 M traced cars: 10 MB, under the byte cap; the scan refuses the list with its size.
  const five = `{"panels":[{"scenario":{"trace_cars":[${many(5000000)}]}}]}`;
  n = await messageCount(page);
  writeFileSync(join(TMP, 'five.json'), five);
  await page.setInputFiles('#import-state', join(TMP, 'five.json'));
  assert.match(await nextMessage(page, n), /^five\.json: panels\[0\]\.scenario\.trace_cars: a list of 5000000 entries; at most 100 allowed here/);
  if (process.env.LAG_LOG) console.log('five.json (10 MB)', await lag(page));
  assert.ok(await lag(page) < PING_MS, `the 10 MB five.json: worst ${await lag(page)} ms`);
  // A 2 GB file (sparse) says its size, not "permission problems".
  const huge = join(TMP, 'huge.json');
  const hfd = openSync(huge, 'w');
  ftruncateSync(hfd, 2 ** 31);
  closeSync(hfd);
  n = await messageCount(page);
  await page.setInputFiles('#import-state', huge);
  assert.match(await nextMessage(page, n), /^huge\.json: (2147483648|2\.15e9) bytes is more than the limit of [\d.e]+ bytes/);
  if (process.env.LAG_LOG) console.log('files: worst after the big ones', await lag(page));
  assert.deepEqual(await page.evaluate(() => window.platoonLab.state()), shown);
  await page.screenshot({ path: screenshotPath('hostile-files'), fullPage: false });
  assert.deepEqual(errors, []);
  await context.close();
});

test('reference CSVs: size, binary data and too many cars are refused with file:line, the reference stays', async () => {
  const { page, context, errors } = await openWithLab();
  await settle(page);
  await measureIdle(page);
  const cases = [
    ['binary.csv', Buffer.from([0x63, 0x61, 0x72, 0x01, 0x00, 0xff, 0x0a, 0x31, 0x0a]), /^binary\.csv:1:4: binary data, not a text file \(byte 0x01\)/],
    ['png.csv', Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]), /^png\.csv:1:1: not UTF-8 text/],
    ['words.csv', Buffer.from('car,std\nhello,world\n'), /^words\.csv:2:1: "hello" is not a number/],
    ['many.csv', Buffer.from('1.0\n'.repeat(2500000)), /^many\.csv:100001: more than 100000 cars/],
  ];
  for (const [name, buffer, want] of cases) {
    const n = await messageCount(page);
    writeFileSync(join(TMP, name), buffer);
    await page.setInputFiles('#reference-file', join(TMP, name));
    assert.match(await nextMessage(page, n), want, name);
    assert.equal(await page.textContent('#reference-name'), 'paper fit');
    // The 10 MB many.csv too: Load CSV reads it in an engine worker.
    if (process.env.LAG_LOG) console.log('reference', name, await lag(page));
    assert.ok(await lag(page) < PING_MS, `${name}: worst ${await lag(page)} ms`);
    await page.evaluate(() => { window.lagObserver.takeRecords(); window.__lag = 0; });
  }
  // 3·10^7 lines of 1.0 (120 MB): refused by size before reading; and a 2 GB file.
  for (const [name, size, shown] of [['lines-30M.csv', 120000000, '(120000000|1\\.2e8)'], ['huge.csv', 2 ** 31, '(2147483648|2\\.15e9)']]) {
    const file = join(TMP, name);
    const fd = openSync(file, 'w');
    ftruncateSync(fd, size);
    closeSync(fd);
    const n = await messageCount(page);
    await page.setInputFiles('#reference-file', file);
    assert.match(await nextMessage(page, n), new RegExp(`^${name.replace('.', '\\.')}: ${shown} bytes is more than the limit of [\\d.e]+ bytes`));
  }
  assert.ok(await lag(page) < PING_MS, `worst ${await lag(page)} ms`);
  // A good one is used.
  await page.setInputFiles('#reference-file', { name: 'ok.csv', mimeType: 'text/csv', buffer: Buffer.from('car,std\n1,0.1\n2,0.5\n3,0.8\n') });
  await page.waitForFunction(() => document.querySelector('#reference-name').textContent === 'ok (3 cars)');
  assert.deepEqual(errors, []);
  await context.close();
});

test('NGSIM section: a file over the byte cap is named once; a binary experiment CSV is refused before any column is shown', async () => {
  const { page, context, errors } = await lab.open('');
  await ready(page);
  await page.waitForFunction(() => window.platoonLab?.ngsim);
  await page.evaluate(() => window.platoonLab.ngsim.workerReady());
  const refused = async (selector, file) => {
    // Experiment files are refused in the experiment box's own error (it stays until the user acts).
    const box = selector.includes('exp') ? '#ngsim .exp-error' : '#ngsim .ngsim-error';
    await page.evaluate((b) => { const el = document.querySelector(b); if (el) el.hidden = true; }, box);
    await page.setInputFiles(selector, file);
    await page.waitForSelector(`${box}:not([hidden])`);
    return page.textContent(`${box} .text`);
  };
  // 105 MB (sparse) of experiment CSV: over the 64 MB cap, refused by its size, named once.
  const big = join(TMP, 'line100mb.csv');
  const fd = openSync(big, 'w');
  ftruncateSync(fd, 105000000);
  closeSync(fd);
  for (const selector of ['#ngsim .exp-only input', '#ngsim input.ngsim-input']) {
    const msg = await refused(selector, big);
    assert.equal(msg.split('line100mb.csv').length - 1, 1, `${selector}: the file is named once: ${msg}`);
    if (selector.includes('exp')) assert.match(msg, /^line100mb\.csv: (105000000|1\.05e8) bytes is more than the limit of [\d.e]+ bytes/);
    assert.doesNotMatch(msg, /--limit/);
  }
  // Binary data where a CSV header should be: the core's check_text_start refuses it (file,
  // line, what) before any column name is shown.
  const binary = Buffer.concat([Buffer.from('time,v1\n'), Buffer.from([0x00, 0xff, 0x13, 0x37, 0x01, 0x2c, 0xfe, 0x0a])]);
  const msg = await refused('#ngsim .exp-only input', { name: 'garbage.csv', mimeType: 'text/csv', buffer: binary });
  assert.match(msg, /^garbage\.csv:2: binary data \(a NUL byte\); a CSV file is text/);
  assert.equal(await page.locator('#ngsim .ngsim-experiment .exp-role').count(), 0, 'no column picker');
  const png = await refused('#ngsim .exp-only input', { name: 'image.csv', mimeType: 'text/csv', buffer: Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]) });
  assert.match(png, /^image\.csv:2: binary data \(control byte 0x1a\)/);
  assert.equal(await page.locator('#ngsim .ngsim-experiment .exp-role').count(), 0, 'no column picker');
  assert.deepEqual(errors, []);
  await context.close();
});

test('a bad link at start-up is refused by name and the default shown, with its own address; + Panel stops at the limit and the lab reopens', async () => {
  // t = 99 is refused with its field, never replaced by the preset without a word.
  const bad = `#lab=${encodeURIComponent('{"panels":[{"spec":{"model":"idm","params":{"t":99}}}]}')}`;
  const { page, context, errors } = await lab.open(bad);
  await ready(page);
  const msg = await page.locator('#messages .message').first().innerText();
  assert.match(msg, /refused: panels\[0\]\.spec\.params\.t: 99 s is outside the allowed range 0 to 10 s; showing the default scenario/);
  const state = await page.evaluate(() => window.platoonLab.state());
  assert.deepEqual(state.panels.map((p) => p.spec.model), ['2d-idm']);
  assert.deepEqual(await hashState(page), JSON.parse(JSON.stringify(state))); // as JSON: no undefined fields
  // + Panel up to the core's 12, then off (a lab of more panels than the limit could not be reopened).
  const limit = await page.evaluate(() => window.platoonLab.limits().panels);
  assert.equal(limit, 12);
  for (let i = 1; i < limit; i += 1) await page.click('#add-panel');
  await ready(page);
  assert.equal(await page.locator('.panel').count(), limit);
  assert.equal(await page.locator('#add-panel').isDisabled(), true);
  assert.match(await page.getAttribute('#add-panel', 'title'), /at most 12 panels/);
  const link = page.url();
  const saved = await page.evaluate(() => window.platoonLab.state());
  const { page: again, context: c2 } = await lab.open(new URL(link).hash);
  await ready(again);
  assert.equal(await again.locator('.panel').count(), limit, 'the lab\'s own link reopens');
  assert.deepEqual(await again.evaluate(() => window.platoonLab.state()), saved);
  await again.click(`${panel(3)} button.remove`);
  assert.equal(await again.locator('#add-panel').isDisabled(), false);
  await again.setInputFiles('#import-state', { name: 'twelve.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(saved)) });
  await again.waitForFunction(() => window.platoonLab.panels().length === 12);
  assert.equal(await again.locator('#add-panel').isDisabled(), true, 'its saved JSON reopens');
  assert.deepEqual(errors, []);
  await context.close();
  await c2.close();
});

test('heavy requests: above the budget refused with size and limit; long ones asked first in the page, by keyboard', async () => {
  const { page, context, errors } = await lab.open();
  await ready(page);
  const details = page.locator(`${panel(1)} details.settings`).nth(1);
  await details.locator('summary').click();
  const set = async (param, value) => {
    const input = page.locator(`${panel(1)} .field[data-param="${param}"] input`).first();
    await input.fill(String(value));
    await input.dispatchEvent('change');
  };
  // 100 000 cars × 5 seeds × 15 000 steps: 7.5·10^9 vehicle-updates, over a minute here.
  await set('scenario.trajectory_interval', 0);
  await ready(page);
  await set('scenario.n_vehicles', 100000);
  await page.locator('dialog.ask').waitFor();
  const question = await page.locator('dialog.ask').innerText();
  assert.match(question, /Panel #1 2D-IDM would take about \d+ (s|min)\. Run it\?/);
  assert.match(question, /vehicle-updates in 5 runs/);
  await page.screenshot({ path: screenshotPath('hostile-ask'), fullPage: false });
  await page.keyboard.press('Escape');
  await page.locator('dialog.ask').waitFor({ state: 'detached' });
  assert.equal(await page.inputValue(`${panel(1)} .field[data-param="scenario.n_vehicles"] input`), '95', 'declined: the form shows the panel again');
  const kept = await page.evaluate(() => window.platoonLab.state());
  assert.equal(kept.panels[0].scenario.n_vehicles, 95);
  assert.equal(kept.panels[0].scenario.trajectory_interval, 0);
  assert.deepEqual(await hashState(page), JSON.parse(JSON.stringify(kept))); // as JSON: no undefined fields
  // Keyboard: the focus starts on Cancel; Shift+Tab reaches "Run it", Enter runs.
  await set('scenario.n_vehicles', 100000);
  await page.locator('dialog.ask').waitFor();
  await page.keyboard.press('Shift+Tab');
  assert.equal(await page.evaluate(() => document.activeElement.textContent), 'Run it');
  await page.keyboard.press('Enter');
  await page.locator(`${panel(1)} .progress`).waitFor({ state: 'visible' });
  assert.equal((await page.evaluate(() => window.platoonLab.state())).panels[0].scenario.n_vehicles, 100000);
  // 1000 seeds of that: 1.5·10^12 vehicle-updates (days of work), refused at once with the
  // size and the limit; the panel keeps its 5 seeds.
  await set('seeds', 1000);
  await page.waitForFunction((sel) => /vehicle-updates/.test(document.querySelector(sel).textContent), `${panel(1)} .panel-msg`);
  assert.match(await page.locator(`${panel(1)} .panel-msg`).innerText(), /1\.5e12 vehicle-updates .* is more than the limit of 2e10 vehicle-updates/);
  assert.doesNotMatch(await page.locator('body').innerText(), /--limit/, 'no page message tells of the CLI\'s --limit');
  assert.equal((await page.evaluate(() => window.platoonLab.state())).panels[0].seeds, 5);
  // Cancelled, the panel's settings are those of its plots again: 95 cars, not the
  // 100 000 that never ran.
  await page.click(`${panel(1)} button.cancel`);
  assert.equal((await page.evaluate(() => window.platoonLab.state())).panels[0].scenario.n_vehicles, 95);
  assert.equal(await page.inputValue(`${panel(1)} .field[data-param="scenario.n_vehicles"] input`), '95');
  assert.equal(await page.locator('dialog.ask').count(), 0);
  assert.deepEqual(errors, []);
  await context.close();
});

test('every served file carries the security headers; the policy reaches the workers', async () => {
  const meta = readFileSync(join(ROOT, 'index.html'), 'utf8').match(/http-equiv="Content-Security-Policy" content="([^"]+)"/)[1];
  assert.equal(CSP, `${meta}; frame-ancestors 'none'`, 'the header is the meta tag\'s policy (plus frame-ancestors)');
  for (const path of ['', 'index.html', 'www/main.js', 'www/worker.js', 'www/ngsim-worker.js', 'www/engine.js', 'www/pkg/platoon_lab.js', 'www/pkg/platoon_lab_bg.wasm', 'www/style.css', 'missing.js']) {
    const res = await fetch(`${lab.server.url}${path}`);
    for (const [k, v] of Object.entries(SECURITY_HEADERS)) assert.equal(res.headers.get(k), v, `${path || '/'}: ${k}`);
    await res.arrayBuffer();
  }
  const { page, context, foreign } = await lab.open();
  await ready(page);
  // A module worker served like the page's own (www/worker.js, www/ngsim-worker.js): the
  // policy it runs under is the one of its own response's headers.
  writeFileSync(join(TMP, 'probe-worker.js'), `
    let evalResult;
    try { evalResult = 'ran: ' + eval('1 + 1'); } catch (e) { evalResult = e.name; }
    let fetchResult;
    try { await fetch('http://192.0.2.1/probe'); fetchResult = 'fetched'; } catch (e) { fetchResult = e.name; }
    self.postMessage({ evalResult, fetchResult });
  `);
  const probe = await page.evaluate(() => new Promise((resolve, reject) => {
    const w = new Worker('/artifacts/hostile-tmp/probe-worker.js', { type: 'module' });
    w.onmessage = (e) => resolve(e.data);
    w.onerror = (e) => reject(new Error(e.message));
  }));
  assert.equal(probe.evalResult, 'EvalError', 'eval is blocked in a module worker');
  assert.equal(probe.fetchResult, 'TypeError', 'a foreign fetch fails in a module worker');
  // Blocked by the policy, not by the network: no request ever left.
  assert.deepEqual(foreign, []);
  // The page itself: no inline script; a same-origin script may not eval.
  writeFileSync(join(TMP, 'probe-page.js'), `
    try { window.evalProbe = 'ran ' + new Function('return 1')(); } catch (e) { window.evalProbe = e.name; }
  `);
  const page1 = await page.evaluate(() => new Promise((resolve) => {
    const inline = document.createElement('script');
    inline.textContent = 'window.inlineRan = 1';
    document.body.append(inline);
    const file = document.createElement('script');
    file.src = '/artifacts/hostile-tmp/probe-page.js';
    file.onload = () => resolve({ inline: window.inlineRan, evalProbe: window.evalProbe });
    document.body.append(file);
  }));
  assert.deepEqual(page1, { inline: undefined, evalProbe: 'EvalError' });
  await context.close();
});
