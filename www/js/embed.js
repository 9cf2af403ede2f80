// Embedding (`?embed=1`): a compact layout whose chart is sized by the frame's width (or,
// with `fit=frame`, fitted to a fixed frame's height), a link to the full explorer with the
// same state, a forced theme (`?theme=light|dark`, any page), and the host API over
// postMessage with the parent frame:
// - commands obeyed from `window.parent` only (and, with `origin=`, only from that origin):
//   `{type: "bristlebot:set", settings: {k: 5, alpha: 30, ...}}` (URL keys, validated as the
//   URL is; what is refused is answered with `bristlebot:error`), `{type: "bristlebot:get"}`
//   (answered with `bristlebot:state`) and `{type: "bristlebot:grow"}` (the host sizes the
//   frame to the content: from then on the chart follows the frame's width only, and the
//   content's height is posted);
// - events to the parent (to `origin=` when given, else to any): `bristlebot:ready` once the
//   first chart is drawn, `bristlebot:state` after every change once the chart is ready
//   (settings, f_inv, f_inv,loaded, the full model's crossing, mean velocity, direction,
//   chart state), `bristlebot:height` (the content's height, CSS px, once the host asked
//   to grow the frame), `bristlebot:error` (`errors`: each `{key, value, error}`).
// Two height modes, neither of which can feed back: until a host asks to grow the frame
// (embed-host.js does), and always with `fit=frame`, the content fits the frame's height
// and no height is posted; once asked, the chart's height follows the width only, so a
// frame resized to the content keeps the content's height.
import { $, markAllDirty, page, state } from "./state.js";
import { shareUrl } from "./share.js";

/** Smallest and largest chart height sized by the width alone (CSS px). */
const EMBED_CHART_MIN = 140;
const EMBED_CHART_MAX = 260;
/**
 * Plot height the embed's chart keeps at least where the frame allows (CSS px): the
 * curves' shape, both crossings and the current frequency readable at 400x600 and 640x480.
 */
export const EMBED_PLOT_MIN = 120;
/**
 * Smallest and largest heights of the bot canvas, one and two lanes (CSS px): the status
 * line, each lane's line, a bot about 40 px high on its shaker and the ruler.
 */
const EMBED_BOT_MIN = [96, 170];
const EMBED_BOT_MAX = [200, 240];
/** How often the page checks whether a settled change is to be told to the host (ms). */
const STATE_POLL_MS = 150;

const search = new URLSearchParams(location.search);
/** `fit=frame`: the content always fits a frame of fixed height (no height messages). */
const FIT_FRAME = search.get("fit") === "frame";
/** Whether a host sizes the frame to the content (it sent `bristlebot:grow`). */
let growing = false;
/** `origin=`: the only origin of the parent obeyed and posted to; null: any. */
const HOST_ORIGIN = search.get("origin");

/** The page's content height (CSS px): the bottom of the body's last box. */
function contentHeight() {
  return Math.ceil(document.body.getBoundingClientRect().height);
}

/**
 * How much of the chart's height its drawings at this width gave to the text around the
 * plot (legend, axes, the key under the plot; CSS px): the most seen since the width last
 * changed, so that the heights it leads to settle instead of alternating (a taller chart
 * may stack a label above its plot).
 */
const chartText = { width: 0, overhead: 0 };

/** After each chart drawing: how much of its height went to text around the plot. */
export function notePlot(canvas, geometryJson, dpr) {
  const g = JSON.parse(geometryJson);
  if (!g || !Array.isArray(g.y_px)) return;
  const overhead = canvas.clientHeight - (g.y_px[1] - g.y_px[0]) / dpr;
  const width = canvas.parentElement?.clientWidth ?? 0;
  if (chartText.width !== width) chartText.overhead = 0;
  chartText.width = width;
  chartText.overhead = Math.max(chartText.overhead, overhead);
}

/**
 * The chart's height (CSS px) whose plot is EMBED_PLOT_MIN high, from the last drawing at
 * this width (its text around the plot wraps with the width), or 0 before one.
 */
function chartForPlotMin(width, plot = EMBED_PLOT_MIN) {
  return chartText.width === width ? Math.ceil(chartText.overhead + plot) : 0;
}

