// End-to-end tests of the teaching view of the motion: the layout puts the chart, the bot
// and the k, alpha and f sliders on the first screen; the travel view (time-lapse through
// a stroboscope) moves the body visibly the way `#direction` says, by exactly the model's
// mean speed times the real time shown; two lanes at f and f2 drive apart across the
// inversion; the bot canvas's text boxes neither overlap nor leave it; presentation mode
// fills the screen with large text and answers its keys; without JavaScript a message says
// what is needed. Screenshots of every layout go to tests/e2e/artifacts/.
import { test } from "node:test";
import assert from "node:assert/strict";
import { join } from "node:path";
import { useBrowser, openPage, artifacts, afterFrames, layoutSettled, waitUntil } from "./harness.mjs";

const env = useBrowser({ motion: true });

/** The hybrid search at the current point can take seconds in a shared, loaded machine. */
const HYBRID_TIMEOUT_MS = 90000;

async function finish({ context, problems, foreign }) {
  assert.deepEqual(problems, [], "console or page errors");
  assert.deepEqual(foreign, [], "requests to other origins");
  await context.close();
}

/** The bounding box of `#id` in CSS px of the viewport. */
const box = (page, id) => page.locator(`#${id}`).boundingBox();

/** A number data attribute of `#bot` (`name` in its dataset spelling). */
const botData = (page, name) => page.evaluate((name) => Number(document.getElementById("bot").dataset[name]), name);

/**
 * Several number data attributes of `#bot`, read at one moment: separate reads could
 * straddle a frame, which moves the time-lapse on by the speed-up times its wall time.
 */
const botNumbers = (page, ...names) => page.evaluate((names) => names.map((k) => Number(document.getElementById("bot").dataset[k])), names);

/** Every problem with the text boxes `#bot` reports in `data-labels`. */
function botLabelProblems(page) {
  return page.evaluate(() => {
    const c = document.getElementById("bot");
    const labels = JSON.parse(c.dataset.labels ?? "null");
    if (!Array.isArray(labels) || labels.length === 0) return ["#bot: no data-labels"];
    const [w, h] = [c.clientWidth, c.clientHeight];
    const hit = (a, b) => a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
    const problems = [];
    labels.forEach((a, i) => {
      if (a.x < -0.5 || a.y < -0.5 || a.x + a.w > w + 0.5 || a.y + a.h > h + 0.5) problems.push(`"${a.text}" leaves the ${w}x${h} canvas`);
      if (a.h < 11) problems.push(`"${a.text}" is only ${a.h} px high`);
      for (const b of labels.slice(i + 1)) if (hit(a, b)) problems.push(`"${a.text}" overlaps "${b.text}"`);
    });
    return problems;
  });
}

test("layout: chart, bot and the k, alpha, f sliders on the first screen at 1280x800 and 1024x768", async () => {
  for (const [width, height] of [[1280, 800], [1024, 768]]) {
    const ctx = await env.open("", { viewport: { width, height } });
    const { page } = ctx;
    await layoutSettled(page); // the stage sizes itself over the first frames
    for (const id of ["chart", "bot", "stiffness", "angle", "frequency"]) {
      const b = await box(page, id);
      assert.ok(b.y >= 0 && b.y + b.height <= height && b.x >= 0 && b.x + b.width <= width, `${width}x${height}: #${id} at ${JSON.stringify(b)}`);
    }
    const chart = await box(page, "chart");
    assert.ok(chart.height >= 260 && chart.width >= 500, `${width}x${height}: chart is ${chart.width}x${chart.height}`);
    const bot = await box(page, "bot");
    assert.ok(bot.height >= 140, `${width}x${height}: bot is ${bot.height} px high`);
    assert.deepEqual(await botLabelProblems(page), [], `${width}x${height}`);
    await page.screenshot({ path: join(artifacts, `travel-layout-${width}x${height}.png`) });
    await finish(ctx);
  }
});

