// The smoke suite: the same steps in Chromium, Firefox and WebKit (tests/smoke/engines.mjs
// drives each): the page loads without error, the chart gets ready, a slider input redraws
// it, the bot travels the way #direction says, the map and the contact-limit panel get
// ready, every export builds its file, the embed is usable at 640x480, presentation mode
// comes and goes; one screenshot per engine in tests/e2e/artifacts/smoke-<engine>.png.
//
// Errors, downloads and failed requests are recorded in the page by a classic script the
// server puts first in the page (the drivers differ in what they can catch): downloads are
// taken where the page hands the file to the browser (an <a download> clicked with a blob
// URL), so the test sees each file's name, type and size in every engine.
//
// `SMOKE_ENGINES=firefox node --test tests/smoke/` runs one engine alone.
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { join } from "node:path";
import { artifacts, serve } from "../e2e/harness.mjs";
import { ENGINES, launchEngine } from "./engines.mjs";

/** The recorder the server loads first in every page (before the page's own modules). */
const RECORDER = `"use strict";
window.__smoke = { errors: [], downloads: [] };
if (location.hash === "#smoke-no-workers") {
  window.Worker = function () { throw new Error("workers blocked by the test"); };
}
addEventListener("error", (e) => window.__smoke.errors.push("error: " + (e.message || (e.target && (e.target.src || e.target.href)) || e.type)), true);
addEventListener("unhandledrejection", (e) => window.__smoke.errors.push("unhandled rejection: " + String(e.reason && e.reason.stack || e.reason)));
for (const level of ["error", "warn"]) {
  const original = console[level];
  console[level] = (...args) => { window.__smoke.errors.push("console." + level + ": " + args.map(String).join(" ")); original.apply(console, args); };
}
const blobs = new Map();
const createObjectURL = URL.createObjectURL;
URL.createObjectURL = (blob) => { const url = createObjectURL.call(URL, blob); blobs.set(url, blob); return url; };
const click = HTMLAnchorElement.prototype.click;
HTMLAnchorElement.prototype.click = function () {
  if (!this.download) return click.call(this);
  const blob = blobs.get(this.href);
  window.__smoke.downloads.push({ name: this.download, type: blob ? blob.type : "", size: blob ? blob.size : -1 });
};
`;

/** How long the full-model chart, the map and the panels may take in any engine (ms). */
const READY_MS = 90000;

const chosen = (process.env.SMOKE_ENGINES ?? ENGINES.join(",")).split(",").map((s) => s.trim()).filter(Boolean);
let server;
/** The same site with every worker script answered 404. */
let noWorkerScripts;
before(async () => {
  const recorder = { extra: { "/__smoke.js": RECORDER }, headScript: "/__smoke.js" };
  server = await serve(undefined, recorder);
  noWorkerScripts = await serve(undefined, { ...recorder, missing: /-worker\.js$/ });
});
after(() => {
  server?.close();
  noWorkerScripts?.close();
});

/** The errors the page recorded so far. */
const errorsOf = (page) => page.evaluate(() => window.__smoke.errors);

/** The most one engine's steps may take (ms): a driver that hangs fails the run, not stalls it. */
const ENGINE_MS = 300000;

for (const name of chosen) {
  test(`smoke in ${name}`, { timeout: ENGINE_MS }, async (t) => {
    const engine = await launchEngine(name);
    try {
      await smoke(t, engine);
    } finally {
      await engine.close();
    }
  });
}

