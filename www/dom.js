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

/**
 * A file picker that works by keyboard: a real `<button>` (Tab reaches it, Enter and Space
 * open the browser's file chooser) driving a hidden `<input type=file>` that Tab skips. The
 * button's accessible name is `name` (default: its text); `onfiles` gets the picked files as
 * an Array, never empty (the input is cleared, so picking the same file again works).
 * Returns `{el, button, input, open}`: `el` holds both, `open()` opens the chooser (a drop
 * zone calls it on Enter/Space).
 * @param {{text: string, name?: string, title?: string, accept?: string, multiple?: boolean,
 *   cls?: string, inputClass?: string, inputId?: string, onfiles: (files: File[]) => void}} o
 */
export function filePicker({ text, name, title, accept, multiple = false, cls, inputClass, inputId, onfiles }) {
  const input = h('input', { type: 'file', class: inputClass, id: inputId, accept, multiple, hidden: true, tabindex: '-1', 'aria-hidden': 'true' });
  input.addEventListener('change', () => {
    const files = Array.from(input.files ?? []);
    input.value = '';
    if (files.length) onfiles(files);
  });
  const open = () => input.click();
  const button = h('button', { type: 'button', class: `file-pick${cls ? ` ${cls}` : ''}`, title, 'aria-label': name, onclick: open }, text);
  return { el: h('span', { class: 'file-picker' }, button, input), button, input, open };
}

/** Makes `zone` (a focusable drop zone) open `open()` on Enter or Space when the zone itself
 *  has the focus (not a control inside it).
 *  @param {HTMLElement} zone @param {() => void} open */
export function openOnEnter(zone, open) {
  zone.addEventListener('keydown', (e) => {
    if (e.target !== zone || (e.key !== 'Enter' && e.key !== ' ')) return;
    e.preventDefault();
    open();
  });
}

export function fmt(v, digits = 3) {
  if (v === null || v === undefined || Number.isNaN(v)) return '–';
  if (!Number.isFinite(v)) return v > 0 ? '∞' : '−∞';
  const a = Math.abs(v);
  if (a !== 0 && (a < 1e-3 || a >= 1e6)) return v.toExponential(2);
  return Number(v.toPrecision(digits)).toString();
}

/** Pixels per CSS pixel of an exported PNG (issue 9: a figure for a paper, not the screen's
 *  662 × 240): at least this, or the screen's own ratio when it is higher. */
export const PNG_SCALE = 3;
/** The canvas being drawn for an export: `{canvas, scale}` for a PNG (see exportCanvasPng),
 *  `{canvas, svg}` for an SVG (see exportCanvasSvg). */
let exporting = null;

/** The bitmap size of `canvas` at `scale` pixels per CSS pixel: its CSS box (at least
 *  200 × 140 CSS px at scale 1), which an SVG export takes at scale 1. */
function bitmapSize(canvas, scale) {
  return [Math.max(200, Math.round(canvas.clientWidth * scale)), Math.max(140, Math.round(canvas.clientHeight * scale))];
}

/** Sizes `canvas`'s bitmap to its CSS box × the device pixel ratio (× PNG_SCALE while it is
 *  drawn for a PNG export); returns the scale, which the core's drawing takes as `scale`.
 *  While the plot is drawn as SVG the canvas is left as it is and the scale is 1 (CSS px). */
export function sizeCanvas(canvas) {
  if (exporting?.canvas === canvas && exporting.svg) return 1;
  const dpr = exporting?.canvas === canvas ? exporting.scale : window.devicePixelRatio || 1;
  const [w, hgt] = bitmapSize(canvas, dpr);
  if (canvas.width !== w) canvas.width = w;
  if (canvas.height !== hgt) canvas.height = hgt;
  return dpr;
}

/** What the core draws `canvas`'s plot on (the binding's drawing target, src/web/target.rs):
 *  the canvas, or while the plot is exported as SVG the SVG document `{width, height}` on
 *  which the binding leaves the SVG's text as `svg`. */
export function drawTarget(canvas) {
  return exporting?.canvas === canvas && exporting.svg ? exporting.svg : canvas;
}

/** Saves the plot on `canvas` as the PNG file `name`, drawn again by `redraw()` at
 *  PNG_SCALE pixels per CSS pixel (or the screen's ratio when higher: the text, lines and
 *  markers scale with it), then drawn again for the screen. */
export function exportCanvasPng(canvas, name, redraw) {
  exporting = { canvas, scale: Math.max(PNG_SCALE, window.devicePixelRatio || 1) };
  try {
    redraw();
    // toBlob copies the bitmap now; the screen's drawing comes back right after.
    canvas.toBlob((blob) => blob && download(blob, name), 'image/png');
  } finally {
    exporting = null;
    redraw();
  }
}

/** Saves the plot on `canvas` as the SVG file `name` (image/svg+xml): `redraw()` draws it once
 *  more, by the core, into an SVG document of the canvas' size on screen (its CSS box; text
 *  in sans-serif at the screen's size, on white) while the canvas keeps its drawing; then the
 *  screen's chart is drawn again (its hover read-out). Throws when the plot could not be drawn
 *  (the caller shows why); the plots on screen stay. */
export function exportCanvasSvg(canvas, name, redraw) {
  const [width, height] = bitmapSize(canvas, 1);
  /** @type {{width: number, height: number, svg?: string}} */
  const target = { width, height };
  let failure = null;
  exporting = { canvas, svg: target };
  try {
    redraw();
  } catch (e) {
    failure = e;
  } finally {
    exporting = null;
  }
  redraw();
  if (failure) throw failure;
  if (typeof target.svg !== 'string') throw new Error('the plot is not drawn (no data, or hidden)');
  download(new Blob([target.svg], { type: 'image/svg+xml' }), name);
}

/** A plot's PNG button; `what` names the plot ("PNG of the std plot of panel #1"). */
export function pngButton(what, onclick) {
  return h('button', { class: 'png', type: 'button', title: `Save this plot as PNG (${PNG_SCALE}× its size on screen)`, 'aria-label': `PNG of ${what}`, onclick }, 'PNG');
}

/** A plot's SVG button, beside its PNG button ("SVG of the std plot of panel #1"). */
export function svgButton(what, onclick) {
  return h('button', { class: 'svg', type: 'button', title: 'Save this plot as SVG (vector graphics, its size on screen)', 'aria-label': `SVG of ${what}`, onclick }, 'SVG');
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
