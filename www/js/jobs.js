// The page half of the job system (the worker half is www/worker-jobs.js): the one module
// that makes Web Workers. A job is (kind, generation, inputs) -> records; the kinds, their
// worker scripts and their order are the table KINDS below. This module starts workers
// (before the wasm module is compiled, they preload the glue, and get the module once it
// is), turns a worker's error event into the protocol's one failure shape, drops answers
// of older generations, and runs two shapes of workers:
// - a Lane: one worker for one kind at a time (contact limit, branches, the current
//   point's retry and hybrid motion, crossings, sensitivities, target, pins): `run`
//   posts a job of a new generation (a fresh worker per job where the kind says so),
//   `cancel` drops it, `pause`/`resume`; a worker that failed fatally is replaced at the
//   next job;
// - a Pool: N workers sharing each job (the sweep, the map): a trapped worker replaced at
//   once by a fresh one given its unfinished share, within a failure budget; a worker in
//   a pass it cannot interrupt (the sweep's retry and hopping passes) replaced by a
//   standby worker, instantiated and waiting, when a newer job comes.
// The states and transitions are written down in docs/ARCHITECTURE.md.
import { JOB, MSG, errorText, failed, init, job, preload } from "./protocol.js";
import * as wire from "./protocol.js";
import { secondaryMayRun } from "./state.js";

/**
 * @typedef {import("./protocol.js").JobKind} JobKind
 * @typedef {import("./protocol.js").FromWorker} FromWorker
 * @typedef {import("./protocol.js").JobMessage} JobMessage
 * @typedef {"at-once" | "secondary" | "on-demand"} Start
 * @typedef {{
 *   script: string,
 *   order: number,
 *   start: Start,
 *   pausedWhileMainCurve: boolean,
 *   freshWorker: boolean,
 *   panel: string,
 * }} KindSpec
 */

/**
 * Wait (ms) between a sweep share's contact pass and its retry and hopping passes, whose
 * points are not interrupted: the inputs of a drag come one frame to ~100 ms apart, and
 * the next one used to find the worker in a hopping point, so the pool stopped it and
 * moved the curve to its standby, whose stopping and start-up took CPU from the new sweep
 * on two cores. Sent with each sweep job (www/sweep-worker.js waits it out).
 */
export const SLOW_PASS_DELAY_MS = 250;

/**
 * Every job kind: the worker script that runs it, its place in the page's order of work
 * (`order`, lower first), when it may start (`start`: "at-once" on every change;
 * "secondary" once the main curve is complete and settled, `secondaryMayRun`;
 * "on-demand" when the user asks), whether a running job is paused while a new main curve
 * computes, whether each job gets a fresh worker (else one worker takes job after job),
 * and the module that asks for it. The sweep's own passes, in the order one worker runs
 * them: the contact pass (posted at once, the curve complete with it), then, after
 * SLOW_PASS_DELAY_MS without a newer job, the retry pass and the hopping pass (SWEEP_PASSES).
 * @type {Readonly<Record<JobKind, KindSpec>>}
 */
