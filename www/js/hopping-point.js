// The current point's hybrid-model motion on the page: where the current setting loses
// contact, a Web Worker (hopping-worker.js) finds the motion the bot hops in and the
// Explorer takes it (setHybridPoint): the read-outs say "hopping", the bot leaves the
// shaker, the time series shades the flights. Until it arrives the read-outs say that
// contact is lost, and `#direction` carries data-hybrid="computing" (then "ready";
// "none" where nothing is to be found). Without workers the search runs on the main
// thread in a task of its own after the input. The numbers come from Rust
// (src/explorer/current_hybrid.rs); this module only moves them.
import { $, state } from "./state.js";
import { guarded, startModuleWorker } from "./solver.js";

/** The worker and the job it runs, private to this module. */
const hopping = {
  worker: null,
  /** Counts the jobs posted: only the latest one's result is taken. */
  generation: 0,
  /** What the latest job is for: the Explorer handle and its query. */
  explorer: null,
  query: null,
  /** Renders the read-outs after the motion arrived (readouts.js's renderReadouts). */
  render: null,
};

/** The worker, started on first use; null where workers cannot start. */
function worker() {
  hopping.worker ??= startModuleWorker(new URL("../hopping-worker.js", import.meta.url), onMessage);
  return hopping.worker;
}

/** The motion taken: redraw what shows it. */
function shown(explorer) {
  state.dirty.chart = state.dirty.bot = state.dirty.timeSeries = true;
  hopping.render?.(explorer.readouts());
}

function onMessage(event) {
  const m = event.data;
  const explorer = state.explorer;
  if (m.generation !== hopping.generation || explorer === null || explorer !== hopping.explorer) return;
  if (m.type === "hybrid") {
    if (explorer.setHybridPoint(m.json)) shown(explorer);
  } else if (m.type === "trapped" || m.type === "failed" || m.type === "init-failed") {
    if (m.type !== "failed") hopping.worker = null; // it closed itself; the next job starts another
    $("direction").dataset.hybrid = "failed";
  }
}

/**
 * After every change of settings (from renderReadouts, which passes itself as `render`):
 * where the current point waits for its hybrid motion, post a job for it (once per
 * setting); `#direction[data-hybrid]` says where it stands.
 */
export function updateHoppingPoint(render) {
  const explorer = state.explorer;
  if (explorer === null) return;
  hopping.render = render;
  const direction = $("direction");
  if (!explorer.hybridPending()) {
    direction.dataset.hybrid = direction.dataset.value === "hopping" ? "ready" : "none";
    return;
  }
  direction.dataset.hybrid = "computing";
  const query = explorer.query();
  if (hopping.explorer === explorer && hopping.query === query) return;
  hopping.explorer = explorer;
  hopping.query = query;
  hopping.generation += 1;
  const w = worker();
  if (w !== null) {
    w.postMessage({ type: "job", generation: hopping.generation, query });
    return;
  }
  const generation = hopping.generation;
  setTimeout(guarded(() => {
    if (generation === hopping.generation && state.explorer === explorer && explorer.solveHybridHere()) shown(explorer);
  }), 0);
}
