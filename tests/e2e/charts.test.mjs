// End-to-end tests of the charts' text and of exports and embedding: on every preset and
// further parameter sets, at 1280x900, 1024x768, 390x844 and in the 640x480 embed, light and
// dark, the boxes each chart canvas reports in `data-labels` neither overlap nor leave the
// canvas nor are crossed by a marker line; tick labels are short; the exports hold the
// parameters and the PNGs are twice the on-screen pixels; the embed fits its frame with
// any four sliders, links to the full explorer and tells its parent its height; `theme`
// forces a colour scheme; `show` hides models.
import { test } from "node:test";
import assert from "node:assert/strict";
import { join } from "node:path";
import { readFile } from "node:fs/promises";
import { useBrowser, serve, openPage, artifacts, afterFrames, layoutSettled, urlWritten } from "./harness.mjs";
import { keepContactPassChart, contactPassChart } from "./contact-pass.mjs";

const env = useBrowser();

/** The presets' queries (read from the page) come first; these are the further sets. */
const FURTHER = [
  "f=21&eta=0.1&fmax=2000", // wide range: band labels and markers crowd
  "f=21&A=2", // fixed large amplitude: contact lost almost everywhere
  "mu=50&eta=0.7", // the force balance becomes singular at many frequencies
  "f=12&eta=0.9", // contact loss and a few not converged
  "k=12.88&alpha=61&f=21&eta=0.1", // after a drag: markers close together
  "f=75&eta=0.1", // the current f beyond fmax
  "f=21&eta=0.1&fmin=30&fmax=40", // the current f below fmin
  "units=w&k=40&f=50&eta=0.01&fmax=120", // tiny normalised values: a power of ten
  "f=21&A=0.05&fmax=2000&units=w",
];

const VIEWPORTS = [
  { name: "1280x900", viewport: { width: 1280, height: 900 } },
  { name: "1024x768", viewport: { width: 1024, height: 768 } },
  { name: "390x844", viewport: { width: 390, height: 844 }, isMobile: true, hasTouch: true, deviceScaleFactor: 3 },
  { name: "embed 640x480", viewport: { width: 640, height: 480 }, embed: true },
];

/** Every problem with the text boxes of the canvases `ids` on `page`. */
function labelProblems(page, ids = ["chart", "contact-chart", "timeseries"]) {
  return page.evaluate((ids) => {
    const problems = [];
    for (const id of ids) {
      const c = document.getElementById(id);
      if (!c || c.offsetParent === null) continue;
      const labels = JSON.parse(c.dataset.labels ?? "null");
      if (!Array.isArray(labels) || labels.length === 0) {
        problems.push(`#${id}: no data-labels`);
        continue;
      }
      const lines = JSON.parse(c.dataset.markerLines ?? "[]");
      const [w, h] = [c.clientWidth, c.clientHeight];
      const hit = (a, b) => a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
      labels.forEach((a, i) => {
        if (a.x < -0.5 || a.y < -0.5 || a.x + a.w > w + 0.5 || a.y + a.h > h + 0.5) problems.push(`#${id}: "${a.text}" leaves the ${w}x${h} canvas`);
        if (a.h < 11) problems.push(`#${id}: "${a.text}" is only ${a.h} px high`);
        for (const b of labels.slice(i + 1)) if (hit(a, b)) problems.push(`#${id}: "${a.text}" overlaps "${b.text}"`);
        for (const l of lines) if (hit(a, l)) problems.push(`#${id}: "${a.text}" is crossed by a marker line`);
      });
    }
    return problems;
  }, ids);
}

/** The tick-like labels (numbers) of `#chart`. */
async function numericLabels(page) {
  const labels = JSON.parse(await page.getAttribute("#chart", "data-labels"));
  return labels.map((l) => l.text).filter((t) => /^[−\-]?[0-9.]+$/.test(t));
}

