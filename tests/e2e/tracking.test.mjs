// End-to-end tests of the tracking plot (#tracking) and "Start from rest", the time-series
// panel's phase cursor, and the text that stays true after an edit: the preset note, the
// experimental bands only for the paper's prototype, "not converged" never said as
// "contact lost", the exaggeration capped so the shaker stays on its canvas.
import { test } from "node:test";
import assert from "node:assert/strict";
import { join } from "node:path";
import { useBrowser, relClose, artifacts, afterFrames, travelShown } from "./harness.mjs";
import { keepContactPassChart, contactPassChart } from "./contact-pass.mjs";

const env = useBrowser({ motion: true });

function open(query = "", setup = null) {
  return env.open(query, { viewport: { width: 1280, height: 900 } }, setup);
}

async function finish({ context, problems, foreign }) {
  assert.deepEqual(problems, [], "console or page errors");
  assert.deepEqual(foreign, [], "requests to other origins");
  await context.close();
}

/** The texts of a canvas's `data-labels`. */
async function texts(page, id) {
  return JSON.parse((await page.getAttribute(`#${id}`, "data-labels")) ?? "[]").map((l) => l.text);
}

/** The first overlap of two text boxes of canvas `id`, or of one with the canvas edge. */
async function labelProblem(page, id) {
  return page.evaluate((id) => {
    const c = document.getElementById(id);
    const boxes = JSON.parse(c.dataset.labels ?? "[]");
    const [w, h] = [c.clientWidth, c.clientHeight];
    for (const [i, a] of boxes.entries()) {
      if (a.x < -0.5 || a.y < -0.5 || a.x + a.w > w + 0.5 || a.y + a.h > h + 0.5) return `${a.text} leaves the canvas`;
      for (const b of boxes.slice(i + 1)) {
        if (a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h) return `${a.text} overlaps ${b.text}`;
      }
    }
    return null;
  }, id);
}

/** Wait until the tracking plot was drawn for the current settings (`start` orbit or from-rest). */
async function trackingDrawn(page, start = "orbit") {
  await page.waitForSelector(`#tracking[data-start="${start}"][data-markers]`, { timeout: 15000 });
}

test("tracking plot: both markers drawn, drift slope equal to #mean-velocity to 1%", async () => {
  // the 7 Hz and 21 Hz filmed runs and a bot no preset has
  for (const [query, name] of [["?f=7&eta=0.2", "7hz"], ["?f=21&eta=0.3", "21hz"], ["?k=5.2&alpha=28&f=17.5&M=14&L=9.5&mu=3.3&eta=0.15", "other"]]) {
    const ctx = await open(query);
    const { page } = ctx;
    await trackingDrawn(page);
    await page.waitForFunction(() => document.getElementById("tracking").dataset.markers === "body,shaker");
    const slope = Number(await page.getAttribute("#tracking", "data-slope-mm-s"));
    const v = Number(await page.getAttribute("#mean-velocity", "data-value"));
    assert.ok(Number.isFinite(slope) && v !== 0 && relClose(slope, v, 0.01), `${query}: slope ${slope} vs <v> ${v}`);
    const t = await texts(page, "tracking");
    assert.ok(t.includes("body marker") && t.some((s) => s.startsWith("shaker marker")), t.join(" | "));
    assert.ok(t.some((s) => s.startsWith("mean drift")), t.join(" | "));
    assert.equal(await labelProblem(page, "tracking"), null);
    await page.locator(".tracking-panel").screenshot({ path: join(artifacts, `tracking-${name}.png`) });
    await finish(ctx);
  }
});

