// End-to-end tests of the design map (#map): computed in its own worker pool (one worker
// per logical core), coarse 8x8 then 64x64, ready with data-progress 1; its cells equal
// the native CLI's `map` at the same settings; a change of parameter mid-map cancels it
// (the final map is the new one's); the CSV has the CLI's columns; hover and click; no
// long task on the main thread while it computes; screenshots at 1280x800 and 390x844,
// light and dark.
import { test } from "node:test";
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import { readFile } from "node:fs/promises";
import { join } from "node:path";
import { artifacts, root, useBrowser, layoutSettled, passesSettled, valuesWithin } from "./harness.mjs";

const env = useBrowser();

/**
 * Agreement of a page cell's <w> with the CLI's: both continue along the same row at the
 * same interactive effort, but the page's coarse cells are continued along the coarse row
 * and wasm's libm differs from the native one in the last bits, so the two are the same
 * orbit resolved to the interactive tail (1e-8), not the same bits; the CLI's own
 * comparison with `point` (tests/map.rs) holds them to the same 1e-8.
 */
const SAME_MEAN_W = 1e-8;

/** The native CLI's map CSV for `args`, as {header, rows: Map("x,y" -> fields)}. */
function nativeMap(args) {
  const exe = join(root, "target", "release", "bristlebot");
  return parseCsv(execFileSync(exe, ["map", ...args], { encoding: "utf8" }));
}

function parseCsv(text) {
  const [header, ...lines] = text.trim().split("\n");
  const rows = new Map(lines.map((l) => {
    const f = l.split(",");
    return [`${f[0]},${f[1]}`, f];
  }));
  return { header, rows, count: lines.length };
}

async function finish({ context, problems, foreign }) {
  assert.deepEqual(problems, [], "console or page errors");
  assert.deepEqual(foreign, [], "requests to other origins");
  await context.close();
}

const mapReady = (page) => page.waitForSelector('#map[data-state="ready"]', { timeout: 60000 });

async function mapCsv(page) {
  const [d] = await Promise.all([page.waitForEvent("download"), page.click("#export-map-csv")]);
  return parseCsv(await readFile(await d.path(), "utf8"));
}

/** Cells of `page` against `cli` at `keys` ("x,y" as printed): same status and <w>. */
function sameCells(pageMap, cli, keys) {
  for (const key of keys) {
    const got = pageMap.rows.get(key);
    const want = cli.rows.get(key);
    assert.ok(got && want, `cell ${key} in both maps`);
    assert.equal(got[5], want[5], `status at ${key}`);
    if (want[2] === "") assert.equal(got[2], "", `<w> at ${key}`);
    else {
      const [a, b] = [Number(got[2]), Number(want[2])];
      assert.ok(Math.abs(a - b) <= SAME_MEAN_W * Math.abs(b), `<w> at ${key}: page ${a}, CLI ${b}`);
    }
  }
}

/** A few cells across the map: corners, a coarse-pass cell, the resonance band, the inversion. */
function someKeys(cli) {
  const keys = [...cli.rows.keys()];
  return [0, 9 * 64 + 9, 700, 1300, 2047, 2100, 3333, 4095].map((i) => keys[i]);
}

