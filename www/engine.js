// A small pool of engine workers (www/worker.js through www/worker-client.js). Jobs queue per
// pool; each worker runs one at a time. Cancelling a job that is running terminates its worker
// and starts a fresh one (a synchronous wasm loop cannot be interrupted any other way); a wasm
// panic does the same, so a crash costs one job, never the page.
import { AbortError, WorkerClient } from './worker-client.js';
import * as status from './status.js';

/** The abort error of a cancelled job (www/calib.js and www/calib-map.js check for it under this name). */
export { AbortError as CancelledError };

/** @typedef {import('./worker.js').PanelResult} PanelResult */
/** @typedef {import('./worker-client.js').Request} Request a request of www/worker.js's METHODS */

/**
 * @typedef {object} Job
 * @property {any} owner whose job it is (a panel, a calibration), for `cancel(owner)`
 * @property {Request} msg the request (www/worker.js's METHODS)
 * @property {(reply: any) => void} onProgress
 * @property {(value: any) => void} resolve
 * @property {(error: Error) => void} reject
 * @property {AbortController} abort
 */

/** @typedef {{client: WorkerClient, job: Job | null}} Slot */

export class Engine {
  /** `module`: the compiled WebAssembly.Module; `size`: number of workers. `onCrash(message)`
   *  is told when a worker panicked or died and was replaced.
   *  @param {WebAssembly.Module} module
   *  @param {number} size
   *  @param {{onCrash?: (message: string) => void}} [options] */
  constructor(module, size, { onCrash = () => {} } = {}) {
    /** @type {Job[]} */
    this.queue = [];
    /** @type {Slot[]} */
    this.slots = [];
    for (let i = 0; i < size; i += 1) {
      this.slots.push({
        client: new WorkerClient(module, {
          name: 'the engine',
          onCrash,
          onReady: () => this.pump(),
          onFailed: (reason) => this.failedToStart(reason),
        }),
        job: null,
      });
    }
    // The status pill counts the queued jobs here, and the running ones at their workers.
    status.watch(this);
  }

  /** The types of the jobs queued and not yet handed to a worker (for the status pill). */
  activity() {
    return this.queue.map((j) => j.msg.type);
  }

  /** When no worker could start, the queued jobs fail with the reason (a worker is started
   *  again at the next job, never in a loop). */
  failedToStart(reason) {
    if (!this.slots.every((s) => s.client.state === 'failed')) return;
    const err = this.slots[0].client.startError(reason);
    for (const job of this.queue.splice(0)) job.reject(err);
    status.changed();
  }

  /** Runs `config` (a PanelConfig) for `owner`; resolves to the result object.
   *  @param {any} owner
   *  @param {object} config
   *  @param {(fraction: number) => void} [onProgress]
   *  @returns {Promise<PanelResult>} */
  run(owner, config, onProgress = () => {}) {
    return this.submit({ type: 'run', config }, owner, (d) => onProgress(d.fraction));
  }

  /** Evaluates calibration candidates (each a list of the free parameters' values) with the
   *  core's objective `problem` ({spec, free, objective}); resolves to their evaluations. */
  evaluate(owner, problem, candidates) {
    return this.submit({ type: 'calib-eval', problem, candidates }, owner);
  }

  /** Runs the fit seeds `from..to` (indices) of std-curve candidate `candidate` with the core's
   *  objective `problem`; resolves to `{part}` (their runs, for scoreSeedParts) or
   *  `{evaluation}` of a candidate refused before it runs. */
  runSeeds(owner, problem, candidate, from, to) {
    return this.submit({ type: 'calib-seeds', problem, candidate, from, to }, owner);
  }

  /** Runs cell `index` of the parameter map `request` (a SweepRequest); resolves to the cell. */
  sweepCell(owner, request, index) {
    return this.submit({ type: 'sweep-cell', request, index }, owner);
  }

  /** Reads a saved lab state in a worker (the core's parseLabState): `source` a File or a
   *  link's text (`encoded`: not yet URI-decoded). Queued ahead of runs.
   *  @param {File | string} source
   *  @returns {Promise<any>} */
  parseState(source, encoded = false) {
    return this.submit({ type: 'parse-state', source, encoded }, 'parse', undefined, true);
  }

  /** Reads a `car,std` reference CSV File in a worker (the core's readReferenceCsv). */
  readReference(file) {
    return this.submit({ type: 'read-reference', file }, 'parse', undefined, true);
  }

  /** Number of workers. */
  get size() {
    return this.slots.length;
  }

  /** Workers running a job now. */
  get running() {
    return this.slots.filter((s) => s.job).length;
  }

  /** The engine benchmark in one worker. */
  bench(models, seconds) {
    return this.submit({ type: 'bench', models, seconds }, 'bench');
  }

  /** Makes a worker panic on purpose (the crash self-test). */
  crashTest(message) {
    return this.submit({ type: 'crash-test', message }, 'crash-test');
  }

  /** Queues `msg` for `owner` (ahead of the queue when `first`); resolves to the result of
   *  its method.
   *  @template {Request} R
   *  @param {R} msg
   *  @param {any} owner
   *  @param {(reply: any) => void} [onProgress]
   *  @param {boolean} [first]
   *  @returns {Promise<import('./worker-client.js').Result<R['type']>>} */
  submit(msg, owner, onProgress = () => {}, first = false) {
    for (const s of this.slots) if (s.client.state === 'failed') s.client.start();
    return new Promise((resolve, reject) => {
      /** @type {Job} */
      const job = { owner, msg, onProgress, resolve, reject, abort: new AbortController() };
      if (first) this.queue.unshift(job);
      else this.queue.push(job);
      status.changed();
      this.pump();
    });
  }

  /** Drops `owner`'s queued jobs and stops its running one; their promises reject with the
   *  AbortError. */
  cancel(owner) {
    for (const job of this.queue.filter((j) => j.owner === owner)) job.reject(new AbortError());
    this.queue = this.queue.filter((j) => j.owner !== owner);
    status.changed();
    for (const slot of this.slots) if (slot.job?.owner === owner) slot.job.abort.abort();
    this.pump();
  }

  /** Jobs queued or running. */
  get busy() {
    return this.queue.length + this.running;
  }

  isRunning(owner) {
    return this.slots.some((s) => s.job?.owner === owner) || this.queue.some((j) => j.owner === owner);
  }

  pump() {
    for (const slot of this.slots) {
      if (slot.client.state !== 'ready' || slot.job || this.queue.length === 0) continue;
      const job = /** @type {Job} */ (this.queue.shift());
      slot.job = job;
      const { type, ...body } = job.msg;
      // The slot is free again before the job's owner hears of the outcome.
      const settle = (/** @type {() => void} */ tell) => {
        if (slot.job === job) slot.job = null;
        tell();
        this.pump();
      };
      slot.client.request(type, /** @type {any} */ (body), { signal: job.abort.signal, onProgress: job.onProgress }).then(
        (result) => settle(() => job.resolve(result)),
        (err) => settle(() => job.reject(err)),
      );
    }
  }
}
