// End-to-end tests of the chart against any parameter (`#x-axis`, URL key `x`): against
// the stiffness k the chart carries `data-x="k"`, becomes ready, and its full-model values
// are the CLI's (`curve --vary` and `point`) at the same k to the interactive tolerance;
// the soft end where the bristles collapse is a gap with its reason; `x` round-trips
// through the URL; back to f the frequency chart is restored.
import { test } from "node:test";
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import { join } from "node:path";
import { artifacts, nativePoint, root, useBrowser } from "./harness.mjs";

const env = useBrowser();

/** The interactive sweep's accuracy: `<w>` to 1e-6 of the curve's scale (as the sweep tests). */
const INTERACTIVE = 1e-6;

/** The CSV's header and rows (comment lines skipped), each row as a map of its columns. */
function table(csv) {
  const lines = csv.trim().split("\n").filter((l) => !l.startsWith("#"));
  const header = lines[0].split(",");
  const rows = lines.slice(1).map((l) => {
    const cells = l.split(",");
    return Object.fromEntries(header.map((h, i) => [h, cells[i]]));
  });
  return { header, rows };
}

async function finish({ context, problems, foreign }) {
  assert.deepEqual(problems, [], "console or page errors");
  assert.deepEqual(foreign, [], "requests to other origins");
  await context.close();
}

const chartAgainst = (page, x) =>
  page.waitForSelector(`#chart[data-x="${x}"][data-state="ready"]`, { timeout: 60000 });

