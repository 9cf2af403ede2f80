// The controls: sliders and number fields to the Explorer's settings and back, presets,
// the layout options of the URL (embed, controls), and the URL kept in step with the state.
import { $, $input, optional$, page, state, markAllDirty } from "./state.js";
import { guarded, scheduleContactLimits, showBanner } from "./solver.js";
import { renderReadouts } from "./readouts.js";
import { scheduleFullCurve } from "./sweep-pool.js";
import { inTravelView, stepTravel, syncTravelControls, viewQuery } from "./travel.js";

/** The settings with a slider next to their number field (from the registry). */
function sliderSettings() {
  return state.registry.filter((s) => s.slider !== null);
}

/** Clear the validation error of every slider control. */
function clearFieldErrors() {
  for (const { dom_id: id } of sliderSettings()) fieldError(id, "");
}

/** The pending URL update (debounced). */
const url = { timer: null };

/** Show the problems with the URL's values in `#messages` (as text: the URL is untrusted). */
export function showMessages(list) {
  const el = $("messages");
  el.replaceChildren();
  if (!list.length) {
    el.hidden = true;
    return;
  }
  const title = document.createElement("p");
  title.textContent = "Some values in the link could not be used:";
  const ul = document.createElement("ul");
  for (const text of list) {
    const li = document.createElement("li");
    li.textContent = text; // never as HTML: the URL is untrusted
    ul.append(li);
  }
  el.append(title, ul);
  el.hidden = false;
}

/** Show (or, with no text, clear) the validation error of control `id`. */
function fieldError(id, text) {
  const el = optional$(`${id}-error`) ?? optional$("range-error");
  if (el) el.textContent = text ?? "";
  const input = optional$(id);
  if (input) input.setAttribute("aria-invalid", text ? "true" : "false");
}

/** True when slider `id` is on its log scale (its `${id}-log` box is checked). */
function isLog(id) {
  const box = optional$(`${id}-log`);
  return box instanceof HTMLInputElement && box.checked;
}

function sliderToValue(id, raw) {
  return isLog(id) ? 10 ** Number(raw) : Number(raw);
}

function valueToSlider(id, value) {
  return isLog(id) ? Math.log10(value) : value;
}

/**
 * Put the explorer's settings into every control (except the one being edited): the
 * values and number-field texts come from `Explorer.controlValues()`.
 */
function syncControls(except) {
  const c = JSON.parse(state.explorer.controlValues());
  const byKey = new Map(c.fields.map((f) => [f.key, f]));
  for (const s of state.registry) {
    const f = byKey.get(s.url_key);
    if (s.slider !== null && s.dom_id !== except) $input(s.dom_id).value = String(valueToSlider(s.dom_id, f.value));
    if (s.field_id !== except) $input(s.field_id).value = f.text;
  }
  for (const r of radios("hold")) r.checked = r.value === c.mode;
  const x = state.explorer.xAxis();
  const axis = $("x-axis", HTMLSelectElement);
  if (axis.value !== x) axis.value = x;
  for (const r of radios("units")) r.checked = r.value === c.units;
}

/** The radio buttons named `name`. @param {string} name */
function radios(name) {
  return /** @type {NodeListOf<HTMLInputElement>} */ (document.querySelectorAll(`input[name="${name}"]`));
}

/** Switch the slider of `setting` between its span and log10 of the same span. */
function bindLogScale(setting) {
  const { min, max, step, log_step: logStep } = setting.slider;
  const box = $input(`${setting.dom_id}-log`);
  box.addEventListener("change", () => {
    const s = $input(setting.dom_id);
    if (box.checked) {
      s.min = String(Math.log10(min));
      s.max = String(Math.log10(max));
      s.step = String(logStep);
      s.dataset.scale = "log";
    } else {
      s.min = String(min);
      s.max = String(max);
      s.step = String(step);
      delete s.dataset.scale;
    }
    guarded(() => syncControls())();
  });
}

