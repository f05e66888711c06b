// Page tests: the static page served locally, driven in headless Chromium.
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

test('the page starts the wasm module with no console error and no foreign request', async () => {
  const { page, context, errors, foreign } = await lab.open();
  await page.waitForFunction(() => document.getElementById('status')?.textContent === 'ready', null, {
    timeout: 10000,
  });
  const items = await page.locator('#app li').allTextContents();
  assert.equal(items.length, 8);
  assert.match(items[4], /2d-idm/);
  await page.screenshot({ path: screenshotPath('start') });
  assert.deepEqual(errors, []);
  assert.deepEqual(foreign, []);
  await context.close();
});
