// Web Worker of the current point's slow solves (www/js/hopping-point.js, run by
// www/js/jobs.js), with its own instance of the page's compiled module, so that the main
// thread stays free during f drags:
// - where the current setting loses contact, the motion the bot hops in (job kind
//   JOB.HYBRID, the wasm hybridPointFor: a few to tens of ms, up to about a second);
// - where the page's interactive effort leaves the current point not converged, the point
//   solved again as the CLI's `point` solves it (job kind JOB.RETRY, the wasm
//   retriedPointFor: 0.1 s to a few seconds).
// Each posts its small JSON back as a `point` message (numbers and messages, the orbit's
// samples at most); inputs {query}. Messages: www/js/protocol.js.
//
// A solve cannot be interrupted; the job loop takes only the latest of the jobs posted
// meanwhile (a drag's intermediate settings are skipped).
import { jobWorker } from "./worker-jobs.js";
import { JOB, point } from "./js/protocol.js";

const jobs = jobWorker(solve);
/** The glue, the latest job and the loop's state (worker-jobs.js). */
const worker = jobs.worker;

/** @param {import("./js/protocol.js").JobMessage} job */
function solve({ generation, kind, inputs: { query } }) {
  try {
    const json = kind === JOB.RETRY ? worker.glue.retriedPointFor(query) : worker.glue.hybridPointFor(query);
    self.postMessage(point(generation, kind, json));
  } catch (err) {
    jobs.postFailure(generation, err);
  }
}

jobs.serve();
