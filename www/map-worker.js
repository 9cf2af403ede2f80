// Web Worker of the design map's pool (www/js/map.js, run by www/js/jobs.js): solves its
// share of the map, pass by pass (the 8x8 coarse pass, then the rest), with its own
// instance of the page's compiled wasm module, continuing along the rows of its share, and
// posts small Float64Array batches of cell records back.
//
// Messages: www/js/protocol.js (job kind JOB.MAP, inputs {query, mapx, mapy, points,
// worker, workers}: a new map, replacing any other, the old one dropped at once; answers
// `cells`, `done`, `failed`; `pause` and `resume` while the page's main curve computes: the
// job waits at its next yield until resumed, or replaced by a new job).
//
// Cancellation: the worker yields to its event loop at least every YIELD_MS, so a newer
// job posted meanwhile is seen there and the old one is abandoned.

/** Longest run of solving (ms) between two looks at the message queue. */
const YIELD_MS = 8;

/** Passes of a map, in order: 0 the coarse 8x8 cells, 1 the rest. */
const PASSES = [0, 1];

import { jobWorker, yieldToEvents } from "./worker-jobs.js";
import { cells, done } from "./js/protocol.js";

const jobs = jobWorker(solve);
const { worker } = jobs;

/**
 * One pass of `job`: false when a newer job arrived meanwhile (or the pass failed).
 * @param {import("./js/protocol.js").JobMessage} job
 * @param {number} pass
 */
async function solvePass(job, pass) {
  const { generation, inputs: { query, mapx, mapy, points, worker: index, workers } } = job;
  const share = new worker.glue.MapWorker(query, mapx, mapy, points, pass, index, workers);
  try {
    for (;;) {
      const start = performance.now();
      const parts = [];
      let records;
      do {
        records = share.solveSome(1);
        if (records.length > 0) parts.push(records);
      } while (records.length > 0 && performance.now() - start < YIELD_MS);
      post(generation, parts);
      if (records.length === 0) return true;
      await yieldToEvents();
      await jobs.whilePaused();
      if (worker.latest !== null) return false; // a newer job: drop this one
    }
  } finally {
    try {
      share.free();
    } catch {
      // the instance trapped: nothing to free
    }
  }
}

/** @param {import("./js/protocol.js").JobMessage} job */
async function solve(job) {
  try {
    for (const pass of PASSES) {
      if (!(await solvePass(job, pass))) return;
    }
    self.postMessage(done(job.generation));
  } catch (err) {
    jobs.postFailure(job.generation, err);
  }
}

/** Post the records solved since the last post, as one transferred Float64Array. */
function post(generation, parts) {
  const total = parts.reduce((n, p) => n + p.length, 0);
  if (total === 0) return;
  const records = new Float64Array(total);
  let at = 0;
  for (const p of parts) {
    records.set(p, at);
    at += p.length;
  }
  self.postMessage(cells(generation, records), [records.buffer]);
}

jobs.serve();
