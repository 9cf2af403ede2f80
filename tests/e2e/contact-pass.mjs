// What `#chart` showed the moment its contact pass completed (`data-state` turned "ready"),
// before the sweep workers' retry pass solves its not-converged points again as the CLI
// does (docs/MODEL.md, "The page's retry pass"): the tests whose case is a gap of the
// interactive sweep check that chart (and the current point's read-outs as the interactive
// effort left them, see KEEP). The page sets `data-state` and draws the completed
// chart in one task, and a MutationObserver's callback runs right after that task, so the
// snapshot is that drawing; with several workers one may have retried a few of its points
// by then (the known bot has about 200 to retry, 0.1 s to seconds each).

/**
 * An init script keeping that moment's chart as `window.__contactPassChart`, and the
 * current point's read-outs as the interactive effort left them: the page's own request to
 * solve a not-converged current point again as the CLI does (a "retry" job to
 * hopping-worker.js, www/js/hopping-point.js) is held back, so that `#direction` and the
 * panels keep saying "not converged" (with `data-retry="computing"`) while a test reads
 * them (tests/e2e/retry_point.test.mjs checks the answer that follows).
 */
const KEEP = `{
  const Original = window.Worker;
  window.Worker = class extends Original {
    constructor(url, options) {
      super(url, options);
      this.holdRetry = String(url).includes("hopping-worker.js");
    }
    postMessage(message, transfer) {
      if (this.holdRetry && message?.kind === "retry") return;
      if (transfer === undefined) super.postMessage(message);
      else super.postMessage(message, transfer);
    }
  };
}
new MutationObserver((_, observer) => {
  const chart = document.getElementById("chart");
  if (chart?.dataset.state !== "ready") return;
  observer.disconnect();
  window.__contactPassChart = {
    labels: JSON.parse(chart.dataset.labels ?? "[]").map((l) => l.text),
    notes: document.getElementById("chart-notes")?.textContent ?? "",
    notConverged: Number(chart.dataset.notConverged),
    csv: window.bristlebotDebug?.explorer().curvesCsv() ?? null,
  };
}).observe(document, { subtree: true, attributes: true, attributeFilter: ["data-state"] });`;

/** A `setup` for `env.open` that keeps the chart of the contact pass (see above). */
export function keepContactPassChart(ctx) {
  return ctx.context.addInitScript(KEEP);
}

/** The chart kept by `keepContactPassChart`: {labels, notes, notConverged, csv}. */
export async function contactPassChart(page) {
  await page.waitForFunction(() => window.__contactPassChart !== undefined);
  return page.evaluate(() => window.__contactPassChart);
}
