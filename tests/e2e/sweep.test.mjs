// End to end: the full-model curve off the main thread. The sweep pool's size follows the
// cores, moving f (or the units) starts no sweep, a quick series of changes ends on the
// native CLI's curve without any point of the older settings ever showing, a worker that
// traps is replaced, the page falls back to the main thread without workers, and the SIMD
// and scalar builds give the same read-outs.
import { test } from "node:test";
import assert from "node:assert/strict";
import { join } from "node:path";
import { execFileSync } from "node:child_process";
import { useBrowser, root, nativePoint } from "./harness.mjs";
import { keepContactPassChart, contactPassChart } from "./contact-pass.mjs";

const env = useBrowser();

/** An init script making the page see `n` cores. */
function cores(n) {
  return (ctx) => ctx.context.addInitScript(`Object.defineProperty(Navigator.prototype, "hardwareConcurrency", { get: () => ${n} });`);
}

/** Open `query` (with debug hooks) after `setup`, wait for the first full chart. */
async function open(query = "", setup = null) {
  const withDebug = query === "" ? "?debug=1" : `${query}&debug=1`;
  return env.open(withDebug, { viewport: { width: 1280, height: 1200 } }, setup);
}

/** The native CLI's curve from 1 to `fMax` Hz (the chart's default range) as CSV rows (objects by column name). */
function nativeCurve(args, fMax = 60) {
  const exe = join(root, "target", "release", "bristlebot");
  const csv = execFileSync(exe, ["curve", "--f-min-hz", "1", "--f-max-hz", String(fMax), "--points", "256", ...args], { encoding: "utf8" });
  return parseCsv(csv);
}

function parseCsv(csv) {
  const lines = csv.split("\n").filter((l) => l && !l.startsWith("#"));
  const header = lines[0].split(",");
  return lines.slice(1).map((l) => Object.fromEntries(l.split(",").map((v, i) => [header[i], v])));
}

/** The row of `rows` at frequency `f` (the grids agree to rounding). */
function rowAt(rows, f) {
  return rows.find((r) => Math.abs(Number(r.f_hz) - f) <= 1e-9 * f);
}

/**
 * Set a slider and dispatch its `input`; returns `#chart`'s data-state right after the
 * input was handled, in the same task (a later round trip could come after a short sweep
 * has already finished).
 */
async function setSlider(page, id, value) {
  return page.evaluate(([id, value]) => {
    const el = document.getElementById(id);
    el.value = String(value);
    el.dispatchEvent(new Event("input", { bubbles: true }));
    return document.getElementById("chart").dataset.state;
  }, [id, value]);
}

async function waitReady(page) {
  await page.waitForSelector('#chart[data-state="ready"]', { timeout: 30000 });
}

test("the pool has one worker per core but one, at least one", async () => {
  for (const [n, expected] of [[4, 3], [2, 1], [1, 1]]) {
    const { page, problems, context } = await open("", async (ctx) => {
      await cores(n)(ctx);
      await ctx.context.addInitScript(() => {
        window.__sweepWorkers = 0;
        const Original = window.Worker;
        window.Worker = class extends Original {
          constructor(url, options) {
            super(url, options);
            if (String(url).includes("sweep-worker.js")) window.__sweepWorkers += 1;
          }
        };
      });
    });
    // One read of both: the standby worker (idle, held in reserve for a worker in its
    // hopping pass) is made 150 ms after the first curve completes; it is no pool worker.
    const [stats, made] = await page.evaluate(() => [window.bristlebotDebug.sweepStats(), window.__sweepWorkers]);
    assert.equal(stats.poolSize, expected, `${n} cores`);
    assert.ok(stats.standbysStarted <= 1, JSON.stringify(stats));
    assert.equal(made - stats.standbysStarted, expected, `${n} cores: workers made`);
    assert.equal(stats.workersStarted - stats.standbysStarted, expected);
    assert.deepEqual(problems, []);
    await context.close();
  }
});

