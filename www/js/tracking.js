// The tracking plot (`#tracking`) and "Start from rest", the time-series panel with its
// phase cursor (`#timeseries`, `data-phase`), and the text that must stay true after an
// edit: the preset note, the chart's `data-bands`, the exaggeration's cap. main.js calls
// `trackingFrame()` once per animation frame; everything numeric comes from the solver.
import { $, $input, isDark, page, state } from "./state.js";
import { guarded } from "./solver.js";
import { panelMayRedraw, sizeCanvas } from "./charts.js";
import { download } from "./share.js";

/** What `#from-rest-note` says when a change of settings ends a run from rest. */
const FROM_REST_DROPPED =
  "The settings changed, so the run from rest (made for the old ones) has ended: showing the steady motion again. Press “Start from rest” to run it for these settings.";

/** Smallest phase step (rad) worth redrawing the time-series cursor for. */
const CURSOR_STEP = 0.01;

/** What this module keeps between frames. */
const view = {
  bound: false,
  /** The Explorer the run from rest belongs to (a restart brings a new one). */
  explorer: null,
  /** The run from rest (a `FromRest` of the solver) while it is shown, else null. */
  fromRest: null,
  /** `state.settingsVersion` when the panels last took a change of settings. */
  settingsVersion: -1,
  /** Settings (query) and compared frequency the run and the notes are for. */
  key: null,
  /** Phase (rad) of the cursor last drawn on the time series. */
  phase: NaN,
  /** The preset last chosen: its label, note and settings, or null. */
  preset: null,
  /** Whether the time-series panel is on screen (the cursor alone is redrawn only then). */
  timeSeriesVisible: true,
};

/** Forget the run from rest (freeing it while its wasm instance is alive). */
function dropRun(instanceAlive) {
  if (view.fromRest !== null && instanceAlive) {
    view.fromRest.free();
    // The travel view goes back to the periodic orbits too.
    state.explorer?.showSteadyState();
  }
  view.fromRest = null;
  const b = $("start-from-rest");
  b.textContent = "Start from rest";
  b.setAttribute("aria-pressed", "false");
  state.dirty.tracking = true;
}

/** Forget the run from rest because the settings changed, saying so where one was shown. */
function endRunForNewSettings(instanceAlive) {
  if (view.fromRest !== null) $("from-rest-note").textContent = FROM_REST_DROPPED;
  dropRun(instanceAlive);
}

/** Bind the buttons once: start from rest, the tracking CSV, the presets' notes. */
function bind() {
  view.bound = true;
  if ("IntersectionObserver" in window) {
    new IntersectionObserver((entries) => {
      view.timeSeriesVisible = entries.some((e) => e.isIntersecting);
    }).observe($("timeseries"));
  }
  $("start-from-rest").addEventListener("click", guarded(() => {
    $("from-rest-note").textContent = "";
    if (view.fromRest !== null) {
      dropRun(true);
      return;
    }
    view.fromRest = state.explorer.startFromRest();
    const b = $("start-from-rest");
    b.textContent = "Show the steady state";
    b.setAttribute("aria-pressed", "true");
    state.dirty.tracking = true;
  }));
  $("export-tracking-csv").addEventListener("click", guarded(() => {
    const csv = view.fromRest !== null ? view.fromRest.csv() : state.explorer.trackingCsv();
    download("bristlebot-tracking.csv", new Blob([csv], { type: "text/csv" }));
  }));
  // Registered after controls.js's own listener, so the preset's settings are loaded.
  // Both kinds of preset (the two-lane one too), so that the note follows the last one.
  for (const b of /** @type {NodeListOf<HTMLElement>} */ (document.querySelectorAll(".preset, .preset-lanes"))) {
    b.addEventListener("click", guarded(() => {
      view.preset = { label: b.textContent.trim(), note: b.dataset.note, query: state.explorer.query() };
    }));
  }
}

/**
 * The preset note: the preset's sentence while the settings are the preset's, else what
 * was changed since (so that the sentence is never read as describing another bot).
 */
function updatePresetNote() {
  const el = $("preset-note");
  if (view.preset === null) return;
  const changes = JSON.parse(state.explorer.changesFromPreset(view.preset.query));
  el.dataset.state = changes.length ? "changed" : "preset";
  el.textContent = changes.length
    ? `You changed ${changes.join(", ")} since choosing the preset “${view.preset.label}”, so its note no longer applies.`
    : view.preset.note;
}

