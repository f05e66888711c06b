// Page tests of the workflow by keyboard: files opened by keyboard alone, the saved state holding the
// NGSIM and experiment work, the state after Cancel, refusals of unknown models and fields,
// history entries, an axe-core accessibility check and the 390 px layout. Screenshots go to
// artifacts/workflow-*.png (look at them).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { ready, screenshotPath, startLab } from './harness.mjs';

/** axe-core's browser build (tests/page/package.json), evaluated in the page. */
const AXE = readFileSync(createRequire(import.meta.url).resolve('axe-core/axe.min.js'), 'utf8');

let lab;
before(async () => {
  lab = await startLab();
});
after(async () => {
  await lab?.close();
});

/** Presses Tab (from the focus where it is) until `selector` has the focus; fails after `max`
 *  presses, so a control Tab skips is caught. Returns the number of presses. */
async function tabTo(page, selector, max = 400) {
  for (let i = 1; i <= max; i += 1) {
    await page.keyboard.press('Tab');
    if (await page.evaluate((s) => document.activeElement?.matches(s) ?? false, selector)) return i;
  }
  throw new Error(`Tab never reached ${selector} in ${max} presses`);
}

/** A 4-car NGSIM text file (the original format: 18 columns, feet, frames of 0.1 s). */
function tinyNgsim(cars = 4, frames = 50) {
  const lines = [];
  for (let k = 1; k <= cars; k += 1) {
    for (let f = 0; f < frames; f += 1) {
      const frame = 100 + f + 20 * (k - 1);
      const y = (10 * 0.1 * f) / 0.3048;
      lines.push([k, frame, frames, 1118846980000 + frame * 100, 6, y.toFixed(3), 0, 0, 15, 6, 2, (10 / 0.3048).toFixed(2), 0, 1,
        k > 1 ? k - 1 : 0, 0, 0, 0].join(' '));
    }
  }
  return `${lines.join('\n')}\n`;
}

test('keyboard only: Open JSON, Load CSV and the NGSIM drop zone open the file chooser by Tab and Enter/Space', async () => {
  const { page, context, errors } = await lab.open();
  // Playwright intercepts file choosers only while a listener is registered, and turns the
  // interception on asynchronously: with only the waits below, a chooser opened at once by a
  // key press could beat it (the drop zone's, about one run in two). One listener for the whole
  // test keeps it on.
  page.on('filechooser', () => {});
  await ready(page, { ngsim: true });
  // Open JSON: Tab to its button, Enter opens the chooser.
  await tabTo(page, 'button[aria-label^="Open JSON"]');
  const [json] = await Promise.all([page.waitForEvent('filechooser'), page.keyboard.press('Enter')]);
  assert.equal(json.isMultiple(), false);
  await json.setFiles({ name: 'two-seeds.json', mimeType: 'application/json', buffer: Buffer.from('{"panels": [{"seeds": 2}]}') });
  await page.waitForFunction(() => window.platoonLab.state().panels[0]?.seeds === 2);
  await page.evaluate(() => window.platoonLab.idle());
  assert.equal((await page.evaluate(() => window.platoonLab.panels()))[0].summary.seeds.length, 2);

  // Load CSV: the next picker in the header, by Space this time.
  await page.locator('#add-panel').focus();
  await tabTo(page, 'button[aria-label^="Load CSV"]');
  const [csv] = await Promise.all([page.waitForEvent('filechooser'), page.keyboard.press(' ')]);
  await csv.setFiles({ name: 'field.csv', mimeType: 'text/csv', buffer: Buffer.from('car,std\n1,0.1\n2,0.4\n3,0.7\n') });
  await page.waitForFunction(() => /field \(3 cars\)/.test(document.getElementById('reference-name').textContent));

  // The NGSIM drop zone takes the focus; Enter opens its chooser.
  await tabTo(page, '.ngsim-drop');
  const [ngsim] = await Promise.all([page.waitForEvent('filechooser'), page.keyboard.press('Enter')]);
  await ngsim.setFiles({ name: 'tiny.txt', mimeType: 'text/plain', buffer: Buffer.from(tinyNgsim()) });
  await page.waitForFunction(() => window.platoonLab.ngsim.files()[0]?.view, null, { timeout: 30000 });
  // ... and its "choose a file…" button is a real button Tab reaches.
  await tabTo(page, '#ngsim button[aria-label="choose a file… (an NGSIM trajectory file)"]');
  assert.deepEqual(errors, []);
  await context.close();
});

