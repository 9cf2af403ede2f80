// Embedding (`?embed=1`): the chart gives way so that the page fits its frame, a link to
// the full explorer with the same state, a forced theme (`?theme=light|dark`, any page),
// and the page's content height posted to the parent so a host can size the frame.
import { $, page } from "./state.js";
import { shareUrl } from "./share.js";

/** Smallest and largest chart height in the embed (CSS px). */
const EMBED_CHART_MIN = 140;
const EMBED_CHART_MAX = 260;

/** The page's content height (CSS px): the bottom of the body's last box. */
function contentHeight() {
  return Math.ceil(document.body.getBoundingClientRect().height);
}

/**
 * Size the embed's chart canvas so that the whole page fits the frame's height: the chart
 * takes what the other parts leave (within EMBED_CHART_MIN..EMBED_CHART_MAX), and at most
 * 0.31 of its width. `size(canvas, aspect, minH, maxH)` sizes a canvas.
 */
export function fitEmbed(canvas, size) {
  const width = canvas.parentElement.clientWidth || 600;
  const current = canvas.clientHeight;
  const others = contentHeight() - current;
  const room = window.innerHeight - others - 2;
  const h = Math.max(EMBED_CHART_MIN, Math.min(EMBED_CHART_MAX, Math.round(width * 0.31), room));
  size(canvas, h / width, h, h);
}

/** In the embed: point the "open in the full explorer" link at the current state. */
export function updateFullLink() {
  if (!page.embed) return;
  $("open-full", HTMLAnchorElement).href = shareUrl(false);
}

/** The forced theme, the embed's link, and the height messages to a parent frame. */
export function initEmbed() {
  if (page.theme !== null) document.documentElement.dataset.theme = page.theme;
  $("open-full").hidden = !page.embed;
  if (window.parent === window) return;
  let last = -1;
  const post = () => {
    const height = contentHeight();
    if (height === last) return;
    last = height;
    window.parent.postMessage({ type: "bristlebot:height", height }, "*");
  };
  new ResizeObserver(post).observe(document.body);
  post();
}
