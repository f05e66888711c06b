// The NGSIM parser in headless Chromium: throughput on the text format, fed from JS in 4 MiB
// chunks as the page's worker feeds a file (the copy into wasm memory included), and the time
// to draw a lane. With a file, also the page's streaming of that file: both passes (summary,
// then keeping one location), their MB/s, and the peak memory — the NGSIM worker's wasm memory
// (it only grows, so its size is its peak) and the peak resident memory (VmHWM) of every
// Chromium process.
//
//   node ngsim-bench.mjs [MB]                      text-format throughput on MB megabytes (200)
//   node ngsim-bench.mjs --file PATH [LOCATION]    stream PATH in the page keeping LOCATION
//                                                  (default i-80; e.g. a 1.5 GB portal CSV from
//                                                  throughput::PortalStream)
import { readFileSync, readdirSync, statSync, writeFileSync } from 'node:fs';
import { basename, join } from 'node:path';
import { ARTIFACTS, startLab } from './harness.mjs';

const args = process.argv.slice(2);
const fileArg = args[0] === '--file' ? args[1] : null;
const location = fileArg ? (args[2] ?? 'i-80') : null;
const megabytes = fileArg ? 0 : Number(args[0] ?? 200);
// Read size and read-ahead of the page's loader (for trying others; the page's defaults when unset).
const chunk = process.env.NGSIM_CHUNK ? Number(process.env.NGSIM_CHUNK) : undefined;
const depth = process.env.NGSIM_DEPTH ? Number(process.env.NGSIM_DEPTH) : undefined;

/** pid and every descendant of it (from /proc). */
function tree(pid) {
  const out = [pid];
  for (let i = 0; i < out.length; i += 1) {
    for (const task of safeList(`/proc/${out[i]}/task`)) {
      const kids = safeRead(`/proc/${out[i]}/task/${task}/children`).trim();
      if (kids) out.push(...kids.split(/\s+/).map(Number));
    }
  }
  return out;
}
function safeList(d) {
  try { return readdirSync(d); } catch { return []; }
}
function safeRead(f) {
  try { return readFileSync(f, 'utf8'); } catch { return ''; }
}
/** {pid: {rss, anon, hwm, type}} in bytes for the browser's processes (Chromium rewrites
 *  its children's command lines, so the type is found by a pattern). */
function memory(rootPid) {
  const out = {};
  for (const pid of tree(rootPid)) {
    if (pid === process.pid) continue;
    const s = safeRead(`/proc/${pid}/status`);
    if (!s) continue;
    const kb = (key) => Number(s.match(new RegExp(`^${key}:\\s+(\\d+) kB`, 'm'))?.[1] ?? 0) * 1024;
    const cmd = safeRead(`/proc/${pid}/cmdline`).replace(/\0/g, ' ');
    const type = cmd.match(/--type=(\S+)/)?.[1] ?? (cmd.includes('chromium') ? 'browser' : cmd.split(' ')[0]);
    const utility = cmd.match(/--utility-sub-type=(\S+)/)?.[1];
    out[pid] = { rss: kb('VmRSS'), anon: kb('RssAnon'), hwm: kb('VmHWM'), type: utility ? `${type}:${utility}` : type };
  }
  return out;
}

