// Shared end-to-end test harness: a static server for www/ on a free loopback port,
// headless Debian Chromium driven by playwright-core, collecting console and page errors,
// and the waits on the page's states that the tests share (animation frames, a condition
// in the page, a still layout, the URL written, the passes after the curve finished).
// Each test file calls `useBrowser()` once for its server and browser.
import { before, after } from "node:test";
import { createServer } from "node:http";
import { readFile, stat } from "node:fs/promises";
import { extname, join, normalize, resolve, dirname } from "node:path";
import { fileURLToPath } from "node:url";
import { execFileSync } from "node:child_process";
import { mkdirSync } from "node:fs";
import { chromium, errors } from "playwright-core";

const here = dirname(fileURLToPath(import.meta.url));
export const root = resolve(here, "..", "..");
export const www = join(root, "www");
export const artifacts = join(root, "tests", "e2e", "artifacts");
mkdirSync(artifacts, { recursive: true });

const TYPES = {
  ".html": "text/html; charset=utf-8",
  ".js": "text/javascript; charset=utf-8",
  ".mjs": "text/javascript; charset=utf-8",
  ".css": "text/css; charset=utf-8",
  ".wasm": "application/wasm",
  ".json": "application/json",
  ".png": "image/png",
  ".svg": "image/svg+xml",
};

/**
 * Serve `dir` on 127.0.0.1 at a free port, under the URL path `prefix` (e.g. "/sub/path"),
 * or serve the HTML string `page` at "/" (for a host page on another origin). `extra`
 * serves further files by path ({"/x.js": text}); `headScript`, a path, is loaded by a
 * classic script first thing in every HTML page served from `dir` (the smoke suite's
 * recorder); paths matching the RegExp `missing` are answered 404 (worker scripts that do
 * not load). Records every request path.
 */
export async function serve(dir = www, { prefix = "", page = null, extra = {}, headScript = null, missing = null } = {}) {
  const requests = [];
  const server = createServer(async (req, res) => {
    const url = new URL(req.url, "http://localhost");
    requests.push(url.pathname);
    if (page !== null) {
      res.writeHead(200, { "content-type": "text/html; charset=utf-8" });
      res.end(page);
      return;
    }
    if (missing !== null && missing.test(url.pathname)) {
      res.writeHead(404).end("not found");
      return;
    }
    if (Object.hasOwn(extra, url.pathname)) {
      res.writeHead(200, { "content-type": TYPES[extname(url.pathname)] ?? "text/plain; charset=utf-8" });
      res.end(extra[url.pathname]);
      return;
    }
    if (!url.pathname.startsWith(prefix + "/")) {
      res.writeHead(404).end("not found");
      return;
    }
    let path = normalize(join(dir, decodeURIComponent(url.pathname.slice(prefix.length))));
    if (!path.startsWith(dir)) {
      res.writeHead(403).end();
      return;
    }
    try {
      if ((await stat(path)).isDirectory()) path = join(path, "index.html");
      let body = await readFile(path);
      if (headScript !== null && extname(path) === ".html") {
        body = Buffer.from(body.toString("utf8").replace("<head>", `<head>\n  <script src="${headScript}"></script>`));
      }
      res.writeHead(200, { "content-type": TYPES[extname(path)] ?? "application/octet-stream" });
      res.end(body);
    } catch {
      res.writeHead(404).end("not found");
    }
  });
  await new Promise((ok) => server.listen(0, "127.0.0.1", ok));
  const { port } = server.address();
  return { origin: `http://127.0.0.1:${port}`, requests, close: () => server.close() };
}

/** The axe-core source, for injection into a page (contexts need bypassCSP for that). */
export async function axeSource() {
  return readFile(join(root, "node_modules", "axe-core", "axe.min.js"), "utf8");
}

/** Flags for headless Chromium: no sandbox (containers), no GPU, no background traffic. */
export const CHROMIUM_ARGS = [
  "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
  "--disable-background-networking", "--disable-component-update", "--disable-sync",
];

/** Launch headless Chromium (`$CHROMIUM`, else /usr/bin/chromium). */
export async function launch() {
  return chromium.launch({
    executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
    args: CHROMIUM_ARGS,
  });
}