/** Write the state into the URL (debounced): the settings, the bot's view options and the page's own keys. */
export function scheduleUrl() {
  clearTimeout(url.timer);
  url.timer = setTimeout(() => {
    if (state.explorer === null) return; // restarting: the restart schedules it again
    const current = new URLSearchParams(location.search);
    const extra = ["embed", "controls", "debug", "theme", "show", "present", "pin", "mapx", "mapy", "mapn", "fit", "origin"].filter((k) => current.has(k)).map((k) => `&${k}=${encodeURIComponent(current.get(k))}`).join("");
    history.replaceState(null, "", `${location.pathname}?${state.explorer.query()}${viewQuery()}${extra}`);
  }, 250);
}

/**
 * After any change of settings (and after a restart of the solver): controls and
 * read-outs now, chart now; the full curve is computed again only if it changed (not for
 * f or the units).
 */
export function changed(except) {
  syncControls(except);
  scheduleFullCurve();
  state.dirty.chart = state.dirty.bot = state.dirty.timeSeries = true;
  renderReadouts(state.explorer.readouts());
  syncTravelControls();
  state.lastGoodQuery = state.explorer.query() + viewQuery();
  scheduleContactLimits();
  state.settingsVersion += 1;
  if ($input("exaggeration-auto").checked) {
    const e = state.explorer.suggestedExaggeration();
    $input("exaggeration").value = String(e);
    $("exaggeration-value").textContent = String(e);
  }
  scheduleUrl();
}

/** Set `key` to `value` from the input `id`; a validation error is shown at the field. */
function apply(key, value, id) {
  const field = id.replace(/-value$/, "");
  guarded(() => {
    state.explorer.set(key, value);
    fieldError(field, "");
    changed(id);
  }, (err) => fieldError(field, err))();
}

/** Bind the parameter controls, the amplitude and unit switches, reset and the animation controls. */
export function bindControls() {
  for (const setting of sliderSettings()) {
    const { dom_id: id, field_id: field, url_key: key } = setting;
    const slider = $input(id);
    slider.addEventListener("input", () => apply(key, sliderToValue(id, slider.value), id));
    const box = $input(field);
    box.addEventListener("input", () => {
      if (box.value.trim() === "") return;
      apply(key, Number(box.value), field);
    });
    $(field).addEventListener("change", guarded(() => syncControls()));
    if (setting.slider.log_step !== null) bindLogScale(setting);
  }
  // The chart range: number fields only, one shared error line.
  for (const { field_id: id, url_key: key } of state.registry.filter((s) => s.slider === null)) {
    $(id).addEventListener("change", guarded((e) => {
      state.explorer.set(key, Number(e.target.value));
      fieldError("range", "");
      changed(id);
    }, (err) => fieldError("range", err)));
  }
  for (const r of document.querySelectorAll('input[name="hold"]')) {
    r.addEventListener("change", guarded((e) => {
      state.explorer.setMode(e.target.value);
      changed();
    }, (err) => {
      fieldError("eta", err);
      guarded(() => syncControls())();
    }));
  }
  // The chart's horizontal axis (URL key `x`): a new curve against that parameter.
  $("x-axis").addEventListener("change", guarded((e) => {
    state.explorer.setX(e.target.value);
    changed();
  }, (err) => {
    $("chart-status").textContent = `cannot draw the chart against ${$("x-axis", HTMLSelectElement).value}: ${err}`;
    guarded(() => syncControls())();
  }));
  for (const r of document.querySelectorAll('input[name="units"]')) {
    r.addEventListener("change", guarded((e) => {
      state.explorer.setUnits(e.target.value);
      changed();
    }));
  }
  $("reset").addEventListener("click", guarded(() => {
    state.explorer.reset();
    clearFieldErrors();
    fieldError("range", "");
    showBanner("");
    changed();
  }));
  $("step").addEventListener("click", guarded(() => {
    if (inTravelView()) {
      stepTravel();
      return;
    }
    // One eighth of a shaker period of animation time at the current slow motion.
    const s = JSON.parse(state.explorer.settingsJson());
    state.animationTime += Number($input("slowmo").value) / s.freq_hz / 8;
    state.dirty.bot = true;
  }));
  matchMedia("(prefers-color-scheme: dark)").addEventListener("change", () => {
    if (page.theme === null) markAllDirty();
  });
  $("play").addEventListener("click", () => {
    state.playing = !state.playing;
    showPlaying();
    state.lastFrameMs = null;
    state.dirty.bot = true;
  });
  for (const id of ["slowmo", "exaggeration"]) {
    const slider = $input(id);
    slider.addEventListener("input", () => {
      $(`${id}-value`).textContent = slider.value;
      if (id === "exaggeration") $input("exaggeration-auto").checked = false;
      state.dirty.bot = true;
    });
  }
  $("exaggeration-auto").addEventListener("change", guarded(() => changed()));
}

