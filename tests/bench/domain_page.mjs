// Browser benchmark of the whole chart across the sliders' domain (headless Chromium,
// playwright-core); prints one JSON document. Run with `make bench-domain` (which builds
// www/ first), or `node tests/bench/domain_page.mjs [www-dir] [--seed S] [--bots N]`.
//
// A seeded sample of bots as examples/domain_costs.rs draws them (M 2-50 g, L 3-20 mm, mu
// 0.5-20 s/m and k 0.5-20 mN·m log-uniform, alpha 10-60 deg, eta 0.02-1.5; a bot whose
// bristles collapse is drawn again), each under the paper's friction law and with its
// friction limit mu_s (log-uniform 0.2-2), then the prototype at eta = 1.5. For each, on the
// page idle at the prototype, the bot's values are typed into the number fields one after
// another as a user would (each input restarts the curve; the friction limit under
// "More"); from the last input, the time
// until the whole chart is ready: `#chart` data-state "ready" with neither its retry nor its
// hopping pass computing (the contact pass alone: `contact_ms`). Also the points left not
// converged at the interactive effort when the contact pass completed and at the end
// (`#chart[data-not-converged]`). Last, a repeat visit: the page loaded once (its service
// worker installed and its cache filled), then loaded again offline, so that everything
// comes from the service worker's cache: navigation to the first full chart
// (`window.__firstFullChartMs`, REPEAT_VISITS times, median).
import { loadavg } from "node:os";
import { resolve } from "node:path";
import { serve, launch, openPage, www } from "../e2e/harness.mjs";

const args = process.argv.slice(2);
const flag = (name, fallback) => {
  const i = args.indexOf(name);
  return i >= 0 ? Number(args[i + 1]) : fallback;
};
const dir = resolve(args.find((a, i) => !a.startsWith("--") && !args[i - 1]?.startsWith("--")) ?? www);
const SEED = flag("--seed", 1);
const BOTS = flag("--bots", 20);
/** Longest wait for one bot's chart (ms): a bot past it is reported as such. */
const TIMEOUT_MS = 60000;
/** Offline reloads of the repeat-visit figure. */
const REPEAT_VISITS = 5;

/** The xorshift generator of tests/common/coverage_sample.rs (seed 0 taken as 1). */
function xorshift(seed) {
  let s = BigInt(Math.max(1, seed));
  const mask = (1n << 64n) - 1n;
  return (lo, hi) => {
    s ^= (s << 13n) & mask;
    s ^= s >> 7n;
    s ^= (s << 17n) & mask;
    return lo + (hi - lo) * (Number(s >> 11n) / 2 ** 53);
  };
}

/** The bots of the sample, as examples/domain_costs.rs draws them. */
function sample(seed, count) {
  const u = xorshift(seed);
  const logU = (lo, hi) => Math.exp(u(Math.log(lo), Math.log(hi)));
  const bots = [];
  while (bots.length < count) {
    const bot = { M: u(2, 50), L: u(3, 20), mu: logU(0.5, 20), k: logU(0.5, 20), alpha: u(10, 60) };
    const eta = u(0.02, 1.5);
    const mus = logU(0.2, 2);
    // The collapse check of BotParams: a stable loaded equilibrium needs
    // k > M g L / (pi/2 - alpha) at least (the page refuses the rest).
    const alpha = (bot.alpha * Math.PI) / 180;
    if (!(bot.k * 1e-3 > (bot.M * 1e-3 * 9.81 * bot.L * 1e-3) / (Math.PI / 2 - alpha))) continue;
    bots.push({ ...bot, eta, mus });
  }
  return bots;
}

const FIELDS = [["M", "#mass-value"], ["L", "#length-value"], ["mu", "#friction-value"], ["k", "#stiffness-value"], ["alpha", "#angle-value"], ["eta", "#eta-value"], ["mus", "#friction-limit-value"]];

const server = await serve(dir);
const browser = await launch();
const loadBefore = loadavg().map((v) => +v.toFixed(2));

