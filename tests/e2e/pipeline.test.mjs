// End to end: the page built into www/ loads the wasm solver in headless Chromium and
// shows the same inversion frequencies as the native CLI.
import { test } from "node:test";
import assert from "node:assert/strict";
import { join } from "node:path";
import { useBrowser, openPage, nativePoint, relClose, artifacts } from "./harness.mjs";

const env = useBrowser();

test("the page shows f_inv and f_inv_loaded computed by the wasm solver", async () => {
  const { page, problems, foreign, context } = await openPage(env.browser, env.origin);
  await page.goto(env.origin + "/");
  await page.waitForSelector("#f-inv[data-value]", { timeout: 15000 });
  const fInv = Number(await page.getAttribute("#f-inv", "data-value"));
  const fInvLoaded = Number(await page.getAttribute("#f-inv-loaded", "data-value"));
  const native = nativePoint(["--eta", "0.1"]);
  // Same Rust code compiled twice; the closed forms agree to rounding.
  assert.ok(relClose(fInv, native.f_inv_hz, 1e-12), `${fInv} vs ${native.f_inv_hz}`);
  assert.ok(relClose(fInvLoaded, native.f_inv_loaded_hz, 1e-12), `${fInvLoaded} vs ${native.f_inv_loaded_hz}`);
  assert.match(await page.textContent("#f-inv"), /14\.06 Hz/);
  await page.screenshot({ path: join(artifacts, "pipeline.png"), fullPage: true });
  assert.deepEqual(problems, [], "console or page errors");
  assert.deepEqual(foreign, [], "requests to other origins");
  await context.close();
});
