// The explorer page's entry module: starts the wasm solver, binds the controls, keeps the
// URL in step, hands the full-model curve's new points to the chart every animation frame
// (full-curve.js) and runs the animation.
// Everything numeric comes from the Rust solver; these modules only move values around.
import { page, state, markAllDirty } from "./state.js";
import { debugHooks, guarded, recover, showBanner, startSolver } from "./solver.js";
import { applyLayoutOptions, bindControls, bindPresets, changed, showMessages, showPlaying } from "./controls.js";
import { bindHover, bindShowModels, drawBot, drawChart, drawPanels } from "./charts.js";
import { bindShare } from "./share.js";
import { initEmbed } from "./embed.js";
import { bindFullCurve, updateFullCurve } from "./full-curve.js";
import { trackingFrame } from "./tracking.js";

/** One animation frame: new full-model points, then whatever needs redrawing. */
function frame(now) {
  const frameStart = performance.now();
  if (state.explorer !== null) {
    try {
      updateFullCurve();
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
  bindFullCurve();
  showPlaying();
  guarded(() => changed())();
  new ResizeObserver(markAllDirty).observe(document.querySelector(".results"));
  if ("serviceWorker" in navigator && !page.embed) {
    navigator.serviceWorker.register(new URL("../sw.js", import.meta.url)).catch(() => {});
  }
  requestAnimationFrame(frame);
}

main();
