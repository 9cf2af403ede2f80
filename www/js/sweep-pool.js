// The full-model curve off the main thread: the job kind JOB.SWEEP on a Pool of module Web
// Workers (www/js/jobs.js; one per core but one, at least one), each with its own instance
// of the page's compiled wasm module. This module deals out the shares and takes the
// records; jobs.js owns the workers, their replacement and the standby.
//
// A new curve (the Explorer's `fullCurveId()` changed: bot, held amplitude, chart range, or
// the chart's axis `x`, which the job's query carries) is a new job with a new generation
// number; against another parameter than f the grid is that parameter's values. Its
// missing grid points are dealt out interleaved (worker i of N takes points i, i+N, ...:
// the costly resonance band is shared, not left to one worker); each worker continues
// along its own points. Results arrive as small Float64Array records with their grid
// indices, are dropped if their generation is old (jobs.js), and are handed to the
// Explorer once per animation frame (`flushFullPoints`, called by the frame loop), and at
// once when they complete the curve (`onCurveComplete`). A worker that traps is replaced
// by a fresh one given its unfinished points again (one that traps in its retry or hopping
// pass: what it left undone there, as a `redo` of its share). After its contact points a
// worker runs its retry pass and its hopping pass (SWEEP_PASSES in jobs.js); while it is in
// them (such a point is not interrupted) a new job goes to the pool's standby worker and
// the busy one is stopped. The standby is made STANDBY_DELAY_MS after a curve completes
// (not while one computes: its instantiation would take CPU from the sweep), so it is
// ready when the next input comes. If no worker can be made (or they keep failing), the
// frame loop computes the curve on the main thread instead (`sweepOnMainThread`).
import { $, state } from "./state.js";
import { JOB, MSG, panic } from "./protocol.js";
import { Pool, SLOW_PASS_DELAY_MS } from "./jobs.js";

/** Replacements allowed within FAILURE_WINDOW_MS before the pool gives up for good. */
const MAX_FAILURES = 4;
const FAILURE_WINDOW_MS = 10000;

/**
 * Delay (ms) from a curve's completion to making the standby worker: after the completed
 * chart's drawing, so that the instantiation (tens of ms of CPU) competes with neither the
 * sweep nor that drawing.
 */
const STANDBY_DELAY_MS = 150;

/**
 * @typedef {import("./jobs.js").Slot} Slot
 * @typedef {import("./protocol.js").FromWorker} FromWorker
 */

/** The sweep's state, private to this module. */
const sweep = {
  /** The worker pool (jobs.js), made by `prepareSweepPool`. @type {Pool | null} */
  pool: null,
  /** False once workers could not be made: the curve is computed on the main thread. */
  usable: false,
  /**
   * Per slot (by index): the grid indices of its share not yet received (`assigned`) and
   * its whole share (`share`, for the redo of a worker that trapped in a slow pass).
   * @type {{assigned: Set<number>, share: number[]}[]}
   */
  shares: [],
  /** The current job: {curveId, query}, or null. @type {{curveId: string, query: string} | null} */
  job: null,
  /** The Explorer handle the current job's results go to (a restart makes a new one). */
  explorer: null,
  /** Float64Array record batches of the current generation, for the next frame. @type {Float64Array[]} */
  pending: [],
  /** Called when the last point of the current job has been received. */
  onComplete: () => {},
  /** Counters for the tests (`?debug=1`), beside the pool's own. */
  stats: { sweepsStarted: 0, staleDropped: 0, retriesResumed: 0, hoppingResumed: 0 },
};

/** Workers in the pool: one per core but one (the page keeps one), at least one. */
export function poolSize() {
  return Math.max(1, (navigator.hardwareConcurrency || 1) - 1);
}

/**
 * Make the pool's workers now, before the wasm module is compiled, so that their scripts
 * and the glue load meanwhile (each is told to import the glue at once; jobs.js hands
 * them the module once it is compiled). If a worker cannot be made, the pool stays unused
 * and the main thread sweeps.
 */
