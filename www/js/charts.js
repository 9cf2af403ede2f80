// The canvases: sized in device pixels to their box, drawn by the Explorer (chart, bot,
// time series, contact limit), and the chart's read-out under the pointer.
import { $, $input, isDark, markAllDirty, page, state } from "./state.js";
import { guarded } from "./solver.js";
import { embedPlan, notePlot, updateFullLink } from "./embed.js";
import { exposeTravel, isPresenting } from "./travel.js";
import { sweepOnMainThread } from "./sweep-pool.js";

/** The models whose curves the chart shows (URL key `show`, e.g. `show=full,loaded`). */
const MODELS = ["paper", "loaded", "full"];

/** Which models are shown: from the URL's `show` list, all when it names none. */
export const chartView = {
  show: (() => {
    const listed = (new URLSearchParams(location.search).get("show") ?? "").split(",").filter((m) => MODELS.includes(m));
    return new Set(listed.length ? listed : MODELS);
  })(),
};

/** The `show` list for the solver and the URL ("" when every model is shown). */
export function showList() {
  return chartView.show.size === MODELS.length ? "" : MODELS.filter((m) => chartView.show.has(m)).join(",");
}

/** Whether the chart uses its short legend (narrow canvases, and the embed's small frame). */
export function isCompact(canvas) {
  return page.embed || canvas.clientWidth < 560;
}

/**
 * Each canvas's text boxes of its last drawing (CSS px), kept parsed for the hover, which
 * reads them on every pointer move.
 * @type {WeakMap<HTMLElement, {x: number, y: number, w: number, h: number}[]>}
 */
const labelBoxes = new WeakMap();

/** Expose what a drawing reports: its text boxes as `data-labels` on the canvas. */
function exposeLabels(canvas, json) {
  const drawn = JSON.parse(json);
  labelBoxes.set(canvas, drawn.labels ?? []);
  canvas.dataset.labels = JSON.stringify(drawn.labels ?? []);
  return drawn;
}

/**
 * Size `canvas` to its parent's width and `aspect` (clamped to minH..maxH CSS px); true if
 * it changed. The drawing buffer matches the canvas's content box (inside its border) in
 * device pixels, so one CSS px of a drawing is one CSS px on screen.
 */
export function sizeCanvas(canvas, aspect, minH, maxH) {
  const dpr = window.devicePixelRatio || 1;
  const cssW = canvas.parentElement.clientWidth || 600;
  const cssH = Math.round(Math.min(maxH, Math.max(minH, cssW * aspect)));
  canvas.style.width = `${cssW}px`;
  canvas.style.height = `${cssH}px`;
  const w = Math.round((canvas.clientWidth || cssW) * dpr);
  const h = Math.round((canvas.clientHeight || cssH) * dpr);
  if (canvas.width !== w || canvas.height !== h) {
    canvas.width = w;
    canvas.height = h;
    return true;
  }
  return false;
}

/** Smallest heights of the chart and of the bot canvas with one and two lanes (CSS px). */
const MIN_CHART_H = 260;
const MIN_BOT_H = [150, 190];

/**
 * The heights of the chart and the bot canvas (CSS px) that put both on the first screen
 * (two-column layout and presentation mode), or null for the width-based sizes (one
 * column); in the embed, embed.js's plan. The space is what the window leaves below the chart's top after the
 * toolbar between the canvases; the bot takes about a third (two lanes: 45%).
 */
