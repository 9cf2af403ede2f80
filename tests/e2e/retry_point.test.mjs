// End to end: after the retry pass (docs/MODEL.md, "The page's retry pass"), nothing the
// page shows stays at the interactive effort's "not converged". The current point that the
// page's quick solve leaves not converged is solved again as the CLI's `point` solves it, in
// a worker (`#direction[data-retry]`), the read-outs saying "solving again…" meanwhile, and
// then agree with the CLI there; and the full model's crossings (`#f-inv-full`) are found
// again from the curve as the retry pass completed it (`data-revision`). The bot is the
// one whose interactive sweep misses most orbits above about 14 Hz (tests/e2e/sweep.test.mjs).
import { test } from "node:test";
import assert from "node:assert/strict";
import { join } from "node:path";
import { execFileSync } from "node:child_process";
import { useBrowser, root, nativePoint, artifacts, passesSettled } from "./harness.mjs";

const env = useBrowser();

const BOT = "k=41.49&alpha=21.9&M=18.8&L=8.2&mu=30.84&eta=0.97";
const FLAGS = ["--stiffness-mnm", "41.49", "--alpha-deg", "21.9", "--mass-g", "18.8", "--length-mm", "8.2", "--mu", "30.84", "--eta", "0.97"];

/**
 * Agreement of the page's `<w>` with the CLI's `point` at the same setting: the same code on
 * the same numbers, but the page's wasm build and the native CLI round differently (their
 * sin, cos and exp differ in the last bit), which Newton's method carries to its stopping
 * rule's 1e-10 at most; relative to max(|<w>|, 1e-3) (as tests/e2e/sweep.test.mjs).
 */
const SAME_CODE_PATH = 1e-8;

/** Record every text `#mean-velocity` shows (each animation frame), from the page's start. */
function recordTexts(ctx) {
  return ctx.context.addInitScript(() => {
    window.__meanVelocityTexts = [];
    const look = () => {
      const t = document.getElementById("mean-velocity")?.textContent;
      if (t && window.__meanVelocityTexts.at(-1) !== t) window.__meanVelocityTexts.push(t);
      requestAnimationFrame(look);
    };
    requestAnimationFrame(look);
  });
}

async function finish({ context, problems, foreign }) {
  assert.deepEqual(problems, [], "console or page errors");
  assert.deepEqual(foreign, [], "requests to other origins");
  await context.close();
}

/** The page's full-model read-outs and what `#direction` and `#mean-velocity` carry. */
function readouts(page) {
  return page.evaluate(() => {
    const d = document.getElementById("direction");
    const v = document.getElementById("mean-velocity");
    const r = JSON.parse(window.bristlebotDebug.explorer().stateJson()).readouts;
    return {
      f: r.f_hz,
      full: r.full,
      direction: d.dataset.value,
      directionText: d.textContent,
      velocity: v.dataset.value,
      velocityState: v.dataset.state,
      velocityText: v.textContent,
      sentence: document.getElementById("sentence").textContent,
    };
  });
}

/** The `#direction` token the CLI's full model gives. */
function directionOf(full) {
  if (full.status === "ok") return full.mean_w >= 0 ? "forward" : "backward";
  if (full.status === "contact_lost") return full.regime === null ? "contact-lost" : "hopping";
  return full.status.replace(/_/g, "-");
}

/** The page's full-model read-outs against the CLI's `point` at the same setting. */
function assertAsCli(page, cli, f) {
  assert.equal(page.full.status, cli.status, `${f} Hz`);
  assert.equal(page.velocityState, cli.status, `${f} Hz: #mean-velocity[data-state]`);
  assert.equal(page.direction, directionOf(cli), `${f} Hz: #direction`);
  assert.equal(page.full.regime, cli.regime, `${f} Hz: regime`);
  assert.equal(page.full.harmonics, cli.harmonics, `${f} Hz: harmonics`);
  for (const key of ["mean_w", "regime_mean_w", "n_min"]) {
    const [a, b] = [page.full[key], cli[key]];
    assert.equal(a === null, b === null, `${f} Hz: ${key} page ${a}, CLI ${b}`);
    if (b !== null) assert.ok(Math.abs(a - b) <= SAME_CODE_PATH * Math.max(Math.abs(b), 1e-3), `${f} Hz: ${key} page ${a}, CLI ${b}`);
  }
  // The CLI's reasons, as it words them (their numbers printed to 6 digits may differ in
  // the last one between the builds: the words before the first number).
  const words = (s) => (s === null ? null : s.split(/\d/)[0]);
  assert.equal(words(page.full.message), words(cli.message), `${f} Hz: message`);
  assert.equal(words(page.full.regime_message), words(cli.regime_message), `${f} Hz: regime_message`);
  if (cli.mean_w !== null) assert.ok(Math.abs(Number(page.velocity) - cli.mean_velocity_mm_s) <= SAME_CODE_PATH * Math.max(Math.abs(cli.mean_velocity_mm_s), 1e-3));
  else assert.equal(page.velocity, "");
}

