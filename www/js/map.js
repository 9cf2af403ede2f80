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

/** Cells along each axis of the page's map unless the URL (`mapn`) or #map-points says otherwise. */
const POINTS = 64;
/** The resolutions #map-points offers. */
const POINT_CHOICES = [16, 32, 64, 128];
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
  /** The axes of the current map: a URL key, or `KEY:FROM:TO` for a range of one's own. */
  axes: { x: "", y: "" },
  /** The axes and cells a side the controls ask for (committed on their change events). */
  chosen: { x: "", y: "", points: POINTS },
  /** Cells a side of the current map. */
  points: POINTS,
  /** Whether the axes were read from the URL (once the registry is there). */
  axesRead: false,
  lastDraw: 0,
  dirty: false,
  /** Whether the current map cannot be computed (`unavailable`): no worker runs it. */
  unavailable: false,
  /** What the last drawing was of (size, scheme, query), to redraw on a change. */
  drawnFor: "",
  /** The marks of the last drawing (JSON: the optimiser's answer, the pins), and what they were made for. */
  marks: "[]",
  marksFor: "",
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
  onExhausted: () => unavailable("its workers kept failing"),
  onRefused: (reason) => unavailable(reason),
});

/**
 * The map cannot be computed: no worker starts here, or they keep failing (their scripts
 * do not load, they die). `data-state="unavailable"` and the reason; the next change of
 * settings or axes tries again.
 */
function unavailable(reason) {
  map.unavailable = true;
  $("map").dataset.state = "unavailable";
  $("map-status").textContent = `the map cannot be computed in this browser: ${reason}`;
}

/** The pool's size: one worker per logical core. */
export function mapPoolSize() {
  return Math.max(1, navigator.hardwareConcurrency || 1);
}

/** The range an axis spans by default: its slider's (the registry's map range), the chart's for f. */
function defaultRange(key) {
  const s = state.registry.find((r) => r.url_key === key);
  if (s?.map_range?.between) return s.map_range.between;
  const q = new URLSearchParams(state.explorer?.query() ?? "");
  return [Number(q.get("fmin") ?? 1), Number(q.get("fmax") ?? 60)];
}

/** Fill the range fields of axis `which` ("x" or "y") from `[from, to]`. */
function showRange(which, [from, to]) {
  $input(`map-${which}-from`).value = String(from);
  $input(`map-${which}-to`).value = String(to);
}

/** The axis text the controls of `which` ask for: the key, with its range when not the default. */
function axisText(which) {
  const key = $(`map-${which}`, HTMLSelectElement).value;
  const from = Number($input(`map-${which}-from`).value);
  const to = Number($input(`map-${which}-to`).value);
  const [a, b] = defaultRange(key);
  const own = Number.isFinite(from) && Number.isFinite(to) && $input(`map-${which}-from`).value !== "" && (from !== a || to !== b);
  return own ? `${key}:${from}:${to}` : key;
}

/** Commit the controls' choice (a new map follows in the next step if it differs). */
function commit() {
  map.chosen = { x: axisText("x"), y: axisText("y"), points: Number($("map-points", HTMLSelectElement).value) || POINTS };
  map.inUrl = true;
  map.wanted = true;
}

