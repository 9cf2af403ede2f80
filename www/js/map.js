// The design map panel (#map): the full model's mean velocity over two chosen parameters
// (#map-x across, #map-y up; URL keys mapx, mapy), computed off the main thread as the job
// kind JOB.MAP on its own Pool of Web Workers (www/js/jobs.js, www/map-worker.js; one per
// logical core: navigator.hardwareConcurrency), each with its own instance of the page's
// compiled wasm module.
//
// A map is computed once the panel scrolls into view (IntersectionObserver) or at once when
// the URL names one, but never while the page's main full-model curve computes: a new
// map's job goes to the workers once that curve is complete and settled
// (`secondaryMayRun`; the panel says that it waits), and a running map is paused while a
// new main curve computes. Its cells are keyed by the settings without the two mapped
// values (`mapKey`): moving the current design within the map only moves its ring. Any other
// change starts a new generation: every worker drops its job at its next yield, results of
// an older generation are dropped here, so an old map never paints over a new one. Each
// worker takes every N-th row of the 8x8 coarse pass, then every N-th row of the rest,
// continuing along its rows. Records are taken once per animation frame and the map is
// redrawn at most every REDRAW_MS; the main thread only draws and reads out.
//
// This module is its own entry point (a module script in the panel's markup): it waits for
// the page's solver (`compiledModule()`), and draws, reads out and exports through a
// MapView in its own instance of the module, so a restart of the page's solver after a
// failure leaves it alone.
import { $, $input, isDark, page, state, WAITS_TEXT } from "./state.js";
import { compiledModule } from "./solver.js";
import { JOB, MSG, pause, resume } from "./protocol.js";
import { Pool, mayStart } from "./jobs.js";
import { download } from "./share.js";
import { sizeCanvas } from "./charts.js";

/** Cells along each axis of the page's map. */
const POINTS = 64;
/** The map when the URL names none. */
const DEFAULT_AXES = { x: "f", y: "alpha" };
/** Fewest milliseconds between two redraws while the map computes. */
const REDRAW_MS = 200;
/** Worker failures after which a failed worker is no longer replaced. */
const MAX_FAILURES = 9;
/** Smallest and largest height of the canvas (CSS px), and its height per unit of width. */
const MIN_H = 280;
const MAX_H = 640;
const ASPECT = 0.62;

const glueUrl = new URL("../pkg/bristlebot.js", import.meta.url);
const search = new URLSearchParams(location.search);

/** The panel's state, private to this module. */
const map = {
  /** This module's own instance of the glue (MapView, mapKey), once loaded. */
  glue: null,
  loading: false,
  /** The workers (jobs.js), made when the first map is posted. @type {Pool} */
  pool: null,
  /** The current map's key, and its job's inputs (each worker's share added). */
  key: "",
  /** @type {{query: string, mapx: string, mapy: string, points: number} | null} */
  job: null,
  /** Whether the current job has been posted to the workers, and whether they were paused. */
  posted: false,
  paused: false,
  view: null,
  /** Float64Array batches of the current generation, for the next frame. */
  pending: [],
  /** Whether a map is wanted (the panel was seen, or the URL names one). */
  wanted: search.has("mapx") || search.has("mapy"),
  /** Whether the URL should carry mapx and mapy (it named them, or the user chose). */
  inUrl: search.has("mapx") || search.has("mapy"),
  seenVersion: -1,
  axes: { x: "", y: "" },
  lastDraw: 0,
  dirty: false,
  /** What the last drawing was of (size, scheme, query), to redraw on a change. */
  drawnFor: "",
  stats: { generations: 0, staleDropped: 0, lastDrawMs: 0, longSteps: 0 },
};

map.pool = new Pool(JOB.MAP, {
  size: mapPoolSize(),
  maxFailures: MAX_FAILURES,
  failureWindowMs: Infinity,
  onMessage: (_, m) => receive(m),
  onStale: (m) => {
    if (m.type === MSG.CELLS) map.stats.staleDropped += m.records.length;
  },
  // A fresh worker takes its share again.
  onReplaced: (slot) => {
    if (map.job !== null && map.posted) post(slot);
  },
  onExhausted: () => {},
  onRefused: (reason) => ($("map-status").textContent = `the map cannot be computed here: ${reason}`),
});

/** The pool's size: one worker per logical core. */
export function mapPoolSize() {
  return Math.max(1, navigator.hardwareConcurrency || 1);
}

/** The two selects' values (URL keys), from the URL at start. */
function readAxes() {
  // #map-y offers the same parameters as #map-x (the markup lists them once).
  const mapX = $("map-x", HTMLSelectElement);
  const mapY = $("map-y", HTMLSelectElement);
  mapY.replaceChildren(...[...mapX.options].map((o) => o.cloneNode(true)));
  const valid = new Set([...mapX.options].map((o) => o.value));
  const pick = (key, fallback) => (valid.has(search.get(key)) ? search.get(key) : fallback);
  let x = pick("mapx", DEFAULT_AXES.x);
  let y = pick("mapy", DEFAULT_AXES.y);
  if (x === y) [x, y] = [DEFAULT_AXES.x, DEFAULT_AXES.y];
  mapX.value = x;
  mapY.value = y;
}