function stagePlan() {
  if (page.embed) return embedPlan($("bot").dataset.lanes === "2" ? 2 : 1);
  const presenting = isPresenting();
  if (!presenting && !matchMedia("(min-width: 901px)").matches) return null;
  const chart = $("chart");
  const bot = $("bot");
  const lanes = bot.dataset.lanes === "2" ? 2 : 1;
  const chartBox = chart.getBoundingClientRect();
  const between = bot.getBoundingClientRect().top - chartBox.bottom;
  // Presenting, the keys' line under the bot (its box with margins) and the body's padding.
  const keys = document.querySelector(".present-keys");
  const below = presenting && keys !== null ? keys.getBoundingClientRect().height + 24 : 10;
  const room = window.innerHeight - (chartBox.top + window.scrollY) - between - below;
  const width = chart.parentElement.clientWidth || 600;
  const botShare = presenting ? (lanes === 2 ? 0.42 : 0.34) : (lanes === 2 ? 0.45 : 0.36);
  const botH = Math.round(Math.max(MIN_BOT_H[lanes - 1], room * botShare));
  const chartH = Math.round(Math.min(0.62 * width, Math.max(MIN_CHART_H, room - botH)));
  return { chartH, botH: Math.max(botH, room - chartH) };
}

/** The plan of the last chart drawing, reused by the bot's frames until the next. */
const plan = { current: null };

/** The chart's title and label for each horizontal axis (URL key `x`). */
/**
 * What the chart is against, in words: the setting's name from the registry, with its
 * symbol except for the frequency (the chart's usual axis).
 */
function axisWords(x) {
  const setting = state.registry.find((s) => s.url_key === x);
  if (!setting) return x;
  return x === "f" ? setting.name : `${setting.name} ${setting.symbol}`;
}

/** `data-x` on `#chart`, and the title and label saying what the chart is against. */
function exposeAxis(canvas) {
  const x = state.explorer.xAxis();
  if (canvas.dataset.x === x) return;
  canvas.dataset.x = x;
  const against = axisWords(x);
  $("chart-title").textContent = `Mean velocity against ${against}`;
  const fixed = x === "f" ? "" : ", the other parameters fixed";
  canvas.setAttribute("aria-label", `Chart of the mean velocity against ${against}${fixed} for the paper's formula, the loaded-equilibrium linearisation and the full nonlinear model`);
}

/**
 * Draw the velocity chart (`#chart`, against f or the `#x-axis` parameter), its notes on
 * gaps and its `data-labels`; `data-full-progress` is the share of the curve's points
 * solved so far (0 to 1), beside `data-retry-state` and `data-hopping-state` below.
 */
export function drawChart() {
  const canvas = $("chart");
  plan.current = stagePlan();
  if (plan.current !== null) sizeCanvas(canvas, 0, plan.current.chartH, plan.current.chartH);
  else sizeCanvas(canvas, 0.55, 300, 560);
  exposeAxis(canvas);
  // Without sweep workers no retry pass runs: the points it would solve again are marked.
  state.explorer.setRetryPassRuns(!sweepOnMainThread());
  canvas.dataset.fullProgress = String(Math.round(state.explorer.progress() * 1000) / 1000);
  const drawn = exposeLabels(canvas, state.explorer.drawChartWith(canvas, window.devicePixelRatio || 1, isDark(), isCompact(canvas), showList(), false));
  canvas.dataset.markerLines = JSON.stringify(drawn.marker_lines ?? []);
  exposeHopping(canvas);
  exposeRetry(canvas);
  const notes = $("chart-notes");
  const text = (drawn.notes ?? []).join(" ");
  if (notes.textContent !== text) notes.textContent = text;
  notes.classList.toggle("empty", text === ""); // its room is kept on the first screen (style.css)
  const csv = $("export-csv", HTMLButtonElement);
  csv.disabled = !state.fullCurveDone;
  csv.title = state.fullCurveDone ? "" : "available once the full model is computed";
  updateFullLink();
  state.dirty.chart = false;
  if (page.embed) settleEmbed(canvas);
}

/**
 * In the embed: note how much of the chart's height the text around its plot took, and
 * draw chart and bot again when that changes their plan (it settles: embed.js).
 */
function settleEmbed(canvas) {
  notePlot(canvas, state.explorer.plotGeometry(), window.devicePixelRatio || 1);
  const next = stagePlan();
  if (next !== null && plan.current !== null && (next.chartH !== plan.current.chartH || next.botH !== plan.current.botH)) {
    state.dirty.chart = state.dirty.bot = true;
  }
}

