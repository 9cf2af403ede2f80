// The orbit family around folds on the page: once the full-model curve of the current
// settings is complete, a Web Worker (branches-worker.js) follows its branches across the
// windows where folds can be (Explorer.branchWindows: where the curve jumps or peaks
// sharply; none for an ordinary bot, which then costs nothing) and posts polylines, folds
// and the orbits at the current f; the chart draws the unstable orbits dashed and marks the
// jumps, `#chart` gets `data-folds` (Hz, comma separated), `data-branches` (runs drawn) and
// `data-branches-ms` (the worker's time), and `#coexistence` says when two stable orbits
// coexist at f (`data-count`, `data-speeds` in mm/s). A newer input cancels the job; moving
// f within a window asks for the orbits there again. The numbers and sentences come from
// Rust (src/wasm/branches.rs); this module only moves them.
import { $, SECONDARY_DELAY_MS, state } from "./state.js";
import { guarded } from "./solver.js";
import { JOB, MSG } from "./protocol.js";
import { Lane, mayStart } from "./jobs.js";

/** The job and what it is for, private to this module. */
const branches = {
  /** The job kind JOB.BRANCHES (jobs.js): one worker, started on first use; only the latest job's result is taken. */
  lane: new Lane(JOB.BRANCHES, guarded((m) => receive(m))),
  /**
   * What the latest job (or the shown result) is for: Explorer handle and
   * `curveId|revision|query` (the revision changes when the retry pass ends having changed
   * the curve: its branches are followed again, without a new sweep).
   */
  explorer: null,
  key: null,
  /** The timer that asks again once the main curve has settled (secondaryMayRun). */
  retry: null,
};

/** An answer of the latest job. @param {import("./protocol.js").FromWorker} m */
function receive(m) {
  const explorer = state.explorer;
  if (explorer === null || explorer !== branches.explorer) return;
  if (m.type === MSG.BRANCHES) {
    $("chart").dataset.branchesMs = String(Math.round(m.ms));
    show(explorer.setBranches(m.curveId, m.revision, m.records));
    state.dirty.chart = true;
  } else if (m.type === MSG.FAILED && !m.fatal) {
    // (A fatal failure dropped the worker, jobs.js: the next job starts another.)
    show(explorer.setBranches(explorer.fullCurveId(), explorer.fullCurveRevision(), new Float64Array()));
  }
}

/** Put the branches' state JSON (Explorer.branchesState) on `#chart` and `#coexistence`. */
function show(json) {
  const s = JSON.parse(json);
  const chart = $("chart");
  if (s.known) {
    chart.dataset.folds = s.folds;
    chart.dataset.branches = String(s.branches);
  } else {
    delete chart.dataset.folds;
    delete chart.dataset.branches;
  }
  const c = s.coexistence;
  const el = $("coexistence");
  el.dataset.count = c.count === null ? "" : String(c.count);
  el.dataset.speeds = JSON.stringify(c.speeds_mm_s);
  el.textContent = c.text;
  el.hidden = c.text === "";
  return s;
}

/** Post a job for the current curve and settings (or take "no window" at once). */
function request(explorer, key) {
  branches.explorer = explorer;
  branches.key = key;
  const windows = explorer.branchWindows();
  const curveId = explorer.fullCurveId();
  const revision = explorer.fullCurveRevision();
  if (windows.length === 0 || !branches.lane.run({ curveId, revision, query: explorer.query(), windows: Array.from(windows) })) {
    branches.lane.cancel();
    show(explorer.setBranches(curveId, revision, new Float64Array()));
  }
}

/**
 * After every change of settings, when the full-model curve completes and when its retry
 * pass ends having changed it (full-curve.js): a new curve
 * cancels the running job (its branches are stale); a complete curve whose branches are
 * not known, or a current f inside a window whose orbits are not known, gets a new job,
 * once the curve has settled (`secondaryMayRun`; until then a timer asks again).
 */
export function updateBranches() {
  const explorer = state.explorer;
  if (explorer === null) return;
  const key = `${explorer.fullCurveId()}|${explorer.fullCurveRevision()}|${explorer.query()}`;
  const s = show(explorer.branchesState());
  if (!explorer.isComplete()) {
    if (branches.key !== null) {
      branches.key = null;
      branches.lane.cancel();
    }
    return;
  }
  if (branches.explorer === explorer && branches.key === key) return;
  if (s.known && !s.needs_job) {
    branches.key = key;
    return;
  }
  // Secondary work like the contact curve and the map: it starts only once the main
  // curve is complete and the settings have stayed for SECONDARY_DELAY_MS.
  clearTimeout(branches.retry);
  if (mayStart(JOB.BRANCHES)) request(explorer, key);
  else branches.retry = setTimeout(guarded(updateBranches), SECONDARY_DELAY_MS);
}