/** An answer of the current map from one of the workers. @param {import("./protocol.js").FromWorker} m */
function receive(m) {
  if (m.type === MSG.CELLS) map.pending.push(m.records);
  else if (m.type === MSG.FAILED) $("map-status").textContent = `the map could not be computed: ${m.error}`;
}

/** Post the current map to `slot`'s worker, with its share. @param {import("./jobs.js").Slot} slot */
function post(slot) {
  map.pool.post(slot, { ...map.job, worker: slot.index, workers: map.pool.slots.length });
}

/**
 * A new map for `query` and the chosen axes: a new generation, its job for every worker
 * (posted by `runWhenFree`).
 */
function restart(query, key) {
  map.pool.nextGeneration();
  map.stats.generations += 1;
  map.key = key;
  map.pending = [];
  map.view?.free();
  map.view = new map.glue.MapView(query, map.axes.x, map.axes.y, POINTS);
  map.job = { query, mapx: map.axes.x, mapy: map.axes.y, points: POINTS };
  const canvas = $("map");
  canvas.dataset.state = "computing";
  canvas.dataset.progress = "0";
  $("export-map-csv", HTMLButtonElement).disabled = true;
  $("map-status").textContent = WAITS_TEXT;
  map.posted = false;
  map.dirty = true;
}

/**
 * Once the main curve is complete and settled: the waiting job to the workers (the pool
 * started on the first), or a paused job resumed; while it computes, the running job is
 * paused at the workers' next yield.
 */
function runWhenFree(mayRun) {
  if (map.job === null) return;
  if (!map.posted) {
    if (!mayRun) return;
    map.posted = true;
    map.paused = false;
    if (map.pool.slots.length === 0) map.pool.fill();
    for (const slot of map.pool.slots) post(slot);
    $("map-status").textContent = "computing… 0%";
    return;
  }
  if (map.paused !== mayRun) return;
  map.paused = !mayRun;
  map.pool.broadcast(map.paused ? pause() : resume());
}

/** After a change of settings or axes: a new map if its cells changed. */
function schedule() {
  map.seenVersion = state.settingsVersion;
  map.axes = { x: $("map-x", HTMLSelectElement).value, y: $("map-y", HTMLSelectElement).value };
  const query = state.explorer.query();
  let key;
  try {
    key = map.glue.mapKey(query, map.axes.x, map.axes.y, POINTS);
  } catch (err) {
    $("map-status").textContent = `no map for these settings: ${err}`;
    return;
  }
  if (key !== map.key) restart(query, key);
  else map.dirty = true; // the same cells: only the current design's ring moves
}

/** Take the batches received since the last frame. */
function flush() {
  if (map.pending.length === 0 || map.view === null) return;
  const batches = map.pending;
  map.pending = [];
  for (const b of batches) {
    try {
      map.view.push(b);
    } catch (err) {
      $("map-status").textContent = `a map worker sent bad data: ${err}`;
    }
  }
  const canvas = $("map");
  const progress = map.view.progress();
  canvas.dataset.progress = String(progress);
  if (map.view.isComplete()) {
    canvas.dataset.state = "ready";
    $("export-map-csv", HTMLButtonElement).disabled = false;
    $("map-status").textContent = "ready";
  } else {
    $("map-status").textContent = `computing… ${Math.floor(progress * 100)}%`;
  }
  map.dirty = true;
}

function draw(now) {
  const canvas = $("map", HTMLCanvasElement);
  const query = state.explorer.query();
  sizeCanvas(canvas, ASPECT, MIN_H, MAX_H);
  const drawnFor = `${canvas.width}x${canvas.height}@${window.devicePixelRatio}:${isDark()}|${query}`;
  const complete = map.view.isComplete();
  if (!map.dirty && drawnFor === map.drawnFor) return;
  if (map.dirty && !complete && now - map.lastDraw < REDRAW_MS && drawnFor === map.drawnFor) return;
  const t0 = performance.now();
  const drawn = JSON.parse(map.view.draw(canvas, window.devicePixelRatio || 1, isDark(), query));
  map.stats.lastDrawMs = performance.now() - t0;
  canvas.dataset.labels = JSON.stringify(drawn.labels ?? []);
  map.drawnFor = drawnFor;
  map.lastDraw = now;
  map.dirty = false;
}

/** Put mapx and mapy into the URL once the user has chosen axes (controls.js scheduleUrl keeps them from then on). */
function keepUrlKeys() {
  if (!map.inUrl) return;
  const q = new URLSearchParams(location.search);
  if (q.get("mapx") === map.axes.x && q.get("mapy") === map.axes.y) return;
  q.set("mapx", map.axes.x);
  q.set("mapy", map.axes.y);
  history.replaceState(history.state, "", `${location.pathname}?${q.toString()}`);
}

