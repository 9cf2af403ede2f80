// What the page's solving workers (sweep-worker.js, map-worker.js) share: instantiating the
// page's compiled module with its glue, the latest-job loop (a newer job replaces the one
// waiting; the running one sees it at its next yield and gives up), a pause (the running
// job waits at its next yield until it is resumed or replaced), the yield itself (also
// contact-worker.js's), and the message of a trap (a Rust panic).

/** Let queued messages run (a MessageChannel task, not a clamped timer). */
export function yieldToEvents() {
  return new Promise((resolve) => {
    const channel = new MessageChannel();
    channel.port1.onmessage = () => resolve();
    channel.port2.postMessage(null);
  });
}

/**
 * The worker's state and its job loop: `solve(job)` is awaited for each latest job in
 * turn. `worker.latest !== null` while solving means a newer job arrived: drop the current
 * one at the next yield.
 */
export function jobWorker(solve) {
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
      await solve(job);
    }
    worker.running = false;
  }
  return {
    worker,
    /** Instantiate the glue at `glueUrl` with the page's `module`; posts "init-failed" on failure. */
    init(module, glueUrl, onReady = () => {}) {
      worker.ready = (async () => {
        try {
          const glue = await import(glueUrl);
          await glue.default({ module_or_path: module });
          worker.glue = glue;
          onReady();
        } catch (err) {
          self.postMessage({ type: "init-failed", error: String(err) });
        }
      })();
    },
    /** Take `job` as the latest; it waits until the instance is ready (a newer one replaces it). */
    submit(job) {
      worker.latest = job;
      wake();
      Promise.resolve(worker.ready).then(() => {
        if (worker.glue !== null) run();
      });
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
    /** Resolves at once, or, while paused, once resumed or a newer job arrived. */
    whilePaused() {
      return worker.paused ? new Promise((resolve) => (worker.resume = resolve)) : Promise.resolve();
    },
    /**
     * Post the failure `err` of job `generation`: a trap (a Rust panic) as "trapped", after
     * which the worker closes (its instance cannot go on), anything else as "failed".
     */
    postFailure(generation, err) {
      if (err instanceof WebAssembly.RuntimeError) {
        self.postMessage({ type: "trapped", generation, error: this.trapMessage(err) });
        self.close();
      } else {
        self.postMessage({ type: "failed", generation, error: String(err) });
      }
    },
    /** The Rust panic's message behind trap `err`, else the trap's own. */
    trapMessage(err) {
      try {
        return worker.glue.lastPanic() ?? String(err);
      } catch {
        return String(err);
      }
    },
  };
}
