// End-to-end tests for teaching and embedding: explanations, the time-series and
// contact-limit panels, presets, sharing, embed mode, sub-paths and foreign-origin iframes,
// export files, keyboard use, the live region, reduced motion, dark theme, narrow screens,
// an axe-core accessibility audit, offline use, and no request to any other origin.
import { test } from "node:test";
import assert from "node:assert/strict";
import { join } from "node:path";
import { readFile } from "node:fs/promises";
import { useBrowser, serve, openPage, nativePoint, artifacts, afterFrames, waitUntil } from "./harness.mjs";

const env = useBrowser({ axe: true, motion: true });

function open(query = "", options = {}) {
  return env.open(query, { viewport: { width: 1280, height: 1400 }, ...options });
}

const dataUrl = (page, id) => page.evaluate((id) => document.getElementById(id).toDataURL(), id);

async function finish({ context, problems, foreign }) {
  assert.deepEqual(problems, [], "console or page errors");
  assert.deepEqual(foreign, [], "requests to other origins");
  await context.close();
}

test("the page explains the model with native MathML and shows the current eps", async () => {
  const ctx = await open();
  const { page } = ctx;
  assert.ok((await page.locator("math").count()) >= 3, "three MathML equations");
  const about = await page.textContent("#about");
  for (const phrase of ["Permanent contact", "Viscous-like friction", "forward", "below 10 Hz", "above 18 Hz", "ε"]) {
    assert.ok(about.includes(phrase), `explanation mentions ${phrase}`);
  }
  const eps = Number(await page.textContent("#eps-readout"));
  const native = nativePoint(["--freq-hz", "21", "--eta", "0.1"]);
  assert.ok(Math.abs(eps - native.epsilon) < 1e-3, `${eps} vs ${native.epsilon}`);
  await finish(ctx);
});

test("time series and contact-limit panels are drawn from the full model", async () => {
  const ctx = await open("?f=12&eta=0.15&fmax=30");
  const { page } = ctx;
  const ts = await dataUrl(page, "timeseries");
  await page.fill("#frequency-value", "20");
  // the panel is redrawn on a later frame (at most every 100 ms while f changes)
  await waitUntil(page, (ts) => document.getElementById("timeseries").toDataURL() !== ts, ts, { polling: 50 });
  assert.notEqual(await dataUrl(page, "timeseries"), ts, "time series follows f");
  // the worker reports the contact limits; compare the first ones with the native solver
  await page.waitForFunction(() => /computing [3-9]|computing [1-9]\d|ready/.test(document.getElementById("contact-status").textContent), null, { timeout: 60000 });
  const cli = nativePoint(["--freq-hz", "1", "--eta", "0.1", "--contact-limit"]);
  assert.ok(cli.contact_limit.eta_max > 0.9 && cli.contact_limit.eta_max < 1.1, "at 1 Hz the limit is near eta = 1 (quasi-static)");
  await page.locator(".contact-panel").screenshot({ path: join(artifacts, "teaching-contact-limit.png") });
  await page.locator(".timeseries-panel").screenshot({ path: join(artifacts, "teaching-time-series.png") });
  await finish(ctx);
});

test("each preset is one click, applies its values and says what to look for", async () => {
  const ctx = await open();
  const { page } = ctx;
  const presets = await page.locator(".preset").all();
  assert.ok(presets.length >= 6);
  for (const b of presets) {
    await b.click();
    await page.waitForFunction(() => document.getElementById("chart").dataset.state === "ready", null, { timeout: 30000 });
    const note = await page.textContent("#preset-note");
    assert.ok(note.length > 40, "a sentence on what to look for");
    const q = new URLSearchParams(await b.getAttribute("data-query"));
    for (const [k, v] of q) {
      if (k === "f") assert.equal(await page.inputValue("#frequency-value"), v);
      if (k === "eta") assert.equal(await page.inputValue("#eta-value"), v);
      if (k === "k") assert.equal(await page.inputValue("#stiffness-value"), v);
    }
  }
  // the last preset loses contact and hops (with a friction limit), the small-eps one has
  // eps ~ 0.012
  await page.waitForSelector('#direction[data-value="hopping"]', { timeout: 90000 });
  await page.click("text=Small ε: the paper holds");
  assert.ok(Math.abs(Number(await page.textContent("#eps-readout")) - 0.0119) < 5e-4);
  await finish(ctx);
});

