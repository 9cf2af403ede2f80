// End-to-end tests of the contact-limit curve ("How hard may you shake?"): the worker
// computes it by continuation (the wasm ContactCurve) and posts it point by point; it is
// ready within seconds; changes that do not affect it (f, eta, A, units) never restart it.
import { test } from "node:test";
import assert from "node:assert/strict";
import { join } from "node:path";
import { artifacts, useBrowser, valuesWithin } from "./harness.mjs";

const env = useBrowser();

/** Count the contact-limit Web Workers the page starts (window.__workersStarted); the
 * sweep pool's workers are not counted. */
function countWorkers({ context }) {
  return context.addInitScript(() => {
    const Original = window.Worker;
    window.__workersStarted = 0;
    window.Worker = class extends Original {
      constructor(...args) {
        super(...args);
        if (String(args[0]).includes("contact-worker")) window.__workersStarted += 1;
      }
    };
  });
}

const workersStarted = (page) => page.evaluate(() => window.__workersStarted);
const contactState = (page) => page.getAttribute("#contact-chart", "data-state");

async function finish({ context, problems, foreign }) {
  assert.deepEqual(problems, [], "console or page errors");
  assert.deepEqual(foreign, [], "requests to other origins");
  await context.close();
}

test("the curve is computed by continuation, point by point, and timed in wasm", async () => {
  const ctx = await env.open("", {}, countWorkers);
  const { page } = ctx;
  // Progress is reported per point, then the chart says ready.
  await page.waitForFunction(() => /computing [1-9]|ready/.test(document.getElementById("contact-status").textContent), null, { timeout: 30000 });
  await page.waitForSelector('#contact-chart[data-state="ready"]', { timeout: 30000 });
  assert.equal(await page.textContent("#contact-status"), "ready");
  assert.equal(await workersStarted(page), 1);
  // The same curve on the main thread, timed (the default bot, the page's 30 frequencies).
  const timing = await page.evaluate(async () => {
    const glue = await import(new URL("pkg/bristlebot.js", document.baseURI).href);
    await glue.default();
    const frequencies = Array.from({ length: 30 }, (_, i) => 1 + (59 * i) / 29);
    const start = performance.now();
    const curve = new glue.ContactCurve("", frequencies);
    const points = [];
    for (let json = curve.next(); json !== undefined; json = curve.next()) points.push(JSON.parse(json));
    curve.free();
    return { ms: performance.now() - start, points };
  });
  console.log(JSON.stringify({ wasm_contact_curve_ms: Math.round(timing.ms) }));
  assert.equal(timing.points.length, 30);
  for (const p of timing.points) {
    assert.equal(p.error, undefined, `${p.f_hz} Hz: ${p.error}`);
    assert.ok(p.eta_max === null || (p.eta_max > 0 && p.eta_max <= 5), `${p.f_hz} Hz: ${p.eta_max}`);
  }
  // the prototype keeps contact up to eta = 5 from about 39 Hz on
  assert.equal(timing.points.at(-1).eta_max, null);
  assert.ok(Math.abs(timing.points[0].eta_max - 0.9976) < 1e-3, `1 Hz: ${timing.points[0].eta_max}`);
  assert.ok(timing.points.filter((p) => p.method === "continuation").length >= 25);
  // Generous for a loaded CI machine; the curve takes about a second on an idle one.
  assert.ok(timing.ms < 10000, `${timing.ms} ms`);
  await finish(ctx);
});

test("f, eta, A and units leave the curve alone; the bot's parameters restart it", async () => {
  const ctx = await env.open("", {}, countWorkers);
  const { page } = ctx;
  await page.waitForSelector('#contact-chart[data-state="ready"]', { timeout: 30000 });
  assert.equal(await workersStarted(page), 1);
  // A restart is what must NOT happen: no state says it will not, so each change is
  // watched for 500 ms, past the page's 300 ms debounce of the curve's restart, and the
  // panel must stay ready with its one worker throughout.
  const unchanged = async (what) => {
    const seen = await valuesWithin(page, 500, () => [document.getElementById("contact-chart").dataset.state, window.__workersStarted]);
    assert.deepEqual(seen, [["ready", 1]], `after ${what}`);
  };
  await page.fill("#frequency-value", "20");
  await unchanged("f");
  await page.fill("#eta-value", "0.3");
  await unchanged("eta");
  await page.check("#hold-A");
  await unchanged("holding A");
  await page.check("#units-w");
  await unchanged("the units");
  assert.equal(await contactState(page), "ready");
  assert.equal(await workersStarted(page), 1, "no new worker for f, eta, A or units");
  await page.fill("#stiffness-value", "4");
  await page.waitForFunction(() => window.__workersStarted === 2, null, { timeout: 10000 });
  await page.waitForSelector('#contact-chart[data-state="ready"]', { timeout: 30000 });
  assert.equal(await page.textContent("#contact-status"), "ready");
  await finish(ctx);
});