/** The smoke steps in one engine. */
async function smoke(t, engine) {
  const page = await engine.open(`${server.origin}/?debug=1`, { width: 1280, height: 800 });
  await t.test("loads without error and the chart gets ready", async () => {
    await page.waitFor(() => document.getElementById("chart").dataset.state === "ready", null, READY_MS);
    assert.deepEqual(await errorsOf(page), []);
  });
  await t.test("a slider input redraws the chart to ready for the new value", async () => {
    const before = await page.evaluate(() => document.getElementById("f-inv").dataset.value);
    await page.evaluate(() => {
      const slider = /** @type {HTMLInputElement} */ (document.getElementById("stiffness"));
      slider.value = "5";
      slider.dispatchEvent(new Event("input", { bubbles: true }));
      slider.dispatchEvent(new Event("change", { bubbles: true }));
    });
    await page.waitFor(
      (was) => document.getElementById("chart").dataset.state === "ready" && document.getElementById("f-inv").dataset.value !== was && /** @type {HTMLInputElement} */ (document.getElementById("stiffness-value")).value === "5",
      before,
      READY_MS,
    );
  });
  await t.test("the bot travels the way #direction says", async () => {
    const start = await page.evaluate(() => [document.getElementById("direction").dataset.value, Number(document.getElementById("bot").dataset.travelPx)]);
    const sign = start[0] === "forward" ? 1 : -1;
    assert.ok(["forward", "backward"].includes(start[0]), String(start[0]));
    // About 35 CSS px a second is what the time-lapse aims at: 20 px within 10 s.
    await page.waitFor(([s, px0]) => s * (Number(document.getElementById("bot").dataset.travelPx) - px0) >= 20, [sign, start[1]], 10000);
  });
  await t.test("the map and the contact-limit panel get ready", async () => {
    // Each is computed once it scrolls into view.
    await page.evaluate(() => document.getElementById("contact-chart").scrollIntoView());
    await page.waitFor(() => document.getElementById("contact-chart").dataset.state === "ready", null, READY_MS);
    // What the map's canvas shows when it turns ready: the complete map, drawn.
    await page.evaluate(() => {
      const map = document.getElementById("map");
      window.__mapAtReady = null;
      new MutationObserver(() => {
        if (map.dataset.state === "ready" && window.__mapAtReady === null) {
          window.__mapAtReady = { progress: map.dataset.progress, labels: map.dataset.labels ?? "" };
        }
      }).observe(map, { attributes: true });
      map.scrollIntoView();
    });
    await page.waitFor(() => document.getElementById("map").dataset.state === "ready", null, READY_MS);
    const atReady = await page.evaluate(() => window.__mapAtReady);
    assert.equal(Number(atReady.progress), 1, "the progress drawn when ready");
    assert.doesNotMatch(atReady.labels, /computing/, "no 'computing' on the canvas when ready");
  });
  await t.test("every export builds its file", async () => {
    const exports = {
      "export-csv": /\.csv$/,
      "export-json": /\.json$/,
      "export-chart-png": /\.png$/,
      "export-chart-svg": /\.svg$/,
      "export-bot-png": /\.png$/,
      "export-bot-svg": /\.svg$/,
      "export-timeseries-csv": /\.csv$/,
      "export-contact-csv": /\.csv$/,
      "export-map-csv": /\.csv$/,
    };
    await page.waitFor(() => !(/** @type {HTMLButtonElement} */ (document.getElementById("export-csv")).disabled), null, READY_MS);
    for (const [id, name] of Object.entries(exports)) {
      const count = await page.evaluate(() => window.__smoke.downloads.length);
      await page.evaluate((id) => /** @type {HTMLButtonElement} */ (document.getElementById(id)).click(), id);
      const file = await page.waitFor((n) => window.__smoke.downloads[n] ?? null, count, 20000).catch(async (e) => {
        throw new Error(`${id} built no file (${e.message}); errors: ${JSON.stringify(await errorsOf(page))}`);
      });
      assert.match(file.name, name, `${id}: ${JSON.stringify(file)}`);
      assert.ok(file.size > 100, `${id}: ${JSON.stringify(file)}`);
    }
    assert.deepEqual(await errorsOf(page), []);
  });
  await t.test("presentation mode comes and goes", async () => {
    await page.evaluate(() => /** @type {HTMLButtonElement} */ (document.getElementById("present")).click());
    await page.waitFor(() => document.body.classList.contains("present"), null, 5000);
    // The canvases take their new sizes at the next frames.
    const [chartH, botH, windowH] = await page
      .waitFor(() => {
        const sizes = [document.getElementById("chart").clientHeight, document.getElementById("bot").clientHeight, innerHeight];
        return sizes[0] + sizes[1] >= 0.6 * sizes[2] ? sizes : null;
      }, null, 5000)
      .catch(async () => page.evaluate(() => [document.getElementById("chart").clientHeight, document.getElementById("bot").clientHeight, innerHeight]));
    assert.ok(chartH + botH >= 0.6 * windowH, `chart ${chartH} and bot ${botH} px in a ${windowH} px window`);
    const scroll = await page.evaluate(() => document.documentElement.scrollHeight);
    assert.ok(scroll <= windowH + 1, `the presentation (${scroll} px) fits the ${windowH} px window, keys included`);
    await page.screenshot(join(artifacts, `smoke-${engine.name}.png`));
    await page.evaluate(() => /** @type {HTMLButtonElement} */ (document.getElementById("present")).click());
    await page.waitFor(() => !document.body.classList.contains("present"), null, 5000);
    assert.deepEqual(await errorsOf(page), []);
  });
  await page.close();
  for (const [how, url] of [
    ["a Worker that throws", `${server.origin}/#smoke-no-workers`],
    ["worker scripts that answer 404", `${noWorkerScripts.origin}/`],
  ]) {
    await t.test(`without workers (${how}) the chart is computed and the map and contact limit say why not`, () => withoutWorkers(engine, url));
  }
  await t.test("the embed is usable at 640x480", async () => {
    const embed = await engine.open(`${server.origin}/?embed=1&debug=1`, { width: 640, height: 480 });
    await embed.waitFor(() => document.getElementById("chart").dataset.state === "ready", null, READY_MS);
    const [w, h] = await embed.size();
    assert.deepEqual([w, h], [640, 480], "the inner size");
    // The layout settles within a few frames; the plot keeps 120 px (www/js/embed.js).
    const facts = await embed.waitFor(() => {
      const g = JSON.parse(window.bristlebotDebug.explorer().plotGeometry());
      const plot = (g.y_px[1] - g.y_px[0]) / devicePixelRatio;
      const body = JSON.parse(document.getElementById("bot").dataset.bodies ?? "[]")[0];
      return plot >= 120 && body && body.h >= 6 ? { plot, body, scroll: document.documentElement.scrollHeight } : null;
    }, null, 10000);
    assert.ok(facts.scroll <= 481, `the content (${facts.scroll} px) fits the frame`);
    assert.deepEqual(await errorsOf(embed), []);
    await embed.close();
  });
}

