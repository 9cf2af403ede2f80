// The explorer page's entry module: starts the wasm solver, binds the controls, keeps the
// URL in step, hands the sweep workers' results to the chart once per animation frame (or,
// without workers, spreads the full-model sweep over the frames) and runs the animation.
// Everything numeric comes from the Rust solver; these modules only move values around.
import { $, page, state, markAllDirty } from "./state.js";
import { debugHooks, guarded, recover, showBanner, startSolver } from "./solver.js";
import { applyLayoutOptions, bindControls, bindPresets, changed, showMessages, showPlaying } from "./controls.js";
import { bindHover, bindShowModels, drawBot, drawChart, drawPanels } from "./charts.js";
import { bindShare } from "./share.js";
import { initEmbed } from "./embed.js";
import { flushFullPoints, sweepOnMainThread } from "./sweep-pool.js";
import { trackingFrame } from "./tracking.js";

/** Full-model work per animation frame (ms) without workers, so dragging stays smooth. */
const BUDGET_MS = 8;

/** The full-model points of this frame: the workers' results, or a slice of the sweep. */
function fullCurveStep() {
  if (sweepOnMainThread()) {
    const start = performance.now();
    let more = true;
    while (more && performance.now() - start < BUDGET_MS) more = state.explorer.advance();
    return true;
  }
  return flushFullPoints();
}

/** One animation frame: new full-model points, then whatever needs redrawing. */
function frame(now) {
  const frameStart = performance.now();
  if (state.explorer !== null) {
    try {
      if (!state.fullCurveDone && (fullCurveStep() || state.explorer.isComplete())) {
        state.fullCurveDone = state.explorer.isComplete();
        state.dirty.chart = true;
        const pct = Math.round(state.explorer.progress() * 100);
        $("chart-status").textContent = state.fullCurveDone ? "full model: ready" : `computing the full model… ${pct}%`;
        if (state.fullCurveDone) {
          $("chart").dataset.state = "ready";
          // For the benchmark: time from navigation to the first complete chart.
          window.__firstFullChartMs ??= performance.now();
        }
      }
      if (state.dirty.chart) drawChart();
      if (state.playing) {
        if (state.lastFrameMs !== null) state.animationTime += Math.min(0.1, (now - state.lastFrameMs) / 1000);
        state.lastFrameMs = now;
        state.dirty.bot = true;
      }
      if (state.dirty.bot) drawBot();
      drawPanels();
      trackingFrame();
    } catch (err) {
      recover(err);
    }
  }
  window.__lastFrameWorkMs = performance.now() - frameStart;
  requestAnimationFrame(frame);
}

async function main() {
  try {
    await startSolver(() => changed());
  } catch (err) {
    showBanner(`The solver could not start: ${err}`);
    return;
  }
  applyLayoutOptions();
  initEmbed();
  if (page.debug) window.bristlebotDebug = debugHooks();
  guarded(() => showMessages(JSON.parse(state.explorer.loadQuery(location.search))))();
  bindControls();
  bindPresets();
  bindShare();
  bindShowModels();
  bindHover();
  showPlaying();
  guarded(() => changed())();
  new ResizeObserver(markAllDirty).observe(document.querySelector(".results"));
  if ("serviceWorker" in navigator && !page.embed) {
    navigator.serviceWorker.register(new URL("../sw.js", import.meta.url)).catch(() => {});
  }
  requestAnimationFrame(frame);
}

main();
