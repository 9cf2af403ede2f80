// Robustness and security in the browser: hostile URLs, a deliberate wasm panic, the
// Content-Security-Policy, no foreign requests, and a soak test of memory growth.
import { test } from "node:test";
import assert from "node:assert/strict";
import { join } from "node:path";
import { useBrowser, nativePoint, artifacts, afterFrames } from "./harness.mjs";

const env = useBrowser();

/** Open a page that records CSP violations and dialogs (an alert would mean injected script). */
function open(query, viewport = { width: 1280, height: 1400 }) {
  return env.open(query, { viewport }, async (ctx) => {
    ctx.dialogs = [];
    ctx.page.on("dialog", (d) => {
      ctx.dialogs.push(d.message());
      d.dismiss();
    });
    await ctx.page.addInitScript(() => {
      window.__csp = [];
      document.addEventListener("securitypolicyviolation", (e) => window.__csp.push(`${e.violatedDirective} ${e.blockedURI}`));
    });
  });
}

async function finish(ctx) {
  assert.deepEqual(await ctx.page.evaluate(() => window.__csp), [], "CSP violations");
  assert.deepEqual(ctx.dialogs, [], "no script from the URL ran");
  assert.deepEqual(ctx.problems, [], "console or page errors");
  assert.deepEqual(ctx.foreign, [], "requests to other origins");
  await ctx.context.close();
}

const markup = "<img src=x onerror=alert(1)>";
const HOSTILE = [
  [`?k=NaN`, /stiffness = NaN is not a finite number/],
  [`?alpha=Infinity`, /angle = inf is not a finite number/],
  [`?f=-5`, /frequency = -5 Hz is out of range/],
  [`?M=1e308`, /mass = 1e308 g is out of range/],
  [`?L=`, /L = '' is not a number/],
  [`?mu=${encodeURIComponent(markup)}`, /mu = '<img src=x onerror=alert\(1\)>' is not a number/],
  [`?mu=${markup}`, /mu = '<img src=x onerror=alert\(1\)>' is not a number/],
  [`?eta=${"7".repeat(10240)}`, /eta = 7.*e10239 is out of range|eta = inf is not a finite number/],
  [`?k=1&k=2`, /'k' is given more than once/],
  [`?units=${encodeURIComponent("<script>alert(1)</script>")}`, /units = '<script>alert\(1\)<\/script>' is not 'w' or 'mm'/],
  [`?${encodeURIComponent(markup)}=1`, /unknown URL parameter '<img src=x onerror=alert\(1\)>'/],
  [`?k=0.3`, /collapse/],
  [`?A=900&f=100`, /eta|amplitude/],
];

test("hostile URLs leave the page working, name the parameter, and never become HTML", async () => {
  // One page going from URL to URL (a fresh load each time, its CSP record and dialogs
  // watched throughout): thirteen new browser contexts, each compiling the module again,
  // took half a minute of the suite.
  const ctx = await open("");
  const { page } = ctx;
  for (const [query, expected] of HOSTILE) {
    await page.goto(`${env.origin}/${query}`);
    await page.waitForSelector('#chart[data-state="ready"]', { timeout: 30000 });
    const text = await page.textContent("#messages");
    assert.match(text, expected, `${query.slice(0, 60)}: ${text.slice(0, 300)}`);
    assert.ok(await page.isVisible("#messages"));
    assert.equal(await page.locator("img, script:not([src])").count(), 0, "nothing inserted as HTML");
    const html = await page.innerHTML("#messages");
    assert.ok(!html.includes("<img") && !html.includes("<script"), "markup is shown as text");
    // the page still computes: read-outs agree with the native solver for the defaults used
    const v = async (id) => page.inputValue(`#${id}-value`);
    const native = nativePoint(["--freq-hz", await v("frequency"), "--eta", await v("eta"),
      "--stiffness-mnm", await v("stiffness"), "--alpha-deg", await v("angle"), "--mass-g", await v("mass"),
      "--length-mm", await v("length"), "--mu", await v("friction"), "--gravity", await v("gravity")]);
    const got = Number(await page.getAttribute("#f-inv", "data-value"));
    assert.ok(Math.abs(got - native.f_inv_hz) < 1e-9 * native.f_inv_hz);
    assert.deepEqual(await page.evaluate(() => window.__csp), [], `${query.slice(0, 60)}: CSP violations`);
  }
  await finish(ctx);
});

