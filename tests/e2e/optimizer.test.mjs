// End-to-end tests of the speed optimiser (`#opt-run`, result in `#optimizer-result`): the
// page's optimum is the CLI's `optimize` (the same search in wasm), is applied by "Apply"
// and starred on the design map; a search can be cancelled; bad ranges are named.
import { test } from "node:test";
import assert from "node:assert/strict";
import { nativeCli, relClose, useBrowser } from "./harness.mjs";

const env = useBrowser();

async function finish({ context, problems, foreign }) {
  assert.deepEqual(problems, [], "console or page errors");
  assert.deepEqual(foreign, [], "requests to other origins");
  await context.close();
}

/** The result line once the search ends. */
async function searched(page) {
  await page.waitForFunction(() => ["solved", "failed", "infeasible"].includes(document.getElementById("optimizer-result").dataset.state), null, { timeout: 120000 });
  return page.$eval("#optimizer-result", (e) => ({ state: e.dataset.state, text: e.textContent, speed: Number(e.dataset.speed), values: JSON.parse(e.dataset.values ?? "{}") }));
}

test("the fastest backward design at 50 Hz is the CLI's, applied by Apply and starred on the map", async () => {
  const ctx = await env.open("?eta=0.1&f=50&mapx=k&mapy=alpha&mapn=16");
  const { page } = ctx;
  await page.waitForSelector("#opt-vary-body tr");
  // The frequency field starts at the current f.
  assert.equal(await page.inputValue("#opt-freq"), "50");
  await page.selectOption("#opt-objective", "max-backward-speed");
  await page.click("#opt-run");
  const r = await searched(page);
  assert.equal(r.state, "solved", r.text);
  const cli = nativeCli(["optimize", "--objective", "max-backward-speed", "--at-freq-hz", "50", "--vary", "stiffness-mnm,alpha-deg", "--eta", "0.1"]);
  // The same search on the same grid in wasm and natively: the answers agree to the
  // simplex's stopping size (1e-4 of each range; k's range is two decades on a log scale,
  // so 5e-4 relative), and the speed, flat at the optimum, far closer.
  const k = cli.values.find((v) => v.key === "k").value;
  const alpha = cli.values.find((v) => v.key === "alpha").value;
  assert.ok(relClose(r.values.k, k, 5e-4), `k ${r.values.k} vs ${k}`);
  assert.ok(Math.abs(r.values.alpha - alpha) < 0.01, `alpha ${r.values.alpha} vs ${alpha}`);
  assert.ok(relClose(r.speed, cli.speed_mm_s, 1e-6), `${r.speed} vs ${cli.speed_mm_s}`);
  assert.ok(cli.speed_mm_s < cli.scan.best_speed_mm_s, "the refinement beats the scan's best grid point");
  assert.match(r.text, /Fastest backward at 50(\.0+)? Hz: 0\.38\d+ mm\/s with k = 17\.\d+ mN·m, α = 28\.\d+°/);
  // The map of k and alpha at 50 Hz stars it (its marks carry the answer's settings).
  await page.waitForFunction(() => JSON.parse(document.getElementById("map").dataset.marked ?? "[]").includes("optimum"), null, { timeout: 60000 });
  const marks = await page.$eval("#map", (c) => JSON.parse(c.dataset.marks));
  const q = new URLSearchParams(marks.find((m) => m.kind === "optimum").query);
  assert.ok(relClose(Number(q.get("k")), r.values.k, 1e-12));
  assert.equal(Number(q.get("f")), 50);
  // A map at another frequency does not: the answer is not one of its designs.
  await page.fill("#frequency-value", "30");
  await page.press("#frequency-value", "Enter");
  await page.waitForFunction(() => document.getElementById("map").dataset.state === "ready" && !JSON.parse(document.getElementById("map").dataset.marked ?? "[]").includes("optimum"), null, { timeout: 120000 });
  // Apply sets both values.
  await page.click("#opt-apply");
  await page.waitForFunction((k) => Math.abs(Number(document.getElementById("stiffness-value").value) - k) / k < 1e-3, r.values.k);
  assert.ok(Math.abs(Number(await page.inputValue("#angle-value")) - r.values.alpha) < 0.01);
  await finish(ctx);
});

test("a search can be cancelled, and bad ranges are named", async () => {
  const ctx = await env.open("?eta=0.3");
  const { page } = ctx;
  await page.waitForSelector("#opt-vary-body tr");
  // Three parameters including eta up to 1.5: a search of several seconds.
  await page.check("#opt-vary-eta");
  assert.ok(await page.isDisabled("#opt-vary-L"), "a fourth parameter cannot be ticked");
  await page.click("#opt-run");
  await page.waitForFunction(() => /scanning the range: \d+ of 512/.test(document.getElementById("optimizer-result").textContent), null, { timeout: 30000 });
  assert.ok(await page.isEnabled("#opt-cancel"));
  await page.click("#opt-cancel");
  assert.equal(await page.getAttribute("#optimizer-result", "data-state"), "cancelled");
  assert.ok(await page.isEnabled("#opt-run"));
  await page.waitForTimeout(300);
  assert.equal(await page.getAttribute("#optimizer-result", "data-state"), "cancelled", "no answer after a cancel");
  // A range outside the parameter's valid range names the parameter, its value and the range.
  await page.uncheck("#opt-vary-eta");
  await page.fill("#opt-from-k", "0");
  await page.click("#opt-run");
  const r = await searched(page);
  assert.equal(r.state, "failed");
  assert.match(r.text, /stiffness = 0 mN·m is out of range: allowed 0\.001 to 100000 mN·m/);
  await finish(ctx);
});