/** After any change of settings: notes, bands and the exaggeration's cap, button state. */
function settingsChanged() {
  updatePresetNote();
  $("chart").dataset.bands = state.explorer.experimentBandsShown() ? "shown" : "hidden";
  const slider = $input("exaggeration");
  const cap = Math.min(500, state.explorer.maxExaggeration());
  slider.max = String(cap);
  if (Number(slider.value) > cap) {
    slider.value = String(cap);
    $("exaggeration-value").textContent = String(cap);
    state.dirty.bot = true;
  }
  const moving = ["forward", "backward"].includes($("direction").dataset.value);
  $("start-from-rest", HTMLButtonElement).disabled = !moving;
  $("start-from-rest").title = moving ? "" : "there is no periodic motion to settle into at these settings";
}

/**
 * Redraw the time series when it changed, or when the animation's phase moved while the
 * panel is on screen (a redraw costs a few ms: not worth it for a panel no one sees).
 */
function drawTimeSeries() {
  const phase = state.explorer.animationPhase(state.animationTime);
  const moved = view.timeSeriesVisible && !(Math.abs(phase - view.phase) < CURSOR_STEP);
  if (state.dirty.timeSeries ? !panelMayRedraw("timeSeries") : !moved) return;
  const c = $("timeseries");
  sizeCanvas(c, 0.5, 300, 480);
  const drawn = JSON.parse(state.explorer.drawTimeSeriesAt(c, window.devicePixelRatio || 1, isDark(), phase));
  c.dataset.labels = JSON.stringify(drawn.labels ?? []);
  c.dataset.phase = String((phase * 180) / Math.PI);
  view.phase = phase;
  state.dirty.timeSeries = false;
}

/** `v` to three significant digits. */
function fmt(v) {
  return String(Number(v.toPrecision(3)));
}

/** Draw the tracking plot (steady state or the run from rest) and expose what it shows. */
function drawTracking() {
  const c = $("tracking");
  sizeCanvas(c, 0.42, 260, 440);
  const dpr = window.devicePixelRatio || 1;
  const json = view.fromRest !== null
    ? view.fromRest.drawTracking(c, dpr, isDark())
    : state.explorer.drawTracking(c, dpr, isDark());
  const d = JSON.parse(json);
  c.dataset.labels = JSON.stringify(d.labels ?? []);
  c.dataset.markers = d.markers.join(",");
  c.dataset.start = view.fromRest !== null ? "from-rest" : "orbit";
  c.dataset.lanes = JSON.stringify(d.lanes);
  const first = d.lanes[0] ?? {};
  c.dataset.slopeMmS = first.drift_slope_mm_s === null || first.drift_slope_mm_s === undefined ? "" : String(first.drift_slope_mm_s);
  const settle = $("settle-time");
  const t = first.settle_time_s;
  settle.dataset.value = t === null || t === undefined ? "" : String(t);
  if (view.fromRest === null) settle.textContent = "–  (press Start from rest)";
  else if (first.problem) settle.textContent = first.problem;
  else if (t === null || t === undefined) settle.textContent = "not settled within the run";
  else settle.textContent = `${fmt(t)} s (${fmt(t * first.f_hz)} shaker periods)`;
  state.dirty.tracking = false;
}

/**
 * After `state.settingsVersion` moved (a change of settings or of f2): if the settings
 * differ, the run from rest belongs to the old ones, so it is dropped; notes, bands, the
 * exaggeration's cap; the tracking plot is redrawn. A restarted solver's run belongs to
 * the dead instance. Read only when the version moved, not every frame.
 */
function takeSettingsChange() {
  view.settingsVersion = state.settingsVersion;
  if (view.explorer !== state.explorer) {
    endRunForNewSettings(false);
    view.explorer = state.explorer;
    view.key = null;
  }
  // A change that leaves the settings as they were (e.g. the exaggeration's auto box)
  // keeps the run.
  const key = `${state.explorer.query()}|${JSON.parse(state.explorer.viewOptions()).f2}`;
  if (key === view.key) return;
  if (view.key !== null) endRunForNewSettings(true);
  view.key = key;
  state.dirty.tracking = true;
  settingsChanged();
}

/** One animation frame's work for the panels of this module (not in embed mode). */
export function trackingFrame() {
  if (page.embed || state.explorer === null) return;
  if (!view.bound) bind();
  if (view.settingsVersion !== state.settingsVersion || view.explorer !== state.explorer) takeSettingsChange();
  drawTimeSeries();
  if (state.dirty.tracking && panelMayRedraw("tracking")) drawTracking();
}
