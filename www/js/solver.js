// The wasm solver: the compiled module, the current instance and its Explorer handle,
// defined recovery from a failure, and the client of the contact-limit Web Worker.
//
// A Rust panic aborts the wasm call with a WebAssembly.RuntimeError and leaves that
// instance in an undefined state (its stack pointer, borrow flags and allocator were not
// unwound). So after any failure the instance is dropped and a new one is made from the
// module compiled at start: a fresh copy of the wasm-bindgen glue (a new ES module, with
// its own `wasm` binding) instantiates the same WebAssembly.Module with new memory, and a
// new Explorer there resumes from the last valid settings.
//
// Two builds of the solver are served: www/pkg-simd/ (wasm SIMD, 128-bit) and www/pkg/
// (scalar), with one glue. The page picks one at load by feature detection, and the
// workers (sweep pool, contact limit) get the module it compiled.
import { $, page, state, WAITS_TEXT } from "./state.js";
import { prepareSweepPool, sweepStats, trapSweepWorker } from "./sweep-pool.js";
import { JOB, MSG } from "./protocol.js";
import { Lane, mayStart, provideModule } from "./jobs.js";

/**
 * The smallest module using a SIMD instruction (i8x16.splat, i8x16.popcnt): it validates
 * exactly where wasm SIMD is supported.
 */
const SIMD_PROBE = new Uint8Array([
  0, 97, 115, 109, 1, 0, 0, 0, 1, 5, 1, 96, 0, 1, 123, 3, 2, 1, 0, 10, 10, 1, 8, 0, 65, 0, 253, 15, 253, 98, 11,
]);

/** Which build this browser runs: "simd" where wasm SIMD validates, else "scalar". */
export const WASM_BUILD = WebAssembly.validate(SIMD_PROBE) ? "simd" : "scalar";

/**
 * The wasm-bindgen glue and the module it loads, relative to this file. Both builds have
 * the same glue (the build script checks), so there is one, in pkg/.
 */
const GLUE_URL = "../pkg/bristlebot.js";
const WASM_URL = WASM_BUILD === "simd" ? "../pkg-simd/bristlebot_bg.wasm" : "../pkg/bristlebot_bg.wasm";

/** More than this many failures within RESTART_WINDOW_MS: stop restarting, ask to reload. */
const MAX_RESTARTS = 3;
const RESTART_WINDOW_MS = 5000;

/** The solver's lifecycle, private to this module. */
const solver = {
  /** The WebAssembly.Module, compiled once at start and instantiated again on a restart. */
  compiled: null,
  /** The glue module (namespace) of the current instance, or null when there is none. */
  glue: null,
  /** The current instance's exports (its `memory`), or null when there is none. */
  exports: null,
  /** How many instances have been made (1 for the first); names each glue copy. */
  instanceCount: 0,
  /** Times (ms) of the recent failures, for the restart backoff. */
  failureTimes: [],
  /** The restart in progress (a promise), or null. */
  restart: null,
  /** True once the page has stopped restarting and asked for a reload. */
  gaveUp: false,
  /** Called after a restart, with the new Explorer in `state.explorer`. */
  onRestart: () => {},
};

/** Show `text` in `#error-banner` (an empty text hides it). */
export function showBanner(text) {
  const el = $("error-banner");
  el.textContent = text;
  el.hidden = !text;
}