export const KINDS = Object.freeze({
  [JOB.SWEEP]: { script: "sweep-worker.js", order: 0, start: "at-once", pausedWhileMainCurve: false, freshWorker: false, panel: "sweep-pool.js (#chart)" },
  [JOB.RETRY]: { script: "hopping-worker.js", order: 1, start: "at-once", pausedWhileMainCurve: false, freshWorker: false, panel: "hopping-point.js (#direction data-retry)" },
  [JOB.HYBRID]: { script: "hopping-worker.js", order: 1, start: "at-once", pausedWhileMainCurve: false, freshWorker: false, panel: "hopping-point.js (#direction data-hybrid)" },
  [JOB.CONTACT_LIMIT]: { script: "contact-worker.js", order: 2, start: "secondary", pausedWhileMainCurve: true, freshWorker: true, panel: "solver.js (#contact-chart)" },
  [JOB.CROSSINGS]: { script: "design-worker.js", order: 2, start: "secondary", pausedWhileMainCurve: false, freshWorker: true, panel: "design.js (#f-inv-full)" },
  [JOB.SENSITIVITIES]: { script: "design-worker.js", order: 3, start: "secondary", pausedWhileMainCurve: false, freshWorker: true, panel: "design.js (#sensitivities), after the crossings" },
  [JOB.BRANCHES]: { script: "branches-worker.js", order: 2, start: "secondary", pausedWhileMainCurve: false, freshWorker: false, panel: "branches.js (#chart data-folds, #coexistence)" },
  [JOB.MAP]: { script: "map-worker.js", order: 2, start: "secondary", pausedWhileMainCurve: true, freshWorker: false, panel: "map.js (#map)" },
  [JOB.PINS]: { script: "design-worker.js", order: 2, start: "secondary", pausedWhileMainCurve: false, freshWorker: true, panel: "pins.js (#pins)" },
  [JOB.TARGET]: { script: "design-worker.js", order: 4, start: "on-demand", pausedWhileMainCurve: false, freshWorker: true, panel: "design.js (#design-result)" },
  [JOB.OPTIMIZE]: { script: "design-worker.js", order: 4, start: "on-demand", pausedWhileMainCurve: false, freshWorker: true, panel: "optimizer.js (#optimizer-result)" },
});

/** The sweep job's passes, in the order each sweep worker runs them over its share. */
export const SWEEP_PASSES = Object.freeze([
  { pass: "contact", start: "at once; its last batch posted at once" },
  { pass: "retry", start: `SLOW_PASS_DELAY_MS (${SLOW_PASS_DELAY_MS} ms) after the contact pass unless a newer job came; not interrupted` },
  { pass: "hopping", start: "after the retry pass; not interrupted" },
]);

/**
 * Whether a job of `kind` may start (or, if it pauses, go on) now.
 * @param {JobKind} kind
 * @param {number} [now]
 */
export function mayStart(kind, now = performance.now()) {
  return KINDS[kind].start !== "secondary" || secondaryMayRun(now);
}

/** The wasm-bindgen glue every worker imports (both builds have the same one, in pkg/). */
const GLUE_URL = new URL("../pkg/bristlebot.js", import.meta.url).href;

/** The compiled module the workers instantiate, and the workers still waiting for it. */
const wasm = {
  /** @type {WebAssembly.Module | null} */
  module: null,
  /** @type {Set<WorkerHandle>} */
  waiting: new Set(),
};

/**
 * Hand the page's compiled wasm `module` to every worker (those started before it, which
 * preloaded the glue, at once; those started later with their init message).
 * @param {WebAssembly.Module} module
 */
export function provideModule(module) {
  wasm.module = module;
  for (const handle of wasm.waiting) handle.post(init(module, GLUE_URL));
  wasm.waiting.clear();
}

/**
 * One worker: its messages (the protocol's, an error event made a fatal `failed`) go to
 * its current listener; after `terminate` nothing more arrives.
 */
export class WorkerHandle {
  /**
   * @param {Worker} worker
   * @param {JobKind} kind
   */
  constructor(worker, kind) {
    this.worker = worker;
    this.kind = kind;
    this.alive = true;
    /** @type {(m: FromWorker, handle: WorkerHandle) => void} */
    this.listener = () => {};
    worker.onmessage = (/** @type {MessageEvent<FromWorker>} */ e) => {
      if (this.alive) this.listener(e.data, this);
    };
    worker.onerror = (e) => {
      e.preventDefault?.();
      if (this.alive) this.listener(failed(null, e, true), this);
    };
    worker.onmessageerror = (e) => {
      if (this.alive) this.listener(failed(null, e, true), this);
    };
  }

  /** @param {import("./protocol.js").ToWorker} message @param {Transferable[]} [transfer] */
  post(message, transfer) {
    if (!this.alive) return;
    if (transfer === undefined) this.worker.postMessage(message);
    else this.worker.postMessage(message, transfer);
  }

  terminate() {
    this.alive = false;
    wasm.waiting.delete(this);
    this.worker.terminate();
  }
}

/**
 * Start a worker for `kind` (its script from KINDS): it gets the compiled module at once,
 * or preloads the glue until the module comes. Throws where workers cannot start.
 * @param {JobKind} kind
 * @returns {WorkerHandle}
 */
