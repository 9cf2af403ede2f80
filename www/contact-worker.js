// Web Worker: computes the full model's contact-limit curve (largest eta keeping contact) at
// a list of frequencies, off the main thread, by continuation in f (the wasm ContactCurve),
// and posts each point as soon as it is known, then {done: true}.
// A panic (a WebAssembly.RuntimeError) leaves the worker's wasm instance undefined: the
// worker reports it as fatal and stops; the page starts a new worker when settings change.
import init, { ContactCurve } from "./pkg/bristlebot.js";

// The page posts the module it compiled (the build it chose, SIMD or scalar; both builds'
// glue is the same file) with each job; without one, this glue's own (scalar) build is fetched.
let ready = null;

self.onmessage = async (event) => {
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
