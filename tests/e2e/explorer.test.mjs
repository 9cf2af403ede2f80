// End-to-end tests of the explorer page in headless Chromium: read-outs against the native
// solver, slider drags, URL state, the animation, and no console or page errors.
import { test } from "node:test";
import assert from "node:assert/strict";
import { join } from "node:path";
import { useBrowser, nativePoint, artifacts, afterFrames, urlWritten } from "./harness.mjs";

// The wasm build and the native CLI run the same Rust code, but wasm's libm differs from
// glibc's in the last bits of sin/cos; after Newton's method the orbits agree to ~1e-12,
// so 1e-9 relative is a safe bound that still catches any real mismatch.
const SAME_CODE = 1e-9;

const env = useBrowser({ motion: true });

function open(query = "", viewport = { width: 1280, height: 1500 }) {
  return env.open(query, { viewport });
}

async function value(page, id) {
  const v = await page.getAttribute(`#${id}`, "data-value");
  return v === "" || v === null ? null : Number(v);
}

function close(a, b, tol = SAME_CODE) {
  return Math.abs(a - b) <= tol * Math.max(Math.abs(b), 1e-300);
}

/** Compare every numeric read-out with the native CLI for the same parameters. */
async function checkAgainstNative(page, args) {
  const n = nativePoint(args);
  const pairs = [
    ["f-inv", n.f_inv_hz],
    ["f-inv-loaded", n.f_inv_loaded_hz],
    ["w-star", n.w_star],
    ["w-star-loaded", n.w_star_loaded],
    ["eta-readout", n.eta],
    ["amplitude-readout", n.amplitude_mm],
  ];
  if (n.full.contact) {
    pairs.push(["mean-velocity", n.full.mean_velocity_mm_s], ["n-min", n.full.n_min]);
    const dir = await page.getAttribute("#direction", "data-value");
    assert.equal(dir, n.full.mean_velocity_mm_s >= 0 ? "forward" : "backward");
  } else {
    assert.equal(await value(page, "mean-velocity"), null);
    assert.equal(await page.getAttribute("#direction", "data-value"), "contact-lost");
  }
  for (const [id, expected] of pairs) {
    const got = await value(page, id);
    assert.ok(close(got, expected), `#${id}: page ${got} vs native ${expected}`);
  }
  return n;
}

async function settingsArgs(page) {
  const s = JSON.parse(await page.evaluate(() => JSON.stringify({
    k: document.getElementById("stiffness-value").value,
    alpha: document.getElementById("angle-value").value,
    f: document.getElementById("frequency-value").value,
    M: document.getElementById("mass-value").value,
    L: document.getElementById("length-value").value,
    mu: document.getElementById("friction-value").value,
    eta: document.getElementById("eta-value").value,
    g: document.getElementById("gravity-value").value,
  })));
  return ["--stiffness-mnm", s.k, "--alpha-deg", s.alpha, "--freq-hz", s.f, "--mass-g", s.M,
    "--length-mm", s.L, "--mu", s.mu, "--gravity", s.g, "--eta", s.eta];
}

async function chartPixels(page, id = "chart") {
  return page.evaluate((id) => {
    const c = document.getElementById(id);
    return c.toDataURL();
  }, id);
}

async function dragSlider(page, id, fromFrac, toFrac) {
  const box = await page.locator(`#${id}`).boundingBox();
  const y = box.y + box.height / 2;
  await page.mouse.move(box.x + box.width * fromFrac, y);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width * toFrac, y, { steps: 12 });
  await page.mouse.up();
}

test("default page: read-outs match the native solver and the sentence says it plainly", async () => {
  const { page, problems, foreign, context } = await open();
  const n = await checkAgainstNative(page, ["--freq-hz", "21", "--eta", "0.1"]);
  assert.equal(n.full.contact, true);
  assert.match(await page.textContent("#sentence"), /^At 21 Hz this bot moves backward at 0\.13 mm\/s\.$/);
  assert.equal(await page.isVisible("#sentence-details"), false, "nothing technical to add");
  await page.screenshot({ path: join(artifacts, "explorer-default.png"), fullPage: true });
  assert.deepEqual(problems, []);
  assert.deepEqual(foreign, []);
  await context.close();
});

