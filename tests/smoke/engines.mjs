// The three browser engines behind one small interface, so that the smoke steps are the
// same code for each: Chromium (Debian's chromium, playwright-core), Firefox (Debian's
// firefox-esr, puppeteer-core over WebDriver BiDi) and WebKit (Debian's WebKitWebDriver
// driving its MiniBrowser under Xvfb, selenium-webdriver).
//
// `launchEngine(name)` gives `{ name, open(url, {width, height}), close() }`; a page from
// `open` has `evaluate(fn, arg)` (fn runs in the page with one serialisable argument; it
// may return a promise), `waitFor(fn, arg, timeoutMs)` (until fn returns something truthy,
// which it gives back), `screenshot(path)`, `size()` (the inner size) and `close()`.
import { spawn } from "node:child_process";
import { createServer } from "node:net";
import { writeFile } from "node:fs/promises";
import { chromium } from "playwright-core";
import puppeteer from "puppeteer-core";
import { Builder } from "selenium-webdriver";
import { CHROMIUM_ARGS } from "../e2e/harness.mjs";

/** The engines, in the order the suite runs them. */
export const ENGINES = ["chromium", "firefox", "webkit"];

/** Where Debian puts each engine's browser. */
const BINARIES = {
  chromium: process.env.CHROMIUM ?? "/usr/bin/chromium",
  firefox: process.env.FIREFOX ?? "/usr/bin/firefox-esr",
  webkit: process.env.MINIBROWSER ?? "/usr/lib/x86_64-linux-gnu/webkit2gtk-4.1/MiniBrowser",
};

/** How often `waitFor` asks the page again (ms). */
const POLL_MS = 100;

/** Poll `ask()` until it returns something truthy, or fail after `timeoutMs` naming `what`. */
async function poll(ask, timeoutMs, what) {
  const end = Date.now() + timeoutMs;
  let last;
  for (;;) {
    last = await ask();
    if (last) return last;
    if (Date.now() > end) throw new Error(`timed out after ${timeoutMs} ms waiting for ${what}`);
    await new Promise((r) => setTimeout(r, POLL_MS));
  }
}

/**
 * The suite's page over a playwright or puppeteer page (the two share `evaluate(fn, arg)`
 * and `screenshot({path})`), closed by `close`.
 */
function pageOf(page, close) {
  return {
    evaluate: (fn, arg) => page.evaluate(fn, arg),
    waitFor: (fn, arg, timeoutMs) => poll(() => page.evaluate(fn, arg), timeoutMs, fn.toString()),
    screenshot: (path) => page.screenshot({ path }),
    size: () => page.evaluate(() => [innerWidth, innerHeight]),
    close,
  };
}

/** Chromium through playwright-core: one context per page. */
async function chromiumEngine() {
  const browser = await chromium.launch({ executablePath: BINARIES.chromium, args: CHROMIUM_ARGS });
  return {
    name: "chromium",
    async open(url, { width, height }) {
      const context = await browser.newContext({ viewport: { width, height } });
      const page = await context.newPage();
      await page.goto(url);
      return pageOf(page, () => context.close());
    },
    close: () => browser.close(),
  };
}

/** Firefox through puppeteer-core over WebDriver BiDi: one page each, in one profile. */
async function firefoxEngine() {
  const browser = await puppeteer.launch({ browser: "firefox", executablePath: BINARIES.firefox, headless: true });
  return {
    name: "firefox",
    async open(url, { width, height }) {
      const page = await browser.newPage();
      await page.setViewport({ width, height });
      await page.goto(url);
      return pageOf(page, () => page.close());
    },
    close: () => browser.close(),
  };
}

/** `promise`, or a failure naming `what` after `ms` (a driver call that never answers). */
function withTimeout(promise, ms, what) {
  let timer;
  const late = new Promise((_, fail) => {
    timer = setTimeout(() => fail(new Error(`${what}: no answer in ${ms} ms`)), ms);
  });
  return Promise.race([promise, late]).finally(() => clearTimeout(timer));
}

/** How long a WebKit session may take to start, and a page to load (ms). */
const WEBKIT_START_MS = 30000;

/** A free loopback port. */
async function freePort() {
  const server = createServer();
  await new Promise((ok) => server.listen(0, "127.0.0.1", ok));
  const address = server.address();
  const port = typeof address === "object" && address ? address.port : 0;
  await new Promise((ok) => server.close(ok));
  return port;
}

/**
 * WebKit through WebKitWebDriver (under its own Xvfb display) and selenium-webdriver: one
 * MiniBrowser session per page. The window is sized so that the inner size is the one asked.
 */
async function webkitEngine() {
  const port = await freePort();
  const driver = spawn("xvfb-run", ["-a", "-s", "-screen 0 1920x1200x24", "WebKitWebDriver", `--port=${port}`], {
    stdio: "ignore",
    detached: true,
  });
  const server = `http://127.0.0.1:${port}`;
  await poll(() => fetch(`${server}/status`).then((r) => r.ok, () => false), 20000, "WebKitWebDriver to listen");
  const sessions = new Set();
  return {
    name: "webkit",
    async open(url, { width, height }) {
      const session = () =>
        withTimeout(
          new Builder()
            .usingServer(server)
            .withCapabilities({
              browserName: "MiniBrowser",
              "webkitgtk:browserOptions": { binary: BINARIES.webkit, args: ["--automation"] },
            })
            .build(),
          WEBKIT_START_MS,
          "a WebKit session",
        );
      // A MiniBrowser that does not come up is the driver's trouble, not the page's: one
      // more try before the step fails.
      const d = await session().catch(() => session());
      sessions.add(d);
      const run = (fn, arg) =>
        d.executeAsyncScript(
          `const done = arguments[arguments.length - 1];
           Promise.resolve().then(() => (${fn.toString()})(arguments[0]))
             .then((value) => done({ value: value === undefined ? null : value }), (e) => done({ error: String(e && e.stack || e) }));`,
          arg === undefined ? null : arg,
        ).then((r) => {
          if (r && r.error) throw new Error(r.error);
          return r.value;
        });
      await d.manage().setTimeouts({ script: 60000, pageLoad: WEBKIT_START_MS });
      const inner = async () => d.executeScript("return [innerWidth, innerHeight]");
      await d.manage().window().setRect({ width, height });
      const [w, h] = await inner();
      await d.manage().window().setRect({ width: 2 * width - w, height: 2 * height - h });
      await withTimeout(d.get(url), WEBKIT_START_MS + 5000, `WebKit loading ${url}`);
      return {
        evaluate: run,
        waitFor: (fn, arg, timeoutMs) => poll(() => run(fn, arg), timeoutMs, fn.toString()),
        screenshot: async (path) => writeFile(path, Buffer.from(await d.takeScreenshot(), "base64")),
        size: inner,
        close: async () => {
          sessions.delete(d);
          await withTimeout(d.quit(), 10000, "closing a WebKit session").catch(() => {});
        },
      };
    },
    async close() {
      for (const d of sessions) await d.quit().catch(() => {});
      if (driver.pid) process.kill(-driver.pid, "SIGTERM");
    },
  };
}

/** Launch engine `name` (one of ENGINES). */
export async function launchEngine(name) {
  if (name === "chromium") return chromiumEngine();
  if (name === "firefox") return firefoxEngine();
  if (name === "webkit") return webkitEngine();
  throw new Error(`unknown engine '${name}' (use ${ENGINES.join(", ")})`);
}
