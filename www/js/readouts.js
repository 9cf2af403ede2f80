// The read-outs under the chart and the live-region announcement, from the Explorer's
// read-outs JSON. Every read-out carries its full-precision number in `data-value`.
import { $ } from "./state.js";

/** A number in 6 significant digits without trailing zeros, as in the number fields. */
export function trim(v) {
  return Number.isFinite(v) ? String(Number(v.toPrecision(6))) : "";
}

/** A number for display: `digits` significant digits, exponent form when very small or large. */
export function fmt(v, digits = 4) {
  if (!Number.isFinite(v)) return "–";
  const a = Math.abs(v);
  if (a !== 0 && (a < 1e-3 || a >= 1e5)) return v.toExponential(digits - 1);
  return v.toPrecision(digits);
}

function setOut(id, value, text) {
  const el = $(id);
  el.dataset.value = value === null || value === undefined ? "" : String(value);
  el.textContent = text;
}

/**
 * Render every read-out from `json`, the string `Explorer.readouts()` returns: the values
 * into `data-value`, the text for people, the sentence, and the live-region announcement.
 * This is the only place that knows the read-outs JSON.
 */
export function renderReadouts(json) {
  const r = JSON.parse(json);
  setOut("f-inv", r.f_inv_hz, `${r.f_inv_hz.toFixed(2)} Hz`);
  setOut("f-inv-loaded", r.f_inv_loaded_hz, `${r.f_inv_loaded_hz.toFixed(2)} Hz`);
  setOut("w-star", r.w_star, `${fmt(r.w_star)}  (η²w* → ${fmt(r.w_star_velocity_mm_s, 3)} mm/s)`);
  setOut("w-star-loaded", r.w_star_loaded, `${fmt(r.w_star_loaded)}  (→ ${fmt(r.w_star_loaded_velocity_mm_s, 3)} mm/s)`);
  const full = r.full;
  if (full.status === "ok") {
    setOut("mean-velocity", full.mean_velocity_mm_s, `${fmt(full.mean_velocity_mm_s, 3)} mm/s`);
    $("mean-velocity").dataset.state = "ok";
  } else {
    setOut("mean-velocity", null, full.status === "contact_lost" ? "contact lost" : "not converged");
    $("mean-velocity").dataset.state = full.status;
  }
  setOut("direction", r.direction.replace(" ", "-"), r.direction);
  setOut("eta-readout", r.eta, fmt(r.eta, 4));
  setOut("amplitude-readout", r.amplitude_mm, `${fmt(r.amplitude_mm, 4)} mm`);
  $("eps-readout").textContent = r.epsilon.toPrecision(3);
  $("alpha-e-readout").textContent = r.loaded_angle_deg.toFixed(2);
  announce(full.status === "ok"
    ? `Moving ${r.direction} at ${fmt(Math.abs(full.mean_velocity_mm_s), 2)} millimetres per second at ${trim(r.f_hz)} hertz.`
    : full.status === "contact_lost"
      ? `Contact lost at ${trim(r.f_hz)} hertz: the bot would hop.`
      : `At ${trim(r.f_hz)} hertz the full model found no periodic motion.`);
  if (full.n_min === null) setOut("n-min", null, full.status === "contact_lost" ? "≤ 0 (contact lost)" : "–");
  else setOut("n-min", full.n_min, full.status === "contact_lost" ? `${fmt(full.n_min, 4)} (contact lost)` : fmt(full.n_min, 4));
  $("sentence").textContent = r.sentence;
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
