// Page tests of the page's frame: the layout at 1920, 1366 and 390 px (plots side by side on a
// wide screen, no caption, label or button cut or wrapped, nothing off the screen), the status
// pill (busy while any worker has work, whatever the feature) and the introduction (shown the
// first time, hidden by its button, still hidden on reload). Screenshots go to
// artifacts/layout-*.png (look at them).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { ready, screenshotPath, startLab } from './harness.mjs';

let lab;
before(async () => {
  lab = await startLab();
});
after(async () => {
  await lab?.close();
});

const panel = (n) => `.panel[data-panel="${n}"]`;

/** Opens every panel's Parameters and Scenario sections (their fields are laid out only then). */
async function openSettings(page) {
  await page.$$eval('.panel details.settings', (ds) => { for (const d of ds) d.open = true; });
}

/** Elements under `root` matching `sel` whose text is cut: wider or taller than their box
 *  (scrollWidth > clientWidth, or scrollHeight > clientHeight + 1), as `"text: scroll > client"`. */
function clipped(page, sel) {
  return page.$$eval(sel, (els) => els
    .filter((e) => e.getClientRects().length > 0 && e.closest('[hidden]') === null)
    .filter((e) => e.scrollWidth > e.clientWidth || e.scrollHeight > e.clientHeight + 1)
    .map((e) => `${e.textContent.trim()}: ${e.scrollWidth}x${e.scrollHeight} > ${e.clientWidth}x${e.clientHeight}`));
}

/** Visible selects under `sel` whose chosen option's text is wider than the room the select
 *  gives it (its content box less the drop-down arrow, 20 px), as `"text: needed > room"`: a
 *  select clips its text without scrolling, so its own scrollWidth cannot tell. */
function cutSelects(page, sel = 'select') {
  return page.$$eval(sel, (els) => {
    const g = document.createElement('canvas').getContext('2d');
    return els
      .filter((e) => e.getClientRects().length > 0 && e.closest('[hidden]') === null && e.selectedOptions.length)
      .map((e) => {
        const cs = getComputedStyle(e);
        g.font = `${cs.fontStyle} ${cs.fontWeight} ${cs.fontSize} ${cs.fontFamily}`;
        const text = e.selectedOptions[0].textContent.trim();
        const room = e.clientWidth - parseFloat(cs.paddingLeft) - parseFloat(cs.paddingRight) - 20;
        return { text, need: Math.ceil(g.measureText(text).width), room: Math.floor(room) };
      })
      .filter((x) => x.need > x.room)
      .map((x) => `${x.text}: ${x.need} > ${x.room}`);
  });
}

/** Opens panel `n`'s Calibrate and Map sections (built when first opened) and shows the
 *  trajectory settings too, so that every select of the sections is laid out. */
async function openCalib(page, n = 1) {
  for (const section of ['calibrate', 'map']) {
    const d = page.locator(`${panel(n)} details[data-section="${section}"]`);
    if (!(await d.evaluate((e) => e.open))) await d.locator('summary').click();
  }
  await page.locator(`${panel(n)} details[data-section="calibrate"] .calib-traj`).evaluate((e) => { e.hidden = false; });
}

/** Visible buttons whose label runs over two lines or out of the button. */
function wrappedButtons(page) {
  return page.$$eval('button', (bs) => bs
    .filter((b) => b.getClientRects().length > 0)
    .filter((b) => {
      const lh = parseFloat(getComputedStyle(b).lineHeight) || 18;
      const pad = parseFloat(getComputedStyle(b).paddingTop) + parseFloat(getComputedStyle(b).paddingBottom);
      return b.scrollWidth > b.clientWidth || b.clientHeight - pad > 1.5 * lh;
    })
    .map((b) => `${b.textContent.trim()} (${b.clientWidth}x${b.clientHeight})`));
}

/** Elements that reach past the right edge of a `width` px screen. */
function offScreen(page, width) {
  return page.$$eval('body *', (els, w) => els
    .filter((e) => e.getClientRects().length > 0 && e.closest('[hidden], .table-box, #ngsim table, .exp-tables, dialog') === null)
    .filter((e) => e.getBoundingClientRect().right > w + 0.5)
    .slice(0, 10)
    .map((e) => `${e.tagName.toLowerCase()}.${e.className} right ${Math.round(e.getBoundingClientRect().right)}`), width);
}

/** The boxes of panel `n`'s visible figures: `[{key, left, top, width}]`. */
function figures(page, n) {
  return page.$$eval(`${panel(n)} > .plots > figure`, (fs) => fs.filter((f) => !f.hidden).map((f) => {
    const r = f.getBoundingClientRect();
    return { key: f.dataset.plot, left: Math.round(r.left), top: Math.round(r.top), width: Math.round(r.width) };
  }));
}

