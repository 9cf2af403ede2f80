// Web Worker of the current point's hybrid-model motion (www/js/hopping-point.js): where
// the current setting loses contact, finds the motion the bot hops in (the wasm
// hybridPointFor: 50-300 ms, up to about a second), with its own instance of the page's
// compiled module, and posts its small JSON back (the motion's numbers and its state at
// tau = 0, never the trajectory), so that the main thread stays free during f drags.
//
// Messages in:  {type: "init", module, glueUrl}   the page's WebAssembly.Module and glue URL
//               {type: "job", generation, query}   replaces any job still waiting
// Messages out: {type: "ready"} | {type: "init-failed", error}
//               {type: "hybrid", generation, json} | {type: "failed", generation, error}
//               {type: "trapped", generation, error}  the instance trapped; the worker stops
//
// A search cannot be interrupted; the job loop takes only the latest of the jobs posted
// meanwhile (a drag's intermediate settings are skipped).
import { jobWorker } from "./worker-jobs.js";

const jobs = jobWorker(solve);
/** The glue, the latest job and the loop's state (worker-jobs.js). */
const worker = jobs.worker;

async function solve(job) {
  if (job.type !== "job") return;
  const { generation, query } = job;
  try {
    const json = worker.glue.hybridPointFor(query);
    self.postMessage({ type: "hybrid", generation, json });
  } catch (err) {
    jobs.postFailure(generation, err);
  }
}

self.onmessage = (event) => {
  const m = event.data;
  if (m.type === "init") {
    jobs.init(m.module, m.glueUrl, () => self.postMessage({ type: "ready" }));
  } else {
    jobs.submit(m);
  }
};
