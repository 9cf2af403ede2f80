// Web Worker of the current point's slow solves (www/js/hopping-point.js), with its own
// instance of the page's compiled module, so that the main thread stays free during f
// drags:
// - where the current setting loses contact, the motion the bot hops in (the wasm
//   hybridPointFor: 50-300 ms, up to about a second);
// - where the page's interactive effort leaves the current point not converged, the point
//   solved again as the CLI's `point` solves it (the wasm retriedPointFor: 0.1 s to a few
//   seconds).
// Each posts its small JSON back (numbers and messages, the orbit's samples at most).
//
// Messages in:  {type: "init", module, glueUrl}   the page's WebAssembly.Module and glue URL
//               {type: "job", generation, query, kind}   kind "hybrid" or "retry"; replaces any job still waiting
// Messages out: {type: "ready"} | {type: "init-failed", error}
//               {type: "hybrid", generation, json} | {type: "retry", generation, json}
//               {type: "failed", generation, error}
//               {type: "trapped", generation, error}  the instance trapped; the worker stops
//
// A solve cannot be interrupted; the job loop takes only the latest of the jobs posted
// meanwhile (a drag's intermediate settings are skipped).
import { jobWorker } from "./worker-jobs.js";

const jobs = jobWorker(solve);
/** The glue, the latest job and the loop's state (worker-jobs.js). */
const worker = jobs.worker;

async function solve(job) {
  if (job.type !== "job") return;
  const { generation, query, kind } = job;
  try {
    const json = kind === "retry" ? worker.glue.retriedPointFor(query) : worker.glue.hybridPointFor(query);
    self.postMessage({ type: kind === "retry" ? "retry" : "hybrid", generation, json });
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
