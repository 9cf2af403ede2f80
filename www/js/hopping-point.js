// The current point's slow solves on the page, in a Web Worker of their own
// (hopping-worker.js), so that f drags stay smooth:
// - where the current setting loses contact, the worker finds the motion the bot hops in
//   and the Explorer takes it (setHybridPoint): the read-outs say "hopping", the bot
//   leaves the shaker, the time series shades the flights. Until it arrives the read-outs
//   say that contact is lost, and `#direction` carries data-hybrid="computing" (then
//   "ready"; "none" where nothing is to be found);
// - where the page's interactive effort leaves the current point not converged, the
//   worker solves it again as the CLI's `point` does and the Explorer takes its answer
//   (setRetriedPoint): status, reason, <w>, regime, and where the orbit keeps contact the
//   bot and the time series. Until it arrives the read-outs say "solving again…", and
//   `#direction` carries data-retry="computing" (then "ready"; "none" where the point
//   converged at once; "failed").
// Only the latest setting's job counts: an answer for an older one is ignored. Without
// workers the solve runs on the main thread in a task of its own after the input. The
// numbers come from Rust (src/explorer/current_hybrid.rs, current_retry.rs); this module
// only moves them.
import { $, state } from "./state.js";
import { guarded } from "./solver.js";
import { JOB, MSG } from "./protocol.js";
import { Lane } from "./jobs.js";

/** The job and what it is for, private to this module. */
const hopping = {
  /**
   * The current point's worker (jobs.js): job kinds JOB.RETRY and JOB.HYBRID, one worker
   * taking job after job; only the latest job's answer is taken.
   */
  lane: new Lane(JOB.HYBRID, guarded((m) => receive(m))),
  /** What the latest job is for: the Explorer handle, its query and the kind of solve. @type {any} */
  explorer: null,
  query: null,
  kind: null,
  /** The query whose CLI answer was taken, or whose solve failed: `#direction[data-retry]`. */
  retried: null,
  retryFailed: null,
  /** Renders the read-outs after the motion arrived (readouts.js's renderReadouts). */
  render: null,
};

/** The answer taken: redraw what shows it. */
function shown(explorer) {
  state.dirty.chart = state.dirty.bot = state.dirty.timeSeries = state.dirty.tracking = true;
  hopping.render?.(explorer.readouts());
}

/** An answer of the latest job. @param {import("./protocol.js").FromWorker} m */
function receive(m) {
  const explorer = state.explorer;
  if (explorer === null || explorer !== hopping.explorer) return;
  if (m.type === MSG.POINT && m.kind === JOB.HYBRID) {
    if (explorer.setHybridPoint(m.json)) shown(explorer);
  } else if (m.type === MSG.POINT && m.kind === JOB.RETRY) {
    if (!explorer.setRetriedPoint(m.json)) return;
    hopping.retried = hopping.query;
    shown(explorer);
  } else if (m.type === MSG.FAILED) {
    // A fatal failure dropped the worker (jobs.js); the next job starts another.
    if (hopping.kind === JOB.RETRY) hopping.retryFailed = hopping.query;
    if (hopping.kind !== null) $("direction").dataset[hopping.kind] = "failed"; // data-hybrid or data-retry
  }
}

/**
 * Which slow solve the current point waits for: JOB.RETRY, JOB.HYBRID or null (the kinds
 * are also the names of `#direction`'s data-retry and data-hybrid).
 * @returns {typeof JOB.RETRY | typeof JOB.HYBRID | null}
 */
function pendingKind(explorer) {
  if (explorer.retryPending()) return JOB.RETRY;
  return explorer.hybridPending() ? JOB.HYBRID : null;
}

/**
 * After every change of settings (from renderReadouts, which passes itself as `render`):
 * where the current point waits for its hybrid motion or for the CLI's answer, post a job
 * for it (once per setting); `#direction[data-hybrid]` and `[data-retry]` say where they
 * stand.
 */
export function updateHoppingPoint(render) {
  const explorer = state.explorer;
  if (explorer === null) return;
  hopping.render = render;
  const direction = $("direction");
  const kind = pendingKind(explorer);
  const query = explorer.query();
  if (kind !== JOB.HYBRID) direction.dataset.hybrid = direction.dataset.value === "hopping" ? "ready" : "none";
  if (kind !== JOB.RETRY) direction.dataset.retry = hopping.retried === query ? "ready" : "none";
  if (kind === null) return;
  direction.dataset[kind] = kind === JOB.RETRY && hopping.retryFailed === query ? "failed" : "computing";
  if (hopping.explorer === explorer && hopping.query === query && hopping.kind === kind) return;
  hopping.explorer = explorer;
  hopping.query = query;
  hopping.kind = kind;
  if (hopping.lane.run({ query }, kind)) return;
  const generation = hopping.lane.generation;
  setTimeout(guarded(() => {
    if (generation !== hopping.lane.generation || state.explorer !== explorer) return;
    if (kind === JOB.RETRY ? explorer.solveRetryHere() : explorer.solveHybridHere()) {
      if (kind === JOB.RETRY) hopping.retried = query;
      shown(explorer);
    }
  }), 0);
}
