// The bot canvas's two views and presentation mode: the travel (time-lapse) and slow-motion
// radio buttons (URL key `view`), the "compare with" frequency `#frequency-2` (URL key
// `f2`), the travel clock fed with the wall-clock time of each frame, the numbers the
// drawing reports as data attributes on `#bot`, and `#present` (URL key `present=1`).
// The travel state lives in the Explorer (Rust); this module only passes numbers.
import { $, $input, optional$, page, state, markAllDirty } from "./state.js";
import { guarded } from "./solver.js";

/** Wall-clock seconds a "Step" advances the travel view. */
const TRAVEL_STEP_S = 0.25;
/** Frequency change of the arrow keys in presentation mode (Hz). */
const PRESENT_F_STEP = 0.5;

/** What this module keeps between frames. */
const travel = {
  /** Called after the view or f2 changed (to update the URL). */
  onChange: () => {},
  /** Whether presentation mode is on. */
  presenting: false,
};

/** The Explorer's view options: {view, f2, query}. */
function options() {
  return JSON.parse(state.explorer.viewOptions());
}

/** Whether the bot canvas shows the travel view. */
export function inTravelView() {
  return state.explorer !== null && options().view === "travel";
}

/** The URL pairs of the view options ("" for the defaults), e.g. "&view=slow&f2=21". */
export function viewQuery() {
  return state.explorer === null ? "" : options().query;
}

/** Show the view options in their controls (after a preset, a reset or a restart). */
export function syncTravelControls() {
  const o = options();
  $input("view-travel").checked = o.view === "travel";
  $input("view-slow").checked = o.view === "slow";
  const field = $input("frequency-2");
  if (document.activeElement !== field) field.value = o.f2 === null ? "" : String(o.f2);
  $("time-lapse", HTMLSelectElement).value = o.time_lapse === null ? "auto" : String(o.time_lapse);
  showViewControls(o.view);
}

/** Hide the slow-motion controls in the travel view and say what "Step" does. */
function showViewControls(view) {
  for (const el of /** @type {NodeListOf<HTMLElement>} */ (document.querySelectorAll(".slow-only"))) el.hidden = view !== "slow";
  for (const el of /** @type {NodeListOf<HTMLElement>} */ (document.querySelectorAll(".travel-only"))) el.hidden = view !== "travel";
  $("step").textContent = view === "slow" ? "Step ⅛ period" : "Step ¼ s";
  document.body.dataset.view = view;
}

/** Let `wallSeconds` of wall-clock time pass in the travel view (called every frame while playing). */
export function tickTravel(wallSeconds) {
  if (inTravelView()) state.explorer.advanceTravel(wallSeconds);
}

/** "Step" in the travel view: a quarter of a wall-clock second. */
export function stepTravel() {
  state.explorer.advanceTravel(TRAVEL_STEP_S);
  state.dirty.bot = true;
}

/**
 * Put what a drawing of the bot reports on `#bot` as data attributes (`data-bodies`: each
 * lane's body as drawn, CSS px boxes).
 */
export function exposeTravel(canvas, t) {
  const set = (name, v) => {
    if (v === null || v === undefined) delete canvas.dataset[name];
    else canvas.dataset[name] = String(v);
  };
  set("view", t.view);
  set("speedup", t.speedup);
  set("travelMm", t.travel_mm);
  set("travelPx", t.travel_px);
  set("elapsedS", t.elapsed_s);
  set("travelMm-2", t.travel_mm_2);
  set("travelPx-2", t.travel_px_2);
  const bodies = JSON.stringify(t.bodies ?? []);
  if (canvas.dataset.bodies !== bodies) canvas.dataset.bodies = bodies;
}

/** The field error of `#frequency-2`. */
function compareError(text) {
  $("frequency-2-error").textContent = text ?? "";
  $("frequency-2").setAttribute("aria-invalid", text ? "true" : "false");
}

