// Loads the live dashboard in Debian's chromium (headless, through
// playwright-core: no browser is downloaded) and samples what the page
// shows, as the people watching it would see it, for a while.
//
//   node dashboard.mjs URL SECONDS [SCREENSHOT.png] [WIDTHxHEIGHT]
//
// Prints one JSON object: {"errors": [...], "samples": [...], "layout":
// {...}}, each sample read from the DOM: the tick and emotion shown, the
// point's position, the motive bars, the winner, the face's expression and
// the mood; the layout at the end: every percept row's box and the
// viewport, the circumplex words' boxes, the history's tick labels.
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
  const [url, seconds, shot, size] = process.argv.slice(2);
  const [width, height] = (size || "1600x1000").split("x").map(Number);
  const browser = await launch();
  const errors = [];
  const samples = [];
  let layout = null;
  let scrub = null;
  try {
    const page = await browser.newPage({ viewport: { width, height } });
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
          expression: q("svg.face")?.dataset.expression ?? null,
          why: [...document.querySelectorAll("#why p")].map((p) => p.textContent),
          speech: q("#face .bubble")?.hidden ? null : q("#face .bubble")?.textContent ?? null,
          bars: Object.fromEntries([...document.querySelectorAll(".motive")].map((m) => [
            m.dataset.name,
            { s: m.dataset.s === "" ? null : Number(m.dataset.s), width: m.querySelector(".fill").style.width },
          ])),
        };
      }));
      await page.waitForTimeout(200);
    }
    // Pause, and scrub back to the middle of what was kept.
    scrub = await page.evaluate(async () => {
      const q = (s) => document.querySelector(s);
      q("#pause").click();
      const s = q("#scrub");
      const max = Number(s.max);
      const at = Math.floor(max / 2);
      s.value = String(at);
      s.dispatchEvent(new Event("input"));
      await new Promise((r) => setTimeout(r, 400));
      return {
        max, at, button: q("#pause").textContent,
        tick: Number(q("#clock").dataset.tick), emotion: q("#emotion").textContent,
        expression: q("svg.face").dataset.expression,
      };
    });
    layout = await page.evaluate(() => {
      const box = (e) => { const b = e.getBoundingClientRect(); return { left: b.left, top: b.top, right: b.right, bottom: b.bottom }; };
      return {
        viewport: { width: innerWidth, height: innerHeight },
        percepts: [...document.querySelectorAll("tr[data-percept]")].map((r) => ({ name: r.dataset.percept, ...box(r) })),
        words: [...document.querySelectorAll("#words text")].map((t) => ({ word: t.dataset.word, ...box(t) })),
        ticks: [...document.querySelectorAll("#chart-x text")].map((t) => t.textContent),
        why: box(document.querySelector("section.panel.why")),
      };
    });
    if (shot) await page.screenshot({ path: shot });
  } finally {
    await browser.close();
  }
  console.log(JSON.stringify({ errors, samples, layout, scrub }));
}

if (import.meta.url === `file://${process.argv[1]}`) await main();
