// The explorer page's entry module: starts the wasm solver, binds the controls, keeps the
// URL in step, hands the full-model curve's new points to the chart every animation frame
// (full-curve.js) and runs the animation. The panels below the chart (contact limit, time
// series, tracking) are drawn in a task of their own after the frame, after the first
// chart, and while the main curve computes at most every PANELS_WHILE_COMPUTING_MS, so
// that the main thread takes the sweep's last results at once.
// Everything numeric comes from the Rust solver; these modules only move values around.
import { page, state, markAllDirty } from "./state.js";
import { debugHooks, guarded, recover, showBanner, startSolver, updateContactLimits } from "./solver.js";
import { applyLayoutOptions, bindControls, bindLimitOffer, bindPresets, changed, scheduleUrl, showMessages, showPlaying } from "./controls.js";
import { bindChartNotes, bindHover, bindShowModels, drawBot, drawChart, drawPanels } from "./charts.js";
import { bindShare } from "./share.js";
import { initEmbed } from "./embed.js";
import { bindFullCurve, updateFullCurve } from "./full-curve.js";
import { trackingFrame } from "./tracking.js";
import { bindTravel, tickTravel, viewQuery } from "./travel.js";
import { updateDesign } from "./design.js";
import { updateOptimizer } from "./optimizer.js";

/** Longest wall-clock step of the slow-motion animation per frame (s): a stalled tab does not jump. */
const SLOW_STEP_MAX_S = 0.1;
/** Longest wall-clock step of the travel view per frame (s): slow frames still count in full. */
const TRAVEL_STEP_MAX_S = 0.5;

/**
 * Run `fn`; with `?debug=1` its time is also a performance measure named `name`, so that a
 * trace (or `performance.getEntriesByType("measure")`) shows where the main thread's time goes.
 */
function traced(name, fn) {
  if (!page.debug) return fn();
  const start = performance.now();
  try {
    return fn();
  } finally {
    performance.measure(name, { start, end: performance.now() });
    // A page left open in debug mode does not keep every frame's measures for ever.
    tracedCount += 1;
    if (tracedCount > MAX_TRACED) {
      performance.clearMeasures();
      tracedCount = 0;
    }
  }
}

/** Measures kept (debug mode) before they are cleared, and how many there are. */
const MAX_TRACED = 20000;
let tracedCount = 0;

/** Shortest time (ms) between two drawings of the panels while the main curve computes. */
const PANELS_WHILE_COMPUTING_MS = 100;

/** When the panels were last drawn (ms), and the channel that runs them after the frame. */
const panels = { drawnAt: -Infinity, channel: new MessageChannel() };

/**
 * The panels' task after the frame: the contact-limit chart, the time series and the
 * tracking plot; its time is added to the frame's (`window.__lastFrameWorkMs`).
 */
function drawPanelsTask() {
  if (state.explorer === null) return;
  const start = performance.now();
  panels.drawnAt = start;
  try {
    traced("panels:contact", drawPanels);
    traced("panels:tracking", trackingFrame);
  } catch (err) {
    recover(err);
  }
  window.__lastFrameWorkMs = (window.__lastFrameWorkMs ?? 0) + performance.now() - start;
}
panels.channel.port1.onmessage = drawPanelsTask;

/**
 * Whether the panels are drawn after this frame: always once the main curve is complete;
 * while it computes at most every PANELS_WHILE_COMPUTING_MS, and not at all before the
 * first chart is complete (the page's first work is that chart).
 */
function panelsDue(now) {
  if (state.fullCurveDone) return true;
  return state.mainCurve.everCompleted && now - panels.drawnAt >= PANELS_WHILE_COMPUTING_MS;
}

/**
 * Main-thread time (ms) of a frame after which the bot, when the chart was drawn too, is
 * drawn in a task of its own right after the frame: the first drawings after a change of
 * settings (new texts to measure, at contact-lost settings the flights) took 30-50 ms each,
 * and together one long task that also held back the sweep's last results.
 */
