// End-to-end tests of pinned designs: pin two designs (two `li` in #pins, two legend
// entries naming what differs), the URL's `pin` round trip on reload (the reloaded page
// computes them once in its worker and shows the same curves), removing a pin, the pins
// in the CSV export, a change of k that recomputes no pin (the pins' records unchanged,
// no worker job), the limit of four, and pinning while the curve still computes.
import { test } from "node:test";
import assert from "node:assert/strict";
import { join } from "node:path";
import { readFile } from "node:fs/promises";
import { artifacts, useBrowser } from "./harness.mjs";

const env = useBrowser();

async function finish({ context, problems, foreign }) {
  assert.deepEqual(problems, [], "console or page errors");
  assert.deepEqual(foreign, [], "requests to other origins");
  await context.close();
}

/** Set the number field `id` to `value` and wait until the new curve is complete. */
async function setAndWait(page, id, value) {
  await page.fill(`#${id}-value`, String(value));
  await page.press(`#${id}-value`, "Enter");
  await page.waitForSelector('#chart[data-state="ready"]', { timeout: 30000 });
}

/** The legend entries drawn on the chart that name a pin. */
async function pinLegend(page) {
  return page.$eval("#chart", (c) => JSON.parse(c.dataset.labels).map((l) => l.text).filter((t) => t.startsWith("pin ")));
}

/** The pin blocks of the CSV export (rows by pin number). */
function pinRows(csv) {
  const rows = new Map();
  const lines = csv.split("\n");
  const start = lines.indexOf("pin,f_hz,mean_w,mean_velocity_mm_s,status");
  if (start < 0) return rows;
  for (const line of lines.slice(start)) {
    if (!/^[1-4],\d/.test(line)) continue;
    const [pin, ...rest] = line.split(",");
    if (!rows.has(pin)) rows.set(pin, []);
    rows.get(pin).push(rest.join(","));
  }
  return rows;
}

const csvOf = (page) => page.evaluate(() => window.bristlebotDebug.explorer().curvesCsvWithPins());

