// Opens a roost report's index.html in headless Chromium (Debian's /usr/bin/chromium) and checks
// what a reader would see: the page loads, every <img> decoded to a non-empty bitmap, no console
// error and no failed request; saves a full-page screenshot.
//   node check_report.mjs REPORT_DIR/index.html SCREENSHOT.png
import puppeteer from "puppeteer-core";
import { pathToFileURL } from "node:url";
import { resolve } from "node:path";

const [page_path, shot] = process.argv.slice(2);
if (!page_path || !shot) {
  console.error("usage: node check_report.mjs INDEX_HTML SCREENSHOT_PNG");
  process.exit(2);
}
const browser = await puppeteer.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  headless: true,
  // Root in a container has no user namespace for the sandbox.
  args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"],
});
const problems = [];
try {
  const page = await browser.newPage();
  await page.setViewport({ width: 1280, height: 900 });
  page.on("console", (m) => {
    if (m.type() === "error" || m.type() === "warn") problems.push(`console ${m.type()}: ${m.text()}`);
  });
  page.on("pageerror", (e) => problems.push(`page error: ${e.message}`));
  page.on("requestfailed", (r) => problems.push(`request failed: ${r.url()} (${r.failure()?.errorText})`));
  page.on("response", (r) => {
    if (r.status() >= 400) problems.push(`HTTP ${r.status()}: ${r.url()}`);
  });
  await page.goto(pathToFileURL(resolve(page_path)).href, { waitUntil: "load", timeout: 60000 });
  const images = await page.$$eval("img", (imgs) =>
    imgs.map((i) => ({ src: i.getAttribute("src"), complete: i.complete, w: i.naturalWidth, h: i.naturalHeight })));
  if (images.length === 0) problems.push("no images on the page");
  for (const i of images) {
    if (!i.complete || i.w === 0 || i.h === 0) problems.push(`image did not load: ${i.src}`);
  }
  const title = await page.title();
  await page.screenshot({ path: shot, fullPage: true });
  console.log(`report page "${title}": ${images.length} images (${images.map((i) => `${i.src} ${i.w}x${i.h}`).join(", ")})`);
} finally {
  await browser.close();
}
if (problems.length) {
  for (const p of problems) console.error(p);
  process.exit(1);
}
console.log(`ok, screenshot ${shot}`);
