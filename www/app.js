// The explorer page: binds the controls to the wasm Explorer handle, keeps the URL in step,
// spreads the full-model sweep over animation frames, and runs the bot animation.
// Everything numeric comes from the Rust solver; this file only moves values around.
import init, { Explorer } from "./pkg/bristlebot.js";

const $ = (id) => document.getElementById(id);

/** Slider controls: element id (the range input), URL key. The number field is `${id}-value`. */
const CONTROLS = [
  ["stiffness", "k"],
  ["angle", "alpha"],
  ["frequency", "f"],
  ["eta", "eta"],
  ["amplitude", "A"],
  ["mass", "M"],
  ["length", "L"],
  ["friction", "mu"],
  ["gravity", "g"],
];
const LOG_RANGE = [0.5, 50]; // stiffness slider span in log mode [mN·m]
const BUDGET_MS = 8; // full-model work per frame, so dragging stays smooth

let explorer = null;
let fullDone = false;
let playing = !matchMedia("(prefers-reduced-motion: reduce)").matches;
let animTime = 0;
let lastFrame = null;
let chartDirty = true;
let botDirty = true;
let urlTimer = null;

function showBanner(text) {
  const el = $("error-banner");
  el.textContent = text;
  el.hidden = !text;
}

function showMessages(list) {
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

function fieldError(id, text) {
  const el = $(`${id}-error`) ?? $("range-error");
  if (el) el.textContent = text ?? "";
  const input = $(id);
  if (input) input.setAttribute("aria-invalid", text ? "true" : "false");
}

function isDark() {
  return matchMedia("(prefers-color-scheme: dark)").matches;
}

// ---- controls <-> settings ------------------------------------------------------------

function sliderToValue(id, raw) {
  if (id === "stiffness" && $("stiffness-log").checked) return 10 ** Number(raw);
  return Number(raw);
}

function valueToSlider(id, value) {
  if (id === "stiffness" && $("stiffness-log").checked) return Math.log10(value);
  return value;
}

function trim(v) {
  return Number.isFinite(v) ? String(Number(v.toPrecision(6))) : "";
}

/** Put the explorer's settings into every control (except the one being edited). */
function syncControls(except) {
  const s = JSON.parse(explorer.settingsJson());
  const byKey = { k: s.stiffness_mnm, alpha: s.alpha_deg, f: s.freq_hz, M: s.mass_g, L: s.length_mm, mu: s.mu, eta: s.eta, A: s.amplitude_mm, g: s.gravity };
  for (const [id, key] of CONTROLS) {
    const v = byKey[key];
    if (id !== except) $(id).value = String(valueToSlider(id, v));
    if (`${id}-value` !== except) $(`${id}-value`).value = trim(v);
  }
  if (except !== "fmin") $("fmin").value = trim(s.f_min_hz);
  if (except !== "fmax") $("fmax").value = trim(s.f_max_hz);
  $("hold-eta").checked = s.mode === "Eta";
  $("hold-A").checked = s.mode === "ShakerMm";
  $("units-mm").checked = s.units === "MmPerS";
  $("units-w").checked = s.units === "Normalised";
}

function scheduleUrl() {
  clearTimeout(urlTimer);
  urlTimer = setTimeout(() => {
    const embed = new URLSearchParams(location.search);
    const extra = ["embed", "controls"].filter((k) => embed.has(k)).map((k) => `&${k}=${encodeURIComponent(embed.get(k))}`).join("");
    history.replaceState(null, "", `${location.pathname}?${explorer.query()}${extra}`);
  }, 250);
}

/** After any change of settings: read-outs now, chart now, full curve restarts. */
function changed(except) {
  syncControls(except);
  fullDone = false;
  $("chart").dataset.state = "computing";
  chartDirty = true;
  botDirty = true;
  renderReadouts();
  if ($("exaggeration-auto").checked) {
    const e = explorer.suggestedExaggeration();
    $("exaggeration").value = String(e);
    $("exaggeration-value").textContent = String(e);
  }
  scheduleUrl();
}

function apply(key, value, id) {
  try {
    explorer.set(key, value);
    fieldError(id.replace(/-value$/, ""), "");
    changed(id);
  } catch (err) {
    fieldError(id.replace(/-value$/, ""), String(err));
  }
}

function bindControls() {
  for (const [id, key] of CONTROLS) {
    $(id).addEventListener("input", (e) => apply(key, sliderToValue(id, e.target.value), id));
    $(`${id}-value`).addEventListener("input", (e) => {
      if (e.target.value.trim() === "") return;
      apply(key, Number(e.target.value), `${id}-value`);
    });
    $(`${id}-value`).addEventListener("change", () => syncControls());
  }
  $("stiffness-log").addEventListener("change", (e) => {
    const s = $("stiffness");
    if (e.target.checked) {
      s.min = String(Math.log10(LOG_RANGE[0]));
      s.max = String(Math.log10(LOG_RANGE[1]));
      s.step = "0.001";
      s.dataset.scale = "log";
    } else {
      s.min = String(LOG_RANGE[0]);
      s.max = String(LOG_RANGE[1]);
      s.step = "0.01";
      delete s.dataset.scale;
    }
    syncControls();
  });
  for (const id of ["fmin", "fmax"]) {
    $(id).addEventListener("change", (e) => {
      try {
        explorer.set(id, Number(e.target.value));
        fieldError("range", "");
        changed(id);
      } catch (err) {
        fieldError("range", String(err));
      }
    });
  }
  for (const r of document.querySelectorAll('input[name="hold"]')) {
    r.addEventListener("change", (e) => {
      try {
        explorer.setMode(e.target.value);
        changed();
      } catch (err) {
        fieldError("eta", String(err));
        syncControls();
      }
    });
  }
  for (const r of document.querySelectorAll('input[name="units"]')) {
    r.addEventListener("change", (e) => {
      explorer.setUnits(e.target.value);
      changed();
    });
  }
  $("reset").addEventListener("click", () => {
    explorer.reset();
    for (const [id] of CONTROLS) fieldError(id, "");
    fieldError("range", "");
    changed();
  });
  $("play").addEventListener("click", () => {
    playing = !playing;
    $("play").textContent = playing ? "Pause" : "Play";
    $("play").setAttribute("aria-pressed", String(playing));
    lastFrame = null;
    botDirty = true;
  });
  for (const id of ["slowmo", "exaggeration"]) {
    $(id).addEventListener("input", (e) => {
      $(`${id}-value`).textContent = e.target.value;
      if (id === "exaggeration") $("exaggeration-auto").checked = false;
      botDirty = true;
    });
  }
  $("exaggeration-auto").addEventListener("change", () => changed());
}

// ---- read-outs ---------------------------------------------------------------------------

function setOut(id, value, text) {
  const el = $(id);
  if (value === null || value === undefined) {
    el.dataset.value = "";
  } else {
    el.dataset.value = String(value);
  }
  el.textContent = text;
}

function fmt(v, digits = 4) {
  if (!Number.isFinite(v)) return "–";
  const a = Math.abs(v);
  if (a !== 0 && (a < 1e-3 || a >= 1e5)) return v.toExponential(digits - 1);
  return v.toPrecision(digits);
}

function renderReadouts() {
  const r = JSON.parse(explorer.readouts());
  setOut("f-inv", r.f_inv_hz, `${r.f_inv_hz.toFixed(2)} Hz`);
  setOut("f-inv-loaded", r.f_inv_loaded_hz, `${r.f_inv_loaded_hz.toFixed(2)} Hz`);
  setOut("w-star", r.w_star, `${fmt(r.w_star)}  (η²w* → ${fmt(r.w_star_velocity_mm_s, 3)} mm/s)`);
  setOut("w-star-loaded", r.w_star_loaded, `${fmt(r.w_star_loaded)}  (→ ${fmt(r.w_star_loaded_velocity_mm_s, 3)} mm/s)`);
  const full = r.full;
  if (full.status === "ok") {
    setOut("mean-velocity", full.mean_velocity_mm_s, `${fmt(full.mean_velocity_mm_s, 3)} mm/s`);
    $("mean-velocity").dataset.state = "ok";
  } else {
    setOut("mean-velocity", null, full.status === "contact_lost" ? "contact lost" : "not converged");
    $("mean-velocity").dataset.state = full.status;
  }
  setOut("direction", r.direction.replace(" ", "-"), r.direction);
  setOut("eta-readout", r.eta, fmt(r.eta, 4));
  setOut("amplitude-readout", r.amplitude_mm, `${fmt(r.amplitude_mm, 4)} mm`);
  if (full.n_min === null) setOut("n-min", null, full.status === "contact_lost" ? "≤ 0 (contact lost)" : "–");
  else setOut("n-min", full.n_min, fmt(full.n_min, 4));
  $("sentence").textContent = r.sentence;
}

// ---- canvases ------------------------------------------------------------------------------

function sizeCanvas(canvas, aspect, minH, maxH) {
  const dpr = window.devicePixelRatio || 1;
  const cssW = canvas.parentElement.clientWidth || 600;
  const cssH = Math.round(Math.min(maxH, Math.max(minH, cssW * aspect)));
  canvas.style.width = `${cssW}px`;
  canvas.style.height = `${cssH}px`;
  const w = Math.round(cssW * dpr);
  const h = Math.round(cssH * dpr);
  if (canvas.width !== w || canvas.height !== h) {
    canvas.width = w;
    canvas.height = h;
    return true;
  }
  return false;
}

function drawChart() {
  const canvas = $("chart");
  sizeCanvas(canvas, 0.55, 300, 560);
  explorer.drawChart(canvas, window.devicePixelRatio || 1, isDark());
  chartDirty = false;
}

function drawBot() {
  const canvas = $("bot");
  sizeCanvas(canvas, 0.4, 170, 460);
  explorer.drawBot(canvas, animTime, Number($("slowmo").value), Number($("exaggeration").value), playing, window.devicePixelRatio || 1, isDark());
  botDirty = false;
}

function bindHover() {
  const canvas = $("chart");
  const line = $("hover-line");
  const box = $("hover-readout");
  canvas.addEventListener("pointermove", (e) => {
    const rect = canvas.getBoundingClientRect();
    const dpr = window.devicePixelRatio || 1;
    const v = JSON.parse(explorer.hover((e.clientX - rect.left) * dpr));
    if (!v) {
      line.hidden = box.hidden = true;
      return;
    }
    const unit = v.units === "MmPerS" ? " mm/s" : "";
    box.replaceChildren();
    const rows = [
      `f = ${v.f_hz.toFixed(2)} Hz`,
      `paper: ${fmt(v.paper, 3)}${unit}`,
      `loaded: ${fmt(v.loaded, 3)}${unit}`,
      `full: ${v.full === null ? v.full_status : fmt(v.full, 3) + unit}`,
    ];
    for (const t of rows) {
      const p = document.createElement("div");
      p.textContent = t;
      box.append(p);
    }
    const x = e.clientX - rect.left;
    line.style.left = `${x}px`;
    box.style.left = `${Math.min(x + 12, rect.width - 170)}px`;
    line.hidden = box.hidden = false;
  });
  canvas.addEventListener("pointerleave", () => {
    line.hidden = box.hidden = true;
  });
}

// ---- the frame loop ----------------------------------------------------------------------

function frame(now) {
  try {
    if (!fullDone) {
      const start = performance.now();
      let more = true;
      while (more && performance.now() - start < BUDGET_MS) more = explorer.advance();
      fullDone = !more;
      chartDirty = true;
      const pct = Math.round(explorer.progress() * 100);
      $("chart-status").textContent = fullDone ? "full model: ready" : `computing the full model… ${pct}%`;
      if (fullDone) $("chart").dataset.state = "ready";
    }
    if (chartDirty) drawChart();
    if (playing) {
      if (lastFrame !== null) animTime += Math.min(0.1, (now - lastFrame) / 1000);
      lastFrame = now;
      botDirty = true;
    }
    if (botDirty) drawBot();
  } catch (err) {
    showBanner(`Something went wrong while drawing: ${err}. The controls still work; try another value.`);
  }
  requestAnimationFrame(frame);
}

async function main() {
  try {
    await init();
    explorer = new Explorer();
  } catch (err) {
    showBanner(`The solver could not start: ${err}`);
    return;
  }
  showMessages(JSON.parse(explorer.loadQuery(location.search)));
  bindControls();
  bindHover();
  $("play").textContent = playing ? "Pause" : "Play";
  $("play").setAttribute("aria-pressed", String(playing));
  changed();
  new ResizeObserver(() => {
    chartDirty = true;
    botDirty = true;
  }).observe($("chart-wrap"));
  requestAnimationFrame(frame);
}

main();