test("layout: at 390x844 the chart starts on the first screen and the bot follows it directly", async () => {
  const ctx = await env.open("", { viewport: { width: 390, height: 844 }, isMobile: true, hasTouch: true, deviceScaleFactor: 3 });
  const { page } = ctx;
  await layoutSettled(page);
  const chart = await box(page, "chart");
  const bot = await box(page, "bot");
  assert.ok(chart.y >= 0 && chart.y < 844, `chart starts at ${chart.y}`);
  const gap = bot.y - (chart.y + chart.height);
  assert.ok(gap >= 0 && gap < 200, `only the bot's title and toolbar between chart and bot: ${gap} px`);
  assert.ok(bot.y < (await box(page, "stiffness")).y, "the bot comes before the parameters");
  const scrollW = await page.evaluate(() => document.documentElement.scrollWidth);
  assert.ok(scrollW <= 390, `scrollWidth ${scrollW}`);
  assert.deepEqual(await botLabelProblems(page), []);
  await page.screenshot({ path: join(artifacts, "travel-layout-390x844.png") });
  await page.screenshot({ path: join(artifacts, "travel-layout-390x844-full.png"), fullPage: true });
  await finish(ctx);
});

test("layout: the embed still fits 640x480, in the travel view", async () => {
  const ctx = await env.open("?embed=1&controls=k,alpha,f,eta&f=7", { viewport: { width: 640, height: 480 } });
  const { page } = ctx;
  await layoutSettled(page);
  const [w, h] = await page.evaluate(() => [document.documentElement.scrollWidth, document.documentElement.scrollHeight]);
  assert.ok(w <= 640 && h <= 480, `page is ${w}x${h}`);
  assert.equal(await page.getAttribute("#bot", "data-view"), "travel");
  assert.deepEqual(await botLabelProblems(page), []);
  await page.screenshot({ path: join(artifacts, "travel-embed-640x480.png") });
  await finish(ctx);
});

// The 7 Hz and 21 Hz presets and a bot nobody tried (forward at 9 Hz, another backward).
const TRAVEL_CASES = [
  ["the 7 Hz preset", "?f=7&eta=0.2"],
  ["the 21 Hz preset", "?f=21&eta=0.3"],
  ["a bot nobody tried, forward", "?k=6&alpha=28&M=14&L=9.5&mu=3.3&f=9&eta=0.25"],
  ["a bot nobody tried, backward", "?k=5.2&alpha=28&M=14&L=9.5&mu=3.3&f=17.5&eta=0.15"],
];

// Each case watches the body for at most 5 s of real time, until it has moved 60 px; all
// four at once (the page measures its own clock, so the figures do not depend on how busy
// the machine is).
test("travel view: the body moves at least 60 px in 5 s the way #direction says, by <v> times the real time", { concurrency: TRAVEL_CASES.length }, async (t) => {
  await Promise.all(TRAVEL_CASES.map(([name, query]) => t.test(`at ${name}`, async () => {
    const ctx = await env.open(query, { viewport: { width: 1280, height: 800 } });
    const { page } = ctx;
    await page.waitForSelector('#bot[data-view="travel"][data-travel-px]');
    const direction = await page.getAttribute("#direction", "data-value");
    assert.ok(direction === "forward" || direction === "backward", direction);
    const sign = direction === "forward" ? 1 : -1;
    const px0 = await botData(page, "travelPx");
    const t0 = Date.now();
    await waitUntil(page, ([px0, sign]) => sign * (Number(document.getElementById("bot").dataset.travelPx) - px0) >= 60, [px0, sign], { timeout: 5000 });
    const px1 = await botData(page, "travelPx");
    const wall = (Date.now() - t0) / 1000;
    const moved = sign * (px1 - px0);
    assert.ok(moved >= 60, `${name}: ${px1 - px0} px in ${wall} s (${direction})`);
    assert.ok(moved / wall <= 70, `${name}: ${moved / wall} px/s is too fast to follow`);
    const [mm, elapsed, speedup] = await botNumbers(page, "travelMm", "elapsedS", "speedup");
    const v = Number(await page.getAttribute("#mean-velocity", "data-value"));
    assert.ok(elapsed > 0 && speedup > 0, `elapsed ${elapsed} s at x${speedup}`);
    assert.ok(Math.abs(mm / elapsed - v) <= 0.01 * Math.abs(v), `${name}: ${mm} mm in ${elapsed} s against <v> = ${v} mm/s`);
    assert.equal(Math.sign(mm), sign, "positive is forward");
    const labels = JSON.parse(await page.getAttribute("#bot", "data-labels")).map((l) => l.text).join(" ");
    assert.match(labels, /time-lapse ×\d/, "the factor is stated on the canvas");
    assert.match(labels, /of real time/, "the odometer");
    assert.match(labels, /0 mm/, "the ruler");
    assert.deepEqual(await botLabelProblems(page), [], name);
    await page.locator("#bot").screenshot({ path: join(artifacts, `travel-${name.replace(/[^a-z0-9]+/gi, "-")}.png`) });
    await finish(ctx);
  })));
});

