// One client for the page's module workers (www/worker.js, whose METHODS table declares every
// request: `request(type, body)` takes a method's name and resolves to what it returned,
// typed from that table, www/worker-bridge.js): it spawns a worker with the compiled wasm
// module, waits for it to be ready, reports a worker that could not start without restarting
// it in a loop (the next request starts it again), restarts a worker that crashed, passes
// progress on, and cancels a request through an AbortSignal, always with the one AbortError.
// The engine pool (www/engine.js) keeps several clients, one request each; the NGSIM section
// (www/ngsim.js) one, with many requests in flight.
// Every client is watched by the status pill (www/status.js): its unanswered requests are work.
import * as status from './status.js';

/** The error of every cancelled request (the engine's, a calibration's, an NGSIM load's). */
export class AbortError extends Error {
  constructor() {
    super('cancelled');
    this.name = 'AbortError';
    this.cancelled = true;
  }
}

/**
 * An error a worker sent back, or a crash: `parameter` names the refused setting, `problem`
 * the refused file's problem (src/ngsim), `panic` marks a crash.
 * @typedef {Error & {parameter?: string | null, problem?: {message: string} | null, panic?: boolean}} WorkerError
 */

/** @typedef {import('./worker.js').Methods} Methods every request, by type */
/**
 * A request's fields (its method's `msg` but the `id` the client adds).
 * @template {keyof Methods} K
 * @typedef {Omit<Parameters<Methods[K]>[0], 'id'>} Body
 */
/**
 * What a request resolves to: its method's result.
 * @template {keyof Methods} K
 * @typedef {Awaited<ReturnType<Methods[K]>>} Result
 */
/** A request as one object, `{type, ...body}` (the engine's queue holds them).
 *  @typedef {{[K in keyof Methods]: {type: K} & Body<K>}[keyof Methods]} Request */

/**
 * @typedef {object} Pending
 * @property {(reply: any) => void} resolve
 * @property {(error: Error) => void} reject
 * @property {((reply: any) => void) | undefined} onProgress
 * @property {string} type the request's type (the status pill names its kind)
 * @property {boolean} quiet not shown by the status pill (a look-up under the pointer)
 */

/**
 * How a request stops when its signal aborts: `'terminate'` ends the worker (a synchronous
 * wasm loop cannot be interrupted any other way) and starts a fresh one; a function gives the
 * message that asks the worker to stop request `id` (its reply is then a `cancelled` error).
 * @typedef {'terminate' | ((id: number) => object)} StopHow
 */

export class WorkerClient {
  /**
   * @param {WebAssembly.Module} module the page's compiled wasm module
   * @param {object} options
   * @param {string} options.name what messages call the worker ("the engine", "the NGSIM worker")
   * @param {StopHow} [options.stop] how a request is cancelled
   * @param {(message: string) => void} [options.onCrash] told when the worker crashed and was restarted
   * @param {() => void} [options.onReady] told when a worker is ready
   * @param {(reason: string) => void} [options.onFailed] told when a worker could not start
   */
  constructor(module, { name, stop = 'terminate', onCrash = () => {}, onReady = () => {}, onFailed = () => {} }) {
    this.module = module;
    this.name = name;
    this.stop = stop;
    this.onCrash = onCrash;
    this.onReady = onReady;
    this.onFailed = onFailed;
    /** @type {Map<number, Pending>} */
    this.pending = new Map();
    this.nextId = 1;
    /** @type {Worker | null} */
    this.worker = null;
    /** @type {'starting' | 'ready' | 'failed'} */
    this.state = 'failed';
    /** @type {Promise<void>} */
    this.ready = Promise.resolve();
    this.start();
    status.watch(this);
  }

  /** The types of the requests sent and not yet answered (for the status pill). */
  activity() {
    return [...this.pending.values()].filter((p) => !p.quiet).map((p) => p.type);
  }

