// The page renders the core's tables and keeps no copy of them: the model pickers list exactly
// the core's registry (src/models), a panel's leader choices are the core's
// (src/sim/paper.rs), and no script in www/ spells a model id, label or name.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, readdirSync } from 'node:fs';
import { join } from 'node:path';
import { ROOT, ready, startLab } from './harness.mjs';

let lab;
before(async () => {
  lab = await startLab();
});
after(async () => {
  await lab?.close();
});

/** The core's tables, read from a fresh instance of the page's wasm module. */
async function coreTables(page) {
  return page.evaluate(async () => {
    const m = await import(new URL('www/pkg/platoon_lab.js', document.baseURI).href);
    await m.default();
    return { models: m.models(), leader: m.leaderChoices(), paper: m.paperExperiments() };
  });
}

const options = (page, selector) => page.$$eval(`${selector} option`, (os) => os.map((o) => [o.value, o.textContent]));

test('the model pickers list exactly the core registry, in its order', async () => {
  const { page, context, errors } = await lab.open();
  await ready(page, { status: 'ready' });
  const core = await coreTables(page);
  assert.ok(core.models.length >= 8);
  assert.deepEqual(await options(page, '.panel[data-panel="1"] select.model'), core.models.map((m) => [m.id, `${m.label} — ${m.name}`]));
  assert.deepEqual(await options(page, '#ngsim select.sample-model'), core.models.map((m) => [m.id, m.name]));
  // The panel's title uses the registry's short label.
  const model = (await page.evaluate(() => window.platoonLab.panels()))[0].model;
  assert.equal(await page.textContent('.panel[data-panel="1"] .panel-title'), `#1 ${core.models.find((m) => m.id === model).label}`);
  // The leader perturbations are the core's (a replay only once measured data set one).
  await page.locator('.panel[data-panel="1"] details.settings').nth(1).locator('summary').click();
  assert.deepEqual(await options(page, '.panel[data-panel="1"] select[aria-label="leader perturbation"]'),
    core.leader.filter((c) => c.preset).map((c) => [c.kind, c.label]));
  assert.deepEqual(errors, []);
  await context.close();
});

test('the Figure 7 button runs the core\'s Figure 7 experiment', async () => {
  const { page, context, errors } = await lab.open();
  await ready(page, { status: 'ready' });
  const core = await coreTables(page);
  const fig7 = core.paper.experiments.find((e) => e.id === 'figure7');
  await page.click('#figure7');
  await ready(page, { status: 'ready' });
  const state = await page.evaluate(() => window.platoonLab.state());
  assert.deepEqual(state.panels.map((p) => p.spec.model), fig7.models);
  for (const p of state.panels) {
    assert.equal(p.seeds, core.paper.seeds);
    assert.deepEqual(p.scenario.perturbation, fig7.scenario.perturbation);
  }
  assert.deepEqual(errors, []);
  await context.close();
});

test('no script of the page spells a model id, label or name (the core owns them)', async () => {
  const { page, context } = await lab.open();
  await ready(page, { status: 'ready' });
  const { models } = await coreTables(page);
  await context.close();
  const dir = join(ROOT, 'www');
  const scripts = readdirSync(dir).filter((f) => f.endsWith('.js'));
  assert.ok(scripts.includes('main.js'));
  for (const f of scripts) {
    const text = readFileSync(join(dir, f), 'utf8');
    for (const m of models) {
      for (const word of [m.id, m.label, m.name]) {
        for (const q of ["'", '"', '`']) assert.ok(!text.includes(`${q}${word}${q}`), `www/${f} spells ${q}${word}${q}`);
      }
    }
  }
});