const FRAME_SPLIT_MS = 12;

/** The channel whose task draws the bot after a frame that was already long. */
const botTask = new MessageChannel();
botTask.port1.onmessage = () => {
  if (state.explorer === null || !state.dirty.bot) return;
  try {
    traced("task:bot", drawBot);
  } catch (err) {
    recover(err);
  }
};

/** One animation frame: new full-model points, then whatever needs redrawing. */
function frame(now) {
  const frameStart = performance.now();
  if (state.explorer !== null) {
    try {
      traced("frame:full-curve", updateFullCurve);
      traced("frame:design", updateDesign);
      traced("frame:optimizer", updateOptimizer);
      updateContactLimits(frameStart);
      const chartDrawn = state.dirty.chart;
      if (state.dirty.chart) traced("frame:chart", drawChart);
      if (state.playing) {
        const wall = state.lastFrameMs === null ? 0 : Math.max(0, (now - state.lastFrameMs) / 1000);
        state.animationTime += Math.min(SLOW_STEP_MAX_S, wall);
        tickTravel(Math.min(TRAVEL_STEP_MAX_S, wall));
        state.lastFrameMs = now;
        state.dirty.bot = true;
      }
      if (state.dirty.bot && chartDrawn && performance.now() - frameStart > FRAME_SPLIT_MS) botTask.port2.postMessage(null);
      else if (state.dirty.bot) traced("frame:bot", drawBot);
      if (panelsDue(frameStart)) panels.channel.port2.postMessage(null);
    } catch (err) {
      recover(err);
    }
  }
  window.__lastFrameWorkMs = performance.now() - frameStart;
  requestAnimationFrame(frame);
}

/**
 * The presets move into the parameters' column (its top), so that chart and bot start at
 * the top of the first screen; on narrow screens that column comes after them. Without
 * JavaScript they stay where index.html has them, under the title.
 */
function placePresets() {
  const nav = document.querySelector("nav.presets");
  const controls = document.querySelector(".layout > .controls");
  if (!page.embed && nav !== null && controls !== null) controls.prepend(nav);
}

/**
 * Redraw the canvases when the results column changes size: all of them when its width
 * changes (each canvas is sized from it), only the chart and the bot (the two whose heights
 * the first-screen plan shares out) when only its height does. A panel that opens or a
 * read-out that wraps changes the height; redrawing every canvas for it took 20-40 ms of
 * the main thread in the middle of a drag.
 */
function observeResults() {
  let width = null;
  new ResizeObserver((entries) => {
    const w = entries[entries.length - 1].contentRect.width;
    if (w !== width) markAllDirty();
    else state.dirty.chart = state.dirty.bot = true;
    width = w;
  }).observe(document.querySelector(".results"));
}

async function main() {
  try {
    await startSolver(() => changed());
  } catch (err) {
    showBanner(`The solver could not start: ${err}`);
    return;
  }
  const layoutMistakes = applyLayoutOptions();
  placePresets();
  initEmbed(changed);
  if (page.debug) window.bristlebotDebug = debugHooks();
  guarded(() => showMessages([...layoutMistakes, ...JSON.parse(state.explorer.loadQuery(location.search))]))();
  bindControls();
  bindTravel(() => {
    state.lastGoodQuery = state.explorer.query() + viewQuery();
    scheduleUrl();
  });
  bindPresets();
  bindLimitOffer();
  bindShare();
  bindShowModels();
  bindHover();
  bindChartNotes();
  bindFullCurve();
  showPlaying();
  traced("start:changed", guarded(() => changed()));
  observeResults();
  if ("serviceWorker" in navigator && !page.embed) {
    navigator.serviceWorker.register(new URL("../sw.js", import.meta.url)).catch(() => {});
  }
  requestAnimationFrame(frame);
}

main();