test("with f2 set, the tracking plot has a lane for each frequency, drifting apart at 7 and 21 Hz", async () => {
  const ctx = await open("?f=7&eta=0.2&f2=21");
  const { page } = ctx;
  await page.waitForFunction(() => JSON.parse(document.getElementById("tracking").dataset.lanes ?? "[]").length === 2);
  const lanes = JSON.parse(await page.getAttribute("#tracking", "data-lanes"));
  assert.deepEqual(lanes.map((l) => l.f_hz), [7, 21]);
  assert.ok(lanes[0].drift_slope_mm_s > 0 && lanes[1].drift_slope_mm_s < 0, JSON.stringify(lanes));
  const t = await texts(page, "tracking");
  assert.ok(t.includes("body marker at 7 Hz") && t.includes("body marker at 21 Hz"), t.join(" | "));
  assert.equal(await labelProblem(page, "tracking"), null);
  await page.fill("#frequency-2", "");
  await page.waitForFunction(() => JSON.parse(document.getElementById("tracking").dataset.lanes).length === 1);
  await page.fill("#frequency-2", "21");
  await page.waitForFunction(() => JSON.parse(document.getElementById("tracking").dataset.lanes).length === 2);
  await page.click("#start-from-rest");
  await trackingDrawn(page, "from-rest");
  const rest = JSON.parse(await page.getAttribute("#tracking", "data-lanes"));
  assert.ok(rest.length === 2 && rest.every((l) => l.start === "from-rest" && l.settle_time_s > 0), JSON.stringify(rest));
  await page.locator(".tracking-panel").screenshot({ path: join(artifacts, "tracking-two-lanes.png") });
  await finish(ctx);
});

test("start from rest shows the transient and the time it takes to settle", async () => {
  const ctx = await open("?f=21&eta=0.1&mu=0.5");
  const { page } = ctx;
  await trackingDrawn(page);
  const steady = await page.evaluate(() => document.getElementById("tracking").toDataURL());
  await travelShown(page, 1); // the travel view's clock has run for a second
  const elapsedBefore = Number(await page.getAttribute("#bot", "data-elapsed-s"));
  await page.click("#start-from-rest");
  await trackingDrawn(page, "from-rest");
  assert.equal(await page.getAttribute("#start-from-rest", "aria-pressed"), "true");
  // The travel view restarts with the shaker switched on (its clock from 0, the body at rest).
  const elapsedAfter = Number(await page.getAttribute("#bot", "data-elapsed-s"));
  assert.ok(elapsedBefore > 0 && elapsedAfter < elapsedBefore / 2, `travel clock ${elapsedBefore} s -> ${elapsedAfter} s`);
  const settle = Number(await page.getAttribute("#settle-time", "data-value"));
  assert.ok(settle > 0 && settle < 200, `settle ${settle} s`);
  assert.match(await page.textContent("#settle-time"), /^\d[\d.]* s \([\d.]+ shaker periods\)$/);
  const lanes = JSON.parse(await page.getAttribute("#tracking", "data-lanes"));
  assert.equal(lanes[0].start, "from-rest");
  assert.ok(relClose(lanes[0].settle_time_s, settle, 1e-12));
  const t = await texts(page, "tracking");
  assert.ok(t.includes("settled") && t.includes("rest:"), t.join(" | "));
  assert.equal(await labelProblem(page, "tracking"), null);
  assert.notEqual(await page.evaluate(() => document.getElementById("tracking").toDataURL()), steady, "the transient is drawn");
  await page.locator(".tracking-panel").screenshot({ path: join(artifacts, "tracking-from-rest.png") });
  // the steady state again, and a change of settings drops the run
  await page.click("#start-from-rest");
  await trackingDrawn(page, "orbit");
  await page.click("#start-from-rest");
  await trackingDrawn(page, "from-rest");
  assert.equal(await page.textContent("#from-rest-note"), "", "no note while the run is shown");
  await page.fill("#frequency-value", "19");
  await trackingDrawn(page, "orbit");
  assert.equal(await page.getAttribute("#settle-time", "data-value"), "");
  // The change of settings ended the run: the page says so instead of falling back silently.
  assert.match(await page.textContent("#from-rest-note"), /settings changed.*run from rest.*Start from rest/);
  await page.click("#start-from-rest");
  await trackingDrawn(page, "from-rest");
  assert.equal(await page.textContent("#from-rest-note"), "", "a new run clears the note");
  await finish(ctx);
});