test("both directions at once: the preset's two lanes drive apart at 7 and 21 Hz", async () => {
  const ctx = await env.open("", { viewport: { width: 1280, height: 800 } });
  const { page } = ctx;
  await page.click("text=Both directions at once");
  await page.waitForSelector('#chart[data-state="ready"]');
  await page.waitForSelector("#bot[data-travel-px-2]");
  assert.equal(await page.inputValue("#frequency-value"), "7");
  assert.equal(await page.inputValue("#frequency-2"), "21");
  await waitUntil(page, () => {
    const d = document.getElementById("bot").dataset;
    return Number(d.travelPx) > 20 && Number(d["travelPx-2"]) < -20;
  });
  const [px1, px2] = [await botData(page, "travelPx"), await botData(page, "travelPx-2")];
  const [mm1, mm2] = await botNumbers(page, "travelMm", "travelMm-2");
  assert.ok(px1 > 20 && px2 < -20, `lane 1 ${px1} px (forward), lane 2 ${px2} px (backward)`);
  assert.ok(mm1 > 0 && mm2 < 0, `${mm1} mm, ${mm2} mm`);
  await page.waitForFunction(() => /f2=21/.test(location.search), null, { timeout: 5000 });
  assert.deepEqual(await botLabelProblems(page), []);
  const bot = await box(page, "bot");
  assert.ok(bot.y + bot.height <= 800, `two lanes still on the first screen: ${JSON.stringify(bot)}`);
  await page.screenshot({ path: join(artifacts, "travel-two-lanes-1280x800.png") });
  // f2 is typed or cleared in its field; a wrong value is named and changes nothing
  await page.fill("#frequency-2", "5000");
  assert.match(await page.textContent("#frequency-2-error"), /frequency = 5000 Hz is out of range/);
  await page.fill("#frequency-2", "");
  await page.waitForFunction(() => !("travelPx-2" in document.getElementById("bot").dataset));
  assert.equal(await page.textContent("#frequency-2-error"), "");
  await finish(ctx);
});

/** The text of `#bot`'s status line (its first text box). */
const botStatus = (page) => page.evaluate(() => JSON.parse(document.getElementById("bot").dataset.labels ?? "[]").map((l) => l.text).join(" "));

test("one time-lapse factor across presets and lanes until the user picks another, said on the canvas", async () => {
  const ctx = await env.open("?f=7&eta=0.2", { viewport: { width: 1280, height: 800 } });
  const { page } = ctx;
  await page.waitForSelector('#bot[data-view="travel"][data-travel-px]');
  await afterFrames(page, 3);
  const auto = await botData(page, "speedup");
  assert.match(await botStatus(page), /time-lapse ×\d+, kept when settings change/);
  // The 21 Hz bot moves at about two thirds of the 7 Hz one's speed: the factor stays.
  for (const [preset, lanes] of [["Filmed run, 21 Hz", 1], ["Both directions at once", 2]]) {
    await page.click(`text=${preset}`);
    await page.waitForSelector('#chart[data-state="ready"]');
    await page.waitForFunction((two) => ("travelPx-2" in document.getElementById("bot").dataset) === two, lanes === 2);
    await afterFrames(page, 3);
    assert.equal(await botData(page, "speedup"), auto, `after "${preset}"`);
  }
  // Picked by the user: kept whatever the settings, and said so.
  await page.selectOption("#time-lapse", "50");
  await afterFrames(page, 3);
  assert.equal(await botData(page, "speedup"), 50);
  assert.match(await botStatus(page), /time-lapse ×50 \(your choice\)/);
  await page.click("text=Filmed run, 7 Hz");
  await page.waitForSelector('#chart[data-state="ready"]');
  await afterFrames(page, 3);
  assert.equal(await botData(page, "speedup"), 50, "kept after a preset");
  await page.selectOption("#time-lapse", "auto");
  await afterFrames(page, 3);
  assert.equal(await botData(page, "speedup"), auto, "auto again");
  assert.equal(await page.isVisible("#time-lapse"), true);
  await page.check("#view-slow");
  assert.equal(await page.isVisible("#time-lapse"), false, "only in the travel view");
  await finish(ctx);
});