const panel = (n) => `.panel[data-panel="${n}"]`;

async function setField(page, n, param, value) {
  const details = page.locator(`${panel(n)} details.settings`).nth(1);
  if (!(await details.evaluate((d) => d.open))) await details.locator('summary').click();
  const input = page.locator(`${panel(n)} .field[data-param="${param}"] input`).first();
  await input.fill(String(value));
  // Tab away, as a user does: the browser fires "change" once (a dispatched event would leave
  // the edit pending, and a later click elsewhere would fire it again).
  await input.press('Tab');
}

test('the status pill says running, then cancelled; after Cancel the form, the URL and Save JSON are the plots\' settings again', async () => {
  const { page, context, errors } = await lab.open();
  await ready(page, { ngsim: true });
  assert.equal(await page.getAttribute('#status', 'data-state'), 'ready');
  await setField(page, 1, 'seeds', 1000);
  await page.locator(`${panel(1)} .progress:not([hidden]), dialog.ask`).first().waitFor();
  if (await page.locator('dialog.ask').count()) {
    await page.click('dialog.ask .ask-yes');
    // The run starts after the answer: until then the hidden bar still holds the last run's
    // value (1), which the wait below would take for this run's progress.
    await page.locator(`${panel(1)} .progress:not([hidden])`).waitFor();
  }
  await page.waitForFunction((sel) => Number(document.querySelector(`${sel} progress`).value) > 0, panel(1));
  // While the 1000 seeds run, the pill says so; Cancel is pressed in the same task that reads
  // it (a click from here could land after the run had finished). The run is long by a bound:
  // 1000 × 95 cars × 15000 steps = 1.4e9 vehicle-updates, seconds on the page's workers, and
  // the read comes one poll (a frame) after its first progress; a run that had ended is
  // reported, not passed.
  const seen = await page.evaluate((sel) => {
    const pill = document.getElementById('status');
    const bar = document.querySelector(`${sel} .progress`);
    const now = { state: pill.dataset.state, text: pill.innerText, running: !bar.hidden && Number(bar.querySelector('progress').value) < 1, seeds: window.platoonLab.state().panels[0].seeds };
    if (now.running) /** @type {HTMLButtonElement} */ (document.querySelector(`${sel} button.cancel`)).click();
    return now;
  }, panel(1));
  assert.ok(seen.running, 'the run was still going at Cancel');
  assert.equal(seen.state, 'running');
  assert.match(seen.text, /running 1 panel/);
  assert.equal(seen.seeds, 1000);
  assert.equal(await page.getAttribute('#status', 'data-state'), 'cancelled');
  // The plots show 5 seeds: so do the form, the state (Save JSON's content) and the link.
  assert.equal((await page.evaluate(() => window.platoonLab.panels()))[0].summary.seeds.length, 5);
  assert.equal(await page.inputValue(`${panel(1)} .field[data-param="seeds"] input`), '5');
  assert.equal((await page.evaluate(() => window.platoonLab.state())).panels[0].seeds, 5);
  const hash = decodeURIComponent(await page.evaluate(() => location.hash));
  assert.match(hash, /"seeds":5[,}]/);
  assert.doesNotMatch(hash, /"seeds":1000/);
  assert.match(await page.locator(`${panel(1)} .panel-msg`).innerText(), /cancelled.*back to theirs \(5 seeds\)/);
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#export-state')]);
  const saved = JSON.parse(await streamText(await download.createReadStream()));
  assert.equal(saved.panels[0].seeds, 5);
  // A new run clears "cancelled".
  await setField(page, 1, 'seeds', 2);
  await page.evaluate(() => window.platoonLab.idle());
  assert.equal(await page.getAttribute('#status', 'data-state'), 'ready');
  assert.deepEqual(errors, []);
  await context.close();
});

async function streamText(stream) {
  const chunks = [];
  for await (const c of stream) chunks.push(c);
  return Buffer.concat(chunks).toString('utf8');
}