/** After a change of view or f2: redraw, keep the URL and the restart state in step. */
function viewChanged() {
  state.dirty.bot = true;
  travel.onChange();
}

/** Bind the view radios, the f2 field and the presentation button; `onChange` runs after each change. */
export function bindTravel(onChange) {
  travel.onChange = onChange;
  for (const r of document.querySelectorAll('input[name="view"]')) {
    r.addEventListener("change", guarded((e) => {
      state.explorer.setView(e.target.value);
      showViewControls(e.target.value);
      viewChanged();
    }));
  }
  $("frequency-2").addEventListener("input", guarded((e) => {
    state.explorer.setCompareFrequency(e.target.value);
    compareError("");
    markAllDirty();
    state.settingsVersion += 1;
    viewChanged();
  }, (err) => compareError(err)));
  // The factor stays for every setting until changed here ("auto": chosen for the bots
  // shown, and kept while it shows them travel).
  $("time-lapse").addEventListener("change", guarded((e) => {
    state.explorer.setTimeLapse(e.target.value);
    state.dirty.bot = true;
  }));
  $("present").addEventListener("click", () => (travel.presenting ? leavePresent() : enterPresent(true)));
  document.addEventListener("keydown", presentKeys);
  document.addEventListener("fullscreenchange", () => {
    if (document.fullscreenElement === null && travel.presenting) leavePresent();
  });
  syncTravelControls();
  if (new URLSearchParams(location.search).get("present") === "1" && !page.embed) enterPresent(false);
}

/** Presentation mode: chart and bot fill the screen (full screen when `fullscreen` and allowed). */
function enterPresent(fullscreen) {
  travel.presenting = true;
  // Space must reach the page, not press the focused button again.
  if (document.activeElement instanceof HTMLElement) document.activeElement.blur();
  document.body.classList.add("present");
  $("present").textContent = "Leave presentation";
  $("present").setAttribute("aria-pressed", "true");
  if (fullscreen && document.fullscreenEnabled && document.fullscreenElement === null) {
    document.documentElement.requestFullscreen?.().catch(() => {});
  }
  setPresentUrl(true);
  markAllDirty();
}

/** Back to the page's own layout. */
function leavePresent() {
  travel.presenting = false;
  document.body.classList.remove("present");
  $("present").textContent = "Present";
  $("present").setAttribute("aria-pressed", "false");
  if (document.fullscreenElement !== null) document.exitFullscreen?.().catch(() => {});
  setPresentUrl(false);
  markAllDirty();
}

/** Whether presentation mode is on (the layout sizes its canvases for it). */
export function isPresenting() {
  return travel.presenting;
}

/** Add or remove `present=1` in the URL. */
function setPresentUrl(on) {
  const q = new URLSearchParams(location.search);
  if (on) q.set("present", "1");
  else q.delete("present");
  history.replaceState(null, "", `${location.pathname}?${q.toString().replace(/%2C/g, ",")}`);
}

/** Keys in presentation mode: space play/pause, left/right f -/+ 0.5 Hz, Escape leaves. */
function presentKeys(e) {
  if (!travel.presenting || e.altKey || e.ctrlKey || e.metaKey) return;
  // A focused field or slider keeps its own keys.
  const typing = e.target instanceof HTMLInputElement || e.target instanceof HTMLTextAreaElement || e.target instanceof HTMLSelectElement;
  if (e.key === "Escape") {
    leavePresent();
  } else if (e.key === " " && !typing) {
    $("play").click();
  } else if ((e.key === "ArrowLeft" || e.key === "ArrowRight") && !typing) {
    const field = optional$("frequency-value");
    if (!(field instanceof HTMLInputElement)) return;
    const f = Number(field.value) + (e.key === "ArrowRight" ? PRESENT_F_STEP : -PRESENT_F_STEP);
    field.value = String(Math.round(f * 10) / 10);
    field.dispatchEvent(new Event("input", { bubbles: true }));
  } else {
    return;
  }
  e.preventDefault();
}
