// The writer of `./lab bench`'s results (bench-report.mjs), on fake reports: no Chromium, no
// measurement. Two runs in a row: the markers kept, the first run's section moved unchanged under
// a dated heading, newest first, nothing outside the markers touched; a missing marker an error
// naming the file and the marker, with neither file written.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, mkdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import {
  BENCH_BEGIN, BENCH_EARLIER, BENCH_END, README_MODELS, README_PEERS, renderSection, updateBenchmarks,
  updateReadme, writeBenchDocs,
} from './bench-report.mjs';
import { parsePeersPy } from './bench-peers.mjs';

const DOCS = `# Benchmarks\n\nIntro by hand.\n\n## The engine's speed\n\n${BENCH_BEGIN}\n${BENCH_END}\n\nBetween, by hand.\n\n${BENCH_EARLIER}\n\n## Earlier results: by hand\n\nOld table.\n\n## Calibration\n\nMore by hand.\n`;
const README = `# Lab\n\nSpeed against peers:\n\n${README_PEERS[0]}\n| old peers |\n${README_PEERS[1]}\n\nEvery model:\n\n${README_MODELS[0]}\n| old models |\n${README_MODELS[1]}\n\n## Limits\n`;

/** A report as bench.mjs builds it; `k` changes the date, commit and every rate. */
function fake(k, { peers = true } = {}) {
  return {
    engine: [
      { model: 'idm', native_per_s: 221e6 * k, native_dispatched_per_s: 300e6 * k, native_dispatched_instructions: 'x86-64-v3', wasm_per_s: 193e6 * k, wasm_median_per_s: 180e6 * k, ratio: 193 / 221 },
      { model: 'ovm', native_per_s: 72.4e6 * k, native_dispatched_per_s: 99e6 * k, native_dispatched_instructions: 'x86-64-v3', wasm_per_s: 5.5e6 * k, wasm_median_per_s: 5e6 * k, ratio: 5.5 / 72.4 },
    ],
    page: {
      default_plots_ms: { median: 612.4, all: [600, 612.4, 700] },
      rerun_one_panel_ms: { median: 130, all: [130], what: '2D-IDM, 95 cars, 1500 s, 5 seeds' },
    },
    wasm: { bytes: 2370707 + k, gzip_bytes: 814353 },
    host: { cpu: 'Fake CPU 9000', cpus: 2, instructions: ['baseline', 'x86-64-v3'] },
    date: `2026-12-2${k} 14:00 UTC`,
    commit: `abc000${k} + changes`,
    load: { start: [8.25, 8.2, 6.25], end: [7.5, 8, 6.5] },
    command: `BENCH_ROUNDS=${k} ./lab bench`,
    rounds: k,
    seconds: 0.2,
    peers: peers ? {
      python: '/venv/bin/python', repeats: 3, lab: { per_s: 11.1e6, what: 'bench --models idm' },
      rows: [
        { name: 'SUMO 1.28 sumo binary, no output', per_s: 0.082e6, status: 'ran' },
        { name: 'libsumo', per_s: null, status: 'not installed' },
        { name: 'numpy 2.4.6, vectorised over the cars', per_s: 3.7e6, status: 'ran' },
      ],
    } : null,
    peers_skipped: peers ? undefined : 'BENCH_PEERS=0',
  };
}

const inner = (text, begin, end) => text.slice(text.indexOf(begin) + begin.length, text.indexOf(end));
const withoutRegion = (text, begin, end) => text.slice(0, text.indexOf(begin)) + text.slice(text.indexOf(end));

