// The design tools on the page: the full model's own inversion frequencies (`#f-inv-full`
// and the rings on the chart), refined in a Web Worker once the full-model curve is
// complete; then, in another worker, the sensitivities table (`#sensitivities`: +10% of
// each of k, alpha, L, M, mu); the target solver (`#target-f-inv`, `#target-param`,
// `#solve-target`, result in `#design-result`), also in a worker; and the pinned designs
// (pins.js). The numbers and sentences come from Rust (src/wasm/design.rs); this module
// starts the workers and moves their results. The frame loop calls `updateDesign` (which
// also binds the button on its first call).
import { $, state } from "./state.js";
import { guarded } from "./solver.js";
import { changed } from "./controls.js";
import { updatePins } from "./pins.js";
import { JOB, MSG } from "./protocol.js";
import { Lane, mayStart } from "./jobs.js";

/**
 * @typedef {import("./protocol.js").FromWorker} FromWorker
 */

/** The crossings' job and what it is for, private to this module. */
const crossings = {
  /** The job kind JOB.CROSSINGS (jobs.js): a fresh worker per job. */
  lane: new Lane(JOB.CROSSINGS, guarded((m) => receiveCrossings(m))),
  /** The running job's Explorer, curve and whether the sensitivities follow, or null. @type {any} */
  running: null,
  /**
   * The Explorer handle, curve id and curve revision the worker (or its result) is for:
   * the crossings are found again, without a new sweep, when the retry pass ends having
   * changed a point (`fullCurveRevision()`).
   */
  explorer: null,
  curveId: null,
  revision: null,
};

/** The sensitivities' job and the curve id (and Explorer) it is for, private to this module. */
const sensitivity = {
  /** The job kind JOB.SENSITIVITIES (jobs.js): a fresh worker per job. */
  lane: new Lane(JOB.SENSITIVITIES, guarded((m) => receiveSensitivities(m))),
  curveId: null,
  explorer: null,
};

/** The target solver's job (JOB.TARGET, a fresh worker per job) and what it is for. */
const solver = {
  lane: new Lane(JOB.TARGET, guarded((m) => receiveTarget(m))),
  /** The running job's query and parameter key, or null. @type {{query: string, key: string} | null} */
  running: null,
};

/** Whether `#solve-target` is bound (on the first frame with a solver). */
let bound = false;

/**
 * Render `#f-inv-full` from the read-out JSON of `Explorer.setFullCrossings` or
 * `fullCrossingsReadout`; `data-state="unavailable"` is set only where no worker can refine
 * the crossings (`startCrossings`).
 */
function showCrossings(json) {
  const r = JSON.parse(json);
  const el = $("f-inv-full");
  el.dataset.value = r.value === null ? "" : String(r.value);
  el.dataset.all = JSON.stringify(r.all);
  el.dataset.revision = r.revision === null ? "" : String(r.revision);
  el.textContent = r.text;
  delete el.dataset.state; // "unavailable" only while no worker refines the crossings
}

/**
 * Start refining the sign changes of the complete curve `curveId` at `revision` in a
 * worker; then the sensitivities, unless `sensitivitiesToo` is false (the crossings of a
 * retried curve: the sensitivities are solved from the settings, not from the curve).
 */
function startCrossings(curveId, revision, sensitivitiesToo = true) {
  const explorer = state.explorer;
  const changes = explorer.fullSignChanges();
  const query = explorer.query();
  crossings.running = { explorer, curveId, revision, sensitivitiesToo };
  if (!crossings.lane.run({ query, changes })) {
    crossings.running = null;
    $("f-inv-full").textContent = `cannot be computed in this browser: ${crossings.lane.refused}`;
    $("f-inv-full").dataset.state = "unavailable";
    // The sensitivities wait for the crossings, which will not come.
    if (sensitivitiesToo) tableState("unavailable", `cannot be computed in this browser: ${crossings.lane.refused}`);
  }
}

/** Stop the crossings' job (its curve is stale). */
function stopCrossings() {
  crossings.lane.stop();
  crossings.running = null;
}

