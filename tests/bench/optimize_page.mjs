// Browser benchmark of the speed optimiser (headless Chromium, playwright-core); prints one
// JSON document. Run with `make bench-optimize` (which builds www/ first), or `node
// tests/bench/optimize_page.mjs [www-dir]`.
//
// For each request of REQUESTS: the page's search (`#opt-run` clicked -> `#optimizer-result`
// data-state="solved"), wall time, on a page whose main curve and secondary work have
// settled (RUNS fresh pages, median); the long tasks on the main thread meanwhile; and the
// native CLI's `bristlebot optimize` for the same request (wall time of the process,
// median of RUNS), with the orbits each solved.
import { execFileSync } from "node:child_process";
import { loadavg } from "node:os";
import { join, resolve } from "node:path";
import { serve, launch, openPage, root, www } from "../e2e/harness.mjs";

const RUNS = 3;
/** Each request: the page's query, the panel's settings, the CLI's flags. */
const REQUESTS = [
  { name: "prototype_k_alpha_50hz_backward", query: "?eta=0.1", freq: 50, tick: [], cli: ["--at-freq-hz", "50", "--vary", "stiffness-mnm,alpha-deg", "--eta", "0.1"] },
  { name: "prototype_k_alpha_band_40_60_eta_0_3", query: "?eta=0.3", freq: 40, band: 60, tick: [], cli: ["--band-hz", "40:60", "--vary", "stiffness-mnm,alpha-deg", "--eta", "0.3"] },
  { name: "prototype_k_alpha_eta_50hz_backward", query: "?eta=0.1", freq: 50, tick: ["eta"], cli: ["--at-freq-hz", "50", "--vary", "stiffness-mnm,alpha-deg,eta"] },
];

const dir = resolve(process.argv[2] ?? www);
const median = (v) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)];
const round = (v, d = 0) => +v.toFixed(d);
const loadBefore = loadavg().map((v) => round(v, 2));
const server = await serve(dir);
const browser = await launch();
execFileSync("cargo", ["build", "--quiet", "--release", "--bin", "bristlebot"], { cwd: root, stdio: "inherit" });
const exe = join(root, "target", "release", "bristlebot");

const out = { dir, cores: (await import("node:os")).cpus().length, load_average_before: loadBefore, requests: {} };
for (const r of REQUESTS) {
  const page_ms = [];
  let longTasks = 0;
  let orbits = 0;
  for (let i = 0; i < RUNS; i++) {
    const { page, context } = await openPage(browser, server.origin, { viewport: { width: 1280, height: 800 } });
    await page.goto(server.origin + "/" + r.query);
    await page.waitForSelector('#contact-chart[data-state="ready"]', { timeout: 120000 });
    await page.waitForSelector("#opt-vary-body tr", { timeout: 60000 });
    await page.fill("#opt-freq", String(r.freq));
    if (r.band !== undefined) {
      await page.check("#opt-band");
      await page.fill("#opt-freq-to", String(r.band));
    }
    for (const key of r.tick) await page.check(`#opt-vary-${key}`);
    const run = await page.evaluate(async () => {
      const sleep = (ms) => new Promise((ok) => setTimeout(ok, ms));
      const tasks = [];
      const obs = new PerformanceObserver((l) => l.getEntries().forEach((t) => tasks.push(t.duration)));
      obs.observe({ type: "longtask", buffered: false });
      const out = document.getElementById("optimizer-result");
      const t0 = performance.now();
      document.getElementById("opt-run").click();
      while (!["solved", "failed", "infeasible"].includes(out.dataset.state)) await sleep(2);
      const ms = performance.now() - t0;
      obs.disconnect();
      return { ms, tasks: tasks.length, state: out.dataset.state, orbits: Number(out.dataset.orbits) };
    });
    if (run.state !== "solved") throw new Error(`${r.name}: ${run.state}`);
    page_ms.push(run.ms);
    longTasks += run.tasks;
    orbits = run.orbits;
    await context.close();
  }
  const native_ms = [];
  let nativeOrbits = 0;
  for (let i = 0; i < RUNS; i++) {
    const t0 = performance.now();
    const json = JSON.parse(execFileSync(exe, ["optimize", "--objective", "max-backward-speed", ...r.cli], { encoding: "utf8" }));
    native_ms.push(performance.now() - t0);
    nativeOrbits = json.orbits_solved;
  }
  out.requests[r.name] = {
    page_ms: { median: round(median(page_ms)), runs: page_ms.map((v) => round(v)) },
    page_long_tasks: longTasks,
    page_orbits: orbits,
    native_ms: { median: round(median(native_ms)), runs: native_ms.map((v) => round(v)) },
    native_orbits: nativeOrbits,
  };
}
await browser.close();
server.close();
out.load_average_after = loadavg().map((v) => round(v, 2));
console.log(JSON.stringify(out, null, 1));
