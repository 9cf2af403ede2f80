// Web Worker: computes the full model's contact-limit curve (largest eta keeping contact) at
// a list of frequencies, off the main thread, by continuation in f (the wasm ContactCurve),
// and posts each point as soon as it is known, then {done: true}.
// A panic (a WebAssembly.RuntimeError) leaves the worker's wasm instance undefined: the
// worker reports it as fatal and stops; the page starts a new worker when settings change.
//
// Messages in:  {generation, query, frequencies, module}   the curve (one per worker)
//               {type: "pause"} | {type: "resume"}   the page's main curve computes: stop
//               after the point being solved, and go on from there when told
// Messages out: {generation, f_hz, eta_max, ...} per point | {generation, error, fatal}
//               | {generation, done: true}
import init, { ContactCurve } from "./pkg/bristlebot.js";
import { yieldToEvents } from "./worker-jobs.js";

// The page posts the module it compiled (the build it chose, SIMD or scalar; both builds'
// glue is the same file) with each job; without one, this glue's own (scalar) build is fetched.
let ready = null;

/** Whether the page asked to pause, and the resolver of the pause being waited out. */
const pause = { paused: false, resume: null };

/** Between two points: let the page's messages in, and wait while paused. */
async function between() {
  await yieldToEvents();
  while (pause.paused) await new Promise((resolve) => (pause.resume = resolve));
}

self.onmessage = async (event) => {
  if (event.data.type === "pause" || event.data.type === "resume") {
    pause.paused = event.data.type === "pause";
    if (!pause.paused) pause.resume?.();
    return;
  }
  const { module } = event.data;
  ready ??= init(module ? { module_or_path: module } : undefined);
  await ready;
  const { generation, query, frequencies } = event.data;
  let curve = null;
  try {
    curve = new ContactCurve(query, frequencies);
    for (let json = curve.next(); json !== undefined; json = curve.next()) {
      // A point without a limit comes as {f_hz, error}; the page skips those.
      self.postMessage({ generation, ...JSON.parse(json) });
      await between();
    }
  } catch (err) {
    if (err instanceof WebAssembly.RuntimeError) {
      self.postMessage({ generation, error: String(err), fatal: true });
      self.close();
      return;
    }
    // A bad query or frequency: no point can be computed.
    self.postMessage({ generation, error: String(err) });
  } finally {
    // After a panic the instance is unusable, so freeing could throw again.
    try {
      curve?.free();
    } catch {
      // nothing more to release
    }
  }
  self.postMessage({ generation, done: true });
};