test('at 1920 px the plots stand side by side and the inputs are not stretched', async () => {
  const { page, context, errors } = await lab.open('', { viewport: { width: 1920, height: 1080 } });
  await ready(page);
  await openSettings(page);
  const figs = await figures(page, 1);
  const rows = new Set(figs.map((f) => f.top));
  assert.ok(figs.length >= 5, JSON.stringify(figs));
  // four plots to a row in a panel 1896 px wide (six plots on two rows, not six rows)
  assert.ok(rows.size <= 2, `${rows.size} rows of plots: ${JSON.stringify(figs)}`);
  for (const f of figs) assert.ok(f.width >= 400 && f.width <= 700, `${f.key} is ${f.width} px wide`);
  const inputs = await page.$$eval(`${panel(1)} .field input`, (is) => is.filter((i) => i.getClientRects().length).map((i) => i.clientWidth));
  assert.ok(inputs.length > 5 && Math.max(...inputs) < 300, `inputs ${Math.max(...inputs)} px wide`);
  assert.deepEqual(await clipped(page, 'figcaption .caption, .field .name'), []);
  assert.deepEqual(await wrappedButtons(page), []);
  // the Calibrate and Map sections' selects ("fit to", "objective", "loop" …) show their
  // chosen text whole
  await openCalib(page);
  assert.deepEqual(await cutSelects(page, `${panel(1)} .calib-sections select`), []);
  assert.deepEqual(await clipped(page, `${panel(1)} .calib-sections .field .name, ${panel(1)} .calib-sections caption`), []);
  await page.evaluate(() => window.scrollTo(0, 0));
  await page.screenshot({ path: screenshotPath('layout-1920') });
  assert.deepEqual(errors, []);
  await context.close();
});

test('at 1366 px with the paper comparison\'s four panels no caption, label or button is cut or wrapped', async () => {
  const { page, context, errors } = await lab.open('', { viewport: { width: 1366, height: 900 } });
  await ready(page);
  await page.click('#paper');
  await ready(page);
  assert.equal(await page.locator('.panel').count(), 4);
  await openSettings(page);
  // the four panels side by side, one row
  const tops = await page.$$eval('.panel', (ps) => ps.map((p) => Math.round(p.getBoundingClientRect().top)));
  assert.equal(new Set(tops).size, 1, `panels at ${tops}`);
  assert.deepEqual(await clipped(page, 'figcaption .caption, .field .name, .panel-title, .facts > *, header.top nav label'), []);
  assert.deepEqual(await wrappedButtons(page), []);
  // each panel's model picker shows its model's whole name
  assert.deepEqual(await cutSelects(page, '.panel header select'), []);
  // the Calibrate and Map sections' selects show their chosen text whole in every panel
  for (const n of [1, 2, 3, 4]) await openCalib(page, n);
  assert.deepEqual(await cutSelects(page, '.calib-sections select'), []);
  assert.deepEqual(await clipped(page, '.calib-sections .field .name, .calib-sections caption'), []);
  assert.deepEqual(await wrappedButtons(page), []);
  assert.deepEqual(await offScreen(page, 1366), []);
  assert.ok(await page.evaluate(() => document.documentElement.scrollWidth) <= 1366);
  await page.evaluate(() => window.scrollTo(0, 0));
  await page.screenshot({ path: screenshotPath('layout-1366') });
  assert.deepEqual(errors, []);
  await context.close();
});

test('at 390 px nothing runs off the screen, the introduction included', async () => {
  const { page, context, errors } = await lab.open('', { viewport: { width: 390, height: 844 } });
  await ready(page);
  assert.equal(await page.isVisible('#intro'), true);
  await openSettings(page);
  assert.ok(await page.evaluate(() => document.documentElement.scrollWidth) <= 390);
  assert.deepEqual(await offScreen(page, 390), []);
  assert.deepEqual(await clipped(page, 'figcaption .caption, .field .name'), []);
  assert.deepEqual(await wrappedButtons(page), []);
  // the Calibrate and Map sections' selects ("fit to", "objective", "loop" …) show their
  // chosen text whole
  await openCalib(page);
  assert.deepEqual(await cutSelects(page, `${panel(1)} .calib-sections select`), []);
  assert.deepEqual(await clipped(page, `${panel(1)} .calib-sections .field .name, ${panel(1)} .calib-sections caption`), []);
  await page.screenshot({ path: screenshotPath('layout-390'), fullPage: true });
  assert.deepEqual(errors, []);
  await context.close();
});