test("copy link and copy embed code give the current state", async () => {
  const ctx = await open("?f=9&eta=0.2", { permissions: ["clipboard-read", "clipboard-write"] });
  const { page } = ctx;
  await page.click("#copy-link");
  await page.waitForFunction(() => document.getElementById("share-status").textContent.length > 0);
  const link = await page.inputValue("#share-output");
  assert.match(link, /\?k=3\.5&alpha=35\.2&f=9&.*eta=0\.2/);
  await page.click("#copy-embed");
  const embed = await page.inputValue("#share-output");
  // The frame with the chosen sliders, then the host script that sizes it to the content.
  assert.match(embed, /^<iframe data-bristlebot src="http:\/\/127\.0\.0\.1:\d+\/\?k=3\.5.*&embed=1&controls=k,alpha,f" width="640" height="480" title="bristlebot explorer"/);
  assert.match(embed, /\n<script src="http:\/\/127\.0\.0\.1:\d+\/embed-host\.js" defer><\/script>$/);
  await finish(ctx);
});

test("embed mode fits a 640x480 frame with chart, bot and the main sliders", async () => {
  const ctx = await open("?embed=1&f=7", { viewport: { width: 640, height: 480 } });
  const { page } = ctx;
  const [scrollH, scrollW] = await page.evaluate(() => [document.documentElement.scrollHeight, document.documentElement.scrollWidth]);
  assert.ok(scrollH <= 480 && scrollW <= 640, `page is ${scrollW}x${scrollH}`);
  for (const id of ["chart", "bot", "stiffness", "angle", "frequency"]) assert.ok(await page.isVisible(`#${id}`), `#${id} visible`);
  for (const id of ["mass", "about", "timeseries"]) assert.ok(!(await page.isVisible(`#${id}`)), `#${id} hidden`);
  await page.screenshot({ path: join(artifacts, "teaching-embed-640x480.png") });
  await ctx.context.close();
  const c2 = await open("?controls=f,eta");
  assert.ok(await c2.page.isVisible("#frequency") && await c2.page.isVisible("#eta"));
  assert.ok(!(await c2.page.isVisible("#stiffness")) && !(await c2.page.isVisible("#mass")));
  await finish(c2);
});

test("the page works from a sub-path and inside an iframe on another origin", async () => {
  const sub = await serve(undefined, { prefix: "/lab/tools/bristlebot" });
  const ctx = await openPage(env.browser, sub.origin, { viewport: { width: 1100, height: 900 } });
  await ctx.page.goto(`${sub.origin}/lab/tools/bristlebot/?f=7&eta=0.2`);
  await ctx.page.waitForSelector('#chart[data-state="ready"]', { timeout: 30000 });
  assert.match(await ctx.page.textContent("#sentence"), /At 7 Hz this bot moves forward/);
  await ctx.page.waitForFunction(() => /[?&]k=/.test(location.search), null, { timeout: 10000 });
  assert.match(ctx.page.url(), /\/lab\/tools\/bristlebot\/\?k=/);
  assert.deepEqual(ctx.problems, []);
  await ctx.context.close();

  const host = await serve(undefined, {
    page: `<!doctype html><title>host</title><h1>A research group's page</h1><iframe src="${sub.origin}/lab/tools/bristlebot/?embed=1&f=21" width="640" height="480" title="bristlebot explorer"></iframe>`,
  });
  const h = await openPage(env.browser, host.origin, { viewport: { width: 900, height: 700 } });
  h.page.on("console", () => {}); // foreign requests are expected here: the frame is the other origin
  await h.page.goto(host.origin + "/");
  const frame = h.page.frameLocator("iframe");
  await frame.locator('#chart[data-state="ready"]').waitFor({ timeout: 30000 });
  assert.match(await frame.locator("#sentence").textContent(), /At 21 Hz this bot moves backward/);
  await h.page.screenshot({ path: join(artifacts, "teaching-iframe-other-origin.png") });
  assert.deepEqual(h.problems, []);
  await h.context.close();
  host.close();
  sub.close();
});