export function prepareSweepPool() {
  sweep.usable = true;
  sweep.pool = new Pool(JOB.SWEEP, {
    size: poolSize(),
    maxFailures: MAX_FAILURES,
    failureWindowMs: FAILURE_WINDOW_MS,
    standby: true,
    onMessage: receive,
    onStale: (m) => {
      if (m.type === MSG.POINTS) sweep.stats.staleDropped += m.records.length;
    },
    onReplaced: refill,
    onExhausted: giveUp,
  });
  sweep.shares = Array.from({ length: poolSize() }, () => ({ assigned: new Set(), share: [] }));
  if (!sweep.pool.fill()) giveUp();
}

/** The pool cannot be used: stop every worker; the frame loop sweeps on the main thread. */
function giveUp() {
  sweep.usable = false;
  sweep.pool?.clear();
}

/**
 * An answer of the current generation from `slot`'s worker.
 * @param {Slot} slot
 * @param {FromWorker} m
 */
function receive(slot, m) {
  if (m.type === MSG.POINTS) {
    const { assigned } = sweep.shares[slot.index];
    for (const index of m.indices) assigned.delete(index);
    sweep.pending.push(m.records);
    if (sweep.shares.every((s) => s.assigned.size === 0)) {
      sweep.pool.standbyAfter(STANDBY_DELAY_MS);
      sweep.onComplete();
    }
  } else if (m.type === MSG.FAILED) {
    // The worker refused the share (it should not): the main thread computes the rest.
    giveUp();
  }
}

/**
 * `slot` has a fresh worker (the last one trapped or could not start): give it its
 * unfinished points, or, when it trapped in the current curve's retry or hopping pass,
 * what it left undone there.
 * @param {Slot} slot
 * @param {boolean} wasInSlowPass
 */
function refill(slot, wasInSlowPass) {
  const { assigned } = sweep.shares[slot.index];
  if (sweep.job !== null && assigned.size > 0) postShare(slot, [...assigned].sort((a, b) => a - b));
  else if (sweep.job !== null && wasInSlowPass) postSlowPasses(slot);
}

/**
 * Give `slot`'s new worker what the worker that trapped in its retry or hopping pass left
 * undone (the Explorer's, after the records received so far): the points of its share
 * whose retry record has not arrived, and its contact-lost points whose hopping record has
 * not, with their records; the same share, without its contact pass.
 * @param {Slot} slot
 */
function postSlowPasses(slot) {
  flushFullPoints();
  if (sweep.explorer !== state.explorer) return;
  const share = new Set(sweep.shares[slot.index].share);
  const retries = Array.from(sweep.explorer.fullCurveRetryWaiting()).filter((i) => share.has(i));
  const hopping = Array.from(sweep.explorer.fullCurveHoppingWaiting()).filter((i) => share.has(i));
  if (retries.length + hopping.length === 0) return;
  sweep.stats.retriesResumed += retries.length;
  sweep.stats.hoppingResumed += hopping.length;
  const redo = { retries: Uint32Array.from(retries), records: sweep.explorer.fullCurveRecordsAt(Uint32Array.from(hopping)) };
  sweep.pool.post(slot, sweepInputs(sweep.shares[slot.index].share, redo));
}

/**
 * The inputs of a sweep job (www/sweep-worker.js): the curve's query, the grid indices of
 * the share, the redo of a trapped worker's slow passes (or null), the quiet delay.
 * @param {number[]} indices
 * @param {{retries: Uint32Array, records: Float64Array} | null} redo
 */
function sweepInputs(indices, redo = null) {
  return { query: sweep.job.query, indices, redo, slowPassDelayMs: SLOW_PASS_DELAY_MS };
}

/** Post the grid points `indices` to `slot`, all of them not received yet. @param {Slot} slot @param {number[]} indices */
function postShare(slot, indices) {
  sweep.shares[slot.index].assigned = new Set(indices);
  sweep.pool.post(slot, sweepInputs(indices));
}

/**
 * `callback` runs when the last point of the current curve has arrived (from the worker's
 * message, so that the complete curve is drawn without waiting for the next frame).
 * @param {() => void} callback
 */
export function onCurveComplete(callback) {
  sweep.onComplete = callback;
}

/** True when the curve must be computed on the main thread (no usable pool). */
export function sweepOnMainThread() {
  return !sweep.usable;
}

