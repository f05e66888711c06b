// Drawing spread over the main thread's tasks. A redraw of the lab is many plots, each a few to
// tens of milliseconds of the core's drawing (and it must be here: a canvas is drawn where it
// lives); drawn one after another in one task, a paper comparison's 24 kept the page from
// answering for half a second (seconds on a loaded machine). Each queued drawing runs in a task of its own (a few together
// while they take under SLICE_MS), and a newer request for the same key replaces one still
// queued, so a burst of results draws each plot once.

/** Drawings run back to back in one task until they have taken this long, ms (at 20 the mixed
 *  load of tests/page/load.test.mjs had long tasks and late timers; 10 shortens both). */
const SLICE_MS = 10;

/** @type {Map<string, () => void>} */
const queue = new Map();
let posted = false;

/** Queues `draw` under `key` (behind everything queued; an older request of `key` is dropped).
 *  @param {string} key @param {() => void} draw */
export function queueDraw(key, draw) {
  queue.delete(key);
  queue.set(key, draw);
  post();
}

/** Drops every queued drawing whose key starts with `prefix` (its plots went away).
 *  @param {string} prefix */
export function dropDraws(prefix) {
  for (const key of [...queue.keys()]) if (key.startsWith(prefix)) queue.delete(key);
}

/** Whether drawings are queued. */
export function drawsPending() {
  return queue.size > 0;
}

/** Runs the next slice in a task of its own: a timer's, so that the page's other timers take
 *  their turns between slices (a chain of message-port tasks holds timers back). */
function post() {
  if (posted || queue.size === 0) return;
  posted = true;
  setTimeout(runSlice, 0);
}

function runSlice() {
  posted = false;
  const t0 = performance.now();
  for (const [key, draw] of queue) {
    queue.delete(key);
    try {
      draw();
    } catch (e) {
      // (each drawing reports its own failures where its plot is; this is a bug)
      console.error(`drawing ${key} failed`, e);
    }
    if (performance.now() - t0 >= SLICE_MS) break;
  }
  post();
}