test("the time-series panel's phase cursor follows the animation", async () => {
  // the slow-motion view: the animation runs through the period (the travel view strobes)
  const ctx = await open("?f=21&eta=0.1&view=slow");
  const { page } = ctx;
  await page.waitForSelector("#timeseries[data-phase]");
  // the cursor alone is redrawn only while the panel is on screen
  await page.locator("#timeseries").scrollIntoViewIfNeeded();
  await afterFrames(page, 3); // the page has seen the panel come on screen
  const phase = async () => Number(await page.getAttribute("#timeseries", "data-phase"));
  const a = await phase();
  await afterFrames(page, 18); // each frame moves the animation on
  const b = await phase();
  assert.ok(a >= 0 && a < 360 && b >= 0 && b < 360);
  assert.notEqual(a, b, "the cursor moves while the animation plays");
  // clicked without scrolling, so that the panel stays on screen
  const press = (id) => page.evaluate((id) => document.getElementById(id).click(), id);
  await press("play");
  await afterFrames(page, 3); // the cursor drawn where the animation stopped
  const paused = await phase();
  await afterFrames(page, 18); // paused, no frame may move it
  assert.equal(await phase(), paused, "paused, the cursor stays");
  // "Step" advances one eighth of a period: 45 degrees
  await press("step");
  await page.waitForFunction((p) => Number(document.getElementById("timeseries").dataset.phase) !== p, paused);
  const stepped = await phase();
  const delta = (stepped - paused + 360) % 360;
  assert.ok(Math.abs(delta - 45) < 0.01, `step moved the cursor by ${delta} deg`);
  assert.equal(await labelProblem(page, "timeseries"), null);
  await page.locator(".timeseries-panel").screenshot({ path: join(artifacts, "tracking-phase-cursor.png") });
  await finish(ctx);
});

test("the preset note says what changed as soon as a parameter leaves the preset", async () => {
  const ctx = await open();
  const { page } = ctx;
  const preset = page.locator(".preset", { hasText: "Filmed run, 7 Hz" });
  const note = await preset.getAttribute("data-note");
  await preset.click();
  await page.waitForFunction(() => document.getElementById("preset-note").dataset.state === "preset");
  assert.equal(await page.textContent("#preset-note"), note);
  await page.fill("#stiffness-value", "4.2");
  await page.waitForFunction(() => document.getElementById("preset-note").dataset.state === "changed");
  const changed = await page.textContent("#preset-note");
  assert.ok(changed.includes("bristle stiffness k 3.5 → 4.2 mN·m") && changed.includes("“Filmed run, 7 Hz”"), changed);
  assert.ok(!changed.includes(note), "the preset's sentence is gone");
  // units are no parameter: switching them keeps the message; going back restores the note
  await page.fill("#stiffness-value", "3.5");
  await page.waitForFunction(() => document.getElementById("preset-note").dataset.state === "preset");
  assert.equal(await page.textContent("#preset-note"), note);
  await page.check("#units-w");
  await afterFrames(page, 3); // the frames that take the change
  assert.equal(await page.textContent("#preset-note"), note);
  await finish(ctx);
});

test("the preset note follows the last preset, the two-lane one too", async () => {
  const ctx = await open();
  const { page } = ctx;
  const filmed = page.locator(".preset", { hasText: "Filmed run, 21 Hz" });
  const lanes = page.locator(".preset-lanes", { hasText: "Both directions at once" });
  await filmed.click();
  await page.waitForFunction(() => document.getElementById("preset-note").dataset.state === "preset");
  assert.equal(await page.textContent("#preset-note"), await filmed.getAttribute("data-note"));
  // The filmed runs' amplitudes are this explorer's choice, and the 21 Hz one hops below it.
  assert.match(await page.textContent("#preset-note"), /η = 0.3, is chosen here.*hops between about 11.4 and 14.1 Hz/);
  await lanes.click();
  const note = await lanes.getAttribute("data-note");
  await page.waitForFunction((note) => document.getElementById("preset-note").textContent === note, note);
  await afterFrames(page, 3); // the frames that take the change keep the new preset's note
  assert.equal(await page.textContent("#preset-note"), note);
  assert.equal(await page.getAttribute("#preset-note", "data-state"), "preset");
  await finish(ctx);
});

