// The wire protocol between the page and its Web Workers: every message either side posts,
// as a JSDoc type, a type name (MSG) and a constructor. The page (www/js/jobs.js and the
// panels) and every worker script import this module; nothing else spells a message.
//
// A job is (kind, generation, inputs): the page posts `job(kind, generation, inputs)`, the
// worker answers with messages of that generation (results of its kind, then `done`, or a
// `failed`). A newer job, a `cancel` or a `pause` reach a running job at its next yield.
// Every failure has one shape, `failed(generation, error, fatal)`: `error` is a readable
// sentence, `fatal` says the worker's wasm instance cannot go on (a trap: a Rust panic, or
// an instance that could not be made) and the worker has closed itself.
//
// The records inside (Float64Array) are encoded and decoded by the wasm side only; the
// page hands them on whole (the sweep's grid indices come beside them, from
// `sweepRecordIndices`).

/** Every message type. */
export const MSG = Object.freeze({
  // page -> worker
  PRELOAD: "preload",
  INIT: "init",
  JOB: "job",
  CANCEL: "cancel",
  PAUSE: "pause",
  RESUME: "resume",
  PANIC: "panic",
  // worker -> page
  READY: "ready",
  FAILED: "failed",
  DONE: "done",
  POINTS: "points",
  SLOW_PASS: "slow-pass",
  CELLS: "cells",
  CONTACT_LIMIT: "contact-limit",
  BRANCHES: "branches",
  POINT: "point",
  OUTCOMES: "outcomes",
  PROGRESS: "progress",
  RESULT: "result",
  PIN_POINTS: "pin-points",
});

/**
 * Every kind of job, and the worker script that runs it (relative to www/). The order,
 * priorities and pools of the kinds are in www/js/jobs.js (`KINDS`).
 */
export const JOB = Object.freeze({
  /** The full-model curve's share of grid points: contact pass, then retry and hopping passes. */
  SWEEP: "sweep",
  /** The current point solved again as the CLI's `point` solves it. */
  RETRY: "retry",
  /** The motion the bot hops in at the current point (contact lost there). */
  HYBRID: "hybrid",
  /** The contact-limit curve (largest eta keeping contact) over the chart's frequencies. */
  CONTACT_LIMIT: "contact-limit",
  /** The full model's own inversion frequencies, refined from the curve's sign changes. */
  CROSSINGS: "crossings",
  /** The sensitivities table (+10% of each design parameter). */
  SENSITIVITIES: "sensitivities",
  /** One parameter solved for a target first crossing. */
  TARGET: "target",
  /** The fastest design over one to three parameters (the speed optimiser). */
  OPTIMIZE: "optimize",
  /** The orbit family around folds (branches of the complete curve). */
  BRANCHES: "branches",
  /** A worker's share of the design map's cells. */
  MAP: "map",
  /** The curves of pinned designs read from a link. */
  PINS: "pins",
});