/** A new page that records console errors, page errors and requests to other origins. */
export async function openPage(browser, origin, options = {}) {
  const context = await browser.newContext(options);
  const page = await context.newPage();
  const problems = [];
  const foreign = [];
  page.on("console", (msg) => {
    if (msg.type() === "error" || msg.type() === "warning") problems.push(`console.${msg.type()}: ${msg.text()}`);
  });
  page.on("pageerror", (err) => problems.push(`pageerror: ${err.message}`));
  page.on("request", (req) => {
    const u = req.url();
    if (!u.startsWith(origin) && !u.startsWith("data:") && !u.startsWith("blob:")) foreign.push(u);
  });
  return { context, page, problems, foreign };
}

/**
 * The set-up every e2e file shares: registers node:test `before` (serve www/, launch
 * Chromium, and with `{ axe: true }` read the axe-core source) and `after` (close both)
 * hooks, and returns an object whose getters give them once `before` has run:
 * `browser`, `server`, `origin` (the server's) and `axe`. Its `open(query, options, setup)`
 * opens a new page (context options `options`), runs `setup(ctx)` if given, goes to
 * `origin/query` and waits until the full-model chart is ready; it returns the context of
 * `openPage`.
 *
 * Its pages prefer reduced motion unless `motion` is set (or a test's `options` say
 * otherwise): the bot then starts paused, as it does for a visitor who asks for reduced
 * motion, and does not draw a frame 60 times a second beside the test. The files that
 * check the animation itself (explorer, hopping, teaching, tracking, travel) set `motion`.
 */
export function useBrowser({ axe = false, motion = false } = {}) {
  const env = { server: null, browser: null, axe: null };
  before(async () => {
    env.server = await serve();
    env.browser = await launch();
    if (axe) env.axe = await axeSource();
  });
  after(async () => {
    await env.browser?.close();
    env.server?.close();
  });
  return {
    get browser() {
      return env.browser;
    },
    get server() {
      return env.server;
    },
    get origin() {
      return env.server.origin;
    },
    get axe() {
      return env.axe;
    },
    async open(query = "", options = {}, setup = null) {
      const motionOption = { reducedMotion: motion ? "no-preference" : "reduce" };
      const ctx = await openPage(env.browser, env.server.origin, { ...motionOption, ...options });
      if (setup) await setup(ctx);
      await ctx.page.goto(`${env.server.origin}/${query}`);
      await ctx.page.waitForSelector('#chart[data-state="ready"]', { timeout: 30000 });
      return ctx;
    },
  };
}

/** Run the native CLI's command `args[0]` with the rest of `args`, and parse its JSON. */
export function nativeCli(args) {
  const exe = join(root, "target", "release", "bristlebot");
  return JSON.parse(execFileSync(exe, args, { encoding: "utf8" }));
}

/** Run the native CLI and parse its JSON. */
export function nativePoint(args) {
  const exe = join(root, "target", "release", "bristlebot");
  return JSON.parse(execFileSync(exe, ["point", ...args], { encoding: "utf8" }));
}

/** Whether `a` is within `tol` relative of `b`. */
export function relClose(a, b, tol) {
  return Math.abs(a - b) <= tol * Math.abs(b);
}

/**
 * Resolve once `n` animation frames of `page` have begun after this call (rejected if they
 * have not within `timeout` ms). The page does its drawing in its own frame callbacks (and
 * the tasks they post), so after two frames a change of state made before the call has
 * been drawn; while the animation plays, each frame moves the bot on, and while it is
 * paused, none does.
 */
export function afterFrames(page, n = 2, { timeout = 30000 } = {}) {
  return page.evaluate(([n, timeout]) => new Promise((ok, fail) => {
    const timer = setTimeout(() => fail(new Error(`${n} animation frames did not run within ${timeout} ms`)), timeout);
    let left = n;
    const frame = () => {
      left -= 1;
      if (left > 0) requestAnimationFrame(frame);
      else {
        clearTimeout(timer);
        ok();
      }
    };
    if (left > 0) requestAnimationFrame(frame);
    else ok();
  }), [n, timeout]);
}

/**
 * Wait until `fn(arg)` is truthy in the page (checked every `polling` ms, or every frame
 * with "raf"); resolve true, or false once `timeout` ms have passed, so that the assertion
 * that follows gives its own message. Errors other than the time-out are thrown.
 */
