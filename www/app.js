// Minimal page: loads the wasm solver and shows both inversion frequencies of the paper's
// prototype. The full explorer replaces this.
import init, { inversionFrequencies } from "./pkg/bristlebot.js";

const status = document.getElementById("status");

function show(id, hz) {
  const el = document.getElementById(id);
  if (!el) return;
  el.dataset.value = String(hz);
  el.textContent = `${hz.toFixed(3)} Hz`;
}

try {
  await init();
  // The paper's prototype: M = 10.5 g, L = 8 mm, mu = 5, k = 3.5 mN·m, alpha = 35.2°, g = 9.81.
  const [fInv, fInvLoaded] = inversionFrequencies(10.5, 8, 5, 3.5, 35.2, 9.81);
  show("f-inv", fInv);
  show("f-inv-loaded", fInvLoaded);
  status.textContent = "Computed in your browser by the Rust solver (WebAssembly).";
} catch (err) {
  status.textContent = `The solver could not start: ${err}`;
  status.classList.add("error");
}