/**
 * The workers' retry pass (the points the contact pass left not converged, solved again as
 * the CLI solves them): `data-not-converged` (points of the curve not converged now),
 * `data-retry-state` `none` (nothing to retry), `computing`, `ready`, or `not-computed` (no
 * sweep workers: the main thread does not retry); the status line says how far it is.
 */
function exposeRetry(canvas) {
  const [done, total, notConverged] = state.explorer.retryProgress();
  canvas.dataset.notConverged = String(notConverged);
  let retry = "none";
  if (total > 0) retry = sweepOnMainThread() ? "not-computed" : done >= total && state.fullCurveDone ? "ready" : "computing";
  canvas.dataset.retryState = retry;
  const status = $("chart-status");
  if (state.fullCurveDone && retry === "computing") {
    status.textContent = `full model: ready; solving again where it did not converge, ${done} of ${total}`;
    retryShown.status = status.textContent;
  } else if (retryShown.status !== null) {
    // The retry's line gives way (unless something else has replaced it meanwhile).
    if (status.textContent === retryShown.status && state.fullCurveDone) status.textContent = "full model: ready";
    retryShown.status = null;
  }
}

/** The status line the retry pass last wrote, or null. */
const retryShown = { status: null };

/**
 * The hybrid model's points on the chart: `data-hopping-points` (JSON, as
 * `Explorer.hoppingPoints()`), `data-hopping-state` `none` (no contact-lost point),
 * `computing` (the workers' hopping pass is still running), `ready`, or `not-computed`
 * (no sweep workers: the main thread does not run the hybrid model's sweep).
 */
function exposeHopping(canvas) {
  canvas.dataset.hoppingPoints = state.explorer.hoppingPoints();
  const [done, total] = state.explorer.hoppingProgress();
  if (total === 0) canvas.dataset.hoppingState = "none";
  else if (sweepOnMainThread()) canvas.dataset.hoppingState = "not-computed";
  else canvas.dataset.hoppingState = done >= total && state.fullCurveDone ? "ready" : "computing";
}

/** Bind the show/hide check boxes of the models (`#show-paper`, `#show-loaded`, `#show-full`). */
export function bindShowModels() {
  for (const m of MODELS) {
    const box = $input(`show-${m}`);
    box.checked = chartView.show.has(m);
    box.addEventListener("change", () => {
      if (box.checked) chartView.show.add(m);
      else chartView.show.delete(m);
      const q = new URLSearchParams(location.search);
      const list = showList();
      if (list) q.set("show", list);
      else q.delete("show");
      history.replaceState(null, "", `${location.pathname}?${q.toString().replace(/%2C/g, ",")}`);
      state.dirty.chart = true;
    });
  }
}

/**
 * Draw the bot on its shaker (`#bot`): the slow view at the current animation time, the
 * travel view at its own clock; the canvas carries `data-labels` and the travel numbers
 * (`data-view`, `data-speedup`, `data-travel-mm`, `data-travel-px`, `data-elapsed-s`,
 * `data-travel-mm-2`, `data-travel-px-2`).
 */
export function drawBot() {
  const canvas = $("bot");
  const lanes = canvas.dataset.lanes === "2" ? 2 : 1;
  // Before the first chart drawing the embed asks its plan (the chart's own comes with it).
  const botPlan = plan.current ?? (page.embed ? embedPlan(lanes) : null);
  if (botPlan !== null) sizeCanvas(canvas, 0, botPlan.botH, botPlan.botH);
  else sizeCanvas(canvas, lanes === 2 ? 0.62 : 0.4, lanes === 2 ? 240 : 170, lanes === 2 ? 560 : 460);
  state.explorer.setAnimationView(Number($input("slowmo").value), Number($input("exaggeration").value), state.playing);
  const drawn = exposeLabels(canvas, state.explorer.drawBot(canvas, state.animationTime, window.devicePixelRatio || 1, isDark()));
  exposeTravel(canvas, drawn.travel);
  const nowLanes = drawn.travel.view === "travel" && drawn.travel.travel_mm_2 !== null ? "2" : "1";
  if (canvas.dataset.lanes !== nowLanes) {
    canvas.dataset.lanes = nowLanes;
    state.dirty.chart = true; // the stage's plan changes with the number of lanes
  }
  state.dirty.bot = false;
}

