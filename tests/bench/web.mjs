// Browser benchmark (headless Chromium, playwright-core); prints one JSON document. Run with
// `make bench-web` (which builds www/ first), or `node tests/bench/web.mjs [www-dir]`.
//
// 1. The 256-point full-model sweep, single thread, in wasm and natively, interleaved: each
//    of ROUNDS rounds runs the native example (median of its 15 sweeps) and then SWEEPS_PER_ROUND
//    sweeps in wasm, SIMD and scalar builds, on a blank page of the same origin that starts no
//    worker (nothing else computes meanwhile). Reported: the median over all wasm sweeps, the
//    median of the round medians for native, their ratio, and the spread (min..max of the
//    round medians).
// 2. Input -> full chart ready, measured from outside as a user sees it: set a slider's
//    value, dispatch `input`, poll until `#chart` has data-state="ready"; 40 single inputs each
//    for stiffness, angle and frequency (median, p95, max). The page is idle before each round
//    (its contact-limit curve is ready).
// 3. One drag per slider (60 inputs, one per animation frame): long tasks (> 50 ms, from a
//    PerformanceObserver) and the time from the last input to the full chart ready; the
//    main-thread time of each input (its handler plus the work of the frame that paints it).
// 4. The contact-limit curve: from a stiffness change to `#contact-chart` ready, with the long
//    tasks meanwhile; navigation to the first full chart (the benchmark's page, then
//    FIRST_CHART_LOADS more fresh pages: every run and their median); the gzipped size of
//    every file the page loads; the load average of the machine before and after (a busy machine makes
//    every figure slower: read them together).
// 5. Design map: the 64x64 prototype map (f 1-60 Hz x alpha 5-75 deg at eta 0.1) in the
//    page, from scrolling #map into view (the page otherwise idle) to data-state="ready",
//    with the long tasks meanwhile (MAP_LOADS fresh pages, median); and the native CLI's
//    `bristlebot map` for the same map on all cores and on one (taskset -c 0), wall time of
//    the process (MAP_NATIVE_RUNS runs each, median), in the same run.
import { gzipSync } from "node:zlib";
import { execFileSync } from "node:child_process";
import { loadavg } from "node:os";
import { join, resolve } from "node:path";
import { serve, launch, openPage, root, www } from "../e2e/harness.mjs";

const ROUNDS = 5;
const SWEEPS_PER_ROUND = 8;
const SINGLE_INPUTS = 40;
const DRAG_INPUTS = 60;
const MAP_LOADS = 3;
const FIRST_CHART_LOADS = 4;
const MAP_NATIVE_RUNS = 5;
const MAP_ARGS = ["map", "--x", "freq-hz:1:60:64", "--y", "alpha-deg:5:75:64", "--eta", "0.1"];

const dir = resolve(process.argv[2] ?? www);
const median = (v) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)];
const pct = (v, p) => [...v].sort((a, b) => a - b)[Math.min(v.length - 1, Math.floor(v.length * p))];
const round = (v, d = 1) => +v.toFixed(d);
const stats = (v) => ({ median_ms: round(median(v)), p95_ms: round(pct(v, 0.95)), max_ms: round(Math.max(...v)), n: v.length });
const loadBefore = loadavg().map((v) => round(v, 2));

execFileSync("cargo", ["build", "--quiet", "--release", "--example", "sweep_timing"], { cwd: root, stdio: "inherit" });
const nativeSweep = () => JSON.parse(execFileSync(join(root, "target", "release", "examples", "sweep_timing"), { encoding: "utf8" }));

const server = await serve(dir);
const browser = await launch();

// ---- 1. sweep: wasm (no worker anywhere) interleaved with native -------------------------
const { page: blank } = await openPage(browser, server.origin);
await blank.route("**/__bench__.html", (r) => r.fulfill({ contentType: "text/html", body: "<!doctype html><title>bench</title>" }));
await blank.goto(server.origin + "/__bench__.html");
await blank.evaluate(async () => {
  const load = async (n, wasm) => {
    const glue = await import(`/pkg/bristlebot.js?instance=${n}`);
    await glue.default({ module_or_path: wasm });
    return glue;
  };
  window.builds = { simd: await load(1, "/pkg-simd/bristlebot_bg.wasm"), scalar: await load(2, "/pkg/bristlebot_bg.wasm") };
});
const rounds = [];
for (let r = 0; r < ROUNDS; r++) {
  const native = nativeSweep();
  const wasm = await blank.evaluate(async (count) => {
    const out = {};
    for (const [name, glue] of Object.entries(window.builds)) {
      const query = new glue.Explorer().query();
      const all = Uint32Array.from({ length: 256 }, (_, i) => i);
      out[name] = [];
      for (let i = 0; i < count; i++) {
        const share = new glue.SweepWorker(query, all);
        const t0 = performance.now();
        while (share.solveNext() !== undefined) {}
        out[name].push(performance.now() - t0);
        share.free();
      }
    }
    return out;
  }, SWEEPS_PER_ROUND);
  rounds.push({ native: native.native_sweep_ms, simd: wasm.simd, scalar: wasm.scalar, work: native });
}
await blank.close();
const nativeMedians = rounds.map((r) => r.native);
const sweepFigures = (name) => {
  const all = rounds.flatMap((r) => r[name]);
  const perRound = rounds.map((r) => median(r[name]));
  const ratios = rounds.map((r) => median(r[name]) / r.native);
  return {
    median_ms: round(median(all), 2),
    round_medians_ms: perRound.map((v) => round(v, 2)),
    spread_ms: [round(Math.min(...perRound), 2), round(Math.max(...perRound), 2)],
    wasm_native_ratio: round(median(ratios), 2),
    ratio_spread: [round(Math.min(...ratios), 2), round(Math.max(...ratios), 2)],
  };
};

