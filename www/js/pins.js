// Pinned designs: "Pin this design" (`#pin`) keeps up to four full-model curves on the
// chart, each in its own colour with a legend entry naming what differs from the current
// design; `#pins` lists them (a colour swatch, the name, a remove button each). Pinning
// copies the current complete curve inside the Explorer: nothing is solved again, and no
// later change of the settings touches a pin. Pins read from a link (URL key `pin`, see
// src/explorer/pins.rs) are computed once, in the design worker, after the main curve is
// complete and settled (`secondaryMayRun`), never competing with it. The frame loop calls
// `updatePins` (through design.js), which also binds the button on its first call.
import { $, isDark, optional$, state, WAITS_TEXT } from "./state.js";
import { guarded } from "./solver.js";
import { scheduleUrl, showMessages } from "./controls.js";
import { JOB, MSG } from "./protocol.js";
import { Lane, mayStart } from "./jobs.js";

/** The pins' state on the page, private to this module. */
const pins = {
  /** The Explorer handle the pins were loaded into (a restart makes a new one). */
  explorer: null,
  /** The `pin` value last written to the URL (reloaded into a new Explorer after a restart). */
  value: new URLSearchParams(location.search).get("pin") ?? "",
  /** The job kind JOB.PINS (jobs.js): the curves of pins from a link, a fresh worker per job. */
  lane: new Lane(JOB.PINS, guarded((m) => receive(m))),
  /** The Explorer the running job's curves go to, or null. @type {any} */
  jobExplorer: null,
  /** Whether the curves of pins from a link wait for the main curve to be computed. */
  jobsWaiting: false,
  /** A pin asked for while the curve computes: {curveId}, or null. */
  waiting: null,
  /** Curves of pins computed in the worker so far (for the tests: `data-jobs` on `#pins`). */
  jobs: 0,
  /** The last list drawn (JSON), so `#pins` is rebuilt only when it changes. */
  shownJson: "",
};

/** The message under the pin button. */
function say(text) {
  $("pin-status").textContent = text;
}

/** Put the pins' `pin` value into the URL (the debounced writer keeps it from then on). */
function writeUrl() {
  pins.value = state.explorer.pinsUrlValue();
  const q = new URLSearchParams(location.search);
  if (pins.value) q.set("pin", pins.value);
  else q.delete("pin");
  const query = readable(q.toString());
  history.replaceState(null, "", `${location.pathname}?${query}`);
  scheduleUrl();
}

/** A query with the pin value's separators (`:`, `,`, `;`) unescaped, as they may stand in a URL. */
export function readable(query) {
  return query.replace(/%3A/gi, ":").replace(/%2C/gi, ",").replace(/%3B/gi, ";");
}

/** `&pin=...` for a link (empty without pins). */
export function pinQuery() {
  const value = state.explorer.pinsUrlValue();
  return value ? `&pin=${readable(encodeURIComponent(value))}` : "";
}

/** Whether the chart's axis is the frequency (another engineer's `#x-axis`, when present). */
function chartAlongFrequency() {
  const axis = optional$("x-axis");
  return !(axis instanceof HTMLSelectElement) || axis.value === "" || axis.value === "f";
}

/** Rebuild `#pins` from the Explorer's list when it changed. */
function renderList() {
  const json = state.explorer.pinsJson(isDark());
  if (json === pins.shownJson) return;
  pins.shownJson = json;
  const { pins: list, max, shown } = JSON.parse(json);
  const ul = $("pins");
  ul.replaceChildren();
  for (const p of list) {
    const li = document.createElement("li");
    li.dataset.id = String(p.id);
    li.dataset.state = p.complete ? "ready" : "computing";
    const swatch = document.createElement("span");
    swatch.className = "pin-swatch";
    swatch.style.backgroundColor = p.colour;
    const label = document.createElement("span");
    label.className = "pin-label";
    const progress = pins.jobsWaiting ? WAITS_TEXT : `computing… ${Math.round((100 * p.done) / Math.max(1, p.total))}%`;
    label.textContent = p.complete ? p.label : `${p.label} (${progress})`;
    const remove = document.createElement("button");
    remove.type = "button";
    remove.className = "pin-remove";
    remove.textContent = "Remove";
    remove.setAttribute("aria-label", `Remove ${p.label.split(":")[0]}`);
    remove.addEventListener("click", guarded(() => {
      state.explorer.removePin(p.id);
      say("");
      changedPins();
    }));
    li.append(swatch, label, remove);
    ul.append(li);
  }
  ul.dataset.count = String(list.length);
  $("pin").title = list.length >= max ? `at most ${max} designs can be pinned` : "";
  $("pins-note").hidden = shown;
}

