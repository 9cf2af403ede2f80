// Web Worker of the orbit family around folds (www/js/branches.js): follows the branches of
// the page's complete full-model curve across the windows where folds can be, by
// pseudo-arclength continuation (the wasm BranchFinder, one continuation per step), with
// its own instance of the page's compiled module, and posts the small numeric result back
// (polylines of (f, mean_w, stable), the folds, the orbits at the current f), never orbits.
//
// Messages in:  {type: "init", module, glueUrl}   the page's WebAssembly.Module and glue URL
//               {type: "job", generation, curveId, revision, query, windows}   replaces any other
//               {type: "cancel"}   drop the running job (a newer input without a new job)
// Messages out: {type: "ready"} | {type: "init-failed", error}
//               {type: "branches", generation, curveId, revision, records: Float64Array, ms}
//               {type: "failed", generation, error}
//               {type: "trapped", generation, error}  the instance trapped; the worker stops
//
// Cancellation: after each continuation the worker yields to its event loop, so a newer
// job (or a cancel) posted meanwhile is seen there and the old job is abandoned.
import { jobWorker, yieldToEvents } from "./worker-jobs.js";

const jobs = jobWorker(solve);
/** The glue, the latest job and the loop's state (worker-jobs.js). */
const worker = jobs.worker;

async function solve(job) {
  if (job.type !== "job") return;
  const { generation, curveId, revision, query, windows } = job;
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
    self.postMessage({ type: "branches", generation, curveId, revision, records, ms }, [records.buffer]);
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

self.onmessage = (event) => {
  const m = event.data;
  if (m.type === "init") {
    jobs.init(m.module, m.glueUrl, () => self.postMessage({ type: "ready" }));
  } else {
    jobs.submit(m); // a job or a cancel; before the instance is ready it waits
  }
};