/** From the prototype page, type `bot`'s values; the times to the contact pass and to the whole chart. */
async function measure(bot) {
  const { page, context } = await openPage(browser, server.origin, { viewport: { width: 1280, height: 900 } });
  await page.goto(`${server.origin}/?f=20`);
  await page.waitForSelector('#chart[data-state="ready"]', { timeout: 30000 });
  // The friction limit is under "More" (the page starts with the paper's law).
  if (bot.mus !== null) await page.click("details.more > summary");
  let last = 0;
  for (const [key, selector] of FIELDS) {
    const value = bot[key];
    if (value === null) continue;
    await page.fill(selector, String(+value.toFixed(4)));
    last = await page.evaluate(() => performance.now());
  }
  const poll = (fn) => page.waitForFunction(fn, null, { timeout: TIMEOUT_MS, polling: 20 }).then(() => page.evaluate(() => performance.now()));
  const out = { ...bot };
  try {
    const contact = await poll(() => document.getElementById("chart").dataset.state === "ready");
    out.contact_ms = Math.round(contact - last);
    out.not_converged_after_contact = Number(await page.getAttribute("#chart", "data-not-converged"));
    const whole = await poll(() => {
      const d = document.getElementById("chart").dataset;
      return d.state === "ready" && d.retryState !== "computing" && d.hoppingState !== "computing";
    });
    out.whole_ms = Math.round(whole - last);
    out.not_converged = Number(await page.getAttribute("#chart", "data-not-converged"));
  } catch {
    out.whole_ms = null;
    out.timed_out_after_ms = TIMEOUT_MS;
  }
  await context.close();
  return out;
}

const results = [];
for (const bot of sample(SEED, BOTS)) {
  for (const mus of [null, bot.mus]) results.push(await measure({ ...bot, mus }));
}
const prototype = await measure({ M: 10.5, L: 8, mu: 5, k: 3.5, alpha: 35.2, eta: 1.5, mus: null });

// ---- a repeat visit, everything from the service worker's cache ----------------------------
const { page: rp, context: rc } = await openPage(browser, server.origin, { viewport: { width: 1280, height: 900 } });
await rp.goto(`${server.origin}/?debug=1`);
await rp.waitForFunction(() => window.__firstFullChartMs !== undefined, null, { timeout: 30000 });
await rp.evaluate(() => navigator.serviceWorker.ready);
await rp.reload(); // the service worker now controls the page and has filled its cache
await rp.waitForFunction(() => window.__firstFullChartMs !== undefined, null, { timeout: 30000 });
await rc.setOffline(true);
const repeat = [];
for (let i = 0; i < REPEAT_VISITS; i++) {
  await rp.reload();
  await rp.waitForFunction(() => window.__firstFullChartMs !== undefined, null, { timeout: 30000 });
  repeat.push(Math.round(await rp.evaluate(() => window.__firstFullChartMs)));
}
await rc.close();
await browser.close();
server.close();

const finished = results.filter((r) => r.whole_ms !== null).map((r) => r.whole_ms).sort((a, b) => a - b);
const median = finished[Math.floor(finished.length / 2)];
console.log(JSON.stringify({
  seed: SEED,
  bots: BOTS,
  whole_chart_ms: { median, max: finished[finished.length - 1], within_3_s: finished.filter((t) => t <= 3000).length, of: results.length, timed_out: results.length - finished.length },
  not_converged_points_at_the_end: results.reduce((a, r) => a + (r.not_converged ?? 0), 0),
  not_converged_after_the_contact_pass: results.reduce((a, r) => a + (r.not_converged_after_contact ?? 0), 0),
  points: results.length * 256,
  prototype_eta_1_5: prototype,
  repeat_visit_offline_first_full_chart_ms: { median: [...repeat].sort((a, b) => a - b)[Math.floor(repeat.length / 2)], runs: repeat },
  load_before: loadBefore,
  load_after: loadavg().map((v) => +v.toFixed(2)),
  curves: results,
}, null, 1));