/**
 * @typedef {typeof JOB[keyof typeof JOB]} JobKind
 * @typedef {{type: "preload", glueUrl: string}} PreloadMessage
 * @typedef {{type: "init", module: WebAssembly.Module, glueUrl: string}} InitMessage
 * @typedef {{type: "job", kind: JobKind, generation: number, inputs: any}} JobMessage
 * @typedef {{type: "cancel"} | {type: "pause"} | {type: "resume"} | {type: "panic"}} ControlMessage
 * @typedef {PreloadMessage | InitMessage | JobMessage | ControlMessage} ToWorker
 *
 * @typedef {{type: "ready"}} ReadyMessage
 * @typedef {{type: "failed", generation: number | null, error: string, fatal: boolean}} FailedMessage
 * @typedef {{type: "done", generation: number}} DoneMessage
 * @typedef {{type: "points", generation: number, records: Float64Array, indices: Uint32Array}} PointsMessage
 * @typedef {{type: "slow-pass", generation: number}} SlowPassMessage
 * @typedef {{type: "cells", generation: number, records: Float64Array}} CellsMessage
 * @typedef {{f_hz: number, eta_max?: number | null, limit_code?: number | null, error?: string}} ContactLimitPoint
 * @typedef {{type: "contact-limit", generation: number, point: ContactLimitPoint}} ContactLimitMessage
 * @typedef {{type: "branches", generation: number, curveId: string, revision: number, records: Float64Array, ms: number}} BranchesMessage
 * @typedef {{type: "point", generation: number, kind: JobKind, json: string}} PointMessage
 * @typedef {{type: "outcomes", generation: number, records: Float64Array, done: number, total: number}} OutcomesMessage
 * @typedef {{type: "progress", generation: number, progress: any}} ProgressMessage
 * @typedef {{type: "result", generation: number, result: any}} ResultMessage
 * @typedef {{type: "pin-points", generation: number, id: number, records: Float64Array, remaining: number}} PinPointsMessage
 * @typedef {ReadyMessage | FailedMessage | DoneMessage | PointsMessage | SlowPassMessage | CellsMessage
 *   | ContactLimitMessage | BranchesMessage | PointMessage | OutcomesMessage | ProgressMessage
 *   | ResultMessage | PinPointsMessage} FromWorker
 */

// ---- page -> worker ------------------------------------------------------------------------

/** Import the glue at `glueUrl` now, before the compiled module comes. @returns {PreloadMessage} */
export const preload = (glueUrl) => ({ type: MSG.PRELOAD, glueUrl });

/**
 * Instantiate the page's compiled `module` with the glue at `glueUrl` (absolute).
 * @param {WebAssembly.Module} module
 * @param {string} glueUrl
 * @returns {InitMessage}
 */
export const init = (module, glueUrl) => ({ type: MSG.INIT, module, glueUrl });

/**
 * A job of `kind` (JOB) and `generation` with its `inputs` (per kind: www/js/jobs.js).
 * @param {JobKind} kind
 * @param {number} generation
 * @param {any} inputs
 * @returns {JobMessage}
 */
export const job = (kind, generation, inputs) => ({ type: MSG.JOB, kind, generation, inputs });

/** Drop the running job (a newer input without a new job). @returns {ControlMessage} */
export const cancel = () => ({ type: MSG.CANCEL });

/** Hold the running job at its next yield (the page's main curve computes). @returns {ControlMessage} */
export const pause = () => ({ type: MSG.PAUSE });

/** Let a held job go on. @returns {ControlMessage} */
export const resume = () => ({ type: MSG.RESUME });

/** (Tests) trap on purpose before the next point. @returns {ControlMessage} */
export const panic = () => ({ type: MSG.PANIC });

// ---- worker -> page ------------------------------------------------------------------------

/** The instance is made: jobs run at once from now on. @returns {ReadyMessage} */
export const ready = () => ({ type: MSG.READY });

/**
 * The one failure shape: job `generation` (null: no job, e.g. the instance could not be
 * made) failed with `error` (any thrown value: made a readable sentence); `fatal`: the
 * worker cannot go on and has closed.
 * @param {number | null} generation
 * @param {unknown} error
 * @param {boolean} fatal
 * @returns {FailedMessage}
 */
export const failed = (generation, error, fatal) => ({ type: MSG.FAILED, generation, error: errorText(error), fatal });

/** Job `generation` is complete. @param {number} generation @returns {DoneMessage} */
export const done = (generation) => ({ type: MSG.DONE, generation });

/**
 * Sweep records (wasm-encoded, whole) and the grid index of each (`sweepRecordIndices`).
 * @param {number} generation
 * @param {Float64Array} records
 * @param {Uint32Array} indices
 * @returns {PointsMessage}
 */
export const points = (generation, records, indices) => ({ type: MSG.POINTS, generation, records, indices });