test("a current point not converged at the page's effort is solved again as the CLI's point, off the main thread", async () => {
  // Both settings are in the band the interactive effort misses: 45.46 Hz, where the CLI
  // says contact is lost with no hopping motion (the force balance is singular at
  // touchdown), and 14.9 Hz, where it finds the orbit in contact.
  for (const [f, viewport, theme] of [
    [45.46, { width: 1280, height: 800 }, "light"],
    [14.9, { width: 390, height: 844 }, "dark"],
  ]) {
    const ctx = await env.open(`?debug=1&${BOT}&f=${f}&fmax=15&theme=${theme}`, { viewport }, recordTexts);
    const { page } = ctx;
    await page.waitForSelector('#direction[data-retry="ready"]', { timeout: 60000 });
    const texts = await page.evaluate(() => window.__meanVelocityTexts);
    assert.ok(texts.includes("solving again…"), `${f} Hz: #mean-velocity showed ${JSON.stringify(texts)}`);
    const shown = await readouts(page);
    const cli = nativePoint([...FLAGS, "--freq-hz", String(f)]).full;
    assertAsCli(shown, cli, f);
    assert.doesNotMatch(shown.velocityText + shown.directionText, /solving again|not converged/);
    if (cli.status === "ok" && cli.harmonics > 0) {
      // The orbit reached the time series (and the bot): one period of it, 241 samples.
      const ts = await page.evaluate(() => window.bristlebotDebug.explorer().timeSeriesCsv());
      assert.doesNotMatch(ts, /no periodic orbit/);
      assert.ok(ts.split("\n").filter((l) => l && !l.startsWith("#")).length > 200, "a time series of the orbit");
    }
    await page.screenshot({ path: join(artifacts, `retry-point-${f}-${viewport.width}-${theme}.png`) });
    await page.locator("section.details").screenshot({ path: join(artifacts, `retry-point-readouts-${f}-${viewport.width}-${theme}.png`) });
    console.log(`${f} Hz: ${shown.directionText} | ${shown.velocityText} | ${shown.sentence}`);
    await finish(ctx);
  }
});