/**
 * After any change of settings: a new full-model curve (another id, or a new Explorer after
 * a restart) starts a new job; the same curve keeps what it has (no new sweep, the chart
 * keeps its state). Either way the change is noted (`state.mainCurve.changedAt`): the
 * secondary work waits for it. Returns true when a new job started.
 */
export function scheduleFullCurve() {
  const explorer = state.explorer;
  const curveId = explorer.fullCurveId();
  const now = performance.now();
  state.mainCurve.changedAt = now;
  if (sweep.job !== null && sweep.job.curveId === curveId && sweep.explorer === explorer) return false;
  sweep.pool?.nextGeneration();
  sweep.pending = [];
  sweep.explorer = explorer;
  sweep.job = { curveId, query: explorer.query() };
  sweep.stats.sweepsStarted += 1;
  state.fullCurveDone = explorer.isComplete();
  state.mainCurve.completedAt = state.fullCurveDone ? now : null;
  $("chart").dataset.state = state.fullCurveDone ? "ready" : "computing";
  if (!state.fullCurveDone) $("chart-status").textContent = "computing the full model… 0%";
  if (!sweep.usable || state.fullCurveDone) {
    for (const s of sweep.shares) s.assigned = new Set();
    for (const slot of sweep.pool?.slots ?? []) {
      slot.deferred = false;
      slot.job = null;
    }
    return true;
  }
  const missing = Array.from(explorer.fullCurveMissing());
  const slots = sweep.pool.slots;
  const n = slots.length;
  slots.forEach((slot, i) => {
    const indices = missing.filter((_, j) => j % n === i);
    sweep.shares[i].share = indices;
    if (slot.handle !== null) postShare(slot, indices);
    else sweep.shares[i].assigned = new Set(indices);
  });
  return true;
}

/**
 * Hand the results received since the last frame to the Explorer (one call per frame).
 * Returns true when points were added. A refused batch (it cannot be of another curve: the
 * generation is checked first) is dropped and counted.
 */
export function flushFullPoints() {
  if (sweep.pending.length === 0 || sweep.explorer !== state.explorer) return false;
  const batches = sweep.pending;
  sweep.pending = [];
  const total = batches.reduce((n, b) => n + b.length, 0);
  const all = new Float64Array(total);
  let at = 0;
  for (const b of batches) {
    all.set(b, at);
    at += b.length;
  }
  try {
    state.explorer.pushFullPoints(all);
  } catch (err) {
    if (typeof err !== "string") throw err;
    sweep.stats.staleDropped += total;
    return false;
  }
  return true;
}

/** For a test: make worker `i` trap (a Rust panic) before its next point. */
export function trapSweepWorker(i = 0) {
  sweep.pool?.slots[i]?.handle?.post(panic());
}

/**
 * The pool's counters and size, for `window.bristlebotDebug`; `slowPass`: a worker is in
 * the current curve's retry or hopping pass (which starts SLOW_PASS_DELAY_MS after its
 * contact pass, see sweep-worker.js), `slowPassSlots` which ones, `slowPassLeft` how many
 * points each still has to do.
 */
export function sweepStats() {
  const pool = sweep.pool;
  return {
    ...sweep.stats,
    ...(pool?.stats ?? { workersStarted: 0, workersReplaced: 0, workersRecycled: 0, standbysStarted: 0 }),
    poolSize: sweep.usable ? pool.slots.length : 0,
    usable: sweep.usable,
    generation: pool?.generation ?? 0,
    standbyReady: pool?.standby?.ready ?? false,
    slowPass: pool?.inSlowPass() ?? false,
    slowPassSlots: pool?.slowPassSlots() ?? [],
    slowPassLeft: slowPassLeft(),
  };
}

/**
 * For each worker in the current curve's slow pass, the retry and hopping points of its
 * share still waiting (after the records received so far): {slot, left}.
 * @returns {{slot: number, left: number}[]}
 */
function slowPassLeft() {
  const pool = sweep.pool;
  if (pool === null || sweep.job === null || sweep.explorer !== state.explorer) return [];
  const waiting = [...sweep.explorer.fullCurveRetryWaiting(), ...sweep.explorer.fullCurveHoppingWaiting()];
  return pool.slowPassSlots().map((slot) => {
    const share = new Set(sweep.shares[slot].share);
    return { slot, left: waiting.filter((i) => share.has(i)).length };
  });
}
