// The page's shared state: one object instead of module-level variables, the options the
// page reads from its own URL once (embed, debug, controls), and element look-up.

/**
 * The element with this id, of the element class `kind` when one is given (an input, a
 * canvas, ...). A missing element, or one of another class, is a bug in index.html or in
 * these modules, so it throws an error naming the id instead of returning null.
 * @template {HTMLElement} [T=HTMLElement]
 * @param {string} id
 * @param {{new (): T, prototype: T}} [kind]
 * @returns {T}
 */
export function $(id, kind) {
  const el = document.getElementById(id);
  if (el === null) throw new Error(`the page has no element #${id}`);
  if (kind !== undefined && !(el instanceof kind)) throw new Error(`#${id} is not a ${kind.name}`);
  return /** @type {T} */ (el);
}

/** The input element with this id (see `$`). @param {string} id */
export const $input = (id) => $(id, HTMLInputElement);

/** The element with this id, or null when the page has none (optional elements). */
export function optional$(id) {
  return document.getElementById(id);
}

const search = new URLSearchParams(location.search);

/** Options of the page itself, read once from the URL it was opened with. */
export const page = {
  /** `?embed=1`: the compact layout for an iframe. */
  embed: search.get("embed") === "1",
  /** `?debug=1`: expose `window.bristlebotDebug` for the tests. */
  debug: search.get("debug") === "1",
  /** `?controls=k,alpha,f`: which sliders to show (URL keys), or null for all. */
  controls: search.get("controls"),
  /** `?theme=light|dark`: a forced colour scheme, or null to follow the system's. */
  theme: ["light", "dark"].includes(search.get("theme")) ? search.get("theme") : null,
};

/** Whether the page is in its dark colour scheme (charts are drawn to match). */
export function isDark() {
  if (page.theme !== null) return page.theme === "dark";
  return matchMedia("(prefers-color-scheme: dark)").matches;
}

/**
 * Everything the modules share that changes while the page runs. The solver handle is
 * null while the solver restarts after a failure (or after it gave up): nothing may call
 * into the wasm instance then.
 */
export const state = {
  /** The Explorer handle in the current wasm instance, or null while there is none. */
  explorer: null,
  /**
   * The settings registry from Rust (`parameterSpecs`): for each setting its URL key
   * (`url_key`), name and symbol, the ids of its range input (`dom_id`) and number field
   * (`field_id`), and its slider (null when it has none). Read once when the solver starts.
   */
  registry: [],
  /** The settings (URL query) of the last change that succeeded: a restart resumes there. */
  lastGoodQuery: "",
  /** Whether the full-model curve is complete for the current settings. */
  fullCurveDone: false,
  /**
   * When (ms, performance.now()) the current full-model curve became complete (null while
   * it computes) and when the settings last changed: the secondary work waits for both
   * (`secondaryMayRun`); whether any curve has been complete yet (the first chart).
   */
  mainCurve: { completedAt: null, changedAt: 0, everCompleted: false },
  /** Whether the bot animation runs. */
  playing: !matchMedia("(prefers-reduced-motion: reduce)").matches,
  /** Animation time (s of real time, before slow motion). */
  animationTime: 0,
  /** Timestamp of the previous animation frame (ms), or null after a pause. */
  lastFrameMs: null,
  /**
   * Counts the changes of settings (every `changed()`, and the "compare with" frequency):
   * a module that keeps results for the settings compares it with the count it last saw.
   */
  settingsVersion: 0,
  /**
   * The speed optimiser's last answer (optimizer.js), marked on the design map (map.js):
   * its settings as a query and its values by URL key; null when there is none.
   * @type {{query: string, values: Record<string, number>} | null}
   */
  optimum: null,
  /** Which canvases must be redrawn on the next frame. */
  dirty: { chart: true, bot: true, timeSeries: true, contactChart: true, tracking: true },
};

/** Redraw every canvas on the next frame (after a resize, a colour-scheme change, a restart). */
export function markAllDirty() {
  state.dirty.chart = state.dirty.bot = state.dirty.timeSeries = state.dirty.contactChart = state.dirty.tracking = true;
}

/**
 * How long (ms) the main full-model curve must have been complete, with no change of
 * settings since, before secondary work (the contact-limit curve, the full model's
 * crossings and sensitivities, the design map, the pinned curves of a link) starts or goes
 * on: while a slider moves, every curve is replaced within a few frames, and a worker
 * started for each would take a core from the sweep.
 */
export const SECONDARY_DELAY_MS = 250;

/**
 * Whether secondary work may run now: the main curve of the current settings is complete
 * and it, and the settings, have stayed so for SECONDARY_DELAY_MS. Before the first
 * complete curve it is false, so nothing competes with the first chart.
 */
export function secondaryMayRun(now = performance.now()) {
  const { completedAt, changedAt } = state.mainCurve;
  return state.fullCurveDone && completedAt !== null && now - Math.max(completedAt, changedAt) >= SECONDARY_DELAY_MS;
}

/** What a panel whose work waits for the main curve says meanwhile. */
export const WAITS_TEXT = "waits for the main curve…";
