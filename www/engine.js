// A small pool of engine workers (www/worker.js). Jobs queue per pool; each worker runs one at
// a time. Cancelling a job that is running terminates its worker and starts a fresh one (a
// synchronous wasm loop cannot be interrupted any other way); a wasm panic does the same, so a
// crash costs one job, never the page.

export class CancelledError extends Error {
  constructor() {
    super('cancelled');
    this.cancelled = true;
  }
}

export class Engine {
  /** `module`: the compiled WebAssembly.Module; `size`: number of workers. `onCrash(message)`
   *  is told when a worker panicked or died and was replaced. */
  constructor(module, size, { onCrash = () => {} } = {}) {
    this.module = module;
    this.onCrash = onCrash;
    this.queue = [];
    this.slots = [];
    this.nextId = 1;
    for (let i = 0; i < size; i += 1) this.slots.push(this.spawn());
  }

  spawn() {
    const worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
    const slot = { worker, job: null, ready: false, failed: false };
    worker.onmessage = (e) => this.message(slot, e.data);
    worker.onerror = (e) => {
      e.preventDefault();
      if (slot.ready) this.died(slot, `engine worker failed: ${e.message || 'unknown error'}`);
      else this.failedToStart(slot, e.message);
    };
    worker.postMessage({ type: 'init', module: this.module });
    return slot;
  }

  /** A worker that could not load (say the page went offline before a replacement had) is
   *  not replaced at once, which would loop; the next job starts it again. When no worker is
   *  left, the queued jobs fail with the reason. */
  failedToStart(slot, reason) {
    slot.worker.terminate();
    slot.failed = true;
    if (this.slots.every((s) => s.failed)) {
      const err = new Error(`the engine could not start (${reason || 'its files did not load'}); try again once the page is online`);
      for (const job of this.queue.splice(0)) job.reject(err);
    }
  }

  /** Runs `config` (a PanelConfig) for `owner`; resolves to the result object. */
  run(owner, config, onProgress = () => {}) {
    return this.submit({ type: 'run', config }, owner, onProgress);
  }

  /** Evaluates calibration candidates (each a list of the free parameters' values) with the
   *  core's objective `problem` ({spec, free, objective}); resolves to their evaluations. */
  evaluate(owner, problem, candidates) {
    return this.submit({ type: 'calib-eval', problem, candidates }, owner);
  }

  /** Runs cell `index` of the parameter map `request` (a SweepRequest); resolves to the cell. */
  sweepCell(owner, request, index) {
    return this.submit({ type: 'sweep-cell', request, index }, owner);
  }

  /** Reads a saved lab state in a worker (the core's parseLabState): `source` a File or a
   *  link's text (`encoded`: not yet URI-decoded). Queued ahead of runs. */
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

  submit(msg, owner, onProgress = () => {}, first = false) {
    this.slots = this.slots.map((s) => (s.failed ? this.spawn() : s));
    return new Promise((resolve, reject) => {
      const job = { id: this.nextId++, owner, msg, onProgress, resolve, reject };
      if (first) this.queue.unshift(job);
      else this.queue.push(job);
      this.pump();
    });
  }

  /** Drops `owner`'s queued jobs and stops its running one; their promises reject with
   *  CancelledError. */
  cancel(owner) {
    for (const job of this.queue.filter((j) => j.owner === owner)) job.reject(new CancelledError());
    this.queue = this.queue.filter((j) => j.owner !== owner);
    for (const slot of this.slots) {
      if (slot.job?.owner === owner) {
        const job = slot.job;
        this.replace(slot);
        job.reject(new CancelledError());
      }
    }
    this.pump();
  }

  /** Jobs queued or running. */
  get busy() {
    return this.queue.length + this.slots.filter((s) => s.job).length;
  }

  isRunning(owner) {
    return this.slots.some((s) => s.job?.owner === owner) || this.queue.some((j) => j.owner === owner);
  }

  pump() {
    for (const slot of this.slots) {
      if (!slot.ready || slot.job || this.queue.length === 0) continue;
      const job = this.queue.shift();
      slot.job = job;
      slot.worker.postMessage({ ...job.msg, id: job.id });
    }
  }

  replace(slot) {
    slot.worker.terminate();
    const i = this.slots.indexOf(slot);
    const fresh = this.spawn();
    if (i >= 0) this.slots[i] = fresh;
    return fresh;
  }

  died(slot, message) {
    const job = slot.job;
    slot.job = null;
    this.replace(slot);
    this.onCrash(message);
    if (job) {
      const err = new Error(message);
      err.panic = true;
      job.reject(err);
    }
    this.pump();
  }

  message(slot, data) {
    if (data.type === 'ready') {
      slot.ready = true;
      this.pump();
      return;
    }
    const job = slot.job;
    if (!job || data.id !== job.id) return; // a reply to a job cancelled meanwhile
    if (data.type === 'progress') {
      job.onProgress(data.fraction);
      return;
    }
    if (data.type === 'error' && data.error.panic) {
      this.died(slot, `the engine crashed: ${data.error.message}`);
      return;
    }
    slot.job = null;
    if (data.type === 'error') {
      const err = new Error(data.error.message);
      err.parameter = data.error.parameter;
      job.reject(err);
    } else if (data.type === 'result') {
      job.resolve(data.result);
    } else if (data.type === 'bench') {
      job.resolve(data.results);
    }
    this.pump();
  }
}