async function loadGlue() {
  map.loading = true;
  try {
    const glue = await import(`${glueUrl.href}?map`);
    await glue.default({ module_or_path: compiledModule() });
    map.glue = glue;
  } catch (err) {
    $("map-status").textContent = `the map cannot be drawn here: ${err}`;
  }
}

/**
 * One step of the panel, in a task of its own after the animation frame (not inside the
 * page's frame task, so that neither makes the other a long task): a new map when the
 * settings or axes changed, else the new cells, else a redraw: one of the three per step.
 */
function step() {
  const now = performance.now();
  try {
    if (map.glue === null) {
      // Ready before the panel is seen: loaded after the first main curve, when the page is
      // idle, or at once then when wanted.
      if (map.wanted && !map.loading) $("map-status").textContent = WAITS_TEXT;
      if (!map.loading && compiledModule() !== null && mayStart(JOB.MAP, now)) {
        map.loading = true;
        if (map.wanted || !("requestIdleCallback" in window)) loadGlue();
        else requestIdleCallback(() => loadGlue(), { timeout: 3000 });
      }
    } else if (state.explorer !== null && map.wanted) {
      const axesChanged = map.axes.x !== $("map-x", HTMLSelectElement).value || map.axes.y !== $("map-y", HTMLSelectElement).value;
      if (axesChanged || map.seenVersion !== state.settingsVersion) schedule();
      else if (map.pending.length > 0) flush();
      else if (map.view !== null) draw(now);
      runWhenFree(mayStart(JOB.MAP, now));
      keepUrlKeys();
    }
  } catch (err) {
    $("map-status").textContent = `the map failed: ${err}`;
  }
  if (performance.now() - now > 50) map.stats.longSteps += 1;
}

const afterFrame = new MessageChannel();
afterFrame.port1.onmessage = step;

function frame() {
  afterFrame.port2.postMessage(null);
  requestAnimationFrame(frame);
}

/** The cell under a pointer event, as MapView's JSON parsed (null outside the plot). */
function under(e, what) {
  if (map.view === null) return null;
  const canvas = $("map");
  const rect = canvas.getBoundingClientRect();
  const dpr = window.devicePixelRatio || 1;
  const px = (e.clientX - rect.left) * dpr;
  const py = (e.clientY - rect.top) * dpr;
  return JSON.parse(what === "hover" ? map.view.hover(px, py) : map.view.valuesAt(px, py));
}

/** Set the page's setting `key` to `value` through its number field, as typing would. */
function setSetting(key, value) {
  const setting = state.registry.find((s) => s.url_key === key);
  if (!setting) return;
  const field = $input(setting.field_id);
  field.value = String(Number(value.toPrecision(6)));
  field.dispatchEvent(new Event("input", { bubbles: true }));
  field.dispatchEvent(new Event("change", { bubbles: true }));
}

function bind() {
  readAxes();
  const canvas = $("map");
  canvas.dataset.state = "idle";
  canvas.dataset.progress = "0";
  new IntersectionObserver((entries) => {
    if (entries.some((e) => e.isIntersecting)) map.wanted = true;
  }).observe(canvas);
  for (const id of ["map-x", "map-y"]) {
    const select = $(id, HTMLSelectElement);
    select.addEventListener("change", () => {
      const other = $(id === "map-x" ? "map-y" : "map-x", HTMLSelectElement);
      if (other.value === select.value) other.value = [...other.options].find((o) => o.value !== select.value).value;
      map.inUrl = true;
      map.wanted = true;
    });
  }
  canvas.addEventListener("pointermove", (e) => {
    const v = under(e, "hover");
    $("map-readout").textContent = v ? v.text : "";
    $("map-readout").dataset.status = v ? v.status : "";
  });
  canvas.addEventListener("pointerleave", () => {
    $("map-readout").textContent = "";
  });
  canvas.addEventListener("click", (e) => {
    const v = under(e, "values");
    if (v) for (const [key, value] of v) setSetting(key, value);
  });
  $("export-map-csv").addEventListener("click", () => {
    if (map.view === null) return;
    download(`bristlebot-map-${map.axes.x}-${map.axes.y}.csv`, new Blob([map.view.csv()], { type: "text/csv" }));
  });
  requestAnimationFrame(frame);
}

/**
 * The pool's counters and size, for the tests (`?debug=1`): maps started (`generations`),
 * numbers of an older generation dropped, workers started and replaced, the last
 * drawing's time (ms) and the panel's steps over 50 ms.
 */
export function mapStats() {
  const { workersStarted, workersReplaced } = map.pool.stats;
  return { ...map.stats, workersStarted, workersReplaced, poolSize: map.pool.slots.length, generation: map.pool.generation };
}

if (page.debug) window.bristlebotMap = { stats: mapStats };
if (!page.embed) bind();
