// Web Worker of the full-model sweep pool (www/js/sweep-pool.js, run by www/js/jobs.js):
// solves its share of the curve's points (frequencies, or values of the chart's `x`
// parameter named in the query) with its own instance of the page's compiled wasm module,
// continuing along its own points (each orbit the guess at its next point), and posts small
// numeric records back, never orbits. Messages: www/js/protocol.js (job kind JOB.SWEEP,
// inputs {query, indices, redo, slowPassDelayMs}; answers `points`, `slow-pass`, `done`,
// `failed`).
// `redo` {retries, records}: the share of a worker that trapped in its retry or hopping
// pass, only those passes: the retries at grid indices `retries` and the hopping pass over
// the contact-lost points whose records are `records`.
//
// After its contact points the share runs its retry pass (each point the contact pass left
// not converged solved again as the CLI solves it: the reference effort, then RK4 shooting
// and the hybrid model; every 4th first; 0.1 s to seconds a point), then its hopping pass
// (the hybrid model at its contact-lost points, in order; a few to tens of ms a point), both
// `slowPassDelayMs` after the contact pass (www/js/jobs.js, SLOW_PASS_DELAY_MS: the page
// is quiet by then) unless a newer job came meanwhile:
// `solveNext` returns those records too, a retried point's record replacing its
// not-converged one, a hopping record repeating a contact-lost point's with its hopping
// part. The batch that ends the contact pass is posted at once (`contactPassDone`).
//
// Cancellation: between points the worker yields to its event loop at least every
// YIELD_MS, so a newer job posted meanwhile is seen there and the old one is abandoned.

/** Longest run of solving (ms) between two looks at the message queue. */
const YIELD_MS = 2;

import { jobWorker, yieldToEvents } from "./worker-jobs.js";
import { done, points, slowPass } from "./js/protocol.js";

const jobs = jobWorker(solve);
/** The glue, the latest job and the loop's state (worker-jobs.js), and a test hook. */
const worker = jobs.worker;
/** Tests: trap before the next point. */
let panicSoon = false;

/** @param {import("./js/protocol.js").JobMessage} job */
async function solve({ generation, inputs: { query, indices, redo = null, slowPassDelayMs } }) {
  let share = null;
  try {
    share = new worker.glue.SweepWorker(query, Uint32Array.from(indices));
    share.enableRetryPass();
    if (redo !== null) share.redo(redo.retries, redo.records);
  } catch (err) {
    jobs.postFailure(generation, err);
    return;
  }
  const length = worker.glue.sweepRecordLength();
  let batch = [];
  let since = performance.now();
  let contactPosted = false;
  try {
    for (;;) {
      if (panicSoon) {
        panicSoon = false;
        worker.glue.debugPanic();
      }
      const record = share.solveNext();
      if (record === undefined) break;
      batch.push(record);
      // The last contact point is posted at once, not after the first retry or hopping
      // point (ms to seconds): the page's curve is complete with it.
      const contactEnds = !contactPosted && share.contactPassDone();
      if (contactEnds) contactPosted = true;
      if (contactEnds || performance.now() - since >= YIELD_MS) {
        post(generation, batch, length);
        batch = [];
        // A retry or hopping point is not interrupted: the pool replaces this worker instead
        // when a new job comes meanwhile (www/js/sweep-pool.js).
        if (contactEnds && share.slowPassAhead()) {
          // Not while the user is still moving: a newer job within slowPassDelayMs finds
          // this worker free, where one during a slow point would have to stop it.
          await jobs.untilQuiet(slowPassDelayMs);
          if (worker.latest !== null) break;
          self.postMessage(slowPass(generation));
        }
        await yieldToEvents();
        since = performance.now();
        if (worker.latest !== null) break; // a newer job: drop this one
      }
    }
  } catch (err) {
    jobs.postFailure(generation, err);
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
  self.postMessage(done(generation));
}

/** Post the records solved since the last post, as one transferred Float64Array. */
function post(generation, batch, length) {
  if (batch.length === 0) return;
  const records = new Float64Array(batch.length * length);
  batch.forEach((r, i) => records.set(r, i * length));
  const indices = worker.glue.sweepRecordIndices(records);
  self.postMessage(points(generation, records, indices), [records.buffer]);
}

jobs.serve({ onPanic: () => (panicSoon = true) });
