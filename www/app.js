// The explorer page: binds the controls to the wasm Explorer handle, keeps the URL in step,
// spreads the full-model sweep over animation frames, and runs the bot animation.
// Everything numeric comes from the Rust solver; this file only moves values around.
import init, { Explorer, lastPanic, debugPanic, parameterSpecs } from "./pkg/bristlebot.js";

const $ = (id) => document.getElementById(id);

/**
 * The settings registry from Rust (`parameterSpecs`): for each setting its URL key, the id
 * of its range input (`dom_id`) and number field (`field_id`), its slider. Filled in main().
 */
let SETTINGS = [];
/** The settings with a slider and a number field. */
let CONTROLS = [];
const BUDGET_MS = 8; // full-model work per frame, so dragging stays smooth

let explorer = null;
let fullDone = false;
let playing = !matchMedia("(prefers-reduced-motion: reduce)").matches;
let animTime = 0;
let lastFrame = null;
let chartDirty = true;
let botDirty = true;
let urlTimer = null;
let tsDirty = true;
let contactDirty = true;
let contactWorker = null;
let contactKey = "";
let contactGeneration = 0;
let contactTimer = null;
let contactSamples = []; // [f, eta_max or NaN] from the worker, for the current bot
let liveTimer = null;
let lastAnnounced = "";
let lastGoodQuery = "";
let wasmExports = null;
const page = new URLSearchParams(location.search);
const EMBED = page.get("embed") === "1";

function showBanner(text) {
  const el = $("error-banner");
  el.textContent = text;
  el.hidden = !text;
}

/**
 * A failure that is not a validation message: a Rust panic (a WebAssembly.RuntimeError) or
 * a JS bug. Show the banner, start a fresh solver with the last good settings, carry on.
 */
let recoveries = [];
function recover(err) {
  const now = performance.now();
  recoveries = recoveries.filter((t) => now - t < 5000);
  recoveries.push(now);
  if (recoveries.length > 3) {
    showBanner(`The solver keeps failing (${err}); please reload the page.`);
    return;
  }
  const panic = err instanceof WebAssembly.RuntimeError ? lastPanic()?.replace(/\s+/g, " ") : null;
  const what = panic ? `the solver stopped with an internal error (${panic})` : `something went wrong (${err})`;
  showBanner(`Sorry: ${what}. It has been restarted with your last valid settings; the rest of the page keeps working.`);
  try {
    explorer = new Explorer();
    explorer.loadQuery(lastGoodQuery);
    fullDone = false;
    contactKey = "";
    changed();
  } catch (again) {
    showBanner(`The solver could not be restarted (${again}); please reload the page.`);
  }
}

/** Validation errors from Rust arrive as strings; anything else is a failure. */
function isValidationError(err) {
  return typeof err === "string";
}