/**
 * The page where no worker runs: the chart computed on the main thread; the map and the
 * contact-limit panel `unavailable` with a readable reason, not "computing" for ever; with
 * a Worker that throws, the full model's crossing and the sensitivities `unavailable` too.
 */
async function withoutWorkers(engine, url) {
  const page = await engine.open(url, { width: 1280, height: 800 });
  await page.waitFor(() => document.getElementById("chart").dataset.state === "ready", null, READY_MS);
  await page.evaluate(() => document.getElementById("contact-chart").scrollIntoView());
  await page.waitFor(() => document.getElementById("contact-chart").dataset.state === "unavailable", null, 20000);
  await page.evaluate(() => document.getElementById("map").scrollIntoView());
  await page.waitFor(() => document.getElementById("map").dataset.state === "unavailable", null, 20000);
  const [mapStatus, contactStatus, text] = await page.evaluate(() => [document.getElementById("map-status").textContent, document.getElementById("contact-status").textContent, document.body.innerText]);
  // The design tools that wait for the crossings say why they will not come, not "waiting".
  if (url.includes("#smoke-no-workers")) {
    await page.waitFor(() => document.getElementById("f-inv-full").dataset.state === "unavailable" && document.getElementById("sensitivities").dataset.state === "unavailable", null, 20000);
  }
  assert.match(mapStatus, /the map cannot be computed in this browser: \S/);
  assert.match(contactStatus, /(cannot be computed in this browser|the background computation failed): \S/);
  assert.doesNotMatch(text, /\[object /, "no '[object Event]' on the page");
  await page.close();
}