test("pin two designs: list, legend, URL round trip, CSV, removal, and no recomputation", async () => {
  const ctx = await env.open("?debug=1&eta=0.2", { viewport: { width: 1280, height: 800 } });
  const { page } = ctx;
  await page.click("#pin");
  await page.waitForSelector("#pins li");
  await setAndWait(page, "stiffness", 2.5);
  await setAndWait(page, "angle", 40);
  // The first pin is the prototype: it differs from the current design in k and alpha.
  assert.deepEqual(await page.$$eval("#pins li .pin-label", (l) => l.map((e) => e.textContent)), ["pin 1: k 3.5 mN·m, α 35.2°"]);
  await page.click("#pin");
  await page.waitForFunction(() => document.querySelectorAll("#pins li").length === 2);
  await setAndWait(page, "mass", 12);
  const labels = await page.$$eval("#pins li .pin-label", (l) => l.map((e) => e.textContent));
  assert.deepEqual(labels, ["pin 1: k 3.5 mN·m, α 35.2°, M 10.5 g", "pin 2: M 10.5 g"]);
  // Each li has its colour swatch and a remove button; the two colours differ.
  const swatches = await page.$$eval("#pins li .pin-swatch", (l) => l.map((e) => getComputedStyle(e).backgroundColor));
  assert.equal(swatches.length, 2);
  assert.notEqual(swatches[0], swatches[1]);
  assert.equal(await page.locator("#pins li button.pin-remove").count(), 2);
  await page.waitForFunction(() => JSON.parse(document.getElementById("chart").dataset.labels).filter((l) => l.text.startsWith("pin ")).length === 2);
  assert.deepEqual(await pinLegend(page), labels);
  await page.screenshot({ path: join(artifacts, "pins-two-1280.png") });

  // The CSV has a block per pin, documented in its header comment.
  const csv = await csvOf(page);
  assert.match(csv, /# pinned designs: after the curves, one block per pin/);
  assert.match(csv, /# pin 1: k 3\.5 mN·m, α 35\.2°, M 10\.5 g \(pin token eta:0\.2; 256 of 256 frequencies\)/);
  assert.match(csv, /# pin 2: M 10\.5 g \(pin token k:2\.5,alpha:40,eta:0\.2; 256 of 256 frequencies\)/);
  const rows = pinRows(csv);
  assert.equal(rows.get("1").length, 256);
  assert.equal(rows.get("2").length, 256);
  assert.equal(await page.isDisabled("#export-csv"), false);

  // A change of k recomputes no pin: no worker job, the pins' records unchanged.
  const jobsBefore = await page.getAttribute("#pins", "data-jobs");
  await setAndWait(page, "stiffness", 4);
  assert.equal(await page.getAttribute("#pins", "data-jobs"), jobsBefore);
  const after = pinRows(await csvOf(page));
  assert.deepEqual(after.get("1"), rows.get("1"));
  assert.deepEqual(after.get("2"), rows.get("2"));

  // The URL keeps them; a reload computes them once (in the worker) and shows the same curves.
  // (and the current k: the reload below must be of the same settings; the URL follows a
  // change 250 ms later, so waiting for the pins alone raced with the change of k above)
  await page.waitForFunction(() => new URLSearchParams(location.search).get("pin")?.split(";").length === 2 && new URLSearchParams(location.search).get("k") === "4");
  const pin = new URL(page.url()).searchParams.get("pin");
  assert.equal(pin, "eta:0.2;k:2.5,alpha:40,eta:0.2");
  const url = page.url();
  const reloaded = await env.open(url.slice(env.origin.length + 1));
  const p2 = reloaded.page;
  await p2.waitForFunction(() => [...document.querySelectorAll("#pins li")].length === 2 && [...document.querySelectorAll("#pins li")].every((li) => li.dataset.state === "ready"), null, { timeout: 60000 });
  assert.equal(await p2.getAttribute("#pins", "data-jobs"), "2");
  assert.deepEqual(await p2.$$eval("#pins li .pin-label", (l) => l.map((e) => e.textContent)), await page.$$eval("#pins li .pin-label", (l) => l.map((e) => e.textContent)));
  await p2.waitForFunction(() => JSON.parse(document.getElementById("chart").dataset.labels).filter((l) => l.text.startsWith("pin ")).length === 2);
  // The same curves: every pinned sample to 1e-6 of the curve's scale (the page copied its
  // own sweep, the reload solved one share in a worker: the same code and effort).
  const again = pinRows(await csvOf(p2));
  for (const n of ["1", "2"]) {
    const a = after.get(n).map((r) => r.split(","));
    const b = again.get(n).map((r) => r.split(","));
    assert.equal(a.length, b.length);
    const scale = Math.max(...a.map((r) => Math.abs(Number(r[1]) || 0)));
    for (let i = 0; i < a.length; i++) {
      assert.equal(a[i][0], b[i][0]);
      assert.equal(a[i][3], b[i][3], `pin ${n} at ${a[i][0]} Hz`);
      if (a[i][1] !== "") assert.ok(Math.abs(Number(a[i][1]) - Number(b[i][1])) <= 1e-6 * scale, `pin ${n} at ${a[i][0]} Hz`);
    }
  }
  await finish(reloaded);

  // Remove the first: one li, one legend entry, the URL follows.
  await page.click("#pins li:first-child button.pin-remove");
  await page.waitForFunction(() => document.querySelectorAll("#pins li").length === 1);
  assert.match(await page.textContent("#pins li .pin-label"), /^pin 1: k 2\.5 mN·m, M 10\.5 g$/);
  await page.waitForFunction(() => JSON.parse(document.getElementById("chart").dataset.labels).filter((l) => l.text.startsWith("pin ")).length === 1);
  await page.waitForFunction(() => new URLSearchParams(location.search).get("pin") === "k:2.5,alpha:40,eta:0.2");
  assert.equal(pinRows(await csvOf(page)).size, 1);
  await finish(ctx);
});

test("four pins at most, a fifth says the limit; a pin asked for while computing waits", async () => {
  const ctx = await env.open("?debug=1&eta=0.1");
  const { page } = ctx;
  for (const k of [3, 4, 5, 6]) {
    await setAndWait(page, "stiffness", k);
    await page.click("#pin");
  }
  await page.waitForFunction(() => document.querySelectorAll("#pins li").length === 4);
  await setAndWait(page, "stiffness", 7);
  await page.click("#pin");
  await page.waitForFunction(() => /at most 4/.test(document.getElementById("pin-status").textContent));
  assert.equal(await page.locator("#pins li").count(), 4);
  // Free one, change the bot and pin at once: the pin waits for the curve and says so.
  await page.click("#pins li:first-child button.pin-remove");
  await page.fill("#stiffness-value", "8");
  await page.press("#stiffness-value", "Enter");
  await page.click("#pin");
  const said = await page.textContent("#pin-status");
  const state = await page.getAttribute("#chart", "data-state");
  if (state === "computing") assert.match(said, /waits for the full model's curve/);
  await page.waitForFunction(() => document.querySelectorAll("#pins li").length === 4, null, { timeout: 30000 });
  assert.match(await page.textContent("#pins li:last-child .pin-label"), /^pin 4: same as now/);
  await finish(ctx);
});

test("pins in dark and narrow layouts (screenshots)", async () => {
  for (const [name, options] of [
    ["pins-two-1280-dark", { viewport: { width: 1280, height: 800 }, colorScheme: "dark" }],
    ["pins-two-390", { viewport: { width: 390, height: 844 }, deviceScaleFactor: 2 }],
    ["pins-two-390-dark", { viewport: { width: 390, height: 844 }, deviceScaleFactor: 2, colorScheme: "dark" }],
  ]) {
    const ctx = await env.open("?eta=0.2&k=3&pin=k:2.5,alpha:40;M:12", options);
    const { page } = ctx;
    await page.waitForFunction(() => [...document.querySelectorAll("#pins li")].filter((li) => li.dataset.state === "ready").length === 2, null, { timeout: 60000 });
    await page.waitForFunction(() => JSON.parse(document.getElementById("chart").dataset.labels).filter((l) => l.text.startsWith("pin ")).length === 2);
    // No text of the chart overlaps another or leaves the canvas.
    const { labels, w, h } = await page.$eval("#chart", (c) => ({ labels: JSON.parse(c.dataset.labels), w: c.clientWidth, h: c.clientHeight }));
    for (const [i, a] of labels.entries()) {
      assert.ok(a.x >= -0.5 && a.y >= -0.5 && a.x + a.w <= w + 0.5 && a.y + a.h <= h + 0.5, `${a.text} leaves the canvas`);
      for (const b of labels.slice(i + 1)) {
        const overlap = a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
        assert.ok(!overlap, `${a.text} overlaps ${b.text}`);
      }
    }
    await page.locator(".results").screenshot({ path: join(artifacts, `${name}.png`) });
    await page.locator(".pins-panel").screenshot({ path: join(artifacts, `${name}-list.png`) });
    await finish(ctx);
  }
});

test("against another parameter the pins are not drawn, and the notes say why; back to f they are", async () => {
  const ctx = await env.open("?eta=0.2&k=3&pin=k:2.5,alpha:40;M:12", { viewport: { width: 1280, height: 800 } });
  const { page } = ctx;
  await page.waitForFunction(() => JSON.parse(document.getElementById("chart").dataset.labels).filter((l) => l.text.startsWith("pin ")).length === 2, null, { timeout: 60000 });
  await page.selectOption("#x-axis", "k");
  await page.waitForSelector('#chart[data-x="k"][data-state="ready"]', { timeout: 30000 });
  assert.deepEqual(await pinLegend(page), [], "no pin on a chart against k");
  assert.match(await page.textContent("#chart-notes"), /The 2 pinned designs are compared against the shaker frequency/);
  await page.selectOption("#x-axis", "f");
  await page.waitForSelector('#chart[data-x="f"][data-state="ready"]', { timeout: 30000 });
  await page.waitForFunction(() => JSON.parse(document.getElementById("chart").dataset.labels).filter((l) => l.text.startsWith("pin ")).length === 2);
  assert.doesNotMatch(await page.textContent("#chart-notes"), /pinned designs/);
  await finish(ctx);
});
