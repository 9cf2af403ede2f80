// Share and export: copy the link or the embed code, download the curves (CSV), the state
// (JSON) and the chart and bot as PNG.
import { $, state } from "./state.js";
import { guarded } from "./solver.js";

/** The page's URL with the current settings (and `embed=1` for the embed code). */
function shareUrl(embed) {
  const base = `${location.origin}${location.pathname}?${state.explorer.query()}`;
  return embed ? `${base}&embed=1` : base;
}

async function copyText(text, what) {
  const out = $("share-output");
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

function download(name, blob) {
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
    const code = `<iframe src="${shareUrl(true)}" width="640" height="480" title="bristlebot explorer" loading="lazy"></iframe>`;
    copyText(code, "The embed code");
  }));
  $("export-csv").addEventListener("click", guarded(() => {
    download("bristlebot-curves.csv", new Blob([state.explorer.curvesCsv()], { type: "text/csv" }));
  }));
  $("export-json").addEventListener("click", guarded(() => {
    download("bristlebot-state.json", new Blob([state.explorer.stateJson()], { type: "application/json" }));
  }));
  for (const [button, canvas, name] of [["export-chart-png", "chart", "bristlebot-chart.png"], ["export-bot-png", "bot", "bristlebot-bot.png"]]) {
    $(button).addEventListener("click", () => {
      $(canvas).toBlob((blob) => blob && download(name, blob), "image/png");
    });
  }
}
