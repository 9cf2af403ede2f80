// The speed optimiser's panel (#optimizer-result and its controls): the fastest forward or
// backward drift at a frequency (or the slowest point of a band) over one to three chosen
// parameters within ranges, with the constraints set in the panel, solved in a Web Worker
// of the design tools (JOB.OPTIMIZE, www/design-worker.js, `optimize` in
// src/wasm/optimize.rs). The panel shows the search's progress (a grid scan, then local
// refinements), can cancel it (the worker is terminated), and applies the answer's values
// to the settings. The answer is kept in `state.optimum` for the design map (map.js),
// which marks it. The frame loop calls `updateOptimizer`, which builds the parameter rows
// and binds the buttons on its first call.
import { $, $input, state } from "./state.js";
import { guarded } from "./solver.js";
import { changed } from "./controls.js";
import { JOB, MSG } from "./protocol.js";
import { Lane } from "./jobs.js";

/** The parameters the optimiser may change (URL keys), in the order of the rows. */
const PARAMETERS = ["k", "alpha", "L", "M", "mu", "eta", "mus"];
/** The rows ticked at first. */
const FIRST_CHOICE = new Set(["k", "alpha"]);
/** Most parameters changed at once. */
const MAX_CHANGED = 3;
/** The share of the progress bar the scan fills (the refinements fill the rest). */
const SCAN_SHARE = 0.7;

/** The panel's job and answer, private to this module. */
const opt = {
  lane: new Lane(JOB.OPTIMIZE, guarded((m) => receive(m))),
  /** The running job's query and request, or null. @type {{query: string, request: any} | null} */
  running: null,
  /** The last answer's values by URL key, or null. @type {Record<string, number> | null} */
  values: null,
  bound: false,
};

/** Three significant digits, or "–". */
function fmt(v, digits = 4) {
  return Number.isFinite(v) ? String(Number(v.toPrecision(digits))) : "–";
}

/** Say `text` in the result line, with its state `data-state`. */
function say(stateName, text) {
  const out = $("optimizer-result");
  out.dataset.state = stateName;
  out.textContent = text;
}

/** The parameter rows: a tick box and the range's two ends, each defaulting to the slider's range. */
function buildRows() {
  const body = $("opt-vary-body");
  body.replaceChildren();
  for (const key of PARAMETERS) {
    const s = state.registry.find((r) => r.url_key === key);
    if (s === undefined || s.slider === null) continue;
    const row = document.createElement("tr");
    row.dataset.key = key;
    const name = document.createElement("td");
    const label = document.createElement("label");
    const box = document.createElement("input");
    box.type = "checkbox";
    box.id = `opt-vary-${key}`;
    box.checked = FIRST_CHOICE.has(key);
    box.addEventListener("change", limitChoice);
    label.append(box, ` ${s.short_name} ${s.symbol}${s.unit_sign ? ` (${s.unit_sign})` : ""}`);
    name.append(label);
    row.append(name);
    for (const [end, value] of [["from", s.slider.min], ["to", s.slider.max]]) {
      const cell = document.createElement("td");
      const input = document.createElement("input");
      input.type = "number";
      input.step = "any";
      input.id = `opt-${end}-${key}`;
      input.value = String(value);
      input.setAttribute("aria-label", `${s.label}: ${end}`);
      input.addEventListener("change", () => {
        // Changing an end ticks the row (when a row may still be ticked).
        if (!box.checked && !box.disabled) {
          box.checked = true;
          limitChoice();
        }
      });
      cell.append(input);
      row.append(cell);
    }
    body.append(row);
  }
  limitChoice();
}

/** At most MAX_CHANGED rows may be ticked: the others are disabled while three are. */
function limitChoice() {
  const boxes = [...document.querySelectorAll("#opt-vary-body input[type=checkbox]")].map((b) => /** @type {HTMLInputElement} */ (b));
  const ticked = boxes.filter((b) => b.checked).length;
  for (const b of boxes) b.disabled = !b.checked && ticked >= MAX_CHANGED;
}

/** The request of the panel's controls (see `optimize` in src/wasm/optimize.rs). */
function request() {
  const vary = PARAMETERS.filter((key) => document.getElementById(`opt-vary-${key}`)?.matches(":checked")).map((key) => ({
    key,
    from: Number($input(`opt-from-${key}`).value),
    to: Number($input(`opt-to-${key}`).value),
  }));
  const f = Number($input("opt-freq").value);
  const band = $input("opt-band").checked;
  return {
    objective: /** @type {HTMLSelectElement} */ ($("opt-objective")).value,
    at_hz: band ? null : f,
    band_hz: band ? [f, Number($input("opt-freq-to").value)] : null,
    vary,
    contact_margin: $input("opt-hopping").checked ? null : Number($input("opt-margin").value),
    max_loaded_angle_deg: Number($input("opt-angle").value),
  };
}

/** Start the search for the current settings. */
function run() {
  const r = request();
  if (r.vary.length === 0) {
    say("failed", "Tick one to three parameters to change.");
    return;
  }
  const query = state.explorer.query();
  opt.running = { query, request: r };
  if (!opt.lane.run({ query, request: JSON.stringify(r) })) {
    opt.running = null;
    say("failed", `not available: ${opt.lane.refused}`);
    return;
  }
  busy(true);
  say("running", "searching… (0 designs tried)");
}