test("the CSP allows no inline script and only wasm-unsafe-eval beyond self", async () => {
  const ctx = await open("");
  const csp = await ctx.page.getAttribute('meta[http-equiv="Content-Security-Policy"]', "content");
  assert.match(csp, /script-src 'self' 'wasm-unsafe-eval';/);
  assert.ok(!csp.includes("unsafe-inline") && !/script-src[^;]*\*/.test(csp));
  assert.equal(await ctx.page.locator("script:not([src])").count(), 0, "no inline scripts");
  const handlers = await ctx.page.evaluate(() => [...document.querySelectorAll("*")].flatMap((el) => [...el.attributes].filter((a) => a.name.startsWith("on")).map((a) => a.name)));
  assert.deepEqual(handlers, [], "no inline event handlers");
  // every preset, with CSP and console watched
  for (const b of await ctx.page.locator(".preset").all()) {
    await b.click();
    await ctx.page.waitForFunction(() => document.getElementById("chart").dataset.state === "ready", null, { timeout: 30000 });
  }
  await finish(ctx);
});

// Same Rust code in wasm and natively; see SAME_CODE in explorer.test.mjs.
const SAME_CODE = 1e-9;

function closeTo(got, expected, what) {
  assert.ok(Math.abs(got - expected) <= SAME_CODE * Math.abs(expected), `${what}: page ${got} vs native ${expected}`);
}

test("a wasm panic shows the error banner and the rest of the page keeps working", async () => {
  const ctx = await open("?debug=1&f=9");
  const { page } = ctx;
  assert.ok(!(await page.isVisible("#error-banner")));
  // Keep the first instance's memory, to check that the restart made a new one.
  assert.equal(await page.evaluate(() => {
    window.__firstMemory = window.bristlebotDebug.wasmMemory();
    window.__firstBuffer = window.__firstMemory.buffer;
    return window.bristlebotDebug.instanceNumber();
  }), 1);
  await page.evaluate(() => window.bristlebotDebug.panic());
  const banner = await page.textContent("#error-banner");
  assert.ok(await page.isVisible("#error-banner"));
  assert.match(banner, /internal error .*deliberate panic from the debug hook/);
  assert.match(banner, /restarted with your last valid settings/);
  assert.equal(await page.inputValue("#frequency-value"), "9", "settings kept");
  // still working: change the frequency and compare with the native solver
  await page.fill("#frequency-value", "23");
  await page.waitForFunction(() => document.getElementById("chart").dataset.state === "ready");
  const native = nativePoint(["--freq-hz", "23", "--eta", "0.1"]);
  const v = Number(await page.getAttribute("#mean-velocity", "data-value"));
  assert.ok(Math.abs(v - native.full.mean_velocity_mm_s) <= 1e-9 * Math.abs(native.full.mean_velocity_mm_s));
  await page.screenshot({ path: join(artifacts, "robustness-panic-banner.png") });
  // The solver runs in a new instance with its own memory, not in the one that trapped.
  const fresh = await page.evaluate(() => {
    const memory = window.bristlebotDebug.wasmMemory();
    return {
      instance: window.bristlebotDebug.instanceNumber(),
      newMemory: memory instanceof WebAssembly.Memory && memory !== window.__firstMemory,
      newBuffer: memory.buffer !== window.__firstBuffer,
      explorer: window.bristlebotDebug.explorer() !== null,
    };
  });
  assert.deepEqual(fresh, { instance: 2, newMemory: true, newBuffer: true, explorer: true });
  // A slider moved after the panic: the new solver's numbers are still the native ones.
  await page.focus("#angle");
  for (let i = 0; i < 5; i++) await page.keyboard.press("ArrowRight");
  assert.equal(await page.inputValue("#angle-value"), "35.7", "the slider moved");
  await page.waitForFunction(() => document.getElementById("chart").dataset.state === "ready");
  const moved = nativePoint(["--freq-hz", "23", "--eta", "0.1", "--alpha-deg", "35.7"]);
  assert.equal(moved.full.contact, true);
  closeTo(Number(await page.getAttribute("#mean-velocity", "data-value")), moved.full.mean_velocity_mm_s, "#mean-velocity");
  closeTo(Number(await page.getAttribute("#f-inv-loaded", "data-value")), moved.f_inv_loaded_hz, "#f-inv-loaded");
  // and the URL follows the new instance's settings
  await page.waitForFunction(() => /alpha=35\.7/.test(location.search) && /f=23/.test(location.search), null, { timeout: 5000 });
  await page.screenshot({ path: join(artifacts, "robustness-after-panic.png"), fullPage: true });
  await finish(ctx);
});