const lab = await startLab();
const report = {};
try {
  const { page, context, errors } = await lab.open('', { viewport: { width: 1500, height: 1000 } });
  await page.waitForFunction(() => window.platoonLab?.ngsim && document.getElementById('status')?.dataset.state !== 'loading', null, { timeout: 20000 });
  await page.evaluate(() => window.platoonLab.idle());
  if (!fileArg) {
    const r = await page.evaluate((m) => window.platoonLab.ngsim.bench(m), megabytes);
    report.text_format = { ...r, what: `throughput::generate_text(${megabytes} MB), fed from JS in ${r.chunk} B chunks, best of ${r.runs_ms.length}` };
    console.log(`text format in Chromium: ${r.mb_per_s.toFixed(0)} MB/s (best of ${r.runs_ms.map((x) => x.toFixed(0)).join(', ')} ms for ${(r.bytes / 1e6).toFixed(0)} MB, ${r.rows} rows); worker wasm memory ${(r.wasm_memory_bytes / 1e6).toFixed(0)} MB`);
    // Drawing a lane: the sample's lane 1, and a crowded one (the bench text's lane 1).
    await page.click('#ngsim .try-sample');
    await page.waitForFunction(() => window.platoonLab.ngsim.files()[0]?.view, null, { timeout: 60000 });
    await page.evaluate(() => window.platoonLab.ngsim.idle());
    const draw = await page.evaluate(() => ({ ...window.platoonLab.ngsim.timings(), samples: window.platoonLab.ngsim.files()[0].view.samples }));
    report.lane_draw = draw;
    console.log(`lane diagram of the sample (${draw.samples} samples): ${draw.laneDrawMs.toFixed(0)} ms`);
  } else {
    const size = statSync(fileArg).size;
    const pid = process.pid; // Chromium is a child of this process (playwright spawned it)
    let peakSum = 0;
    const peakAnon = {};
    const sampler = setInterval(() => {
      const m = memory(pid);
      peakSum = Math.max(peakSum, Object.values(m).reduce((a, b) => a + b.anon, 0));
      for (const p of Object.values(m)) peakAnon[p.type] = Math.max(peakAnon[p.type] ?? 0, p.anon);
    }, 100);
    await page.evaluate((t) => window.platoonLab.ngsim.tune(t), { chunk, depth });
    const before = memory(pid);
    const t0 = Date.now();
    await page.setInputFiles('#ngsim input.ngsim-input', fileArg);
    await page.waitForFunction(() => window.platoonLab.ngsim.files().length === 1, null, { timeout: 30 * 60000, polling: 500 });
    const t1 = Date.now();
    const summaryPass = await page.evaluate(() => window.platoonLab.ngsim.files()[0].summary);
    await page.selectOption('#ngsim .keep-location', location);
    await page.click('#ngsim button.keep');
    await page.waitForFunction(() => window.platoonLab.ngsim.files()[0].view, null, { timeout: 30 * 60000, polling: 500 });
    await page.evaluate(() => window.platoonLab.ngsim.idle());
    const t2 = Date.now();
    clearInterval(sampler);
    const f = (await page.evaluate(() => window.platoonLab.ngsim.files()))[0];
    const wasm = await page.evaluate(() => window.platoonLab.ngsim.memory());
    const m = memory(pid);
    const byType = {};
    for (const p of Object.values(m)) byType[p.type] = Math.max(byType[p.type] ?? 0, p.hwm);
    report.stream = {
      file: basename(fileArg),
      reads: { chunk: chunk ?? 'default (4 MiB)', depth: depth ?? 'default (3)' },
      bytes: size,
      rows: summaryPass.rows,
      locations: summaryPass.locations.map((l) => `${l.name} (${l.rows} rows, ${l.periods} periods)`),
      summary_pass_s: (t1 - t0) / 1000,
      summary_pass_parser_mb_per_s: size / 1e3 / (f.timing.summary.feedMs + f.timing.summary.finishMs),
      summary_pass_mb_per_s: size / 1e6 / ((t1 - t0) / 1000),
      keep_pass_s: (t2 - t1) / 1000,
      keep_pass_parser_mb_per_s: size / 1e3 / (f.timing.keep.feedMs + f.timing.keep.finishMs),
      timing_ms: f.timing,
      keep_pass_mb_per_s: size / 1e6 / ((t2 - t1) / 1000),
      kept: { location, rows: f.kept.rows_kept, vehicles: f.kept.vehicles_kept, lane: f.view.lane, lane_samples: f.view.samples },
      ngsim_worker_wasm_memory_bytes: wasm,
      peak_rss_bytes_by_process_type: byType,
      peak_anonymous_rss_bytes_by_process_type_sampled: peakAnon,
      peak_anonymous_rss_sum_bytes_sampled: peakSum,
      anonymous_rss_before_loading_by_process_type: Object.fromEntries(Object.values(before).map((p) => [p.type, p.anon])),
    };
    console.log(JSON.stringify(report.stream, null, 2));
  }
  if (errors.length) console.log('console errors:', errors);
  await context.close();
} finally {
  await lab.close();
}
writeFileSync(join(ARTIFACTS, fileArg ? 'ngsim-bench-stream.json' : 'ngsim-bench.json'), `${JSON.stringify(report, null, 2)}\n`);
