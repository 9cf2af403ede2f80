// The full-model curve off the main thread: a pool of module Web Workers (one per core but
// one, at least one), each with its own instance of the page's compiled wasm module.
//
// A new curve (the Explorer's `fullCurveId()` changed: bot, held amplitude, chart range, or
// the chart's axis `x`, which the job's query carries) is a new job with a new generation
// number; against another parameter than f the grid is that parameter's values. Its missing grid points are dealt out
// interleaved (worker i of N takes points i, i+N, ...: the costly resonance band is shared,
// not left to one worker); each worker continues along its own points. Results arrive as
// small Float64Array records, are dropped if their generation is old, and are handed to
// the Explorer once per animation frame (`flushFullPoints`, called by the frame loop), and
// at once when they complete the curve (`onCurveComplete`). A
// worker that traps is replaced by a fresh one and given its unfinished points again (one
// that traps in its retry pass: the retries it left undone, as a retry-only job). After
// its contact points a worker runs its retry pass (the points it left not converged, solved
// as the CLI solves them) and its hopping pass; while it is in them (such a point is not
// interrupted) a new job goes to a standby worker, instantiated and waiting, and the busy
// one is stopped (a job that comes while the standby is still being instantiated waits for
// it). The standby is made STANDBY_DELAY_MS after a curve completes (not while one
// computes: its instantiation would take CPU from the sweep), so it is ready when the next
// input comes. If
// no worker can be made (or they keep failing), the frame loop computes the curve on the
// main thread instead (`sweepOnMainThread`).
import { $, state } from "./state.js";

/** Replacements allowed within FAILURE_WINDOW_MS before the pool gives up for good. */
const MAX_FAILURES = 4;
const FAILURE_WINDOW_MS = 10000;

/**
 * Delay (ms) from a curve's completion to making the standby worker: after the completed
 * chart's drawing, so that the instantiation (tens of ms of CPU) competes with neither the
 * sweep nor that drawing.
 */
const STANDBY_DELAY_MS = 150;

/** The pool, private to this module. */
const pool = {
  /** The compiled WebAssembly.Module and the glue URL the workers instantiate. */
  module: null,
  glueUrl: "",
  /** The worker slots: {worker, assigned: Set of grid indices not yet received}. */
  slots: [],
  /** False once workers could not be made: the curve is computed on the main thread. */
  usable: false,
  /** Times (ms) of recent worker failures. */
  failures: [],
  /** The current job's generation; results of any other generation are dropped. */
  generation: 0,
  /** The current job: {curveId, query}, or null. */
  job: null,
  /** The Explorer handle the current job's results go to (a restart makes a new one). */
  explorer: null,
  /** Float64Array record batches of the current generation, for the next frame. */
  pending: [],
  /** Called when the last point of the current job has been received. */
  onComplete: () => {},
  /** A sweep worker instantiated and waiting, `{worker, ready}`, or null (`prepareStandby`). */
  standby: null,
  /** The timer that makes the standby after a curve completed, or null. */
  standbyTimer: null,
  /** Counters for the tests (`?debug=1`). */
  stats: { sweepsStarted: 0, staleDropped: 0, workersStarted: 0, workersReplaced: 0, workersRecycled: 0, standbysStarted: 0, retriesResumed: 0, hoppingResumed: 0 },
};

/** Workers in the pool: one per core but one (the page keeps one), at least one. */
export function poolSize() {
  return Math.max(1, (navigator.hardwareConcurrency || 1) - 1);
}

/**
 * Make the pool's workers now, before the wasm module is compiled, so that their scripts
 * and the glue at `glueUrl` (absolute) load meanwhile (each is told to import the glue at
 * once); `startSweepPool` hands them the module. If a worker cannot be made, the pool
 * stays unused and the main thread sweeps.
 */
export function prepareSweepPool(glueUrl) {
  pool.glueUrl = glueUrl;
  pool.usable = true;
  for (let i = 0; i < poolSize(); i++) {
    const slot = { worker: null, assigned: new Set(), share: [], slowPassGeneration: null, deferred: false };
    pool.slots.push(slot);
    if (!spawn(slot)) {
      giveUp();
      return;
    }
  }
}

/**
 * Hand the compiled wasm `module` to the pool's workers (made by `prepareSweepPool`): each
 * instantiates it at once. Called as soon as the module is compiled, before the page's own
 * instance exists.
 */
export function startSweepPool(module) {
  pool.module = module;
  for (const slot of pool.slots) slot.worker?.postMessage({ type: "init", module, glueUrl: pool.glueUrl });
}

/**
 * A new worker in `slot`: it imports the glue at once and, once the module is compiled,
 * gets it; false if no worker can be made.
 */
function spawn(slot) {
  const worker = newSweepWorker();
  if (worker === null) return false;
  attach(slot, worker);
  return true;
}