test("moving on before the CLI's answer arrives: the answer of the old setting is ignored", async () => {
  const ctx = await env.open(`?debug=1&${BOT}&f=45.46&fmax=15`, { viewport: { width: 1280, height: 800 } });
  const { page } = ctx;
  // Straight after the first chart the worker is still solving 45.46 Hz: move to 45.2 Hz.
  await page.fill("#frequency-value", "45.2");
  await page.press("#frequency-value", "Enter");
  await page.waitForFunction(() => /f=45\.2(&|$)/.test(location.search));
  // Meanwhile (the CLI's solve takes seconds here) the read-outs say so: state and text
  // read in one go, since the answer may arrive between two reads.
  const meanwhile = await page.evaluate(() => ({
    retry: document.getElementById("direction").dataset.retry,
    velocity: document.getElementById("mean-velocity").textContent,
    sentence: document.getElementById("sentence").textContent,
  }));
  if (meanwhile.retry === "computing") {
    assert.equal(meanwhile.velocity, "solving again…");
    assert.match(meanwhile.sentence, /solving again as the command-line tool does/);
    await page.locator("section.details").screenshot({ path: join(artifacts, "retry-point-solving-again.png") });
  }
  await page.waitForSelector('#direction[data-retry="ready"]', { timeout: 60000 });
  const shown = await readouts(page);
  assert.equal(shown.f, 45.2);
  assertAsCli(shown, nativePoint([...FLAGS, "--freq-hz", "45.2"]).full, 45.2);
  // The main thread's own part of taking the answer (the worker's JSON read, the read-outs
  // and the bot's motion rebuilt) against the solve itself, which stays in the worker.
  const ms = await page.evaluate(async () => {
    const e = window.bristlebotDebug.explorer();
    const glue = await import("/pkg/bristlebot.js");
    const q = e.query().replace(/(^|[?&])f=[^&]*/, "$1f=14.9");
    const t0 = performance.now();
    e.loadQuery(q);
    const input = performance.now() - t0;
    const t1 = performance.now();
    const json = glue.retriedPointFor(e.query());
    const solve = performance.now() - t1;
    // Five takes (the same answer, the setting left for 45.2 Hz, which has no orbit to
    // continue from, and entered again in between): their median, as the machine is shared.
    const takes = [];
    let taken = true;
    for (let i = 0; i < 5; i++) {
      e.loadQuery(q.replace(/(^|[?&])f=[^&]*/, "$1f=45.2"));
      e.loadQuery(q);
      const t2 = performance.now();
      taken &&= e.setRetriedPoint(json);
      takes.push(performance.now() - t2);
    }
    takes.sort((a, b) => a - b);
    return { input, solve, take: takes[2], taken, size: json.length };
  });
  assert.ok(ms.taken, "the answer for the current setting is taken");
  assert.ok(ms.take < 20, `taking the answer on the main thread: ${ms.take.toFixed(1)} ms (median of 5)`);
  console.log(`main thread: input ${ms.input.toFixed(1)} ms (the interactive solve, as before), taking the CLI's answer (${ms.size} characters of JSON) ${ms.take.toFixed(1)} ms; the solve (worker) ${ms.solve.toFixed(0)} ms`);
  await finish(ctx);
});

// The main thread's quick solve of the current point gives up within its LU work budget
// (Effort::PAGE_POINT) where it does not converge, the rest left to the worker's retry: in
// an f drag across the known bot's not-converged settings (40-46 Hz, one input a frame) the
// worker solves the points again. Each input is dispatched in a task of its own after the
// frame, as a browser delivers input events. The main thread's cost is printed, not
// asserted (speed targets are the benchmark's, and long tasks come with other processes
// on the cores). Reduced motion, so that what is measured is the solve, not the animation.
test("an f drag across settings the quick solve does not converge at leaves them to the worker; its main-thread cost printed", async () => {
  const ctx = await env.open(`?debug=1&${BOT}&f=40&fmax=15`, { viewport: { width: 1280, height: 800 }, reducedMotion: "reduce" });
  const { page } = ctx;
  await page.waitForSelector('#direction[data-retry="ready"]', { timeout: 60000 });
  await passesSettled(page); // what the page computes after its curve has ended
  const result = await page.evaluate(async () => {
    const longTasks = [];
    const obs = new PerformanceObserver((l) => l.getEntries().forEach((t) => longTasks.push(Math.round(t.duration))));
    obs.observe({ type: "longtask", buffered: false });
    const el = document.getElementById("frequency");
    const handler = [];
    const retrying = [];
    for (let i = 0; i < 30; i++) {
      el.value = String(40 + (6 * i) / 29);
      const t0 = performance.now();
      el.dispatchEvent(new Event("input", { bubbles: true }));
      handler.push(performance.now() - t0);
      await new Promise((ok) => requestAnimationFrame(() => setTimeout(ok, 0)));
      retrying.push(document.getElementById("direction").dataset.retry);
    }
    await new Promise((ok) => setTimeout(ok, 200));
    obs.disconnect();
    handler.sort((a, b) => a - b);
    return { longTasks, median: handler[15], max: handler[29], retrying };
  });
  const what = `long tasks (ms) during the drag; input handlers median ${result.median.toFixed(1)} ms, max ${result.max.toFixed(1)} ms`;
  console.log(what);
  assert.ok(result.retrying.includes("computing"), `the worker solves the points again: ${result.retrying}`);
  console.log(`${what}: [${result.longTasks.join(", ")}]`);
  await finish(ctx);
});