test("a URL with parameters is applied, and the read-outs match the native solver", async () => {
  const q = "?k=5.2&alpha=28&f=17.5&M=14&L=9.5&mu=3.3&eta=0.15";
  const { page, problems, context } = await open(q);
  assert.equal(await page.inputValue("#stiffness-value"), "5.2");
  assert.equal(await page.inputValue("#angle-value"), "28");
  assert.equal(await page.inputValue("#frequency-value"), "17.5");
  assert.equal(await page.inputValue("#mass-value"), "14");
  assert.equal(await page.getAttribute("#messages", "hidden"), "");
  await checkAgainstNative(page, ["--stiffness-mnm", "5.2", "--alpha-deg", "28", "--freq-hz", "17.5",
    "--mass-g", "14", "--length-mm", "9.5", "--mu", "3.3", "--eta", "0.15"]);
  // the URL keeps the state once the page has written it (history.replaceState)
  await urlWritten(page);
  const url = new URL(page.url());
  assert.equal(url.searchParams.get("k"), "5.2");
  assert.equal(url.searchParams.get("alpha"), "28");
  assert.deepEqual(problems, []);
  await context.close();
});

test("fixed A: the shaker amplitude is held as the frequency changes", async () => {
  const { page, problems, context } = await open("?A=0.08&f=12");
  assert.equal(await page.isChecked("#hold-A"), true);
  await checkAgainstNative(page, ["--freq-hz", "12", "--amplitude-mm", "0.08"]);
  await page.fill("#frequency-value", "25");
  await page.waitForFunction(() => document.getElementById("chart").dataset.state === "ready");
  assert.equal(await page.inputValue("#amplitude-value"), "0.08");
  await checkAgainstNative(page, ["--freq-hz", "25", "--amplitude-mm", "0.08"]);
  assert.deepEqual(problems, []);
  await context.close();
});

test("invalid and unknown URL values are reported and fall back to defaults", async () => {
  const { page, problems, context } = await open("?k=abc&alpha=95&zzz=1&f=30");
  const text = await page.textContent("#messages");
  assert.match(text, /k = 'abc' is not a number; using the default 3\.5 mN·m/);
  assert.match(text, /angle = 95 deg is out of range: allowed 0\.5 to 89 deg/);
  assert.match(text, /unknown URL parameter 'zzz'/);
  assert.equal(await page.inputValue("#stiffness-value"), "3.5");
  assert.equal(await page.inputValue("#angle-value"), "35.2");
  assert.equal(await page.inputValue("#frequency-value"), "30");
  await checkAgainstNative(page, ["--freq-hz", "30", "--eta", "0.1"]);
  assert.deepEqual(problems, []);
  await context.close();
});

for (const id of ["stiffness", "angle", "frequency"]) {
  test(`dragging ${id} changes the chart and the read-outs, which still match the native solver`, async () => {
    const { page, problems, context } = await open();
    const before = await chartPixels(page);
    const beforeSpeed = await value(page, "mean-velocity");
    await dragSlider(page, id, 0.3, 0.55);
    await page.waitForFunction(() => document.getElementById("chart").dataset.state === "ready");
    await afterFrames(page);
    const after = await chartPixels(page);
    assert.notEqual(after, before, "chart pixels changed");
    const afterSpeed = await value(page, "mean-velocity");
    assert.notEqual(afterSpeed, beforeSpeed, "mean speed read-out changed");
    await checkAgainstNative(page, await settingsArgs(page));
    await page.screenshot({ path: join(artifacts, `explorer-drag-${id}.png`), fullPage: true });
    assert.deepEqual(problems, []);
    await context.close();
  });
}

test("the bot canvas changes while playing and not while paused", async () => {
  const { page, problems, context } = await open();
  assert.equal(await page.getAttribute("#play", "aria-pressed"), "true");
  const a = await chartPixels(page, "bot");
  await afterFrames(page, 18); // each frame moves the bot on while it plays
  const b = await chartPixels(page, "bot");
  assert.notEqual(a, b, "frames differ while playing");
  await page.click("#play");
  assert.equal(await page.getAttribute("#play", "aria-pressed"), "false");
  await afterFrames(page); // the frame drawn as the click paused it
  const c = await chartPixels(page, "bot");
  await afterFrames(page, 24); // paused, no frame may move it
  const d = await chartPixels(page, "bot");
  assert.equal(c, d, "frames equal while paused");
  await page.locator("#bot").screenshot({ path: join(artifacts, "explorer-bot.png") });
  assert.deepEqual(problems, []);
  await context.close();
});

test("contact loss is shown on the chart, in the read-outs and in the animation", async () => {
  const { page, problems, context } = await open("?f=13&eta=0.35");
  await checkAgainstNative(page, ["--freq-hz", "13", "--eta", "0.35"]);
  assert.equal(await page.textContent("#mean-velocity"), "contact lost");
  // Here the hybrid model meets a singular touchdown (the CLI's regime_message): once the
  // current point's answer arrives, the sentence says so plainly.
  await page.waitForSelector('#model-limit[data-kind="unbounded-force"]', { timeout: 90000 });
  assert.match(await page.textContent("#sentence"), /unbounded force/);
  await page.screenshot({ path: join(artifacts, "explorer-contact-lost.png"), fullPage: true });
  assert.deepEqual(problems, []);
  await context.close();
});

