// A measured platoon file (an experiment CSV: time, a speed column per car, leader first, a gap
// or position column per follower) as the page's sections use it — the trajectory calibration
// (www/calib-traj.js) and the Growth section's measured platoon (www/growth-measured.js): its
// columns' roles detected by the core from its first 64 KiB (platoonRoles, the experiment
// import's detector), and the whole file read by the core in an engine worker
// (readPlatoonRecord, size-checked first). One way to pick and read a platoon file.
import { fmt } from './dom.js';

/** The bytes the roles are detected from. */
const HEAD_BYTES = 64 * 1024;

/** Checks `file`'s size and detects its columns' roles: `{columns, time, speeds, gaps,
 *  positions, note}` (`time` the detected time column or the first; `note` says what was
 *  found). Throws the core's refusal.
 *  @param {(f: (w: any) => any) => any} draw the main thread's wasm call @param {File} file */
export async function detectPlatoon(draw, file) {
  draw((w) => w.checkBytes(file.name, file.size));
  const head = new Uint8Array(await file.slice(0, HEAD_BYTES).arrayBuffer());
  const roles = draw((w) => w.platoonRoles(head, file.name));
  const time = roles.time ?? roles.columns[0];
  const found = [`time ${time}`, `speeds ${roles.speeds.join(', ') || 'none'}`,
    roles.gaps.length ? `gaps ${roles.gaps.join(', ')}` : `positions ${roles.positions.join(', ') || 'none'}`];
  return {
    columns: roles.columns,
    time,
    speeds: roles.speeds,
    gaps: roles.gaps,
    positions: roles.positions,
    note: `${file.name}: ${roles.columns.length} columns; detected ${found.join('; ')} (leader first)`,
  };
}

/** The record of `file` read with `form` (the core's PlatoonFileForm: time_column,
 *  speed_columns, gap_columns, position_columns, unit) in an engine worker; throws the core's
 *  message naming the file, line and column.
 *  @param {any} engine @param {File} file @param {any} form */
export function readPlatoon(engine, file, form) {
  return engine.submit({ type: 'read-platoon', file, form }, 'parse', undefined, true);
}

/** What a read record holds, in words.
 *  @param {string} name @param {any} r */
export function recordNote(name, r) {
  return `${name}: ${r.speeds.length} cars, ${r.time.length} samples over ${fmt(r.time[0], 5)}–${fmt(r.time[r.time.length - 1], 5)} s (columns ${r.columns.join(', ')}).`;
}