/** The native CLI's curve as CSV rows (objects by column name). */
function nativeCurve(fMin, fMax) {
  const exe = join(root, "target", "release", "bristlebot");
  const csv = execFileSync(exe, ["curve", "--f-min-hz", String(fMin), "--f-max-hz", String(fMax), "--points", "256", ...FLAGS], { encoding: "utf8" });
  const lines = csv.split("\n").filter((l) => l && !l.startsWith("#"));
  const header = lines[0].split(",");
  return lines.slice(1).map((l) => Object.fromEntries(l.split(",").map((v, i) => [header[i], v])));
}

test("#f-inv-full is found again from the curve the retry pass completed, as the CLI's curve", async () => {
  const ctx = await env.open(`?debug=1&${BOT}&f=14&fmin=13&fmax=14.1`, { viewport: { width: 1280, height: 800 } });
  const { page } = ctx;
  const notConverged = Number(await page.getAttribute("#chart", "data-not-converged"));
  assert.ok(notConverged > 0, "the contact pass leaves points not converged");
  await page.waitForSelector('#chart[data-retry-state="ready"]', { timeout: 300000 });
  const revision = await page.evaluate(() => window.bristlebotDebug.explorer().fullCurveRevision());
  assert.ok(revision > 0, `the retry pass changed ${revision} points`);
  await page.waitForFunction((r) => document.getElementById("f-inv-full").dataset.revision === String(r), revision, { timeout: 60000 });
  const all = JSON.parse(await page.getAttribute("#f-inv-full", "data-all"));
  // The CLI's curve's sign changes of <w> over the same grid: one crossing in each.
  const rows = nativeCurve(13, 14.1);
  let changes = 0;
  for (let i = 1; i < rows.length; i++) {
    const [a, b] = [rows[i - 1].mean_w, rows[i].mean_w];
    if (a !== "" && b !== "" && Number(a) < 0 !== Number(b) < 0) changes += 1;
  }
  assert.equal(all.length, changes, `page ${JSON.stringify(all)}, the CLI's curve has ${changes} sign changes`);
  assert.equal(Number(await page.getAttribute("#chart", "data-not-converged")), rows.filter((r) => r.status === "not_converged").length);
  console.log(`retry pass changed ${revision} points; crossings found again: ${JSON.stringify(all)}`);
  await finish(ctx);
});

test("a sweep worker that traps in its retry pass is replaced and the new one does the retries it left", async () => {
  const ctx = await env.open(`?debug=1&${BOT}&f=14&fmin=13&fmax=14.1`, { viewport: { width: 1280, height: 800 } });
  const { page } = ctx;
  const first = Number(await page.getAttribute("#chart", "data-not-converged"));
  // Into the retry pass, a few points retried: then a worker with retries of its share
  // still to do traps before its next point (one that has finished its share would never
  // read the trap).
  const slot = await page.waitForFunction((n) => {
    const busy = window.bristlebotDebug.sweepStats().slowPassLeft.filter((s) => s.left >= 3);
    return busy.length > 0 && Number(document.getElementById("chart").dataset.notConverged) < n - 3 ? { index: busy[0].slot } : null;
  }, first, { timeout: 60000 });
  await page.evaluate((i) => window.bristlebotDebug.trapSweepWorker(i), (await slot.jsonValue()).index);
  await page.waitForFunction(() => window.bristlebotDebug.sweepStats().workersReplaced === 1, null, { timeout: 60000 });
  await page.waitForSelector('#chart[data-retry-state="ready"]', { timeout: 300000 });
  const stats = await page.evaluate(() => window.bristlebotDebug.sweepStats());
  assert.ok(stats.retriesResumed > 0, JSON.stringify(stats));
  const cli = nativeCurve(13, 14.1).filter((r) => r.status === "not_converged").length;
  assert.equal(Number(await page.getAttribute("#chart", "data-not-converged")), cli, "as many left as the CLI's curve leaves");
  const [done, total] = await page.evaluate(() => Array.from(window.bristlebotDebug.explorer().retryProgress()));
  assert.equal(done, total);
  console.log(`after the trap the new worker retried ${stats.retriesResumed} points; ${first} -> ${cli} not converged`);
  assert.equal(await page.locator("#error-banner").isHidden(), true);
  await finish(ctx);
});