export async function waitUntil(page, fn, arg, { timeout = 10000, polling = "raf" } = {}) {
  try {
    await page.waitForFunction(fn, arg, { timeout, polling });
    return true;
  } catch (err) {
    if (err instanceof errors.TimeoutError) return false;
    throw err;
  }
}

/**
 * Wait until the layout is still: the document's scroll size and the box (and, for a
 * canvas, the backing size) of each of `selectors` unchanged over `frames` frames in a row.
 * The page sizes its stage and canvases over its first frames after a change; at most
 * `maxFrames` are watched, then the assertions that follow judge the layout as it is.
 */
export function layoutSettled(page, selectors = ["#chart", "#bot"], { frames = 5, maxFrames = 600 } = {}) {
  return page.evaluate(async ([selectors, frames, maxFrames]) => {
    const frame = () => new Promise((ok) => requestAnimationFrame(ok));
    const snapshot = () => JSON.stringify([
      document.documentElement.scrollWidth,
      document.documentElement.scrollHeight,
      ...selectors.map((s) => {
        const el = document.querySelector(s);
        if (el === null) return null;
        const r = el.getBoundingClientRect();
        return [r.x, r.y, r.width, r.height, el.width ?? null, el.height ?? null];
      }),
    ]);
    let last = snapshot();
    for (let still = 0, seen = 0; still < frames && seen < maxFrames; seen++) {
      await frame();
      const now = snapshot();
      still = now === last ? still + 1 : 0;
      last = now;
    }
  }, [selectors, frames, maxFrames]);
}

/** The URL keys the page's (debounced) writer always writes: every setting and the units. */
const WRITTEN_KEYS = ["k", "alpha", "f", "M", "L", "mu", "g", "units"];

/**
 * Wait until the page has written its state into the URL (history.replaceState, debounced):
 * the query then holds every setting. For pages opened without some of these keys.
 */
export function urlWritten(page, { timeout = 10000 } = {}) {
  return page.waitForFunction((keys) => {
    const q = new URLSearchParams(location.search);
    return keys.every((k) => q.has(k));
  }, WRITTEN_KEYS, { timeout });
}

/**
 * Wait until the work the page starts after its full-model curve has ended, for a test that
 * then measures the main thread: the curve and the contact-limit panel ready, no retry,
 * hybrid or hopping pass computing, the sensitivities computed (or failed) and the design
 * solve not running; then a few frames for the drawings that follow the last answers. For
 * the full page (the embed computes no sensitivities: the wait would time out).
 */
export async function passesSettled(page, { timeout = 60000 } = {}) {
  await page.waitForFunction(() => {
    const data = (id) => document.getElementById(id)?.dataset ?? {};
    const chart = data("chart");
    const direction = data("direction");
    return chart.state === "ready"
      && data("contact-chart").state === "ready"
      && chart.retryState !== "computing" && chart.hoppingState !== "computing"
      && direction.retry !== "computing" && direction.hybrid !== "computing"
      && !["waiting", "computing"].includes(data("sensitivities").state)
      && data("design-result").state !== "solving";
  }, null, { timeout, polling: 50 });
  await afterFrames(page, 5);
}

/**
 * Wait until the travel view's clock (`#bot` `data-elapsed-s`, real time shown) has run for
 * `wallSeconds` of its time-lapse (`data-speedup` real seconds per wall-clock second). The
 * page advances that clock frame by frame, so this waits as long as the frames need.
 */
export function travelShown(page, wallSeconds, { timeout = 30000 } = {}) {
  return page.waitForFunction((s) => {
    const d = document.getElementById("bot").dataset;
    return Number(d.elapsedS) >= s * Number(d.speedup);
  }, wallSeconds, { timeout });
}

/**
 * Read `probe(arg)` in the page on every frame for `ms` milliseconds and return the
 * distinct values it took, in order. For the checks that something does NOT happen (a
 * restart, a late message): there is no state to wait for, only a time within which the
 * page would have done it, so each caller says what that time is.
 */
export async function valuesWithin(page, ms, probe, arg) {
  const seen = [];
  const end = Date.now() + ms;
  for (;;) {
    const value = JSON.stringify(await page.evaluate(probe, arg));
    if (seen.at(-1) !== value) seen.push(value);
    if (Date.now() >= end) return seen.map((v) => JSON.parse(v));
    await afterFrames(page, 1);
  }
}