test("the map is ready on every core, 8x8 first, and equals the CLI's map and its CSV", async () => {
  const ctx = await env.open("?mapx=f&mapy=alpha&debug=1", { viewport: { width: 1280, height: 800 }, acceptDownloads: true });
  const { page } = ctx;
  // Progress is seen rising through the coarse pass (64 of 4096 cells) before the end.
  const seen = await page.evaluate(async () => {
    const c = document.getElementById("map");
    const values = new Set();
    while (c.dataset.state !== "ready") {
      values.add(Number(c.dataset.progress));
      await new Promise((ok) => setTimeout(ok, 5));
    }
    return [...values];
  });
  assert.ok(seen.some((p) => p > 0 && p < 1), `progress values ${seen}`);
  assert.equal(await page.getAttribute("#map", "data-progress"), "1");
  const [stats, cores] = await page.evaluate(() => [window.bristlebotMap.stats(), navigator.hardwareConcurrency]);
  assert.equal(stats.poolSize, cores, "one map worker per logical core");
  assert.equal(stats.generations, 1);
  const csv = await mapCsv(page);
  const cli = nativeMap(["--x", "freq-hz:1:60:64", "--y", "alpha-deg:5:75:64", "--eta", "0.1"]);
  assert.equal(csv.header, "freq_hz,alpha_deg,mean_w,mean_velocity_mm_s,n_min,status");
  assert.equal(csv.header, cli.header);
  assert.equal(csv.count, 4096);
  sameCells(csv, cli, someKeys(cli));
  const statuses = new Set([...csv.rows.values()].map((f) => f[5]));
  assert.ok(statuses.has("ok") && statuses.has("contact_lost"), [...statuses].join());
  await finish(ctx);
});

test("a change of parameter mid-map cancels it: the final map is the new one's", async () => {
  const ctx = await env.open("?debug=1", { viewport: { width: 1280, height: 800 }, acceptDownloads: true });
  const { page } = ctx;
  // Start the map, and change the mass as soon as its first cells have arrived.
  const changedAt = await page.evaluate(async () => {
    const sleep = (ms) => new Promise((ok) => setTimeout(ok, ms));
    const c = document.getElementById("map");
    c.scrollIntoView();
    while (!(Number(c.dataset.progress) > 0)) await sleep(1);
    const progress = Number(c.dataset.progress);
    const field = document.getElementById("mass-value");
    field.value = "14";
    field.dispatchEvent(new Event("input", { bubbles: true }));
    return progress;
  });
  assert.ok(changedAt < 1, `the change came while the map computed (at ${changedAt})`);
  await page.waitForFunction(() => window.bristlebotMap.stats().generation === 2);
  await mapReady(page);
  // Nothing of the old map arrives later (and if it did, it would be dropped, not drawn):
  // what must not happen has no state to wait for, so the map is watched for 500 ms.
  const seen = await valuesWithin(page, 500, () => [document.getElementById("map").dataset.state, window.bristlebotMap.stats().generation]);
  assert.deepEqual(seen, [["ready", 2]], "the new map stays ready");
  assert.equal(await page.getAttribute("#map", "data-state"), "ready");
  const stats = await page.evaluate(() => window.bristlebotMap.stats());
  assert.equal(stats.generation, 2);
  const csv = await mapCsv(page);
  const cli = nativeMap(["--x", "freq-hz:1:60:64", "--y", "alpha-deg:5:75:64", "--eta", "0.1", "--mass-g", "14"]);
  const old = nativeMap(["--x", "freq-hz:1:60:64", "--y", "alpha-deg:5:75:64", "--eta", "0.1"]);
  sameCells(csv, cli, someKeys(cli));
  // The new map is not the old one: at the first cells computed, the two bots differ.
  const key = someKeys(cli)[3];
  assert.notEqual(csv.rows.get(key)[2], old.rows.get(key)[2]);
  await finish(ctx);
});

