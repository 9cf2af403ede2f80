// The design tools on the page: the full model's own inversion frequencies (`#f-inv-full`
// and the rings on the chart), refined in a Web Worker once the full-model curve is
// complete, and the target solver (`#target-f-inv`, `#target-param`, `#solve-target`,
// result in `#design-result`), also in a worker. The numbers and sentences come from Rust
// (src/wasm/design.rs); this module starts the workers and moves their results. The
// frame loop calls `updateDesign` (which also binds the button on its first call).
import { $, state } from "./state.js";
import { compiledModule, guarded } from "./solver.js";
import { changed } from "./controls.js";

/**
 * How long (ms) a complete curve must stay the current one before its crossings are
 * refined: while a slider is dragged every curve is replaced within a few frames, and a
 * crossings worker started for each would take a core from the sweep workers.
 */
const CROSSINGS_DELAY_MS = 250;

/** The crossings' worker and what it is for, private to this module. */
const crossings = {
  worker: null,
  /** The complete curve waiting for CROSSINGS_DELAY_MS: {curveId, since (ms)}, or null. */
  waiting: null,
  /** The Explorer handle and curve id the worker (or its result) is for. */
  explorer: null,
  curveId: null,
};

/** The target solver's worker, while it runs. */
const solver = { worker: null };

/** Whether `#solve-target` is bound (on the first frame with a solver). */
let bound = false;

function newWorker() {
  return new Worker(new URL("../design-worker.js", import.meta.url), { type: "module" });
}

/** Render `#f-inv-full` from the read-out JSON of `Explorer.setFullCrossings` or `fullCrossingsReadout`. */
function showCrossings(json) {
  const r = JSON.parse(json);
  const el = $("f-inv-full");
  el.dataset.value = r.value === null ? "" : String(r.value);
  el.dataset.all = JSON.stringify(r.all);
  el.textContent = r.text;
}

/** Start refining the sign changes of the complete curve `curveId` in a worker. */
function startCrossings(curveId) {
  const explorer = state.explorer;
  const changes = explorer.fullSignChanges();
  const query = explorer.query();
  let worker;
  try {
    worker = newWorker();
  } catch (err) {
    $("f-inv-full").textContent = `not available: ${err}`;
    return;
  }
  crossings.worker = worker;
  worker.onmessage = guarded((e) => {
    const m = e.data;
    if (crossings.worker !== worker || state.explorer !== explorer) return;
    if (m.type === "outcomes" && m.done === m.total) {
      showCrossings(explorer.setFullCrossings(curveId, m.records));
      state.dirty.chart = true;
      worker.terminate();
      crossings.worker = null;
    } else if (m.type === "outcomes") {
      $("f-inv-full").textContent = `computing… (${m.done} of ${m.total} sign changes refined)`;
    } else if (m.type === "failed") {
      $("f-inv-full").textContent = `could not be computed: ${m.error}`;
      worker.terminate();
      crossings.worker = null;
    }
  });
  worker.postMessage({ type: "crossings", module: compiledModule(), query, changes });
}

/**
 * Once per animation frame: when the full-model curve (or the solver instance) changed,
 * drop the stale crossings; once the curve is complete, refine its crossings.
 */
export function updateDesign() {
  const explorer = state.explorer;
  if (explorer === null) return;
  if (!bound) {
    bound = true;
    $("solve-target").addEventListener("click", guarded(solveTarget));
  }
  const curveId = explorer.fullCurveId();
  if (crossings.explorer === explorer && crossings.curveId === curveId) return;
  if (crossings.curveId !== null || crossings.explorer !== explorer) {
    crossings.worker?.terminate();
    crossings.worker = null;
    showCrossings(explorer.fullCrossingsReadout());
  }
  if (!state.fullCurveDone) {
    crossings.curveId = null;
    crossings.explorer = explorer;
    crossings.waiting = null;
    return;
  }
  const now = performance.now();
  if (crossings.waiting?.curveId !== curveId) crossings.waiting = { curveId, since: now };
  if (now - crossings.waiting.since < CROSSINGS_DELAY_MS) return;
  crossings.waiting = null;
  crossings.explorer = explorer;
  crossings.curveId = curveId;
  startCrossings(curveId);
}

/** `v` to `digits` significant digits. */
function fmt(v, digits) {
  return Number.isFinite(v) ? String(Number(v.toPrecision(digits))) : "–";
}

/** Show the solver's result in `#design-result` and apply a solved value. */
function solved(result, key) {
  const out = $("design-result");
  if (!result.ok) {
    out.dataset.state = "unreachable";
    out.dataset.reachable = JSON.stringify(result.reachable_hz ?? null);
    out.textContent = result.reason;
    return;
  }
  out.dataset.state = "solved";
  out.dataset.value = String(result.value);
  out.dataset.crossing = String(result.crossing_hz);
  const formula = (v) => (v === null ? "out of reach" : fmt(v, 5));
  out.textContent = `${result.text}. The paper's formula would have asked for ${key} = ${formula(result.paper_value)}, the loaded formula for ${formula(result.loaded_value)}.`;
  state.explorer.set(result.key, result.value);
  changed();
}

/** Run the target solver in a worker for the current settings. */
function solveTarget() {
  const out = $("design-result");
  const key = $("target-param").value;
  const targetHz = Number($("target-f-inv").value);
  const query = state.explorer.query();
  solver.worker?.terminate();
  let worker;
  try {
    worker = newWorker();
  } catch (err) {
    out.dataset.state = "failed";
    out.textContent = `not available: ${err}`;
    return;
  }
  solver.worker = worker;
  out.dataset.state = "solving";
  out.textContent = "solving… (0 orbits)";
  const button = $("solve-target");
  button.disabled = true;
  const finish = () => {
    worker.terminate();
    if (solver.worker === worker) solver.worker = null;
    button.disabled = false;
  };
  worker.onmessage = guarded((e) => {
    const m = e.data;
    if (solver.worker !== worker) return;
    if (m.type === "progress") {
      out.textContent = `solving… (${m.phase}, ${m.evaluations} orbits)`;
    } else if (m.type === "solved") {
      finish();
      if (state.explorer.query() !== query) {
        out.dataset.state = "stale";
        out.textContent = "The settings changed while solving: solve again.";
        return;
      }
      solved(m.result, key);
    } else if (m.type === "failed") {
      finish();
      out.dataset.state = "failed";
      out.textContent = m.error;
    }
  });
  worker.postMessage({ type: "solve", module: compiledModule(), query, parameter: key, targetHz });
}