/**
 * The sweep share's contact pass is posted; its retry and hopping points follow, each not
 * interrupted. @param {number} generation @returns {SlowPassMessage}
 */
export const slowPass = (generation) => ({ type: MSG.SLOW_PASS, generation });

/** Map cell records (wasm-encoded). @param {number} generation @param {Float64Array} records @returns {CellsMessage} */
export const cells = (generation, records) => ({ type: MSG.CELLS, generation, records });

/**
 * One contact-limit point (the wasm ContactCurve's JSON, parsed): `error` where the search
 * gave no limit at this frequency (a gap, not a failure).
 * @param {number} generation
 * @param {ContactLimitPoint} point
 * @returns {ContactLimitMessage}
 */
export const contactLimit = (generation, point) => ({ type: MSG.CONTACT_LIMIT, generation, point });

/**
 * The branches of curve `curveId` at `revision` (wasm-encoded) and the worker's time.
 * @param {number} generation
 * @param {string} curveId
 * @param {number} revision
 * @param {Float64Array} records
 * @param {number} ms
 * @returns {BranchesMessage}
 */
export const branches = (generation, curveId, revision, records, ms) => ({ type: MSG.BRANCHES, generation, curveId, revision, records, ms });

/**
 * The current point's answer of `kind` (JOB.RETRY or JOB.HYBRID): the wasm JSON as is.
 * @param {number} generation
 * @param {JobKind} kind
 * @param {string} json
 * @returns {PointMessage}
 */
export const point = (generation, kind, json) => ({ type: MSG.POINT, generation, kind, json });

/**
 * The crossings refined so far (wasm-encoded): `done` of `total` sign changes.
 * @param {number} generation
 * @param {Float64Array} records
 * @param {number} done
 * @param {number} total
 * @returns {OutcomesMessage}
 */
export const outcomes = (generation, records, done, total) => ({ type: MSG.OUTCOMES, generation, records, done, total });

/** A long job's progress (its wasm JSON, parsed). @param {number} generation @param {any} progress @returns {ProgressMessage} */
export const progress = (generation, progress) => ({ type: MSG.PROGRESS, generation, progress });

/** A job's one result (its wasm JSON, parsed). @param {number} generation @param {any} result @returns {ResultMessage} */
export const result = (generation, result) => ({ type: MSG.RESULT, generation, result });

/**
 * Records of pin `id`'s curve (wasm-encoded), `remaining` points of it to come.
 * @param {number} generation
 * @param {number} id
 * @param {Float64Array} records
 * @param {number} remaining
 * @returns {PinPointsMessage}
 */
export const pinPoints = (generation, id, records, remaining) => ({ type: MSG.PIN_POINTS, generation, id, records, remaining });

// ---- errors --------------------------------------------------------------------------------

/**
 * A readable sentence for any thrown value or error event: a Rust validation message (a
 * string) as it is, an Error's message with its name, an ErrorEvent's message and place,
 * a bare Event (a worker script that did not load) said in words; never "[object Event]".
 * @param {unknown} err
 * @returns {string}
 */
export function errorText(err) {
  if (typeof err === "string") return err;
  if (err instanceof Error) return String(err);
  if (typeof ErrorEvent !== "undefined" && err instanceof ErrorEvent) {
    if (err.message) return err.filename ? `${err.message} (${err.filename.split("/").pop()}:${err.lineno})` : err.message;
    return "the worker's script failed";
  }
  if (typeof Event !== "undefined" && err instanceof Event) {
    return err.type === "messageerror" ? "a message could not be read (messageerror)" : `the worker could not run (${err.type} event)`;
  }
  if (err === null || err === undefined) return "unknown error";
  if (typeof err === "object") {
    const message = /** @type {{message?: unknown}} */ (err).message;
    if (typeof message === "string" && message) return message;
    try {
      return JSON.stringify(err);
    } catch {
      return Object.prototype.toString.call(err);
    }
  }
  return String(err);
}