test("against k: data-x, a ready chart whose full model is the CLI's at the same k, the collapse gap", async () => {
  const ctx = await env.open("?debug=1&f=12&eta=0.1");
  const { page } = ctx;
  assert.equal(await page.getAttribute("#chart", "data-x"), "f");
  await page.selectOption("#x-axis", "k");
  await chartAgainst(page, "k");
  const csv = await page.evaluate(() => window.bristlebotDebug.explorer().curvesCsv());
  const { header, rows } = table(csv);
  assert.equal(header[0], "stiffness_mnm");
  // The slider's range, 0.5-50 mN·m; below about 0.86 mN·m the prototype's bristles
  // collapse: those values are a gap, explained under the chart, not an error.
  const ks = rows.map((r) => Number(r.stiffness_mnm));
  assert.ok(ks[0] > 0.8 && ks[0] < 1.1 && ks.at(-1) === 50, `${ks[0]} .. ${ks.at(-1)}`);
  const notes = await page.textContent("#chart-notes");
  assert.match(notes, /No valid bot at k = 0\.5–/);
  assert.match(notes, /collapse/);
  assert.equal(await page.textContent("#error-banner"), "");
  // The labels name k and its current value, no f-only markers.
  const labels = JSON.parse(await page.getAttribute("#chart", "data-labels")).map((l) => l.text);
  assert.ok(labels.includes("k = 3.5 mN·m"), JSON.stringify(labels));
  assert.ok(labels.some((t) => t.startsWith("bristle stiffness k (mN·m)") || t === "k (mN·m)"), JSON.stringify(labels));
  assert.ok(!labels.some((t) => t.includes("inv")), JSON.stringify(labels));
  // #f-inv-full stays frequency-based and says so (once the design tools see the new curve).
  await page.waitForFunction(() => /with f on the chart's x axis/.test(document.getElementById("f-inv-full").textContent), null, { timeout: 30000 });
  assert.equal(await page.getAttribute("#f-inv-full", "data-value"), "");

  // The page's values against the CLI's: `curve --vary` over the page's own last points
  // (the same k, evenly spaced) and `point` at a few.
  const ok = rows.filter((r) => r.status === "ok");
  assert.ok(ok.length > 200, `${ok.length} points in contact`);
  const scale = Math.max(...ok.map((r) => Math.abs(Number(r.mean_w))));
  const close = (page, cli, what) =>
    assert.ok(Math.abs(page - cli) <= INTERACTIVE * scale, `${what}: page ${page}, CLI ${cli}`);
  const tail = rows.slice(-6);
  const exe = join(root, "target", "release", "bristlebot");
  const cliCsv = execFileSync(exe, [
    "curve", "--vary", "stiffness-mnm", "--from", tail[0].stiffness_mnm, "--to", tail.at(-1).stiffness_mnm,
    "--points", String(tail.length), "--freq-hz", "12", "--eta", "0.1",
  ], { encoding: "utf8" });
  const cli = table(cliCsv).rows;
  tail.forEach((r, i) => {
    assert.ok(Math.abs(Number(cli[i].stiffness_mnm) - Number(r.stiffness_mnm)) < 1e-12);
    assert.equal(cli[i].status, r.status);
    close(Number(r.mean_w), Number(cli[i].mean_w), `k = ${r.stiffness_mnm}`);
  });
  for (const r of [ok[0], ok[40], ok[120], ok.at(-60)]) {
    const p = nativePoint(["--stiffness-mnm", r.stiffness_mnm, "--freq-hz", "12", "--eta", "0.1"]);
    assert.equal(p.full.status, "ok");
    close(Number(r.mean_w), p.full.mean_w, `k = ${r.stiffness_mnm}`);
  }
  // Moving k only moves the marker: the same curve, no new sweep.
  const id = await page.evaluate(() => window.bristlebotDebug.explorer().fullCurveId());
  await page.fill("#stiffness-value", "7");
  await page.press("#stiffness-value", "Enter");
  await page.waitForFunction(() => JSON.parse(document.getElementById("chart").dataset.labels).some((l) => l.text === "k = 7 mN·m"));
  assert.equal(await page.evaluate(() => window.bristlebotDebug.explorer().fullCurveId()), id);
  await page.screenshot({ path: join(artifacts, "xaxis-k-1280.png") });
  await finish(ctx);
});

test("against the friction limit: a ready chart whose full model is the CLI's at the same mu_s", async () => {
  const ctx = await env.open("?debug=1&f=10&eta=0.35");
  const { page } = ctx;
  await page.selectOption("#x-axis", "mus");
  await chartAgainst(page, "mus");
  const csv = await page.evaluate(() => window.bristlebotDebug.explorer().curvesCsv());
  const { header, rows } = table(csv);
  assert.equal(header[0], "friction_limit");
  // The slider's range, 0.1-2; at 10 Hz and eta 0.35 the prototype stays in contact over it.
  const limits = rows.map((r) => Number(r.friction_limit));
  assert.ok(limits[0] === 0.1 && limits.at(-1) === 2, `${limits[0]} .. ${limits.at(-1)}`);
  const ok = rows.filter((r) => r.status === "ok");
  assert.ok(ok.length > 200, `${ok.length} points in contact`);
  const scale = Math.max(...ok.map((r) => Math.abs(Number(r.mean_w))));
  const close = (page, cli, what) =>
    assert.ok(Math.abs(page - cli) <= INTERACTIVE * scale, `${what}: page ${page}, CLI ${cli}`);
  const exe = join(root, "target", "release", "bristlebot");
  const tail = rows.slice(-6);
  const cli = table(execFileSync(exe, [
    "curve", "--vary", "friction-limit", "--from", tail[0].friction_limit, "--to", tail.at(-1).friction_limit,
    "--points", String(tail.length), "--freq-hz", "10", "--eta", "0.35",
  ], { encoding: "utf8" })).rows;
  tail.forEach((r, i) => {
    assert.equal(cli[i].status, r.status);
    close(Number(r.mean_w), Number(cli[i].mean_w), `mu_s = ${r.friction_limit}`);
  });
  for (const r of [ok[0], ok[60], ok.at(-1)]) {
    const p = nativePoint(["--friction-limit", r.friction_limit, "--freq-hz", "10", "--eta", "0.35"]);
    assert.equal(p.full.status, "ok");
    close(Number(r.mean_w), p.full.mean_w, `mu_s = ${r.friction_limit}`);
  }
  // The law matters here: a low limit drifts otherwise than a high one.
  assert.ok(Math.abs(Number(ok[0].mean_w) - Number(ok.at(-1).mean_w)) > 0.01 * scale);
  assert.match(await page.textContent("#chart-title"), /against friction limit/);
  // Without a limit set (the paper's law) the current value is named as absent.
  assert.match(await page.textContent("#chart-notes"), /The current μs = none is outside the chart's 0\.1–2/);
  await page.screenshot({ path: join(artifacts, "xaxis-mus-1280.png") });
  await finish(ctx);
});

test("x round-trips through the URL, and back to f restores the frequency chart", async () => {
  const ctx = await env.open("?f=12&eta=0.1&x=alpha", { viewport: { width: 390, height: 844 } });
  const { page } = ctx;
  await chartAgainst(page, "alpha");
  assert.equal(await page.inputValue("#x-axis"), "alpha");
  assert.match(await page.textContent("#chart-title"), /against bristle angle α/);
  await page.screenshot({ path: join(artifacts, "xaxis-alpha-390.png"), fullPage: false });
  // The URL keeps x (written after a change, debounced).
  await page.selectOption("#x-axis", "k");
  await chartAgainst(page, "k");
  await page.waitForFunction(() => new URLSearchParams(location.search).get("x") === "k");
  const url = page.url();
  await page.goto(url);
  await chartAgainst(page, "k");
  assert.equal(await page.inputValue("#x-axis"), "k");
  await page.screenshot({ path: join(artifacts, "xaxis-k-390.png") });
  // Back to f: the frequency chart, its current-f marker, x gone from the URL.
  await page.selectOption("#x-axis", "f");
  await chartAgainst(page, "f");
  await page.waitForFunction(() => !new URLSearchParams(location.search).has("x"));
  const labels = JSON.parse(await page.getAttribute("#chart", "data-labels")).map((l) => l.text);
  assert.ok(labels.includes("f = 12.00 Hz"), JSON.stringify(labels));
  assert.match(await page.textContent("#chart-title"), /against shaker frequency/);
  await page.waitForFunction(() => document.getElementById("f-inv-full").dataset.value !== "", null, { timeout: 60000 });
  // A bad x in the link is reported and the frequency chart shown.
  await page.goto(url.replace("x=k", "x=gravity"));
  await chartAgainst(page, "f");
  assert.match(await page.textContent("#messages"), /x = 'gravity' is not one of/);
  await finish(ctx);
});
