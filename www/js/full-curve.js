// The full-model curve as it is computed: new points go to the Explorer, the status line
// and `#chart`'s data-state follow, and the chart is redrawn.
//
// Two rules keep the main thread light while the sweep workers compute: a partial curve is
// redrawn at most every PROGRESS_DRAW_MS, and not before PROGRESS_DRAW_MS after the change
// that started it (the results still appear as they arrive, a few frames at a time,
// instead of a full redraw on every frame; a curve that completes sooner is drawn once),
// and the batch that completes the curve is drawn at once, from the worker's message,
// without waiting for the next animation frame. The time of completion is noted for the
// secondary work (`secondaryMayRun` in state.js).
import { $, state } from "./state.js";
import { guarded } from "./solver.js";
import { drawChart } from "./charts.js";
import { flushFullPoints, onCurveComplete, sweepOnMainThread } from "./sweep-pool.js";
import { updateBranches } from "./branches.js";

/** Full-model work per animation frame (ms) without workers, so dragging stays smooth. */
const BUDGET_MS = 8;

/** Shortest time (ms) between two redraws of a partial curve. */
const PROGRESS_DRAW_MS = 48;

/** When a partial curve was last drawn (ms, performance.now()). */
let lastProgressDraw = -Infinity;

/** The full curve's revision (`fullCurveRevision()`) when points last arrived. */
let shownRevision = 0;

/** The full-model points of this moment: the workers' results, or a slice of the sweep. */
function takePoints() {
  if (sweepOnMainThread()) {
    const start = performance.now();
    let more = true;
    while (more && performance.now() - start < BUDGET_MS) more = state.explorer.advance();
    return true;
  }
  return flushFullPoints();
}

/**
 * Take the points that arrived and update the status, `data-state` and (now, or within
 * PROGRESS_DRAW_MS for a partial curve) the chart. Called once per animation frame and when
 * the pool has received the last point of a curve.
 */
export function updateFullCurve() {
  if (state.fullCurveDone) {
    // The workers' retry and hopping passes run on after the contact curve is complete;
    // when the retry pass ends having changed the curve (its revision), the branches are
    // followed again (the crossings: design.js, every frame).
    if (!sweepOnMainThread() && flushFullPoints()) {
      state.dirty.chart = true;
      const revision = state.explorer.fullCurveRevision();
      if (revision !== shownRevision) {
        shownRevision = revision;
        updateBranches();
      }
    }
    return;
  }
  if (!(takePoints() || state.explorer.isComplete())) return;
  state.fullCurveDone = state.explorer.isComplete();
  const now = performance.now();
  if (state.fullCurveDone) {
    state.mainCurve.completedAt = now;
    state.mainCurve.everCompleted = true;
    $("chart-status").textContent = "full model: ready";
    $("chart").dataset.state = "ready";
    drawChart();
    updateBranches(); // the curve is complete: follow its branches around any fold
    // For the benchmark: time from navigation to the first complete chart.
    window.__firstFullChartMs ??= now;
    return;
  }
  $("chart-status").textContent = `computing the full model… ${Math.round(state.explorer.progress() * 100)}%`;
  if (now - Math.max(lastProgressDraw, state.mainCurve.changedAt) >= PROGRESS_DRAW_MS) {
    lastProgressDraw = now;
    state.dirty.chart = true;
  }
}

/** Draw a completed curve from the pool's message, not at the next frame. */
export function bindFullCurve() {
  onCurveComplete(guarded(updateFullCurve));
}