function spawn(kind) {
  const worker = new Worker(new URL(`../${KINDS[kind].script}`, import.meta.url), { type: "module" });
  const handle = new WorkerHandle(worker, kind);
  if (wasm.module === null) {
    handle.post(preload(GLUE_URL));
    wasm.waiting.add(handle);
  } else {
    handle.post(init(wasm.module, GLUE_URL));
  }
  return handle;
}

/**
 * Start a worker for `kind`, or null (with the reason given to `onRefused`) where none can
 * start.
 * @param {JobKind} kind
 * @param {(reason: string) => void} [onRefused]
 * @returns {WorkerHandle | null}
 */
export function startWorker(kind, onRefused = () => {}) {
  try {
    return spawn(kind);
  } catch (err) {
    onRefused(errorText(err));
    return null;
  }
}

/**
 * One worker for jobs of one or more kinds, one job at a time: the latest job's answers
 * go to `onMessage` (answers of older generations are dropped here). A kind with
 * `freshWorker` gets a new worker for each job (the old one is terminated); otherwise one
 * worker takes job after job and a newer job replaces the running one at its next yield.
 * A fatal failure drops the worker (the listener still hears it); the next job starts
 * another.
 */
export class Lane {
  /**
   * @param {JobKind} kind the kind of the lane's worker script (its KINDS row)
   * @param {(m: FromWorker) => void} onMessage
   */
  constructor(kind, onMessage) {
    this.kind = kind;
    this.onMessage = onMessage;
    /** Counts the jobs posted (and the cancels): only the latest one's answers are taken. */
    this.generation = 0;
    /** @type {WorkerHandle | null} */
    this.handle = null;
    /** Whether the running job was told to pause. */
    this.paused = false;
    /** Why the last worker could not start (shown by the panels), or "". */
    this.refused = "";
  }

  /** Whether a worker is there (running, or waiting for a job). */
  get running() {
    return this.handle !== null;
  }

  /**
   * Post a job of `kind` (the lane's own by default) with `inputs` as a new generation;
   * false where no worker can start (`refused` says why).
   * @param {any} inputs
   * @param {JobKind} [kind]
   * @param {Transferable[]} [transfer]
   */
  run(inputs, kind = this.kind, transfer = undefined) {
    this.generation += 1;
    this.paused = false;
    if (KINDS[this.kind].freshWorker) this.stop();
    if (this.handle === null) {
      const handle = startWorker(this.kind, (reason) => (this.refused = reason));
      if (handle === null) return false;
      handle.listener = (m, from) => this.receive(m, from);
      this.handle = handle;
    }
    this.handle.post(job(kind, this.generation, inputs), transfer);
    return true;
  }

  /** Drop the running job: its answers are stale from now on (a fresh worker is stopped). */
  cancel() {
    this.generation += 1;
    if (KINDS[this.kind].freshWorker) this.stop();
    else this.handle?.post(wire.cancel());
  }

  /** Hold (true) or let go on (false) the running job; no message when nothing changes. @param {boolean} paused */
  pause(paused) {
    if (this.handle === null || this.paused === paused) return;
    this.paused = paused;
    this.handle.post(paused ? wire.pause() : wire.resume());
  }

  /** Terminate the worker (its job is done or stale). */
  stop() {
    this.handle?.terminate();
    this.handle = null;
    this.paused = false;
  }

  /** @param {FromWorker} m @param {WorkerHandle} from */
  receive(m, from) {
    if (from !== this.handle) return;
    const fatal = m.type === MSG.FAILED && m.fatal;
    if (fatal) this.stop(); // it closed itself (or never started); the next job starts another
    if (m.type !== MSG.READY && "generation" in m && m.generation !== null && m.generation !== this.generation) return;
    if (m.type === MSG.READY) return;
    this.onMessage(m);
  }
}

/**
 * @typedef {{
 *   index: number,
 *   handle: WorkerHandle | null,
 *   busyWith: number | null,
 *   deferred: boolean,
 *   job: JobMessage | null,
 * }} Slot
 * One worker of a Pool: `busyWith` the generation of a pass it cannot interrupt (it said
 * `slow-pass`, until its `done`), `deferred` whether its job waits for the standby, `job`
 * the last job posted to it.
 */

