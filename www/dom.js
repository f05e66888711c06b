// Small DOM and formatting helpers shared by the page's modules (main.js, ngsim.js).

/** The first element matching `sel` under `root`.
 *  @param {string} sel @param {ParentNode} [root] @returns {any} */
export const $ = (sel, root = document) => root.querySelector(sel);

/** document.createElement with attributes, `on*` handlers and children (text is text). */
export function h(tag, attrs = {}, ...children) {
  const el = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === undefined || v === null || v === false) continue;
    if (k.startsWith('on')) el.addEventListener(k.slice(2), v);
    else if (k === 'class') el.className = v;
    else if (k === 'dataset') Object.assign(el.dataset, v);
    else if (k in el && typeof v !== 'string') el[k] = v;
    else el.setAttribute(k, v === true ? '' : v);
  }
  for (const c of children.flat(Infinity)) if (c !== null && c !== undefined && c !== false) el.append(c);
  return el;
}

export function fmt(v, digits = 3) {
  if (v === null || v === undefined || Number.isNaN(v)) return '–';
  if (!Number.isFinite(v)) return v > 0 ? '∞' : '−∞';
  const a = Math.abs(v);
  if (a !== 0 && (a < 1e-3 || a >= 1e6)) return v.toExponential(2);
  return Number(v.toPrecision(digits)).toString();
}

export function sizeCanvas(canvas) {
  const dpr = window.devicePixelRatio || 1;
  const w = Math.max(200, Math.round(canvas.clientWidth * dpr));
  const hgt = Math.max(140, Math.round(canvas.clientHeight * dpr));
  if (canvas.width !== w) canvas.width = w;
  if (canvas.height !== hgt) canvas.height = hgt;
  return dpr;
}

/** Saves `blob` as the file `name` (a local object URL; nothing leaves the page). */
export function download(blob, name) {
  const url = URL.createObjectURL(blob);
  const a = h('a', { href: url, download: name });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

/** Asks a question in the page (a modal <dialog>: Tab moves between the buttons, Enter
 *  answers, Escape says no); resolves to true for `yes`. Never window.confirm, which blocks
 *  the page. */
export function ask(text, { yes = 'Run', no = 'Cancel', detail = '' } = {}) {
  return new Promise((resolve) => {
    const yesBtn = h('button', { class: 'ask-yes', value: 'yes' }, yes);
    const noBtn = h('button', { class: 'ask-no', value: 'no' }, no);
    const dialog = h('dialog', { class: 'ask', 'aria-label': text },
      h('form', { method: 'dialog' },
        h('p', { class: 'ask-text' }, text),
        detail ? h('p', { class: 'ask-detail' }, detail) : null,
        h('div', { class: 'ask-buttons' }, yesBtn, noBtn)));
    dialog.addEventListener('close', () => {
      dialog.remove();
      resolve(dialog.returnValue === 'yes');
    });
    document.body.append(dialog);
    dialog.showModal();
    noBtn.focus();
  });
}