  /** Starts a worker unless one is starting or running. */
  start() {
    if (this.worker) return;
    const worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
    this.worker = worker;
    this.state = 'starting';
    /** @type {() => void} */
    let setReady = () => {};
    this.ready = new Promise((resolve) => { setReady = resolve; });
    worker.onmessage = (e) => {
      if (worker !== this.worker) return;
      if (e.data.type === 'ready') {
        this.state = 'ready';
        setReady();
        this.onReady();
        return;
      }
      this.receive(e.data);
    };
    worker.onerror = (e) => {
      e.preventDefault();
      if (worker !== this.worker) return;
      if (this.state === 'ready') this.crashed(`${this.name} failed: ${e.message || 'unknown error'}`);
      else this.failedToStart(e.message);
    };
    worker.postMessage({ type: 'init', module: this.module });
  }

  /** The message of a worker that could not start. */
  startError(reason) {
    return new Error(`${this.name} could not start (${reason || 'its files did not load'}); try again once the page is online`);
  }

  /** The worker could not load (say the page went offline before it had): its requests fail
   *  with the reason, and it is not started again until the next request — no restart loop. */
  failedToStart(reason) {
    this.worker?.terminate();
    this.worker = null;
    this.state = 'failed';
    this.rejectAll(() => this.startError(reason));
    this.onFailed(reason);
  }

  /**
   * Sends `{type, id, ...body}` once the worker is ready; resolves with the result of method
   * `type`, rejects with a WorkerError or, when `signal` aborts first, the AbortError.
   * @template {keyof Methods} K
   * @param {K} type
   * @param {Body<K>} [body]
   * `quiet`: a look-up answered at once (a hover read-out), which the status pill does not show.
   * @param {{signal?: AbortSignal, onProgress?: (reply: any) => void, transfer?: Transferable[], quiet?: boolean}} [options]
   * @returns {Promise<Result<K>>}
   */
  request(type, body = /** @type {Body<K>} */ ({}), { signal, onProgress, transfer = [], quiet = false } = {}) {
    if (signal?.aborted) return Promise.reject(new AbortError());
    this.start();
    const id = this.nextId++;
    const promise = new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject, onProgress, type, quiet });
    });
    if (!quiet) status.changed();
    const worker = this.worker;
    this.ready.then(() => {
      if (this.pending.has(id) && worker === this.worker) worker?.postMessage({ type, id, ...body }, transfer);
    });
    signal?.addEventListener('abort', () => this.abort(id), { once: true });
    return promise;
  }

  /** Stops request `id` (see StopHow). */
  abort(id) {
    const job = this.pending.get(id);
    if (!job) return;
    if (this.stop === 'terminate') {
      this.pending.delete(id);
      job.reject(new AbortError());
      this.restart(() => new AbortError());
      status.changed();
    } else if (this.state === 'ready') {
      this.worker?.postMessage(this.stop(id));
    } else {
      this.pending.delete(id);
      job.reject(new AbortError());
      status.changed();
    }
  }

  /** Requests sent and not yet answered. */
  get busy() {
    return this.pending.size;
  }

  /** @param {any} data a reply of the worker protocol (www/worker.js) */
  receive(data) {
    const job = this.pending.get(data.id);
    if (!job) return; // a reply to a request cancelled meanwhile
    if (data.type === 'progress' || data.type === 'ngsim-progress') {
      job.onProgress?.(data);
      return;
    }
    if (data.type === 'error' && data.error.panic) {
      this.crashed(`${this.name} crashed: ${data.error.message}`);
      return;
    }
    this.pending.delete(data.id);
    status.changed();
    if (data.type !== 'error') {
      job.resolve(data.result);
      return;
    }
    /** @type {WorkerError} */
    const err = data.error.cancelled ? new AbortError() : new Error(data.error.message);
    err.parameter = data.error.parameter ?? null;
    err.problem = data.error.problem ?? null;
    job.reject(err);
  }

  /** A fresh worker; every request still pending is rejected with `error()`. */
  restart(error) {
    this.worker?.terminate();
    this.worker = null;
    this.rejectAll(error);
    this.start();
  }

  /** The worker crashed (a wasm panic, or it died): restarted, its requests rejected. */
  crashed(message) {
    this.restart(() => {
      /** @type {WorkerError} */
      const err = new Error(message);
      err.panic = true;
      return err;
    });
    this.onCrash(message);
  }

  /** @param {() => Error} error */
  rejectAll(error) {
    const jobs = [...this.pending.values()];
    this.pending.clear();
    if (jobs.length) status.changed();
    for (const job of jobs) job.reject(error());
  }
}