test('an unknown model, an unknown field or a null in an opened JSON or link is refused by name; the lab shown stays', async () => {
  const { page, context } = await lab.open();
  await ready(page, { ngsim: true });
  const before = await page.evaluate(() => JSON.stringify(window.platoonLab.state()));
  const cases = [
    ['{"panels":[{"spec":{"model":"gipps","params":{}}}]}', /panels\[0\]\.spec\.model.*unknown variant `gipps`/],
    ['{"panels":[{"spec":null}]}', /panels\[0\]\.spec.*null/],
    ['{"panels":[{"seeds":null}]}', /panels\[0\]\.seeds.*null/],
    ['{"panels":[{"model":"idm"}]}', /panels\[0\]\.model.*unknown field `model`/],
    ['{"panels":[],"ngsim":{"curves":[{"kind":"platoon","label":"x","std":[0.1,0.2],"colour":3,"wobble":1}]}}', /ngsim\.curves\[0\]\.wobble.*unknown field/],
  ];
  for (const [i, [text, want]] of cases.entries()) {
    await page.setInputFiles('#import-state', { name: `bad-${i}.json`, mimeType: 'application/json', buffer: Buffer.from(text) });
    await page.waitForFunction((n) => document.querySelectorAll('#messages .message.error').length >= n, i + 1);
    const msg = await page.locator('#messages .message.error').nth(i).innerText();
    assert.match(msg, want, msg);
    assert.match(msg, new RegExp(`bad-${i}\\.json`));
    assert.equal(await page.evaluate(() => JSON.stringify(window.platoonLab.state())), before);
  }
  // The same by link.
  const refused = await page.evaluate(() => window.platoonLab.openLink(encodeURIComponent('{"panels":[{"spec":{"model":"gipps","params":{}}}]}')));
  assert.equal(refused, false);
  assert.match(await page.locator('#messages .message.error').last().innerText(), /link.*panels\[0\]\.spec\.model.*gipps/);
  assert.equal(await page.evaluate(() => JSON.stringify(window.platoonLab.state())), before);
  await context.close();
});

test('Paper comparison and Figure 7 push a history entry: Back restores the previous lab', async (t) => {
  const { page, context, errors } = await lab.open();
  await ready(page, { ngsim: true });
  await setField(page, 1, 'seeds', 2);
  await page.evaluate(() => window.platoonLab.idle());
  const mine = await page.evaluate(() => window.platoonLab.state().panels.map((p) => [p.spec.model, p.seeds]));
  assert.deepEqual(mine, [['2d-idm', 2]]);
  await page.click('#figure7');
  // On a slow machine the 3 × 20 seeds pass 30 s and the page asks first.
  await page.waitForFunction(() => window.platoonLab.panels().length === 3 || document.querySelector('dialog.ask'));
  if (await page.locator('dialog.ask').count()) await page.click('dialog.ask .ask-yes');
  await page.waitForFunction(() => window.platoonLab.panels().length === 3);
  // Back, usually while Figure 7 still runs (read in the same task that goes back). Its 3 × 20
  // short runs may also have ended first on a fast machine: both outcomes are accepted, and
  // either way Back must bring the previous lab back with its own results, and runs still
  // going are dropped (none of Figure 7's results lands in the restored lab once the page is
  // idle: the checks below).
  const running = await page.evaluate(() => {
    const going = document.getElementById('status').dataset.state === 'running';
    history.back();
    return going;
  });
  t.diagnostic(running ? 'Back while Figure 7 was running' : 'Back after Figure 7 had finished');
  await page.waitForFunction(() => window.platoonLab.panels().length === 1);
  await page.evaluate(() => window.platoonLab.idle());
  assert.notEqual(await page.getAttribute('#status', 'data-state'), 'running');
  assert.deepEqual(await page.evaluate(() => window.platoonLab.state().panels.map((p) => [p.spec.model, p.seeds])), mine);
  assert.equal((await page.evaluate(() => window.platoonLab.panels()))[0].summary.seeds.length, 2);
  // Forward again: Figure 7's lab.
  await page.goForward();
  await page.waitForFunction(() => window.platoonLab.panels().length === 3 || document.querySelector('dialog.ask'));
  if (await page.locator('dialog.ask').count()) await page.click('dialog.ask .ask-yes');
  await page.waitForFunction(() => window.platoonLab.panels().length === 3);
  assert.deepEqual(await page.evaluate(() => window.platoonLab.state().panels.map((p) => p.spec.model)), ['ovm', 'fvdm', 'idm']);
  assert.deepEqual(errors, []);
  await context.close();
});

