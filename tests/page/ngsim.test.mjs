// Page tests of the NGSIM section (www/ngsim.js): files dropped or picked with playwright, the
// summary checked against the file itself, the lane diagram and std plots checked for ink, bad
// input refused with file:line:column while the previous results stay, cancel, the collapse of
// two platoons, experiment CSVs, the field reference and the measured-leader replay.
// Screenshots go to artifacts/ngsim-*.png (look at them).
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

const VIEW = { viewport: { width: 1500, height: 1000 } };

/** A screenshot of one element of the full page (not covered by the sticky header). */
async function shot(page, selector, name) {
  const box = await page.locator(selector).evaluate((el) => {
    const r = el.getBoundingClientRect();
    return { x: r.left + window.scrollX, y: r.top + window.scrollY, width: r.width, height: r.height };
  });
  await page.screenshot({ path: screenshotPath(name), fullPage: true, clip: box });
}

const idle = (page) => page.evaluate(() => window.platoonLab.ngsim.idle());
const files = (page) => page.evaluate(() => window.platoonLab.ngsim.files());

/** Fraction of a canvas' pixels that are not (near) white. */
async function ink(page, selector) {
  return page.$eval(selector, (c) => {
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] < 235 || d[i + 1] < 235 || d[i + 2] < 235) n += 1;
    return n / (c.width * c.height);
  });
}

/** Pixels of a canvas that are the plot module's flag blue, rgb(0, 70, 255) (lane changers). */
async function bluePixels(page, selector) {
  return page.$eval(selector, (c) => {
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] < 40 && d[i + 1] > 40 && d[i + 1] < 110 && d[i + 2] > 220) n += 1;
    return n;
  });
}

/** Pixels of a canvas within `tol` of `rgb` in every channel. */
async function pixelsNear(page, selector, rgb, tol = 12) {
  return page.$eval(selector, (c, [rgb, tol]) => {
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) {
      if (Math.abs(d[i] - rgb[0]) <= tol && Math.abs(d[i + 1] - rgb[1]) <= tol && Math.abs(d[i + 2] - rgb[2]) <= tol) n += 1;
    }
    return n;
  }, [rgb, tol]);
}

/** Loads the sample through the "Try the sample file" button; returns its bytes (downloaded
 *  through the page's own link). */
async function loadSample(page, seed = 1) {
  await page.fill('#ngsim .sample-seed', String(seed));
  await page.click('#ngsim .try-sample');
  await page.waitForFunction((n) => window.platoonLab.ngsim.files().length >= n && window.platoonLab.ngsim.files().at(-1).view,
    (await files(page)).length + 1, { timeout: 60000 });
  await idle(page);
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#ngsim .sample-download')]);
  return readFileSync(await download.path());
}

/** Drops `files` ({name, text | bytes}) on the drop zone as a real drag and drop does. */
async function dropFiles(page, list, selector = '#ngsim .ngsim-drop') {
  const dt = await page.evaluateHandle((items) => {
    const d = new DataTransfer();
    for (const f of items) d.items.add(new File([f.bytes ? new Uint8Array(f.bytes) : f.text], f.name));
    return d;
  }, list.map((f) => ({ name: f.name, text: f.text, bytes: f.bytes ? [...f.bytes] : undefined })));
  await page.dispatchEvent(selector, 'dragenter', { dataTransfer: dt });
  await page.dispatchEvent(selector, 'drop', { dataTransfer: dt });
}

/** A tiny NGSIM text file: `cars` cars on lane 1 (car 1 first, 2 s apart, 10 m/s), 0.1 s frames,
 *  18 columns in feet as the original files. */