/** The two selects' values (URL keys), their ranges and the cells a side, from the URL at start. */
function readAxes() {
  // #map-y offers the same parameters as #map-x (the markup lists them once).
  const mapX = $("map-x", HTMLSelectElement);
  const mapY = $("map-y", HTMLSelectElement);
  mapY.replaceChildren(...[...mapX.options].map((o) => o.cloneNode(true)));
  const valid = new Set([...mapX.options].map((o) => o.value));
  const pick = (key, fallback) => {
    const given = (search.get(key) ?? "").split(":");
    const numbers = given.slice(1).map(Number);
    const ranged = given.length === 3 && numbers.every(Number.isFinite) && numbers[0] !== numbers[1];
    return valid.has(given[0]) ? { key: given[0], range: ranged ? numbers : null } : { key: fallback, range: null };
  };
  let x = pick("mapx", DEFAULT_AXES.x);
  let y = pick("mapy", DEFAULT_AXES.y);
  if (x.key === y.key) [x, y] = [{ key: DEFAULT_AXES.x, range: null }, { key: DEFAULT_AXES.y, range: null }];
  mapX.value = x.key;
  mapY.value = y.key;
  showRange("x", x.range ?? defaultRange(x.key));
  showRange("y", y.range ?? defaultRange(y.key));
  const n = Number(search.get("mapn"));
  $("map-points", HTMLSelectElement).value = String(POINT_CHOICES.includes(n) ? n : POINTS);
  map.chosen = { x: axisText("x"), y: axisText("y"), points: POINT_CHOICES.includes(n) ? n : POINTS };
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
  map.view = new map.glue.MapView(query, map.axes.x, map.axes.y, map.points);
  map.job = { query, mapx: map.axes.x, mapy: map.axes.y, points: map.points };
  const canvas = $("map");
  canvas.dataset.state = "computing";
  canvas.dataset.progress = "0";
  $("export-map-csv", HTMLButtonElement).disabled = true;
  $("map-status").textContent = WAITS_TEXT;
  map.posted = false;
  map.dirty = true;
  if (map.unavailable) {
    // Workers that failed before may start now: a fresh pool.
    map.unavailable = false;
    map.pool.clear();
  }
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
    const live = map.pool.slots.filter((s) => s.handle !== null);
    if (live.length === 0) return; // refused: unavailable says why
    for (const slot of live) post(slot);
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
  map.axes = { x: map.chosen.x, y: map.chosen.y };
  map.points = map.chosen.points;
  const query = state.explorer.query();
  let key;
  try {
    key = map.glue.mapKey(query, map.axes.x, map.axes.y, map.points);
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
  map.dirty = true;
}

/**
 * After a drawing of the map: its progress, and once complete "ready", both as drawn
 * (`data-progress`, `data-state`, the status line, the CSV button).
 */
function showDrawn(progress, complete) {
  const canvas = $("map");
  canvas.dataset.progress = String(progress);
  if (complete) {
    canvas.dataset.state = "ready";
    $("export-map-csv", HTMLButtonElement).disabled = false;
    $("map-status").textContent = "ready";
  } else if (!map.unavailable) {
    $("map-status").textContent = `computing… ${Math.floor(progress * 100)}%`;
  }
}

/**
 * The designs marked on the map (JSON for MapView.draw): the optimiser's answer and the
 * pins. Asked of the Explorer only when the answer or the pins (the link's `pin`, which
 * pins.js writes on every change) change, not on every step.
 */
function marks() {
  const key = `${state.optimum?.query ?? ""}|${new URLSearchParams(location.search).get("pin") ?? ""}`;
  if (key === map.marksFor) return map.marks;
  map.marksFor = key;
  const list = [];
  if (state.optimum !== null) list.push({ kind: "optimum", index: 0, query: state.optimum.query });
  try {
    const pins = JSON.parse(state.explorer.pinsJson(isDark())).pins;
    pins.forEach((/** @type {any} */ p, /** @type {number} */ index) => list.push({ kind: "pin", index, query: p.query }));
  } catch {
    // no pins to mark (the solver restarts)
  }
  return JSON.stringify(list);
}

function draw(now) {
  const canvas = $("map", HTMLCanvasElement);
  const query = state.explorer.query();
  sizeCanvas(canvas, ASPECT, MIN_H, MAX_H);
  const before = map.marks;
  const marked = marks();
  if (marked !== before) map.dirty = true;
  map.marks = marked;
  const drawnFor = `${canvas.width}x${canvas.height}@${window.devicePixelRatio}:${isDark()}|${query}|${marked}`;
  const complete = map.view.isComplete();
  if (!map.dirty && drawnFor === map.drawnFor) return;
  if (map.dirty && !complete && now - map.lastDraw < REDRAW_MS && drawnFor === map.drawnFor) return;
  const t0 = performance.now();
  const progress = map.view.progress();
  const drawn = JSON.parse(map.view.draw(canvas, window.devicePixelRatio || 1, isDark(), query, marked));
  showDrawn(progress, complete);
  canvas.dataset.marks = marked;
  canvas.dataset.marked = JSON.stringify(drawn.marked ?? []);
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
  const points = String(map.points);
  if (q.get("mapx") === map.axes.x && q.get("mapy") === map.axes.y && (q.get("mapn") ?? String(POINTS)) === points) return;
  q.set("mapx", map.axes.x);
  q.set("mapy", map.axes.y);
  if (map.points === POINTS) q.delete("mapn");
  else q.set("mapn", points);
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
    } else if (state.explorer !== null && !map.axesRead) {
      // The ranges' defaults come from the registry, there once the solver runs.
      readAxes();
      map.axesRead = true;
    } else if (state.explorer !== null && map.wanted) {
      const axesChanged = map.axes.x !== map.chosen.x || map.axes.y !== map.chosen.y || map.points !== map.chosen.points;
      // While cells stream in, a drawing is due every REDRAW_MS: the canvas (and with it the
      // progress shown) keeps up with the cells taken.
      const drawDue = map.view !== null && map.dirty && now - map.lastDraw >= REDRAW_MS;
      if (axesChanged || map.seenVersion !== state.settingsVersion) schedule();
      else if (map.pending.length > 0 && !drawDue) flush();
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
  const canvas = $("map");
  canvas.dataset.state = "idle";
  canvas.dataset.progress = "0";
  new IntersectionObserver((entries) => {
    if (entries.some((e) => e.isIntersecting)) map.wanted = true;
  }).observe(canvas);
  for (const id of ["map-x", "map-y"]) {
    const select = $(id, HTMLSelectElement);
    select.addEventListener("change", () => {
      const otherId = id === "map-x" ? "map-y" : "map-x";
      const other = $(otherId, HTMLSelectElement);
      if (other.value === select.value) {
        other.value = [...other.options].find((o) => o.value !== select.value).value;
        showRange(otherId === "map-x" ? "x" : "y", defaultRange(other.value));
      }
      showRange(id === "map-x" ? "x" : "y", defaultRange(select.value));
      commit();
    });
  }
  for (const id of ["map-x-from", "map-x-to", "map-y-from", "map-y-to", "map-points"]) $(id).addEventListener("change", commit);
  $("map-reset-ranges").addEventListener("click", () => {
    showRange("x", defaultRange($("map-x", HTMLSelectElement).value));
    showRange("y", defaultRange($("map-y", HTMLSelectElement).value));
    commit();
  });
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
    download(`bristlebot-map-${map.axes.x.split(":")[0]}-${map.axes.y.split(":")[0]}.csv`, new Blob([map.view.csv()], { type: "text/csv" }));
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