async function downloadText(page, click) {
  const [download] = await Promise.all([page.waitForEvent('download'), click()]);
  return { name: download.suggestedFilename(), text: await streamText(await download.createReadStream()) };
}

const ngsimIdle = (page) => page.evaluate(() => window.platoonLab.ngsim.idle());

test('Save JSON holds the NGSIM work (platoons, shifts, merged fit, experiment curves) and Table 1; reopening restores it without the files', async () => {
  const { page, context, errors } = await lab.open('', { viewport: { width: 1500, height: 1000 } });
  await ready(page, { ngsim: true });
  await page.click('#ngsim .try-sample');
  await page.waitForFunction(() => window.platoonLab.ngsim.files()[0]?.view, null, { timeout: 60000 });
  await ngsimIdle(page);
  const file = (await page.evaluate(() => window.platoonLab.ngsim.files()))[0];
  assert.ok(file.view.candidates >= 1, `the sample has ${file.view.candidates} candidates`);
  const taken = Math.min(2, file.view.candidates);
  for (let i = 0; i < taken; i += 1) await page.evaluate((k) => window.platoonLab.ngsim.addCandidate(k), i);
  await ngsimIdle(page);
  await page.evaluate(() => window.platoonLab.idle());
  const curves = await page.evaluate(() => window.platoonLab.ngsim.curves());
  const collapse = await page.evaluate(() => window.platoonLab.ngsim.collapse());
  assert.equal(curves.length, taken);
  assert.ok(collapse?.fit, 'the platoons collapse');

  const saved = JSON.parse((await downloadText(page, () => page.click('#export-state'))).text);
  const n = saved.ngsim;
  assert.equal(n.curves.length, taken);
  for (const [i, c] of n.curves.entries()) {
    assert.deepEqual(c.std, curves[i].std);
    assert.equal(c.shift, curves[i].shift);
    assert.equal(c.platoon.file, file.name);
    assert.equal(c.platoon.period, 1, 'periods are numbered from 1, as the tables show them');
    assert.equal(c.platoon.lane, file.view.lane);
    assert.equal(c.platoon.vehicles.length, c.std.length);
    assert.equal(c.platoon.vehicles[0], c.platoon.leader);
    assert.ok(c.leaderTrace.t.length > 10);
  }
  assert.deepEqual(n.collapse.shifts, collapse.shifts);
  assert.deepEqual(n.collapse.fit, collapse.fit);
  assert.equal(n.thresholds.min_cars, 10);
  // Table 1 for citing: the panel's numbers as shown.
  const shown = (await page.evaluate(() => window.platoonLab.panels()))[0].summary;
  assert.equal(saved.table1[0].seeds, 5);
  assert.equal(saved.table1[0].score.rmse.mean, shown.score.rmse.mean);

  // The core's CSVs of the section: one row per curve and car; the collapse at k + Δ.
  const measured = await downloadText(page, () => page.click('#ngsim button.csv-measured'));
  const rows = measured.text.trim().split('\n');
  assert.equal(rows[0], 'curve,label,kind,file,period,lane,leader,car,vehicle_id,std_m_s');
  assert.equal(rows.length - 1, curves.reduce((k, c) => k + c.std.length, 0));
  assert.equal(Number(rows[1].split(',').at(-1)), curves[0].std[0]);
  const col = await downloadText(page, () => page.click('#ngsim button.csv-collapse'));
  const crow = col.text.trim().split('\n');
  assert.equal(crow[0], 'curve,label,car,shift_cars,shifted_car,std_m_s,fit_m_s');
  const last = crow.at(-1).split(',');
  assert.equal(Number(last.at(-3)), curves.at(-1).std.length + collapse.shifts.at(-1));

  // An experiment curve with its provenance (exp-import's `source`), left out of the collapse.
  const source = { files: ['car1.csv', 'car2.csv'], columns: ['v1', 'v2'], unit: 'm/s', window: [12.5, 240] };
  saved.ngsim.curves.push({ kind: 'experiment', label: 'ring road (2 cars, m/s)', std: [0.11, 0.32], shift: 0, fixed: false, include: false, colour: 5, source });

  // A fresh page, without any file: Open JSON brings it all back.
  const again = await lab.open('', { viewport: { width: 1500, height: 1000 } });
  await ready(again.page, { ngsim: true });
  await again.page.setInputFiles('#import-state', { name: 'work.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(saved)) });
  await again.page.waitForFunction((k) => window.platoonLab.ngsim.curves().length === k, taken + 1, { timeout: 30000 });
  await ngsimIdle(again.page);
  await again.page.evaluate(() => window.platoonLab.idle());
  const back = await again.page.evaluate(() => window.platoonLab.ngsim.curves());
  assert.deepEqual(back.slice(0, taken).map((c) => [c.std, c.shift, c.fixed, c.include]), curves.map((c) => [c.std, c.shift, c.fixed, c.include]));
  assert.deepEqual(back[taken].source, source);
  assert.equal(back[0].platoon.leader, n.curves[0].platoon.leader);
  // The collapse is computed again from the curves: the same numbers, bit for bit.
  const backCollapse = await again.page.evaluate(() => window.platoonLab.ngsim.collapse());
  assert.deepEqual(backCollapse.shifts, collapse.shifts);
  assert.deepEqual(backCollapse.fit, collapse.fit);
  assert.equal(await again.page.locator('#ngsim .ngsim-curves').isVisible(), true);
  assert.match(await again.page.locator('#ngsim .ngsim-note').innerText(), new RegExp(`Restored ${taken + 1} curves.*need the file again: load ${file.name.replace(/[.]/g, '\\.')}`));
  await again.page.locator('#ngsim .fig4').scrollIntoViewIfNeeded();
  await again.page.screenshot({ path: screenshotPath('workflow-restored'), fullPage: true });
  // The link holds it too: the reopened address shows the same curves; it holds them without
  // the leaders' speed series (Save JSON's), within 8 kB (it was 33 kB with two curves).
  const hash = await again.page.evaluate(() => location.hash);
  assert.ok(hash.length <= 8192, `the link is ${hash.length} characters`);
  assert.ok(!hash.includes('leaderTrace'), 'no leader series in the link');
  const third = await lab.open(hash, { viewport: { width: 1500, height: 1000 } });
  await ready(third.page, { ngsim: true });
  await third.page.waitForFunction((k) => window.platoonLab.ngsim.curves().length === k, taken + 1, { timeout: 30000 });
  assert.deepEqual(await third.page.evaluate(() => window.platoonLab.ngsim.curves().map((c) => c.std)), back.map((c) => c.std));
  // Re-running the saved selection: with the file loaded again, the saved thresholds and each
  // curve's file, period, lane and leader give the same vehicles and the same curve, bit for bit.
  await again.page.click('#ngsim .try-sample');
  await again.page.waitForFunction(() => window.platoonLab.ngsim.files()[0]?.view, null, { timeout: 60000 });
  await ngsimIdle(again.page);
  const reloaded = (await again.page.evaluate(() => window.platoonLab.ngsim.files()))[0];
  assert.equal(reloaded.name, file.name);
  for (const c of n.curves.filter((x) => x.platoon)) {
    assert.equal(reloaded.view.lane, c.platoon.lane, 'the sample opens at the saved lane');
    await again.page.evaluate((id) => window.platoonLab.ngsim.addLeader(id), c.platoon.leader);
    await ngsimIdle(again.page);
    const rerun = (await again.page.evaluate(() => window.platoonLab.ngsim.curves())).at(-1);
    assert.deepEqual([rerun.std, rerun.platoon.vehicles, rerun.platoon.periodNumber], [c.std, c.platoon.vehicles, c.platoon.period]);
  }
  assert.deepEqual(errors, []);
  assert.deepEqual(again.errors, []);
  await third.context.close();
  await again.context.close();
  await context.close();
});

test('exports: every button has its own accessible name; PNGs are 3× the plot on screen', async () => {
  const { page, context } = await lab.open();
  await ready(page, { ngsim: true });
  const names = await page.evaluate(() => [...document.querySelectorAll('button')].filter((b) => b.checkVisibility()).map((b) => b.getAttribute('aria-label') || b.textContent.trim()));
  const png = names.filter((x) => /^PNG/.test(x));
  assert.ok(png.length >= 5, png.join(' | '));
  assert.equal(new Set(png).size, png.length, `PNG buttons share a name: ${png.join(' | ')}`);
  assert.ok(names.every((x) => x.length > 0), 'every visible button has a name');
  const canvas = await page.$eval('.panel[data-panel="1"] canvas[data-plot="std"]', (c) => [c.clientWidth, c.clientHeight]);
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('.panel[data-panel="1"] figure[data-plot="std"] button.png')]);
  const chunks = [];
  for await (const c of await download.createReadStream()) chunks.push(c);
  const bytes = Buffer.concat(chunks);
  // PNG: width and height are the IHDR's first two big-endian words (bytes 16..24).
  const [w, hgt] = [bytes.readUInt32BE(16), bytes.readUInt32BE(20)];
  assert.equal(w, Math.round(canvas[0] * 3));
  assert.equal(hgt, Math.round(canvas[1] * 3));
  // The screen's canvas is back at its own size.
  assert.equal(await page.$eval('.panel[data-panel="1"] canvas[data-plot="std"]', (c) => c.width), Math.round(canvas[0]));
  await context.close();
});