test("more than 3 panics within 5 s: the page no longer restarts and asks for a reload", async () => {
  const ctx = await open("?debug=1&f=9");
  const { page } = ctx;
  for (let n = 1; n <= 3; n++) {
    await page.evaluate(() => window.bristlebotDebug.panic());
    assert.match(await page.textContent("#error-banner"), /restarted with your last valid settings/, `panic ${n}`);
    assert.equal(await page.evaluate(() => window.bristlebotDebug.instanceNumber()), n + 1);
  }
  await page.evaluate(() => window.bristlebotDebug.panic());
  assert.ok(await page.isVisible("#error-banner"));
  assert.match(await page.textContent("#error-banner"), /keeps failing .*please reload the page/);
  assert.equal(await page.evaluate(() => window.bristlebotDebug.explorer()), null, "no solver left running");
  assert.equal(await page.evaluate(() => window.bristlebotDebug.instanceNumber()), 4, "no fifth instance");
  assert.match(await page.textContent("#chart-status"), /stopped: please reload the page/);
  // the page itself stays alive: animation frames still run, inputs do not throw
  await page.fill("#frequency-value", "12");
  await afterFrames(page, 5);
  await page.screenshot({ path: join(artifacts, "robustness-panic-reload.png") });
  await finish(ctx);
});

test("offline, a panic restarts the solver from the cached module and glue", async () => {
  const ctx = await open("?debug=1&f=9");
  const { page, context } = ctx;
  await page.evaluate(() => navigator.serviceWorker.ready);
  await page.reload(); // let the service worker control the page and fill its cache
  await page.waitForSelector('#chart[data-state="ready"]');
  await context.setOffline(true);
  await page.reload();
  await page.waitForSelector('#chart[data-state="ready"]', { timeout: 30000 });
  await page.evaluate(() => window.bristlebotDebug.panic());
  assert.match(await page.textContent("#error-banner"), /restarted with your last valid settings/);
  assert.equal(await page.evaluate(() => window.bristlebotDebug.instanceNumber()), 2);
  await page.fill("#frequency-value", "23");
  await page.waitForFunction(() => document.getElementById("chart").dataset.state === "ready");
  const native = nativePoint(["--freq-hz", "23", "--eta", "0.1"]);
  closeTo(Number(await page.getAttribute("#mean-velocity", "data-value")), native.full.mean_velocity_mm_s, "#mean-velocity");
  await context.setOffline(false);
  await finish(ctx);
});

test("soak: 2000 slider changes and 3000 frames keep JS heap and wasm memory bounded", async () => {
  // Bounds: after a warm-up, the JS heap may grow by at most 8 MB and the wasm memory by at
  // most 4 MB (wasm memory never shrinks, so a leak would show as steady growth).
  const JS_HEAP_GROWTH = 8 * 1024 * 1024;
  const WASM_GROWTH = 4 * 1024 * 1024;
  const ctx = await open("?debug=1");
  const { page } = ctx;
  const cdp = await ctx.context.newCDPSession(page);
  const heap = async () => {
    await cdp.send("HeapProfiler.collectGarbage");
    return (await cdp.send("Runtime.getHeapUsage")).usedSize;
  };
  const drive = (n, offset) => page.evaluate(([n, offset]) => {
    const ids = ["stiffness", "angle", "frequency"];
    for (let i = 0; i < n; i++) {
      const el = document.getElementById(ids[i % 3]);
      const min = Number(el.min), max = Number(el.max);
      el.value = String(min + ((i * 37 + offset) % 100) / 100 * (max - min));
      el.dispatchEvent(new Event("input", { bubbles: true }));
    }
  }, [n, offset]);
  const frames = (n) => page.evaluate((n) => {
    const e = window.bristlebotDebug.explorer();
    const c = document.getElementById("bot");
    for (let i = 0; i < n; i++) e.drawBot(c, i / 60, 20, 10, true, 1, false);
  }, n);
  // Each heap is read once the curve for the last setting is complete (the same state both
  // times) and real animation frames have run after the drawn ones.
  const settled = async () => {
    await page.waitForSelector('#chart[data-state="ready"]', { timeout: 60000 });
    await afterFrames(page, 90);
  };
  await drive(200, 0);
  await frames(300);
  await settled();
  const heap0 = await heap();
  const wasm0 = await page.evaluate(() => window.bristlebotDebug.wasmMemoryBytes());
  const t0 = Date.now();
  await drive(2000, 13);
  await frames(3000);
  await settled();
  const heap1 = await heap();
  const wasm1 = await page.evaluate(() => window.bristlebotDebug.wasmMemoryBytes());
  console.log(`# soak: ${Date.now() - t0} ms; JS heap ${(heap0 / 1e6).toFixed(2)} -> ${(heap1 / 1e6).toFixed(2)} MB; wasm memory ${(wasm0 / 1e6).toFixed(2)} -> ${(wasm1 / 1e6).toFixed(2)} MB`);
  assert.ok(heap1 - heap0 < JS_HEAP_GROWTH, `JS heap grew ${heap1 - heap0} bytes`);
  assert.ok(wasm1 - wasm0 <= WASM_GROWTH, `wasm memory grew ${wasm1 - wasm0} bytes`);
  assert.ok(await page.isVisible("#chart"));
  await finish(ctx);
});
