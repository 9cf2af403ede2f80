// End-to-end tests of the orbit family around folds: once the full
// curve is complete a worker follows the branches of the soft weakly damped bot across its
// band (the fold near 7.59 Hz in `#chart[data-folds]`), `#coexistence` names the two
// stable speeds at 7.65 Hz (the CLI's `point --all-orbits` to 1e-6), and moving f up
// across the band then down again shows the bot on different branches at the same f
// (hysteresis). The default bot has no window, so no job and no fold.
import { test } from "node:test";
import assert from "node:assert/strict";
import { nativePoint, relClose, useBrowser } from "./harness.mjs";

const env = useBrowser();

/** A soft weakly damped bot (k 1.5 mN·m, mu 0.5, eta 0.02) with two coexisting orbits, the chart on its band. */
const soft = (f) => `?k=1.5&mu=0.5&eta=0.02&f=${f}&fmin=6&fmax=10`;

/** Count the branch workers the page starts (window.__branchWorkers). */
const countWorkers = ({ context }) => context.addInitScript(() => {
  const Original = window.Worker;
  window.__branchWorkers = 0;
  // Called with `new`, a constructor that returns an object gives that object.
  window.Worker = function CountingWorker(url, options) {
    if (String(url).includes("branches-worker")) window.__branchWorkers += 1;
    return new Original(url, options);
  };
});

async function finish({ context, problems, foreign }) {
  assert.deepEqual(problems, [], "console or page errors");
  assert.deepEqual(foreign, [], "requests to other origins");
  await context.close();
}

/** The CLI's stable orbits' mean speeds (mm/s) at `f` for the soft bot, increasing. */
function cliStableSpeeds(f) {
  const v = nativePoint(["--stiffness-mnm", "1.5", "--mu", "0.5", "--eta", "0.02", "--freq-hz", String(f), "--all-orbits"]);
  return v.orbits.filter((o) => o.stable).map((o) => o.mean_velocity_mm_s);
}

/** Set f through its number field (as typing does) and return the full model's speed. */
async function setF(page, f) {
  await page.fill("#frequency-value", String(f));
  return Number(await page.getAttribute("#mean-velocity", "data-value"));
}

test("soft bot: a fold near 7.59 Hz, and two stable speeds at 7.65 Hz as the CLI's", async () => {
  const ctx = await env.open(soft(7.65), {}, countWorkers);
  const { page } = ctx;
  await page.waitForSelector("#chart[data-folds]", { timeout: 90000 });
  const folds = (await page.getAttribute("#chart", "data-folds")).split(",").map(Number);
  assert.ok(folds.some((f) => Math.abs(f - 7.5937) < 0.015), `folds ${folds}`);
  assert.ok(Number(await page.getAttribute("#chart", "data-branches")) >= 2);
  console.log(JSON.stringify({ wasm_branches_soft_bot_ms: Number(await page.getAttribute("#chart", "data-branches-ms")) }));
  await page.waitForSelector('#coexistence[data-count="2"]', { timeout: 90000 });
  const speeds = JSON.parse(await page.getAttribute("#coexistence", "data-speeds"));
  const cli = cliStableSpeeds(7.65);
  assert.equal(speeds.length, 2);
  assert.equal(cli.length, 2);
  for (let i = 0; i < 2; i += 1) assert.ok(relClose(speeds[i], cli[i], 1e-6), `${speeds} vs ${cli}`);
  const text = await page.textContent("#coexistence");
  assert.match(text, /^two stable motions coexist here: 0\.192 mm\/s and 1\.29 mm\/s; the bot shows /);
  assert.equal(await page.isVisible("#coexistence"), true);
  // The page found the slow one (no previous setting): the text says which.
  assert.match(text, /the slower/);
  assert.equal(await page.evaluate(() => window.__branchWorkers), 1);
  await finish(ctx);
});

/**
 * The sentence of `#coexistence` once it names two coexisting motions and which one the bot
 * shows (the count can arrive before the orbits at f are known, with the sentence still
 * empty: their job runs after the branches').
 */
async function coexistenceText(page) {
  await page.waitForFunction(() => {
    const el = document.getElementById("coexistence");
    return el.dataset.count === "2" && /the bot shows/.test(el.textContent);
  }, null, { timeout: 90000 });
  return page.textContent("#coexistence");
}

test("moving f up across the band and down again shows hysteresis", async () => {
  const ctx = await env.open(soft(7.4));
  const { page } = ctx;
  await page.waitForSelector("#chart[data-folds]", { timeout: 90000 });
  const cli = cliStableSpeeds(7.65);
  const steps = Array.from({ length: 11 }, (_, i) => Math.round((7.4 + 0.05 * i) * 100) / 100);
  const at = {};
  for (const f of steps) {
    const v = await setF(page, f);
    if (f === 7.65) {
      at.up = v;
      at.upText = await coexistenceText(page);
    }
  }
  for (const f of [...steps].reverse()) {
    const v = await setF(page, f);
    if (f === 7.65) {
      at.down = v;
      at.downText = await coexistenceText(page);
    }
  }
  // Up: still on the fast branch continued from below the fold; down: on the slow one.
  assert.ok(relClose(at.up, cli[1], 1e-6), `up ${at.up} vs ${cli}`);
  assert.ok(relClose(at.down, cli[0], 1e-6), `down ${at.down} vs ${cli}`);
  assert.match(at.upText, /continued from your previous setting \(the faster\)/);
  assert.match(at.downText, /continued from your previous setting \(the slower\)/);
  await finish(ctx);
});

test("the default bot: no window, no job, no fold", async () => {
  const ctx = await env.open("", {}, countWorkers);
  const { page } = ctx;
  await page.waitForSelector("#chart[data-folds]", { timeout: 30000 });
  assert.equal(await page.getAttribute("#chart", "data-folds"), "");
  assert.equal(await page.getAttribute("#chart", "data-branches"), "0");
  assert.equal(await page.getAttribute("#coexistence", "data-count"), "1");
  assert.equal(await page.isVisible("#coexistence"), false);
  assert.equal(await page.evaluate(() => window.__branchWorkers), 0);
  await finish(ctx);
});
