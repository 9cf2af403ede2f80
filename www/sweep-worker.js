// Web Worker of the full-model sweep pool (www/js/sweep-pool.js): solves its share of the
// curve's points (frequencies, or values of the chart's `x` parameter named in the query) with its own instance of the page's compiled wasm module, continuing
// along its own points (each orbit the guess at its next point), and posts small numeric
// records back, never orbits.
//
// Messages in:  {type: "preload", glueUrl}   import the glue now, before the module comes
//               {type: "init", module, glueUrl}   the page's WebAssembly.Module and glue URL
//               {type: "job", generation, query, indices, redo}   a new share; replaces any other
//                 (redo {retries, records}: the share of a worker that trapped in its retry or
//                 hopping pass, only those passes: the retries at grid indices `retries` and
//                 the hopping pass over the contact-lost points whose records are `records`)
//               {type: "panic"}   (tests) trap on purpose before the next point
// Messages out: {type: "ready"} | {type: "init-failed", error}
//               {type: "points", generation, records: Float64Array, indices: Uint32Array}
//               {type: "slow-pass", generation}   the contact pass is posted; retry and/or hopping points follow
//               {type: "done", generation}
//               {type: "failed", generation, error}   the share could not be started
//               {type: "trapped", generation, error}  the instance trapped; the worker stops
//
// After its contact points the share runs its retry pass (each point the contact pass left
// not converged solved again as the CLI solves it: the reference effort, then RK4 shooting
// and the hybrid model; every 4th first; 0.1 s to seconds a point), then its hopping pass
// (the hybrid model at its contact-lost points, every 4th first; 50-300 ms a point), both
// SLOW_PASS_DELAY_MS after the contact pass unless a newer job came meanwhile:
// `solveNext` returns those records too, a retried point's record replacing its
// not-converged one, a hopping record repeating a contact-lost point's with its hopping
// part. The batch that ends the contact pass is posted at once (`contactPassDone`).
//
// Cancellation: between points the worker yields to its event loop at least every
// YIELD_MS, so a newer job posted meanwhile is seen there and the old one is abandoned.

/** Longest run of solving (ms) between two looks at the message queue. */
const YIELD_MS = 2;

/**
 * Wait (ms) between the contact pass and the retry and hopping passes, whose points are not
 * interrupted: the inputs of a drag come one frame to ~100 ms apart, and the next one used
 * to find the worker in a hopping point, so the pool stopped it and moved the curve to its
 * standby, whose stopping and start-up took CPU from the new sweep on two cores (inputs
 * right after a contact-lost bot: 60-77 ms to a full chart, against 41-58 ms with this wait).
 */
const SLOW_PASS_DELAY_MS = 250;

import { jobWorker, yieldToEvents } from "./worker-jobs.js";

const jobs = jobWorker(solve);
/** The glue, the latest job and the loop's state (worker-jobs.js), and a test hook. */
const worker = jobs.worker;
/** Tests: trap before the next point. */
worker.panicSoon = false;

async function solve({ generation, query, indices, redo = null }) {
  let share = null;
  try {
    share = new worker.glue.SweepWorker(query, Uint32Array.from(indices));
    share.enableRetryPass();
    if (redo !== null) share.redo(redo.retries, redo.records);
  } catch (err) {
    if (err instanceof WebAssembly.RuntimeError) return trapped(generation, err);
    self.postMessage({ type: "failed", generation, error: String(err) });
    return;
  }
  const length = worker.glue.sweepRecordLength();
  let batch = [];
  let since = performance.now();
  let contactPosted = false;
  try {
    for (;;) {
      if (worker.panicSoon) {
        worker.panicSoon = false;
        worker.glue.debugPanic();
      }
      const record = share.solveNext();
      if (record === undefined) break;
      batch.push(record);
      // The last contact point is posted at once, not after the first retry or hopping
      // point (50 ms to seconds): the page's curve is complete with it.
      const contactEnds = !contactPosted && share.contactPassDone();
      if (contactEnds) contactPosted = true;
      if (contactEnds || performance.now() - since >= YIELD_MS) {
        post(generation, batch, length);
        batch = [];
        // A retry or hopping point is not interrupted: the pool replaces this worker instead
        // when a new job comes meanwhile (www/js/sweep-pool.js).
        if (contactEnds && share.slowPassAhead()) {
          // Not while the user is still moving: a newer job within SLOW_PASS_DELAY_MS finds
          // this worker free, where one during a slow point would have to stop it.
          await jobs.untilQuiet(SLOW_PASS_DELAY_MS);
          if (worker.latest !== null) break;
          self.postMessage({ type: "slow-pass", generation });
        }
        await yieldToEvents();
        since = performance.now();
        if (worker.latest !== null) break; // a newer job: drop this one
      }
    }
  } catch (err) {
    if (err instanceof WebAssembly.RuntimeError) return trapped(generation, err);
    self.postMessage({ type: "failed", generation, error: String(err) });
    return;
  } finally {
    try {
      share.free();
    } catch {
      // the instance trapped: nothing to free
    }
  }
  if (worker.latest !== null) return;
  post(generation, batch, length);
  self.postMessage({ type: "done", generation });
}

/** Post the records solved since the last post, as one transferred Float64Array. */
function post(generation, batch, length) {
  if (batch.length === 0) return;
  const records = new Float64Array(batch.length * length);
  batch.forEach((r, i) => records.set(r, i * length));
  const indices = worker.glue.sweepRecordIndices(records);
  self.postMessage({ type: "points", generation, records, indices }, [records.buffer]);
}

/** The instance trapped (a Rust panic): it is unusable, so report and stop this worker. */
function trapped(generation, err) {
  self.postMessage({ type: "trapped", generation, error: jobs.trapMessage(err) });
  self.close();
}

self.onmessage = (event) => {
  const m = event.data;
  if (m.type === "preload") {
    import(m.glueUrl).catch(() => {}); // "init" imports it again and reports a failure
  } else if (m.type === "init") {
    jobs.init(m.module, m.glueUrl, () => self.postMessage({ type: "ready" }));
  } else if (m.type === "job") {
    jobs.submit(m); // before the instance is ready it waits; a newer one replaces it meanwhile
  } else if (m.type === "panic") {
    worker.panicSoon = true;
  }
};