/**
 * N workers sharing each job of one kind (the sweep, the map). The pool's owner deals out
 * the shares (`post`), takes the answers of the current generation (`onMessage`), and
 * gives a replaced worker its unfinished share (`onReplaced`).
 */
export class Pool {
  /**
   * @param {JobKind} kind
   * @param {{
   *   size: number,
   *   maxFailures: number,
   *   failureWindowMs: number,
   *   onMessage: (slot: Slot, m: FromWorker) => void,
   *   onStale?: (m: FromWorker) => void,
   *   onReplaced: (slot: Slot, wasInSlowPass: boolean) => void,
   *   onExhausted: () => void,
   *   onRefused?: (reason: string) => void,
   *   standby?: boolean,
   * }} options
   */
  constructor(kind, options) {
    this.kind = kind;
    this.options = options;
    /** @type {Slot[]} */
    this.slots = [];
    /** The current job's generation; answers of any other generation are dropped. */
    this.generation = 0;
    /** Times (ms) of recent worker failures. */
    this.failures = [];
    /** A worker instantiated and waiting, or null (`prepareStandby`). @type {{handle: WorkerHandle, ready: boolean} | null} */
    this.standby = null;
    /** @type {ReturnType<typeof setTimeout> | null} */
    this.standbyTimer = null;
    /** Counters for the tests (`?debug=1`). */
    this.stats = { workersStarted: 0, workersReplaced: 0, workersRecycled: 0, standbysStarted: 0 };
  }

  /** Make the pool's workers; false (the ones made are kept) if one cannot start. */
  fill() {
    for (let i = 0; i < this.options.size; i++) {
      /** @type {Slot} */
      const slot = { index: i, handle: null, busyWith: null, deferred: false, job: null };
      this.slots.push(slot);
      if (!this.spawnInto(slot)) return false;
    }
    return true;
  }

  /** Terminate every worker and forget the slots. */
  clear() {
    for (const slot of this.slots) slot.handle?.terminate();
    this.slots = [];
    this.standby?.handle.terminate();
    this.standby = null;
  }

  /** A new worker in `slot`; false if none can start. @param {Slot} slot */
  spawnInto(slot) {
    const handle = startWorker(this.kind, this.options.onRefused);
    if (handle === null) return false;
    this.stats.workersStarted += 1;
    this.attach(slot, handle);
    return true;
  }

  /** Make `handle` the worker of `slot`. @param {Slot} slot @param {WorkerHandle} handle */
  attach(slot, handle) {
    slot.handle = handle;
    slot.busyWith = null;
    slot.deferred = false;
    handle.listener = (m, from) => this.receive(slot, from, m);
  }

  /** A new generation: answers of the older ones are dropped from now on. */
  nextGeneration() {
    this.generation += 1;
    return this.generation;
  }

  /**
   * Post `inputs` to `slot` as a job of the current generation. A worker busy with an
   * older job's pass it cannot interrupt is replaced by the standby if that is ready;
   * while the standby is still being instantiated the job waits for it.
   * @param {Slot} slot
   * @param {any} inputs
   */
  post(slot, inputs) {
    slot.job = job(this.kind, this.generation, inputs);
    if (!this.takeStandby(slot) && this.busyWithOlderJob(slot) && this.standby !== null) {
      // The standby is still being instantiated (a few hundred ms): the job goes to it once
      // it is ready, not to the busy worker, which would see it only after its point.
      slot.deferred = true;
      return;
    }
    slot.deferred = false;
    slot.handle?.post(slot.job);
  }

  /** Send a control message (pause, resume) to every worker. @param {import("./protocol.js").ToWorker} message */
  broadcast(message) {
    for (const slot of this.slots) slot.handle?.post(message);
  }

  /** Whether `slot`'s worker is in an older job's pass it cannot interrupt. @param {Slot} slot */
  busyWithOlderJob(slot) {
    return slot.busyWith !== null && slot.busyWith !== this.generation;
  }

