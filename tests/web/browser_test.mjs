// Loads the live view in headless chromium (playwright-core), waits until the daemon's replay has
// ended and the plots hold the estimates, and checks that the numbers the page shows are the
// ones `imucalctl --json calibration` prints. Takes a screenshot.
//   node browser_test.mjs URL IMUCALCTL SOCKET SCREENSHOT WEB_DIR
import { execFileSync } from "node:child_process";
import { createRequire } from "node:module";
import { join } from "node:path";

const [url, imucalctl, socket, screenshot, webDir] = process.argv.slice(2);
const { chromium } = createRequire(join(webDir, "package.json"))("playwright-core");
const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));
const ctl = (...args) => JSON.parse(execFileSync(imucalctl, ["--socket", socket, "--json", ...args]).toString());
let failures = 0;
const check = (ok, what) => {
  if (!ok) {
    console.error(`FAIL: ${what}`);
    ++failures;
  }
};

const browser = await chromium.launch({
  executablePath: process.env.IMUCAL_CHROMIUM || "/usr/bin/chromium",
  args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"],
});
try {
  const page = await browser.newPage({ viewport: { width: 1100, height: 900 } });
  const errors = [];
  page.on("pageerror", (e) => errors.push(String(e)));
  await page.goto(url);
  await page.waitForSelector('[data-device="imu0"]', { timeout: 60000 });

  // the replay's end: the estimate no longer changes
  for (let i = 0; ; ++i) {
    const status = ctl("status");
    const device = status.devices.find((d) => d.name === "imu0");
    if (device && device.input_ended === true) break;
    if (i > 480) throw new Error("the replay did not end within 120 s");
    await sleep(250);
  }
  await sleep(1500);  // more than one watch period (10 Hz) for the last notification
  const c = ctl("calibration", "imu0");

  const shown = await page.evaluate(() => {
    const root = document.querySelector('[data-device="imu0"]');
    const values = {};
    for (const e of root.querySelectorAll("[data-key]")) values[e.dataset.key] = e.dataset.value;
    const needs = [...root.querySelectorAll('[data-role="needs"] li')].map((li) => li.dataset.code);
    return { values, needs, points: window.imucalView.points("imu0"), last: window.imucalView.lastPlotted("imu0") };
  });
  for (const key of ["scale", "scale_sigma", "bias_radps", "bias_sigma_radps"])
    for (let i = 0; i < 3; ++i)
      check(Number(shown.values[`${key}.${i}`]) === c[key][i], `${key}[${i}]: page ${shown.values[`${key}.${i}`]}, imucalctl ${c[key][i]}`);
  for (let i = 0; i < 3; ++i) {
    check(Number(shown.values[`mag.hard_iron_uT.${i}`]) === c.mag.hard_iron_uT[i], `hard_iron_uT[${i}]`);
    check(Number(shown.values[`progress.gyro_scale.${i}`]) === c.progress.gyro_scale[i], `progress.gyro_scale[${i}]`);
  }
  check(shown.values.converged === String(c.converged), `converged: page ${shown.values.converged}, imucalctl ${c.converged}`);
  check(JSON.stringify(shown.needs) === JSON.stringify(c.needs.map((n) => n.code)), `needs: page ${shown.needs}`);
  // the plots: many estimates over time, the latest the calibration's
  check(shown.points >= 20, `the plots hold ${shown.points} points`);
  for (let i = 0; i < 3; ++i) check(shown.last[i] === c.scale[i], `latest plotted scale[${i}]`);
  check(errors.length === 0, `no script errors on the page: ${errors.join("; ")}`);
  await page.screenshot({ path: screenshot, fullPage: true });
  console.log(`${shown.points} points plotted; converged ${c.converged}; screenshot ${screenshot}`);
} finally {
  await browser.close();
}
process.exit(failures === 0 ? 0 : 1);