/**
 * Shortest time (ms) between two redraws of the panels under the chart. While a slider is
 * dragged every input changes them; redrawing them at most this often leaves the frames to
 * the chart and the bot (the last change is always drawn).
 */
const PANEL_DRAW_MS = 100;

/** When each panel was last drawn for new data (ms, performance.now()). */
const lastPanelDraw = new Map();

/**
 * Whether the panel `which` (a name) may be redrawn for new data now: at most every
 * PANEL_DRAW_MS while a slider is dragged (the last change is drawn on a later frame).
 */
export function panelMayRedraw(which) {
  const now = performance.now();
  if (now - (lastPanelDraw.get(which) ?? -Infinity) < PANEL_DRAW_MS) return false;
  lastPanelDraw.set(which, now);
  return true;
}

/**
 * Redraw the contact-limit panel when it changed (not in embed mode); the time-series
 * panel, with its phase cursor, is drawn by tracking.js.
 */
export function drawPanels() {
  if (page.embed || !state.dirty.contactChart || !panelMayRedraw("contactChart")) return;
  const c = $("contact-chart");
  sizeCanvas(c, 0.4, 260, 420);
  const drawn = exposeLabels(c, state.explorer.drawContactChart(c, window.devicePixelRatio || 1, isDark()));
  // "ready" once drawn complete; a panel without workers stays "unavailable" (solver.js).
  if (c.dataset.state !== "unavailable") c.dataset.state = drawn.state;
  c.dataset.notComputed = drawn.not_computed_hz.join(",");
  showEtaMax(drawn.eta_max);
  state.dirty.contactChart = false;
}

/**
 * The notes under the chart take two lines (one in the embed), so that chart and bot keep
 * their room on the first screen; a click or Enter shows them whole and hides them again,
 * the stage sized anew. The whole text is in the page throughout (screen readers read it).
 */
export function bindChartNotes() {
  const notes = $("chart-notes");
  notes.tabIndex = 0;
  notes.setAttribute("role", "button");
  notes.setAttribute("aria-expanded", "false");
  notes.title = "notes on the curves: click to show them whole";
  const toggle = () => {
    const expanded = notes.classList.toggle("expanded");
    notes.setAttribute("aria-expanded", String(expanded));
    markAllDirty(); // the chart and the bot take the room the notes leave
  };
  notes.addEventListener("click", toggle);
  notes.addEventListener("keydown", (e) => {
    if (e.key === "Enter" || e.key === " ") {
      e.preventDefault();
      toggle();
    }
  });
}

/** The hover read-out's text size at the chart's base width (CSS px). */
const HOVER_TEXT_PX = 14;
/** The smallest text of the read-out (CSS px), as the chart's (src/draw/mod.rs MIN_TEXT_PX). */
const HOVER_MIN_TEXT_PX = 14;
/** Chart width up to which the read-out keeps its base size (src/draw/mod.rs BASE_WIDTH_PX). */
const HOVER_BASE_WIDTH_PX = 900;
/** The most the read-out's text grows on a wide chart (src/draw/mod.rs MAX_ZOOM). */
const HOVER_MAX_ZOOM = 2.2;

/**
 * The highest top (CSS px from the canvas's top, at least 8) at which a box `width` x
 * `height` at `left` covers none of the chart's text boxes (`data-labels`): the legend and
 * the labels stay readable under the read-out; 8 when no such place is inside the canvas.
 * @param {HTMLElement} canvas @param {number} left @param {number} width @param {number} height
 */
function clearOfLabels(canvas, left, width, height) {
  const labels = labelBoxes.get(canvas) ?? [];
  const beside = labels.filter((l) => l.x < left + width && l.x + l.w > left);
  const hits = (top) => beside.some((l) => l.y < top + height && l.y + l.h > top);
  const tops = [8, ...beside.map((l) => l.y + l.h + 2)].sort((a, b) => a - b);
  const bottom = canvas.getBoundingClientRect().height;
  return tops.find((top) => top + height <= bottom && !hits(top)) ?? 8;
}