/** Fetch and compile the solver's WebAssembly.Module (once, at start). */
async function compileModule() {
  const url = new URL(WASM_URL, import.meta.url);
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${response.status} ${response.statusText} for ${url.pathname}`);
  try {
    return await WebAssembly.compileStreaming(response.clone());
  } catch {
    // A server that does not send application/wasm: compile from the bytes instead.
    return WebAssembly.compile(await response.arrayBuffer());
  }
}

/** A new copy of the wasm-bindgen glue, for the next instance. */
function importGlue() {
  solver.instanceCount += 1;
  const n = solver.instanceCount;
  // Each distinct URL is a separate module with its own `wasm` binding; the first is the
  // plain URL, which the service worker caches (it ignores the query of the others).
  return import(n === 1 ? GLUE_URL : `${GLUE_URL}?instance=${n}`);
}

/** A new instance of the compiled module, with a new memory, and an Explorer in it. */
async function instantiate(glueModule = importGlue()) {
  const glue = await glueModule;
  const exports = await glue.default({ module_or_path: solver.compiled });
  solver.glue = glue;
  solver.exports = exports;
  return new glue.Explorer();
}

/**
 * Compile the solver and make the first Explorer (in `state.explorer`). `onRestart` runs
 * after each restart, when `state.explorer` is the new handle with the last valid settings.
 * The sweep pool's workers are made first and get the module as soon as it is compiled, so
 * that their start overlaps the compilation and the page's own instantiation.
 */
export async function startSolver(onRestart) {
  solver.onRestart = onRestart;
  prepareSweepPool();
  const glue = importGlue();
  glue.catch(() => {}); // a failure is thrown where it is awaited, not reported twice
  solver.compiled = await compileModule();
  provideModule(solver.compiled);
  state.explorer = await instantiate(glue);
  state.registry = JSON.parse(solver.glue.parameterSpecs());
}

/** The WebAssembly.Module compiled at start (the build chosen), for workers; null before. */
export function compiledModule() {
  return solver.compiled;
}

/** The panic message kept by the instance that failed, or null (read before dropping it). */
function panicMessage(err) {
  if (!(err instanceof WebAssembly.RuntimeError) || solver.glue === null) return null;
  try {
    return solver.glue.lastPanic()?.replace(/\s+/g, " ") ?? null;
  } catch {
    return null;
  }
}

/** Forget the current instance; nothing calls into it again, not even the glue's finalizer. */
function dropInstance() {
  const old = state.explorer;
  state.explorer = null;
  solver.glue = null;
  solver.exports = null;
  // Unregisters the handle from the old glue's FinalizationRegistry without a wasm call.
  if (old !== null && typeof old.__destroy_into_raw === "function") old.__destroy_into_raw();
}

/**
 * A failure that is not a validation message: a Rust panic (a WebAssembly.RuntimeError) or
 * a JS error thrown across a wasm call. Show the banner, drop the instance, start a new one
 * with the last valid settings, carry on. Returns a promise that settles once the restart
 * is over (the failures of an instance being replaced are part of the same restart).
 */
export function recover(err) {
  if (solver.restart !== null) return solver.restart;
  if (solver.gaveUp) return Promise.resolve();
  const now = performance.now();
  solver.failureTimes = solver.failureTimes.filter((t) => now - t < RESTART_WINDOW_MS);
  solver.failureTimes.push(now);
  const panic = panicMessage(err);
  dropInstance();
  if (solver.failureTimes.length > MAX_RESTARTS) {
    giveUp(`The solver keeps failing (${err}); please reload the page.`);
    return Promise.resolve();
  }
  const what = panic ? `the solver stopped with an internal error (${panic})` : `something went wrong (${err})`;
  showBanner(`Sorry: ${what}. It is being restarted with your last valid settings…`);
  solver.restart = restart(what);
  return solver.restart;
}

/** Stop for good (the page keeps what it shows): say so in the banner and the chart status. */
function giveUp(text) {
  solver.gaveUp = true;
  showBanner(text);
  $("chart-status").textContent = "the solver has stopped: please reload the page";
}

async function restart(what) {
  let explorer;
  try {
    explorer = await instantiate();
    explorer.loadQuery(state.lastGoodQuery);
  } catch (again) {
    solver.restart = null;
    state.explorer = explorer ?? null; // so that dropInstance forgets it too
    dropInstance();
    giveUp(`The solver could not be restarted (${again}); please reload the page.`);
    return;
  }
  state.explorer = explorer;
  solver.restart = null;
  showBanner(`Sorry: ${what}. It has been restarted with your last valid settings; the rest of the page keeps working.`);
  // A failure right away (e.g. the same panic again) counts towards the backoff.
  await guarded(solver.onRestart)();
}

/** Validation errors from Rust arrive as strings; anything else is a failure. */
export function isValidationError(err) {
  return typeof err === "string";
}

/**
 * Wrap an event handler that uses the solver: a validation error goes to
 * `onValidationError` (the banner by default), any other failure restarts the solver.
 * While there is no solver (a restart is running, or the page gave up) the event is
 * ignored; a restart puts the controls back to the settings it resumes from.
 */
export function guarded(handler, onValidationError = showBanner) {
  return (...args) => {
    if (state.explorer === null) return undefined;
    try {
      return handler(...args);
    } catch (err) {
      if (isValidationError(err)) return onValidationError(err);
      return recover(err);
    }
  };
}

/**
 * The hooks `?debug=1` exposes as `window.bristlebotDebug`: the Explorer handle, the
 * current instance's memory and its number, a deliberate panic through the same
 * recovery the controls use (its promise settles once the solver has been restarted), the
 * build in use, and the sweep pool's counters (`sweepsStarted()`: full-model curves
 * started; `sweepStats()`: pool size, workers started and replaced, stale numbers dropped)
 * and a deliberate trap in sweep worker `i`.
 */
export function debugHooks() {
  return {
    explorer: () => state.explorer,
    wasmBuild: () => WASM_BUILD,
    sweepsStarted: () => sweepStats().sweepsStarted,
    sweepStats,
    trapSweepWorker,
    wasmMemoryBytes: () => solver.exports?.memory.buffer.byteLength ?? 0,
    wasmMemory: () => solver.exports?.memory ?? null,
    instanceNumber: () => solver.instanceCount,
    panic: () => {
      if (solver.glue === null) return recover(new Error("there is no solver to panic"));
      try {
        solver.glue.debugPanic();
        return Promise.resolve();
      } catch (err) {
        return recover(err);
      }
    },
  };
}

// ---- contact limit (worker) ----------------------------------------------------------------

/**
 * A contact-limit sample: [f, eta_max or NaN, limit code]; eta_max NaN where contact holds
 * up to eta = 5, null (and no code) where the search gave no limit (a gap); the code names
 * the boundary at eta_max (1 contact lost, 4 force balance singular: `limit_code`).
 * @typedef {[number, number | null, number | null | undefined]} ContactSample
 */

/** The contact-limit job and its results, private to this module. */
const contact = {
  /** The job kind JOB.CONTACT_LIMIT (jobs.js): a fresh worker per bot; results of older generations are dropped there. */
  lane: new Lane(JOB.CONTACT_LIMIT, (m) => receiveContact(m)),
  /** The bot and chart range the worker's results are for (the query without f, eta, A, units). */
  key: "",
  /** Whether a new curve waits for the main curve (`mayStart`) to be started. */
  waiting: false,
  /** The frequencies of the current curve (from the Explorer), for the status line. */
  total: 0,
  /** The samples from the worker, for the current bot. @type {ContactSample[]} */
  samples: [],
};

/**
 * After a change of settings: keep the contact limits when only f, the amplitude or the
 * units changed (and hand them to the Explorer, which may be new after a restart),
 * otherwise drop them: the curve of the new bot is computed once the main curve is
 * complete (`updateContactLimits`), and the panel says that it waits meanwhile.
 */
export function scheduleContactLimits() {
  const q = new URLSearchParams(state.explorer.query());
  for (const k of ["f", "eta", "A", "units"]) q.delete(k);
  const key = q.toString();
  state.dirty.contactChart = true;
  if (key === contact.key) {
    for (const sample of contact.samples) pushContactSample(state.explorer, sample);
    return;
  }
  contact.key = key;
  contact.samples = [];
  // Results still arriving from the old worker belong to the old bot: drop them now.
  contact.lane.cancel();
  contact.waiting = true;
  $("contact-chart").dataset.state = "computing";
  if (!page.embed) $("contact-status").textContent = WAITS_TEXT;
}

/**
 * Once per animation frame: start the contact-limit curve that waits, once the main curve
 * is complete and settled; pause the running worker while a main curve computes (or the
 * settings move) and let it go on afterwards.
 * @param {number} now
 */
export function updateContactLimits(now) {
  const mayRun = mayStart(JOB.CONTACT_LIMIT, now);
  if (contact.waiting) {
    if (mayRun) guarded(startContactWorker)();
    return;
  }
  if (!contact.lane.running || contact.lane.paused === !mayRun) return;
  contact.lane.pause(!mayRun);
  $("contact-status").textContent = contact.lane.paused ? WAITS_TEXT : progressText();
}

/** "computing 3 of 30…" for the contact curve. */
function progressText() {
  return `computing ${contact.samples.length} of ${contact.total}…`;
}

/**
 * Hand one sample of the contact-limit worker to `explorer`.
 * @param {any} explorer
 * @param {ContactSample} sample
 */
function pushContactSample(explorer, [f, eta, kind]) {
  if (eta === null) explorer.pushContactNotComputed(f);
  else explorer.pushContactLimit(f, eta, kind);
}

function startContactWorker() {
  contact.waiting = false;
  if (page.embed) return;
  // Until the worker runs, a restart after a failure here must schedule it again.
  const key = contact.key;
  contact.key = "";
  const frequencies = JSON.parse(state.explorer.contactFrequencies());
  contact.total = frequencies.length;
  $("contact-status").textContent = progressText();
  $("contact-chart").dataset.state = "computing";
  if (!contact.lane.run({ query: state.explorer.query(), frequencies })) {
    $("contact-status").textContent = `cannot be computed in this browser: ${contact.lane.refused}`;
    $("contact-chart").dataset.state = "unavailable";
    contact.key = key;
    return;
  }
  contact.key = key;
}

/** An answer of the current contact-limit job. @param {import("./protocol.js").FromWorker} m */
function receiveContact(m) {
  if (m.type === MSG.DONE) {
    // Done: nothing is left to pause or resume.
    contact.lane.stop();
    $("contact-status").textContent = "ready";
    // The chart says "ready" itself once it is drawn complete (charts.js drawPanels).
    state.dirty.contactChart = true;
  } else if (m.type === MSG.FAILED) {
    $("contact-status").textContent = `the background computation failed: ${m.error}`;
    // The worker's own wasm instance failed and the worker stopped (or its script did not
    // load): the next change of settings starts a new worker.
    if (m.fatal) {
      contact.key = "";
      $("contact-chart").dataset.state = "unavailable";
    }
  } else if (m.type === MSG.CONTACT_LIMIT) {
    // No limit at this frequency (point.error: over the search's budget, or a named
    // failure) is a gap, counted as done (eta null); NaN means contact holds up to eta = 5.
    const p = m.point;
    /** @type {ContactSample} */
    const sample = p.error ? [p.f_hz, null, null] : [p.f_hz, p.eta_max === null ? NaN : p.eta_max, p.limit_code ?? undefined];
    contact.samples.push(sample);
    // While the solver restarts there is no Explorer; the restart hands it the samples.
    if (state.explorer) pushContactSample(state.explorer, sample);
    if (!contact.lane.paused) $("contact-status").textContent = progressText();
    state.dirty.contactChart = true;
  }
}
