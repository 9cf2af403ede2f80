// The read-outs under the chart and the live-region announcement, from the Explorer's
// read-outs JSON, which carries each read-out's text and its full-precision `data-value`.
import { $ } from "./state.js";
import { updateBranches } from "./branches.js";
import { updateHoppingPoint } from "./hopping-point.js";

/**
 * Render every read-out from `json`, the string `Explorer.readouts()` returns: each entry
 * of `shown` gives an element's id, its `data-value`, its text and (for the full model's
 * speed) its `data-state`, all made in Rust; then the sentence and the live-region
 * announcement. This is the only place that knows the read-outs JSON.
 */
export function renderReadouts(json) {
  const r = JSON.parse(json);
  for (const out of r.shown) {
    const el = $(out.id);
    el.dataset.value = out.value === null ? "" : String(out.value);
    el.textContent = out.text;
    if (out.state !== null) el.dataset.state = out.state;
  }
  $("sentence").textContent = r.sentence;
  announce(r.announcement);
  // Where two stable orbits coexist at f: `#coexistence` (and its job, if f needs one).
  updateBranches();
  // Where the point loses contact: the motion the bot hops in, from a worker.
  updateHoppingPoint(renderReadouts);
}

/** The live region's pending announcement and the last one made. */
const live = { timer: null, lastText: "" };

/** Tell screen-reader users about the direction and speed, once they settle. */
function announce(text) {
  clearTimeout(live.timer);
  live.timer = setTimeout(() => {
    if (text !== live.lastText) {
      $("live").textContent = text;
      live.lastText = text;
    }
  }, 600);
}
