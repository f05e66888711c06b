// The writer of `./lab bench`'s results: a generated section of docs/BENCHMARKS.md and the
// README's speed tables, each between markers, from the report bench.mjs builds (its
// artifacts/bench.json). Nothing outside the markers is touched; the section a run replaces
// moves, unchanged, under a dated heading below the earlier-results marker, newest first. A
// missing or repeated marker is an error naming the file and the marker (never an append).
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';

export const BENCH_BEGIN = '<!-- ./lab bench: begin -->';
export const BENCH_END = '<!-- ./lab bench: end -->';
export const BENCH_EARLIER = '<!-- ./lab bench: earlier results, newest first -->';
export const README_MODELS = ['<!-- ./lab bench: models begin -->', '<!-- ./lab bench: models end -->'];
export const README_PEERS = ['<!-- ./lab bench: peers begin -->', '<!-- ./lab bench: peers end -->'];
/** The first line of a generated section: what its dated heading is made of once it moves. */
const META = '<!-- ./lab bench: run ';

/**
 * @typedef {{ model: string, native_per_s: number | null, native_dispatched_per_s: number | null,
 *   native_dispatched_instructions: string | null, wasm_per_s: number, wasm_median_per_s: number,
 *   ratio: number | null }} EngineRow
 * @typedef {{ median: number, all: number[], what?: string }} Timing
 * @typedef {{ name: string, per_s: number | null, status: string }} PeerRow
 * @typedef {{ python: string, repeats: number, lab: { per_s: number, what: string }, rows: PeerRow[] }} Peers
 * @typedef {{ engine: EngineRow[], page: Record<string, Timing>, wasm: { bytes: number, gzip_bytes: number },
 *   host: { cpu: string, cpus: number, instructions: string[] }, date: string, commit: string,
 *   load: { start: number[], end: number[] }, command: string, rounds: number, seconds: number,
 *   peers: Peers | null, peers_skipped?: string }} Report
 */

const mps = (v) => {
  if (v === null || v === undefined) return '–';
  const m = v / 1e6;
  return m >= 100 ? m.toFixed(0) : m >= 10 ? m.toFixed(1) : m.toFixed(2);
};
const rate = (v) => {
  const m = v / 1e6;
  return `${m >= 1 ? m.toFixed(1) : m.toPrecision(2)} M`;
};
const times = (x) => `${x >= 10 ? x.toFixed(0) : x.toFixed(1)}×`;
const load = (l) => l.map((x) => x.toFixed(2)).join(', ');
const ms = (v) => `${v.toFixed(0)} ms`;
/** The host, date and commit in one line: the dated heading's words and the README's line. */
const hostLine = (r) => `${r.host.cpu}, ${r.host.cpus} CPUs`;

/** Whether the peers' table has a figure to show (some peer ran). */
export const peersRan = (/** @type {Report} */ r) => Boolean(r.peers && r.peers.rows.some((p) => p.per_s !== null));

function modelsTable(r, { full }) {
  const head = full
    ? '| model | native, baseline copy | native, dispatched copy | wasm (Chromium), fastest | wasm, median of the rounds | wasm ÷ native baseline |\n|---|---|---|---|---|---|'
    : '| model | native (baseline copy) | native (dispatched copy) | wasm (Chromium) | wasm ÷ native |\n|---|---|---|---|---|';
  const rows = r.engine.map((e) => {
    const dispatched = e.native_dispatched_per_s === null ? '–' : `${mps(e.native_dispatched_per_s)} (${e.native_dispatched_instructions})`;
    const ratio = e.ratio === null ? '–' : e.ratio.toFixed(2);
    return full
      ? `| \`${e.model}\` | ${mps(e.native_per_s)} | ${dispatched} | ${mps(e.wasm_per_s)} | ${mps(e.wasm_median_per_s)} | ${ratio} |`
      : `| \`${e.model}\` | ${mps(e.native_per_s)} | ${dispatched} | ${mps(e.wasm_per_s)} | ${ratio} |`;
  });
  return [head, ...rows].join('\n');
}

function peersTable(/** @type {Peers} */ p) {
  const rows = p.rows.map((row) => (row.per_s === null
    ? `| ${row.name} | ${row.status} | |`
    : `| ${row.name} | ${rate(row.per_s)} | ${times(p.lab.per_s / row.per_s)} faster |`));
  return ['| engine, same platoon | vehicle-updates/s | platoon-lab is |', '|---|---|---|',
    `| platoon-lab (${p.lab.what}) | ${rate(p.lab.per_s)} | — |`, ...rows].join('\n');
}

