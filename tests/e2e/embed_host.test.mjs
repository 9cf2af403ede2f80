// End-to-end tests of embedding on a real host page on a second loopback origin: the host
// API (`bristlebot:set`, `bristlebot:get`; the events `bristlebot:ready`, `bristlebot:state`,
// `bristlebot:error`), the height protocol in both modes (the frame grows to the content
// with embed-host.js; `fit=frame` fits a fixed frame and posts no height) without feedback,
// the `origin=` restriction, and the layout options' mistakes named.
import { test } from "node:test";
import assert from "node:assert/strict";
import { nativePoint, openPage, serve, useBrowser } from "./harness.mjs";

const env = useBrowser();

/**
 * A host page on its own origin with one explorer frame of `query`, recording every
 * message; with `script` false the host loads no embed-host.js (no host asks to grow).
 */
async function host(query, { width = 640, height = 900, script = true } = {}) {
  const server = await serve(undefined, {
    page: `<!doctype html><title>host</title>
<script>
  window.received = [];
  addEventListener("message", (e) => window.received.push({ origin: e.origin, data: e.data }));
  window.send = (m) => document.querySelector("iframe").contentWindow.postMessage(m, "*");
</script>
${script ? `<script src="${env.origin}/embed-host.js" defer></script>` : ""}
<iframe data-bristlebot src="${env.origin}/${query}" width="${width}" height="${height}" title="bristlebot explorer"></iframe>`,
  });
  const ctx = await openPage(env.browser, server.origin, { viewport: { width: width + 40, height: height + 40 } });
  await ctx.page.goto(server.origin + "/");
  await ctx.page.frameLocator("iframe").locator('#chart[data-state="ready"]').waitFor({ timeout: 30000 });
  const inner = ctx.page.frames().find((f) => f !== ctx.page.mainFrame());
  return { ...ctx, server, frame: ctx.page.frameLocator("iframe"), inner };
}

async function close(h, expected = /^$/) {
  // The host page loads embed-host.js and the frame from the explorer's origin, nothing else.
  assert.deepEqual(h.foreign.filter((u) => !u.startsWith(env.origin)), [], "requests to third origins");
  assert.deepEqual(h.problems.filter((p) => !expected.test(p)), [], "console or page errors");
  await h.context.close();
  h.server.close();
}

/** The messages of `type` received so far. */
const received = (page, type) => page.evaluate((type) => window.received.filter((m) => m.data && m.data.type === type), type);

/** The frame sizes the API and the layout are checked at (CSS px). */
const FRAMES = [[640, 900], [640, 480], [400, 600]];

test("the host drives the frame: ready, set, state, get, and errors naming key, value and range", async (t) => {
  for (const [width, height] of FRAMES) await t.test(`${width}x${height}`, () => drive(width, height));
});

/** The API test in one frame size. */
async function drive(width, height) {
  const h = await host("?embed=1&controls=k,alpha,f", { width, height });
  const { page } = h;
  await page.waitForFunction(() => window.received.some((m) => m.data.type === "bristlebot:ready"), null, { timeout: 10000 });
  const [ready] = await received(page, "bristlebot:ready");
  assert.equal(ready.origin, env.origin);
  await page.waitForFunction(() => window.received.some((m) => m.data.type === "bristlebot:state"));
  // set: a settled state follows with the new settings and the read-outs for them.
  await page.evaluate(() => window.send({ type: "bristlebot:set", settings: { k: 5, f: 12 } }));
  await page.waitForFunction(() => window.received.some((m) => m.data.type === "bristlebot:state" && m.data.settings.k === 5 && m.data.settings.f === 12 && m.data.chart === "ready"), null, { timeout: 30000 });
  const states = await received(page, "bristlebot:state");
  const s = states[states.length - 1].data;
  const cli = nativePoint(["--stiffness-mnm", "5", "--freq-hz", "12", "--eta", "0.1"]);
  assert.ok(Math.abs(s.f_inv_hz - cli.f_inv_hz) < 1e-9 * cli.f_inv_hz, `${s.f_inv_hz} vs ${cli.f_inv_hz}`);
  assert.ok(Math.abs(s.f_inv_loaded_hz - cli.f_inv_loaded_hz) < 1e-9 * cli.f_inv_loaded_hz);
  assert.ok(["forward", "backward"].includes(s.direction), s.direction);
  assert.equal(await h.frame.locator("#stiffness-value").inputValue(), "5");
  // get: the same state again, on demand.
  const before = (await received(page, "bristlebot:state")).length;
  await page.evaluate(() => window.send({ type: "bristlebot:get" }));
  await page.waitForFunction((n) => window.received.filter((m) => m.data.type === "bristlebot:state").length > n, before);
  // Refused settings are named, with the value and the valid range; the others apply.
  await page.evaluate(() => window.send({ type: "bristlebot:set", settings: { k: "abc", alpha: 500, M: 12 } }));
  await page.waitForFunction(() => window.received.some((m) => m.data.type === "bristlebot:error"), null, { timeout: 10000 });
  const [error] = await received(page, "bristlebot:error");
  const byKey = Object.fromEntries(error.data.errors.map((e) => [e.key, e]));
  assert.match(byKey.k.error, /k = 'abc' is not a number/);
  assert.equal(byKey.alpha.value, 500);
  assert.match(byKey.alpha.error, /500.*allowed 0\.5 to 89/);
  assert.equal(byKey.M, undefined);
  await page.waitForFunction(() => window.received.some((m) => m.data.type === "bristlebot:state" && m.data.settings.M === 12));
  await page.evaluate(() => window.send({ type: "bristlebot:set", settings: [1, 2] }));
  await page.waitForFunction(() => window.received.filter((m) => m.data.type === "bristlebot:error").length === 2);
  await close(h);
}