test("moving f, the units or the amplitude that is not held starts no sweep; k does", async () => {
  const { page, problems, context } = await open();
  const started = () => page.evaluate(() => window.bristlebotDebug.sweepsStarted());
  const n0 = await started();
  for (const hold of ["eta", "A"]) {
    await page.check(`#hold-${hold}`);
    await waitReady(page);
    const n1 = await started();
    const speeds = new Set();
    for (const f of [9, 13.5, 27]) {
      await setSlider(page, "frequency", f);
      // No new job: the chart stays ready through the input and the frames after it.
      assert.equal(await page.getAttribute("#chart", "data-state"), "ready", `hold ${hold}, f = ${f}`);
      await page.evaluate(() => new Promise((ok) => requestAnimationFrame(() => requestAnimationFrame(ok))));
      assert.equal(await page.getAttribute("#chart", "data-state"), "ready");
      speeds.add(await page.getAttribute("#mean-velocity", "data-value"));
    }
    assert.equal(speeds.size, 3, "the read-outs follow f");
    await page.check("#units-w");
    await page.check("#units-mm");
    assert.equal(await page.getAttribute("#chart", "data-state"), "ready");
    assert.equal(await started(), n1, `hold ${hold}: no sweep for f or units`);
  }
  // Holding A instead of eta is another curve (eta was already held: no change there).
  assert.equal(await started(), n0 + 1);
  assert.equal(await setSlider(page, "stiffness", 4.1), "computing");
  await waitReady(page);
  assert.equal(await started(), n0 + 2);
  assert.deepEqual(problems, []);
  await context.close();
});

test("two quick changes of k end on the native curve, and no point of the first k ever shows", async () => {
  const { page, problems, context } = await open("", cores(4));
  const native = nativeCurve(["--stiffness-mnm", "5", "--eta", "0.1"]);
  const snapshots = await page.evaluate(async () => {
    const el = document.getElementById("stiffness");
    const set = (v) => {
      el.value = String(v);
      el.dispatchEvent(new Event("input", { bubbles: true }));
    };
    set(4.2);
    await new Promise((ok) => setTimeout(ok, 3));
    set(5);
    const seen = [];
    const chart = document.getElementById("chart");
    for (;;) {
      await new Promise((ok) => requestAnimationFrame(ok));
      seen.push(window.bristlebotDebug.explorer().curvesCsv());
      if (chart.dataset.state === "ready") break;
    }
    return seen;
  });
  assert.ok(snapshots.length >= 1);
  const scale = Math.max(...native.filter((r) => r.status === "ok").map((r) => Math.abs(Number(r.mean_w))));
  let compared = 0;
  for (const csv of snapshots) {
    for (const row of parseCsv(csv)) {
      const n = rowAt(native, Number(row.f_hz));
      assert.ok(n, `${row.f_hz} Hz is on the native grid`);
      assert.equal(row.status, n.status, `${row.f_hz} Hz`);
      if (row.status === "ok") {
        // interactive accuracy: <w> to 1e-6 of the curve's scale (an older k is off by far more)
        assert.ok(Math.abs(Number(row.mean_w) - Number(n.mean_w)) <= 1e-6 * scale, `${row.f_hz} Hz: ${row.mean_w} vs ${n.mean_w}`);
        compared += 1;
      }
    }
  }
  const final = parseCsv(snapshots.at(-1));
  assert.equal(final.length, native.length, "the final curve is complete");
  for (const f of [3, 8, 20, 35, 55]) {
    const nearest = final.reduce((a, r) => (Math.abs(r.f_hz - f) < Math.abs(a.f_hz - f) ? r : a));
    const n = rowAt(native, Number(nearest.f_hz));
    if (n.status !== "ok") continue;
    const rel = Math.abs(Number(nearest.mean_w) - Number(n.mean_w)) / Math.abs(Number(n.mean_w));
    assert.ok(rel <= 1e-6, `${nearest.f_hz} Hz: ${nearest.mean_w} vs ${n.mean_w} (${rel})`);
  }
  assert.ok(compared > native.length / 2);
  const stats = await page.evaluate(() => window.bristlebotDebug.sweepStats());
  assert.equal(stats.poolSize, 3);
  assert.deepEqual(problems, []);
  await context.close();
});

test("a sweep worker that traps is replaced and its points computed again", async () => {
  const { page, problems, context } = await open("", cores(3));
  const reference = await page.evaluate(() => window.bristlebotDebug.explorer().curvesCsv());
  await page.evaluate(() => window.bristlebotDebug.trapSweepWorker(1));
  await setSlider(page, "stiffness", 4.4);
  await waitReady(page);
  await setSlider(page, "stiffness", 3.5);
  await waitReady(page);
  const stats = await page.evaluate(() => window.bristlebotDebug.sweepStats());
  assert.equal(stats.workersReplaced, 1);
  assert.equal(stats.poolSize, 2);
  const after = parseCsv(await page.evaluate(() => window.bristlebotDebug.explorer().curvesCsv()));
  const before = parseCsv(reference);
  assert.equal(after.length, before.length);
  for (let i = 0; i < before.length; i++) {
    assert.equal(after[i].f_hz, before[i].f_hz);
    assert.equal(after[i].status, before[i].status);
  }
  assert.equal(await page.locator("#error-banner").isHidden(), true);
  assert.deepEqual(problems, []);
  await context.close();
});

