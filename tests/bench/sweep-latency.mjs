// Input -> full chart ready, measured from outside in headless Chromium: for each of the
// stiffness, angle and frequency sliders, 40 single inputs (set the value, dispatch `input`,
// poll until `#chart` has data-state="ready"), median and p95; then one drag per slider (60
// inputs, one per frame) with the long tasks (PerformanceObserver 'longtask') it causes.
// Usage: node tests/bench/sweep-latency.mjs [www-dir] (default: this checkout's www/).
import { resolve } from "node:path";
import { serve, launch, openPage, www } from "../e2e/harness.mjs";

const dir = resolve(process.argv[2] ?? www);
const median = (v) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)];
const pct = (v, p) => [...v].sort((a, b) => a - b)[Math.min(v.length - 1, Math.floor(v.length * p))];

const server = await serve(dir);
const browser = await launch();
const { page, problems } = await openPage(browser, server.origin, { viewport: { width: 1280, height: 1000 } });
await page.goto(server.origin + "/?debug=1");
await page.waitForSelector('#chart[data-state="ready"]', { timeout: 30000 });
await page.waitForTimeout(1500);

const result = await page.evaluate(async () => {
  const sleep = (ms) => new Promise((ok) => setTimeout(ok, ms));
  const chart = document.getElementById("chart");
  const ready = async () => {
    while (chart.dataset.state !== "ready") await sleep(1);
  };
  const out = {};
  for (const id of ["stiffness", "angle", "frequency"]) {
    const el = document.getElementById(id);
    const min = Number(el.min), max = Number(el.max);
    const times = [];
    for (let i = 0; i < 40; i++) {
      el.value = String(min + (0.2 + 0.5 * ((i * 7) % 40) / 40) * (max - min));
      const t0 = performance.now();
      el.dispatchEvent(new Event("input", { bubbles: true }));
      await ready();
      times.push(performance.now() - t0);
      await sleep(20);
    }
    out[id] = times;
  }
  const drags = {};
  for (const id of ["stiffness", "angle", "frequency"]) {
    const el = document.getElementById(id);
    const min = Number(el.min), max = Number(el.max);
    const longTasks = [];
    const obs = new PerformanceObserver((l) => l.getEntries().forEach((t) => longTasks.push(t.duration)));
    obs.observe({ type: "longtask", buffered: false });
    for (let i = 0; i < 60; i++) {
      el.value = String(min + (0.25 + 0.5 * i / 60) * (max - min));
      el.dispatchEvent(new Event("input", { bubbles: true }));
      await new Promise((ok) => requestAnimationFrame(() => ok()));
    }
    const t0 = performance.now();
    await ready();
    const readyAfterLast = performance.now() - t0;
    await sleep(100);
    obs.disconnect();
    drags[id] = { longTasks, readyAfterLast };
  }
  const started = window.bristlebotDebug.sweepsStarted?.() ?? null;
  const stats = window.bristlebotDebug.sweepStats?.() ?? null;
  const build = window.bristlebotDebug.wasmBuild?.() ?? "scalar";
  return { out, drags, started, stats, build, cores: navigator.hardwareConcurrency };
});
const summary = { dir, build: result.build, cores: result.cores, pool: result.stats, sweepsStarted: result.started };
for (const [id, v] of Object.entries(result.out)) {
  summary[id] = { median_ms: +median(v).toFixed(1), p95_ms: +pct(v, 0.95).toFixed(1), max_ms: +Math.max(...v).toFixed(1), n: v.length };
}
for (const [id, d] of Object.entries(result.drags)) {
  summary[`drag_${id}`] = {
    long_tasks: d.longTasks.length,
    long_task_max_ms: d.longTasks.length ? +Math.max(...d.longTasks).toFixed(0) : 0,
    ready_after_last_input_ms: +d.readyAfterLast.toFixed(1),
  };
}
summary.console_problems = problems;
console.log(JSON.stringify(summary, null, 1));
await browser.close();
server.close();