/** Show on the Play/Pause button whether the animation runs. */
export function showPlaying() {
  $("play").textContent = state.playing ? "Pause" : "Play";
  $("play").setAttribute("aria-pressed", String(state.playing));
}

/**
 * Bind the preset buttons: each loads its query and says what to look for. The two-lane
 * preset ("Both directions at once", `.preset-lanes`) is one of them; its query sets f2.
 */
export function bindPresets() {
  for (const b of /** @type {NodeListOf<HTMLElement>} */ (document.querySelectorAll(".preset, .preset-lanes"))) {
    b.addEventListener("click", guarded(() => {
      const warnings = JSON.parse(state.explorer.loadQuery(b.dataset.query));
      showMessages(warnings);
      clearFieldErrors();
      $("preset-note").textContent = b.dataset.note;
      changed();
    }));
  }
}

/**
 * The offer of `#model-limit` (readouts.js): "Continue with a friction limit" sets the
 * setting its `data-key` names to its `data-value` as the slider would, and opens the
 * "More" controls where that setting's slider is.
 */
export function bindLimitOffer() {
  const button = $("continue-friction-limit");
  button.addEventListener("click", () => {
    const key = button.dataset.key ?? "";
    const value = Number(button.dataset.value);
    const setting = state.registry.find((s) => s.url_key === key);
    if (setting === undefined || !Number.isFinite(value)) return;
    $(setting.dom_id).closest("details")?.setAttribute("open", "");
    guarded(() => {
      state.explorer.set(key, value);
      fieldError(setting.dom_id, "");
      changed(); // every control, the read-outs, the curves and the URL
    }, (err) => fieldError(setting.dom_id, err))();
  });
}

/**
 * `?embed=1` and `?controls=...`: the compact layout and which sliders are shown. Returns
 * the mistakes among the layout options, each named for the messages area: a control
 * name that is not one, a list that names none (every slider is then shown), a theme that
 * is not light or dark.
 */
export function applyLayoutOptions() {
  const mistakes = [];
  const theme = new URLSearchParams(location.search).get("theme");
  if (theme !== null && page.theme === null) mistakes.push(`theme = '${theme}' is not 'light' or 'dark'; following the system's scheme`);
  if (page.embed) document.body.classList.add("embed");
  let wanted = page.controls ?? (page.embed ? "k,alpha,f" : null);
  if (wanted === null) return mistakes;
  const controls = /** @type {NodeListOf<HTMLElement>} */ (document.querySelectorAll(".control[data-key]"));
  const known = new Set([...[...controls].map((el) => el.dataset.key), "fmin", "fmax"]);
  const names = wanted.split(",").map((k) => k.trim()).filter((k) => k !== "");
  for (const name of names.filter((k) => !known.has(k))) mistakes.push(`controls: '${name}' is not a control (use ${[...known].join(", ")})`);
  if (!names.some((k) => known.has(k))) {
    mistakes.push(`controls = '${wanted}' names no control; showing every slider`);
    wanted = [...known].join(",");
  }
  const keys = new Set(wanted.split(",").map((k) => k.trim()));
  for (const el of controls) el.hidden = !keys.has(el.dataset.key);
  const amplitude = /** @type {HTMLElement | null} */ (document.querySelector("fieldset.amplitude"));
  if (amplitude) amplitude.hidden = !keys.has("eta") && !keys.has("A");
  const more = /** @type {HTMLElement | null} */ (document.querySelector("details.more"));
  if (more) more.hidden = !keys.has("g") && !keys.has("fmin") && !keys.has("fmax");
  return mistakes;
}
