// End-to-end tests of the page where the model meets one of its limits (docs/MODEL.md,
// "Jamming (Painlevé)", "A typical value", "Geometric validity"):
// - under the paper's friction law the prototype shaken hard (12 Hz, eta 1.5) meets a
//   singular touchdown: the read-out says so in one plain sentence, the detail is behind a
//   click, and "Continue with a friction limit" sets mu_s = 0.4 through the controls' path
//   (URL `mus=0.4`), after which the bot hops at the CLI's mean velocity;
// - the preset "A bot that loses contact" hops and drifts;
// - a friction limit above tan of the bristle angle jams the bristles (named as such), and
//   a bristle tipping past horizontal is named too.
// The expected motions are the CLI's `point` at the same settings (the same Rust code
// natively: the page's hybrid motion agrees with it to Newton's tolerance, as in
// hopping.test.mjs). Screenshots go to tests/e2e/artifacts/.
import { test } from "node:test";
import assert from "node:assert/strict";
import { join } from "node:path";
import { useBrowser, nativePoint, relClose, artifacts, urlWritten } from "./harness.mjs";

const env = useBrowser({ axe: true, motion: true });

/**
 * The hybrid model's `<w>` on the page against the CLI's: both come from the same search,
 * started from the same orbit, converged to Newton's tolerance (1e-10 of the state's size),
 * so they agree far inside this bound (hopping.test.mjs uses the same).
 */
const SAME_MOTION = 1e-6;

/** The hybrid search at the current point can take seconds in a shared, loaded machine. */
const HYBRID_TIMEOUT_MS = 90000;

async function finish({ context, problems, foreign }) {
  assert.deepEqual(problems, [], "console or page errors");
  assert.deepEqual(foreign, [], "requests to other origins");
  await context.close();
}

/** The read-outs' state after the current point's answer: the page's own numbers. */
const shownFull = (page) => page.evaluate(() => JSON.parse(window.bristlebotDebug.explorer().stateJson()).readouts.full);

/** The text drawn on canvas `id` (its `data-labels`, a box per word), as one string. */
const labels = async (page, id) => JSON.parse((await page.getAttribute(`#${id}`, "data-labels")) ?? "[]").map((l) => l.text).join(" ");