/**
 * The chart's read-out under the pointer: a vertical line and the three models' values
 * (the lines of text come from `Explorer.hover()`).
 */
export function bindHover() {
  const canvas = $("chart");
  const line = $("hover-line");
  const box = $("hover-readout");
  const show = guarded((/** @type {PointerEvent} */ e) => {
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
    // The read-out's text grows with the chart's as the chart's own text does (Rust's
    // Pen::sized: in proportion to the width past 900 CSS px, at most 2.2 times; never
    // below 14 px), so that it stays readable when presented.
    const zoom = Math.min(Math.max(rect.width / HOVER_BASE_WIDTH_PX, 1), HOVER_MAX_ZOOM);
    box.style.fontSize = `${Math.max(HOVER_TEXT_PX * zoom, HOVER_MIN_TEXT_PX)}px`;
    line.hidden = box.hidden = false;
    const left = Math.max(0, Math.min(x + 12, rect.width - box.offsetWidth - 4));
    box.style.left = `${left}px`;
    box.style.top = `${clearOfLabels(canvas, left, box.offsetWidth, box.offsetHeight)}px`;
  });
  canvas.addEventListener("pointermove", show);
  // A tap (touch, pen) shows the read-out where it lands; it stays until the next tap,
  // since the pointer leaves the canvas as soon as the finger is lifted.
  canvas.addEventListener("pointerdown", show);
  canvas.addEventListener("pointerleave", (e) => {
    if (e.pointerType === "mouse") line.hidden = box.hidden = true;
  });
}

/** `v` to `digits` significant digits, without trailing zeros. */
function fmt(v, digits) {
  return Number.isFinite(v) ? String(Number(v.toPrecision(digits))) : "–";
}

/** What ends the orbits at the limit, after the value in `#eta-max` (by `limit_kind`). */
const LIMIT_WORDS = {
  contact_lost: "; past it the bot hops",
  force_balance_singular:
    "; there the force balance at the bristle tips becomes singular (the normal force grows without bound) before contact is lost, and past it the model has no orbit",
  mixed: "; one neighbour ends where contact is lost, the other where the force balance becomes singular",
};

/** The same, under a friction limit (URL key `mus`), where the singular force balance is jamming. */
const LIMIT_WORDS_SATURATED = {
  ...LIMIT_WORDS,
  force_balance_singular:
    "; there the bristles wedge against the shaker (jamming) before contact is lost, and past it the model has no orbit",
  mixed: "; one neighbour ends where contact is lost, the other where the bristles jam",
};

/**
 * `#eta-max`: the full model's largest eta keeping contact at the current f, how it was
 * found and which boundary it is (`data-limit-kind`).
 */
function showEtaMax(e) {
  const el = $("eta-max");
  el.dataset.value = e.value === null ? "" : String(e.value);
  el.dataset.how = e.how;
  el.dataset.limitKind = e.limit_kind ?? "";
  const between = e.from_hz !== null && e.to_hz !== null ? ` between the computed ${fmt(e.from_hz, 4)} and ${fmt(e.to_hz, 4)} Hz` : "";
  const limit = new URLSearchParams(location.search).get("mus");
  const saturated = limit !== null && limit !== "none";
  const ends = (saturated ? LIMIT_WORDS_SATURATED : LIMIT_WORDS)[e.limit_kind] ?? "";
  el.textContent = {
    computed: () => `${fmt(e.value, 3)} (computed at this f${ends})`,
    interpolated: () => `${fmt(e.value, 3)} (interpolated${between}${ends})`,
    beyond: () => "more than 5 (contact holds up to η = 5)",
    pending: () => "computing…",
    "not-computed": () => "not computed here (the search at this f or its neighbour ran out of its budget)",
    outside: () => "– (f is outside the chart's range)",
  }[e.how]?.() ?? "–";
}
