// Web Worker: computes the full model's contact limit (largest eta keeping contact) at a
// list of frequencies, off the main thread, and posts each result as soon as it is known.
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
      result = { f_hz: f, error: String(err) };
    }
    self.postMessage({ generation, ...result });
  }
  self.postMessage({ generation, done: true });
};
