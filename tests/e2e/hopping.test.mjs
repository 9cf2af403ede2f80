// End-to-end tests of the full curve through hopping (docs/MODEL.md, "Hopping: the hybrid
// model"): for a bot that hops (mu = 1 s/m, eta = 1: periodic hopping from about 11 to
// 22.6 Hz, the CLI's `curve --mu 1 --eta 1`), the sweep workers' hopping pass puts the
// hybrid model's points on the chart (`#chart[data-hopping-points]`) at the CLI's values,
// the read-outs say "hopping", the bot leaves the shaker in flight and the time series
// shades the flight intervals. Screenshots go to tests/e2e/artifacts/.
import { test } from "node:test";
import assert from "node:assert/strict";
import { join } from "node:path";
import { useBrowser, nativePoint, relClose, artifacts, travelShown } from "./harness.mjs";

const env = useBrowser({ motion: true });

/** The hopping bot at 20 Hz on a chart from 18 to 60 Hz (few contact-lost points), in units of w. */
const QUERY = "?debug=1&mu=1&eta=1&f=20&fmin=18&fmax=60&units=w";

async function finish({ context, problems, foreign }) {
  assert.deepEqual(problems, [], "console or page errors");
  assert.deepEqual(foreign, [], "requests to other origins");
  await context.close();
}

/** The chart's hopping points so far. */
const hoppingPoints = (page) => page.evaluate(() => JSON.parse(document.getElementById("chart").dataset.hoppingPoints ?? "[]"));

test("the chart continues through hopping at the CLI's values", async () => {
  const ctx = await env.open(QUERY, { viewport: { width: 1280, height: 800 } });
  const { page } = ctx;
  await page.waitForFunction(() => JSON.parse(document.getElementById("chart").dataset.hoppingPoints ?? "[]").length >= 6, null, { timeout: 60000 });
  const points = await hoppingPoints(page);
  assert.ok(points.every((p) => p.regime === "hopping" && p.period_multiple === 1), JSON.stringify(points));
  // Two of them against the CLI's `point` (the hybrid model's regime_mean_w) at the same f.
  for (const p of [points[0], points[points.length - 1]]) {
    const cli = nativePoint(["--mu", "1", "--eta", "1", "--freq-hz", String(p.x)]).full;
    assert.equal(cli.regime, "hopping");
    assert.ok(relClose(p.value, cli.regime_mean_w, 1e-6), `${p.x} Hz: page ${p.value}, CLI ${cli.regime_mean_w}`);
  }
  const labels = JSON.parse(await page.getAttribute("#chart", "data-labels")).map((l) => l.text);
  assert.ok(labels.some((t) => t.includes("hopping")), labels.join(" | "));
  // The hover over a hopping point reads the hybrid model's value.
  const hover = await page.evaluate((f) => {
    const e = window.bristlebotDebug.explorer();
    const g = JSON.parse(e.plotGeometry());
    const x = g.x_px[0] + ((f - g.f_min_hz) / (g.f_max_hz - g.f_min_hz)) * (g.x_px[1] - g.x_px[0]);
    return JSON.parse(e.hover(x));
  }, points[1].x);
  assert.match(hover.lines[3], /hopping: -?\d/, hover.lines.join(" | "));
  // The CSV has the regime columns filled.
  const csv = await page.evaluate(() => window.bristlebotDebug.explorer().curvesCsv());
  assert.ok(csv.split("\n").some((l) => l.includes(",contact_lost,hopping,")), "a hopping row in the CSV");
  await page.waitForSelector('#chart[data-hopping-state="ready"]', { timeout: 120000 });
  await page.locator("#chart").screenshot({ path: join(artifacts, "hopping-chart.png") });
  await finish(ctx);
});

