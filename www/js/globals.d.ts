// What the page puts on `window`: the `?debug=1` hooks the end-to-end tests read
// (tests/e2e), the embed's and benchmark's timings. Types for tsconfig.json only; no
// script loads this file.

interface Window {
  /** `?debug=1`: the solver's and the sweep pool's hooks (www/js/solver.js `debugHooks`). */
  bristlebotDebug?: ReturnType<typeof import("./solver.js").debugHooks>;
  /** `?debug=1`: the design map's counters (www/js/map.js `mapStats`). */
  bristlebotMap?: { stats: typeof import("./map.js").mapStats };
  /** Main-thread time (ms) of the last animation frame and its panels' task (www/js/main.js). */
  __lastFrameWorkMs?: number;
  /** Time (ms from navigation) of the first complete chart (www/js/full-curve.js). */
  __firstFullChartMs?: number;
}