// ---- 2.-4. the page ----------------------------------------------------------------------
const { page, problems } = await openPage(browser, server.origin, { viewport: { width: 1280, height: 1000 } });
const sizes = new Map();
page.on("response", async (r) => {
  try {
    const body = await r.body();
    sizes.set(r.url().split("?")[0], [body.length, gzipSync(body, { level: 9 }).length]);
  } catch {}
});
await page.goto(server.origin + "/?debug=1");
await page.waitForFunction(() => window.__firstFullChartMs !== undefined, null, { timeout: 30000 });
const firstFullChartMs = await page.evaluate(() => window.__firstFullChartMs);
const idle = () => page.waitForSelector('#contact-chart[data-state="ready"]', { timeout: 60000 }).then(() => page.waitForTimeout(300));
await idle();

const single = {};
for (const id of ["stiffness", "angle", "frequency"]) {
  single[id] = await page.evaluate(async ({ id, n }) => {
    const sleep = (ms) => new Promise((ok) => setTimeout(ok, ms));
    const chart = document.getElementById("chart");
    const el = document.getElementById(id);
    const min = Number(el.min), max = Number(el.max);
    const times = [];
    for (let i = 0; i < n; i++) {
      el.value = String(min + (0.2 + 0.5 * ((i * 7) % 40) / 40) * (max - min));
      const t0 = performance.now();
      el.dispatchEvent(new Event("input", { bubbles: true }));
      while (chart.dataset.state !== "ready") await sleep(1);
      times.push(performance.now() - t0);
      await sleep(20);
    }
    return times;
  }, { id, n: SINGLE_INPUTS });
  await page.evaluate(() => document.getElementById("reset")?.click());
  await idle();
}

const drags = {};
for (const id of ["stiffness", "angle", "frequency"]) {
  drags[id] = await page.evaluate(async ({ id, n }) => {
    const sleep = (ms) => new Promise((ok) => setTimeout(ok, ms));
    const nextFrame = () => new Promise((ok) => requestAnimationFrame(() => ok()));
    const el = document.getElementById(id);
    const min = Number(el.min), max = Number(el.max);
    const longTasks = [];
    const obs = new PerformanceObserver((l) => l.getEntries().forEach((t) => longTasks.push(t.duration)));
    obs.observe({ type: "longtask", buffered: false });
    const busy = [];
    for (let i = 0; i < n; i++) {
      el.value = String(min + (0.25 + 0.5 * i / n) * (max - min));
      const t0 = performance.now();
      el.dispatchEvent(new Event("input", { bubbles: true }));
      const handler = performance.now() - t0;
      await nextFrame();
      await sleep(0);
      busy.push(handler + (window.__lastFrameWorkMs ?? 0));
    }
    const t0 = performance.now();
    while (document.getElementById("chart").dataset.state !== "ready") await sleep(1);
    const readyAfterLast = performance.now() - t0;
    await sleep(100);
    obs.disconnect();
    return { longTasks, busy, readyAfterLast };
  }, { id, n: DRAG_INPUTS });
  await idle();
}

