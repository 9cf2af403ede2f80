// The canvases: sized in device pixels to their box, drawn by the Explorer (chart, bot,
// time series, contact limit), and the chart's read-out under the pointer.
import { $, isDark, page, state } from "./state.js";
import { guarded } from "./solver.js";

/** Size `canvas` to its parent's width and `aspect` (clamped to minH..maxH CSS px); true if it changed. */
function sizeCanvas(canvas, aspect, minH, maxH) {
  const dpr = window.devicePixelRatio || 1;
  const cssW = canvas.parentElement.clientWidth || 600;
  const cssH = Math.round(Math.min(maxH, Math.max(minH, cssW * aspect)));
  canvas.style.width = `${cssW}px`;
  canvas.style.height = `${cssH}px`;
  const w = Math.round(cssW * dpr);
  const h = Math.round(cssH * dpr);
  if (canvas.width !== w || canvas.height !== h) {
    canvas.width = w;
    canvas.height = h;
    return true;
  }
  return false;
}

/** Draw the velocity-frequency chart (`#chart`). */
export function drawChart() {
  const canvas = $("chart");
  if (page.embed) sizeCanvas(canvas, 0.31, 140, 260);
  else sizeCanvas(canvas, 0.55, 300, 560);
  const compact = canvas.clientWidth < 560;
  state.explorer.drawChart(canvas, (window.devicePixelRatio || 1) * (page.embed || compact ? 0.8 : 1), isDark(), compact);
  state.dirty.chart = false;
}

/** Draw the bot on its shaker (`#bot`) at the current animation time. */
export function drawBot() {
  const canvas = $("bot");
  if (page.embed) sizeCanvas(canvas, 0.18, 90, 200);
  else sizeCanvas(canvas, 0.4, 170, 460);
  state.explorer.setAnimationView(Number($("slowmo").value), Number($("exaggeration").value), state.playing);
  state.explorer.drawBot(canvas, state.animationTime, window.devicePixelRatio || 1, isDark());
  state.dirty.bot = false;
}

/** Redraw the time-series and contact-limit panels when they changed (not in embed mode). */
export function drawPanels() {
  if (page.embed) return;
  if (state.dirty.timeSeries) {
    const c = $("timeseries");
    sizeCanvas(c, 0.5, 260, 440);
    state.explorer.drawTimeSeries(c, window.devicePixelRatio || 1, isDark());
    state.dirty.timeSeries = false;
  }
  if (state.dirty.contactChart) {
    const c = $("contact-chart");
    sizeCanvas(c, 0.4, 220, 380);
    state.explorer.drawContactChart(c, window.devicePixelRatio || 1, isDark());
    state.dirty.contactChart = false;
  }
}

/**
 * The chart's read-out under the pointer: a vertical line and the three models' values
 * (the lines of text come from `Explorer.hover()`).
 */
export function bindHover() {
  const canvas = $("chart");
  const line = $("hover-line");
  const box = $("hover-readout");
  canvas.addEventListener("pointermove", guarded((e) => {
    const rect = canvas.getBoundingClientRect();
    const dpr = window.devicePixelRatio || 1;
    const v = JSON.parse(state.explorer.hover((e.clientX - rect.left) * dpr));
    if (!v) {
      line.hidden = box.hidden = true;
      return;
    }
    box.replaceChildren();
    for (const t of v.lines) {
      const p = document.createElement("div");
      p.textContent = t;
      box.append(p);
    }
    const x = e.clientX - rect.left;
    line.style.left = `${x}px`;
    box.style.left = `${Math.min(x + 12, rect.width - 170)}px`;
    line.hidden = box.hidden = false;
  }));
  canvas.addEventListener("pointerleave", () => {
    line.hidden = box.hidden = true;
  });
}