test("two lanes from the URL at other window sizes: text boxes stay apart and inside", async () => {
  for (const viewport of [{ width: 1024, height: 768 }, { width: 390, height: 844 }, { width: 1920, height: 1080 }]) {
    const ctx = await env.open("?f=7&eta=0.2&f2=21", { viewport });
    const { page } = ctx;
    await page.waitForSelector("#bot[data-travel-px-2]");
    await waitUntil(page, () => {
      const d = document.getElementById("bot").dataset;
      return Number(d.travelPx) > 0 && Number(d["travelPx-2"]) < 0;
    });
    assert.ok((await botData(page, "travelPx")) > 0 && (await botData(page, "travelPx-2")) < 0, `${viewport.width}x${viewport.height}`);
    assert.deepEqual(await botLabelProblems(page), [], `${viewport.width}x${viewport.height}`);
    await page.locator("#bot").screenshot({ path: join(artifacts, `travel-two-lanes-${viewport.width}x${viewport.height}.png`) });
    await finish(ctx);
  }
});

test("the slow view is today's animation; view and f2 live in the URL and bad values are named", async () => {
  const ctx = await env.open("?view=slow&f=7&eta=0.2", { viewport: { width: 1280, height: 800 } });
  const { page } = ctx;
  await page.waitForSelector('#bot[data-view="slow"]');
  assert.ok(await page.isChecked("#view-slow"));
  assert.ok(await page.isVisible("#slowmo") && await page.isVisible("#exaggeration"));
  const labels = JSON.parse(await page.getAttribute("#bot", "data-labels")).map((l) => l.text).join(" ");
  assert.match(labels, /slowed/);
  assert.deepEqual(await botLabelProblems(page), []);
  await page.check("#view-travel");
  await page.waitForSelector('#bot[data-view="travel"]');
  assert.ok(!(await page.isVisible("#slowmo")), "slow-motion controls hidden in the travel view");
  await page.waitForFunction(() => !/view=/.test(location.search), null, { timeout: 5000 });
  await page.check("#view-slow");
  await page.waitForFunction(() => /view=slow/.test(location.search), null, { timeout: 5000 });
  await page.locator("#bot").screenshot({ path: join(artifacts, "travel-slow-view-1280x800.png") });
  await finish(ctx);
  for (const query of ["?view=slow", "?view=slow&f=13&eta=0.35"]) {
    const narrow = await env.open(query, { viewport: { width: 390, height: 844 }, isMobile: true, hasTouch: true });
    await narrow.page.waitForSelector('#bot[data-view="slow"]');
    assert.deepEqual(await botLabelProblems(narrow.page), [], `${query} at 390x844`);
    await finish(narrow);
  }
  const bad = await env.open("?view=sideways&f2=abc", { viewport: { width: 1280, height: 800 } });
  const text = await bad.page.textContent("#messages");
  assert.match(text, /view = 'sideways' is not 'travel' or 'slow'/);
  assert.match(text, /f2 = 'abc' is not a number/);
  assert.equal(await bad.page.getAttribute("#bot", "data-view"), "travel");
  await finish(bad);
});

test("no valid orbit: the travel view says so and does not move", async () => {
  const ctx = await env.open("?f=13&eta=0.35", { viewport: { width: 1280, height: 800 } });
  const { page } = ctx;
  await page.waitForSelector('#bot[data-view="travel"]');
  assert.equal(await page.getAttribute("#direction", "data-value"), "contact-lost");
  // The hybrid model's verdict at this point (a singular touchdown under the paper's law)
  // replaces the contact-lost label once it is in.
  await page.waitForSelector('#model-limit[data-kind="unbounded-force"]', { state: "visible", timeout: HYBRID_TIMEOUT_MS });
  await afterFrames(page, 48); // no frame may move it
  assert.equal(await botData(page, "travelMm"), 0);
  assert.equal(await botData(page, "travelPx"), 0);
  const labels = JSON.parse(await page.getAttribute("#bot", "data-labels")).map((l) => l.text).join(" ");
  assert.match(labels, /unbounded force here: the model has no answer, so the bot is not moved/);
  assert.deepEqual(await botLabelProblems(page), []);
  await finish(ctx);
});

