// Web Worker of the design tools (www/js/design.js, www/js/pins.js, run by www/js/jobs.js),
// with its own instance of the page's compiled wasm module; one job kind per task:
// - JOB.CROSSINGS {query, changes}: refines the full model's sign changes into its own
//   inversion frequencies (CrossingRefiner); answers `outcomes` (all refined so far);
// - JOB.TARGET {query, parameter, targetHz}: solves one parameter for a target first
//   crossing (solveTarget); answers `progress` {phase, evaluations}, then `result`;
// - JOB.SENSITIVITIES {query}: the sensitivities table (sensitivities); answers `progress`
//   {done, total}, then `result`;
// - JOB.OPTIMIZE {query, request}: the fastest design (optimize); answers `progress`
//   (OptimizeProgress) after every design tried, then `result`;
// - JOB.PINS {jobs: [{id, query, points}]}: the curves of pinned designs read from a link
//   (a SweepWorker over every index of each pin's grid); answers `pin-points`, then `done`.
// A bad input or a trap answers `failed` (fatal for a trap: the worker stops). Each task
// has its own worker; the page terminates it when it is stale. Messages: www/js/protocol.js.
import { jobWorker } from "./worker-jobs.js";
import { JOB, done, outcomes, pinPoints, progress, result } from "./js/protocol.js";

/** Records a pin's curve sends at a time (the page draws it as it grows). */
const PIN_BATCH = 32;

const jobs = jobWorker(solve);
/** The glue, the latest job and the loop's state (worker-jobs.js). */
const worker = jobs.worker;

/** @param {number} generation @param {{query: string, changes: Float64Array}} inputs */
function crossings(generation, { query, changes }) {
  const refiner = new worker.glue.CrossingRefiner(query, changes);
  const total = refiner.total();
  const all = [];
  try {
    for (let count = 0, r = refiner.next(); r !== undefined; r = refiner.next()) {
      count += 1;
      all.push(...r);
      self.postMessage(outcomes(generation, Float64Array.from(all), count, total));
    }
    if (total === 0) self.postMessage(outcomes(generation, new Float64Array(0), 0, total));
  } finally {
    try {
      refiner.free();
    } catch {
      // the instance trapped: nothing to free
    }
  }
}

/** @param {number} generation @param {{query: string, parameter: string, targetHz: number}} inputs */
function target(generation, { query, parameter, targetHz }) {
  const report = (json) => self.postMessage(progress(generation, JSON.parse(json)));
  self.postMessage(result(generation, JSON.parse(worker.glue.solveTarget(query, parameter, targetHz, report))));
}

/** @param {number} generation @param {{query: string, request: string}} inputs */
function fastest(generation, { query, request }) {
  const report = (json) => self.postMessage(progress(generation, JSON.parse(json)));
  self.postMessage(result(generation, JSON.parse(worker.glue.optimize(query, request, report))));
}

/** @param {number} generation @param {{query: string}} inputs */
function sensitivityTable(generation, { query }) {
  const report = (json) => self.postMessage(progress(generation, JSON.parse(json)));
  self.postMessage(result(generation, JSON.parse(worker.glue.sensitivities(query, report))));
}

/**
 * Each pin's curve in turn: one share over every index of its grid, sent in batches.
 * @param {number} generation
 * @param {{jobs: {id: number, query: string, points: number}[]}} inputs
 */
function pinCurves(generation, { jobs: pins }) {
  for (const { id, query, points } of pins) {
    const share = new worker.glue.SweepWorker(query, Uint32Array.from({ length: points }, (_, i) => i));
    try {
      let batch = [];
      for (let r = share.solveNext(); r !== undefined; r = share.solveNext()) {
        batch.push(...r);
        const remaining = share.remaining();
        if (batch.length >= PIN_BATCH * r.length || remaining === 0) {
          self.postMessage(pinPoints(generation, id, Float64Array.from(batch), remaining));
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
  self.postMessage(done(generation));
}

/** @param {import("./js/protocol.js").JobMessage} job */
function solve({ kind, generation, inputs }) {
  try {
    if (kind === JOB.CROSSINGS) crossings(generation, inputs);
    else if (kind === JOB.TARGET) target(generation, inputs);
    else if (kind === JOB.SENSITIVITIES) sensitivityTable(generation, inputs);
    else if (kind === JOB.OPTIMIZE) fastest(generation, inputs);
    else if (kind === JOB.PINS) pinCurves(generation, inputs);
  } catch (err) {
    jobs.postFailure(generation, err);
  }
}

jobs.serve();