/** Wrap an event handler so that a failure shows the banner and restarts the solver. */
function guarded(handler) {
  return (...args) => {
    try {
      return handler(...args);
    } catch (err) {
      if (isValidationError(err)) showBanner(err);
      else recover(err);
    }
  };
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

/** True when the slider `id` is on its log scale (its `${id}-log` box is checked). */
function isLog(id) {
  return $(`${id}-log`)?.checked ?? false;
}

function sliderToValue(id, raw) {
  return isLog(id) ? 10 ** Number(raw) : Number(raw);
}

function valueToSlider(id, value) {
  return isLog(id) ? Math.log10(value) : value;
}

/** Put the explorer's settings into every control (except the one being edited). */
function syncControls(except) {
  const c = JSON.parse(explorer.controlValues());
  const byKey = new Map(c.fields.map((f) => [f.key, f]));
  for (const s of SETTINGS) {
    const f = byKey.get(s.url_key);
    if (s.slider && s.dom_id !== except) $(s.dom_id).value = String(valueToSlider(s.dom_id, f.value));
    if (s.field_id !== except) $(s.field_id).value = f.text;
  }
  for (const r of document.querySelectorAll('input[name="hold"]')) r.checked = r.value === c.mode;
  for (const r of document.querySelectorAll('input[name="units"]')) r.checked = r.value === c.units;
}

function scheduleUrl() {
  clearTimeout(urlTimer);
  urlTimer = setTimeout(() => {
    const embed = new URLSearchParams(location.search);
    const extra = ["embed", "controls", "debug"].filter((k) => embed.has(k)).map((k) => `&${k}=${encodeURIComponent(embed.get(k))}`).join("");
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
  tsDirty = true;
  renderReadouts();
  lastGoodQuery = explorer.query();
  scheduleContactLimits();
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
    if (isValidationError(err)) fieldError(id.replace(/-value$/, ""), err);
    else recover(err);
  }
}

/** Switch slider `spec.dom_id` between its linear span and log10 of it (same span). */
function bindLogScale(spec) {
  const { min, max, step, log_step: logStep } = spec.slider;
  $(`${spec.dom_id}-log`).addEventListener("change", (e) => {
    const s = $(spec.dom_id);
    if (e.target.checked) {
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
    syncControls();
  });
}

function bindControls() {
  for (const { dom_id: id, field_id: field, url_key: key } of CONTROLS) {
    $(id).addEventListener("input", (e) => apply(key, sliderToValue(id, e.target.value), id));
    $(field).addEventListener("input", (e) => {
      if (e.target.value.trim() === "") return;
      apply(key, Number(e.target.value), field);
    });
    $(field).addEventListener("change", () => syncControls());
  }
  for (const spec of CONTROLS) if (spec.slider.log_step !== null) bindLogScale(spec);
  for (const { field_id: id, url_key: key } of SETTINGS.filter((s) => !s.slider)) {
    $(id).addEventListener("change", (e) => {
      try {
        explorer.set(key, Number(e.target.value));
        fieldError("range", "");
        changed(id);
      } catch (err) {
        if (isValidationError(err)) fieldError("range", err);
        else recover(err);
      }
    });
  }
  for (const r of document.querySelectorAll('input[name="hold"]')) {
    r.addEventListener("change", (e) => {
      try {
        explorer.setMode(e.target.value);
        changed();
      } catch (err) {
        if (!isValidationError(err)) return recover(err);
        fieldError("eta", err);
        syncControls();
      }
    });
  }
  for (const r of document.querySelectorAll('input[name="units"]')) {
    r.addEventListener("change", guarded((e) => {
      explorer.setUnits(e.target.value);
      changed();
    }));
  }
  $("reset").addEventListener("click", guarded(() => {
    explorer.reset();
    for (const { dom_id: id } of CONTROLS) fieldError(id, "");
    fieldError("range", "");
    showBanner("");
    changed();
  }));
  $("step").addEventListener("click", guarded(() => {
    // One eighth of a shaker period of animation time at the current slow motion.
    const s = JSON.parse(explorer.settingsJson());
    animTime += Number($("slowmo").value) / s.freq_hz / 8;
    botDirty = true;
  }));
  matchMedia("(prefers-color-scheme: dark)").addEventListener("change", () => {
    chartDirty = botDirty = tsDirty = contactDirty = true;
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

/** Every read-out's text, data-value and data-state come from Rust as they are shown. */
function renderReadouts() {
  const r = JSON.parse(explorer.readouts());
  for (const out of r.shown) {
    const el = $(out.id);
    el.dataset.value = out.value === null ? "" : String(out.value);
    el.textContent = out.text;
    if (out.state !== null) el.dataset.state = out.state;
  }
  announce(r.announcement);
  $("sentence").textContent = r.sentence;
}

/** Tell screen-reader users about the direction and speed, once they settle. */
function announce(text) {
  clearTimeout(liveTimer);
  liveTimer = setTimeout(() => {
    if (text !== lastAnnounced) {
      $("live").textContent = text;
      lastAnnounced = text;
    }
  }, 600);
}

// ---- contact limit (worker) ----------------------------------------------------------------

function scheduleContactLimits() {
  // The contact limit depends on the bot and the chart range, not on f or the amplitude.
  const q = new URLSearchParams(explorer.query());
  for (const k of ["f", "eta", "A", "units"]) q.delete(k);
  const key = q.toString();
  contactDirty = true;
  if (key === contactKey) {
    explorerRefillContact();
    return;
  }
  contactKey = key;
  contactSamples = [];
  // Results still arriving from the old worker belong to the old bot: drop them now.
  contactGeneration += 1;
  contactWorker?.terminate();
  contactWorker = null;
  $("contact-chart").dataset.state = "computing";
  clearTimeout(contactTimer);
  contactTimer = setTimeout(startContactWorker, 300);
}


function explorerRefillContact() {
  for (const [f, e] of contactSamples) explorer.pushContactLimit(f, e);
}

function startContactWorker() {
  if (EMBED) return;
  contactWorker?.terminate();
  contactGeneration += 1;
  const generation = contactGeneration;
  const frequencies = JSON.parse(explorer.contactFrequencies());
  $("contact-status").textContent = `computing 0 of ${frequencies.length}…`;
  try {
    contactWorker = new Worker(new URL("contact-worker.js", import.meta.url), { type: "module" });
  } catch (err) {
    $("contact-status").textContent = `not available: ${err}`;
    return;
  }
  contactWorker.onmessage = (e) => {
    const m = e.data;
    if (m.generation !== contactGeneration) return;
    if (m.done) {
      $("contact-status").textContent = "ready";
      $("contact-chart").dataset.state = "ready";
      return;
    }
    if (m.error) return;
    const eta = m.eta_max === null ? NaN : m.eta_max;
    contactSamples.push([m.f_hz, eta]);
    explorer.pushContactLimit(m.f_hz, eta);
    $("contact-status").textContent = `computing ${contactSamples.length} of ${frequencies.length}…`;
    contactDirty = true;
  };
  contactWorker.onerror = (e) => {
    $("contact-status").textContent = `the background computation failed: ${e.message ?? e}`;
  };
  contactWorker.postMessage({ generation, query: explorer.query(), frequencies });
}

// ---- presets, sharing, export --------------------------------------------------------------

function bindPresets() {
  for (const b of document.querySelectorAll(".preset")) {
    b.addEventListener("click", guarded(() => {
      const warnings = JSON.parse(explorer.loadQuery(b.dataset.query));
      showMessages(warnings);
      for (const { dom_id: id } of CONTROLS) fieldError(id, "");
      $("preset-note").textContent = b.dataset.note;
      changed();
    }));
  }
}

function shareUrl(embed) {
  const base = `${location.origin}${location.pathname}?${explorer.query()}`;
  return embed ? `${base}&embed=1` : base;
}

async function copyText(text, what) {
  const out = $("share-output");
  out.value = text;
  try {
    await navigator.clipboard.writeText(text);
    $("share-status").textContent = `${what} copied to the clipboard.`;
  } catch {
    out.focus();
    out.select();
    $("share-status").textContent = `${what} is in the box above: press Ctrl+C (or Cmd+C) to copy it.`;
  }
}

function download(name, blob) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
}

function bindShare() {
  $("copy-link").addEventListener("click", () => copyText(shareUrl(false), "The link"));
  $("copy-embed").addEventListener("click", () => {
    const code = `<iframe src="${shareUrl(true)}" width="640" height="480" title="bristlebot explorer" loading="lazy"></iframe>`;
    copyText(code, "The embed code");
  });
  $("export-csv").addEventListener("click", guarded(() => {
    download("bristlebot-curves.csv", new Blob([explorer.curvesCsv()], { type: "text/csv" }));
  }));
  $("export-json").addEventListener("click", guarded(() => {
    download("bristlebot-state.json", new Blob([explorer.stateJson()], { type: "application/json" }));
  }));
  for (const [button, canvas, name] of [["export-chart-png", "chart", "bristlebot-chart.png"], ["export-bot-png", "bot", "bristlebot-bot.png"]]) {
    $(button).addEventListener("click", () => {
      $(canvas).toBlob((blob) => blob && download(name, blob), "image/png");
    });
  }
}

function applyLayoutOptions() {
  if (EMBED) document.body.classList.add("embed");
  const wanted = page.get("controls") ?? (EMBED ? "k,alpha,f" : null);
  if (wanted === null) return;
  const keys = new Set(wanted.split(",").map((k) => k.trim()));
  for (const el of document.querySelectorAll(".control[data-key]")) {
    el.hidden = !keys.has(el.dataset.key);
  }
  document.querySelector("fieldset.amplitude").hidden = !keys.has("eta") && !keys.has("A");
  document.querySelector("details.more").hidden = !keys.has("g") && !keys.has("fmin") && !keys.has("fmax");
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
  if (EMBED) sizeCanvas(canvas, 0.31, 140, 260);
  else sizeCanvas(canvas, 0.55, 300, 560);
  const compact = canvas.clientWidth < 560;
  explorer.drawChart(canvas, (window.devicePixelRatio || 1) * (EMBED || compact ? 0.8 : 1), isDark(), compact);
  chartDirty = false;
}

function drawBot() {
  const canvas = $("bot");
  if (EMBED) sizeCanvas(canvas, 0.18, 90, 200);
  else sizeCanvas(canvas, 0.4, 170, 460);
  explorer.drawBot(canvas, animTime, Number($("slowmo").value), Number($("exaggeration").value), playing, window.devicePixelRatio || 1, isDark());
  botDirty = false;
}

function drawPanels() {
  if (EMBED) return;
  if (tsDirty) {
    const c = $("timeseries");
    sizeCanvas(c, 0.5, 260, 440);
    explorer.drawTimeSeries(c, window.devicePixelRatio || 1, isDark());
    tsDirty = false;
  }
  if (contactDirty) {
    const c = $("contact-chart");
    sizeCanvas(c, 0.4, 220, 380);
    explorer.drawContactChart(c, window.devicePixelRatio || 1, isDark());
    contactDirty = false;
  }
}

function bindHover() {
  const canvas = $("chart");
  const line = $("hover-line");
  const box = $("hover-readout");
  canvas.addEventListener("pointermove", guarded((e) => {
    const rect = canvas.getBoundingClientRect();
    const dpr = window.devicePixelRatio || 1;
    const v = JSON.parse(explorer.hover((e.clientX - rect.left) * dpr));
    if (!v) {
      line.hidden = box.hidden = true;
      return;
    }
    box.replaceChildren();
    for (const t of v.lines) {
      const p = document.createElement("div");
      p.textContent = t;
      box.append(p);
    }
    const x = e.clientX - rect.left;
    line.style.left = `${x}px`;
    box.style.left = `${Math.min(x + 12, rect.width - 170)}px`;
    line.hidden = box.hidden = false;
  }));
  canvas.addEventListener("pointerleave", () => {
    line.hidden = box.hidden = true;
  });
}

// ---- the frame loop ----------------------------------------------------------------------

function frame(now) {
  const frameStart = performance.now();
  try {
    if (!fullDone) {
      const start = performance.now();
      let more = true;
      while (more && performance.now() - start < BUDGET_MS) more = explorer.advance();
      fullDone = !more;
      chartDirty = true;
      const pct = Math.round(explorer.progress() * 100);
      $("chart-status").textContent = fullDone ? "full model: ready" : `computing the full model… ${pct}%`;
      if (fullDone) {
        $("chart").dataset.state = "ready";
        // For the benchmark: time from navigation to the first complete chart.
        window.__firstFullChartMs ??= performance.now();
      }
    }
    if (chartDirty) drawChart();
    if (playing) {
      if (lastFrame !== null) animTime += Math.min(0.1, (now - lastFrame) / 1000);
      lastFrame = now;
      botDirty = true;
    }
    if (botDirty) drawBot();
    drawPanels();
  } catch (err) {
    recover(err);
  }
  window.__lastFrameWorkMs = performance.now() - frameStart;
  requestAnimationFrame(frame);
}

async function main() {
  try {
    wasmExports = await init();
    SETTINGS = JSON.parse(parameterSpecs());
    CONTROLS = SETTINGS.filter((s) => s.slider !== null);
    explorer = new Explorer();
  } catch (err) {
    showBanner(`The solver could not start: ${err}`);
    return;
  }
  applyLayoutOptions();
  if (page.get("debug") === "1") {
    // Test hook: trigger a Rust panic through the same guard the controls use.
    window.bristlebotDebug = {
      explorer: () => explorer,
      wasmMemoryBytes: () => wasmExports.memory.buffer.byteLength,
      panic: () => {
        try {
          debugPanic();
        } catch (err) {
          recover(err);
        }
      },
    };
  }
  showMessages(JSON.parse(explorer.loadQuery(location.search)));
  bindControls();
  bindPresets();
  bindShare();
  bindHover();
  $("play").textContent = playing ? "Pause" : "Play";
  $("play").setAttribute("aria-pressed", String(playing));
  changed();
  new ResizeObserver(() => {
    chartDirty = botDirty = tsDirty = contactDirty = true;
  }).observe(document.querySelector(".results"));
  if ("serviceWorker" in navigator && !EMBED) {
    navigator.serviceWorker.register(new URL("sw.js", import.meta.url)).catch(() => {});
  }
  requestAnimationFrame(frame);
}

main();