test("at a hopping point the read-outs say so, the bot leaves the shaker and the time series shows the flights", async () => {
  const ctx = await env.open(QUERY + "&view=slow", { viewport: { width: 1280, height: 800 } });
  const { page } = ctx;
  // The current point's motion comes from its own worker (hopping-worker.js).
  await page.waitForSelector('#direction[data-hybrid="ready"]', { timeout: 30000 });
  assert.equal(await page.getAttribute("#direction", "data-value"), "hopping");
  assert.match(await page.textContent("#direction"), /hopping: -?[\d.]+ mm\/s \(period 1, in flight \d+%\)/);
  // Plain words first; the model's name and eta behind "details".
  const sentence = await page.textContent("#sentence");
  assert.match(sentence, /hops/);
  assert.doesNotMatch(sentence, /hybrid|eta|η/);
  assert.equal(await page.isVisible("#sentence-details"), true);
  assert.equal(await page.isVisible("#sentence-detail"), false, "closed until asked for");
  await page.click("#sentence-details summary");
  assert.match(await page.textContent("#sentence-detail"), /hybrid model .*beyond the paper's assumption of permanent contact/);
  const cli = nativePoint(["--mu", "1", "--eta", "1", "--freq-hz", "20"]).full;
  const state = await page.evaluate(() => JSON.parse(window.bristlebotDebug.explorer().stateJson()).readouts.full);
  assert.equal(state.regime, "hopping");
  assert.ok(relClose(state.regime_mean_w, cli.regime_mean_w, 1e-6), `page ${state.regime_mean_w}, CLI ${cli.regime_mean_w}`);
  const flight = await page.evaluate(() => JSON.parse(window.bristlebotDebug.explorer().botFlight()));
  assert.ok(flight.hopping, JSON.stringify(flight));
  assert.ok(flight.max_attachment_height_mm > flight.rest_height_mm + 1e-3, JSON.stringify(flight));
  assert.ok(flight.max_lift_mm > 0);
  const ts = JSON.parse(await page.getAttribute("#timeseries", "data-labels")).map((l) => l.text);
  assert.ok(ts.includes("flight (no contact)"), ts.join(" | "));
  // Cost of the current point on the main thread (the hybrid search is the worker's) and
  // of the search itself, in wasm (logged).
  const ms = await page.evaluate(async () => {
    const e = window.bristlebotDebug.explorer();
    const q = e.query();
    const at19 = q.replace(/(^|[?&])f=[^&]*/, "$1f=19");
    const t0 = performance.now();
    e.loadQuery(at19);
    const hop = performance.now() - t0;
    const glue = await import("/pkg/bristlebot.js");
    const t2 = performance.now();
    const found = JSON.parse(glue.hybridPointFor(e.query()));
    const search = performance.now() - t2;
    const t1 = performance.now();
    e.loadQuery(q.replace(/(^|[?&])f=[^&]*/, "$1f=30"));
    const contact = performance.now() - t1;
    e.loadQuery(q);
    return { hop, contact, search, found: found.motion !== null };
  });
  assert.ok(ms.found, "the search finds the motion at 19 Hz");
  console.log(`current point in wasm: hopping ${ms.hop.toFixed(0)} ms on the main thread + ${ms.search.toFixed(0)} ms search (worker), in contact ${ms.contact.toFixed(0)} ms`);
  await page.locator("#bot").screenshot({ path: join(artifacts, "hopping-bot.png") });
  await page.locator("#timeseries").screenshot({ path: join(artifacts, "hopping-timeseries.png") });
  await finish(ctx);
});

test("travel view: the hopping bot travels at the hopping mean speed", async () => {
  const ctx = await env.open(QUERY + "&view=travel", { viewport: { width: 390, height: 844 } });
  const { page } = ctx;
  await page.waitForSelector('#direction[data-hybrid="ready"]', { timeout: 30000 });
  await travelShown(page, 1.5);
  // Both in one read: two reads could straddle a frame, which moves the time-lapse on.
  const [mm, elapsed] = await page.evaluate(() => ["travelMm", "elapsedS"].map((k) => Number(document.getElementById("bot").dataset[k])));
  assert.ok(mm < 0, `travels backward at 20 Hz: ${mm} mm`);
  // The distance shown is the hybrid model's mean speed (its regime_mean_velocity_mm_s,
  // the read-out "hopping: ... mm/s") times the real time shown, to the same 1% as the
  // travel tests of the contact orbits (tests/e2e/travel.test.mjs); that speed is the
  // CLI's (its regime_mean_w to 1e-6, as above).
  const state = await page.evaluate(() => JSON.parse(window.bristlebotDebug.explorer().stateJson()).readouts.full);
  const v = state.regime_mean_velocity_mm_s;
  assert.equal(state.regime, "hopping");
  assert.ok(elapsed > 0 && Math.abs(mm / elapsed - v) <= 0.01 * Math.abs(v), `${mm} mm in ${elapsed} s against <v> = ${v} mm/s`);
  const cli = nativePoint(["--mu", "1", "--eta", "1", "--freq-hz", "20"]).full;
  assert.ok(relClose(state.regime_mean_w, cli.regime_mean_w, 1e-6), `page ${state.regime_mean_w}, CLI ${cli.regime_mean_w}`);
  await page.screenshot({ path: join(artifacts, "hopping-phone.png"), fullPage: true });
  await finish(ctx);
});

test("a new curve right after a contact-lost curve finds its worker free: none is stopped", async () => {
  // The hopping pass starts SLOW_PASS_DELAY_MS (250 ms) after the contact pass
  // (www/sweep-worker.js): an input within it, as in a drag, goes to the same worker, which
  // has not begun a hopping point, so no worker is stopped and none taken from standby.
  const ctx = await env.open("?debug=1&mu=1&eta=1&f=20&units=w", { viewport: { width: 1280, height: 800 } });
  const { page } = ctx;
  await page.waitForSelector('#chart[data-state="ready"]', { timeout: 30000 });
  // Wait for the page to settle (the first curve, the standby), then a contact-lost curve
  // again (mu 1.05) and, the moment it is ready, a new one (mu 1.1).
  await page.waitForFunction(() => window.bristlebotDebug.sweepStats().standbyReady, null, { timeout: 30000 });
  const result = await page.evaluate(async () => {
    const sleep = (ms) => new Promise((ok) => setTimeout(ok, ms));
    const el = document.getElementById("friction");
    const chart = document.getElementById("chart");
    const stats = () => window.bristlebotDebug.sweepStats();
    const move = async (value) => {
      el.value = value;
      el.dispatchEvent(new Event("input", { bubbles: true }));
      while (chart.dataset.state !== "ready") await sleep(1);
    };
    await move("1.1");
    const before = stats();
    const t0 = performance.now();
    await move("1.2");
    return { before, after: stats(), ms: performance.now() - t0 };
  });
  assert.equal(result.after.generation, result.before.generation + 1);
  assert.equal(result.after.workersRecycled, result.before.workersRecycled, JSON.stringify(result));
  assert.equal(result.after.workersReplaced, result.before.workersReplaced, JSON.stringify(result));
  console.log(`next curve ready ${result.ms.toFixed(0)} ms after the input, no worker stopped`);
  assert.equal(await page.inputValue("#friction-value"), "1.2");
  await finish(ctx);
});

test("a new curve during the hopping pass starts at once on a standby worker, the busy one stopped", async () => {
  // The whole 1-60 Hz chart: contact is lost at about 90 of its points, so the hopping
  // pass takes many seconds and is surely still running below.
  const ctx = await env.open("?debug=1&mu=1&eta=1&f=20&units=w", { viewport: { width: 1280, height: 800 } });
  const { page } = ctx;
  // The contact pass is complete (ready) and the hopping pass runs: a hopping point (50-300
  // ms) is not interrupted, so a standby worker is made and instantiated meanwhile. The pass
  // starts a quarter second after the contact pass (before, a new curve finds the worker free).
  await page.waitForFunction(() => window.bristlebotDebug.sweepStats().standbyReady && window.bristlebotDebug.sweepStats().slowPass, null, { timeout: 30000 });
  // The check and the input in one task, so that the pass cannot end between them (on a
  // fast machine it may end soon after the wait above).
  const before = await page.evaluate(() => {
    const hopping = document.getElementById("chart").dataset.hoppingState;
    const stats = window.bristlebotDebug.sweepStats();
    const field = document.getElementById("friction-value");
    field.value = "1.1";
    field.dispatchEvent(new Event("input", { bubbles: true }));
    return { ...stats, hopping };
  });
  assert.equal(before.hopping, "computing");
  await page.waitForSelector('#chart[data-state="ready"]', { timeout: 30000 });
  const after = await page.evaluate(() => window.bristlebotDebug.sweepStats());
  assert.equal(after.workersRecycled, before.workersRecycled + 1, JSON.stringify(after));
  assert.equal(after.generation, before.generation + 1);
  // The new curve is the CLI's at mu = 1.1 (its hopping points, once the pass has run).
  await page.waitForFunction(() => JSON.parse(document.getElementById("chart").dataset.hoppingPoints ?? "[]").length >= 3, null, { timeout: 60000 });
  const p = (await hoppingPoints(page))[0];
  const cli = nativePoint(["--mu", "1.1", "--eta", "1", "--freq-hz", String(p.x)]).full;
  assert.ok(relClose(p.value, cli.regime_mean_w, 1e-6), `${p.x} Hz: page ${p.value}, CLI ${cli.regime_mean_w}`);
  await finish(ctx);
});

test("a sweep worker that traps in its hopping pass is replaced and the new one does the hopping points it left", async () => {
  // 11.5-22.5 Hz: contact is lost everywhere, the bot hops at all 256 points, each a
  // hopping point of a few ms (from a neighbour's motion) to tens of ms (from rest).
  // The whole hopping pass takes about half a second here, and starts a quarter second
  // after the contact pass: too quick to catch from outside. So the page traps worker 0
  // the moment the contact pass is complete (the chart's `data-state` turns `ready`),
  // while the worker waits for quiet before its slow passes: it reads the trap before its
  // first hopping point, in its hopping pass.
  const trapWhenReady = () => {
    document.addEventListener("DOMContentLoaded", () => {
      const chart = document.getElementById("chart");
      const observer = new MutationObserver(() => {
        if (chart.dataset.state !== "ready" || !window.bristlebotDebug) return;
        observer.disconnect();
        window.bristlebotDebug.trapSweepWorker(0);
      });
      observer.observe(chart, { attributes: true, attributeFilter: ["data-state"] });
    });
  };
  const ctx = await env.open("?debug=1&mu=1&eta=1&f=22&fmin=11.5&fmax=22.5&units=w", { viewport: { width: 1280, height: 800 } }, ({ page }) => page.addInitScript(trapWhenReady));
  const { page } = ctx;
  await page.waitForFunction(() => window.bristlebotDebug.sweepStats().workersReplaced === 1, null, { timeout: 60000 });
  await page.waitForFunction(() => {
    const [done, total] = window.bristlebotDebug.explorer().hoppingProgress();
    return total > 0 && done === total;
  }, null, { timeout: 120000 });
  const stats = await page.evaluate(() => window.bristlebotDebug.sweepStats());
  assert.ok(stats.hoppingResumed > 0, JSON.stringify(stats));
  // A point the new worker did is the CLI's motion.
  const points = await hoppingPoints(page);
  const p = points[points.length - 1];
  const cli = nativePoint(["--mu", "1", "--eta", "1", "--freq-hz", String(p.x)]).full;
  assert.ok(relClose(p.value, cli.regime_mean_w, 1e-6), `${p.x} Hz: page ${p.value}, CLI ${cli.regime_mean_w}`);
  console.log(`after the trap the new worker did ${stats.hoppingResumed} hopping points of ${points.length}`);
  assert.equal(await page.locator("#error-banner").isHidden(), true);
  await finish(ctx);
});
