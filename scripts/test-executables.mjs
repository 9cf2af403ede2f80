// Print the test executables a `cargo test --no-run --message-format=json...` build made,
// one a line, from the JSON lines in the file given as the argument (or standard input).
// scripts/check.sh runs them directly, beside the wasm build.
import { readFileSync } from "node:fs";

const text = readFileSync(process.argv[2] ?? 0, "utf8");
for (const line of text.split("\n")) {
  if (!line.startsWith("{")) continue;
  const message = JSON.parse(line);
  if (message.reason === "compiler-artifact" && message.profile?.test && message.executable) {
    console.log(message.executable);
  }
}
