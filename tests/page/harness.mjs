// Shared set-up for the page tests: the static server and Debian's Chromium through
// playwright-core, with the flags this machine needs, recording console errors and every
// request that leaves the page's origin.
import { chromium } from 'playwright-core';
import { existsSync, mkdirSync, readFileSync, readdirSync } from 'node:fs';
import { setPriority } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { startServer } from './server.mjs';

export const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
export const ARTIFACTS = join(ROOT, 'artifacts');

/** The native CLI, for tests that check the page's numbers against it bit for bit:
 *  PLATOON_LAB_BIN, else the first built one of the usual target dirs (`cargo build --bin
 *  platoon-lab`; `./lab test` builds it first); none found is an error naming the paths. */
export function nativeCli() {
  const target = process.env.CARGO_TARGET_DIR;
  const dirs = [process.env.PLATOON_LAB_BIN, target && join(target, 'ci/platoon-lab'), target && join(target, 'release/platoon-lab'),
    join(ROOT, 'target/ci/platoon-lab'), join(ROOT, 'target/release/platoon-lab')].filter(Boolean);
  const found = dirs.find((d) => existsSync(d));
  if (!found) throw new Error(`no native CLI in ${dirs.join(', ')}`);
  return found;
}

export const CHROMIUM_ARGS = [
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--disable-dev-shm-usage',
];

/** How long ready() waits for the page to load: the wasm, the first panel's runs and (with
 *  `ngsim`) the NGSIM section's worker on this loaded 2-core machine, the longest a page test
 *  needed (field and growth: 120 s). One value for every page test. */
export const READY_TIMEOUT_MS = 120000;

/** Waits until the page has loaded and is idle: `#status` has left 'loading' (with
 *  `{ status: 'ready' }`: says 'ready'), then `platoonLab.idle()`; with `{ ngsim: true }` the
 *  NGSIM section is there too and its worker loaded (only then may a test take the page
 *  offline).
 *  @param {import('playwright-core').Page} page
 *  @param {{status?: 'loaded' | 'ready', ngsim?: boolean}} [options] */
export async function ready(page, { status = 'loaded', ngsim = false } = {}) {
  await page.waitForFunction(({ wantReady, wantNgsim }) => {
    const state = document.getElementById('status')?.dataset.state;
    return window.platoonLab && (!wantNgsim || window.platoonLab.ngsim)
      && (wantReady ? state === 'ready' : state !== 'loading');
  }, { wantReady: status === 'ready', wantNgsim: ngsim }, { timeout: READY_TIMEOUT_MS });
  await page.evaluate(() => window.platoonLab.idle());
  if (ngsim) await page.evaluate(() => window.platoonLab.ngsim.workerReady());
}

/** Starts the server and a browser. `lab.open(hash)` gives a fresh page with its records. */
export async function startLab({ extraArgs = [] } = {}) {
  const server = await startServer(ROOT, 0);
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: [...CHROMIUM_ARGS, ...extraArgs],
  });
  mkdirSync(ARTIFACTS, { recursive: true });
  const origin = new URL(server.url).origin;
  return {
    server,
    browser,
    /** `init`: a script run in the page before its own (page.addInitScript). */
    async open(hash = '', { viewport = { width: 1600, height: 1000 }, init } = {}) {
      const context = await browser.newContext({ viewport, acceptDownloads: true });
      if (init) await context.addInitScript(init);
      const page = await context.newPage();
      const errors = [];
      const foreign = [];
      page.on('console', (msg) => {
        if (msg.type() === 'error') errors.push(msg.text());
      });
      page.on('pageerror', (e) => errors.push(`pageerror: ${e.message}`));
      context.on('request', (req) => {
        const url = req.url();
        if (!url.startsWith(origin) && !url.startsWith('blob:') && !url.startsWith('data:')) {
          foreign.push(url);
        }
      });
      const t0 = Date.now();
      await page.goto(`${server.url}index.html${hash}`);
      return { page, context, errors, foreign, t0 };
    },
    async close() {
      await browser.close();
      await server.close();
    },
  };
}

