// Loads the live dashboard in Debian's chromium (headless, through
// playwright-core: no browser is downloaded) and samples what the page
// shows, as the people watching it would see it, for a while.
//
//   node dashboard.mjs URL SECONDS [SCREENSHOT.png]
//
// Prints one JSON object: {"errors": [...], "samples": [...]}, each sample
// read from the DOM: the tick and emotion shown, the point's position, the
// motive bars and the winner.
import { chromium } from "playwright-core";

export const FLAGS = [
  "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
  "--disable-background-networking", "--disable-component-update", "--disable-sync",
];

export async function launch() {
  return chromium.launch({
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    args: FLAGS,
    headless: true,
  });
}

export function watchErrors(page, errors) {
  page.on("console", (m) => { if (m.type() === "error") errors.push(`console: ${m.text()}`); });
  page.on("pageerror", (e) => errors.push(`page: ${e}`));
  page.on("requestfailed", (r) => {
    // An event stream cut by the end of the test is not the page's fault.
    if (!r.url().endsWith("/live")) errors.push(`request: ${r.url()} ${r.failure()?.errorText}`);
  });
}

async function main() {
  const [url, seconds, shot] = process.argv.slice(2);
  const browser = await launch();
  const errors = [];
  const samples = [];
  try {
    const page = await browser.newPage({ viewport: { width: 1600, height: 1000 } });
    watchErrors(page, errors);
    await page.goto(url);
    const end = Date.now() + Number(seconds) * 1000;
    while (Date.now() < end) {
      samples.push(await page.evaluate(() => {
        const q = (s) => document.querySelector(s);
        const point = q("#point");
        const mood = q("#mood-point");
        return {
          mood: mood.getAttribute("visibility") === "visible" ? {
            word: mood.dataset.mood,
            x: Number(mood.getAttribute("cx")),
            y: Number(mood.getAttribute("cy")),
            trail: q("#mood-trail").getAttribute("points").split(" ").filter((p) => p).length,
          } : null,
          tick: q("#clock").dataset.tick === undefined ? null : Number(q("#clock").dataset.tick),
          emotion: q("#emotion").textContent,
          x: Number(point.getAttribute("cx")),
          y: Number(point.getAttribute("cy")),
          winner: q(".motive.winner")?.dataset.name ?? null,
          bars: Object.fromEntries([...document.querySelectorAll(".motive")].map((m) => [
            m.dataset.name,
            { s: m.dataset.s === "" ? null : Number(m.dataset.s), width: m.querySelector(".fill").style.width },
          ])),
        };
      }));
      await page.waitForTimeout(200);
    }
    if (shot) await page.screenshot({ path: shot });
  } finally {
    await browser.close();
  }
  console.log(JSON.stringify({ errors, samples }));
}

if (import.meta.url === `file://${process.argv[1]}`) await main();