/** A new sweep worker, told to preload the glue or given the module; null if none can be made. */
function newSweepWorker() {
  let worker;
  try {
    worker = new Worker(new URL("../sweep-worker.js", import.meta.url), { type: "module" });
  } catch {
    return null;
  }
  if (pool.module === null) worker.postMessage({ type: "preload", glueUrl: pool.glueUrl });
  else worker.postMessage({ type: "init", module: pool.module, glueUrl: pool.glueUrl });
  pool.stats.workersStarted += 1;
  return worker;
}

/** Make `worker` the worker of `slot`: its messages and errors are the slot's from now on. */
function attach(slot, worker) {
  slot.worker = worker;
  slot.slowPassGeneration = null;
  slot.deferred = false;
  worker.onmessage = (e) => receive(slot, worker, e.data);
  worker.onerror = (e) => {
    e.preventDefault?.();
    failed(slot, worker);
  };
}

/**
 * A worker instantiated and waiting: when a new curve is asked for while a worker is in its
 * retry or hopping pass (one point takes 50 ms to seconds and is not interrupted), the curve
 * starts on it at once instead of waiting for that point, and the busy one is stopped. One
 * at most; made after a curve completes (`standbyAfterCompletion`), or when such a pass
 * starts if there is none.
 */
function prepareStandby() {
  if (pool.standby !== null || pool.module === null) return;
  const worker = newSweepWorker();
  if (worker === null) return;
  pool.stats.standbysStarted += 1;
  const standby = { worker, ready: false };
  worker.onmessage = (e) => {
    if (e.data.type !== "ready") return;
    standby.ready = true;
    postDeferred();
  };
  worker.onerror = (e) => {
    e.preventDefault?.();
    worker.terminate();
    if (pool.standby === standby) pool.standby = null;
    postDeferred();
  };
  pool.standby = standby;
}

/** Whether `slot`'s worker is busy with an older curve's retry or hopping point. */
function busyWithOlderCurve(slot) {
  return slot.slowPassGeneration !== null && slot.slowPassGeneration !== pool.generation;
}

/** Post the jobs that waited for the standby worker (ready now, or gone). */
function postDeferred() {
  for (const slot of pool.slots) {
    if (!slot.deferred) continue;
    slot.deferred = false;
    if (pool.job !== null && slot.worker !== null) post(slot, [...slot.assigned].sort((a, b) => a - b));
  }
}

/**
 * The standby worker in place of `slot`'s, if that one is still busy with an older
 * curve's retry or hopping point and the standby is ready; true if it was swapped in.
 */
function takeStandby(slot) {
  const standby = pool.standby;
  if (!busyWithOlderCurve(slot) || standby === null || !standby.ready) return false;
  slot.worker?.terminate();
  pool.standby = null;
  attach(slot, standby.worker);
  pool.stats.workersRecycled += 1;
  // The next standby is made once this curve completes (`standbyAfterCompletion`).
  return true;
}

/**
 * A curve completed: make the standby worker STANDBY_DELAY_MS later if there is none by
 * then, so that the next input that finds a worker in its retry or hopping pass finds it ready.
 */
function standbyAfterCompletion() {
  if (pool.standby !== null || pool.standbyTimer !== null) return;
  pool.standbyTimer = setTimeout(() => {
    pool.standbyTimer = null;
    if (pool.usable) prepareStandby();
  }, STANDBY_DELAY_MS);
}

/** The pool cannot be used: stop every worker; the frame loop sweeps on the main thread. */
function giveUp() {
  pool.usable = false;
  for (const slot of pool.slots) slot.worker?.terminate();
  pool.slots = [];
  pool.standby?.worker.terminate();
  pool.standby = null;
}

function receive(slot, worker, m) {
  if (slot.worker !== worker) return; // a replaced worker's last words
  if (m.type === "init-failed") {
    failed(slot, worker);
    return;
  }
  // Whether the worker is in its retry or hopping pass (of any job): one such point takes
  // 50 ms to seconds and is not interrupted, so a standby worker is made meanwhile and a new
  // job goes to it (`takeStandby`).
  if (m.type === "slow-pass") {
    slot.slowPassGeneration = m.generation;
    prepareStandby();
  } else if (m.type === "done" && slot.slowPassGeneration === m.generation) {
    slot.slowPassGeneration = null;
    if (slot.deferred) postDeferred(); // it finished before the standby was ready
  }
  if (m.generation !== pool.generation) {
    if (m.type === "points") pool.stats.staleDropped += m.records.length;
    return;
  }
  if (m.type === "points") {
    for (const index of m.indices) slot.assigned.delete(index);
    pool.pending.push(m.records);
    if (pool.slots.every((s) => s.assigned.size === 0)) {
      standbyAfterCompletion();
      pool.onComplete();
    }
  } else if (m.type === "trapped") {
    failed(slot, worker);
  } else if (m.type === "failed") {
    // The worker refused the share (it should not): the main thread computes the rest.
    giveUp();
  }
}

/**
 * A worker trapped or could not start: replace it and give it its unfinished points, or,
 * when it trapped in the current curve's retry pass, the retries it left undone.
 */