export function screenshotPath(name) {
  return join(ARTIFACTS, `${name}.png`);
}

/**
 * An init script (see `open`) recording the main thread's responsiveness from the page's
 * start: a setTimeout ping every 50 ms and how late each fires, and every long task (over
 * 50 ms, the Long Tasks API). `window.__probe.read()` gives `{maxLate, late, tasks}` since
 * the last `reset()`: `late` the pings over 100 ms late and `tasks` the long tasks, each
 * `[start, ms]`.
 */
export function mainThreadProbe() {
  const PERIOD = 50;
  let since = 0;
  let maxLate = 0;
  let late = [];
  let tasks = [];
  let due = performance.now() + PERIOD;
  const tick = () => {
    const now = performance.now();
    maxLate = Math.max(maxLate, now - due);
    if (now - due > 100) late.push([Math.round(due), Math.round(now - due)]);
    due = now + PERIOD;
    setTimeout(tick, PERIOD);
  };
  setTimeout(tick, PERIOD);
  new PerformanceObserver((list) => {
    for (const e of list.getEntries()) if (e.startTime >= since) tasks.push([Math.round(e.startTime), Math.round(e.duration)]);
  }).observe({ type: 'longtask', buffered: true });
  /** @type {any} */ (window).__probe = {
    reset() {
      since = performance.now();
      // (a ping due before the reset counts from it)
      due = Math.max(due, since);
      maxLate = 0;
      late = [];
      tasks = [];
    },
    read: () => ({ maxLate, late, tasks }),
  };
}

/** The processes under this one (the browser the tests launched and its children), by pid. */
function descendants() {
  const parent = new Map();
  for (const name of readdirSync('/proc')) {
    if (!/^\d+$/.test(name)) continue;
    try {
      // "pid (comm) state ppid …": comm may hold spaces and parentheses
      const stat = readFileSync(`/proc/${name}/stat`, 'utf8');
      parent.set(Number(name), Number(stat.slice(stat.lastIndexOf(')') + 2).split(' ')[1]));
    } catch {
      // the process ended meanwhile
    }
  }
  const out = [];
  const walk = (pid) => {
    for (const [child, ppid] of parent) {
      if (ppid === pid) {
        out.push(child);
        walk(child);
      }
    }
  };
  walk(process.pid);
  return out;
}

/**
 * The browser's memory: the proportional set size (PSS: shared pages split among the
 * processes sharing them) summed over every process it runs (browser, renderers with their
 * Web Workers, GPU, utilities), MB, in all and by Chromium's process type.
 * @returns {{total: number, byType: Record<string, number>}}
 */
export function browserMemory() {
  const byType = {};
  let total = 0;
  for (const pid of descendants()) {
    try {
      const cmd = readFileSync(`/proc/${pid}/cmdline`, 'utf8');
      if (!/chrom/.test(cmd)) continue;
      const pss = Number(/^Pss:\s+(\d+) kB/m.exec(readFileSync(`/proc/${pid}/smaps_rollup`, 'utf8'))?.[1] ?? 0) / 1024;
      const type = /--type=([\w-]+)/.exec(cmd)?.[1] ?? 'browser';
      byType[type] = (byType[type] ?? 0) + pss;
      total += pss;
    } catch {
      // the process ended meanwhile
    }
  }
  return { total, byType };
}

/**
 * Raises the scheduling priority (nice `priority`) of each renderer's main thread (on Linux the
 * main thread's id is its process's) over the machine's other threads: the builds that share a
 * small machine with the tests, and the browser's own (its Web Workers, and the software raster
 * and compositing that stand in for a GPU here). What the page does on its main thread is then
 * what decides how late it answers. Needs the right to raise priorities (root); returns the
 * threads raised.
 */
export function favourMainThreads(priority = -10) {
  const raised = [];
  for (const pid of descendants()) {
    try {
      if (!/--type=renderer/.test(readFileSync(`/proc/${pid}/cmdline`, 'utf8'))) continue;
      setPriority(pid, priority);
      raised.push(pid);
    } catch {
      // not allowed, or gone
    }
  }
  return raised;
}