/** Records the type of every Blob the page turns into a download URL (the download event does
 *  not carry it): `window.blobTypes`. */
async function recordBlobTypes(page) {
  await page.evaluate(() => {
    const create = URL.createObjectURL;
    window.blobTypes = [];
    URL.createObjectURL = (blob) => {
      window.blobTypes.push(blob.type);
      return create(blob);
    };
  });
}

/** Saves an SVG by keyboard (focus on its button, Enter): `{name, type, text}` of the download. */
async function svgByKeyboard(page, button) {
  await page.locator(button).focus();
  const { name, text } = await downloadText(page, () => page.keyboard.press('Enter'));
  return { name, text, type: await page.evaluate(() => window.blobTypes.at(-1)) };
}

/** The browser's own parse of an SVG: its parser error (null when well-formed), size and texts. */
function parseSvg(page, text) {
  return page.evaluate((t) => {
    const doc = new DOMParser().parseFromString(t, 'image/svg+xml');
    const root = doc.documentElement;
    return {
      error: doc.querySelector('parsererror')?.textContent ?? null,
      root: root.nodeName,
      size: [Number(root.getAttribute('width')), Number(root.getAttribute('height'))],
      texts: [...doc.querySelectorAll('text')].map((e) => e.textContent.trim()),
      fonts: [...new Set([...doc.querySelectorAll('text')].map((e) => e.getAttribute('font-family')))],
    };
  }, text);
}

