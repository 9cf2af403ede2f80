// Ad-hoc: screenshots and label checks (not a test file).
import { serve, launch, openPage } from "./harness.mjs";
const server = await serve();
const browser = await launch();
const [query, w, h, scheme, out] = process.argv.slice(2);
const ctx = await openPage(browser, server.origin, { viewport: { width: Number(w), height: Number(h) }, colorScheme: scheme });
await ctx.page.goto(`${server.origin}/${query}`);
await ctx.page.waitForSelector('#chart[data-state="ready"]', { timeout: 30000 });
await ctx.page.waitForTimeout(1500);
const res = await ctx.page.evaluate(() => {
  const out = {};
  for (const id of ["chart", "contact-chart", "timeseries"]) {
    const c = document.getElementById(id);
    const labels = JSON.parse(c.dataset.labels || "[]");
    const probs = [];
    for (let i = 0; i < labels.length; i++) {
      const a = labels[i];
      if (a.x < -0.5 || a.y < -0.5 || a.x + a.w > c.clientWidth + 0.5 || a.y + a.h > c.clientHeight + 0.5) probs.push(`out: ${a.text}`);
      for (let j = i + 1; j < labels.length; j++) {
        const b = labels[j];
        if (a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h) probs.push(`overlap: ${a.text} / ${b.text}`);
      }
    }
    out[id] = { n: labels.length, probs, size: [c.clientWidth, c.clientHeight] };
  }
  out.notes = document.getElementById("chart-notes").textContent;
  out.etaMax = document.getElementById("eta-max").textContent;
  out.scroll = [document.documentElement.scrollWidth, document.documentElement.scrollHeight];
  return out;
});
console.log(JSON.stringify(res, null, 1));
console.log(ctx.problems);
await ctx.page.screenshot({ path: out, fullPage: false });
for (const [sel, name] of [["#chart", "chart"], ["#contact-chart", "contact"], ["#timeseries", "ts"], ["#bot", "bot"]]) {
  if (await ctx.page.isVisible(sel)) await ctx.page.locator(sel).screenshot({ path: out.replace(".png", `-${name}.png`) });
}
await browser.close();
server.close();
