// Browser benchmark (headless Chromium, playwright-core): prints one JSON line with the
// 256-point full-model sweep timed inside wasm and its wasm/native ratio, main-thread time
// from a slider input to the next painted frame (median, p95, over 240 drags of stiffness,
// angle and frequency), long tasks while dragging, time for the full curve to be ready
// after the last input, animation frame cost, navigation to first full chart, and the
// gzipped size of everything the page loads. Run with `make bench-web`.
import { gzipSync } from "node:zlib";
import { execFileSync } from "node:child_process";
import { serve, launch, openPage, root } from "../e2e/harness.mjs";

const median = (v) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)];
const pct = (v, p) => [...v].sort((a, b) => a - b)[Math.min(v.length - 1, Math.floor(v.length * p))];

const native = JSON.parse(execFileSync("cargo", ["run", "--quiet", "--release", "--example", "sweep_timing"], { cwd: root, encoding: "utf8" }));
const server = await serve();
const browser = await launch();
const { page, problems } = await openPage(browser, server.origin, { viewport: { width: 1280, height: 1000 } });
// Each distinct URL once (the service worker and the contact worker re-request files the
// page already has; a browser serves those from its caches).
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
await page.waitForTimeout(500);

const result = await page.evaluate(async () => {
  const e = window.bristlebotDebug.explorer();
  const nextPaint = () => new Promise((ok) => requestAnimationFrame(() => {
    const ch = new MessageChannel();
    ch.port1.onmessage = () => ok(performance.now());
    ch.port2.postMessage(0);
  }));
  // 1. the sweep inside wasm, on a fresh explorer each time
  const { Explorer } = await import("./pkg/bristlebot.js");
  const sweeps = [];
  for (let i = 0; i < 12; i++) {
    const x = new Explorer();
    const t0 = performance.now();
    while (x.advance()) {}
    sweeps.push(performance.now() - t0);
    x.free();
  }
  // 2. input to next paint, with long tasks observed
  const longTasks = [];
  await nextPaint();
  const dragStart = performance.now();
  const obs = new PerformanceObserver((l) => l.getEntries().forEach((t) => {
    if (t.startTime >= dragStart) longTasks.push(t.duration);
  }));
  obs.observe({ type: "longtask", buffered: false });
  const inputToPaint = [];
  const busy = [];
  const slow = [];
  const readyAfterLast = [];
  for (const id of ["stiffness", "angle", "frequency"]) {
    const el = document.getElementById(id);
    const min = Number(el.min), max = Number(el.max);
    for (let i = 0; i < 80; i++) {
      el.value = String(min + (0.2 + 0.5 * (i % 40) / 40) * (max - min));
      const t0 = performance.now();
      el.dispatchEvent(new Event("input", { bubbles: true }));
      const handler = performance.now() - t0;
      const t1 = await nextPaint();
      inputToPaint.push(t1 - t0);
      // main-thread busy time: the input handler plus the work of the frame that paints it
      const frameWork = window.__lastFrameWorkMs ?? 0;
      busy.push(handler + frameWork);
      if (handler + frameWork > 50) slow.push(`${id}=${el.value}: ${(handler + frameWork).toFixed(0)} ms`);
    }
    // the full curve after the last input of this drag
    const t0 = performance.now();
    while (document.getElementById("chart").dataset.state !== "ready") await new Promise((ok) => setTimeout(ok, 1));
    readyAfterLast.push(performance.now() - t0);
  }
  await new Promise((ok) => setTimeout(ok, 100)); // let the observer deliver
  obs.disconnect();
  // 3. animation frame cost: the bot drawn as in a playing frame
  const c = document.getElementById("bot");
  const t0 = performance.now();
  for (let i = 0; i < 500; i++) e.drawBot(c, i / 60, 20, 10, true, devicePixelRatio, false);
  const frameCost = (performance.now() - t0) / 500;
  return { sweeps, inputToPaint, busy, slow, longTasks, readyAfterLast, frameCost };
});
const out = {
  sweep_wasm_ms: +median(result.sweeps).toFixed(2),
  sweep_native_ms: native.native_sweep_ms,
  wasm_native_ratio: +(median(result.sweeps) / native.native_sweep_ms).toFixed(2),
  input_to_paint_wall_ms: { median: +median(result.inputToPaint).toFixed(2), p95: +pct(result.inputToPaint, 0.95).toFixed(2), samples: result.inputToPaint.length },
  input_to_paint_main_thread_ms: { median: +median(result.busy).toFixed(2), p95: +pct(result.busy, 0.95).toFixed(2), max: +Math.max(...result.busy).toFixed(2) },
  slow_inputs: result.slow,
  long_tasks_while_dragging: { count: result.longTasks.length, max_ms: result.longTasks.length ? Math.max(...result.longTasks) : 0 },
  full_curve_ready_after_last_input_ms: result.readyAfterLast.map((v) => +v.toFixed(1)),
  animation_frame_ms: +result.frameCost.toFixed(3),
  navigation_to_first_full_chart_ms: +firstFullChartMs.toFixed(1),
  transfer_bytes: [...sizes.values()].reduce((a, v) => a + v[0], 0),
  transfer_gzip_bytes: [...sizes.values()].reduce((a, v) => a + v[1], 0),
  files: sizes.size,
  console_problems: problems.length,
};
console.log(JSON.stringify(out));
await browser.close();
server.close();