test("the panel labels the singular force balance apart from contact loss", async () => {
  // The bot of tests/edges.rs: its family of orbits in contact ends where the force balance
  // at the bristle tips becomes singular (n_min still about 0.5) from about 9 Hz on, and
  // where contact is lost below about 8 Hz; the chart over 5-25 Hz shows both.
  const bot = "k=20&alpha=16.7&M=30&L=7&mu=36.6&eta=0.1&fmin=5&fmax=25";
  const ctx = await env.open(`?${bot}&f=14.15`, { viewport: { width: 1280, height: 900 } });
  const { page } = ctx;
  await page.waitForSelector('#contact-chart[data-state="ready"]', { timeout: 60000 });
  // The worker's points carry the boundary as its name and as the number handed to the Explorer.
  const points = await page.evaluate(async (query) => {
    const glue = await import(new URL("pkg/bristlebot.js", document.baseURI).href);
    await glue.default();
    const curve = new glue.ContactCurve(query, [6, 14.15]);
    const out = [];
    for (let json = curve.next(); json !== undefined; json = curve.next()) out.push(JSON.parse(json));
    curve.free();
    return out;
  }, bot);
  assert.deepEqual(points.map((p) => [p.limit_kind, p.limit_code]), [["contact_lost", 1], ["force_balance_singular", 4]]);
  // The read-out under the chart names the singular boundary at 14.15 Hz.
  const etaMax = page.locator("#eta-max");
  await page.waitForFunction(() => document.getElementById("eta-max").dataset.limitKind !== "", null, { timeout: 10000 });
  assert.equal(await etaMax.getAttribute("data-limit-kind"), "force_balance_singular");
  assert.equal(await etaMax.getAttribute("data-how"), "interpolated");
  const v = Number(await etaMax.getAttribute("data-value"));
  assert.ok(Math.abs(v - 0.39) < 0.02, `eta_max ${v}`);
  assert.match(await etaMax.textContent(), /force balance at the bristle tips becomes singular \(the normal force grows without bound\)/);
  // The legend names both boundaries.
  const labels = JSON.parse(await page.getAttribute("#contact-chart", "data-labels")).map((l) => l.text);
  assert.ok(labels.includes("full model: force balance singular (n unbounded)"), labels.join(" | "));
  assert.ok(labels.includes("full model: contact lost (the bot hops)"), labels.join(" | "));
  await page.locator(".contact-panel").screenshot({ path: join(artifacts, "contact-singular.png") });
  // At 6 Hz the limit is contact loss, and the read-out says so.
  await page.fill("#frequency-value", "6");
  await page.waitForFunction(() => document.getElementById("eta-max").dataset.limitKind === "contact_lost", null, { timeout: 10000 });
  assert.match(await etaMax.textContent(), /past it the bot hops/);
  assert.doesNotMatch(await etaMax.textContent(), /singular/);
  await finish(ctx);
});

test("a frequency without a limit is a gap, and the panel still turns ready", async () => {
  // k = 3 mN·m, alpha = 56.9°: at 11.17 Hz (one of the 30 frequencies 1 + 59 i / 29 Hz)
  // the orbits near the family's end are too sharp for the page's per-point budget of LU
  // work (src/orbit/contact_limit.rs POINT_MAX_WORK); the worker posts {f_hz, error} there.
  // The panel counts it as done (a cross under the plot, `data-not-computed`), so it turns
  // ready (in about 1 s) and stays ready through redraws.
  const grid = Array.from({ length: 30 }, (_, i) => 1 + (59 * i) / 29);
  const ctx = await env.open("?k=3&alpha=56.9&f=11.2", { viewport: { width: 1280, height: 900 } });
  const { page } = ctx;
  await page.waitForSelector('#contact-chart[data-state="ready"]', { timeout: 60000 });
  assert.equal(await page.textContent("#contact-status"), "ready");
  const gaps = (await page.getAttribute("#contact-chart", "data-not-computed")).split(",").filter(Boolean).map(Number);
  assert.ok(gaps.some((f) => Math.abs(f - grid[5]) < 1e-9), `11.17 Hz is a gap: ${JSON.stringify(gaps)}`);
  for (const f of gaps) assert.ok(grid.some((g) => Math.abs(g - f) < 1e-9), `${f} Hz is a frequency of the search`);
  const labels = JSON.parse(await page.getAttribute("#contact-chart", "data-labels")).map((l) => l.text);
  assert.ok(labels.some((t) => new RegExp(`not computed at ${gaps.length} of 30 frequencies`).test(t)), JSON.stringify(labels));
  // At 11.2 Hz, next to the gap, #eta-max has no value and says why.
  assert.equal(await page.getAttribute("#eta-max", "data-how"), "not-computed");
  assert.equal(await page.getAttribute("#eta-max", "data-value"), "");
  // A change that keeps the curve (f) redraws the panel: it stays ready.
  await page.fill("#frequency-value", "5");
  await page.press("#frequency-value", "Enter");
  await page.waitForFunction(() => document.getElementById("eta-max").dataset.how !== "not-computed", null, { timeout: 10000 });
  assert.equal(await contactState(page), "ready");
  await page.locator("#contact-chart").screenshot({ path: join(artifacts, "contact-gaps.png") });
  await finish(ctx);
});