function tinyText(cars = 4, frames = 50) {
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

test('the sample file: summary from its content, lane diagram with the lane changers in blue, candidates, std plot', async (t) => {
  const { page, context, errors, foreign } = await lab.open('', VIEW);
  await ready(page, { ngsim: true });
  const bytes = await loadSample(page);
  const text = bytes.toString('utf8');
  const lines = text.split('\n').filter((l) => l.trim());
  const ids = new Set(lines.map((l) => l.split(/\s+/)[0]));
  const lanes = [...new Set(lines.map((l) => Number(l.split(/\s+/)[13])))].sort((a, b) => a - b);
  const [f] = await files(page);
  assert.equal(f.summary.format, 'ngsim-text');
  assert.equal(f.summary.bytes, bytes.length);
  assert.equal(f.summary.rows, lines.length);
  assert.equal(f.summary.vehicles, ids.size);
  assert.deepEqual(f.summary.lanes, lanes);
  assert.equal(f.summary.periods.length, 1);
  // A simulation is recorded on none of NGSIM's days: the one note says the location is named
  // after the file.
  assert.deepEqual(f.summary.problems.map((p) => [p.kind, p.action, p.count]), [['location_from_file_name', 'note', 1]]);
  assert.deepEqual(f.summary.locations.map((l) => l.name), ['ngsim-sample-2d-idm-seed-1']);
  // One location and one period: kept at once, every lane.
  assert.equal(f.kept.rows_kept, lines.length);
  // The page shows the same numbers.
  assert.equal(await page.textContent('#ngsim dd[data-key="rows"]'), lines.length.toLocaleString('en-US'));
  assert.equal(await page.textContent('#ngsim dd[data-key="vehicles"]'), String(ids.size));
  assert.match(await page.textContent('#ngsim table.ngsim-locations'), /ngsim-sample-2d-idm-seed-1/);
  assert.match(await page.textContent('#ngsim table.ngsim-problems'), /location from the file name.*named after the file/s);
  // The lane diagram of lane 1: every vehicle but none of lane 2 only; the sample's three lane
  // changers (cars 25, 40, 60) drawn in blue.
  assert.equal(f.view.lane, 1);
  assert.equal(f.view.vehicles, ids.size);
  const rowsOnLane1 = lines.filter((l) => l.split(/\s+/)[13] === '1').length;
  assert.equal(f.view.samples, rowsOnLane1);
  const laneInk = await ink(page, '#ngsim .lane-canvas');
  assert.ok(laneInk > 0.05 && laneInk < 0.9, `lane diagram ink ${laneInk}`);
  assert.ok(await bluePixels(page, '#ngsim .lane-canvas') > 200, 'lane changers in blue');
  assert.match(await page.textContent('#ngsim .lane-facts'), /3 change lanes/);
  // The ranked candidates: the simulated platoon, led by vehicle 1, with the lane changers left
  // out (95 − 3 = 92 cars on its curve).
  assert.ok(f.view.candidates >= 1);
  const first = page.locator('#ngsim table.candidates tbody tr').first();
  assert.equal(await first.locator('td').nth(1).textContent(), '1');
  assert.equal(await first.locator('td').nth(2).textContent(), '92');
  await first.locator('button.add-candidate').click();
  await idle(page);
  const curves = await page.evaluate(() => window.platoonLab.ngsim.curves());
  assert.equal(curves.length, 1);
  assert.equal(curves[0].std.length, 92);
  // The leader drives steadily: its std is the measurement noise (0.25 m/s); the oscillation
  // grows behind it.
  assert.ok(Math.abs(curves[0].std[0] - 0.25) < 0.06, `leader std ${curves[0].std[0]}`);
  assert.ok(curves[0].std.at(-1) > 4 * curves[0].std[0]);
  for (const sel of ['#ngsim .fig3', '#ngsim .fig4']) {
    const k = await ink(page, sel);
    assert.ok(k > 0.02 && k < 0.9, `${sel} ink ${k}`);
  }
  await shot(page, '#ngsim', 'ngsim-sample');
  const ms = await page.evaluate(() => window.platoonLab.ngsim.timings().laneDrawMs);
  t.diagnostic(`lane diagram (${f.view.samples} samples) drawn in ${ms.toFixed(0)} ms`);
  assert.deepEqual(errors, []);
  assert.deepEqual(foreign, []);
  await context.close();
});

test('hovering the diagram names the vehicle; clicking takes it as leader; the thresholds rebuild the lane', async () => {
  const { page, context, errors } = await lab.open('', VIEW);
  await ready(page, { ngsim: true });
  await loadSample(page);
  // Vehicle 30's position at t = 150 s: read it from the lane's data, find its pixel.
  const target = await page.evaluate(() => {
    const v = window.platoonLab.ngsim.files()[0];
    return v.view;
  });
  assert.ok(target.samples > 0);
  // The leader (vehicle 1) enters at t ≈ 0 s at Local_Y ≈ 0; at 30 s it is some 300 m in.
  const [px, py] = await page.evaluate(() => window.platoonLab.ngsim.laneChartPixel(20, 200));
  const canvas = page.locator('#ngsim .lane-canvas');
  const box = await canvas.boundingBox();
  const dpr = await page.evaluate(() => window.devicePixelRatio);
  await canvas.hover({ position: { x: px / dpr, y: py / dpr } });
  await page.waitForFunction(() => /vehicle \d+/.test(document.querySelector('#ngsim .lane-readout').textContent));
  assert.match(await page.textContent('#ngsim .lane-readout'), /^t 2\d(\.\d+)? s, Local_Y \d+(\.\d+)? m: vehicle \d+, mean \d+(\.\d+)? km\/h/);
  await canvas.click({ position: { x: px / dpr, y: py / dpr } });
  await idle(page);
  const curves = await page.evaluate(() => window.platoonLab.ngsim.curves());
  assert.equal(curves.length, 1, 'a click adds one platoon');
  assert.match(curves[0].label, /leader \d+$/);
  assert.ok(curves[0].std.length >= 2);
  assert.ok(box.width > 300);
  // A short stay is under 30 s on the lane by default; at 1000 s every vehicle is one, so no
  // platoon can be proposed; back at 30 s the candidate returns.
  await page.click('#ngsim details.thresholds summary');
  await page.fill('#ngsim .th-min_time_on_lane_s', '1000');
  await page.dispatchEvent('#ngsim .th-min_time_on_lane_s', 'change');
  await idle(page);
  assert.match(await page.textContent('#ngsim .lane-facts'), /3 change lanes, 92 stay only shortly/);
  assert.equal((await files(page))[0].view.candidates, 0);
  await page.fill('#ngsim .th-min_time_on_lane_s', '30');
  await page.dispatchEvent('#ngsim .th-min_time_on_lane_s', 'change');
  await idle(page);
  assert.equal((await files(page))[0].view.candidates, 1);
  await page.fill('#ngsim .th-min_cars', '2.5');
  await page.dispatchEvent('#ngsim .th-min_cars', 'change');
  assert.match(await page.textContent('#ngsim .ngsim-error .text'), /at least cars: 2\.5 is not a whole number/);
  assert.deepEqual(errors, []);
  await context.close();
});

test('dropped files: a portal CSV with two locations, names shown as text; the user keeps one location', async () => {
  const { page, context, errors } = await lab.open('', VIEW);
  await ready(page, { ngsim: true });
  const header = 'Vehicle_ID,Frame_ID,Total_Frames,Global_Time,Local_X,Local_Y,Global_X,Global_Y,v_length,v_Width,v_Class,v_Vel,v_Acc,Lane_ID,Preceding,Following,Space_Headway,Time_Headway,Location';
  const rows = [];
  const evil = '<img src=x onerror="window.pwned=1">';
  for (const [loc, lane] of [['us-101', 2], [evil, 1]]) {
    for (let k = 1; k <= 3; k += 1) {
      for (let f = 0; f < 40; f += 1) {
        const frame = 10 + f + 15 * k;
        rows.push([k, frame, 40, 1118846980000 + frame * 100, 6, ((f * 1.0) / 0.3048).toFixed(3), 0, 0, 15, 6, 2, 32.81, 0, lane, k - 1, 0, 0, 0, loc].join(','));
      }
    }
  }
  const csv = `${header}\r\n${rows.join('\r\n')}\r\n`;
  await dropFiles(page, [{ name: 'two-locations.csv', text: `\uFEFF${csv}` }]);
  await page.waitForFunction(() => window.platoonLab.ngsim.files().length === 1);
  await idle(page);
  let [f] = await files(page);
  assert.equal(f.summary.format, 'portal-csv');
  assert.equal(f.summary.rows, rows.length, 'CRLF and a byte-order mark read as plain lines');
  assert.equal(f.summary.locations.length, 2);
  assert.equal(f.kept, null, 'two locations: nothing is kept until the user picks');
  // The odd location name is text in a table cell, not an element.
  const cells = await page.locator('#ngsim table.ngsim-locations td').allTextContents();
  assert.ok(cells.includes(evil), cells.join(' | '));
  assert.equal(await page.locator('#ngsim img').count(), 0);
  assert.equal(await page.evaluate(() => window.pwned), undefined);
  // Keep us-101: only its rows stay.
  await page.selectOption('#ngsim .keep-location', 'us-101');
  await page.click('#ngsim button.keep');
  await page.waitForFunction(() => window.platoonLab.ngsim.files()[0].view);
  await idle(page);
  [f] = await files(page);
  assert.equal(f.kept.rows_kept, rows.length / 2);
  assert.equal(f.kept.vehicles_kept, 3);
  assert.equal(f.view.lane, 2);
  assert.ok(await ink(page, '#ngsim .lane-canvas') > 0.02);
  await shot(page, '#ngsim', 'ngsim-portal');
  // setInputFiles: the same through the file picker.
  await page.setInputFiles('#ngsim input.ngsim-input', { name: 'tiny.txt', mimeType: 'text/plain', buffer: Buffer.from(tinyText()) });
  await page.waitForFunction(() => window.platoonLab.ngsim.files().length === 2 && window.platoonLab.ngsim.files()[1].view);
  await idle(page);
  const tiny = (await files(page))[1];
  assert.equal(tiny.summary.rows, 4 * 50);
  assert.equal(tiny.summary.vehicles, 4);
  assert.deepEqual(errors, []);
  await context.close();
});

test('the problem list says which kinds a summary cannot know, and shows them once rows are kept', async () => {
  const { page, context, errors } = await lab.open('', VIEW);
  await ready(page, { ngsim: true });
  const header = 'Vehicle_ID,Frame_ID,Total_Frames,Global_Time,Local_X,Local_Y,Global_X,Global_Y,v_length,v_Width,v_Class,v_Vel,v_Acc,Lane_ID,Preceding,Following,Space_Headway,Time_Headway,Location';
  const rows = [];
  for (const [loc, lane] of [['us-101', 2], ['i-80', 1]]) {
    for (let k = 1; k <= 3; k += 1) {
      for (let f = 0; f < 40; f += 1) {
        const frame = 10 + f + 15 * k;
        rows.push([k, frame, 40, 1118846980000 + frame * 100, 6, ((f * 1.0) / 0.3048).toFixed(3), 0, 0, 15, 6, 2, 32.81, 0, lane, k - 1, 0, 0, 0, loc].join(','));
      }
    }
  }
  // Two files concatenated: us-101's first three rows again at the end, the same bytes.
  const csv = `${header}\n${[...rows, ...rows.slice(0, 3)].join('\n')}\n`;
  await dropFiles(page, [{ name: 'dup.csv', text: csv }]);
  await page.waitForFunction(() => window.platoonLab.ngsim.files().length === 1);
  await idle(page);
  let [f] = await files(page);
  assert.equal(f.kept, null, 'two locations: nothing is kept until the user picks');
  assert.deepEqual(f.summary.not_checked, ['duplicate_row', 'conflicting_row']);
  // The summary's own list says what it has not checked, in the core's words.
  const words = ['duplicate row', 'conflicting row'];
  assert.equal(await page.textContent('#ngsim .ngsim-summary .not-checked'),
    `Not checked yet: ${words.join(', ')} (found among the rows kept; the summary keeps none).`);
  assert.doesNotMatch(await page.textContent('#ngsim .ngsim-summary'), /duplicate row \(/);
  // Keeping us-101 finds the three duplicates: the list shows them with their lines.
  await page.selectOption('#ngsim .keep-location', 'us-101');
  await page.click('#ngsim button.keep');
  await page.waitForFunction(() => window.platoonLab.ngsim.files()[0].view);
  await idle(page);
  [f] = await files(page);
  const dup = f.kept.problems.find((p) => p.kind === 'duplicate_row');
  assert.equal(dup.count, 3);
  const row = await page.locator('#ngsim table.ngsim-problems tr', { hasText: words[0] }).innerText();
  assert.match(row, /\b3\b/, row);
  assert.match(row, new RegExp(dup.first_lines.join(', ')), row);
  assert.equal(await page.textContent('#ngsim .ngsim-summary .not-checked'),
    `${words.join(', ')}: checked among the ${f.kept.rows_kept} kept rows only.`);
  assert.deepEqual(errors, []);
  await context.close();
});

test('a selection that keeps nothing says why in the core\'s words', async () => {
  const { page, context, errors } = await lab.open('', VIEW);
  await ready(page, { ngsim: true });
  // Car 1 on lane 1 in the first period, car 2 on lane 2 five minutes later (a second period).
  const lines = [];
  for (const [id, first, lane] of [[1, 100, 1], [2, 3100, 2]]) {
    for (let f = 0; f < 50; f += 1) {
      const frame = first + f;
      lines.push([id, frame, 50, 1118846980000 + frame * 100, 6, ((f * 1.0) / 0.3048).toFixed(3), 0, 0, 15, 6, 2, (10 / 0.3048).toFixed(2), 0, lane, 0, 0, 0, 0].join(' '));
    }
  }
  await page.setInputFiles('#ngsim input.ngsim-input', { name: 'two-periods.txt', mimeType: 'text/plain', buffer: Buffer.from(`${lines.join('\n')}\n`) });
  await page.waitForFunction(() => window.platoonLab.ngsim.files().length === 1);
  await idle(page);
  const [f] = await files(page);
  assert.equal(f.summary.periods.length, 2);
  // The first period, on the lane only the second period's car drove.
  await page.selectOption('#ngsim .keep-period', '0');
  await page.selectOption('#ngsim .keep-lane', '2');
  await page.click('#ngsim button.keep');
  const error = page.locator('#ngsim .ngsim-error .text');
  await error.waitFor();
  assert.equal(await error.innerText(),
    "two-periods.txt: the filter kept none of the file's 100 rows (no row of the chosen location and lanes is inside the time range)");
  assert.deepEqual(errors, []);
  await context.close();
});

test('bad files show their file:line:column message and the previous results stay', async () => {
  const { page, context, errors } = await lab.open('', VIEW);
  await ready(page, { ngsim: true });
  await loadSample(page);
  const before = await files(page);
  const laneInk = await ink(page, '#ngsim .lane-canvas');
  const refused = [
    { name: 'empty.txt', text: '', want: /^empty\.txt: the file is empty/ },
    { name: 'garbage.bin', bytes: Buffer.from([0x31, 0x20, 0x32, 0x00, 0xff, 0xfe, 0x07, 0x41]), want: /^garbage\.bin:1:\d+: / },
    { name: 'header-only.csv', text: 'Vehicle_ID,Frame_ID,Local_Y,v_Vel,Lane_ID\r\n', want: /^header-only\.csv:1: .*header line but no data/ },
    { name: 'wrong-columns.csv', text: 'Vehicle_ID,Frame_ID,Local_Y,v_Vel\n1,2,3,4\n', want: /^wrong-columns\.csv:1(:\d+)?: .*Lane_ID/ },
    { name: 'words.txt', text: 'hello world\nthis is not ngsim\n', want: /^words\.txt:1(:\d+)?: / },
  ];
  for (const bad of refused) {
    if (bad.bytes) await page.setInputFiles('#ngsim input.ngsim-input', { name: bad.name, mimeType: 'application/octet-stream', buffer: bad.bytes });
    else await dropFiles(page, [bad]);
    await page.waitForFunction((name) => document.querySelector('#ngsim .ngsim-error')?.textContent.includes(name), bad.name);
    await idle(page);
    const msg = await page.textContent('#ngsim .ngsim-error .text');
    assert.match(msg, bad.want, msg);
    assert.match(msg, /load refused/);
    assert.deepEqual((await files(page)).map((f) => f.name), before.map((f) => f.name), `${bad.name}: the loaded files stay`);
  }
  await shot(page, '#ngsim', 'ngsim-refused');
  // The sample's summary and diagram are still on the page.
  assert.equal(await page.textContent('#ngsim dd[data-key="file"]'), before[0].name);
  assert.equal(await ink(page, '#ngsim .lane-canvas'), laneInk);
  // Lines that are skipped (text in a number, a truncated last line) are problems in the
  // summary, each with its file:line:column.
  const good = tinyText(3, 30).split('\n').filter(Boolean);
  good[4] = good[4].split(' ').map((c, i) => (i === 5 ? '12.x' : c)).join(' ');
  const cut = good.pop().split(' ').slice(0, 9).join(' ');
  await dropFiles(page, [{ name: 'skips.txt', text: `${good.join('\n')}\n${cut}` }]);
  await page.waitForFunction(() => window.platoonLab.ngsim.files().length === 2);
  await idle(page);
  const s = (await files(page))[1].summary;
  const kinds = Object.fromEntries(s.problems.map((p) => [p.kind, p]));
  assert.equal(kinds.bad_number.count, 1);
  assert.deepEqual(kinds.bad_number.first_lines, [5]);
  assert.match(kinds.bad_number.first.message, /^skips\.txt:5:6: /);
  assert.equal(kinds.truncated_last_line.count, 1);
  assert.equal(s.rows, 3 * 30 - 2);
  const problemText = await page.locator('#ngsim table.ngsim-problems').textContent();
  assert.match(problemText, /skips\.txt:5:6:/);
  await shot(page, '#ngsim .ngsim-summary', 'ngsim-problems');
  assert.deepEqual(errors, []);
  await context.close();
});

test('a long load shows progress and can be cancelled; what was loaded stays', async () => {
  const { page, context, errors } = await lab.open('', VIEW);
  await ready(page, { ngsim: true });
  await loadSample(page);
  // A 640 MB file made in the page from the sample repeated (a Blob of references, no copy).
  await page.evaluate(() => {
    const input = document.querySelector('#ngsim input.ngsim-input');
    const big = new File(Array(100).fill(window.platoonLab.ngsim.sampleFile()), 'big.txt');
    const dt = new DataTransfer();
    dt.items.add(big);
    input.files = dt.files;
    input.dispatchEvent(new Event('change'));
  });
  await page.waitForFunction(() => {
    const p = document.querySelector('#ngsim .ngsim-progress');
    return !p.hidden && p.querySelector('progress').value > 0;
  }, null, { timeout: 30000 });
  assert.match(await page.textContent('#ngsim .ngsim-progress .progress-text'), /big\.txt \(summary pass\): [\d.]+ MB of 64\d(\.\d)? MB · [\d.]+ MB\/s/);
  await shot(page, '#ngsim', 'ngsim-progress');
  // Cancel in the same task that sees the load still going (a click from here could land
  // after it had finished, and then there is nothing to cancel). The load is long by a bound:
  // 640 MB for its summary pass alone, at the MB/s the progress line reports: seconds; the
  // read comes right after its first progress; a load that had ended is reported below, not
  // passed.
  const cancelled = await page.evaluate(() => {
    const p = document.querySelector('#ngsim .ngsim-progress');
    if (/** @type {HTMLElement} */ (p).hidden) return 'not running';
    /** @type {HTMLButtonElement} */ (document.querySelector('#ngsim .ngsim-cancel')).click();
    return 'cancelled while running';
  });
  assert.equal(cancelled, 'cancelled while running');
  await idle(page);
  assert.match(await page.textContent('#ngsim .ngsim-note'), /big\.txt was cancelled; nothing was changed/);
  assert.equal(await page.locator('#ngsim .ngsim-progress').isHidden(), true);
  const after = await files(page);
  assert.deepEqual(after.map((f) => f.name), ['ngsim-sample-2d-idm-seed-1.txt']);
  assert.ok(after[0].view, 'the sample is still open');
  assert.deepEqual(errors, []);
  await context.close();
});

test('two platoons collapse onto one curve with the shift shown and editable; field reference and leader replay (offline)', async () => {
  const { page, context, errors, foreign } = await lab.open('', VIEW);
  await ready(page, { ngsim: true });
  await context.setOffline(true);
  await loadSample(page);
  // The chosen leaders are drawn on the lane diagram in their curves' colours (palette 0 is
  // rgb(31, 119, 180), a colour no speed and not the lane changers' blue).
  const paletteBlue = [31, 119, 180];
  assert.equal(await pixelsNear(page, '#ngsim .lane-canvas', paletteBlue), 0);
  await page.evaluate(() => window.platoonLab.ngsim.addLeader(1));
  await page.evaluate(() => window.platoonLab.ngsim.addLeader(30));
  await idle(page);
  assert.deepEqual(await page.evaluate(() => window.platoonLab.ngsim.laneHighlights()),
    [{ vehicle: 0, colour: 0, label: 'leader 1 (platoon curve)' }, { vehicle: 29, colour: 1, label: 'leader 30 (platoon curve)' }]);
  assert.ok(await pixelsNear(page, '#ngsim .lane-canvas', paletteBlue) > 500, 'leader 1 drawn in its colour');
  await shot(page, '#ngsim .lane-canvas', 'ngsim-lane-leaders');
  const curves = await page.evaluate(() => window.platoonLab.ngsim.curves());
  assert.deepEqual(curves.map((c) => c.std.length), [92, 64]);
  // Vehicle 30 is car 29 of the first platoon (car 25 changes lanes), so the second curve is the
  // first one seen from car 29 on: its shift is near 28 cars (noise and the model's own
  // wiggles move the best fit by a few cars).
  const c = await page.evaluate(() => window.platoonLab.ngsim.collapse());
  assert.equal(c.shifts[0], 0);
  assert.ok(c.shifts[1] > 20 && c.shifts[1] < 34, `shift ${c.shifts[1]}`);
  assert.ok(c.fit.r_squared > 0.7, `merged fit R² ${c.fit.r_squared}`);
  const shiftInput = page.locator('#ngsim .curves-table tbody tr').nth(1).locator('input.shift');
  assert.equal(Number(await shiftInput.inputValue()).toFixed(1), c.shifts[1].toFixed(1));
  assert.match(await page.textContent('#ngsim .collapse-facts'), /merged fit \(Figure 4b\)/);
  await shot(page, '#ngsim .ngsim-curves', 'ngsim-collapse');
  // Editing the shift keeps it and refits: a worse alignment, a larger misfit.
  await shiftInput.fill('0');
  await shiftInput.dispatchEvent('change');
  await idle(page);
  const edited = await page.evaluate(() => window.platoonLab.ngsim.collapse());
  assert.deepEqual(edited.shifts, [0, 0]);
  assert.ok(edited.dataset_rmse[1] > c.dataset_rmse[1] * 1.2, `${edited.dataset_rmse[1]} vs ${c.dataset_rmse[1]}`);
  await page.click('#ngsim button.auto-shift');
  await idle(page);
  const again = await page.evaluate(() => window.platoonLab.ngsim.collapse());
  assert.ok(Math.abs(again.shifts[1] - c.shifts[1]) < 1e-6);
  // The merged fit as the panels' field reference: Table 1 is computed against it.
  await page.click('#ngsim button.use-reference');
  await page.evaluate(() => window.platoonLab.idle());
  assert.match(await page.textContent('#table1'), /./);
  assert.match(await page.textContent('#table1-reference'), /your data \(2 curves, merged fit\)/);
  const panelRef = await page.evaluate(() => window.platoonLab.panels()[0].summary);
  assert.ok(panelRef, 'the panel re-ran');
  const state = await page.evaluate(() => window.platoonLab.state());
  assert.ok(state.panels.length >= 1);
  // Drive panel #1's leader with the first platoon's measured leader speed.
  await page.locator('#ngsim .curves-table tbody tr').first().locator('button.drive-button').click();
  await page.evaluate(() => window.platoonLab.idle());
  const pert = (await page.evaluate(() => window.platoonLab.state())).panels[0].scenario.perturbation;
  assert.equal(pert.kind, 'replay');
  assert.equal(pert.dt, 0.1);
  assert.ok(pert.speeds.length > 100, `${pert.speeds.length} samples`);
  assert.match(await page.textContent('#ngsim .ngsim-note'), /Panel #1's leader now replays/);
  await page.screenshot({ path: screenshotPath('ngsim-reference'), fullPage: true });
  // The header's reset restores the paper fit, and the NGSIM section says so.
  assert.match(await page.textContent('#ngsim .use-reference'), /Paper fit as field reference/);
  await page.click('#reference-reset');
  await page.evaluate(() => window.platoonLab.idle());
  assert.equal(await page.textContent('#reference-name'), 'paper fit');
  assert.equal(await page.textContent('#ngsim .use-reference'), 'Use as field reference');
  assert.equal(await page.locator('#ngsim .ref-on').count(), 0);
  assert.deepEqual(errors, []);
  assert.deepEqual(foreign, []);
  await context.close();
});

test('a panic in the NGSIM worker is reported, the worker restarted, and the file can be kept again', async () => {
  const { page, context } = await lab.open('', VIEW);
  await ready(page, { ngsim: true });
  await loadSample(page);
  const reply = await page.evaluate(() => window.platoonLab.ngsim.crashTest('on purpose'));
  assert.match(reply, /NGSIM worker crashed: crash test: on purpose/);
  assert.match(await page.textContent('#ngsim .ngsim-error .text'), /crashed: crash test: on purpose; it was restarted — load the files again/);
  let [f] = await files(page);
  assert.equal(f.kept, null);
  assert.equal(await page.locator('#ngsim .ngsim-lane').isHidden(), true);
  // The summary stays; keeping the selection reads the file again in the fresh worker.
  await page.click('#ngsim button.keep');
  await page.waitForFunction(() => window.platoonLab.ngsim.files()[0].view);
  await idle(page);
  [f] = await files(page);
  assert.equal(f.kept.rows_kept, f.summary.rows);
  assert.ok(await ink(page, '#ngsim .lane-canvas') > 0.05);
  await context.close();
});

test('an NGSIM worker that cannot load says why, is not restarted in a loop, and starts at the next request', async () => {
  const { page, context } = await lab.open('', VIEW);
  await ready(page, { ngsim: true });
  // From now on the worker script does not load (as if the page had gone offline before it had).
  let fetches = 0;
  await context.route('**/www/worker.js*', (route) => { fetches += 1; return route.abort(); });
  // Count the workers the page makes and their error events from now on; the counter's
  // listener runs before the page's own onerror, in the same dispatch.
  await page.evaluate(() => {
    const Native = window.Worker;
    const count = { made: 0, errors: 0 };
    Object.assign(window, { workerCount: count });
    window.Worker = class extends Native {
      constructor(url, options) {
        super(url, options);
        count.made += 1;
        this.addEventListener('error', () => { count.errors += 1; });
      }
    };
  });
  const reply = await page.evaluate(() => window.platoonLab.ngsim.crashTest('on purpose'));
  assert.match(reply, /NGSIM worker crashed/);
  // The replacement failed and the page has handled it (an event, not a wait).
  await page.waitForFunction(() => window.workerCount.errors >= 1);
  assert.deepEqual(await page.evaluate(() => window.workerCount), { made: 1, errors: 1 }, 'one restart attempt, not a loop');
  await page.click('#ngsim .try-sample');
  await page.waitForFunction(() => /could not start/.test(document.querySelector('#ngsim .ngsim-error .text')?.textContent ?? ''));
  assert.deepEqual(await page.evaluate(() => window.workerCount), { made: 2, errors: 2 }, 'the request tried to start it once');
  assert.equal(fetches, 2);
  assert.equal((await files(page)).length, 0);
  // Back online: the next request starts the worker and works.
  await context.unroute('**/www/worker.js*');
  await loadSample(page);
  const [f] = await files(page);
  assert.ok(f.view, 'the sample is loaded and its lane drawn');
  await context.close();
});

test('an experiment CSV gives its std curve (roles detected, unit picked by the user) and merges', async () => {
  const { page, context, errors } = await lab.open('', VIEW);
  await ready(page, { ngsim: true });
  // Car k's speed 36 + k·sin(t) km/h over whole periods: its std is k/√2 km/h.
  const rows = ['time,lead,c2,c3,c4,c5,note'];
  const n = 2000;
  for (let i = 0; i < n; i += 1) {
    const t = (i / n) * 20 * Math.PI;
    rows.push([t.toFixed(6), ...[1, 2, 3, 4, 5].map((k) => (36 + k * Math.sin(t)).toFixed(6)), 'x'].join(','));
  }
  const file = { name: 'experiment.csv', mimeType: 'text/csv', buffer: Buffer.from(`${rows.join('\n')}\n`) };
  await page.setInputFiles('#ngsim .exp-only input', file);
  await page.waitForSelector('#ngsim .ngsim-experiment:not([hidden]) .exp-role');
  await idle(page);
  assert.equal(await page.inputValue('#ngsim .exp-role[data-column="time"]'), 'time', 'the time column is detected');
  assert.equal(await page.inputValue('#ngsim .exp-role[data-column="note"]'), 'unknown', 'a text column is no speed');
  await page.selectOption('#ngsim .exp-unit', 'km/h');
  await idle(page);
  await shot(page, '#ngsim .ngsim-experiment', 'ngsim-experiment');
  await page.click('#ngsim .exp-add');
  await idle(page);
  const [curve] = await page.evaluate(() => window.platoonLab.ngsim.curves());
  assert.equal(curve.kind, 'experiment');
  assert.equal(curve.std.length, 5);
  curve.std.forEach((s, i) => {
    const want = (i + 1) / Math.SQRT2 / 3.6;
    assert.ok(Math.abs(s - want) < 2e-3 * want, `car ${i + 1}: ${s} vs ${want}`);
  });
  // A text column picked as a speed is refused with its line and column.
  await page.setInputFiles('#ngsim .experiment-input', file);
  await page.waitForSelector('#ngsim .ngsim-experiment:not([hidden]) .exp-role');
  await idle(page);
  await page.selectOption('#ngsim .exp-role[data-column="note"]', 'speed');
  await idle(page);
  assert.match(await page.textContent('#ngsim .exp-error .text'), /^experiment\.csv:2:7: speed 'x' of column 'note' is not a number/);
  assert.equal((await page.evaluate(() => window.platoonLab.ngsim.curves())).length, 1);
  // With a platoon from the sample it merges into one collapse.
  await loadSample(page);
  await page.evaluate(() => window.platoonLab.ngsim.addLeader(1));
  await idle(page);
  const c = await page.evaluate(() => window.platoonLab.ngsim.collapse());
  assert.equal(c.shifts.length, 2);
  assert.deepEqual(errors, []);
  await context.close();
});