  /** Whether a worker is in the current job's pass it cannot interrupt. */
  inSlowPass() {
    return this.slots.some((s) => s.busyWith === this.generation);
  }

  /** The indices of the workers in the current job's pass they cannot interrupt. */
  slowPassSlots() {
    return this.slots.filter((s) => s.busyWith === this.generation).map((s) => s.index);
  }

  /**
   * @param {Slot} slot
   * @param {WorkerHandle} from
   * @param {FromWorker} m
   */
  receive(slot, from, m) {
    if (slot.handle !== from) return; // a replaced worker's last words
    if (m.type === MSG.FAILED && m.fatal) {
      this.replace(slot);
      return;
    }
    // A worker in its retry or hopping pass (of any job): one such point takes ms to
    // seconds and is not interrupted, so a standby worker is made meanwhile and a new job
    // goes to it (`takeStandby`).
    if (m.type === MSG.SLOW_PASS) {
      slot.busyWith = m.generation;
      this.prepareStandby();
    } else if (m.type === MSG.DONE && slot.busyWith === m.generation) {
      slot.busyWith = null;
      if (slot.deferred) this.postDeferred(); // it finished before the standby was ready
    }
    if (m.type === MSG.READY) return;
    if ("generation" in m && m.generation !== this.generation) {
      this.options.onStale?.(m);
      return;
    }
    this.options.onMessage(slot, m);
  }

  /**
   * A worker trapped or could not start: replace it (within the failure budget, else
   * `onExhausted`) and let the owner give it its unfinished share.
   * @param {Slot} slot
   */
  replace(slot) {
    const wasInSlowPass = slot.busyWith === this.generation;
    slot.handle?.terminate();
    slot.handle = null;
    const now = performance.now();
    this.failures = this.failures.filter((t) => now - t < this.options.failureWindowMs);
    this.failures.push(now);
    if (this.failures.length > this.options.maxFailures || !this.spawnInto(slot)) {
      this.options.onExhausted();
      return;
    }
    this.stats.workersReplaced += 1;
    this.options.onReplaced(slot, wasInSlowPass);
  }

  /**
   * A worker instantiated and waiting: when a new job comes while a worker is in its
   * retry or hopping pass, the job starts on it at once instead of waiting for that
   * point, and the busy one is stopped. One at most.
   */
  prepareStandby() {
    if (!this.options.standby || this.standby !== null || wasm.module === null) return;
    const handle = startWorker(this.kind);
    if (handle === null) return;
    this.stats.workersStarted += 1;
    this.stats.standbysStarted += 1;
    const standby = { handle, ready: false };
    handle.listener = (m) => {
      if (m.type === MSG.READY) {
        standby.ready = true;
        this.postDeferred();
      } else if (m.type === MSG.FAILED && m.fatal) {
        handle.terminate();
        if (this.standby === standby) this.standby = null;
        this.postDeferred();
      }
    };
    this.standby = standby;
  }

  /** Make the standby `ms` from now if there is none by then. @param {number} ms */
  standbyAfter(ms) {
    if (this.standby !== null || this.standbyTimer !== null) return;
    this.standbyTimer = setTimeout(() => {
      this.standbyTimer = null;
      if (this.slots.length > 0) this.prepareStandby();
    }, ms);
  }

  /** Post the jobs that waited for the standby worker (ready now, or gone). */
  postDeferred() {
    for (const slot of this.slots) {
      if (!slot.deferred) continue;
      slot.deferred = false;
      if (slot.job !== null && slot.handle !== null) this.post(slot, slot.job.inputs);
    }
  }

  /**
   * The standby worker in place of `slot`'s, if that one is busy with an older job's pass
   * it cannot interrupt and the standby is ready; true if it was swapped in.
   * @param {Slot} slot
   */
  takeStandby(slot) {
    const standby = this.standby;
    if (!this.busyWithOlderJob(slot) || standby === null || !standby.ready) return false;
    slot.handle?.terminate();
    this.standby = null;
    this.attach(slot, standby.handle);
    this.stats.workersRecycled += 1;
    return true;
  }
}