function failed(slot, worker) {
  if (slot.worker !== worker) return;
  const inSlowPass = slot.slowPassGeneration === pool.generation;
  worker.terminate();
  slot.worker = null;
  const now = performance.now();
  pool.failures = pool.failures.filter((t) => now - t < FAILURE_WINDOW_MS);
  pool.failures.push(now);
  if (pool.failures.length > MAX_FAILURES || !spawn(slot)) {
    giveUp();
    return;
  }
  pool.stats.workersReplaced += 1;
  if (pool.job !== null && slot.assigned.size > 0) post(slot, [...slot.assigned].sort((a, b) => a - b));
  else if (pool.job !== null && inSlowPass) postSlowPasses(slot);
}

/**
 * Give `slot`'s new worker what the worker that trapped in its retry or hopping pass left
 * undone (the Explorer's, after the records received so far): the points of its share
 * whose retry record has not arrived, and its contact-lost points whose hopping record has
 * not, with their records; the same share, without its contact pass.
 */
function postSlowPasses(slot) {
  flushFullPoints();
  if (pool.explorer !== state.explorer) return;
  const share = new Set(slot.share);
  const retries = Array.from(pool.explorer.fullCurveRetryWaiting()).filter((i) => share.has(i));
  const hopping = Array.from(pool.explorer.fullCurveHoppingWaiting()).filter((i) => share.has(i));
  if (retries.length + hopping.length === 0) return;
  pool.stats.retriesResumed += retries.length;
  pool.stats.hoppingResumed += hopping.length;
  const redo = { retries: Uint32Array.from(retries), records: pool.explorer.fullCurveRecordsAt(Uint32Array.from(hopping)) };
  slot.worker.postMessage({ type: "job", generation: pool.generation, query: pool.job.query, indices: slot.share, redo });
}

function post(slot, indices) {
  slot.assigned = new Set(indices);
  if (!takeStandby(slot) && busyWithOlderCurve(slot) && pool.standby !== null) {
    // The standby is still being instantiated (a few hundred ms): the job goes to it once
    // it is ready, not to the busy worker, which would see it only after its point.
    slot.deferred = true;
    return;
  }
  slot.deferred = false;
  slot.worker.postMessage({ type: "job", generation: pool.generation, query: pool.job.query, indices });
}

/**
 * `callback` runs when the last point of the current curve has arrived (from the worker's
 * message, so that the complete curve is drawn without waiting for the next frame).
 */
export function onCurveComplete(callback) {
  pool.onComplete = callback;
}

/** True when the curve must be computed on the main thread (no usable pool). */
export function sweepOnMainThread() {
  return !pool.usable;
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
  if (pool.job !== null && pool.job.curveId === curveId && pool.explorer === explorer) return false;
  pool.generation += 1;
  pool.pending = [];
  pool.explorer = explorer;
  pool.job = { curveId, query: explorer.query() };
  pool.stats.sweepsStarted += 1;
  state.fullCurveDone = explorer.isComplete();
  state.mainCurve.completedAt = state.fullCurveDone ? now : null;
  $("chart").dataset.state = state.fullCurveDone ? "ready" : "computing";
  if (!state.fullCurveDone) $("chart-status").textContent = "computing the full model… 0%";
  if (!pool.usable || state.fullCurveDone) {
    for (const slot of pool.slots) slot.assigned = new Set();
    return true;
  }
  const missing = Array.from(explorer.fullCurveMissing());
  const n = pool.slots.length;
  pool.slots.forEach((slot, i) => {
    const indices = missing.filter((_, j) => j % n === i);
    slot.share = indices;
    if (slot.worker !== null) post(slot, indices);
    else slot.assigned = new Set(indices);
  });
  return true;
}

/**
 * Hand the results received since the last frame to the Explorer (one call per frame).
 * Returns true when points were added. A refused batch (it cannot be of another curve: the
 * generation is checked first) is dropped and counted.
 */
export function flushFullPoints() {
  if (pool.pending.length === 0 || pool.explorer !== state.explorer) return false;
  const batches = pool.pending;
  pool.pending = [];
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
    pool.stats.staleDropped += total;
    return false;
  }
  return true;
}

/** For a test: make worker `i` trap (a Rust panic) before its next point. */
export function trapSweepWorker(i = 0) {
  pool.slots[i]?.worker?.postMessage({ type: "panic" });
}

/**
 * The pool's counters and size, for `window.bristlebotDebug`; `slowPass`: a worker is in
 * the current curve's retry or hopping pass (which starts SLOW_PASS_DELAY_MS after its
 * contact pass, see sweep-worker.js).
 */
export function sweepStats() {
  const slowPass = pool.slots.some((s) => s.slowPassGeneration === pool.generation);
  return { ...pool.stats, poolSize: pool.usable ? pool.slots.length : 0, usable: pool.usable, generation: pool.generation, standbyReady: pool.standby?.ready ?? false, slowPass };
}