test("without workers the main thread computes the curve", async () => {
  const { page, problems, context } = await open("", (ctx) => ctx.context.addInitScript(() => {
    const Original = window.Worker;
    window.Worker = class extends Original {
      constructor(url, options) {
        if (String(url).includes("sweep-worker.js")) throw new Error("no workers here");
        super(url, options);
      }
    };
  }));
  const stats = await page.evaluate(() => window.bristlebotDebug.sweepStats());
  assert.equal(stats.usable, false);
  assert.equal(await setSlider(page, "angle", 30), "computing");
  await waitReady(page);
  const rows = parseCsv(await page.evaluate(() => window.bristlebotDebug.explorer().curvesCsv()));
  assert.equal(rows.length, 256);
  assert.deepEqual(problems, []);
  await context.close();
});

/** Every read-out's data-value on the page. */
async function readouts(page) {
  return page.evaluate(() => Object.fromEntries(
    ["f-inv", "f-inv-loaded", "w-star", "w-star-loaded", "mean-velocity", "n-min", "eta-readout", "amplitude-readout"]
      .map((id) => [id, document.getElementById(id).dataset.value]),
  ));
}

test("the SIMD and the scalar build give the same read-outs", async () => {
  const forceScalar = (ctx) => ctx.context.addInitScript(() => {
    const validate = WebAssembly.validate;
    // Only the page's SIMD probe is refused: this browser then behaves as one without SIMD.
    WebAssembly.validate = (bytes) => (bytes.byteLength === 31 ? false : validate(bytes));
  });
  for (const query of ["", "?k=5.2&alpha=28&f=17.5&M=14&L=9.5&mu=3.3&eta=0.15", "?f=12&A=0.4"]) {
    const simd = await open(query);
    const scalar = await open(query, forceScalar);
    assert.equal(await simd.page.evaluate(() => window.bristlebotDebug.wasmBuild()), "simd");
    assert.equal(await scalar.page.evaluate(() => window.bristlebotDebug.wasmBuild()), "scalar");
    const [a, b] = [await readouts(simd.page), await readouts(scalar.page)];
    for (const [id, v] of Object.entries(a)) {
      if (v === "") {
        assert.equal(b[id], "", `#${id}`);
        continue;
      }
      const [x, y] = [Number(v), Number(b[id])];
      assert.ok(Math.abs(x - y) <= 1e-12 * Math.max(Math.abs(x), 1e-300), `#${id} (${query}): simd ${x} vs scalar ${y}`);
    }
    const requested = (s) => s.page.evaluate(() => performance.getEntriesByType("resource").map((e) => new URL(e.name).pathname));
    assert.ok((await requested(simd)).includes("/pkg-simd/bristlebot_bg.wasm"));
    assert.ok(!(await requested(scalar)).some((p) => p.startsWith("/pkg-simd/")));
    assert.deepEqual([...simd.problems, ...scalar.problems], []);
    await simd.context.close();
    await scalar.context.close();
  }
});

// The retry pass (docs/MODEL.md, "The page's retry pass"): after its contact points each
// worker solves the points it left not converged again as the CLI's `point` does (the
// reference effort, then RK4 shooting and the hybrid model). This bot's interactive sweep
// misses most orbits above about 14 Hz (tests/e2e/charts.test.mjs uses it as its gap); the
// CLI's `curve` solves every one of them. A retried point cost about 2 s in the page's
// wasm on a loaded machine (before the cheaper shooting fallback of the variational Newton
// matrix): the whole 1-60 Hz chart (201 points to retry) took 409 s, and ended with none
// not converged, as the CLI's curve; the first test ends the chart at 15 Hz
// (its 256 points 0.055 Hz apart, those above about 14 Hz missed), so that it takes about a
// minute.
const MISSED = "?k=41.49&alpha=21.9&M=18.8&L=8.2&mu=30.84&f=45.46&eta=0.97";
const MISSED_F_MAX = 15;
const MISSED_FLAGS = ["--stiffness-mnm", "41.49", "--alpha-deg", "21.9", "--mass-g", "18.8", "--length-mm", "8.2", "--mu", "30.84", "--eta", "0.97"];

/**
 * Agreement of a retried point's `<w>` with the CLI's `point` at the same f: the same code
 * on the same numbers, but the page's wasm build and the native CLI round differently (their
 * sin, cos and exp differ in the last bit), which Newton's method carries to its stopping
 * rule's 1e-10 at most; relative to max(|<w>|, 1e-3).
 */