test("the frame grows to the content and stays there; with fit=frame it fits the frame and posts no height", async () => {
  const h = await host("?embed=1&controls=k,alpha,f", { width: 640, height: 900 });
  const { page } = h;
  await page.waitForFunction(() => window.received.some((m) => m.data.type === "bristlebot:height"));
  await page.waitForTimeout(3000);
  const heights = (await received(page, "bristlebot:height")).map((m) => m.data.height);
  const frameHeight = await page.$eval("iframe", (f) => f.clientHeight);
  const last = heights[heights.length - 1];
  // The host script sized the frame to the content, and the content did not shrink after.
  assert.ok(Math.abs(frameHeight - last) <= 1, `frame ${frameHeight}, content ${last}`);
  assert.ok(heights.length <= 4, `a few height messages, not a stream: ${heights}`);
  assert.ok(Math.min(...heights.slice(1)) >= heights[heights.length - 1] - 1, `heights ${heights}`);
  const chart = await h.frame.locator("#chart").evaluate((c) => c.getBoundingClientRect().height);
  assert.ok(chart >= 190, `the chart follows the width (0.31 of it), not the frame: ${chart}`);
  await close(h);
  const fit = await host("?embed=1&fit=frame&controls=k,alpha,f", { width: 640, height: 480 });
  await fit.page.waitForTimeout(2500);
  assert.deepEqual(await received(fit.page, "bristlebot:height"), [], "no height messages with fit=frame");
  const inFrame = await fit.frame.locator("body").evaluate((b) => [b.getBoundingClientRect().height, innerHeight]);
  assert.ok(inFrame[0] <= inFrame[1] + 1, `the content fits the 480 px frame: ${inFrame}`);
  await close(fit);
});

test("with origin= the frame obeys and tells only that origin", async () => {
  const h = await host("?embed=1&origin=http://127.0.0.1:9");
  const { page } = h;
  await page.evaluate(() => window.send({ type: "bristlebot:set", settings: { k: 7 } }));
  await page.waitForTimeout(1500);
  assert.deepEqual(await page.evaluate(() => window.received), [], "nothing is posted to another origin");
  assert.notEqual(await h.frame.locator("#stiffness-value").inputValue(), "7", "a command from another origin is not obeyed");
  // The browser itself refuses the frame's messages to the wrong origin, and says so.
  await close(h, /target origin provided \('http:\/\/127\.0\.0\.1:9'\) does not match/);
});

test("layout mistakes are named and never hide every slider", async () => {
  const ctx = await env.open("?embed=1&controls=k,foo,f&theme=blue");
  const text = await ctx.page.textContent("#messages");
  assert.match(text, /controls: 'foo' is not a control/);
  assert.match(text, /theme = 'blue' is not 'light' or 'dark'/);
  await ctx.context.close();
  const none = await env.open("?controls=foo");
  assert.match(await none.page.textContent("#messages"), /controls = 'foo' names no control; showing every slider/);
  assert.ok(await none.page.isVisible('.control[data-key="k"]'), "the sliders stay");
  await none.context.close();
});

/** Smallest plot height of the embed's chart where the frame allows (www/js/embed.js, EMBED_PLOT_MIN). */
const PLOT_MIN_PX = 120;
/** Smallest text height taken as readable on the bot's canvas (CSS px, as the chart's text tests). */
const READABLE_TEXT_PX = 12;

/** Wait until the frame's chart and bot keep their heights for 600 ms (the layout settled). */
async function settled(inner) {
  await inner.waitForFunction(() => {
    const now = ["chart", "bot"].map((id) => document.getElementById(id).clientHeight).join("x");
    const w = /** @type {any} */ (window);
    if (w.lastSizes !== now) {
      w.lastSizes = now;
      w.sizesSince = performance.now();
      return false;
    }
    return performance.now() - w.sizesSince > 600;
  }, null, { timeout: 15000, polling: 100 });
}

