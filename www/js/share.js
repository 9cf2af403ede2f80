// Share and export: copy the link or the embed code, download the curves (CSV), the state
// (JSON) and the chart and bot as PNG.
import { $, isDark, page, state } from "./state.js";
import { guarded } from "./solver.js";
import { isCompact, showList } from "./charts.js";
import { viewQuery } from "./travel.js";
import { curvesCsv, pinQuery } from "./pins.js";

/**
 * The page's URL with the current settings and chart view, the pinned designs (key `pin`,
 * see src/explorer/pins.rs), and `embed=1` for the embed code; the `theme` of the page
 * when it was forced.
 */
export function shareUrl(embed) {
  const show = showList();
  const extra = `${show ? `&show=${show}` : ""}${pinQuery()}${page.theme ? `&theme=${page.theme}` : ""}`;
  const base = `${location.origin}${location.pathname}?${state.explorer.query()}${viewQuery()}${extra}`;
  return embed ? `${base}&embed=1` : base;
}

/** A new canvas twice the size of `canvas` in device pixels, for a sharper export. */
function doubled(canvas) {
  const c = document.createElement("canvas");
  c.width = canvas.width * 2;
  c.height = canvas.height * 2;
  return c;
}

/** Download `canvas` as a PNG file `name`. */
function downloadPng(canvas, name) {
  canvas.toBlob((blob) => blob && download(name, blob), "image/png");
}



async function copyText(text, what) {
  const out = $("share-output", HTMLTextAreaElement);
  out.value = text;
  try {
    await navigator.clipboard.writeText(text);
    $("share-status").textContent = `${what} copied to the clipboard.`;
  } catch {
    out.focus();
    out.select();
    $("share-status").textContent = `${what} is in the box above: press Ctrl+C (or Cmd+C) to copy it.`;
  }
}

/** Download `blob` as a file `name`. */
export function download(name, blob) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
}

/** Bind the share and export buttons. */
export function bindShare() {
  $("copy-link").addEventListener("click", guarded(() => copyText(shareUrl(false), "The link")));
  $("copy-embed").addEventListener("click", guarded(() => {
    const controls = `&controls=${encodeURIComponent(page.controls ?? "k,alpha,f").replace(/%2C/gi, ",")}`;
    const script = new URL("embed-host.js", location.href.split("?")[0]).href;
    const code = `<iframe data-bristlebot src="${shareUrl(true)}${controls}" width="640" height="480" title="bristlebot explorer" loading="lazy"></iframe>\n<script src="${script}" defer></script>`;
    copyText(code, "The embed code");
  }));
  $("export-csv").addEventListener("click", guarded(() => {
    download("bristlebot-curves.csv", new Blob([curvesCsv()], { type: "text/csv" }));
  }));
  $("export-json").addEventListener("click", guarded(() => {
    download("bristlebot-state.json", new Blob([state.explorer.stateJson()], { type: "application/json" }));
  }));
  $("export-timeseries-csv").addEventListener("click", guarded(() => {
    download("bristlebot-period.csv", new Blob([state.explorer.timeSeriesCsv()], { type: "text/csv" }));
  }));
  $("export-contact-csv").addEventListener("click", guarded(() => {
    download("bristlebot-contact-limit.csv", new Blob([state.explorer.contactLimitCsv()], { type: "text/csv" }));
  }));
  const dpr = () => window.devicePixelRatio || 1;
  $("export-chart-png").addEventListener("click", guarded(() => {
    const chart = $("chart");
    const c = doubled(chart);
    state.explorer.drawChartWith(c, dpr() * 2, isDark(), isCompact(chart), showList(), true);
    downloadPng(c, "bristlebot-chart.png");
  }));
  $("export-bot-png").addEventListener("click", guarded(() => {
    const bot = $("bot");
    const c = doubled(bot);
    state.explorer.drawBotWithCaption(c, state.animationTime, dpr() * 2, isDark());
    downloadPng(c, "bristlebot-bot.png");
  }));
  $("export-chart-svg").addEventListener("click", guarded(() => {
    const chart = $("chart");
    const svg = state.explorer.chartSvg(chart.clientWidth, chart.clientHeight, isDark(), isCompact(chart), showList());
    download("bristlebot-chart.svg", new Blob([svg], { type: "image/svg+xml" }));
  }));
  $("export-bot-svg").addEventListener("click", guarded(() => {
    const bot = $("bot");
    const svg = state.explorer.botSvg(bot.clientWidth, Math.max(bot.clientHeight, 160), state.animationTime, isDark());
    download("bristlebot-bot.svg", new Blob([svg], { type: "image/svg+xml" }));
  }));
}
