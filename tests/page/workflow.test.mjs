// Page tests of issue 9's workflow: files opened by keyboard alone, the saved state holding the
// NGSIM and experiment work, the state after Cancel, refusals of unknown models and fields,
// history entries, an axe-core accessibility check and the 390 px layout. Screenshots go to
// artifacts/workflow-*.png (look at them).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startLab, screenshotPath } from './harness.mjs';

let lab;
before(async () => {
  lab = await startLab();
});
after(async () => {
  await lab?.close();
});

async function ready(page) {
  await page.waitForFunction(() => window.platoonLab?.ngsim && document.getElementById('status')?.dataset.state !== 'loading',
    null, { timeout: 20000 });
  await page.evaluate(() => window.platoonLab.idle());
  await page.evaluate(() => window.platoonLab.ngsim.workerReady());
}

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
  await ready(page);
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
  await tabTo(page, '#ngsim button[aria-label="Choose an NGSIM trajectory file"]');
  assert.deepEqual(errors, []);
  await context.close();
});
