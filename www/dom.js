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

/** Pixels per CSS pixel of an exported PNG at the screen's aspect (a figure for a paper, not
 *  the screen's 662 × 240): at least this, or the screen's own ratio when it is higher. */
export const PNG_SCALE = 3;

/** The export sizes beside the screen's aspect (`#export-size`'s options, index.html), in
 *  pixels of the PNG and the SVG: "WxH". */
const SIZE_KEY = 'platoon-lab:export-size';
/** A chosen size is drawn on a layout about this many CSS px wide (the text and lines scaled
 *  up to the size), so that its labels read as on a plot of that width. */
const LAYOUT_PX = 600;

/** The export size chosen in `#export-size`: `null` for the screen's aspect, else
 *  `{width, height}` in px. */
export function exportSize() {
  const m = /^(\d{2,5})x(\d{2,5})$/.exec(/** @type {HTMLSelectElement | null} */ (document.getElementById('export-size'))?.value ?? '');
  return m ? { width: Number(m[1]), height: Number(m[2]) } : null;
}

/** Wires `#export-size`: the choice is remembered in this browser (localStorage). */
export function initExportSize() {
  const select = /** @type {HTMLSelectElement | null} */ (document.getElementById('export-size'));
  if (!select) return;
  try {
    const saved = localStorage.getItem(SIZE_KEY);
    if (saved && [...select.options].some((o) => o.value === saved)) select.value = saved;
  } catch { /* storage refused (a private window): the screen's aspect */ }
  select.addEventListener('change', () => {
    try {
      localStorage.setItem(SIZE_KEY, select.value);
    } catch { /* not remembered */ }
  });
}

/** How an export is drawn: the bitmap or SVG size in px and the scale of its text and lines.
 *  At the screen's aspect a PNG is PNG_SCALE × the canvas' CSS box (or the screen's ratio when
 *  higher) and an SVG the CSS box at scale 1; at a chosen size both are that size, their text
 *  scaled to a layout LAYOUT_PX wide (or 1.5 × its height when that is less).
 *  @param {HTMLCanvasElement} canvas @param {boolean} svg */
function exportLayout(canvas, svg) {
  const size = exportSize();
  if (size) {
    const scale = Math.max(1, Math.min(size.width, 1.5 * size.height) / LAYOUT_PX);
    return { size: [size.width, size.height], scale };
  }
  const scale = svg ? 1 : Math.max(PNG_SCALE, window.devicePixelRatio || 1);
  return { size: bitmapSize(canvas, scale), scale };
}

/** The canvas being drawn for an export: `{canvas, scale, size}` for a PNG (see
 *  exportCanvasPng), `{canvas, scale, svg}` for an SVG (see exportCanvasSvg). */
let exporting = null;

/** The bitmap size of `canvas` at `scale` pixels per CSS pixel: its CSS box (at least
 *  200 × 140 CSS px at scale 1), which an SVG export takes at scale 1. */
function bitmapSize(canvas, scale) {
  return [Math.max(200, Math.round(canvas.clientWidth * scale)), Math.max(140, Math.round(canvas.clientHeight * scale))];
}

/** Sizes `canvas`'s bitmap to its CSS box × the device pixel ratio (to the export's size
 *  while it is drawn for a PNG export); returns the scale, which the core's drawing takes as
 *  `scale`. While the plot is drawn as SVG the canvas is left as it is and the scale is the
 *  SVG's. */
export function sizeCanvas(canvas) {
  if (exporting?.canvas === canvas && exporting.svg) return exporting.scale;
  const dpr = exporting?.canvas === canvas ? exporting.scale : window.devicePixelRatio || 1;
  const [w, hgt] = exporting?.canvas === canvas ? exporting.size : bitmapSize(canvas, dpr);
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

/** Saves the plot on `canvas` as the PNG file `name`, drawn again by `redraw()` at the
 *  export's size (see exportLayout: the text, lines and markers scale with it), then drawn
 *  again for the screen. */
export function exportCanvasPng(canvas, name, redraw) {
  exporting = { canvas, ...exportLayout(canvas, false) };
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
 *  more, by the core, into an SVG document of the export's size (see exportLayout: at the
 *  screen's aspect its CSS box, text in sans-serif at the screen's size, on white) while the
 *  canvas keeps its drawing; then the screen's chart is drawn again (its hover read-out).
 *  Throws when the plot could not be drawn (the caller shows why); the plots on screen stay. */
export function exportCanvasSvg(canvas, name, redraw) {
  const { size: [width, height], scale } = exportLayout(canvas, true);
  /** @type {{width: number, height: number, svg?: string}} */
  const target = { width, height };
  let failure = null;
  exporting = { canvas, scale, svg: target };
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
  return h('button', { class: 'png', type: 'button', title: `Save this plot as PNG (${PNG_SCALE}× its size on screen, or the export size chosen at the top)`, 'aria-label': `PNG of ${what}`, onclick }, 'PNG');
}

/** A plot's SVG button, beside its PNG button ("SVG of the std plot of panel #1"). */
export function svgButton(what, onclick) {
  return h('button', { class: 'svg', type: 'button', title: 'Save this plot as SVG (vector graphics, its size on screen or the export size chosen at the top)', 'aria-label': `SVG of ${what}`, onclick }, 'SVG');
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