test("units toggle and hover read-out", async () => {
  const { page, problems, context } = await open();
  const before = await chartPixels(page);
  await page.check("#units-w");
  await page.waitForFunction(() => document.getElementById("chart").dataset.state === "ready");
  await afterFrames(page);
  assert.notEqual(await chartPixels(page), before);
  // the URL follows (history.replaceState, debounced by 250 ms)
  await page.waitForFunction(() => /units=w/.test(location.search), null, { timeout: 5000 });
  const box = await page.locator("#chart").boundingBox();
  await page.mouse.move(box.x + box.width * 0.5, box.y + box.height * 0.5);
  await page.waitForSelector("#hover-readout:not([hidden])");
  const text = await page.textContent("#hover-readout");
  assert.match(text, /f = \d+\.\d\d Hz/);
  assert.match(text, /paper: -?\d/);
  assert.match(text, /full: -?\d/);
  assert.deepEqual(problems, []);
  await context.close();
});

test("a tap on the chart shows its read-out, which stays when the finger lifts", async () => {
  const { page, problems, context } = await open();
  await page.waitForFunction(() => document.getElementById("chart").dataset.state === "ready");
  const box = await page.locator("#chart").boundingBox();
  const at = { clientX: box.x + box.width * 0.4, clientY: box.y + box.height * 0.5, pointerType: "touch", isPrimary: true, bubbles: true };
  // A touch's pointer events as a phone sends them: down, up, then the pointer leaves.
  for (const type of ["pointerdown", "pointerup", "pointerleave"]) {
    await page.dispatchEvent("#chart", type, at);
  }
  await page.waitForSelector("#hover-readout:not([hidden])");
  assert.match(await page.textContent("#hover-readout"), /f = \d+\.\d\d Hz/);
  await afterFrames(page, 3);
  assert.equal(await page.locator("#hover-readout").isVisible(), true, "the read-out stays after the tap");
  // The full model's own crossing is named on the chart like the two formulas' (14.72 Hz
  // at the prototype's eta 0.1, the number #f-inv-full shows).
  await page.waitForFunction(() => /\(full model\) = /.test(document.getElementById("chart").dataset.labels ?? ""), null, { timeout: 30000 });
  const labels = JSON.parse(await page.getAttribute("#chart", "data-labels")).map((l) => l.text);
  const full = labels.find((t) => t.includes("(full model) = "));
  assert.match(full, /= 14\.7\d Hz/, labels.join(" | "));
  await page.waitForFunction(() => document.getElementById("f-inv-full").dataset.value !== "");
  const readout = Number(await page.getAttribute("#f-inv-full", "data-value"));
  // The label rounds to 0.01 Hz what the read-out gives in full.
  assert.ok(Math.abs(readout - Number(full.match(/14\.7\d/)[0])) <= 0.005, `${full} vs #f-inv-full ${readout}`);
  // The check boxes are big enough to hit with a finger: their labels at least 24 px high.
  const heights = await page.$$eval('label:has(> input[type="checkbox"])', (ls) => ls.filter((l) => l.offsetParent !== null).map((l) => l.getBoundingClientRect().height));
  assert.ok(heights.length > 0 && heights.every((h) => h >= 24 - 0.5), JSON.stringify(heights));
  assert.deepEqual(problems, []);
  await context.close();
});

test("an invalid typed value shows an error naming the parameter and keeps the last valid state", async () => {
  const { page, problems, context } = await open();
  const speed = await value(page, "mean-velocity");
  await page.fill("#mass-value", "-4");
  assert.match(await page.textContent("#mass-error"), /mass = -4 g is out of range: allowed 0\.01 to 10000 g/);
  assert.equal(await value(page, "mean-velocity"), speed);
  await page.fill("#stiffness-value", "0.6");
  assert.match(await page.textContent("#stiffness-error"), /collapse/);
  await page.click("#reset");
  assert.equal(await page.textContent("#stiffness-error"), "");
  assert.deepEqual(problems, []);
  await context.close();
});

test("sharp on high-DPI screens: canvases carry device pixels", async () => {
  const ctx = await env.open("", { viewport: { width: 1200, height: 1200 }, deviceScaleFactor: 2 });
  for (const id of ["chart", "bot"]) {
    const [w, cssW] = await ctx.page.evaluate((id) => {
      const c = document.getElementById(id);
      return [c.width, c.getBoundingClientRect().width];
    }, id);
    assert.ok(Math.abs(w - 2 * cssW) <= 2, `#${id}: ${w} device px for ${cssW} CSS px`);
  }
  await ctx.page.locator("#chart").screenshot({ path: join(artifacts, "explorer-chart-2x.png") });
  assert.deepEqual(ctx.problems, []);
  await ctx.context.close();
});