/** Draws `svg` as an image in a page of its own (no scripts), for a look: artifacts/NAME.png. */
async function screenshotSvg(context, svg, name) {
  const view = await context.newPage();
  await view.setContent(`<body style="margin:0;background:#888"><img src="data:image/svg+xml;base64,${Buffer.from(svg).toString('base64')}"></body>`);
  await view.locator('img').screenshot({ path: screenshotPath(name) });
  await view.close();
}

test('SVG export by keyboard: a panel\'s std plot and the NGSIM Figure 3 save as SVG of the plot\'s size, with their axis titles; the plots stay', async () => {
  const { page, context, errors } = await lab.open('', { viewport: { width: 1500, height: 1000 } });
  await ready(page, { ngsim: true });
  await recordBlobTypes(page);
  const names = await page.evaluate(() => [...document.querySelectorAll('button')].filter((b) => b.checkVisibility()).map((b) => b.getAttribute('aria-label') || b.textContent.trim()));
  const svgs = names.filter((x) => /^SVG of /.test(x));
  assert.equal(svgs.length, names.filter((x) => /^PNG of /.test(x)).length, 'an SVG button beside every PNG button');
  assert.equal(new Set(svgs).size, svgs.length, `SVG buttons share a name: ${svgs.join(' | ')}`);
  assert.ok(svgs.includes('SVG of the std plot of panel #1') && svgs.includes('SVG of the all-panels std plot'), svgs.join(' | '));

  const std = '.panel[data-panel="1"] canvas[data-plot="std"]';
  const before = await page.$eval(std, (c) => ({ w: c.width, h: c.height, css: [c.clientWidth, c.clientHeight], pixels: c.toDataURL() }));
  const saved = await svgByKeyboard(page, '.panel[data-panel="1"] figure[data-plot="std"] button.svg');
  assert.equal(saved.name, 'platoon-lab-1-2d-idm-std.svg');
  assert.equal(saved.type, 'image/svg+xml');
  const doc = await parseSvg(page, saved.text);
  assert.equal(doc.error, null);
  assert.equal(doc.root, 'svg');
  assert.deepEqual(doc.size, before.css.map(Math.round), 'the SVG is the plot\'s size on screen');
  for (const t of ['2D-IDM: std of speed', 'Car number (1 = platoon leader)', 'Std of speed (m/s)', 'field (paper fit)']) {
    assert.ok(doc.texts.includes(t), `no ${t} in ${doc.texts.join(' | ')}`);
  }
  assert.deepEqual(doc.fonts, ['sans-serif']);
  await screenshotSvg(context, saved.text, 'workflow-svg-std');
  // The plot on screen is the one drawn before, at the screen's size.
  const after = await page.$eval(std, (c) => ({ w: c.width, h: c.height, pixels: c.toDataURL() }));
  assert.deepEqual([after.w, after.h], [before.w, before.h]);
  assert.ok(after.pixels === before.pixels, 'the std plot on screen is unchanged');

  // The NGSIM section's Figure 3, from the sample file.
  await page.click('#ngsim .try-sample');
  await page.waitForFunction(() => window.platoonLab.ngsim.files()[0]?.view, null, { timeout: 60000 });
  await page.evaluate(() => window.platoonLab.ngsim.addCandidate(0));
  await ngsimIdle(page);
  const fig3 = await svgByKeyboard(page, '#ngsim button.svg[aria-label="SVG of the platoons\' std curves (Figure 3)"]');
  assert.equal(fig3.name, 'ngsim-std.svg');
  assert.equal(fig3.type, 'image/svg+xml');
  const d3 = await parseSvg(page, fig3.text);
  assert.equal(d3.error, null);
  assert.deepEqual(d3.size, (await page.$eval('#ngsim .fig3', (c) => [c.clientWidth, c.clientHeight])).map(Math.round));
  for (const t of ['Std of speed per platoon (Figure 3)', 'Car number (1 = platoon leader)', 'Std of speed (m/s)']) {
    assert.ok(d3.texts.includes(t), `no ${t} in ${d3.texts.join(' | ')}`);
  }
  await screenshotSvg(context, fig3.text, 'workflow-svg-fig3');
  const lane = await svgByKeyboard(page, '#ngsim button.svg[aria-label="SVG of the NGSIM lane diagram"]');
  const dl = await parseSvg(page, lane.text);
  assert.equal(dl.error, null);
  assert.ok(dl.texts.includes('Time (s)'), dl.texts.join(' | '));
  await screenshotSvg(context, lane.text, 'workflow-svg-lane');
  assert.deepEqual(errors, []);
  await context.close();
});