test('the section names the host, date, commit, load and command, and holds every figure', () => {
  const s = renderSection(fake(1));
  assert.match(s, /^`BENCH_ROUNDS=1 \.\/lab bench`, 2026-12-21 14:00 UTC, commit abc0001 \+ changes\. Host: Fake CPU 9000, 2 CPUs; the run loop's copies it runs: baseline, x86-64-v3\. Load average \(1, 5, 15 min\): 8\.25, 8\.20, 6\.25 at the start, 7\.50, 8\.00, 6\.50 at the end\.$/m);
  assert.match(s, /^\| `idm` \| 221 \| 300 \(x86-64-v3\) \| 193 \| 180 \| 0\.87 \|$/m);
  assert.match(s, /^\| `ovm` \| 72\.4 \| 99\.0 \(x86-64-v3\) \| 5\.50 \| 5\.00 \| 0\.08 \|$/m);
  assert.match(s, /^\| default plots visible after navigation \| 612 ms \| 600, 612, 700 \|$/m);
  assert.match(s, /one panel's re-run and redraw after a parameter change \(2D-IDM, 95 cars, 1500 s, 5 seeds\) \| 130 ms \| 130 \|/);
  assert.doesNotMatch(s, /paper comparison/, 'a timing not measured is not printed');
  assert.match(s, /The optimised `\.wasm`: 2370708 bytes, 814353 gzipped\./);
  assert.match(s, /^\| platoon-lab \(bench --models idm\) \| 11\.1 M \| — \|$/m);
  assert.match(s, /^\| SUMO 1\.28 sumo binary, no output \| 0\.082 M \| 135× faster \|$/m);
  assert.match(s, /^\| libsumo \| not installed \| \|$/m);
  assert.match(s, /^\| numpy 2\.4\.6, vectorised over the cars \| 3\.7 M \| 3\.0× faster \|$/m);
  assert.match(renderSection(fake(1, { peers: false })), /### Against the peers\n\nNot run \(BENCH_PEERS=0\)\./);
});

test('two runs: the second replaces the first, which moves unchanged under a dated heading, newest first', () => {
  const first = updateBenchmarks(DOCS, renderSection(fake(1)));
  assert.equal(inner(first, BENCH_BEGIN, BENCH_END), `\n${renderSection(fake(1))}\n\n`);
  assert.equal(first.slice(0, first.indexOf(BENCH_BEGIN)), DOCS.slice(0, DOCS.indexOf(BENCH_BEGIN)), 'before the markers');
  assert.equal(first.slice(first.indexOf(BENCH_END)), DOCS.slice(DOCS.indexOf(BENCH_END)), 'after: nothing moved the first time (the section was empty)');

  const second = updateBenchmarks(first, renderSection(fake(2)));
  assert.equal(inner(second, BENCH_BEGIN, BENCH_END), `\n${renderSection(fake(2))}\n\n`);
  assert.equal(second.slice(0, second.indexOf(BENCH_BEGIN)), DOCS.slice(0, DOCS.indexOf(BENCH_BEGIN)));
  assert.equal(inner(second, BENCH_END, BENCH_EARLIER), inner(DOCS, BENCH_END, BENCH_EARLIER), 'between the end and earlier markers');
  const after = second.slice(second.indexOf(BENCH_EARLIER) + BENCH_EARLIER.length);
  const moved = `\n\n## Earlier results: 2026-12-21 14:00 UTC, Fake CPU 9000, abc0001 + changes\n\n${renderSection(fake(1))}`;
  assert.equal(after, moved + DOCS.slice(DOCS.indexOf(BENCH_EARLIER) + BENCH_EARLIER.length), 'the first run, unchanged, then what was there');

  const third = updateBenchmarks(second, renderSection(fake(3)));
  const headings = [...third.matchAll(/^## Earlier results: (.*)$/gm)].map((m) => m[1]);
  assert.deepEqual(headings, ['2026-12-22 14:00 UTC, Fake CPU 9000, abc0002 + changes',
    '2026-12-21 14:00 UTC, Fake CPU 9000, abc0001 + changes', 'by hand']);
  assert.equal(third.split(BENCH_BEGIN).length, 2, 'one begin marker');
  assert.equal(third.split(BENCH_END).length, 2, 'one end marker');
});

test("the README's tables: every model's always, the peers' only when a peer ran", () => {
  const once = updateReadme(README, fake(1));
  const models = inner(once, ...README_MODELS);
  assert.match(models, /^From the last `\.\/lab bench` \(Fake CPU 9000, 2 CPUs, 2026-12-21 14:00 UTC, commit abc0001 \+ changes, load average 8\.3 at the start, 7\.5 at the end\); .*docs\/BENCHMARKS\.md/m);
  assert.match(models, /^\| `idm` \| 221 \| 300 \(x86-64-v3\) \| 193 \| 0\.87 \|$/m);
  assert.doesNotMatch(models, /old models/);
  assert.match(inner(once, ...README_PEERS), /^\| SUMO 1\.28 sumo binary, no output \| 0\.082 M \| 135× faster \|$/m);
  assert.equal(withoutRegion(withoutRegion(once, ...README_MODELS), ...README_PEERS),
    withoutRegion(withoutRegion(README, ...README_MODELS), ...README_PEERS), 'nothing outside the markers');

  const noPeers = updateReadme(README, fake(2, { peers: false }));
  assert.equal(inner(noPeers, ...README_PEERS), inner(README, ...README_PEERS), 'the peers kept as they were');
  const notInstalled = fake(2);
  notInstalled.peers.rows = notInstalled.peers.rows.map((r) => ({ ...r, per_s: null, status: 'not installed' }));
  assert.equal(inner(updateReadme(README, notInstalled), ...README_PEERS), inner(README, ...README_PEERS));
  assert.match(inner(noPeers, ...README_MODELS), /^\| `ovm` \| 145 \| 198 \(x86-64-v3\) \| 11\.0 \| 0\.08 \|$/m);
});

test('a missing or repeated marker is an error naming the file and the marker, and nothing is written', () => {
  for (const marker of [BENCH_BEGIN, BENCH_END, BENCH_EARLIER]) {
    assert.throws(() => updateBenchmarks(DOCS.replace(marker, ''), 'x', 'docs/BENCHMARKS.md'),
      { message: `docs/BENCHMARKS.md: marker ${marker} not found (./lab bench writes only between its markers)` });
  }
  assert.throws(() => updateBenchmarks(DOCS.replace(BENCH_END, `${BENCH_END}\n${BENCH_END}`), 'x', 'B.md'),
    { message: `B.md: marker ${BENCH_END} appears more than once` });
  for (const marker of [...README_MODELS, ...README_PEERS]) {
    assert.throws(() => updateReadme(README.replace(marker, ''), fake(1, { peers: false }), 'R.md'),
      { message: `R.md: marker ${marker} not found (./lab bench writes only between its markers)` });
  }

  const root = mkdtempSync(join(tmpdir(), 'bench-report-'));
  try {
    mkdirSync(join(root, 'docs'));
    writeFileSync(join(root, 'docs/BENCHMARKS.md'), DOCS);
    writeFileSync(join(root, 'README.md'), README.replace(README_MODELS[1], ''));
    assert.throws(() => writeBenchDocs(fake(1), root), { message: new RegExp(`README\\.md: marker ${README_MODELS[1]} not found`) });
    assert.equal(readFileSync(join(root, 'docs/BENCHMARKS.md'), 'utf8'), DOCS, 'BENCHMARKS.md not written either');
    writeFileSync(join(root, 'README.md'), README);
    writeBenchDocs(fake(1), root);
    assert.equal(inner(readFileSync(join(root, 'docs/BENCHMARKS.md'), 'utf8'), BENCH_BEGIN, BENCH_END), `\n${renderSection(fake(1))}\n\n`);
    assert.match(readFileSync(join(root, 'README.md'), 'utf8'), /\| `idm` \| 221 \|/);
  } finally {
    rmSync(root, { recursive: true, force: true });
  }
});

test("peers.py's output: the lab's figure, each peer's rate from its ratio, and the failures", () => {
  const out = [
    `${'platoon-lab (CLI bench, one core)'.padEnd(44)}    11.10 M vehicle-updates/s`,
    `${'SUMO 1.28 sumo binary, no output'.padEnd(44)}     0.08 M vehicle-updates/s (1425000 updates)`,
    `${'Autopysta 0.0.40 (idm, fixed-state creator)'.padEnd(44)} could not run: RuntimeError: autopysta child exited 134`,
    'platoon-lab is   136.0x SUMO 1.28 sumo binary, no output',
  ].join('\n');
  const { lab, rows } = parsePeersPy(out);
  assert.equal(lab, 11.1e6);
  assert.deepEqual(rows, [
    { name: 'SUMO 1.28 sumo binary, no output', per_s: 11.1e6 / 136, status: 'ran' },
    { name: 'Autopysta 0.0.40 (idm, fixed-state creator)', per_s: null, status: 'could not run: RuntimeError: autopysta child exited 134' },
  ]);
  assert.throws(() => parsePeersPy('Traceback'), /peers\.py printed no lab figure/);
});
