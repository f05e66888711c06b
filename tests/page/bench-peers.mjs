// `./lab bench`'s peers: the same 95-car IDM platoon in SUMO (the `sumo` binary and libsumo)
// and Autopysta through python/bench/peers.py, and vectorised numpy through bench/numpy_idm.py,
// each run with the first Python that has it: PEERS_PYTHON, $CARGO_TARGET_DIR/peers/bin/python,
// $CARGO_TARGET_DIR/pyenv/bin/python (`./lab test`'s venv, which has numpy), python3. What no
// Python has is "not installed"; a peer that fails says so with its error.
import { execFileSync, spawnSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { ROOT } from './harness.mjs';

const PEERS_PY = join(ROOT, 'python/bench/peers.py');
const NUMPY_PY = join(ROOT, 'bench/numpy_idm.py');
/** peers.py counts Autopysta's updates (reading its results aborts): they can only flatter it. */
const UPPER_BOUND = 'its updates counted as 95 cars × 15000 steps, an upper bound';
const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
const short = (s) => s.replace(/\s+/g, ' ').trim().slice(-120);

function pythons() {
  const target = process.env.CARGO_TARGET_DIR;
  const all = [process.env.PEERS_PYTHON, target && join(target, 'peers/bin/python'),
    target && join(target, 'pyenv/bin/python'), 'python3'].filter(Boolean);
  return [...new Set(all)].filter((p) => !p.includes('/') || existsSync(p));
}
const imports = (py, module) => spawnSync(py, ['-c', `import ${module}`], { stdio: 'ignore' }).status === 0;
const version = (py, dist) => spawnSync(py, ['-c', `import importlib.metadata as m; print(m.version('${dist}'))`],
  { encoding: 'utf8' }).stdout?.trim() || '?';

/** The lab's figure, as peers.py takes it: the median run of `bench --models idm --seconds 3`. */
function labRate(cli, repeats) {
  const runs = [];
  for (let i = 0; i < repeats; i += 1) {
    const out = JSON.parse(execFileSync(cli, ['bench', '--models', 'idm', '--seconds', '3', '--json'], { encoding: 'utf8' }));
    runs.push(out.results[0].median_vehicle_updates_per_s);
  }
  return median(runs);
}

/** peers.py's rows: its lab figure and, per peer, the rate (the lab's over the printed ratio,
 *  which has more digits than the printed rate) or the reason it could not run. */
export function parsePeersPy(stdout) {
  const lines = stdout.split('\n');
  const lab = Number(/platoon-lab \(CLI bench, one core\)\s+([\d.]+) M/.exec(stdout)?.[1]) * 1e6;
  if (!(lab > 0)) throw new Error(`peers.py printed no lab figure: ${short(stdout)}`);
  const rows = [];
  for (const line of lines) {
    const name = line.slice(0, 44).trim();
    if (!name || name.startsWith('platoon-lab')) continue;
    const failed = /could not run: (.*)$/.exec(line);
    if (failed) rows.push({ name, per_s: null, status: `could not run: ${short(failed[1])}` });
    else if (/M vehicle-updates\/s/.test(line)) {
      const ratio = lines.map((l) => /^platoon-lab is\s+([\d.]+)x (.*)$/.exec(l)).find((m) => m && m[2].trim() === name);
      rows.push({ name, per_s: ratio ? lab / Number(ratio[1]) : null, status: ratio ? 'ran' : 'no ratio printed' });
    }
  }
  return { lab, rows };
}

/** @returns {import('./bench-report.mjs').Peers} */
export function runPeers(cli, repeats) {
  const pys = pythons();
  const withModule = (m) => pys.find((py) => imports(py, m));
  const sumoPy = withModule('sumo');
  const libsumoPy = withModule('libsumo');
  const autoPy = withModule('autopysta');
  const numpyPy = withModule('numpy');
  const used = new Set();
  let lab;
  const rows = [];
  if (sumoPy) {
    used.add(sumoPy);
    const p = spawnSync(sumoPy, [PEERS_PY, '--repeats', String(repeats), '--cli', cli], { encoding: 'utf8' });
    if (p.status !== 0) throw new Error(`peers.py exited ${p.status}: ${short(p.stderr)}`);
    const parsed = parsePeersPy(p.stdout);
    lab = parsed.lab;
    for (const row of parsed.rows) {
      const module = /libsumo/.test(row.name) ? 'libsumo' : /Autopysta/.test(row.name) ? 'autopysta' : 'sumo';
      if (row.per_s === null && !imports(sumoPy, module)) row.status = 'not installed';
      if (module === 'autopysta') row.name += `, ${UPPER_BOUND}`;
      rows.push(row);
    }
  } else {
    lab = labRate(cli, repeats);
    rows.push({ name: 'SUMO, the `sumo` binary', per_s: null, status: 'not installed' });
    rows.push({ name: 'libsumo', per_s: null, status: libsumoPy ? "not run: needs eclipse-sumo's netconvert" : 'not installed' });
    if (autoPy) {
      used.add(autoPy);
      const name = `Autopysta ${version(autoPy, 'autopysta')}, ${UPPER_BOUND}`;
      try {
        const rates = [];
        for (let i = 0; i < repeats; i += 1) {
          const out = execFileSync(autoPy, [PEERS_PY, '--autopysta-child'], { encoding: 'utf8' });
          const [, updates, seconds] = /RESULT (\d+) ([\d.e-]+)/.exec(out) ?? [];
          if (!updates) throw new Error(`no RESULT line: ${short(out)}`);
          rates.push(Number(updates) / Number(seconds));
        }
        rows.push({ name, per_s: median(rates), status: 'ran' });
      } catch (e) {
        rows.push({ name, per_s: null, status: `could not run: ${short(String(e.message))}` });
      }
    } else {
      rows.push({ name: 'Autopysta', per_s: null, status: 'not installed' });
    }
  }
  if (numpyPy) {
    used.add(numpyPy);
    const name = `numpy ${version(numpyPy, 'numpy')}, vectorised over the cars`;
    try {
      const rates = [];
      for (let i = 0; i < repeats; i += 1) {
        rates.push(JSON.parse(execFileSync(numpyPy, [NUMPY_PY, '--repeats', '1'], { encoding: 'utf8' })).vehicle_updates_per_s);
      }
      rows.push({ name, per_s: median(rates), status: 'ran' });
    } catch (e) {
      rows.push({ name, per_s: null, status: `could not run: ${short(String(e.message))}` });
    }
  } else {
    rows.push({ name: 'numpy', per_s: null, status: 'not installed' });
  }
  return {
    python: [...used].join(', ') || pys.join(', '),
    repeats,
    lab: { per_s: lab, what: '`bench --models idm --seconds 3`, median run' },
    rows,
  };
}