test("the map starts when scrolled into view, keeps its cells when the design moves, reads out and sets a cell", async () => {
  const ctx = await env.open("?debug=1", { viewport: { width: 1280, height: 800 } });
  const { page } = ctx;
  // What must not happen (a map computed out of view) has no state to wait for: the map
  // is watched for 300 ms after the curve is ready, when it would have started.
  const idle = await valuesWithin(page, 300, () => document.getElementById("map").dataset.state);
  assert.deepEqual(idle, ["idle"], "not computed out of view");
  await page.$eval("#map", (c) => c.scrollIntoView());
  await mapReady(page);
  const box = await page.$eval("#map", (c) => {
    const r = c.getBoundingClientRect();
    return { x: r.left, y: r.top, w: r.width, h: r.height };
  });
  // A point in the lower left of the plot: low f, small alpha (forward).
  const at = { x: box.x + box.w * 0.2, y: box.y + box.h * 0.8 };
  await page.mouse.move(at.x, at.y);
  await page.waitForFunction(() => document.getElementById("map-readout").textContent !== "");
  const text = await page.textContent("#map-readout");
  assert.match(text, /^f = [\d.]+ Hz, α = [\d.]+ deg: /);
  assert.match(text, /mm\/s (forward|backward)|contact lost|collapse|converge/);
  await page.mouse.click(at.x, at.y);
  await page.waitForFunction(() => document.getElementById("frequency-value").value !== "21");
  const [f, alpha] = await page.evaluate(() => [Number(document.getElementById("frequency-value").value), Number(document.getElementById("angle-value").value)]);
  const [fs, as] = [text.match(/^f = ([\d.]+)/)[1], text.match(/α = ([\d.]+)/)[1]];
  assert.ok(Math.abs(f - Number(fs)) < 0.01 && Math.abs(alpha - Number(as)) < 0.01, `${f}, ${alpha} vs ${text}`);
  // A new map is what must not happen: watched for 300 ms, its generation must stay.
  const kept = await valuesWithin(page, 300, () => window.bristlebotMap.stats().generation);
  assert.deepEqual(kept, [1], "moving the design within the map keeps its cells");
  assert.equal(await page.getAttribute("#map", "data-state"), "ready");
  // A new pair of parameters is a new map, and in the URL.
  await page.selectOption("#map-y", "k");
  await page.waitForFunction(() => window.bristlebotMap.stats().generation === 2);
  await mapReady(page);
  await page.waitForFunction(() => new URLSearchParams(location.search).get("mapy") === "k");
  await finish(ctx);
});

// The bot's animation is paused (reduced motion) so that what runs on the main thread
// meanwhile is the map's work: its frames' own cost on a loaded two-core machine (where the
// map's two workers take both cores) is the animation's, not the map's; the benchmark
// (tests/bench/web.mjs) counts the long tasks with the animation running.
test("no long task on the main thread while the map computes", async () => {
  const ctx = await env.open("?debug=1", { viewport: { width: 1280, height: 800 }, reducedMotion: "reduce" });
  const { page } = ctx;
  await page.waitForSelector('#contact-chart[data-state="ready"]', { timeout: 60000 });
  await passesSettled(page); // what the page computes after its curve has ended
  const result = await page.evaluate(async () => {
    const sleep = (ms) => new Promise((ok) => setTimeout(ok, ms));
    const longTasks = [];
    const obs = new PerformanceObserver((l) => l.getEntries().forEach((t) => longTasks.push(Math.round(t.duration))));
    obs.observe({ type: "longtask", buffered: false });
    const c = document.getElementById("map");
    c.scrollIntoView();
    const t0 = performance.now();
    while (c.dataset.state !== "computing") await sleep(2);
    while (c.dataset.state !== "ready") await sleep(5);
    const ms = performance.now() - t0;
    await sleep(100);
    obs.disconnect();
    return { longTasks, ms, longSteps: window.bristlebotMap.stats().longSteps };
  });
  const what = `long tasks (ms) while the map computed for ${Math.round(result.ms)} ms, ${result.longSteps} of them the map's steps`;
  assert.deepEqual(result.longTasks, [], what);
  await finish(ctx);
});

