// The design map panel (#map): the full model's mean velocity over two chosen parameters
// (#map-x across, #map-y up; URL keys mapx, mapy), computed off the main thread by its own
// pool of Web Workers (www/map-worker.js, one per logical core: navigator.hardwareConcurrency),
// each with its own instance of the page's compiled wasm module.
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
import { $, isDark, page, secondaryMayRun, state, WAITS_TEXT } from "./state.js";
import { compiledModule } from "./solver.js";
import { download } from "./share.js";
import { sizeCanvas } from "./charts.js";

/** Cells along each axis of the page's map. */
const POINTS = 64;
/** The map when the URL names none. */
const DEFAULT_AXES = { x: "f", y: "alpha" };
/** Fewest milliseconds between two redraws while the map computes. */
const REDRAW_MS = 200;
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
  /** The workers: {worker, index}. */
  slots: [],
  generation: 0,
  /** The current map's key, and its job as posted to the workers. */
  key: "",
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
  stats: { generations: 0, staleDropped: 0, workersStarted: 0, workersReplaced: 0, lastDrawMs: 0, longSteps: 0 },
};

/** The pool's size: one worker per logical core. */
export function mapPoolSize() {
  return Math.max(1, navigator.hardwareConcurrency || 1);
}

/** The two selects' values (URL keys), from the URL at start. */
function readAxes() {
  // #map-y offers the same parameters as #map-x (the markup lists them once).
  $("map-y").replaceChildren(...[...$("map-x").options].map((o) => o.cloneNode(true)));
  const valid = new Set([...$("map-x").options].map((o) => o.value));
  const pick = (key, fallback) => (valid.has(search.get(key)) ? search.get(key) : fallback);
  let x = pick("mapx", DEFAULT_AXES.x);
  let y = pick("mapy", DEFAULT_AXES.y);
  if (x === y) [x, y] = [DEFAULT_AXES.x, DEFAULT_AXES.y];
  $("map-x").value = x;
  $("map-y").value = y;
}

function spawn(slot) {
  let worker;
  try {
    worker = new Worker(new URL("../map-worker.js", import.meta.url), { type: "module" });
  } catch (err) {
    $("map-status").textContent = `the map cannot be computed here: ${err}`;
    return false;
  }
  slot.worker = worker;
  worker.onmessage = (e) => receive(slot, worker, e.data);
  worker.onerror = (e) => {
    e.preventDefault?.();
    replace(slot, worker);
  };
  worker.postMessage({ type: "init", module: compiledModule(), glueUrl: glueUrl.href });
  map.stats.workersStarted += 1;
  return true;
}

function startPool() {
  for (let i = 0; i < mapPoolSize(); i++) {
    const slot = { worker: null, index: i };
    map.slots.push(slot);
    if (!spawn(slot)) return;
  }
}

function receive(slot, worker, m) {
  if (slot.worker !== worker) return;
  if (m.type === "init-failed" || m.type === "trapped") {
    replace(slot, worker);
    return;
  }
  if (m.generation !== map.generation) {
    if (m.type === "cells") map.stats.staleDropped += m.records.length;
    return;
  }
  if (m.type === "cells") map.pending.push(m.records);
  else if (m.type === "failed") $("map-status").textContent = `the map could not be computed: ${m.error}`;
}

/** A worker that trapped or failed to start: a fresh one takes its share again. */
function replace(slot, worker) {
  if (slot.worker !== worker) return;
  worker.terminate();
  slot.worker = null;
  if (map.stats.workersReplaced > 8 || !spawn(slot)) return;
  map.stats.workersReplaced += 1;
  if (map.job !== null && map.posted) post(slot);
}

function post(slot) {
  slot.worker?.postMessage({ type: "job", ...map.job, worker: slot.index, workers: map.slots.length });
}

/**
 * A new map for `query` and the chosen axes: a new generation, its job for every worker
 * (posted by `runWhenFree`).
 */
function restart(query, key) {
  map.generation += 1;
  map.stats.generations += 1;
  map.key = key;
  map.pending = [];
  map.view?.free();
  map.view = new map.glue.MapView(query, map.axes.x, map.axes.y, POINTS);
  map.job = { type: "job", generation: map.generation, query, mapx: map.axes.x, mapy: map.axes.y, points: POINTS };
  const canvas = $("map");
  canvas.dataset.state = "computing";
  canvas.dataset.progress = "0";
  $("export-map-csv").disabled = true;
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
    if (map.slots.length === 0) startPool();
    for (const slot of map.slots) post(slot);
    $("map-status").textContent = "computing… 0%";
    return;
  }
  if (map.paused !== mayRun) return;
  map.paused = !mayRun;
  for (const slot of map.slots) slot.worker?.postMessage({ type: map.paused ? "pause" : "resume" });
}

/** After a change of settings or axes: a new map if its cells changed. */
function schedule() {
  map.seenVersion = state.settingsVersion;
  map.axes = { x: $("map-x").value, y: $("map-y").value };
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
    $("export-map-csv").disabled = false;
    $("map-status").textContent = "ready";
  } else {
    $("map-status").textContent = `computing… ${Math.floor(progress * 100)}%`;
  }
  map.dirty = true;
}

function draw(now) {
  const canvas = $("map");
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
      if (!map.loading && compiledModule() !== null && secondaryMayRun(now)) {
        map.loading = true;
        if (map.wanted || !("requestIdleCallback" in window)) loadGlue();
        else requestIdleCallback(() => loadGlue(), { timeout: 3000 });
      }
    } else if (state.explorer !== null && map.wanted) {
      const axesChanged = map.axes.x !== $("map-x").value || map.axes.y !== $("map-y").value;
      if (axesChanged || map.seenVersion !== state.settingsVersion) schedule();
      else if (map.pending.length > 0) flush();
      else if (map.view !== null) draw(now);
      runWhenFree(secondaryMayRun(now));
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
  const field = $(setting.field_id);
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
    $(id).addEventListener("change", () => {
      const other = $(id === "map-x" ? "map-y" : "map-x");
      if (other.value === $(id).value) other.value = [...other.options].find((o) => o.value !== $(id).value).value;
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
  return { ...map.stats, poolSize: map.slots.length, generation: map.generation };
}

if (page.debug) window.bristlebotMap = { stats: mapStats };
if (!page.embed) bind();