/** An answer of the crossings' job. @param {FromWorker} m */
function receiveCrossings(m) {
  const job = crossings.running;
  if (job === null || state.explorer !== job.explorer) return;
  if (m.type === MSG.OUTCOMES && m.done === m.total) {
    showCrossings(job.explorer.setFullCrossings(job.curveId, job.revision, m.records));
    state.dirty.chart = true;
    stopCrossings();
    if (job.sensitivitiesToo) startSensitivities(job.curveId);
  } else if (m.type === MSG.OUTCOMES) {
    $("f-inv-full").textContent = `computing… (${m.done} of ${m.total} sign changes refined)`;
  } else if (m.type === MSG.FAILED) {
    $("f-inv-full").textContent = `could not be computed: ${m.error}`;
    stopCrossings();
    if (job.sensitivitiesToo) startSensitivities(job.curveId);
  }
}

/**
 * Once per animation frame: when the full-model curve (or the solver instance) changed,
 * drop the stale crossings; once the curve is complete and settled (`secondaryMayRun`),
 * refine its crossings; refine them again when the retry pass has changed the curve (its
 * revision).
 */
export function updateDesign() {
  const explorer = state.explorer;
  if (explorer === null) return;
  if (!bound) {
    bound = true;
    $("solve-target").addEventListener("click", guarded(solveTarget));
  }
  updatePins();
  const curveId = explorer.fullCurveId();
  if (crossings.explorer === explorer && crossings.curveId === curveId) {
    const revision = explorer.fullCurveRevision();
    if (crossings.revision === revision) return;
    // The retry pass ended and changed points: the same curve's crossings again (the
    // sensitivities, solved from the settings, stay; they start now only if the first
    // crossings had not finished).
    const sensitivitiesToo = crossings.running !== null;
    stopCrossings();
    crossings.revision = revision;
    showCrossings(explorer.fullCrossingsReadout());
    startCrossings(curveId, revision, sensitivitiesToo);
    return;
  }
  if (crossings.curveId !== null || crossings.explorer !== explorer) {
    stopCrossings();
    showCrossings(explorer.fullCrossingsReadout());
  }
  stopSensitivities();
  if (!state.fullCurveDone) {
    crossings.curveId = null;
    crossings.explorer = explorer;
    return;
  }
  // While a slider is dragged every curve is replaced within a few frames, and a crossings
  // worker started for each would take a core from the sweep workers: wait until the
  // complete curve has settled.
  if (!mayStart(JOB.CROSSINGS)) return;
  crossings.explorer = explorer;
  crossings.curveId = curveId;
  crossings.revision = explorer.fullCurveRevision();
  startCrossings(curveId, crossings.revision);
}

/** The sensitivities table's state and its status line. */
function tableState(name, text) {
  $("sensitivities").dataset.state = name;
  $("sensitivities-status").textContent = text;
}

/** Drop the sensitivities of an older curve (the worker stops, the table waits). */
function stopSensitivities() {
  sensitivity.lane.stop();
  if (sensitivity.curveId === null && $("sensitivities").dataset.state === "waiting") return;
  sensitivity.curveId = null;
  $("sensitivities-body").replaceChildren();
  tableState("waiting", "computed once the full model's crossings are known…");
}

/** Start the sensitivities of the complete curve `curveId` in a worker. @param {string} curveId */
function startSensitivities(curveId) {
  const explorer = state.explorer;
  if (!sensitivity.lane.run({ query: explorer.query() })) {
    tableState("unavailable", `cannot be computed in this browser: ${sensitivity.lane.refused}`);
    return;
  }
  sensitivity.curveId = curveId;
  sensitivity.explorer = explorer;
  tableState("computing", "computing… (the design itself)");
}

/** An answer of the sensitivities' job. @param {FromWorker} m */
function receiveSensitivities(m) {
  const explorer = sensitivity.explorer;
  if (state.explorer !== explorer || explorer.fullCurveId() !== sensitivity.curveId) return;
  if (m.type === MSG.PROGRESS) {
    tableState("computing", `computing… (${m.progress.done} of ${m.progress.total} designs solved)`);
  } else if (m.type === MSG.RESULT) {
    sensitivity.lane.stop();
    showSensitivities(m.result);
  } else if (m.type === MSG.FAILED) {
    sensitivity.lane.stop();
    tableState("failed", `could not be computed: ${m.error}`);
  }
}

