// Web Worker of the orbit family around folds (www/js/branches.js, run by www/js/jobs.js):
// follows the branches of the page's complete full-model curve across the windows where
// folds can be, by pseudo-arclength continuation (the wasm BranchFinder, one continuation
// per step), with its own instance of the page's compiled module, and posts the small
// numeric result back (polylines of (f, mean_w, stable), the folds, the orbits at the
// current f), never orbits. Messages: www/js/protocol.js (job kind JOB.BRANCHES, inputs
// {curveId, revision, query, windows}; answers `branches`, `failed`; `cancel` drops the
// running job: a newer input without a new job).
//
// Cancellation: after each continuation the worker yields to its event loop, so a newer
// job (or a cancel) posted meanwhile is seen there and the old job is abandoned.
import { jobWorker, yieldToEvents } from "./worker-jobs.js";
import { branches } from "./js/protocol.js";

const jobs = jobWorker(solve);
/** The glue, the latest job and the loop's state (worker-jobs.js). */
const worker = jobs.worker;

/** @param {import("./js/protocol.js").JobMessage} job */
async function solve({ generation, inputs: { curveId, revision, query, windows } }) {
  const start = performance.now();
  let finder = null;
  try {
    finder = new worker.glue.BranchFinder(query, Float64Array.from(windows));
    while (finder.step()) {
      await yieldToEvents();
      if (worker.latest !== null) return; // a newer job or a cancel: drop this one
    }
    const records = finder.result();
    const ms = performance.now() - start;
    self.postMessage(branches(generation, curveId, revision, records, ms), [records.buffer]);
  } catch (err) {
    jobs.postFailure(generation, err);
  } finally {
    try {
      finder?.free();
    } catch {
      // the instance trapped: nothing to free
    }
  }
}

jobs.serve();
