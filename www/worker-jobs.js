// The worker half of the page's job system (the page half is www/js/jobs.js), shared by
// every worker script: instantiating the page's compiled module with its glue, the
// latest-job loop (a newer job replaces the one waiting; the running one sees it at its
// next yield and gives up), cancel and pause (the running job waits at its next yield
// until it is resumed or replaced), the yield itself, and the one failure shape of
// www/js/protocol.js (a trap, a Rust panic, is fatal: the worker closes).
import { MSG, failed, ready } from "./js/protocol.js";

/** Let queued messages run (a MessageChannel task, not a clamped timer). @returns {Promise<void>} */
export function yieldToEvents() {
  return new Promise((resolve) => {
    const channel = new MessageChannel();
    channel.port1.onmessage = () => resolve();
    channel.port2.postMessage(null);
  });
}

/**
 * @typedef {import("./js/protocol.js").JobMessage} JobMessage
 * @typedef {import("./js/protocol.js").ToWorker} ToWorker
 * @typedef {{
 *   glue: any,
 *   ready: Promise<void> | null,
 *   latest: JobMessage | "cancel" | null,
 *   running: boolean,
 *   paused: boolean,
 *   resume: (() => void) | null,
 * }} WorkerState
 */

/**
 * The worker's state and its job loop: `solve(job)` is awaited for each latest job in
 * turn. `worker.latest !== null` while solving means a newer job (or a cancel) arrived:
 * drop the current one at the next yield.
 * @param {(job: JobMessage) => Promise<void> | void} solve
 */
export function jobWorker(solve) {
  /** @type {WorkerState} */
  const worker = { glue: null, ready: null, latest: null, running: false, paused: false, resume: null };
  /** Let the job that waits at `whilePaused` go on (resumed, or replaced by a newer job). */
  function wake() {
    worker.paused = false;
    worker.resume?.();
    worker.resume = null;
  }
  async function run() {
    if (worker.running) return;
    worker.running = true;
    while (worker.latest !== null) {
      const job = worker.latest;
      worker.latest = null;
      if (job !== "cancel") await solve(job);
    }
    worker.running = false;
  }
  /** Take `job` (or a cancel) as the latest; it waits until the instance is ready. */
  function submit(job) {
    worker.latest = job;
    wake();
    Promise.resolve(worker.ready).then(() => {
      if (worker.glue !== null) run();
    });
  }
  const jobs = {
    worker,
    /** Instantiate the glue at `glueUrl` with the page's `module`; posts `ready`, or a fatal `failed`. */
    init(module, glueUrl) {
      worker.ready = (async () => {
        try {
          const glue = await import(glueUrl);
          await glue.default({ module_or_path: module });
          worker.glue = glue;
          self.postMessage(ready());
        } catch (err) {
          self.postMessage(failed(null, err, true));
          self.close();
        }
      })();
    },
    /** Take `job` as the latest; before the instance is ready it waits (a newer one replaces it). */
    submit,
    /** Drop the running job at its next yield, and any job waiting. */
    cancel() {
      submit("cancel");
    },
    /** Pause the running job at its next `whilePaused` (the page's main curve computes). */
    pause() {
      worker.paused = true;
    },
    /** Let a paused job go on. */
    resume: wake,
    /**
     * Resolves after `ms`, or at once when a newer job arrives meanwhile (`submit` wakes
     * it): a job waits here for the page to be quiet before work it cannot interrupt.
     * @param {number} ms
     * @returns {Promise<void>}
     */
    untilQuiet(ms) {
      return new Promise((resolve) => {
        const newerJob = () => {
          clearTimeout(timer);
          resolve();
        };
        const timer = setTimeout(() => {
          if (worker.resume === newerJob) worker.resume = null;
          resolve();
        }, ms);
        worker.resume = newerJob;
      });
    },
    /** Resolves at once, or, while paused, once resumed or a newer job arrived. @returns {Promise<void>} */
    whilePaused() {
      return worker.paused ? new Promise((resolve) => (worker.resume = () => resolve())) : Promise.resolve();
    },
    /**
     * Post the failure `err` of job `generation`: a trap (a Rust panic) as fatal, with the
     * panic's message, after which the worker closes (its instance cannot go on);
     * anything else (a bad input) as not fatal.
     * @param {number} generation
     * @param {unknown} err
     */
    postFailure(generation, err) {
      if (err instanceof WebAssembly.RuntimeError) {
        self.postMessage(failed(generation, jobs.trapMessage(err), true));
        self.close();
      } else {
        self.postMessage(failed(generation, err, false));
      }
    },
    /** The Rust panic's message behind trap `err`, else the trap's own. @param {unknown} err @returns {string} */
    trapMessage(err) {
      try {
        return worker.glue.lastPanic() ?? String(err);
      } catch {
        return String(err);
      }
    },
    /**
     * Answer the page's messages (www/js/protocol.js) for this worker: preload, init, job,
     * cancel, pause, resume; `onPanic` for the tests' deliberate trap.
     * @param {{onPanic?: () => void}} [options]
     */
    serve({ onPanic = () => {} } = {}) {
      self.onmessage = (/** @type {MessageEvent<ToWorker>} */ event) => {
        const m = event.data;
        if (m.type === MSG.PRELOAD) import(m.glueUrl).catch(() => {}); // "init" imports it again and reports a failure
        else if (m.type === MSG.INIT) jobs.init(m.module, m.glueUrl);
        else if (m.type === MSG.JOB) submit(m);
        else if (m.type === MSG.CANCEL) jobs.cancel();
        else if (m.type === MSG.PAUSE) jobs.pause();
        else if (m.type === MSG.RESUME) wake();
        else if (m.type === MSG.PANIC) onPanic();
      };
    },
  };
  return jobs;
}
