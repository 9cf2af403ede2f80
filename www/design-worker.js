// Web Worker of the design tools (www/js/design.js, www/js/pins.js), with its own instance
// of the page's compiled wasm module: refines the full model's sign changes into its own
// inversion frequencies (CrossingRefiner), solves one parameter for a target first
// crossing (solveTarget), computes the sensitivities table (sensitivities), or the curves
// of pinned designs read from a link (a SweepWorker over every index of each pin's grid).
// Each task has its own worker; the page terminates it when it is stale.
//
// Messages in:  {type: "crossings", module, query, changes: Float64Array}
//               {type: "solve", module, query, parameter, targetHz}
//               {type: "sensitivities", module, query}
//               {type: "pins", module, jobs: [{id, query, points}]}
// Messages out: {type: "outcomes", records: Float64Array, done, total}   (crossings)
//               {type: "progress", phase, evaluations}                    (solve)
//               {type: "solved", result}   result: solveTarget's JSON, parsed
//               {type: "sensitivity-progress", done, total}               (sensitivities)
//               {type: "sensitivities", result}   result: the table's JSON, parsed
//               {type: "pin-points", id, records: Float64Array, remaining}   (pins)
//               {type: "pins-done"}
//               {type: "failed", error, fatal}   a bad input, or a trap (fatal: the worker stops)
import init, { CrossingRefiner, SweepWorker, sensitivities, solveTarget } from "./pkg/bristlebot.js";

/** Records a pin's curve sends at a time (the page draws it as it grows). */
const PIN_BATCH = 32;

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

function sensitivityTable({ query }) {
  const progress = (json) => self.postMessage({ type: "sensitivity-progress", ...JSON.parse(json) });
  const result = JSON.parse(sensitivities(query, progress));
  self.postMessage({ type: "sensitivities", result });
}

/** Each pin's curve in turn: one share over every index of its grid, sent in batches. */
function pinCurves({ jobs }) {
  for (const { id, query, points } of jobs) {
    const share = new SweepWorker(query, Uint32Array.from({ length: points }, (_, i) => i));
    try {
      let batch = [];
      for (let r = share.solveNext(); r !== undefined; r = share.solveNext()) {
        batch.push(...r);
        const remaining = share.remaining();
        if (batch.length >= PIN_BATCH * r.length || remaining === 0) {
          self.postMessage({ type: "pin-points", id, records: Float64Array.from(batch), remaining });
          batch = [];
        }
      }
    } finally {
      try {
        share.free();
      } catch {
        // the instance trapped: nothing to free
      }
    }
  }
  self.postMessage({ type: "pins-done" });
}

self.onmessage = async (event) => {
  const m = event.data;
  try {
    ready ??= init(m.module ? { module_or_path: m.module } : undefined);
    await ready;
    if (m.type === "crossings") crossings(m);
    else if (m.type === "solve") solve(m);
    else if (m.type === "sensitivities") sensitivityTable(m);
    else if (m.type === "pins") pinCurves(m);
  } catch (err) {
    failed(err);
  }
};
