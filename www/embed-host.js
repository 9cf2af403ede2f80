// bristlebot's host script, for a page that embeds the explorer in an iframe: include it
// once (`<script src=".../embed-host.js" defer></script>`) and mark each frame with
// `data-bristlebot`. When such a frame is ready (`bristlebot:ready`) it asks it to grow
// (`bristlebot:grow`) and then sizes it to the content height it posts
// (`bristlebot:height`); a frame whose src says `fit=frame` keeps its own height and fits
// its content to it. It reads nothing else; the explorer's host API (`bristlebot:set`,
// `bristlebot:get` and the events, in the README) is the host page's own to use.
(() => {
  addEventListener("message", (e) => {
    const m = e.data;
    if (m === null || typeof m !== "object") return;
    for (const frame of /** @type {NodeListOf<HTMLIFrameElement>} */ (document.querySelectorAll("iframe[data-bristlebot]"))) {
      if (frame.contentWindow !== e.source || /[?&]fit=frame(&|$)/.test(frame.src)) continue;
      if (m.type === "bristlebot:ready") frame.contentWindow.postMessage({ type: "bristlebot:grow" }, e.origin);
      else if (m.type === "bristlebot:height" && m.height > 0) frame.style.height = `${Math.ceil(m.height)}px`;
    }
  });
})();