/**
 * The lowest plot (CSS px) the embed gives its chart even where the frame is too low for
 * it (the content then scrolls): below it the curves cannot be read.
 */
const EMBED_PLOT_FLOOR = 60;

/**
 * The heights of the embed's chart and bot canvases (CSS px) for `lanes` lanes of the bot.
 * Growing with the content: the chart by the width (0.31 of it within
 * EMBED_CHART_MIN..EMBED_CHART_MAX) and at least what keeps the plot's minimum, the bot by
 * the width; the frame's height plays no part, so a frame sized to the content stays.
 * Fitting the frame: the chart and the bot share what the other parts leave of the frame's
 * height: the bot its width's share, the chart the rest up to 0.62 of the width (or what
 * keeps the plot's minimum, if more), the bot what the chart leaves (up to its maximum);
 * where that is too little for the plot's minimum the bot gives up height down to its own,
 * and the chart keeps a plot of EMBED_PLOT_FLOOR even if the content then scrolls.
 */
export function embedPlan(lanes) {
  const chart = $("chart");
  const bot = $("bot");
  const width = chart.parentElement.clientWidth || 600;
  const i = lanes === 2 ? 1 : 0;
  const botByWidth = Math.round(Math.min(EMBED_BOT_MAX[i], Math.max(EMBED_BOT_MIN[i], width * (lanes === 2 ? 0.26 : 0.18))));
  const chartByWidth = Math.max(EMBED_CHART_MIN, Math.min(EMBED_CHART_MAX, Math.round(width * 0.31)));
  const need = chartForPlotMin(width);
  if (growing) return { chartH: Math.max(chartByWidth, need), botH: botByWidth };
  const chartBox = chart.getBoundingClientRect();
  const botBox = bot.getBoundingClientRect();
  const between = botBox.top - chartBox.bottom;
  const below = contentHeight() - (botBox.bottom + window.scrollY);
  const room = Math.floor(window.innerHeight - (chartBox.top + window.scrollY) - between - below - 2);
  let chartH = Math.min(Math.max(Math.round(0.62 * width), need), room - botByWidth);
  if (chartH < need) chartH = room - Math.max(EMBED_BOT_MIN[i], room - need);
  chartH = Math.max(EMBED_CHART_MIN, chartForPlotMin(width, EMBED_PLOT_FLOOR), chartH);
  const botH = Math.max(EMBED_BOT_MIN[i], Math.min(EMBED_BOT_MAX[i], room - chartH));
  return { chartH, botH };
}

/** In the embed: point the "open in the full explorer" link at the current state. */
export function updateFullLink() {
  if (!page.embed) return;
  $("open-full", HTMLAnchorElement).href = shareUrl(false);
}

/** Post `message` to the parent frame (to `origin=` only, when given). */
function send(message) {
  if (window.parent === window) return;
  window.parent.postMessage(message, HOST_ORIGIN ?? "*");
}

/** A data attribute of element `id` as a number, or null. */
function numberOf(id, attribute = "value") {
  const v = document.getElementById(id)?.dataset[attribute];
  return v === undefined || v === "" ? null : Number(v);
}

/** What `bristlebot:state` tells: the settings by URL key and the read-outs. */
function snapshot() {
  const settings = Object.fromEntries([...new URLSearchParams(state.explorer.query())].map(([k, v]) => [k, v !== "" && Number.isFinite(Number(v)) ? Number(v) : v]));
  return {
    type: "bristlebot:state",
    settings,
    f_inv_hz: numberOf("f-inv"),
    f_inv_loaded_hz: numberOf("f-inv-loaded"),
    f_inv_full_hz: numberOf("f-inv-full"),
    mean_velocity_mm_s: numberOf("mean-velocity"),
    direction: document.getElementById("direction")?.dataset.value ?? null,
    chart: document.getElementById("chart")?.dataset.state ?? null,
  };
}

/** What the page runs after a change of settings (controls.js `changed`), given to `initEmbed`. */
let afterChange = () => {};

