// The status pill (#status): busy while any worker has work — a job queued in the engine pool
// (www/engine.js) or a request sent to any worker client (www/worker-client.js: the engine's
// workers, the NGSIM worker) and not yet answered — and ready once all of it is done. It is
// found from those queues, whatever feature put the work there: panel runs, calibrations,
// maps, reading a saved lab or a reference, NGSIM parsing. Its words name the kinds of work.

/** What is watched: each gives the request types it has in hand (one entry per request). */
/** @type {Set<{activity: () => string[]}>} */
const sources = new Set();

/** Whether the last run was cancelled (the plots show the last finished runs), asked when idle. */
let cancelled = () => false;

/** The words for the kinds of work, by request type (a prefix ends with '-'). */
const KINDS = [
  ['run', 'panel'],
  ['calib-', 'calibration'],
  ['sweep-', 'map'],
  ['ngsim-', 'NGSIM data'],
  ['parse-', 'a saved lab'],
  ['read-', 'a file'],
];

/** A source of work (the engine pool, a worker client); its `activity()` lists the types of
 *  the requests it holds. @param {{activity: () => string[]}} source */
export function watch(source) {
  sources.add(source);
}

/** @param {() => boolean} f */
export function setCancelled(f) {
  cancelled = f;
}

/** The kinds of work under way, each with how many requests: `[['panel', 2], …]`. */
export function work() {
  /** @type {Map<string, number>} */
  const counts = new Map();
  for (const s of sources) {
    for (const type of s.activity()) {
      const kind = KINDS.find(([t]) => (t.endsWith('-') ? type.startsWith(t) : type === t))?.[1] ?? 'work';
      counts.set(kind, (counts.get(kind) ?? 0) + 1);
    }
  }
  return [...counts];
}

/** A change in the work's queues; the pill follows. Going idle is shown a task later, so
 *  that work done in steps (a calibration's next batch is queued as the last one is
 *  answered) does not blink "ready" between its steps. */
let idleTimer = 0;
export function changed() {
  if (work().length > 0) {
    clearTimeout(idleTimer);
    idleTimer = 0;
    show();
  } else if (!idleTimer) {
    idleTimer = setTimeout(() => {
      idleTimer = 0;
      show();
    }, 0);
  }
}

/** Whether the pill shows work under way (or going idle is not yet shown). */
export function busy() {
  return work().length > 0 || idleTimer !== 0;
}

/** Shows the state now: running (the kinds of work), cancelled or ready. */
export function show() {
  const el = document.getElementById('status');
  if (!el || el.dataset.state === 'failed') return;
  const now = work();
  if (now.length) {
    // Panels are counted by run; other work is named once.
    const words = now.map(([kind, n]) => (kind === 'panel' ? `${n} panel${n > 1 ? 's' : ''}` : kind));
    el.textContent = `running ${words.join(', ')}…`;
    el.dataset.state = 'running';
  } else if (cancelled()) {
    el.textContent = 'cancelled: the plots show the last finished runs';
    el.dataset.state = 'cancelled';
  } else {
    el.textContent = 'ready';
    el.dataset.state = 'ready';
  }
}
