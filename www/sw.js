// Service worker: keeps the explorer working offline once it has been loaded. Network
// first (so a new build is picked up), the cached copy when the network is unavailable.
// Only same-origin GET requests are handled; nothing is ever fetched from elsewhere.
const CACHE = "bristlebot-v13";

/** This script's global scope, typed as what it is (tsconfig.json checks it with the page). */
const sw = /** @type {ServiceWorkerGlobalScope} */ (/** @type {unknown} */ (self));

/** The same probe as www/js/solver.js: a module that validates only with wasm SIMD. */
const SIMD_PROBE = new Uint8Array([
  0, 97, 115, 109, 1, 0, 0, 0, 1, 5, 1, 96, 0, 1, 123, 3, 2, 1, 0, 10, 10, 1, 8, 0, 65, 0, 253, 15, 253, 98, 11,
]);

/** The build the page runs here (it makes the same choice); the other one is not cached. */
const PKG = WebAssembly.validate(SIMD_PROBE) ? "pkg-simd" : "pkg";

const SHELL = [
  "./", "index.html", "style.css", "contact-worker.js", "sweep-worker.js", "design-worker.js", "map-worker.js", "branches-worker.js", "hopping-worker.js", "worker-jobs.js", "embed-host.js",
  "js/main.js", "js/state.js", "js/protocol.js", "js/jobs.js", "js/solver.js", "js/sweep-pool.js", "js/controls.js", "js/readouts.js",
  "js/charts.js", "js/share.js", "js/embed.js", "js/full-curve.js", "js/travel.js", "js/design.js", "js/pins.js", "js/tracking.js", "js/map.js", "js/branches.js", "js/hopping-point.js", "js/optimizer.js",
  // One glue for both builds; the workers instantiate the module the page compiled.
  "pkg/bristlebot.js", `${PKG}/bristlebot_bg.wasm`,
];

sw.addEventListener("install", (event) => {
  event.waitUntil(caches.open(CACHE).then((c) => c.addAll(SHELL)).then(() => sw.skipWaiting()));
});

sw.addEventListener("activate", (event) => {
  event.waitUntil(
    caches.keys()
      .then((keys) => Promise.all(keys.filter((k) => k !== CACHE).map((k) => caches.delete(k))))
      .then(() => sw.clients.claim()),
  );
});

// The app-shell files by their URL without query, relative to this worker's scope. A request
// is matched by origin and path only, so the fresh copies of the wasm-bindgen glue that a
// solver restart imports ("pkg/bristlebot.js?instance=2", ...) are the cached glue offline.
const shellUrls = new Set(SHELL.map((p) => new URL(p, sw.registration.scope).href));

sw.addEventListener("fetch", (event) => {
  const url = new URL(event.request.url);
  if (event.request.method !== "GET" || url.origin !== self.location.origin) return;
  const key = url.origin + url.pathname;
  if (!shellUrls.has(key)) return; // only the app shell is cached; everything else as usual
  event.respondWith(
    fetch(event.request)
      .then((response) => {
        if (response.ok) {
          const copy = response.clone();
          caches.open(CACHE).then((c) => c.put(key, copy));
        }
        return response;
      })
      .catch(async () => (await caches.match(key)) ?? Response.error()),
  );
});
