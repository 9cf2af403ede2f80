// End to end: the page built into www/ loads the wasm solver in headless Chromium and
// shows the same inversion frequencies as the native CLI.
import { test } from "node:test";
import assert from "node:assert/strict";
import { join } from "node:path";
import { useBrowser, openPage, nativePoint, relClose, artifacts } from "./harness.mjs";

const env = useBrowser();

test("the page shows f_inv and f_inv_loaded computed by the wasm solver", async () => {
  const { page, problems, foreign, context } = await openPage(env.browser, env.origin);
  await page.goto(env.origin + "/");
  await page.waitForSelector("#f-inv[data-value]", { timeout: 15000 });
  const fInv = Number(await page.getAttribute("#f-inv", "data-value"));
  const fInvLoaded = Number(await page.getAttribute("#f-inv-loaded", "data-value"));
  const native = nativePoint(["--eta", "0.1"]);
  // Same Rust code compiled twice; the closed forms agree to rounding.
  assert.ok(relClose(fInv, native.f_inv_hz, 1e-12), `${fInv} vs ${native.f_inv_hz}`);
  assert.ok(relClose(fInvLoaded, native.f_inv_loaded_hz, 1e-12), `${fInvLoaded} vs ${native.f_inv_loaded_hz}`);
  assert.match(await page.textContent("#f-inv"), /14\.06 Hz/);
  await page.screenshot({ path: join(artifacts, "pipeline.png"), fullPage: true });
  assert.deepEqual(problems, [], "console or page errors");
  assert.deepEqual(foreign, [], "requests to other origins");
  await context.close();
});

/**
 * Before the page's scripts: record every Web Worker made (its script, when, and the chart's
 * `data-state` then), and at the moment `#chart` first turns "ready" what the secondary
 * panels say (`window.__firstReady`).
 */
function recordWorkers() {
  const Original = window.Worker;
  window.__workers = [];
  window.Worker = class extends Original {
    constructor(...args) {
      super(...args);
      window.__workers.push({ script: String(args[0]).split("/").pop(), at: performance.now() });
    }
  };
  window.__firstReady = null;
  const text = (id) => document.getElementById(id)?.textContent ?? null;
  new MutationObserver(() => {
    if (window.__firstReady !== null || document.getElementById("chart")?.dataset.state !== "ready") return;
    window.__firstReady = {
      at: performance.now(),
      workers: window.__workers.map((w) => w.script),
      contactState: document.getElementById("contact-chart").dataset.state,
      contactStatus: text("contact-status"),
      mapStatus: text("map-status"),
      pins: [...document.querySelectorAll("#pins li .pin-label")].map((l) => l.textContent),
    };
  }).observe(document, { subtree: true, attributes: true, attributeFilter: ["data-state"] });
}

test("nothing computes beside the first full chart; the contact curve, map and pins wait, then complete", async () => {
  const { page, problems, foreign, context } = await openPage(env.browser, env.origin);
  await context.addInitScript(recordWorkers);
  // A link that names a map and a pinned design: both used to start at load.
  await page.goto(env.origin + "/?mapx=f&mapy=alpha&pin=eta:0.2");
  await page.waitForFunction(() => window.__firstReady !== null, null, { timeout: 30000 });
  const first = await page.evaluate(() => window.__firstReady);
  // Only the sweep pool's workers ran during the first chart.
  assert.ok(first.workers.length >= 1, JSON.stringify(first));
  assert.deepEqual([...new Set(first.workers)], ["sweep-worker.js"], JSON.stringify(first));
  // The secondary panels said that they wait for it.
  assert.equal(first.contactState, "computing");
  assert.match(first.contactStatus, /waits for the main curve/);
  assert.match(first.mapStatus, /waits for the main curve/);
  assert.equal(first.pins.length, 1);
  assert.match(first.pins[0], /waits for the main curve/);
  // After it, each completes.
  await page.waitForSelector('#contact-chart[data-state="ready"]', { timeout: 60000 });
  assert.equal(await page.textContent("#contact-status"), "ready");
  await page.waitForSelector('#map[data-state="ready"]', { timeout: 60000 });
  await page.waitForFunction(() => [...document.querySelectorAll("#pins li")].every((li) => li.dataset.state === "ready"), null, { timeout: 60000 });
  assert.doesNotMatch(await page.textContent("#pins"), /waits|computing/);
  const workers = await page.evaluate(() => window.__workers);
  for (const script of ["contact-worker.js", "map-worker.js", "design-worker.js"]) {
    const started = workers.filter((w) => w.script === script);
    assert.ok(started.length >= 1, `${script} started`);
    for (const w of started) assert.ok(w.at > first.at, `${script} at ${w.at} ms, the first chart at ${first.at} ms`);
  }
  assert.deepEqual(problems, [], "console or page errors");
  assert.deepEqual(foreign, [], "requests to other origins");
  await context.close();
});
