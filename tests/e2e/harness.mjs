// Shared end-to-end test harness: a static server for www/ on a free loopback port, and
// headless Debian Chromium driven by playwright-core, collecting console and page errors.
// Each test file calls `useBrowser()` once for its server and browser.
import { before, after } from "node:test";
import { createServer } from "node:http";
import { readFile, stat } from "node:fs/promises";
import { extname, join, normalize, resolve, dirname } from "node:path";
import { fileURLToPath } from "node:url";
import { execFileSync } from "node:child_process";
import { mkdirSync } from "node:fs";
import { chromium } from "playwright-core";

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
 * or serve the HTML string `page` at "/" (for a host page on another origin). Records
 * every request path.
 */
export async function serve(dir = www, { prefix = "", page = null } = {}) {
  const requests = [];
  const server = createServer(async (req, res) => {
    const url = new URL(req.url, "http://localhost");
    requests.push(url.pathname);
    if (page !== null) {
      res.writeHead(200, { "content-type": "text/html; charset=utf-8" });
      res.end(page);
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
      const body = await readFile(path);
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

/** Run the native CLI and parse its JSON. */
export function nativePoint(args) {
  const exe = join(root, "target", "release", "bristlebot");
  return JSON.parse(execFileSync(exe, ["point", ...args], { encoding: "utf8" }));
}

/** Whether `a` is within `tol` relative of `b`. */
export function relClose(a, b, tol) {
  return Math.abs(a - b) <= tol * Math.abs(b);
}