/** A table cell with `text`, its full-precision number in `data-value` (empty when none). */
function cell(text, value, key) {
  const td = document.createElement("td");
  td.textContent = text;
  td.dataset.value = value === null || value === undefined ? "" : String(value);
  if (key) td.dataset.key = key;
  return td;
}

/** "15.31 Hz (+3.86%)" for a change {value, change, percent} in `unit`. */
function changeText(c, unit, digits) {
  if (c.value === null) return "none";
  const pct = c.percent === null ? "" : ` (${c.percent >= 0 ? "+" : "−"}${fmt(Math.abs(c.percent), 3)}%)`;
  return `${fmt(c.value, digits)} ${unit}${pct}`;
}

/** Fill `#sensitivities` from the worker's table (`report::sensitivity` JSON). */
function showSensitivities(r) {
  const body = $("sensitivities-body");
  body.replaceChildren();
  const base = document.createElement("tr");
  base.dataset.parameter = "base";
  const th = document.createElement("th");
  th.scope = "row";
  th.textContent = "this design";
  const peak = r.base.peak;
  const back = r.base.peak_backward;
  base.append(
    th,
    cell(`${fmt(r.base.f_inv_loaded_hz, 5)} Hz`, r.base.f_inv_loaded_hz, "f_inv_loaded_hz"),
    cell(r.base.first_crossing_hz === null ? "none" : `${fmt(r.base.first_crossing_hz, 5)} Hz`, r.base.first_crossing_hz, "first_crossing_hz"),
    cell(peak === null ? "no forward motion" : `${fmt(peak.speed_mm_s, 4)} mm/s at ${fmt(peak.f_hz, 4)} Hz`, peak?.speed_mm_s, "peak_speed_mm_s"),
    cell(back === null ? "no backward motion" : `${fmt(back.speed_mm_s, 4)} mm/s at ${fmt(back.f_hz, 4)} Hz`, back?.speed_mm_s, "peak_backward_speed_mm_s"),
  );
  body.append(base);
  for (const row of r.rows) {
    const tr = document.createElement("tr");
    tr.dataset.parameter = row.parameter;
    tr.dataset.outcome = row.outcome;
    const head = document.createElement("th");
    head.scope = "row";
    head.textContent = `${row.parameter} +10% (${fmt(row.from, 4)} → ${fmt(row.to, 4)} ${row.unit})`;
    tr.append(head);
    if (row.outcome === "computed") {
      tr.append(
        cell(changeText(row.f_inv_loaded_hz, "Hz", 5), row.f_inv_loaded_hz.value, "f_inv_loaded_hz"),
        cell(changeText(row.first_crossing_hz, "Hz", 5), row.first_crossing_hz.value, "first_crossing_hz"),
        cell(changeText(row.peak_speed_mm_s, "mm/s", 4), row.peak_speed_mm_s.value, "peak_speed_mm_s"),
        cell(changeText(row.peak_backward_speed_mm_s, "mm/s", 4), row.peak_backward_speed_mm_s.value, "peak_backward_speed_mm_s"),
      );
    } else {
      const td = cell(row.text, null, "reason");
      td.colSpan = 4;
      tr.append(td);
    }
    body.append(tr);
  }
  tableState("ready", `+${r.step_percent}% of each parameter, the others kept; over ${fmt(r.f_min_hz, 4)}–${fmt(r.f_max_hz, 4)} Hz at the held amplitude (${r.evaluations} orbits solved at reference accuracy)`);
}

/** `v` to `digits` significant digits. */
function fmt(v, digits) {
  return Number.isFinite(v) ? String(Number(v.toPrecision(digits))) : "–";
}

