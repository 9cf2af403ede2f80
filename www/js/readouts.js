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
  // The technical words (the model used, the solver's own message) behind "details".
  $("sentence-details").hidden = r.sentence_detail === null;
  $("sentence-detail").textContent = r.sentence_detail ?? "";
  renderLimit(r.limit);
  announce(r.announcement);
  // Where two stable orbits coexist at f: `#coexistence` (and its job, if f needs one).
  updateBranches();
  // Where the point loses contact: the motion the bot hops in, from a worker.
  updateHoppingPoint(renderReadouts);
}

/**
 * `#model-limit`, under the bot: where a limit of the model leaves the bot without a
 * motion, its plain sentence (also the read-outs' sentence), the technical detail behind a
 * click and, where a
 * setting continues past it, the button that sets it (`#continue-friction-limit`, its
 * `data-key` and `data-value` from Rust). `data-kind` names the limit (empty: none).
 */
function renderLimit(limit) {
  const box = $("model-limit");
  box.hidden = limit === null;
  box.dataset.kind = limit === null ? "" : limit.kind;
  if (limit === null) return;
  $("model-limit-sentence").textContent = limit.sentence;
  $("model-limit-detail").textContent = limit.detail;
  const offer = limit.suggestion;
  $("model-limit-offer").hidden = offer === null;
  const button = $("continue-friction-limit");
  button.dataset.key = offer === null ? "" : offer.key;
  button.dataset.value = offer === null ? "" : String(offer.value);
  $("continue-friction-limit-value").textContent = offer === null ? "" : String(offer.value);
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