/** `bristlebot:set`: each setting in turn, as a typed value would be; the refused ones answered. */
function setFromHost(settings) {
  if (settings === null || typeof settings !== "object" || Array.isArray(settings)) {
    send({ type: "bristlebot:error", errors: [{ key: null, value: settings ?? null, error: "bristlebot:set needs settings: an object of URL keys and values, e.g. {k: 5}" }] });
    return;
  }
  const errors = [];
  for (const [key, given] of Object.entries(settings)) {
    const value = typeof given === "string" && given.trim() === "none" ? Infinity : typeof given === "string" && given.trim() !== "" ? Number(given) : given;
    if (typeof value !== "number" || Number.isNaN(value)) {
      errors.push({ key, value: given, error: `${key} = '${String(given)}' is not a number` });
      continue;
    }
    try {
      state.explorer.set(key, value);
    } catch (err) {
      errors.push({ key, value: given, error: String(err) });
    }
  }
  if (errors.length > 0) send({ type: "bristlebot:error", errors });
  afterChange();
}

/** A message from the host: obeyed only from the parent frame (and `origin=`). @param {MessageEvent} e */
function fromHost(e) {
  if (window.parent === window || e.source !== window.parent) return;
  if (HOST_ORIGIN !== null && e.origin !== HOST_ORIGIN) return;
  const m = e.data;
  if (m === null || typeof m !== "object" || state.explorer === null) return;
  if (m.type === "bristlebot:get") send(snapshot());
  else if (m.type === "bristlebot:set") setFromHost(m.settings);
  else if (m.type === "bristlebot:grow" && !FIT_FRAME && !growing) grow();
}

/**
 * In the embed: the bot's Pause and Step buttons beside the title (the line under the chart
 * they sat on goes, its other controls are the full explorer's), wrapping under it in a
 * narrow frame; their room goes to the chart and the bot.
 */
function placeAnimationButtons() {
  const actions = document.createElement("div");
  actions.className = "embed-actions";
  actions.append($("play"), $("step"));
  $("open-full").before(actions);
}

/**
 * Each control's label in its short wording ("Stiffness k" for "Bristle stiffness k")
 * where the long one does not fit the control's width, so that a label is shortened, not
 * cut; the long one wherever it fits.
 */
function shortenCutLabels() {
  for (const label of document.querySelectorAll(".control > label")) {
    if (label.querySelector(".label-short") === null) continue;
    label.classList.remove("short");
    if (label.scrollWidth > label.clientWidth + 0.5) label.classList.add("short");
  }
}

/**
 * While the content fits the frame the sentence under the bot is heard, not shown (the
 * bot's own line says the same in short), so that chart and bot keep their room; growing
 * with the content it is shown whole.
 */
function markFitMode() {
  $("sentence").classList.toggle("visually-hidden", !growing);
}

/** Size the chart by the width from now on, and post the content's height whenever it changes. */
function grow() {
  growing = true;
  markFitMode();
  markAllDirty();
  let last = -1;
  const post = () => {
    const height = contentHeight();
    if (height === last) return;
    last = height;
    send({ type: "bristlebot:height", height });
  };
  new ResizeObserver(post).observe(document.body);
  post();
}

/** Tell the host of the first ready chart, then of every settled change (polled). */
function watchState() {
  let told = "";
  let ready = false;
  setInterval(() => {
    if (state.explorer === null) return;
    const s = snapshot();
    if (s.chart !== "ready") return;
    if (!ready) {
      ready = true;
      send({ type: "bristlebot:ready" });
    }
    const key = JSON.stringify(s);
    if (key === told) return;
    told = key;
    send(s);
  }, STATE_POLL_MS);
}

/**
 * The forced theme, the embed's link, the host API and the height messages to a parent
 * frame; `changed` is run after the host sets settings.
 */
export function initEmbed(changed) {
  afterChange = changed;
  if (page.theme !== null) document.documentElement.dataset.theme = page.theme;
  $("open-full").hidden = !page.embed;
  if (page.embed) {
    placeAnimationButtons();
    new ResizeObserver(shortenCutLabels).observe($("controls"));
    markFitMode();
    // Chart and bot share out the frame's height.
    addEventListener("resize", () => (state.dirty.chart = state.dirty.bot = true));
  }
  if (window.parent === window) return;
  addEventListener("message", fromHost);
  watchState();
}
