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

/** Smallest and largest chart height in the embed (CSS px). */
const EMBED_CHART_MIN = 140;
const EMBED_CHART_MAX = 260;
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
 * Size the embed's chart canvas: a height of 0.31 of its width within
 * EMBED_CHART_MIN..EMBED_CHART_MAX, and while the content fits the frame at most what the
 * other parts leave of the frame's height. `size(canvas, aspect, minH, maxH)` sizes a canvas.
 */
export function fitEmbed(canvas, size) {
  const width = canvas.parentElement.clientWidth || 600;
  const byWidth = Math.round(width * 0.31);
  let h = Math.max(EMBED_CHART_MIN, Math.min(EMBED_CHART_MAX, byWidth));
  if (!growing) {
    const others = contentHeight() - canvas.clientHeight;
    const room = window.innerHeight - others - 2;
    h = Math.max(EMBED_CHART_MIN, Math.min(h, room));
  }
  size(canvas, h / width, h, h);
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

/** Size the chart by the width from now on, and post the content's height whenever it changes. */
function grow() {
  growing = true;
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
  if (window.parent === window) return;
  addEventListener("message", fromHost);
  watchState();
}