test('an SVG that cannot be drawn says why in the panel, and the plots stay', async () => {
  const { page, context, errors } = await lab.open();
  await ready(page, { ngsim: true });
  await recordBlobTypes(page);
  // Only the leader traced: the gap plot has no follower to draw (its canvas is blank).
  await page.locator(`${panel(1)} details.settings`).nth(1).locator('summary').click();
  const traced = page.locator(`${panel(1)} .field[data-param="scenario.trace_cars"] input`);
  await traced.fill('1');
  // A real blur fires the browser's own change event: a synthetic one would leave it to fire
  // when the SVG button takes focus, re-running the panel (which clears its message) just as
  // the export's message appears.
  await traced.blur();
  await page.waitForFunction(() => window.platoonLab.state().panels[0].scenario.trace_cars.join() === '1');
  await ready(page, { ngsim: true });
  const std = `${panel(1)} canvas[data-plot="std"]`;
  const before = await page.$eval(std, (c) => c.toDataURL());
  await page.locator(`${panel(1)} figure[data-plot="gap"] button.svg`).focus();
  await page.keyboard.press('Enter');
  const msg = page.locator(`${panel(1)} .panel-msg`);
  await msg.waitFor({ state: 'visible' });
  assert.match(await msg.textContent(), /^Could not save the gap-time plot as SVG: the plot is not drawn/);
  assert.deepEqual(await page.evaluate(() => window.blobTypes), [], 'nothing was saved');
  assert.equal(await page.$eval(std, (c) => c.toDataURL()), before, 'the other plots stay');
  assert.deepEqual(errors, []);
  await context.close();
});