/** After a pin was added or removed: list, chart and URL. */
function changedPins() {
  renderList();
  state.dirty.chart = true;
  writeUrl();
}

/** Pin the current design now (its curve is complete); says why when it cannot. */
function pinNow() {
  try {
    state.explorer.pinCurrent();
    say("");
    changedPins();
  } catch (err) {
    if (typeof err !== "string") throw err;
    say(err);
  }
}

/** `#pin`: pin now, or wait for the curve that is still computing. */
function onPin() {
  if (state.fullCurveDone) {
    pinNow();
    return;
  }
  pins.waiting = { curveId: state.explorer.fullCurveId() };
  say("The pin waits for the full model's curve, which is still computing…");
}

/** Compute the curves of pins read from a link, once, in the design worker. */
function startJobs() {
  pins.shownJson = ""; // the list no longer says that it waits
  const jobs = JSON.parse(state.explorer.pinJobs());
  stopJobs();
  if (jobs.length === 0) return;
  if (!pins.lane.run({ jobs })) {
    say(`The pinned curves cannot be computed here: ${pins.lane.refused}`);
    return;
  }
  pins.jobExplorer = state.explorer;
  pins.jobs += jobs.length;
  $("pins").dataset.jobs = String(pins.jobs);
}

/** Stop computing the curves of pins. */
function stopJobs() {
  pins.lane.stop();
  pins.jobExplorer = null;
}

/** An answer of the pins' job. @param {import("./protocol.js").FromWorker} m */
function receive(m) {
  const explorer = pins.jobExplorer;
  if (explorer === null || state.explorer !== explorer) return;
  if (m.type === MSG.PIN_POINTS) {
    try {
      explorer.pushPinPoints(m.id, m.records);
    } catch (err) {
      if (typeof err !== "string") throw err; // a pin removed meanwhile: its points are dropped
    }
    renderList();
    state.dirty.chart = true;
  } else if (m.type === MSG.DONE || m.type === MSG.FAILED) {
    if (m.type === MSG.FAILED) say(`A pinned curve could not be computed: ${m.error}`);
    stopJobs();
  }
}

/** Load the pins of the URL (or, after a restart, the last ones) into a new Explorer. */
function loadPins() {
  pins.explorer = state.explorer;
  pins.shownJson = "";
  if (!pins.value) {
    renderList();
    return;
  }
  const problems = JSON.parse(state.explorer.loadPins(pins.value));
  if (problems.length) {
    const shown = [...document.querySelectorAll("#messages li")].map((li) => li.textContent);
    showMessages([...shown, ...problems]);
  }
  stopJobs();
  pins.jobsWaiting = true;
  renderList();
  state.dirty.chart = true;
}

/**
 * Once per animation frame: bind `#pin` (first call), load the pins into a new Explorer,
 * compute the curves of pins from a link once the main curve allows it, hide the pinned
 * curves while the chart's axis is not f, and make a waiting pin once its
 * curve is complete (or drop it when the settings changed meanwhile).
 */
export function updatePins() {
  const explorer = state.explorer;
  if (explorer === null) return;
  if (pins.explorer === null) $("pin").addEventListener("click", guarded(onPin));
  if (pins.explorer !== explorer) loadPins();
  if (pins.jobsWaiting && mayStart(JOB.PINS)) {
    pins.jobsWaiting = false;
    startJobs();
  }
  const along = chartAlongFrequency();
  if (JSON.parse(pins.shownJson || "{}").shown !== along) {
    explorer.setPinsShown(along);
    state.dirty.chart = true;
  }
  renderList(); // the names say what differs from the current design, which may change
  if (pins.waiting !== null) {
    if (explorer.fullCurveId() !== pins.waiting.curveId) {
      pins.waiting = null;
      say("The settings changed before the curve was complete: nothing was pinned.");
    } else if (state.fullCurveDone) {
      pins.waiting = null;
      pinNow();
    }
  }
}

/** The curves CSV with a block per pinned design. */
export function curvesCsv() {
  return state.explorer.curvesCsvWithPins();
}