/** The buttons and the progress bar while a search runs (or not). */
function busy(running) {
  /** @type {HTMLButtonElement} */ ($("opt-run")).disabled = running;
  /** @type {HTMLButtonElement} */ ($("opt-cancel")).disabled = !running;
  const bar = /** @type {HTMLProgressElement} */ ($("opt-progress"));
  bar.hidden = !running;
  if (running) {
    bar.value = 0;
    /** @type {HTMLButtonElement} */ ($("opt-apply")).disabled = true;
  }
}

/** Stop the running search (its worker is terminated). */
function cancel() {
  opt.lane.stop();
  opt.running = null;
  busy(false);
  say("cancelled", "Cancelled.");
}

/** A progress report: the bar and the line. @param {any} p */
function showProgress(p) {
  const bar = /** @type {HTMLProgressElement} */ ($("opt-progress"));
  const scan = p.scan_total > 0 ? p.scanned / p.scan_total : 0;
  const refined = p.local_total > 0 ? p.refined / p.local_total : 0;
  bar.value = p.phase === "scanning" ? SCAN_SHARE * scan : SCAN_SHARE + (1 - SCAN_SHARE) * refined;
  const best = p.best_speed_mm_s === null ? "" : `, fastest so far ${fmt(Math.abs(p.best_speed_mm_s), 3)} mm/s`;
  const what = p.phase === "scanning" ? `scanning the range: ${p.scanned} of ${p.scan_total} designs` : p.phase === "refining" ? `refining the best spots: ${Math.min(p.refined + 1, p.local_total)} of ${p.local_total}` : "checking the answer";
  say("running", `${what} (${p.orbits_solved} orbits solved${best})…`);
}

/** The search's answer. @param {any} result @param {{query: string, request: any}} job */
function showResult(result, job) {
  if (!result.ok) {
    opt.values = null;
    state.optimum = null;
    say("infeasible", `${result.reason}.`);
    return;
  }
  const o = result.optimum;
  opt.values = Object.fromEntries(o.values.map((v) => [v.key, v.value]));
  const q = new URLSearchParams(job.query);
  for (const [k, v] of Object.entries(opt.values)) q.set(k, String(v));
  // At one frequency, the answer is a design at that frequency (a map over f marks it there).
  if (job.request.at_hz !== null) q.set("f", String(job.request.at_hz));
  state.optimum = { query: q.toString(), values: opt.values };
  const out = $("optimizer-result");
  out.dataset.speed = String(o.speed_mm_s);
  out.dataset.values = JSON.stringify(opt.values);
  out.dataset.orbits = String(o.orbits_solved);
  out.dataset.active = JSON.stringify(o.active_constraints.map((/** @type {any} */ c) => c.constraint));
  const contact = o.n_min === null ? "it hops" : `smallest normal force ${fmt(o.n_min, 3)} of its weight`;
  const limits = result.active.length > 0 ? ` It presses against: ${result.active.join("; ")}.` : " No constraint holds it back: it is a free optimum inside the ranges.";
  const warnings = o.warnings.map((/** @type {string} */ w) => ` Caution: ${w}.`).join("");
  say("solved", `${o.text} (${contact}; bristles at ${fmt(o.loaded_angle_deg, 3)}° under the weight).${limits}${warnings} ${o.orbits_solved} orbits solved; the best grid point gave ${fmt(Math.abs(o.scan.best_speed_mm_s), 4)} mm/s.`);
  /** @type {HTMLButtonElement} */ ($("opt-apply")).disabled = false;
}

/** Set the answer's values. */
function apply() {
  if (opt.values === null) return;
  for (const [key, value] of Object.entries(opt.values)) state.explorer.set(key, value);
  changed();
}

/** A message of the search's worker. @param {import("./protocol.js").FromWorker} m */
function receive(m) {
  const job = opt.running;
  if (job === null) return;
  if (m.type === MSG.PROGRESS) showProgress(m.progress);
  else if (m.type === MSG.RESULT) {
    opt.lane.stop();
    opt.running = null;
    busy(false);
    showResult(m.result, job);
  } else if (m.type === MSG.FAILED) {
    opt.lane.stop();
    opt.running = null;
    busy(false);
    say("failed", m.error);
  }
}

/** Once per frame: build the rows and bind the controls on the first frame with a solver. */
export function updateOptimizer() {
  if (state.explorer === null || opt.bound) return;
  opt.bound = true;
  buildRows();
  $input("opt-freq").value = new URLSearchParams(state.explorer.query()).get("f") ?? "50";
  $("opt-band").addEventListener("change", () => ($input("opt-freq-to").disabled = !$input("opt-band").checked));
  $("opt-hopping").addEventListener("change", () => ($input("opt-margin").disabled = $input("opt-hopping").checked));
  $("opt-run").addEventListener("click", guarded(run));
  $("opt-cancel").addEventListener("click", guarded(cancel));
  $("opt-apply").addEventListener("click", guarded(apply));
}
