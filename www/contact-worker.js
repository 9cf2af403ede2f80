// Web Worker: computes the full model's contact limit (largest eta keeping contact) at a
// list of frequencies, off the main thread, and posts each result as soon as it is known.
// A panic (a WebAssembly.RuntimeError) leaves the worker's wasm instance undefined: the
// worker reports it as fatal and stops; the page starts a new worker when settings change.
import init, { contactLimitFor } from "./pkg/bristlebot.js";

// The page posts the module it compiled (the build it chose, SIMD or scalar; both builds'
// glue is the same file) with each job; without one, this glue's own (scalar) build is fetched.
let ready = null;

self.onmessage = async (event) => {
  const { module } = event.data;
  ready ??= init(module ? { module_or_path: module } : undefined);
  await ready;
  const { generation, query, frequencies } = event.data;
  for (const f of frequencies) {
    let result;
    try {
      result = JSON.parse(contactLimitFor(query, f));
    } catch (err) {
      if (err instanceof WebAssembly.RuntimeError) {
        self.postMessage({ generation, f_hz: f, error: String(err), fatal: true });
        self.close();
        return;
      }
      result = { f_hz: f, error: String(err) };
    }
    self.postMessage({ generation, ...result });
  }
  self.postMessage({ generation, done: true });
};