/** docs/BENCHMARKS.md's generated section (without the markers). */
export function renderSection(/** @type {Report} */ r) {
  const meta = JSON.stringify({ date: r.date, cpu: r.host.cpu, commit: r.commit });
  const out = [
    `${META}${meta} -->`,
    `\`${r.command}\`, ${r.date}, commit ${r.commit}. Host: ${hostLine(r)}; the run loop's copies`
      + ` it runs: ${r.host.instructions.join(', ')}. Load average (1, 5, 15 min): ${load(r.load.start)}`
      + ` at the start, ${load(r.load.end)} at the end.`,
    '',
    '### Every model, natively and in Chromium',
    '',
    `The paper's 95-car scenario with the std recorder on, natively on one core and in the page's`
      + ` engine worker in headless Chromium, alternating model by model for ${r.rounds} round(s) of`
      + ` ${r.seconds} s, each side keeping its fastest run; millions of vehicle-updates per second.`
      + ' The baseline copy of the native run loop has the instructions wasm\'s simd128 also has: the'
      + ' ratio is taken against it; the dispatched copy is the one the CLI picks for the model.',
    '',
    modelsTable(r, { full: true }),
    '',
    '### The page and the module',
    '',
  ];
  const timings = [
    ['default_plots_ms', 'default plots visible after navigation'],
    ['rerun_one_panel_ms', "one panel's re-run and redraw after a parameter change"],
    ['paper_comparison_20_seeds_ms', 'the paper comparison'],
  ].filter(([key]) => r.page[key]);
  if (timings.length) {
    out.push('| what | median | every run |', '|---|---|---|');
    for (const [key, what] of timings) {
      const t = r.page[key];
      out.push(`| ${what}${t.what ? ` (${t.what})` : ''} | ${ms(t.median)} | ${t.all.map((x) => x.toFixed(0)).join(', ')} |`);
    }
    out.push('');
  } else {
    out.push('Page timings: not measured (`--engine-only`).', '');
  }
  out.push(`The optimised \`.wasm\`: ${r.wasm.bytes} bytes, ${r.wasm.gzip_bytes} gzipped.`, '', '### Against the peers', '');
  if (r.peers) {
    out.push(`The paper's 95-car IDM platoon, 1500 s at 0.1 s, on one core: \`python/bench/peers.py\``
      + ` (SUMO, libsumo, Autopysta) and \`bench/numpy_idm.py\`, ${r.peers.repeats} run(s) each, medians;`
      + ` Python: \`${r.peers.python}\`.`, '', peersTable(r.peers));
  } else {
    out.push(`Not run (${r.peers_skipped ?? 'skipped'}).`);
  }
  return out.join('\n');
}

/** Where `marker` is in `text`: exactly once, else an error naming the file and the marker. */
function find(text, marker, file, from = 0) {
  const at = text.indexOf(marker, from);
  if (at < 0) throw new Error(`${file}: marker ${marker} not found (./lab bench writes only between its markers)`);
  if (text.indexOf(marker, at + marker.length) >= 0) throw new Error(`${file}: marker ${marker} appears more than once`);
  return at;
}

/** `text` with what lies between `begin` and `end` replaced by `body`; and what was there. */
function between(text, [begin, end], body, file) {
  const b = find(text, begin, file);
  const e = find(text, end, file);
  if (e < b) throw new Error(`${file}: marker ${end} comes before ${begin}`);
  const inner = b + begin.length;
  // A blank line before the end marker: a table ends there, not in the comment.
  return { text: `${text.slice(0, inner)}\n${body}\n\n${text.slice(e)}`, old: text.slice(inner, e) };
}

/** docs/BENCHMARKS.md with `section` between its markers and the section it replaces moved,
 *  unchanged, right below the earlier-results marker under "## Earlier results: …". */
export function updateBenchmarks(text, section, file = 'docs/BENCHMARKS.md') {
  find(text, BENCH_EARLIER, file);
  const { text: next, old } = between(text, [BENCH_BEGIN, BENCH_END], section, file);
  if (next.indexOf(BENCH_EARLIER) < next.indexOf(BENCH_END)) {
    throw new Error(`${file}: marker ${BENCH_EARLIER} must come after ${BENCH_END}`);
  }
  const previous = old.replace(/^\n+/, '').replace(/\n+$/, '');
  if (!previous.trim()) return next;
  let title = 'undated';
  const metaLine = previous.split('\n').find((l) => l.startsWith(META));
  if (metaLine) {
    try {
      const m = JSON.parse(metaLine.slice(META.length, metaLine.lastIndexOf(' -->')));
      title = `${m.date}, ${m.cpu}, ${m.commit}`;
    } catch {
      title = 'undated';
    }
  }
  const at = next.indexOf(BENCH_EARLIER) + BENCH_EARLIER.length;
  const rest = next.slice(at);
  return `${next.slice(0, at)}\n\n## Earlier results: ${title}\n\n${previous}${rest.startsWith('\n') ? '' : '\n'}${rest}`;
}

/** README.md with its speed tables rewritten: every model's, and the peers' when they ran. */
export function updateReadme(text, /** @type {Report} */ r, file = 'README.md') {
  const from = `the last \`./lab bench\` (${hostLine(r)}, ${r.date}, commit ${r.commit}, load average`
    + ` ${r.load.start[0].toFixed(1)} at the start, ${r.load.end[0].toFixed(1)} at the end)`;
  const models = `From ${from}; every figure and the earlier runs are in`
    + ' [docs/BENCHMARKS.md](docs/BENCHMARKS.md). Millions of vehicle-updates per second; the ratio'
    + " is against the baseline copy, the instructions wasm's simd128 also has:\n\n"
    + modelsTable(r, { full: false });
  let next = between(text, README_MODELS, models, file).text;
  if (peersRan(r)) {
    const p = /** @type {Peers} */ (r.peers);
    const peers = `From ${from}, medians of ${p.repeats} run(s); the earlier runs are in`
      + ' [docs/BENCHMARKS.md](docs/BENCHMARKS.md):\n\n' + peersTable(p);
    next = between(next, README_PEERS, peers, file).text;
  } else {
    between(next, README_PEERS, '', file); // the markers must be there even when kept as they are
  }
  return next;
}

/** Writes both files under `root`, or neither: every marker is checked before anything is written. */
export function writeBenchDocs(/** @type {Report} */ r, root) {
  const docs = join(root, 'docs/BENCHMARKS.md');
  const readme = join(root, 'README.md');
  const nextDocs = updateBenchmarks(readFileSync(docs, 'utf8'), renderSection(r), docs);
  const nextReadme = updateReadme(readFileSync(readme, 'utf8'), r, readme);
  writeFileSync(docs, nextDocs);
  writeFileSync(readme, nextReadme);
  return [docs, readme];
}
