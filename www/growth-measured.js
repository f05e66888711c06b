// The Growth section's measured platoon: an experiment CSV picked in the section
// (its roles detected and its record read by the core, www/platoon-file.js), whose transfer
// from car K − 1 to car K is estimated beside the panel's (the core's measuredTransfer, over
// its whole record) and whose follower's occupancy is binned against the panel's on the same
// cells (growthOccupancyMeasured, on an engine worker). The numbers, labels and refusals are
// the core's; www/growth.js calls this file's functions.
import { $, filePicker, h } from './dom.js';
import { defaults } from './calib-form.js';
import { ctx, safe } from './context.js';
import { detectPlatoon, readPlatoon, recordNote } from './platoon-file.js';

/** The measured platoon's form: the file picker, what was detected, the columns and unit.
 *  `onChange` is called once a file is picked or a column edited.
 *  @param {any} p the panel @param {any} fields growthFields' `measured` @param {() => void} onChange */
export function measuredForm(p, fields, onChange) {
  const m = { file: null, record: null, key: null };
  p.growth.measured = m;
  const picker = filePicker({
    text: 'Measured platoon (CSV)…', name: 'Choose a measured platoon file (CSV)', inputClass: 'growth-file', accept: '.csv,.txt,.tsv,text/csv,text/plain',
    onfiles: ([f]) => pick(p, f, onChange),
  });
  const units = defaults(p.spec.model).trajectory.units;
  const text = (key, label, title) => h('label', { class: 'field' }, h('span', { class: 'name' }, label),
    h('input', { type: 'text', dataset: { measured: key }, 'aria-label': `${label} of the measured platoon`, title, size: 14 }));
  const box = h('div', { class: 'growth-measured' },
    h('p', { class: 'note' }, `${fields.label}: ${fields.hint}.`),
    picker.el,
    h('p', { class: 'note growth-measured-note', 'aria-live': 'polite' }, 'No measured platoon yet.'),
    h('div', { class: 'growth-form growth-measured-cols', hidden: true },
      h('label', { class: 'field' }, h('span', { class: 'name' }, 'time column'),
        h('select', { dataset: { measured: 'time' }, 'aria-label': 'time column of the measured platoon' })),
      text('speeds', 'speed columns', 'Speed columns, leader first: a comma-separated list or a glob (v*)'),
      text('gaps', 'gap columns', 'Gap columns (m, bumper to bumper), one per follower'),
      text('positions', 'position columns', 'Without gap columns: a position column per car (m)'),
      h('label', { class: 'field' }, h('span', { class: 'name' }, 'speed unit'),
        h('select', { dataset: { measured: 'unit' }, 'aria-label': 'speed unit of the measured platoon' }, ...units.map((u) => h('option', { value: u }, u))))));
  for (const el of box.querySelectorAll('[data-measured]')) el.addEventListener('change', () => onChange());
  return box;
}

async function pick(p, file, onChange) {
  const m = p.growth.measured;
  const box = $('.growth-measured', p.growth.el);
  const note = $('.growth-measured-note', box);
  Object.assign(m, { file: null, record: null, key: null });
  $('.growth-measured-cols', box).hidden = true;
  if (!file) return;
  try {
    const roles = await detectPlatoon(safe, file);
    m.file = file;
    const time = $('[data-measured="time"]', box);
    time.replaceChildren(...roles.columns.map((c) => h('option', { value: c, selected: c === roles.time }, c)));
    $('[data-measured="speeds"]', box).value = roles.speeds.join(',');
    $('[data-measured="gaps"]', box).value = roles.gaps.join(',');
    $('[data-measured="positions"]', box).value = roles.positions.join(',');
    $('.growth-measured-cols', box).hidden = false;
    note.textContent = `${roles.note}.`;
    onChange();
  } catch (e) {
    note.textContent = e.problem?.message ?? e.message;
  }
}

/** The picked file's record with the form's columns (read again only when they changed), or
 *  null without a file. Throws the core's message.
 *  @param {any} p */
export async function measuredRecord(p) {
  const m = p.growth.measured;
  if (!m?.file) return null;
  const box = $('.growth-measured', p.growth.el);
  const value = (k) => $(`[data-measured="${k}"]`, box).value.trim();
  const form = { time_column: value('time'), speed_columns: value('speeds'), gap_columns: value('gaps'), position_columns: value('positions'), unit: value('unit') };
  const key = JSON.stringify(form);
  if (m.record && m.key === key) return m.record;
  m.record = await readPlatoon(ctx.engine, m.file, form);
  m.key = key;
  $('.growth-measured-note', box).textContent = recordNote(m.file.name, m.record);
  return m.record;
}

/** The measured platoon's name, or null. @param {any} p */
export function measuredName(p) {
  return p.growth.measured?.file?.name ?? null;
}
