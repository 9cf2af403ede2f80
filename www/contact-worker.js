// Web Worker: computes the full model's contact limit (largest eta keeping contact) at a
// list of frequencies, off the main thread, and posts each result as soon as it is known.
// A panic (a WebAssembly.RuntimeError) leaves the worker's wasm instance undefined: the
// worker reports it as fatal and stops; the page starts a new worker when settings change.
import init, { contactLimitFor } from "./pkg/bristlebot.js";

const ready = init();

self.onmessage = async (event) => {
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