const contact = [];
for (const k of [3, 6, 9]) {
  contact.push(await page.evaluate(async (k) => {
    const sleep = (ms) => new Promise((ok) => setTimeout(ok, ms));
    const el = document.getElementById("stiffness");
    const c = document.getElementById("contact-chart");
    const longTasks = [];
    const obs = new PerformanceObserver((l) => l.getEntries().forEach((t) => longTasks.push(t.duration)));
    obs.observe({ type: "longtask", buffered: false });
    el.value = String(k);
    const t0 = performance.now();
    el.dispatchEvent(new Event("input", { bubbles: true }));
    await sleep(50);
    while (c.dataset.state !== "ready") await sleep(5);
    const ms = performance.now() - t0;
    await sleep(100);
    obs.disconnect();
    return { ms, longTasks };
  }, k));
}
const firstCharts = [firstFullChartMs];
for (let i = 0; i < FIRST_CHART_LOADS; i++) {
  const { page: fp, context: fc } = await openPage(browser, server.origin, { viewport: { width: 1280, height: 1000 } });
  await fp.goto(server.origin + "/?debug=1");
  await fp.waitForFunction(() => window.__firstFullChartMs !== undefined, null, { timeout: 30000 });
  firstCharts.push(await fp.evaluate(() => window.__firstFullChartMs));
  await fc.close();
}
// ---- 5. design map -------------------------------------------------------------------------
const mapRuns = [];
for (let i = 0; i < MAP_LOADS; i++) {
  const { page: mp, context: mc } = await openPage(browser, server.origin, { viewport: { width: 1280, height: 800 } });
  await mp.goto(server.origin + "/?eta=0.1&debug=1");
  await mp.waitForSelector('#contact-chart[data-state="ready"]', { timeout: 60000 });
  await mp.waitForTimeout(300);
  mapRuns.push(await mp.evaluate(async () => {
    const sleep = (ms) => new Promise((ok) => setTimeout(ok, ms));
    const longTasks = [];
    const obs = new PerformanceObserver((l) => l.getEntries().forEach((t) => longTasks.push(t.duration)));
    obs.observe({ type: "longtask", buffered: false });
    const c = document.getElementById("map");
    const t0 = performance.now();
    c.scrollIntoView();
    while (c.dataset.state !== "ready") await sleep(1);
    const ms = performance.now() - t0;
    await sleep(100);
    obs.disconnect();
    return { ms, longTasks, pool: window.bristlebotMap.stats().poolSize };
  }));
  await mc.close();
}
execFileSync("cargo", ["build", "--quiet", "--release", "--bin", "bristlebot"], { cwd: root, stdio: "inherit" });
const exe = join(root, "target", "release", "bristlebot");
const timeRun = (cmd, args) => {
  const t0 = performance.now();
  execFileSync(cmd, args, { maxBuffer: 1 << 26 });
  return performance.now() - t0;
};
const mapNative = { all: [], one: [] };
for (let i = 0; i < MAP_NATIVE_RUNS; i++) {
  mapNative.all.push(timeRun(exe, MAP_ARGS));
  mapNative.one.push(timeRun("taskset", ["-c", "0", exe, ...MAP_ARGS]));
}

const build = await page.evaluate(() => window.bristlebotDebug.wasmBuild());
const pool = await page.evaluate(() => window.bristlebotDebug.sweepStats());
await browser.close();
server.close();

const out = {
  dir,
  cores: (await import("node:os")).cpus().length,
  load_average_before: loadBefore,
  sweep_256_single_thread: {
    native: { median_ms: round(median(nativeMedians), 2), round_medians_ms: nativeMedians.map((v) => round(v, 2)), spread_ms: [round(Math.min(...nativeMedians), 2), round(Math.max(...nativeMedians), 2)] },
    wasm_simd: sweepFigures("simd"),
    wasm_scalar: sweepFigures("scalar"),
    newton_iterations_per_point: rounds[0].work.newton_iterations_per_point,
    lu_factorisations_per_point: rounds[0].work.lu_factorisations_per_point,
  },
  page_build: build,
  sweep_pool_size: pool.poolSize,
  input_to_full_chart_ready: Object.fromEntries(Object.entries(single).map(([id, v]) => [id, stats(v)])),
  drags: Object.fromEntries(Object.entries(drags).map(([id, d]) => [id, {
    long_tasks: d.longTasks.length,
    long_task_max_ms: d.longTasks.length ? round(Math.max(...d.longTasks), 0) : 0,
    main_thread_per_input_ms: { median: round(median(d.busy)), p95: round(pct(d.busy, 0.95)), max: round(Math.max(...d.busy)) },
    full_chart_ready_after_last_input_ms: round(d.readyAfterLast),
  }])),
  contact_limit_curve: contact.map((c) => ({ ms: round(c.ms, 0), long_tasks: c.longTasks.length, long_task_max_ms: c.longTasks.length ? round(Math.max(...c.longTasks), 0) : 0 })),
  navigation_to_first_full_chart_ms: round(firstFullChartMs),
  first_full_chart_ms: { median: round(median(firstCharts), 0), runs: firstCharts.map((v) => round(v, 0)) },
  design_map_64x64: {
    page_ready_ms: { median: round(median(mapRuns.map((r) => r.ms)), 0), runs: mapRuns.map((r) => round(r.ms, 0)) },
    page_pool_size: mapRuns[0].pool,
    page_long_tasks: mapRuns.reduce((n, r) => n + r.longTasks.length, 0),
    page_long_task_max_ms: round(Math.max(0, ...mapRuns.flatMap((r) => r.longTasks)), 0),
    native_all_cores_ms: { median: round(median(mapNative.all), 0), runs: mapNative.all.map((v) => round(v, 0)) },
    native_one_core_ms: { median: round(median(mapNative.one), 0), runs: mapNative.one.map((v) => round(v, 0)) },
  },
  transfer_bytes: [...sizes.values()].reduce((a, v) => a + v[0], 0),
  transfer_gzip_bytes: [...sizes.values()].reduce((a, v) => a + v[1], 0),
  files: sizes.size,
  console_problems: problems,
  load_average_after: loadavg().map((v) => round(v, 2)),
};
console.log(JSON.stringify(out, null, 1));