test('the introduction: shown the first time, hidden by keyboard, still hidden on reload', async () => {
  const { page, context, errors } = await lab.open('', { viewport: { width: 1366, height: 900 } });
  await ready(page);
  const intro = page.locator('#intro');
  assert.equal(await intro.isVisible(), true);
  const text = await intro.innerText();
  assert.match(text, /Tian, Jiang, Jia, Gao and Ma/);
  assert.match(text, /concave growth pattern of traffic oscillations/);
  assert.equal(await page.locator('#intro ol > li').count(), 3);
  // the documentation: the repository's README, by a relative link (the page works offline)
  assert.equal(await page.getAttribute('#intro a', 'href'), 'README.md');
  // it comes first: above the panels
  const [introTop, panelsTop] = await page.$$eval('#intro, #panels', (els) => els.map((e) => e.getBoundingClientRect().top));
  assert.ok(introTop < panelsTop);
  // Tab reaches the documentation link and then the button; Enter hides the introduction
  await page.focus('#intro a');
  await page.keyboard.press('Tab');
  assert.equal(await page.evaluate(() => document.activeElement?.id), 'intro-close');
  await page.keyboard.press('Enter');
  assert.equal(await intro.isHidden(), true);
  assert.equal(await page.evaluate(() => document.activeElement?.id), 'add-panel');
  await page.reload();
  await ready(page);
  assert.equal(await intro.isHidden(), true);
  // another browser profile (a new context) sees it again
  const other = await lab.open('', { viewport: { width: 1366, height: 900 } });
  await ready(other.page);
  assert.equal(await other.page.isVisible('#intro'), true);
  await other.context.close();
  assert.deepEqual(errors, []);
  await context.close();
});

/** Records every state and text of the status pill from the page's start (an init script). */
function recordStatus() {
  /** @type {[string, string][]} */
  const log = [];
  window.__status = log;
  const watch = () => {
    const el = document.getElementById('status');
    if (!el) return;
    const note = () => log.push([el.dataset.state ?? '', el.textContent ?? '']);
    note();
    new MutationObserver(note).observe(el, { attributes: true, childList: true, characterData: true, subtree: true });
  };
  if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', watch);
  else watch();
}

/** The pill's states since `from` (an index into its log), with repeats merged. */
async function statusSince(page, from) {
  const log = await page.evaluate(() => window.__status);
  const out = [];
  for (const [state, text] of log.slice(from)) if (out.at(-1)?.[1] !== text) out.push([state, text]);
  return out;
}

test('the status pill is busy through a calibration and an NGSIM file\'s parsing, ready once they are done', async () => {
  const state = {
    version: 1, sharedAxes: true, reference: null,
    panels: [{ spec: { model: '2d-idm', params: {} }, scenario: { n_vehicles: 20, duration: 300, window: [100, 300], trace_cars: [20] }, seed: 1, seeds: 2 }],
  };
  const { page, context, errors } = await lab.open(`#lab=${encodeURIComponent(JSON.stringify(state))}`, { init: recordStatus });
  await ready(page);
  assert.equal(await page.getAttribute('#status', 'data-state'), 'ready');

  // A calibration: its evaluations go through the engine's queue, batch after batch; the pill
  // never says "ready" between them.
  const d = page.locator(`${panel(1)} details[data-section="calibrate"]`);
  await d.locator('summary').click();
  await page.fill(`${panel(1)} [data-key="budget"]`, '30');
  let from = (await page.evaluate(() => window.__status.length));
  await page.locator(`${panel(1)} button.calibrate`).click();
  await page.waitForFunction(() => window.platoonLab.calib(0)?.result?.status === 'done', null, { timeout: 60000 });
  await page.evaluate(() => window.platoonLab.idle());
  let seen = await statusSince(page, from);
  assert.ok(seen.length >= 2, JSON.stringify(seen));
  assert.deepEqual(seen.at(-1), ['ready', 'ready']);
  assert.ok(seen.slice(0, -1).every(([s]) => s === 'running'), JSON.stringify(seen));
  assert.ok(seen.some(([, t]) => /calibration/.test(t)), JSON.stringify(seen));

  // NGSIM parsing, in the NGSIM section's own worker
  from = (await page.evaluate(() => window.__status.length));
  await page.click('#ngsim .try-sample');
  await page.waitForFunction(() => window.platoonLab.ngsim.files().at(-1)?.view, null, { timeout: 60000 });
  await page.evaluate(() => window.platoonLab.ngsim.idle());
  await page.evaluate(() => window.platoonLab.idle());
  seen = await statusSince(page, from);
  assert.ok(seen.some(([s, t]) => s === 'running' && /NGSIM/.test(t)), JSON.stringify(seen));
  assert.deepEqual(seen.at(-1), ['ready', 'ready']);
  assert.equal(await page.getAttribute('#status', 'data-state'), 'ready');
  assert.deepEqual(errors, []);
  await context.close();
});
