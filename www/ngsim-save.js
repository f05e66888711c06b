// The NGSIM section in a saved lab (Save JSON, the URL; the core reads and checks it,
// src/lab_state/ngsim.rs): the thresholds, every curve with where it comes from (a platoon's
// file, location, period, lane, leader and vehicles; an experiment's `source`), the shifts and
// the merged fit. Reopened without the files: the curves, the collapse and "Drive leader" come
// back; only the lane diagram and its candidates need the file again, and a note says which.
import { download } from './dom.js';
import { busy, draw, shorten, showError, showNote, st } from './ngsim-state.js';
import { drawLane, recollapse, renderCurves } from './ngsim-views.js';

/** Longest label kept in a saved state (the core's cap on any text there is 256 bytes). */
const LABEL_CHARS = 120;

/** The section as saved, or undefined when it holds nothing (no curve, default thresholds). */
export function ngsimState() {
  if (!st.el) return undefined;
  const defaults = JSON.stringify(st.defaultOptions);
  if (st.curves.length === 0 && JSON.stringify(st.platoonOptions) === defaults) return undefined;
  const included = st.curves.filter((c) => c.include);
  // The collapse as shown, when it is the one of the curves' shifts (a shift just edited is
  // collapsed again in the worker; until then the collapse is not saved).
  const c = st.collapse && st.collapse.shifts.length === included.length
    && included.every((x, i) => x.shift === st.collapse.shifts[i]) ? st.collapse : null;
  return {
    thresholds: st.platoonOptions,
    curves: st.curves.map((x) => ({
      kind: x.kind,
      label: shorten(x.label, LABEL_CHARS),
      short: x.short ? shorten(x.short, LABEL_CHARS) : undefined,
      std: Array.from(x.std),
      shift: x.shift,
      fixed: x.fixed,
      include: x.include,
      colour: x.colour,
      platoon: x.platoon ? savedPlatoon(x.platoon) : undefined,
      source: x.source,
      leaderTrace: x.leaderTrace ? { t: Array.from(x.leaderTrace.t), v: Array.from(x.leaderTrace.v) } : undefined,
    })),
    collapse: c ? { shifts: Array.from(c.shifts), fit: c.fit, dataset_rmse: Array.from(c.dataset_rmse), reference: Array.from(c.reference) } : undefined,
    reference: !!(st.reference && c),
  };
}

function savedPlatoon(p) {
  return {
    file: shorten(p.file, LABEL_CHARS),
    location: shorten(p.location ?? '', LABEL_CHARS),
    period: p.periodNumber,
    lane: p.lane,
    leader: p.leader,
    vehicles: p.vehicles,
    excluded: p.excluded,
    growth: p.growth,
    leaderStd: p.leaderStd,
    jam: p.jam,
  };
}

/** Puts a saved section (checked by the core) back: the curves, their shifts and the collapse
 *  computed again from them (the same numbers: every shift is kept as saved). Says which
 *  files the lane diagram needs again. */
export function restoreNgsim(saved) {
  if (!saved || !st.el) return Promise.resolve();
  return busy(async () => {
    st.platoonOptions = saved.thresholds ?? structuredClone(st.defaultOptions);
    st.curves = saved.curves.map((c) => ({
      id: st.nextCurveId++,
      ...c,
      platoon: c.platoon ? {
        ...c.platoon,
        periodNumber: c.platoon.period,
        // The lane diagram is not loaded: no file, lane or vehicle index to highlight on it.
        fileId: null, period: null, leaderLane: null,
      } : undefined,
    }));
    // The collapse again from the curves, with their fixed shifts as saved: the same numbers
    // as when saved (the collapse is deterministic), never a fit the curves do not give.
    await recollapse();
    st.reference = !!saved.reference && !!st.collapse;
    renderCurves();
    drawLane();
    const files = [...new Set(st.curves.filter((c) => c.platoon).map((c) => c.platoon.file))];
    const loaded = new Set(st.files.map((f) => f.name));
    const missing = files.filter((f) => !loaded.has(f));
    showNote(`Restored ${st.curves.length} curve${st.curves.length === 1 ? '' : 's'}, their shifts and the merged fit from the saved lab${missing.length
      ? `; the lane diagram and its candidate platoons need the file again: load ${missing.join(', ')}` : ''}.`);
  });
}

/** The section's CSV exports, written by the core from the section as saved
 *  (src/lab_state/curves_csv.rs): `measured`, every curve per car; `collapse`, the included
 *  curves at k + Δ with the merged fit. */
export function exportNgsimCsv(which) {
  const section = ngsimState();
  try {
    if (!section || section.curves.length === 0) throw new Error('no curve yet: add a platoon or an experiment first');
    const text = JSON.stringify(section);
    const csv = draw((w) => (which === 'collapse' ? w.collapseCsv(text) : w.measuredCurvesCsv(text)));
    download(new Blob([csv], { type: 'text/csv' }), which === 'collapse' ? 'ngsim-collapse.csv' : 'ngsim-std-curves.csv');
  } catch (e) {
    showError(`No CSV: ${e.message}`);
  }
}