/** axe-core's serious and critical violations on the page as it is now (WCAG 2.x A and AA
 *  rules plus best practices), as `rule: target` lines. */
async function axeViolations(page) {
  // Evaluated through the DevTools protocol: the page's Content-Security-Policy (no inline
  // script) stays as it is.
  await page.evaluate(AXE);
  const result = await page.evaluate(() => window.axe.run(document, { resultTypes: ['violations'] }));
  return result.violations
    .filter((v) => v.impact === 'serious' || v.impact === 'critical')
    .flatMap((v) => v.nodes.map((n) => `${v.id} (${v.impact}): ${n.target.join(' ')} — ${v.help}`));
}

test('axe-core finds no serious or critical violation: the lab, the NGSIM section with a file, settings open', async () => {
  const { page, context } = await lab.open('', { viewport: { width: 1366, height: 900 } });
  await ready(page, { ngsim: true });
  for (const d of await page.locator('details').all()) await d.evaluate((el) => { el.open = true; });
  await page.click('#ngsim .try-sample');
  await page.waitForFunction(() => window.platoonLab.ngsim.files()[0]?.view, null, { timeout: 60000 });
  await page.evaluate(() => window.platoonLab.ngsim.addCandidate(0));
  await ngsimIdle(page);
  await page.evaluate(() => window.platoonLab.idle());
  for (const d of await page.locator('details').all()) await d.evaluate((el) => { el.open = true; });
  assert.deepEqual(await axeViolations(page), []);
  await context.close();
});

test('at 390 px nothing runs off the screen: no horizontal overflow, with NGSIM work and Table 1 shown', async () => {
  const { page, context } = await lab.open('', { viewport: { width: 390, height: 844 } });
  await ready(page, { ngsim: true });
  await page.click('#ngsim .try-sample');
  await page.waitForFunction(() => window.platoonLab.ngsim.files()[0]?.view, null, { timeout: 60000 });
  await page.evaluate(() => window.platoonLab.ngsim.addCandidate(0));
  await ngsimIdle(page);
  await page.evaluate(() => window.platoonLab.idle());
  // The plots redraw for a new layout 150 ms after the last resize of #panels or #ngsim
  // (www/main.js, ngsim.js). No fixed wait: the test watches the same resizes and measures
  // once that debounce has passed since the last one, then two frames for the redraw to land,
  // and the page is idle.
  await page.evaluate(() => {
    const seen = { last: performance.now() };
    const watch = new ResizeObserver(() => { seen.last = performance.now(); });
    for (const id of ['panels', 'ngsim']) watch.observe(document.getElementById(id));
    Object.assign(window, { resizes: seen });
  });
  for (const d of await page.locator('details').all()) await d.evaluate((el) => { el.open = true; });
  await page.waitForFunction(() => performance.now() - window.resizes.last > 150 + 50, null, { polling: 50, timeout: 30000 });
  await page.evaluate(() => new Promise((r) => { requestAnimationFrame(() => requestAnimationFrame(r)); }));
  await page.evaluate(() => window.platoonLab.idle());
  const over = await page.evaluate(() => {
    const w = document.documentElement.clientWidth;
    const wide = [...document.querySelectorAll('body *')].filter((el) => {
      if (!el.checkVisibility()) return false;
      const r = el.getBoundingClientRect();
      // Inside a box that scrolls on its own (a wide table), an element may be wider.
      for (let p = el.parentElement; p; p = p.parentElement) if (['auto', 'scroll'].includes(getComputedStyle(p).overflowX)) return false;
      return r.right > w + 1 || r.left < -1;
    }).map((el) => `${el.tagName.toLowerCase()}.${[...el.classList].join('.')} right ${Math.round(el.getBoundingClientRect().right)}`);
    return { scrollWidth: document.documentElement.scrollWidth, width: w, wide: wide.slice(0, 12) };
  });
  await page.screenshot({ path: screenshotPath('workflow-390'), fullPage: true });
  assert.deepEqual(over.wide, []);
  assert.ok(over.scrollWidth <= over.width, `the page is ${over.scrollWidth} px wide at ${over.width} px`);
  await context.close();
});
