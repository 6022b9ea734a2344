// End-to-end delay of the live dashboard: a frame written to the stdin of
// `appraise run --serve`, until the browser has drawn that tick. Both ends
// read the same clock (performance.timeOrigin + now(), in this process and
// in the page), so the figure includes the pipe, the engine, the server,
// Server-Sent Events, parsing and drawing.
//
//   cargo build --release
//   node tests/browser/latency.mjs [FRAMES] [HZ]     (default 600 frames at 10 Hz)
import { spawn } from "node:child_process";
import { createInterface } from "node:readline";
import { launch, watchErrors } from "./dashboard.mjs";

const frames = Number(process.argv[2] || 600);
const hz = Number(process.argv[3] || 10);
const bin = process.env.APPRAISE || new URL("../../target/release/appraise", import.meta.url).pathname;
const now = () => performance.timeOrigin + performance.now();
const sleep = (ms) => new Promise((r) => setTimeout(r, Math.max(0, ms)));

const app = spawn(bin, ["run", "--serve", "127.0.0.1:0", "--quiet"], { stdio: ["pipe", "ignore", "pipe"] });
const url = await new Promise((resolve, reject) => {
  createInterface({ input: app.stderr }).on("line", (line) => {
    const m = line.match(/^dashboard at (http:\/\/\S+)/);
    if (m) resolve(m[1] + "/");
  });
  app.on("exit", (code) => reject(new Error(`appraise exited (${code})`)));
});

const browser = await launch();
const errors = [];
try {
  const page = await browser.newPage({ viewport: { width: 1600, height: 1000 } });
  watchErrors(page, errors);
  await page.goto(url);
  await page.waitForFunction(() => document.getElementById("status").textContent === "live");
  const sent = [];
  const start = now() + 200;
  for (let i = 0; i < frames; i++) {
    await sleep(start + (i * 1000) / hz - now());
    const frame = {
      t: i / hz,
      human_present: true,
      partner: "p1",
      face: true,
      skeleton: i % 50 > 10,
      distance: 1.2 + 0.5 * Math.sin(i / 20),
      looking: i % 40 < 30 ? "forward" : "away",
      facial_expression: i % 30 < 10 ? "smile" : "neutral",
    };
    sent[i] = now();
    app.stdin.write(JSON.stringify(frame) + "\n");
  }
  await sleep(1000);
  const drawn = await page.evaluate(() => window.appraise.drawn);
  const ms = [];
  for (let i = 0; i < frames; i++) if (drawn[i] !== undefined) ms.push(drawn[i] - sent[i]);
  ms.sort((a, b) => a - b);
  const q = (p) => ms[Math.min(ms.length - 1, Math.floor((ms.length - 1) * p))].toFixed(1);
  console.log(
    `frame on stdin to tick drawn, ${frames} frames at ${hz} Hz: ${ms.length} drawn, ` +
      `p50 ${q(0.5)} ms, p90 ${q(0.9)} ms, p99 ${q(0.99)} ms, max ${q(1)} ms` +
      (errors.length ? `; page errors: ${errors.join("; ")}` : ""),
  );
} finally {
  await browser.close();
  app.kill();
}