test("presentation mode at 1920x1080: chart and bot fill the screen, large text, keys", async () => {
  const ctx = await env.open("?present=1&f=7&eta=0.2", { viewport: { width: 1920, height: 1080 } });
  const { page } = ctx;
  await layoutSettled(page);
  assert.ok(await page.evaluate(() => document.body.classList.contains("present")));
  const chart = await box(page, "chart");
  const bot = await box(page, "bot");
  assert.ok(chart.width >= 0.55 * 1920, `chart ${chart.width} px wide`);
  assert.ok(chart.y >= 0 && bot.y + bot.height <= 1080, `chart at ${chart.y}, bot ends at ${bot.y + bot.height}`);
  assert.ok(chart.height + bot.height >= 0.7 * 1080, `chart ${chart.height} + bot ${bot.height} px of 1080`);
  for (const id of ["stiffness", "about", "timeseries"]) assert.ok(!(await page.isVisible(`#${id}`)), `#${id} hidden`);
  // every chart text at least 20 px (the boxes are 1.2 line heights of the font)
  const heights = JSON.parse(await page.getAttribute("#chart", "data-labels")).map((l) => l.h);
  assert.ok(heights.length > 5 && Math.min(...heights) >= 24, `smallest chart text box ${Math.min(...heights)} px`);
  assert.deepEqual(await botLabelProblems(page), []);
  await page.screenshot({ path: join(artifacts, "travel-present-1920x1080.png") });
  // keys: space pauses and plays, the arrows change f by 0.5 Hz, Escape leaves
  const pressed = () => page.getAttribute("#play", "aria-pressed");
  const before = await pressed();
  await page.keyboard.press("Space");
  assert.notEqual(await pressed(), before);
  await page.keyboard.press("Space");
  assert.equal(await pressed(), before);
  // The arrows change f without restarting the clock: the odometer runs on from where it
  // was, at the same time-lapse factor.
  await waitUntil(page, () => Number(document.getElementById("bot").dataset.elapsedS) > 1);
  const [elapsed0, speedup0] = await botNumbers(page, "elapsedS", "speedup");
  await page.keyboard.press("ArrowRight");
  assert.equal(await page.inputValue("#frequency-value"), "7.5");
  await page.waitForFunction(() => /f=7\.5/.test(location.search));
  await afterFrames(page, 3);
  const [elapsed1, speedup1] = await botNumbers(page, "elapsedS", "speedup");
  assert.ok(elapsed1 >= elapsed0, `the clock ran on: ${elapsed0} s -> ${elapsed1} s`);
  assert.equal(speedup1, speedup0, "the same time-lapse factor");
  await page.keyboard.press("ArrowLeft");
  await page.keyboard.press("ArrowLeft");
  assert.equal(await page.inputValue("#frequency-value"), "6.5");
  await page.keyboard.press("Escape");
  assert.ok(!(await page.evaluate(() => document.body.classList.contains("present"))));
  assert.ok(await page.isVisible("#stiffness"));
  await page.waitForFunction(() => !/present=1/.test(location.search));
  // the button enters it again (full screen where allowed, else the window)
  await page.click("#present");
  assert.ok(await page.evaluate(() => document.body.classList.contains("present")));
  await page.keyboard.press("Escape");
  await page.waitForFunction(() => !document.body.classList.contains("present"));
  await finish(ctx);
});

test("without JavaScript a message at the top says what is needed; the explanations stay readable", async () => {
  const ctx = await openPage(env.browser, env.origin, { viewport: { width: 1280, height: 800 }, javaScriptEnabled: false });
  const { page } = ctx;
  await page.goto(`${env.origin}/`);
  const banner = page.locator(".noscript-banner");
  assert.ok(await banner.isVisible(), "the noscript message is shown");
  const b = await banner.boundingBox();
  assert.ok(b.y < 60, `at the top: y = ${b.y}`);
  assert.match(await banner.textContent(), /needs JavaScript and WebAssembly/);
  assert.ok(await page.isVisible("#about"));
  const about = await page.textContent("#about");
  assert.ok(about.includes("Permanent contact") && about.includes("inversion frequency"));
  await page.screenshot({ path: join(artifacts, "travel-no-javascript.png"), fullPage: true });
  await ctx.context.close();
});
