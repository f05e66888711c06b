import init, * as wasm from './pkg/platoon_lab.js';

const status = document.getElementById('status');
try {
  await init();
  wasm.init();
  const list = document.createElement('ul');
  for (const m of wasm.models()) {
    const li = document.createElement('li');
    li.textContent = `${m.name} (${m.id}) — ${m.source}`;
    list.append(li);
  }
  document.getElementById('app').append(list);
  status.textContent = 'ready';
} catch (e) {
  status.textContent = `failed to start: ${e.message ?? e}`;
  throw e;
}
