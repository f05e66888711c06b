// The worker protocol's one dispatch (www/worker-bridge.js): a request is sent
// by its method's name and resolves to what the method returned; a type no METHODS table has
// is answered with an error naming it; an error keeps its cancelled and problem fields.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startLab } from './harness.mjs';

let lab;
before(async () => { lab = await startLab(); });
after(async () => { await lab?.close(); });

test('a request by method name resolves to its result; an unknown type is refused by name', async () => {
  const { page, errors } = await lab.open();
  await page.waitForFunction(() => window.platoonLab, null, { timeout: 120000 });
  await page.evaluate(() => window.platoonLab.idle());
  const out = await page.evaluate(async () => {
    const at = (/** @type {string} */ path) => new URL(path, document.baseURI).href;
    const { WorkerClient } = await import(at('www/worker-client.js'));
    const module = await WebAssembly.compileStreaming(fetch(at('www/pkg/platoon_lab_bg.wasm')));
    const client = new WorkerClient(module, { name: 'the probe worker' });
    const failure = (/** @type {Promise<any>} */ p) => p.then(() => null, (e) => ({ message: e.message, name: e.name, problem: e.problem }));
    const memory = await client.request('ngsim-memory');
    const forgotten = await client.request('ngsim-forget', { fileId: 12345 });
    const unknown = await failure(client.request(/** @type {any} */ ('no-such-method'), {}));
    const gone = await failure(client.request('ngsim-platoon', { fileId: 12345, leader: 0 }));
    const busy = client.busy;
    client.worker?.terminate();
    return { memory, forgotten, unknown, gone, busy };
  });
  // ngsim-memory's result is {bytes}: the wasm memory, whole 64 KiB pages.
  assert.equal(typeof out.memory.bytes, 'number');
  assert.ok(out.memory.bytes > 0 && out.memory.bytes % 65536 === 0, `bytes ${out.memory.bytes}`);
  assert.deepEqual(out.forgotten, {});
  assert.deepEqual(out.unknown, { message: 'unknown message type no-such-method', name: 'Error', problem: null });
  assert.deepEqual(out.gone, { message: 'that file is no longer loaded; load it again', name: 'Error', problem: null });
  assert.equal(out.busy, 0, 'every reply settled its request');
  assert.deepEqual(errors, []);
});
