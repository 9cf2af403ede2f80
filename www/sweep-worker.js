// Web Worker of the full-model sweep pool (www/js/sweep-pool.js): solves its share of the
// curve's points (frequencies, or values of the chart's `x` parameter named in the query) with its own instance of the page's compiled wasm module, continuing
// along its own points (each orbit the guess at its next point), and posts small numeric
// records back, never orbits.
//
// Messages in:  {type: "init", module, glueUrl}   the page's WebAssembly.Module and glue URL
//               {type: "job", generation, query, indices}   a new share; replaces any other
//               {type: "panic"}   (tests) trap on purpose before the next point
// Messages out: {type: "ready"} | {type: "init-failed", error}
//               {type: "points", generation, records: Float64Array}
//               {type: "done", generation}
//               {type: "failed", generation, error}   the share could not be started
//               {type: "trapped", generation, error}  the instance trapped; the worker stops
//
// Cancellation: between points the worker yields to its event loop at least every
// YIELD_MS, so a newer job posted meanwhile is seen there and the old one is abandoned.

/** Longest run of solving (ms) between two looks at the message queue. */
const YIELD_MS = 2;

const worker = {
  /** The wasm-bindgen glue (its SweepWorker class), once initialised. */
  glue: null,
  /** Settles when the instance is ready (or failed). */
  ready: null,
  /** The latest job posted by the page, or null. */
  latest: null,
  /** Whether the solving loop is running. */
  running: false,
  /** Tests: trap before the next point. */
  panicSoon: false,
};

/** Let queued messages run (a MessageChannel task, not a clamped timer). */
function yieldToEvents() {
  return new Promise((resolve) => {
    const channel = new MessageChannel();
    channel.port1.onmessage = () => resolve();
    channel.port2.postMessage(null);
  });
}

async function init(module, glueUrl) {
  try {
    const glue = await import(glueUrl);
    await glue.default({ module_or_path: module });
    worker.glue = glue;
    self.postMessage({ type: "ready" });
  } catch (err) {
    self.postMessage({ type: "init-failed", error: String(err) });
  }
}

/** Solve the latest job's points until they are done or a newer job arrives. */
async function run() {
  if (worker.running) return;
  worker.running = true;
  while (worker.latest !== null) {
    const job = worker.latest;
    worker.latest = null;
    await solve(job);
  }
  worker.running = false;
}

async function solve({ generation, query, indices }) {
  let share = null;
  try {
    share = new worker.glue.SweepWorker(query, Uint32Array.from(indices));
  } catch (err) {
    if (err instanceof WebAssembly.RuntimeError) return trapped(generation, err);
    self.postMessage({ type: "failed", generation, error: String(err) });
    return;
  }
  const length = worker.glue.sweepRecordLength();
  let batch = [];
  let since = performance.now();
  try {
    for (;;) {
      if (worker.panicSoon) {
        worker.panicSoon = false;
        worker.glue.debugPanic();
      }
      const record = share.solveNext();
      if (record === undefined) break;
      batch.push(record);
      if (performance.now() - since >= YIELD_MS) {
        post(generation, batch, length);
        batch = [];
        await yieldToEvents();
        since = performance.now();
        if (worker.latest !== null) break; // a newer job: drop this one
      }
    }
  } catch (err) {
    if (err instanceof WebAssembly.RuntimeError) return trapped(generation, err);
    self.postMessage({ type: "failed", generation, error: String(err) });
    return;
  } finally {
    try {
      share.free();
    } catch {
      // the instance trapped: nothing to free
    }
  }
  if (worker.latest !== null) return;
  post(generation, batch, length);
  self.postMessage({ type: "done", generation });
}

/** Post the records solved since the last post, as one transferred Float64Array. */
function post(generation, batch, length) {
  if (batch.length === 0) return;
  const records = new Float64Array(batch.length * length);
  batch.forEach((r, i) => records.set(r, i * length));
  self.postMessage({ type: "points", generation, records }, [records.buffer]);
}

/** The instance trapped (a Rust panic): it is unusable, so report and stop this worker. */
function trapped(generation, err) {
  let message = String(err);
  try {
    message = worker.glue.lastPanic() ?? message;
  } catch {
    // keep the trap's own message
  }
  self.postMessage({ type: "trapped", generation, error: message });
  self.close();
}

self.onmessage = (event) => {
  const m = event.data;
  if (m.type === "init") {
    worker.ready = init(m.module, m.glueUrl);
  } else if (m.type === "job") {
    worker.latest = m;
    // Before the instance is ready the job waits; a newer one replaces it meanwhile.
    Promise.resolve(worker.ready).then(() => {
      if (worker.glue !== null) run();
    });
  } else if (m.type === "panic") {
    worker.panicSoon = true;
  }
};
