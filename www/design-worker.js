// Web Worker of the design tools (www/js/design.js), with its own instance of the page's
// compiled wasm module: refines the full model's sign changes into its own inversion
// frequencies (CrossingRefiner), or solves one parameter for a target first crossing
// (solveTarget). Each task has its own worker; the page terminates it when it is stale.
//
// Messages in:  {type: "crossings", module, query, changes: Float64Array}
//               {type: "solve", module, query, parameter, targetHz}
// Messages out: {type: "outcomes", records: Float64Array, done, total}   (crossings)
//               {type: "progress", phase, evaluations}                    (solve)
//               {type: "solved", result}   result: solveTarget's JSON, parsed
//               {type: "failed", error, fatal}   a bad input, or a trap (fatal: the worker stops)
import init, { CrossingRefiner, solveTarget } from "./pkg/bristlebot.js";

let ready = null;

function failed(err) {
  const fatal = err instanceof WebAssembly.RuntimeError;
  self.postMessage({ type: "failed", error: String(err), fatal });
  if (fatal) self.close();
}

function crossings({ query, changes }) {
  const refiner = new CrossingRefiner(query, changes);
  const total = refiner.total();
  const all = [];
  try {
    for (let done = 0, r = refiner.next(); r !== undefined; r = refiner.next()) {
      done += 1;
      all.push(...r);
      self.postMessage({ type: "outcomes", records: Float64Array.from(all), done, total });
    }
    if (total === 0) self.postMessage({ type: "outcomes", records: new Float64Array(0), done: 0, total });
  } finally {
    try {
      refiner.free();
    } catch {
      // the instance trapped: nothing to free
    }
  }
}

function solve({ query, parameter, targetHz }) {
  const progress = (json) => self.postMessage({ type: "progress", ...JSON.parse(json) });
  const result = JSON.parse(solveTarget(query, parameter, targetHz, progress));
  self.postMessage({ type: "solved", result });
}

self.onmessage = async (event) => {
  const m = event.data;
  try {
    ready ??= init(m.module ? { module_or_path: m.module } : undefined);
    await ready;
    if (m.type === "crossings") crossings(m);
    else if (m.type === "solve") solve(m);
  } catch (err) {
    failed(err);
  }
};