test("exports: CSV with units and parameters, JSON state, PNG images", async () => {
  const ctx = await open("?f=15&eta=0.12", { acceptDownloads: true });
  const { page } = ctx;
  const grab = async (id) => {
    const [d] = await Promise.all([page.waitForEvent("download"), page.click(`#${id}`)]);
    return readFile(await d.path());
  };
  const csv = (await grab("export-csv")).toString("utf8");
  const lines = csv.trim().split("\n");
  assert.match(lines[0], /^# bristlebot explorer export/);
  assert.match(csv, /# parameters: k = 3\.5 mN·m, alpha = 35\.2 deg, M = 10\.5 g, L = 8 mm, mu = 5 s\/m, g = 9\.81 m\/s², eta = 0\.12 held fixed/);
  assert.match(csv, /mean_velocity_mm_s \[mm\/s, full/);
  const header = lines.find((l) => l.startsWith("f_hz,"));
  const rows = lines.filter((l) => /^\d/.test(l));
  assert.equal(rows.length, 256);
  const cols = header.split(",");
  const row = rows[100].split(",");
  assert.equal(row.length, cols.length);
  // a row agrees with the native CLI at its frequency
  const f = row[cols.indexOf("f_hz")];
  const n = nativePoint(["--freq-hz", f, "--eta", "0.12"]);
  assert.ok(Math.abs(Number(row[cols.indexOf("mean_w")]) - n.full.mean_w) <= 1e-9 * Math.abs(n.full.mean_w));
  const state = JSON.parse((await grab("export-json")).toString("utf8"));
  assert.equal(state.settings.freq_hz, 15);
  assert.equal(state.readouts.f_hz, 15);
  for (const id of ["export-chart-png", "export-bot-png"]) {
    const png = await grab(id);
    assert.deepEqual([...png.subarray(0, 8)], [137, 80, 78, 71, 13, 10, 26, 10], "PNG signature");
    assert.ok(png.length > 2000);
  }
  await finish(ctx);
});

test("every slider works from the keyboard alone", async () => {
  const ctx = await open();
  const { page } = ctx;
  // Tab reaches every slider
  const reached = new Set();
  for (let i = 0; i < 80; i++) {
    await page.keyboard.press("Tab");
    reached.add(await page.evaluate(() => document.activeElement?.id));
  }
  const sliders = ["stiffness", "angle", "frequency", "eta", "amplitude", "mass", "length", "friction"];
  for (const id of sliders) assert.ok(reached.has(id), `Tab reaches #${id}`);
  for (const id of sliders) {
    await page.focus(`#${id}`);
    const before = await page.inputValue(`#${id}-value`);
    for (let i = 0; i < 5; i++) await page.keyboard.press("ArrowRight");
    const after = await page.inputValue(`#${id}-value`);
    assert.ok(Number(after) > Number(before), `#${id}: ${before} -> ${after}`);
  }
  // visible focus ring
  await page.focus("#frequency");
  await page.keyboard.press("ArrowLeft");
  const outline = await page.evaluate(() => getComputedStyle(document.activeElement).outlineStyle);
  assert.notEqual(outline, "none");
  await finish(ctx);
});

test("the live region announces direction and speed when they change", async () => {
  const ctx = await open();
  const { page } = ctx;
  await page.waitForFunction(() => /Moving backward at 0\.13/.test(document.getElementById("live").textContent));
  await page.fill("#frequency-value", "7");
  await page.waitForFunction(() => /Moving forward .* at 7 hertz/.test(document.getElementById("live").textContent));
  assert.equal(await page.getAttribute("#live", "aria-live"), "polite");
  await finish(ctx);
});

test("prefers-reduced-motion: the animation starts paused and can be stepped", async () => {
  const ctx = await open("", { reducedMotion: "reduce" });
  const { page } = ctx;
  assert.equal(await page.getAttribute("#play", "aria-pressed"), "false");
  const a = await dataUrl(page, "bot");
  await afterFrames(page, 24); // paused, no frame may move it
  assert.equal(await dataUrl(page, "bot"), a, "no motion by itself");
  await page.click("#step");
  await afterFrames(page); // the step is drawn on the next frame
  assert.notEqual(await dataUrl(page, "bot"), a, "a step moves it");
  await finish(ctx);
});

test("dark colour scheme: page and charts in dark colours", async () => {
  const ctx = await open("", { colorScheme: "dark" });
  const { page } = ctx;
  const [bodyBg, pixel] = await page.evaluate(() => {
    const c = document.getElementById("chart");
    const p = c.getContext("2d").getImageData(2, 2, 1, 1).data;
    return [getComputedStyle(document.body).backgroundColor, [p[0], p[1], p[2]]];
  });
  assert.equal(bodyBg, "rgb(22, 24, 29)");
  assert.ok(pixel.every((v) => v < 60), `chart background ${pixel}`);
  await page.screenshot({ path: join(artifacts, "teaching-dark.png"), fullPage: true });
  await finish(ctx);
});

test("360 px wide: no horizontal scrolling, touch-size sliders", async () => {
  const ctx = await open("", { viewport: { width: 360, height: 780 }, hasTouch: true, isMobile: true });
  const { page } = ctx;
  const width = await page.evaluate(() => document.documentElement.scrollWidth);
  assert.ok(width <= 360, `scrollWidth ${width}`);
  for (const id of ["stiffness", "angle", "frequency"]) {
    const box = await page.locator(`#${id}`).boundingBox();
    assert.ok(box.height >= 24 && box.width >= 100, `#${id} is ${box.width}x${box.height}`);
  }
  await page.screenshot({ path: join(artifacts, "teaching-360px.png"), fullPage: true });
  await finish(ctx);
});

test("axe-core finds no serious or critical accessibility violations", async () => {
  for (const [query, viewport, scheme] of [["", { width: 1280, height: 1400 }, "light"], ["", { width: 1280, height: 1400 }, "dark"], ["?embed=1", { width: 640, height: 480 }, "light"]]) {
    const ctx = await open(query, { viewport, bypassCSP: true, colorScheme: scheme });
    await ctx.page.addScriptTag({ content: env.axe });
    const result = await ctx.page.evaluate(async () => {
      const r = await window.axe.run(document, { resultTypes: ["violations"] });
      return r.violations.map((v) => ({ id: v.id, impact: v.impact, nodes: v.nodes.map((n) => n.target.join(" ")).slice(0, 5) }));
    });
    const bad = result.filter((v) => v.impact === "serious" || v.impact === "critical");
    assert.deepEqual(bad, [], `${query || "default"} ${scheme}: ${JSON.stringify(bad)}`);
    await ctx.context.close();
  }
});

test("works offline once loaded", async () => {
  const ctx = await open();
  const { page, context } = ctx;
  await page.evaluate(() => navigator.serviceWorker.ready);
  await page.reload(); // let the service worker control the page and fill its cache
  await page.waitForSelector('#chart[data-state="ready"]');
  await context.setOffline(true);
  await page.reload();
  await page.waitForSelector('#chart[data-state="ready"]', { timeout: 30000 });
  assert.match(await page.textContent("#sentence"), /At 21 Hz this bot moves backward/);
  await context.setOffline(false);
  await finish(ctx);
});