for (const viewport of [{ width: 1280, height: 800 }, { width: 390, height: 844 }]) {
  test(`${viewport.width}x${viewport.height}: the paper's law shaken hard says so plainly, and one click continues with a friction limit`, async () => {
    const ctx = await env.open("?debug=1&f=12&eta=1.5", { viewport });
    const { page } = ctx;
    const cliPaper = nativePoint(["--freq-hz", "12", "--eta", "1.5"]).full;
    assert.equal(cliPaper.status, "contact_lost");
    assert.match(cliPaper.regime_message, /singular at a touchdown/, "the CLI meets a singular touchdown here");
    await page.waitForSelector('#model-limit[data-kind="unbounded-force"]', { state: "visible", timeout: HYBRID_TIMEOUT_MS });
    const sentence = await page.textContent("#sentence");
    assert.equal(sentence, "Shaken this hard, the paper's friction law asks for an unbounded force: the model has no answer here.");
    assert.doesNotMatch(sentence, /den|S - xi u C|S − ξ u C/);
    assert.equal(await page.textContent("#model-limit-sentence"), sentence, "the same sentence under the bot");
    // The bot and the chart say the same in their words.
    assert.match(await labels(page, "bot"), /asks for an unbounded force/);
    assert.match(await page.textContent("#chart-notes"), /At the current 12 Hz: shaken this hard, the paper's friction law .* Under the bot: continue with a friction limit\./);
    await page.screenshot({ path: join(artifacts, `friction-limit-before-${viewport.width}.png`) });
    // The technical detail is one click away, with the solver's own message.
    assert.equal(await page.isVisible("#model-limit-detail"), false, "the detail is folded");
    await page.click("#model-limit-details summary");
    assert.match(await page.textContent("#model-limit-detail"), /S − ξ u C.*The solver: .*singular at a touchdown/);
    await page.locator("#model-limit").screenshot({ path: join(artifacts, `friction-limit-detail-${viewport.width}.png`) });

    const button = page.locator("#continue-friction-limit");
    assert.ok(await button.isVisible(), "the offer to continue");
    assert.equal(await button.textContent(), "Continue with a friction limit");
    await button.click();
    await page.waitForFunction(() => new URLSearchParams(location.search).get("mus") === "0.4", null, { timeout: 10000 });
    await urlWritten(page);
    assert.equal(await page.inputValue("#friction-limit-value"), "0.4");
    await page.waitForSelector('#direction[data-value="hopping"]', { timeout: HYBRID_TIMEOUT_MS });
    assert.equal(await page.isVisible("#model-limit"), false, "no limit once the bot hops");
    const cli = nativePoint(["--freq-hz", "12", "--eta", "1.5", "--friction-limit", "0.4"]).full;
    assert.equal(cli.regime, "hopping");
    const full = await shownFull(page);
    assert.equal(full.regime, "hopping");
    assert.ok(relClose(full.regime_mean_w, cli.regime_mean_w, SAME_MOTION), `page ${full.regime_mean_w}, CLI ${cli.regime_mean_w}`);
    const speed = cli.regime_mean_velocity_mm_s.toPrecision(3);
    assert.match(await page.textContent("#mean-velocity"), new RegExp(`^hopping: ${speed.replace(".", "\\.")} mm/s`));
    assert.match(await page.textContent("#sentence"), /hops/);
    await page.waitForSelector('#chart[data-state="ready"]', { timeout: 60000 });
    await page.evaluate(() => window.scrollTo(0, 0));
    await page.screenshot({ path: join(artifacts, `friction-limit-after-${viewport.width}.png`) });
    await finish(ctx);
  });
}

test("the preset 'A bot that loses contact' hops and drifts", async () => {
  const ctx = await env.open("?debug=1", { viewport: { width: 1280, height: 800 } });
  const { page } = ctx;
  await page.click("text=A bot that loses contact");
  await page.waitForSelector('#direction[data-value="hopping"]', { timeout: HYBRID_TIMEOUT_MS });
  await page.waitForFunction(() => new URLSearchParams(location.search).get("mus") === "0.4", null, { timeout: 10000 });
  const cli = nativePoint(["--freq-hz", "12", "--eta", "0.4", "--friction-limit", "0.4"]).full;
  assert.equal(cli.regime, "hopping");
  const full = await shownFull(page);
  assert.ok(relClose(full.regime_mean_w, cli.regime_mean_w, SAME_MOTION), `page ${full.regime_mean_w}, CLI ${cli.regime_mean_w}`);
  assert.ok(full.regime_mean_velocity_mm_s > 0, `it drifts forward: ${full.regime_mean_velocity_mm_s} mm/s`);
  assert.match(await page.textContent("#mean-velocity"), /^hopping: [\d.]+ mm\/s \(period 1, in flight \d+%\)$/);
  const flight = await page.evaluate(() => JSON.parse(window.bristlebotDebug.explorer().botFlight()));
  assert.ok(flight.hopping && flight.max_lift_mm > 0, JSON.stringify(flight));
  assert.match(await page.textContent("#preset-note"), /hops/);
  await finish(ctx);
});

// A curve that differs from the last only in mu_s is a curve of its own: typed right after
// another field, the friction limit starts its own sweep job, and the chart completes (its
// id once left mu_s out, so the page kept the previous job and waited forever for points
// that had gone to the previous curve).
test("typing the friction limit right after another field completes the chart", async () => {
  const ctx = await env.open("?debug=1&f=20", { viewport: { width: 1280, height: 800 } });
  const { page } = ctx;
  await page.waitForSelector('#chart[data-state="ready"]', { timeout: 30000 });
  const before = await page.evaluate(() => window.bristlebotDebug.sweepStats().sweepsStarted);
  await page.click("details.more > summary");
  await page.fill("#eta-value", "0.369");
  await page.fill("#friction-limit-value", "1.11");
  await page.waitForFunction(() => {
    const chart = document.getElementById("chart");
    return chart.dataset.state === "ready" && window.bristlebotDebug.explorer().isComplete();
  }, null, { timeout: 30000 });
  assert.equal(await page.evaluate(() => window.bristlebotDebug.sweepsStarted()), before + 2);
  assert.match(await page.evaluate(() => window.bristlebotDebug.explorer().query()), /mus=1\.11/);
  await finish(ctx);
});

test("a friction limit above tan of the bristle angle jams the bristles, and a bristle past horizontal is named", async () => {
  const ctx = await env.open("?debug=1&f=12&eta=0.4&mus=1", { viewport: { width: 1280, height: 800 } });
  const { page } = ctx;
  const cli = nativePoint(["--freq-hz", "12", "--eta", "0.4", "--friction-limit", "1"]).full;
  assert.match(cli.regime_message, /\(jamming\)/, "the CLI's hybrid model jams here");
  await page.waitForSelector('#model-limit[data-kind="jamming"]', { state: "visible", timeout: HYBRID_TIMEOUT_MS });
  assert.equal(await page.textContent("#sentence"), "The bristles wedge against the shaker (jamming): with this much friction (μs ≥ tan of the bristle angle) the model has no motion.");
  assert.equal(await page.isVisible("#continue-friction-limit"), false, "a friction limit is set: nothing to offer");
  // The condition and the values, behind the click.
  const detail = await page.textContent("#model-limit-detail");
  assert.match(detail, /μs ≥ tan\(α \+ φ\)/);
  assert.match(detail, /Here μs = 1\./);
  assert.match(detail, /mu_s = 1 is above tan\(alpha \+ phi\) = 0\.7054/);
  assert.match(await labels(page, "bot"), /jamming/);
  // The slow-motion view says it over the bot at rest.
  await page.click("#view-slow");
  await page.waitForFunction(() => JSON.parse(document.getElementById("bot").dataset.labels ?? "[]").map((l) => l.text).join(" ").includes("(jamming):"));
  await page.locator("#model-limit").screenshot({ path: join(artifacts, "friction-limit-jamming.png") });
  assert.doesNotMatch(await page.textContent("#chart-notes"), /continue with a friction limit/);

  // The prototype at 10 Hz, eta 1.5 with mu_s = 0.4: the bristle would tip to 143 degrees.
  // A navigation, not replaceState and reload: the page writes its own settings into the
  // address as they settle, which may land between the two.
  const tippedUrl = new URL(page.url());
  tippedUrl.search = "?debug=1&f=10&eta=1.5&mus=0.4";
  await page.goto(tippedUrl.href);
  const tipped = nativePoint(["--freq-hz", "10", "--eta", "1.5", "--friction-limit", "0.4"]).full;
  assert.match(tipped.regime_message, /would reach the shaker/);
  await page.waitForSelector('#model-limit[data-kind="bristle-reaches-shaker"]', { state: "visible", timeout: HYBRID_TIMEOUT_MS });
  assert.match(await page.textContent("#sentence"), /^The bristle would tip past horizontal: the body would reach the shaker/);
  assert.match(await page.textContent("#model-limit-detail"), /reaches 14\d\.\d deg/);
  await finish(ctx);
});

test("axe-core finds no serious or critical violations with the limit and its offer shown, light and dark", async () => {
  for (const scheme of ["light", "dark"]) {
    const ctx = await env.open("?f=12&eta=1.5", { viewport: { width: 1280, height: 1400 }, bypassCSP: true, colorScheme: scheme });
    const { page } = ctx;
    await page.waitForSelector('#model-limit[data-kind="unbounded-force"]', { state: "visible", timeout: HYBRID_TIMEOUT_MS });
    await page.click("#model-limit-details summary");
    await page.addScriptTag({ content: env.axe });
    const result = await page.evaluate(async () => {
      const r = await window.axe.run(document, { resultTypes: ["violations"] });
      return r.violations.map((v) => ({ id: v.id, impact: v.impact, nodes: v.nodes.map((n) => n.target.join(" ")).slice(0, 5) }));
    });
    const bad = result.filter((v) => v.impact === "serious" || v.impact === "critical");
    assert.deepEqual(bad, [], `${scheme}: ${JSON.stringify(bad)}`);
    await ctx.context.close();
  }
});