test("the experimental bands are drawn for the paper's prototype only (within 1%)", async () => {
  for (const [query, shown] of [["", "shown"], ["?k=3.52", "shown"], ["?k=3.6", "hidden"], ["?M=12", "hidden"], ["?mu=5.2&g=9.7", "hidden"]]) {
    const ctx = await open(query);
    const { page } = ctx;
    await page.waitForFunction(() => document.getElementById("chart").dataset.bands !== undefined);
    assert.equal(await page.getAttribute("#chart", "data-bands"), shown, query);
    const t = await texts(page, "chart");
    assert.equal(t.some((s) => s.startsWith("experiment")), shown === "shown", `${query}: ${t.join(" | ")}`);
    if (query === "?k=3.6") await page.locator("#chart").screenshot({ path: join(artifacts, "tracking-bands-hidden.png") });
    await finish(ctx);
  }
});

test("a not-converged point never says contact lost: read-outs, chart, bot and panels", async () => {
  // A bot whose interactive sweep and point fail at f (found in a random sample; mu = 50 at
  // eta 0.7 was this case before the singular force balance had a status of its own). The
  // sweep workers' retry pass then solves the curve's points again as the CLI does, which
  // leaves none not converged: the chart checked is the one drawn when the contact pass
  // completed, before the retry (./contact-pass.mjs), which draws the curve through them.
  const ctx = await open("?k=41.49&alpha=21.9&M=18.8&L=8.2&mu=30.84&f=45.46&eta=0.97", keepContactPassChart);
  const { page } = ctx;
  assert.equal(await page.getAttribute("#direction", "data-value"), "not-converged");
  assert.equal(await page.getAttribute("#mean-velocity", "data-state"), "not_converged");
  for (const id of ["mean-velocity", "direction", "n-min", "sentence"]) {
    assert.ok(!/contact lost/i.test(await page.textContent(`#${id}`)), id);
  }
  await trackingDrawn(page);
  const travel = (await texts(page, "bot")).join(" ");
  assert.ok(/did not converge/.test(travel) && !/contact lost/i.test(travel), travel);
  await page.click("#view-slow");
  await page.waitForFunction(() => JSON.parse(document.getElementById("bot").dataset.labels).map((l) => l.text).join(" ").includes("Not converged"));
  const bot = (await texts(page, "bot")).join(" ");
  assert.ok(!/contact lost/i.test(bot), bot);
  const tracking = (await texts(page, "tracking")).join(" ");
  assert.ok(tracking.includes("not found") && !/contact/i.test(tracking), tracking);
  // The chart draws its curve through the points to be solved again, with one note.
  const chart = await contactPassChart(page);
  assert.ok(/Solving the full model again at \d+ of 256 frequencies/.test(chart.notes), chart.notes);
  assert.ok(!chart.labels.some((s) => /contact lost/i.test(s)), chart.labels.join(" | "));
  assert.equal(await page.isDisabled("#start-from-rest"), true);
  await page.locator("#bot").screenshot({ path: join(artifacts, "tracking-not-converged-bot.png") });
  await finish(ctx);
});

test("the exaggeration is capped so the shaker stays on its canvas", async () => {
  const ctx = await open("?f=21&A=2&view=slow");
  const { page } = ctx;
  await page.waitForFunction(() => document.getElementById("exaggeration").max === "5");
  // A = 2 mm: at most 5 times (10 mm of drawn travel); dragging further is not possible
  await page.evaluate(() => {
    const s = document.getElementById("exaggeration");
    s.value = "400";
    s.dispatchEvent(new Event("input"));
  });
  assert.equal(await page.inputValue("#exaggeration"), "5");
  await afterFrames(page); // the bot is redrawn on the next frame
  const bot = await texts(page, "bot");
  assert.ok(bot.includes("5×"), bot.join(" | "));
  await page.locator("#bot").screenshot({ path: join(artifacts, "tracking-exaggeration-cap.png") });
  await finish(ctx);
});