test("screenshots of the map at 1280x800 and 390x844, light and dark", async () => {
  for (const [w, h] of [[1280, 800], [390, 844]]) {
    for (const scheme of ["light", "dark"]) {
      const ctx = await env.open("?mapx=f&mapy=alpha", { viewport: { width: w, height: h }, colorScheme: scheme });
      const { page } = ctx;
      await mapReady(page);
      await page.$eval(".map-panel", (s) => s.scrollIntoView());
      await layoutSettled(page, [".map-panel", "#map"]);
      const labels = await page.$eval("#map", (c) => JSON.parse(c.dataset.labels));
      assert.ok(labels.some((l) => l.text.includes("(Hz)")) && labels.some((l) => l.text.includes("(deg)")));
      for (const l of labels) assert.ok(l.x >= 0 && l.y >= 0 && l.x + l.w <= w && l.h >= 12, JSON.stringify(l));
      await page.screenshot({ path: join(artifacts, `map-${w}x${h}-${scheme}.png`) });
      await finish(ctx);
    }
  }
});

test("the map takes a range and a resolution of the user's, keeps them in the link, and spaces k by decades", async () => {
  const ctx = await env.open("?eta=0.1&mapx=k&mapy=alpha&mapn=16", { viewport: { width: 1280, height: 800 }, acceptDownloads: true });
  const { page } = ctx;
  await page.waitForFunction(() => document.getElementById("map-x-from").value !== "", null, { timeout: 60000 });
  // By default each axis spans its slider: k from 0.5 to 50 mN·m, alpha from 5 to 75 deg.
  assert.deepEqual(
    await Promise.all(["#map-x-from", "#map-x-to", "#map-y-from", "#map-y-to"].map((s) => page.inputValue(s))),
    ["0.5", "50", "5", "75"],
  );
  await mapReady(page);
  await page.fill("#map-x-from", "2");
  await page.press("#map-x-from", "Enter");
  await page.fill("#map-x-to", "20");
  await page.press("#map-x-to", "Enter");
  await page.selectOption("#map-points", "32");
  await page.waitForFunction(() => /mapx=k(%3A|:)2(%3A|:)20/.test(location.search) && /mapn=32/.test(location.search), null, { timeout: 20000 });
  await page.waitForFunction(() => document.getElementById("map").dataset.state === "computing", null, { timeout: 20000 });
  await mapReady(page);
  // The cells are the CLI's over the same range, k spaced by the logarithm (2 to 20 in 31
  // equal ratios), alpha evenly.
  const csv = await mapCsv(page);
  const cli = nativeMap(["--x", "stiffness-mnm:2:20:32:log", "--y", "alpha-deg:5:75:32", "--eta", "0.1", "--freq-hz", "21"]);
  assert.equal(csv.count, 32 * 32);
  assert.equal(csv.header, cli.header);
  const ks = [...new Set([...cli.rows.values()].map((f) => Number(f[0])))];
  assert.equal(ks.length, 32);
  assert.ok(Math.abs(ks[1] / ks[0] - 10 ** (1 / 31)) < 1e-12, `k steps by a constant ratio: ${ks.slice(0, 3)}`);
  // The page's k (wasm's powf) and the CLI's agree to the last bits, not to every printed
  // digit: the cells are compared in grid order.
  const [pageRows, cliRows] = [[...csv.rows.values()], [...cli.rows.values()]];
  for (const i of [0, 33, 200, 517, 700, 1023]) {
    const [a, b] = [pageRows[i], cliRows[i]];
    assert.ok(Math.abs(Number(a[0]) / Number(b[0]) - 1) < 1e-12 && a[1] === b[1], `cell ${i}: ${a[0]},${a[1]} vs ${b[0]},${b[1]}`);
    assert.equal(a[5], b[5], `status of cell ${i}`);
    if (b[2] !== "") assert.ok(Math.abs(Number(a[2]) - Number(b[2])) <= SAME_MEAN_W * Math.abs(Number(b[2])), `<w> of cell ${i}: ${a[2]} vs ${b[2]}`);
  }
  // A reload keeps the range and the resolution.
  await page.reload();
  await page.waitForFunction(() => document.getElementById("map-x-from").value === "2", null, { timeout: 60000 });
  assert.equal(await page.inputValue("#map-x-to"), "20");
  assert.equal(await page.inputValue("#map-points"), "32");
  await finish(ctx);
});
