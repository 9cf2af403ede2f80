// End-to-end test of the sensitivities table (`#sensitivities`): computed in the design
// worker after the crossings, it equals `bristlebot sensitivities` for the same settings,
// and a change of settings drops it until the new one is computed.
import { test } from "node:test";
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import { join } from "node:path";
import { relClose, root, useBrowser } from "./harness.mjs";

const env = useBrowser();

/** The native CLI's JSON for `bristlebot <args>`. */
function native(args) {
  const exe = join(root, "target", "release", "bristlebot");
  return JSON.parse(execFileSync(exe, args, { encoding: "utf8" }));
}

/** The table's numbers: per row (`base` or the parameter's key) the cells' data-value. */
function tableValues(page) {
  return page.$$eval("#sensitivities-body tr", (rows) =>
    Object.fromEntries(rows.map((tr) => [tr.dataset.parameter, {
      outcome: tr.dataset.outcome ?? "computed",
      cells: Object.fromEntries([...tr.querySelectorAll("td")].map((td) => [td.dataset.key, td.dataset.value === "" ? null : Number(td.dataset.value)])),
    }])));
}

const tableReady = (page) => page.waitForSelector('#sensitivities[data-state="ready"]', { timeout: 90000 });

/** The page's table equals the CLI's JSON (wasm and native: 1e-9 relative). */
function assertSame(table, cli) {
  const close = (a, b, what) => {
    if (b === null) assert.equal(a, null, what);
    else assert.ok(relClose(a, b, 1e-9), `${what}: page ${a}, CLI ${b}`);
  };
  close(table.base.cells.f_inv_loaded_hz, cli.base.f_inv_loaded_hz, "base f_inv,loaded");
  close(table.base.cells.first_crossing_hz, cli.base.first_crossing_hz, "base crossing");
  close(table.base.cells.peak_speed_mm_s, cli.base.peak?.speed_mm_s ?? null, "base peak");
  close(table.base.cells.peak_backward_speed_mm_s, cli.base.peak_backward?.speed_mm_s ?? null, "base backward peak");
  for (const row of cli.rows) {
    const t = table[row.parameter];
    assert.equal(t.outcome, row.outcome, row.parameter);
    if (row.outcome !== "computed") continue;
    for (const key of ["f_inv_loaded_hz", "first_crossing_hz", "peak_speed_mm_s", "peak_backward_speed_mm_s"]) close(t.cells[key], row[key].value, `${row.parameter} ${key}`);
  }
}

test("#sensitivities equals `bristlebot sensitivities`, and follows a change of the bot", async () => {
  const ctx = await env.open("?eta=0.3");
  const { page } = ctx;
  await tableReady(page);
  assertSame(await tableValues(page), native(["sensitivities", "--eta", "0.3"]));
  const text = await page.textContent("#sensitivities-body");
  assert.match(text, /k \+10% \(3\.5 → 3\.85 mN·m\)/);
  assert.match(text, /%\)/);
  // A change of the bot drops the table at once; the new one equals the CLI again.
  // (k first: alpha = 85 deg would collapse the prototype's bristles)
  await page.fill("#stiffness-value", "60");
  await page.press("#stiffness-value", "Enter");
  await page.fill("#angle-value", "85");
  await page.press("#angle-value", "Enter");
  assert.notEqual(await page.getAttribute("#sensitivities", "data-state"), "ready");
  await tableReady(page);
  const table = await tableValues(page);
  assert.equal(table.alpha.outcome, "out_of_range");
  assert.match(await page.textContent('#sensitivities-body tr[data-parameter="alpha"]'), /89/);
  assertSame(table, native(["sensitivities", "--eta", "0.3", "--alpha-deg", "85", "--stiffness-mnm", "60"]));
  assert.deepEqual(ctx.problems, []);
  assert.deepEqual(ctx.foreign, []);
  await ctx.context.close();
});
