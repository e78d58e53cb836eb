// Builds the live view's static files into one directory: the page, its script and style, and
// the chart library from node_modules (pinned by package-lock.json). No network, no CDN.
//   node build.mjs OUT_DIR
import { copyFileSync, mkdirSync, existsSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

const here = dirname(fileURLToPath(import.meta.url));
const out = process.argv[2];
if (!out) {
  console.error("usage: node build.mjs OUT_DIR");
  process.exit(2);
}
const files = [
  [join(here, "src", "index.html"), "index.html"],
  [join(here, "src", "app.js"), "app.js"],
  [join(here, "src", "style.css"), "style.css"],
  [join(here, "node_modules", "uplot", "dist", "uPlot.iife.min.js"), "uPlot.iife.min.js"],
  [join(here, "node_modules", "uplot", "dist", "uPlot.min.css"), "uPlot.min.css"],
  [join(here, "node_modules", "uplot", "LICENSE"), "uPlot.LICENSE"],
];
mkdirSync(out, { recursive: true });
for (const [from, name] of files) {
  if (!existsSync(from)) {
    console.error(`build.mjs: ${from} is missing (run npm ci in ${here})`);
    process.exit(1);
  }
  copyFileSync(from, join(out, name));
}
