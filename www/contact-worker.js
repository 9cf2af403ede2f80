// Web Worker of the contact-limit panel (www/js/solver.js, run by www/js/jobs.js): computes
// the full model's contact-limit curve (largest eta keeping contact) at a list of
// frequencies, off the main thread, by continuation in f (the wasm ContactCurve), with its
// own instance of the page's compiled module, and posts each point as soon as it is known,
// then `done`. Messages: www/js/protocol.js (job kind JOB.CONTACT_LIMIT, inputs {query,
// frequencies}; answers `contact-limit` per point, `done`, `failed`; `pause` and `resume`
// while the page's main curve computes: it stops after the point being solved, and goes on
// from there when told).
// A panic (a WebAssembly.RuntimeError) leaves the worker's wasm instance undefined: the
// worker reports it as fatal and stops; the page starts a new worker when settings change.
import { jobWorker, yieldToEvents } from "./worker-jobs.js";
import { contactLimit, done } from "./js/protocol.js";

const jobs = jobWorker(solve);
/** The glue, the latest job and the loop's state (worker-jobs.js). */
const worker = jobs.worker;

/** @param {import("./js/protocol.js").JobMessage} job */
async function solve({ generation, inputs: { query, frequencies } }) {
  let curve = null;
  try {
    curve = new worker.glue.ContactCurve(query, frequencies);
    for (let json = curve.next(); json !== undefined; json = curve.next()) {
      // A point without a limit comes as {f_hz, error}; the page keeps it as a gap.
      self.postMessage(contactLimit(generation, JSON.parse(json)));
      // Between two points: let the page's messages in, and wait while paused.
      await yieldToEvents();
      await jobs.whilePaused();
      if (worker.latest !== null) return; // a newer job: drop this one
    }
  } catch (err) {
    // A trap is fatal (the worker closes); a bad query or frequency: no point can be computed.
    jobs.postFailure(generation, err);
    if (err instanceof WebAssembly.RuntimeError) return;
  } finally {
    // After a panic the instance is unusable, so freeing could throw again.
    try {
      curve?.free();
    } catch {
      // nothing more to release
    }
  }
  self.postMessage(done(generation));
}

jobs.serve();