/** What the usability checks read in the frame. */
function layoutFacts() {
  const chart = document.getElementById("chart");
  const bot = document.getElementById("bot");
  const g = JSON.parse(window.bristlebotDebug.explorer().plotGeometry());
  const shown = (e) => e.offsetParent !== null && getComputedStyle(e).visibility !== "hidden";
  const cut = [...document.querySelectorAll(".control > label, .unit, #open-full, h1, .embed-actions button")]
    .filter((e) => shown(e) && e.scrollWidth > e.clientWidth + 1)
    .map((e) => e.innerText.trim());
  return {
    plot: (g.y_px[1] - g.y_px[0]) / devicePixelRatio,
    chart: { w: chart.clientWidth, h: chart.clientHeight, labels: JSON.parse(chart.dataset.labels) },
    bot: { w: bot.clientWidth, h: bot.clientHeight, labels: JSON.parse(bot.dataset.labels), bodies: JSON.parse(bot.dataset.bodies ?? "[]") },
    cut,
    shortened: [...document.querySelectorAll(".control > label.short")].filter(shown).map((e) => e.innerText.trim()),
    scroll: document.documentElement.scrollHeight,
    inner: innerHeight,
  };
}

const overlaps = (a, b) => a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;

/** The usability checks of one frame: plot, whole labels, the bot drawn clear of readable text. */
function assertUsable(f, where, { fits }) {
  assert.ok(f.plot >= PLOT_MIN_PX, `${where}: the plot is ${f.plot} px high`);
  assert.deepEqual(f.cut, [], `${where}: labels cut`);
  for (const l of f.chart.labels) {
    assert.ok(l.x >= -0.5 && l.y >= -0.5 && l.x + l.w <= f.chart.w + 0.5 && l.y + l.h <= f.chart.h + 0.5, `${where}: chart text ${JSON.stringify(l)} leaves the ${f.chart.w}x${f.chart.h} canvas`);
  }
  const [body] = f.bot.bodies;
  assert.ok(body, `${where}: no body drawn`);
  assert.ok(body.h >= 6 && body.w >= 10, `${where}: the body is ${body.w}x${body.h} px`);
  assert.ok(body.y >= 0 && body.y + body.h <= f.bot.h, `${where}: the body ${JSON.stringify(body)} leaves the ${f.bot.h} px canvas`);
  const over = f.bot.labels.filter((l) => overlaps(l, body)).map((l) => l.text);
  assert.deepEqual(over, [], `${where}: text over the body`);
  const above = f.bot.labels.filter((l) => l.y + l.h <= body.y);
  const rows = new Set(above.map((l) => Math.round(l.y)));
  assert.ok(rows.size <= 2, `${where}: the status and lane lines take ${rows.size} rows: ${above.map((l) => l.text).join(" ")}`);
  for (const l of f.bot.labels) assert.ok(l.h >= READABLE_TEXT_PX, `${where}: ${l.text} is ${l.h} px high`);
  if (fits) assert.ok(f.scroll <= f.inner + 1, `${where}: the content (${f.scroll} px) fits the ${f.inner} px frame`);
}

test("small frames are usable: the plot at least 120 px, labels whole, the bot drawn clear of readable text", async (t) => {
  for (const [width, height] of FRAMES.slice(1)) {
    for (const mode of ["fit=frame", "no host script", "grow"]) {
      await t.test(`${width}x${height}, ${mode}`, async () => {
        const query = `?embed=1&debug=1${mode === "fit=frame" ? "&fit=frame" : ""}`;
        const h = await host(query, { width, height, script: mode === "grow" });
        await settled(h.inner);
        const where = `${width}x${height} ${mode}`;
        assertUsable(await h.inner.evaluate(layoutFacts), where, { fits: mode !== "grow" });
        if (mode === "grow") {
          const frameHeight = await h.page.$eval("iframe", (f) => f.clientHeight);
          const content = await h.inner.evaluate(() => Math.ceil(document.body.getBoundingClientRect().height));
          assert.ok(Math.abs(frameHeight - content) <= 1, `${where}: frame ${frameHeight}, content ${content}`);
        }
        await close(h);
      });
    }
  }
});

test("in a narrow frame with many sliders labels are shortened, not cut, and the chart still drawn", async () => {
  const h = await host("?embed=1&debug=1&fit=frame&controls=k,alpha,f,eta,M,L,mu", { width: 340, height: 600, script: false });
  await settled(h.inner);
  const f = await h.inner.evaluate(layoutFacts);
  assert.deepEqual(f.cut, [], "labels cut");
  assert.ok(f.shortened.length > 0, "some labels are in their short wording");
  for (const label of f.shortened) assert.doesNotMatch(label, /^(Bristle|Shaker|Body) /, label);
  // Too low for the plot's minimum, the chart keeps a readable plot (the content scrolls).
  assert.ok(f.plot >= 60, `the plot is ${f.plot} px high`);
  assert.equal(await h.frame.locator("#chart").getAttribute("data-state"), "ready");
  assert.equal(await h.frame.locator("#error-banner").isVisible(), false, "no error banner");
  await close(h);
});