test("no chart text overlaps, leaves its canvas or is crossed by a marker line, at every size", async () => {
  const probe = await env.open("");
  const presets = await probe.page.$$eval(".preset", (bs) => bs.map((b) => b.dataset.query));
  await probe.context.close();
  assert.equal(presets.length, 6);
  const queries = [...presets, ...FURTHER];
  assert.ok(queries.length >= 14);
  let n = 0;
  // The viewports run side by side, each in one page that goes from query to query (a
  // fresh load each time, with the colour scheme of that query): nothing here is timed, and
  // the 60 page loads one after another, each in a new browser context that compiled the
  // module again, took two to three minutes of the suite.
  const atViewport = async (vp) => {
    const { name, embed, ...options } = vp;
    // Reduced motion: the bot starts paused (its animation is not what this test checks,
    // and four animating pages took a tenth of the test's time from the pages' sweeps).
    const ctx = await openPage(env.browser, env.origin, { reducedMotion: "reduce", ...options });
    for (const [i, query] of queries.entries()) {
      const scheme = (i + VIEWPORTS.indexOf(vp)) % 2 ? "dark" : "light";
      await ctx.page.emulateMedia({ colorScheme: scheme });
      await ctx.page.goto(`${env.origin}/${embed ? `?embed=1&${query}` : `?${query}`}`);
      await ctx.page.waitForSelector('#chart[data-state="ready"]', { timeout: 30000 });
      // The panels are drawn in tasks of their own after the chart's frame; with four pages
      // on two cores that can take well over a fixed pause, so wait until every shown panel
      // has reported its text boxes (the check below then looks at what was drawn).
      await ctx.page.waitForFunction(() => ["chart", "contact-chart", "timeseries"].every((id) => {
        const c = document.getElementById(id);
        return !c || c.offsetParent === null || (JSON.parse(c.dataset.labels ?? "[]") ?? []).length > 0;
      }), null, { timeout: 30000 });
      const problems = await labelProblems(ctx.page);
      assert.deepEqual(problems, [], `${query} at ${vp.name} (${scheme})`);
      for (const t of await numericLabels(ctx.page)) {
        assert.ok(!t.includes("-"), `${query}: tick "${t}" has a hyphen for a minus`);
        assert.ok(!(t.includes(".") && t.endsWith("0")), `${query}: tick "${t}" has a trailing zero`);
        assert.ok(t.length <= 6, `${query}: tick "${t}" is long`);
      }
      if (i === 0 || query.includes("fmax=2000")) {
        await ctx.page.screenshot({ path: join(artifacts, `charts-${vp.name.replace(/ /g, "-")}-${i}-${scheme}.png`), fullPage: !vp.embed });
      }
      assert.deepEqual(ctx.problems, [], `console or page errors at ${query}`);
      n += 1;
    }
    await ctx.context.close();
  };
  await Promise.all(VIEWPORTS.map(atViewport));
  assert.equal(n, queries.length * VIEWPORTS.length);
});

test("ticks: nice steps, fewest digits, a true minus; the legend in the page's notation", async () => {
  const ctx = await env.open("?f=21&eta=0.1", { viewport: { width: 1280, height: 900 } });
  const ticks = await numericLabels(ctx.page);
  for (const t of ["0", "0.2", "−0.2", "10", "60"]) assert.ok(ticks.includes(t), `${t} among ${ticks}`);
  const texts = JSON.parse(await ctx.page.getAttribute("#chart", "data-labels")).map((l) => l.text);
  assert.ok(texts.includes("full nonlinear model ⟨w⟩"), texts.join(" | "));
  assert.ok(texts.includes("loaded-equilibrium linearisation η²w*loaded"));
  assert.ok(!texts.some((t) => t.includes("contact lost")), "nothing is lost here");
  assert.ok(!texts.some((t) => t.includes("eta") || t.includes("<w>")));
  await ctx.context.close();
});

// The interactive sweep of this bot (found in a random sample) does not converge above
// about 14 Hz; mu = 50 at eta = 0.7 was the not-converged case before the singular force
// balance had a name of its own: its gap is that boundary, marked as such. The
// sweep workers' retry pass then solves those points again as the CLI does, which leaves
// none not converged (tests/e2e/sweep.test.mjs): the chart checked is the one drawn when
// the contact pass completed, before the retry (./contact-pass.mjs), which draws the curve
// through the points to be solved again, unmarked, with one short note.
const NOT_CONVERGED = "?k=41.49&alpha=21.9&M=18.8&L=8.2&mu=30.84&f=45.46&eta=0.97";