const SAME_CODE_PATH = 1e-8;

test("the retry pass solves the contact pass's not-converged points as the CLI does: none is left", async () => {
  const ctx = await open(`${MISSED}&fmax=${MISSED_F_MAX}`, keepContactPassChart);
  const { page } = ctx;
  const first = await contactPassChart(page);
  assert.ok(first.notConverged >= 8, `not converged after the contact pass: ${first.notConverged}`);
  const missed = parseCsv(first.csv).filter((r) => r.status === "not_converged").map((r) => Number(r.f_hz));
  assert.ok(missed.length >= first.notConverged - 10, `${missed.length} of ${first.notConverged}`);
  // The chart is ready while the retry pass runs, and says so; the count falls as it goes.
  assert.equal(await page.getAttribute("#chart", "data-state"), "ready");
  await page.waitForFunction(() => /ready; solving again where it did not converge, \d+ of \d+$/.test(document.getElementById("chart-status").textContent));
  await page.waitForFunction((n) => Number(document.getElementById("chart").dataset.notConverged) < n, first.notConverged, { timeout: 60000 });
  const started = Date.now();
  await page.waitForSelector('#chart[data-retry-state="ready"]', { timeout: 300000 });
  const retryS = (Date.now() - started) / 1000;
  const cli = nativeCurve(MISSED_FLAGS, MISSED_F_MAX);
  const cliMissed = cli.filter((r) => r.status === "not_converged").length;
  assert.equal(Number(await page.getAttribute("#chart", "data-not-converged")), cliMissed, `the CLI's curve leaves ${cliMissed}`);
  assert.equal(await page.textContent("#chart-status"), "full model: ready");
  const labels = JSON.parse(await page.getAttribute("#chart", "data-labels")).map((l) => l.text);
  assert.equal(labels.some((t) => t.includes("not converged")), cliMissed > 0, labels.join(" | "));
  // Three retried points against the CLI's `point` there: the same status and <w>.
  const rows = parseCsv(await page.evaluate(() => window.bristlebotDebug.explorer().curvesCsv()));
  for (const f of [missed[0], missed[Math.floor(missed.length / 2)], missed[missed.length - 1]]) {
    const row = rowAt(rows, f);
    const point = nativePoint([...MISSED_FLAGS, "--freq-hz", String(f)]).full;
    assert.equal(row.status, point.status, `${f} Hz`);
    if (point.mean_w !== null) {
      const w = Number(row.mean_w);
      assert.ok(Math.abs(w - point.mean_w) <= SAME_CODE_PATH * Math.max(Math.abs(point.mean_w), 1e-3), `${f} Hz: page ${w}, CLI ${point.mean_w}`);
    }
  }
  console.log(`retry pass: ${missed.length} points in ${retryS.toFixed(1)} s after the first fell`);
  assert.deepEqual(ctx.problems, []);
  await ctx.context.close();
});

test("a new curve during the retry pass starts at once on a standby worker, the busy one stopped", async () => {
  const ctx = await open(MISSED);
  const { page } = ctx;
  // A retry point (0.1 s to seconds) is not interrupted: a standby worker is made and
  // instantiated meanwhile, and the new curve goes to it. The pass starts a quarter second
  // after the contact pass (before, a new curve finds the worker free).
  await page.waitForFunction(() => window.bristlebotDebug.sweepStats().standbyReady && window.bristlebotDebug.sweepStats().slowPass, null, { timeout: 30000 });
  assert.equal(await page.getAttribute("#chart", "data-retry-state"), "computing");
  const before = await page.evaluate(() => window.bristlebotDebug.sweepStats());
  const t0 = Date.now();
  await page.fill("#friction-value", "5");
  await waitReady(page);
  const readyS = (Date.now() - t0) / 1000;
  const after = await page.evaluate(() => window.bristlebotDebug.sweepStats());
  assert.equal(after.workersRecycled, before.workersRecycled + 1, JSON.stringify(after));
  assert.equal(after.generation, before.generation + 1);
  // The new curve's contact pass is complete: its own retry pass, if any, follows. The URL
  // follows the settings after its debounce (250 ms, controls.js), which a curve this fast
  // can beat.
  await page.waitForFunction(() => /mu=5(&|$)/.test(location.search), null, { timeout: 5000 });
  assert.ok(Number.isInteger(Number(await page.getAttribute("#chart", "data-not-converged"))));
  console.log(`new curve ready ${readyS.toFixed(2)} s after the input during the retry pass`);
  assert.deepEqual(ctx.problems, []);
  await ctx.context.close();
});