/** Show the solver's result in `#design-result` and apply its answer; list every solution. */
function solved(result, key) {
  const out = $("design-result");
  const list = $("design-solutions");
  list.replaceChildren();
  if (!result.ok) {
    out.dataset.state = "unreachable";
    out.dataset.reachable = JSON.stringify(result.reachable_hz ?? null);
    out.textContent = result.reason;
    return;
  }
  out.dataset.state = "solved";
  out.dataset.value = String(result.value);
  out.dataset.crossing = String(result.crossing_hz);
  out.dataset.solutions = String(result.solutions.length);
  const formula = (v, which) => (v === null ? `no ${key} puts ${which} there` : `${which} puts it there at ${key} = ${fmt(v, 5)}`);
  const others = result.solutions.length > 1 ? ` ${result.solutions.length} values of ${key} make the full model cross there (below); this one is applied.` : "";
  out.textContent = `${result.text}.${others} For comparison, ${formula(result.paper_value, "the paper's formula")}; ${formula(result.loaded_value, "the loaded formula")}.`;
  if (result.solutions.length > 1) {
    for (const s of result.solutions) list.append(solutionItem(s, result, key));
  }
  list.hidden = result.solutions.length <= 1;
  state.explorer.set(result.key, result.value);
  changed();
}

/**
 * One solution of the target solver as a list item: its value, caveats and warnings, and
 * a button that applies it.
 */
function solutionItem(s, result, key) {
  const li = document.createElement("li");
  li.dataset.value = String(s.value);
  li.dataset.warnings = String(s.warnings.length);
  const speed = (v, f) => `${v === null ? "no motion in contact" : `${fmt(v, 3)} mm/s`} at ${fmt(f, 4)} Hz`;
  const text = document.createElement("span");
  text.textContent = `${key} = ${fmt(s.value, 6)} ${result.unit}: bristles at ${fmt(s.loaded_angle_deg, 3)}° under the weight, ε = ${fmt(s.epsilon, 3)}, smallest normal force n_min = ${s.n_min === null ? "–" : fmt(s.n_min, 3)}; ${speed(s.speed_mm_s[0], s.speed_f_hz[0])}, ${speed(s.speed_mm_s[1], s.speed_f_hz[1])}`;
  li.append(text);
  for (const w of s.warnings) {
    const warn = document.createElement("strong");
    warn.className = "design-warning";
    warn.textContent = ` Caution: ${w}.`;
    li.append(warn);
  }
  const apply = document.createElement("button");
  apply.type = "button";
  apply.textContent = s.value === result.value ? "Applied" : "Apply";
  apply.disabled = s.value === result.value;
  apply.addEventListener("click", () => {
    state.explorer.set(result.key, s.value);
    for (const b of /** @type {NodeListOf<HTMLButtonElement>} */ ($("design-solutions").querySelectorAll("button"))) {
      b.disabled = false;
      b.textContent = "Apply";
    }
    apply.disabled = true;
    apply.textContent = "Applied";
    $("design-result").dataset.value = String(s.value);
    changed();
  });
  li.append(" ", apply);
  return li;
}

/** Run the target solver in a worker for the current settings. */
function solveTarget() {
  const out = $("design-result");
  const key = /** @type {HTMLSelectElement} */ ($("target-param")).value;
  const targetHz = Number(/** @type {HTMLInputElement} */ ($("target-f-inv")).value);
  const query = state.explorer.query();
  solver.running = { query, key };
  if (!solver.lane.run({ query, parameter: key, targetHz })) {
    solver.running = null;
    out.dataset.state = "failed";
    out.textContent = `not available: ${solver.lane.refused}`;
    return;
  }
  out.dataset.state = "solving";
  out.textContent = "solving… (0 orbits)";
  $("design-solutions").replaceChildren();
  $("design-solutions").hidden = true;
  /** @type {HTMLButtonElement} */ ($("solve-target")).disabled = true;
}

/** The target solver's job ended: its worker stops, the button is free again. */
function finishTarget() {
  solver.lane.stop();
  solver.running = null;
  /** @type {HTMLButtonElement} */ ($("solve-target")).disabled = false;
}

/** An answer of the target solver's job. @param {FromWorker} m */
function receiveTarget(m) {
  const job = solver.running;
  if (job === null) return;
  const out = $("design-result");
  if (m.type === MSG.PROGRESS) {
    out.textContent = `solving… (${m.progress.phase}, ${m.progress.evaluations} orbits)`;
  } else if (m.type === MSG.RESULT) {
    finishTarget();
    if (state.explorer.query() !== job.query) {
      out.dataset.state = "stale";
      out.textContent = "The settings changed while solving: solve again.";
      return;
    }
    solved(m.result, job.key);
  } else if (m.type === MSG.FAILED) {
    finishTarget();
    out.dataset.state = "failed";
    out.textContent = m.error;
  }
}