test("gaps: points solved again are drawn through with one note, singular frequencies are marked and explained; a current f outside the range has an arrow", async () => {
  const ctx = await env.open(NOT_CONVERGED, { viewport: { width: 1280, height: 900 } }, keepContactPassChart);
  const { labels: texts, notes, notConverged } = await contactPassChart(ctx.page);
  assert.ok(notConverged > 0, `not converged after the contact pass: ${notConverged}`);
  assert.ok(!texts.some((t) => t.includes("not converged")), texts.join(" | "));
  assert.match(notes, /Solving the full model again at \d+ of 256 frequencies, where the quick first pass did not converge; the curve is drawn through them meanwhile\./);
  assert.doesNotMatch(notes, /did not converge at \d+ of 256/);
  await ctx.context.close();
  const singular = await env.open("?mu=50&eta=0.7", { viewport: { width: 1280, height: 900 } });
  const ts = JSON.parse(await singular.page.getAttribute("#chart", "data-labels")).map((l) => l.text);
  assert.ok(ts.some((t) => t.includes("force balance singular")), ts.join(" | "));
  assert.ok(!ts.some((t) => t.includes("not converged") || t.includes("contact lost")), ts.join(" | "));
  assert.match(await singular.page.textContent("#chart-notes"), /At [\d.]+–[\d.]+ Hz[^(]*\(shaded\) the friction law asks for an unbounded force while the bot is still in contact/);
  await singular.context.close();
  const out = await env.open("?f=75&eta=0.1", { viewport: { width: 1280, height: 900 } });
  const t2 = JSON.parse(await out.page.getAttribute("#chart", "data-labels")).map((l) => l.text);
  assert.ok(t2.includes("f = 75.00 Hz →"), t2.join(" | "));
  assert.match(await out.page.textContent("#chart-notes"), /outside the chart's 1–60 Hz/);
  await out.context.close();
});

test("show=...: a check box per model hides its curve and legend entry, kept in the URL", async () => {
  const ctx = await env.open("?f=21&eta=0.1&show=full,loaded", { viewport: { width: 1280, height: 900 } });
  const { page } = ctx;
  assert.equal(await page.isChecked("#show-paper"), false);
  assert.equal(await page.isChecked("#show-loaded"), true);
  let texts = JSON.parse(await page.getAttribute("#chart", "data-labels")).map((l) => l.text);
  assert.ok(!texts.some((t) => t.startsWith("paper's")));
  await page.uncheck("#show-loaded");
  await page.waitForFunction(() => /show=full(&|$)/.test(location.search));
  await afterFrames(page); // the chart is redrawn on the next frame
  texts = JSON.parse(await page.getAttribute("#chart", "data-labels")).map((l) => l.text);
  assert.ok(!texts.some((t) => t.startsWith("loaded-equilibrium")) && texts.includes("full nonlinear model ⟨w⟩"));
  await page.fill("#frequency-value", "9");
  await page.waitForFunction(() => /(^|[?&])f=9(&|$)/.test(location.search), null, { timeout: 10000 });
  assert.match(page.url(), /show=full/, "a later URL update keeps show");
  assert.deepEqual(ctx.problems, []);
  await ctx.context.close();
});

test("contact-limit panel: state, η_max at the current f, legend in the curves' styles", async () => {
  const ctx = await env.open("?f=12&eta=0.15&fmax=30", { viewport: { width: 1280, height: 900 } });
  const { page } = ctx;
  await page.waitForSelector('#contact-chart[data-state="ready"]', { timeout: 60000 });
  const v = Number(await page.getAttribute("#eta-max", "data-value"));
  assert.ok(v > 0.15 && v < 5, `eta max ${v}`);
  assert.match(await page.textContent("#eta-max"), /interpolated|computed/);
  const texts = JSON.parse(await page.getAttribute("#contact-chart", "data-labels")).map((l) => l.text);
  assert.ok(texts.includes("loaded linearisation 1/|N|") && texts.includes("full model"), texts.join(" | "));
  assert.deepEqual(await labelProblems(page, ["contact-chart"]), []);
  await page.locator(".contact-panel").screenshot({ path: join(artifacts, "charts-contact-ready.png") });
  await ctx.context.close();
});

/** Width and height of a PNG from its IHDR chunk. */
function pngSize(buf) {
  return [buf.readUInt32BE(16), buf.readUInt32BE(20)];
}

test("exports: SVG and 2x PNG with the parameters, CSVs of the period and the contact limit", async () => {
  const ctx = await env.open("?f=15&eta=0.12", { viewport: { width: 1280, height: 900 }, acceptDownloads: true });
  const { page } = ctx;
  const grab = async (id) => {
    const [d] = await Promise.all([page.waitForEvent("download"), page.click(`#${id}`)]);
    return readFile(await d.path());
  };
  const params = ["k = 3.5 mN·m", "α = 35.2°", "M = 10.5 g", "L = 8 mm", "μ = 5 s/m", "f = 15 Hz", "η = 0.12 held fixed"];
  for (const id of ["export-chart-svg", "export-bot-svg"]) {
    const svg = (await grab(id)).toString("utf8");
    assert.match(svg, /^<svg/);
    const text = [...svg.matchAll(/<text[^>]*>([^<]*)<\/text>/g)].map((m) => m[1].trim()).join(" ").replace(/&amp;/g, "&");
    for (const p of params) assert.ok(text.includes(p), `${id} holds "${p}": ${text.slice(0, 600)}`);
  }
  const [cw, ch, bw, bh] = await page.evaluate(() => [document.getElementById("chart").width, document.getElementById("chart").height, document.getElementById("bot").width, document.getElementById("bot").height]);
  assert.deepEqual(pngSize(await grab("export-chart-png")), [2 * cw, 2 * ch]);
  assert.deepEqual(pngSize(await grab("export-bot-png")), [2 * bw, 2 * bh]);
  const period = (await grab("export-timeseries-csv")).toString("utf8");
  assert.match(period, /k = 3\.5 mN·m/);
  assert.match(period, /^t_ms,phi_deg,n,velocity_mm_s$/m);
  assert.ok(period.trim().split("\n").filter((l) => /^\d/.test(l)).length >= 200);
  const contact = (await grab("export-contact-csv")).toString("utf8");
  assert.match(contact, /^f_hz,eta_max_loaded,eta_max_full,eta_drive$/m);
  // While the curve computes, the curves' CSV is not offered (a change of k recomputes it;
  // a change of f alone would not).
  const disabled = await page.evaluate(() => new Promise((done) => {
    const f = document.getElementById("stiffness-value");
    f.value = "3.6";
    f.dispatchEvent(new Event("input", { bubbles: true }));
    requestAnimationFrame(() => done(document.getElementById("export-csv").disabled));
  }));
  assert.equal(disabled, true);
  await page.waitForSelector('#chart[data-state="ready"]');
  await afterFrames(page, 1);
  assert.equal(await page.isDisabled("#export-csv"), false);
  assert.deepEqual(ctx.problems, []);
  await ctx.context.close();
});

test("embed: fits 640x480 with any four sliders, readable text, a link to the full explorer", async () => {
  for (const controls of ["k,alpha,f,eta", "f,eta,M,L", "k,alpha,f", "A,mu,g,f", "f"]) {
    const ctx = await env.open(`?embed=1&controls=${controls}&f=21`, { viewport: { width: 640, height: 480 } });
    const { page } = ctx;
    await layoutSettled(page); // the embed sizes its canvases over its first frames
    const [w, h] = await page.evaluate(() => [document.documentElement.scrollWidth, document.documentElement.scrollHeight]);
    assert.ok(w <= 640 && h <= 480, `${controls}: page is ${w}x${h}`);
    for (const id of ["chart", "bot"]) {
      const box = await page.locator(`#${id}`).boundingBox();
      assert.ok(box.y + box.height <= 480, `${controls}: #${id} ends at ${box.y + box.height}`);
    }
    const small = await page.evaluate(() => [...document.querySelectorAll("body *")]
      .filter((el) => el.offsetParent !== null && [...el.childNodes].some((n) => n.nodeType === 3 && n.textContent.trim()))
      .map((el) => [el.tagName + (el.id ? `#${el.id}` : ""), parseFloat(getComputedStyle(el).fontSize)])
      .filter(([, size]) => size < 11));
    assert.deepEqual(small, [], `${controls}: text under 11 px`);
    assert.deepEqual(await labelProblems(page, ["chart"]), [], controls);
    const link = page.locator("#open-full");
    assert.ok(await link.isVisible());
    assert.equal(await link.getAttribute("target"), "_blank");
    const href = await link.getAttribute("href");
    assert.match(href, /\?k=3\.5.*f=21/);
    assert.ok(!href.includes("embed=1"));
    if (controls === "k,alpha,f,eta") await page.screenshot({ path: join(artifacts, "charts-embed-4-sliders.png") });
    assert.deepEqual(ctx.problems, []);
    await ctx.context.close();
  }
});

/** The line height (CSS px) of the element at `locator` (1.4 font sizes where it is "normal"). */
function lineHeightOf(locator) {
  return locator.evaluate((el) => parseFloat(getComputedStyle(el).lineHeight) || 1.4 * parseFloat(getComputedStyle(el).fontSize));
}

test("the chart's notes take two lines until asked for: chart and bot stay on the first screen at 1024x768", async () => {
  const ctx = await env.open("?mu=1&eta=1&f=20", { viewport: { width: 1024, height: 768 } });
  const { page } = ctx;
  const notes = page.locator("#chart-notes");
  const lineHeight = await lineHeightOf(notes);
  assert.ok((await notes.boundingBox()).height <= 2.5 * lineHeight);
  await layoutSettled(page); // the stage sizes itself over the first frames
  const bot = await page.locator("#bot").boundingBox();
  assert.ok(bot.y + 0.5 * bot.height <= 768, `the bot at ${JSON.stringify(bot)}`);
  await notes.click();
  assert.equal(await notes.getAttribute("aria-expanded"), "true");
  assert.ok((await notes.boundingBox()).height >= 4 * lineHeight, "the notes whole");
  assert.deepEqual(ctx.problems, []);
  await ctx.context.close();
});

test("embed: the chart's notes take one line until asked for, and the chart keeps its room", async () => {
  // A large fixed amplitude: contact lost over a wide band and the paper's curve off the
  // scale, so the notes run to several lines at 640 px.
  const ctx = await env.open("?embed=1&f=21&A=2", { viewport: { width: 640, height: 480 } });
  const { page } = ctx;
  const notes = page.locator("#chart-notes");
  const lineHeight = await lineHeightOf(notes);
  const before = await notes.boundingBox();
  assert.ok(before.height <= 1.5 * lineHeight, `notes ${before.height} px high, a line is ${lineHeight} px`);
  assert.match(await notes.textContent(), /the scale follows the full model/, "the whole text stays in the page (read by screen readers)");
  const chartBefore = (await page.locator("#chart").boundingBox()).height;
  await notes.press("Enter");
  await page.waitForFunction(() => document.getElementById("chart-notes").getAttribute("aria-expanded") === "true");
  await layoutSettled(page, ["#chart-notes", "#chart"]); // the chart is sized again on the next frame
  const after = await notes.boundingBox();
  assert.ok(after.height >= 3 * lineHeight, `expanded notes ${after.height} px high`);
  const chartAfter = (await page.locator("#chart").boundingBox()).height;
  assert.ok(chartAfter <= chartBefore, `the chart gives way: ${chartBefore} -> ${chartAfter} px`);
  await notes.click();
  assert.equal(await notes.getAttribute("aria-expanded"), "false");
  assert.deepEqual(ctx.problems, []);
  await ctx.context.close();
});

test("theme=light|dark forces the scheme of the page and the charts", async () => {
  for (const [theme, system, dark] of [["dark", "light", true], ["light", "dark", false]]) {
    const ctx = await env.open(`?theme=${theme}`, { viewport: { width: 1024, height: 768 }, colorScheme: system });
    const [bg, pixel] = await ctx.page.evaluate(() => {
      const p = document.getElementById("chart").getContext("2d").getImageData(3, 3, 1, 1).data;
      return [getComputedStyle(document.body).backgroundColor, [p[0], p[1], p[2]]];
    });
    assert.equal(bg, dark ? "rgb(22, 24, 29)" : "rgb(255, 255, 255)", theme);
    assert.ok(pixel.every((v) => (dark ? v < 60 : v > 200)), `${theme}: chart background ${pixel}`);
    await urlWritten(ctx.page);
    assert.match(ctx.page.url(), new RegExp(`theme=${theme}`), "the URL keeps the theme");
    await ctx.context.close();
  }
});

test("an embedding page on another origin that asks the frame to grow receives the content height", async () => {
  const host = await serve(undefined, {
    page: `<!doctype html><title>host</title><script>window.heights = []; addEventListener("message", (e) => { if (e.data && e.data.type === "bristlebot:ready") e.source.postMessage({ type: "bristlebot:grow" }, e.origin); if (e.data && e.data.type === "bristlebot:height") window.heights.push(e.data.height); });</script><iframe src="${env.origin}/?embed=1&controls=k,alpha,f,eta" width="640" height="480" title="bristlebot explorer"></iframe>`,
  });
  const h = await openPage(env.browser, host.origin, { viewport: { width: 900, height: 700 } });
  await h.page.goto(host.origin + "/");
  await h.page.frameLocator("iframe").locator('#chart[data-state="ready"]').waitFor({ timeout: 30000 });
  await h.page.waitForFunction(() => window.heights.length > 0, null, { timeout: 10000 });
  const heights = await h.page.evaluate(() => window.heights);
  const last = heights[heights.length - 1];
  // Grown, the content takes what the frame's width asks for (this host does not resize).
  assert.ok(last > 200 && last < 1200, `heights ${heights}`);
  await h.context.close();
  host.close();
});
