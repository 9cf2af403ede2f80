// End-to-end tests of the design tools: the full model's own inversion frequency
// (`#f-inv-full`, computed in a worker after the curve is ready, equal to the CLI's
// `inversion`), its ring on the chart, and the target solver (`#solve-target`), whose
// result the CLI's `point` confirms (a sign change of <w> within 1e-4 Hz of the target).
import { test } from "node:test";
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import { join } from "node:path";
import { nativePoint, relClose, root, useBrowser } from "./harness.mjs";

const env = useBrowser();

/** The native CLI's JSON for `bristlebot <args>`. */
function native(args) {
  const exe = join(root, "target", "release", "bristlebot");
  return JSON.parse(execFileSync(exe, args, { encoding: "utf8" }));
}

async function finish({ context, problems, foreign }) {
  assert.deepEqual(problems, [], "console or page errors");
  assert.deepEqual(foreign, [], "requests to other origins");
  await context.close();
}

const crossingsReady = (page) =>
  page.waitForFunction(() => document.getElementById("f-inv-full").dataset.value !== "", null, { timeout: 60000 });

test("#f-inv-full is the full model's own crossing, as the CLI finds it, with a ring on the chart", async () => {
  const ctx = await env.open("?eta=0.3");
  const { page } = ctx;
  await crossingsReady(page);
  const el = await page.$eval("#f-inv-full", (e) => ({ value: Number(e.dataset.value), all: JSON.parse(e.dataset.all), text: e.textContent }));
  const cli = native(["inversion", "--eta", "0.3"]);
  // The same root finder on the same brackets: the same crossing to 1e-9 relative (the
  // refinement's own width), and the full model's 14.53 Hz between the two closed forms.
  assert.equal(el.all.length, cli.crossings_hz.length);
  assert.ok(relClose(el.value, cli.crossings_hz[0], 1e-9), `${el.value} vs ${cli.crossings_hz[0]}`);
  assert.ok(Math.abs(el.value - 14.53) < 0.005 && el.value > cli.f_inv_hz && el.value < cli.f_inv_loaded_hz);
  assert.match(el.text, /14\.53\d Hz/);
  // The ring on the zero line is a mark no label covers (it is among data-marker-lines).
  await page.waitForFunction(() => JSON.parse(document.getElementById("chart").dataset.markerLines).length >= 3);
  const marks = await page.$eval("#chart", (c) => JSON.parse(c.dataset.markerLines));
  assert.ok(marks.some((m) => Math.abs(m.w - m.h) < 0.5 && m.w > 4), JSON.stringify(marks));
  // A change of the bot drops it until the new curve's crossing is refined.
  await page.fill("#stiffness-value", "5");
  await page.press("#stiffness-value", "Enter");
  await page.waitForFunction(() => document.getElementById("f-inv-full").dataset.value !== "" && Number(document.getElementById("f-inv-full").dataset.value) > 16, null, { timeout: 60000 });
  const k5 = Number(await page.getAttribute("#f-inv-full", "data-value"));
  const cli5 = native(["inversion", "--eta", "0.3", "--stiffness-mnm", "5"]);
  assert.ok(relClose(k5, cli5.crossings_hz[0], 1e-9), `${k5} vs ${cli5.crossings_hz[0]}`);
  await finish(ctx);
});

test("solve for a target: the stiffness that puts the first crossing at 18 Hz, confirmed by the CLI", async () => {
  const ctx = await env.open("?eta=0.3");
  const { page } = ctx;
  await page.fill("#target-f-inv", "18");
  await page.selectOption("#target-param", "k");
  await page.click("#solve-target");
  await page.waitForSelector('#design-result[data-state="solved"]', { timeout: 60000 });
  const k = Number(await page.getAttribute("#design-result", "data-value"));
  const text = await page.textContent("#design-result");
  assert.match(text, /paper's formula/);
  // The page applied it: the stiffness control and the URL show it.
  assert.ok(relClose(Number(await page.inputValue("#stiffness-value")), k, 1e-3));
  // Same answer as the CLI's design, and <w> changes sign within 1e-4 Hz of 18 Hz (point).
  const cli = native(["design", "--target-f-inv-hz", "18", "--solve-for", "stiffness-mnm", "--eta", "0.3"]);
  assert.ok(relClose(k, cli.value, 1e-9), `${k} vs ${cli.value}`);
  const w = (f) => nativePoint(["--stiffness-mnm", String(k), "--freq-hz", String(f), "--eta", "0.3"]).full.mean_w;
  assert.ok(w(18 - 1e-4) * w(18 + 1e-4) < 0);
  // Then the page's own crossing follows at 18 Hz.
  await page.waitForSelector('#chart[data-state="ready"]', { timeout: 30000 });
  await page.waitForFunction(() => Math.abs(Number(document.getElementById("f-inv-full").dataset.value) - 18) < 1e-4, null, { timeout: 60000 });
  await finish(ctx);
});

test("every solution: two stiffnesses cross at 50 Hz, the degenerate one is warned, either can be applied", async () => {
  const ctx = await env.open("?eta=0.1");
  const { page } = ctx;
  await page.fill("#target-f-inv", "50");
  await page.selectOption("#target-param", "k");
  await page.click("#solve-target");
  await page.waitForSelector('#design-result[data-state="solved"]', { timeout: 60000 });
  const cli = native(["design", "--target-f-inv-hz", "50", "--solve-for", "stiffness-mnm", "--eta", "0.1"]);
  assert.equal(cli.solutions.length, 2, JSON.stringify(cli.solutions));
  const items = page.locator("#design-solutions li");
  assert.equal(await items.count(), 2);
  const values = await items.evaluateAll((li) => li.map((l) => Number(l.dataset.value)));
  cli.solutions.forEach((s, i) => assert.ok(relClose(values[i], s.value, 1e-9), `${values[i]} vs ${s.value}`));
  // The soft one lies nearly flat: warned; the stiff one is the answer, applied.
  assert.match(await items.nth(0).textContent(), /Caution: the bristles lie nearly flat/);
  assert.doesNotMatch(await items.nth(1).textContent(), /Caution/);
  assert.ok(relClose(Number(await page.inputValue("#stiffness-value")), cli.value, 1e-3));
  assert.ok(relClose(cli.value, cli.solutions[1].value, 1e-12));
  assert.match(await page.textContent("#design-result"), /2 values of k make the full model cross there/);
  // Apply the other one.
  await items.nth(0).locator("button").click();
  assert.ok(relClose(Number(await page.inputValue("#stiffness-value")), cli.solutions[0].value, 1e-3));
  assert.equal(await items.nth(0).locator("button").textContent(), "Applied");
  await finish(ctx);
});

test("an unreachable target says why and gives the reachable interval", async () => {
  const ctx = await env.open("?eta=0.1");
  const { page } = ctx;
  await page.fill("#target-f-inv", "5");
  await page.selectOption("#target-param", "alpha");
  await page.click("#solve-target");
  await page.waitForSelector('#design-result[data-state="unreachable"]', { timeout: 60000 });
  const text = await page.textContent("#design-result");
  assert.match(text, /5 Hz/);
  assert.match(text, /collapse/);
  const reachable = JSON.parse(await page.getAttribute("#design-result", "data-reachable"));
  assert.ok(Array.isArray(reachable) && reachable.some((f) => f !== null && f > 5), JSON.stringify(reachable));
  // Nothing was changed.
  assert.equal(await page.inputValue("#angle-value"), "35.2");
  await finish(ctx);
});
