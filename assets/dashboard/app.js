// The live dashboard: draws the profile once (circumplex, motives), then
// redraws from each board the server streams (Server-Sent Events, at most
// about 33 a second). Text from the server goes in with textContent only.
"use strict";

const SVG = "http://www.w3.org/2000/svg";
const $ = (id) => document.getElementById(id);
const HISTORY = 30; // seconds shown; the server keeps as much
const TRAIL = 5; // seconds of trail on the circumplex
const MOOD_TRAIL = 120; // seconds of the mood's trail (it moves slowly)

// What a test or a latency measurement reads: boards drawn, and when each
// tick was first drawn (performance.timeOrigin + now, in ms).
window.appraise = { updates: 0, drawn: {}, errors: [], board: null };

let profile = null;
let source = null;
let rows = new Map(); // motive name -> row elements
let moodTrail = []; // [t, valence, arousal] of the ticks drawn, oldest first
let face = null; // the face (face.js), mounted with the first profile

// Pause and scrub: the page keeps every tick it was sent for the last
// RECORD seconds (the tick, its percepts; the actions by id), and draws
// any of them as a board; paused, new boards are kept but not drawn.
const RECORD = 180;
const recorder = { entries: [], actions: new Map() };
let paused = false;

function record(board) {
  const t = board.tick;
  if (!t) return;
  const e = recorder.entries;
  const last = e[e.length - 1];
  if (last && t.t < last.tick.t) { // a new session
    e.length = 0;
    recorder.actions.clear();
  }
  if (!last || last.tick.tick !== t.tick || e.length === 0) {
    e.push({ tick: t, percepts: board.percepts, stimulus_source: board.stimulus_source, reloads: board.reloads, profile_version: board.profile_version, explain: board.explain });
  }
  for (const a of board.actions) recorder.actions.set(a.id, a);
  while (e.length && t.t - e[0].tick.t > RECORD) e.shift();
  for (const [id, a] of recorder.actions) if (e.length && a.t < e[0].tick.t - HISTORY) recorder.actions.delete(id);
}

// The board of a kept tick: its history and actions as of then.
function keptBoard(i) {
  const entry = recorder.entries[i];
  const t = entry.tick.t;
  const history = recorder.entries
    .filter((x) => x.tick.t >= t - HISTORY && x.tick.t <= t)
    .map((x) => [x.tick.t, x.tick.valence, x.tick.arousal, x.tick.winner ? x.tick.motives[x.tick.winner].satisfaction : null]);
  const actions = [...recorder.actions.values()].filter((a) => a.t <= t).sort((a, b) => a.t - b.t).slice(-8);
  return { ...entry, history, actions };
}

function scrubTo(i) {
  const n = recorder.entries.length;
  if (!n) return;
  const at = Math.max(0, Math.min(n - 1, i));
  $("scrub").value = String(at);
  pending = keptBoard(at);
  drawPending();
}

function setPaused(on) {
  paused = on;
  const button = $("pause");
  button.textContent = on ? "live" : "pause";
  button.classList.toggle("paused", on);
  button.title = on ? "back to the live stream" : "pause, then scrub through the last minutes";
  if (!on && latest) {
    pending = latest;
    drawPending();
  }
}

let latest = null; // the newest board sent

function el(tag, attrs = {}, text) {
  const e = tag.startsWith("svg:") ? document.createElementNS(SVG, tag.slice(4)) : document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

function fmt(x, digits = 2) {
  if (x === null || x === undefined) return "–";
  const s = Number(x).toFixed(digits);
  return s === "-0.00" ? "0.00" : s;
}

// Circumplex coordinates: valence right, arousal up.
function at(angleDeg, r) {
  const a = (angleDeg * Math.PI) / 180;
  return [r * Math.cos(a), -r * Math.sin(a)];
}

function drawProfile(p) {
  profile = p;
  $("origin").textContent = p.origin;
  $("neutral").setAttribute("r", p.neutral_radius);
  const sectors = $("sectors");
  const words = $("words");
  sectors.replaceChildren();
  words.replaceChildren();
  for (const e of p.emotions) {
    const [x, y] = at(e.lower_edge, 1);
    sectors.append(el("svg:line", { x1: 0, y1: 0, x2: x, y2: y }));
  }
  placeWords(p.emotions, words);
  const list = $("motives");
  list.replaceChildren();
  rows = new Map();
  for (const m of p.motives) {
    const row = el("div", { class: "motive", "data-name": m.name });
    const name = el("span", { class: "name", title: m.groups.join(" › ") }, m.name);
    const track = el("div", { class: "track" });
    track.append(el("div", { class: "mid" }));
    const fill = el("div", { class: "fill" });
    track.append(fill);
    for (const [k, v] of [["min", m.min], ["max", m.max]]) {
      if (v !== null && v >= -1 && v <= 1) {
        track.append(el("div", { class: "mark " + k, title: `${k} ${v}`, style: `left: calc(${((v + 1) / 2) * 100}% - 1px)` }));
      }
    }
    const number = el("span", { class: "s" }, "–");
    const badge = el("span", { class: "badge" }, "idle");
    row.append(name, track, number, badge);
    list.append(row);
    rows.set(m.name, { row, fill, badge, number });
  }
}

// The words around the disk, never overlapping: each side (right of the
// arousal axis, left of it) is a column of labels kept at least a line
// apart, each as near its angle's height as the others allow, with a
// leader line from the rim when it had to move. Left labels end left of
// the axis and right ones start right of it, so the sides cannot meet.
const LINE = 0.092; // a label's height and then some, in disk units
function placeWords(emotions, group) {
  const sides = { left: [], right: [] };
  for (const e of emotions) {
    const [x, y] = at(e.angle, 1.1);
    sides[x >= 0 ? "right" : "left"].push({ e, x, y, want: y });
  }
  for (const [side, list] of Object.entries(sides)) {
    list.sort((a, b) => a.want - b.want);
    // Down from the top, each at least a line below the one above...
    for (let i = 1; i < list.length; i++) list[i].y = Math.max(list[i].want, list[i - 1].y + LINE);
    // ...then back up from the bottom edge, if the column ran past it.
    const bottom = 1.42;
    if (list.length && list[list.length - 1].y > bottom) {
      list[list.length - 1].y = bottom;
      for (let i = list.length - 2; i >= 0; i--) list[i].y = Math.min(list[i].y, list[i + 1].y - LINE);
    }
    for (const w of list) {
      const sign = side === "right" ? 1 : -1;
      const x = sign * Math.max(Math.abs(w.x), 0.06);
      if (Math.abs(w.y - w.want) > 0.02) {
        const [rx, ry] = at(w.e.angle, 1.0);
        group.append(el("svg:line", { class: "leader", x1: rx, y1: ry, x2: x - sign * 0.02, y2: w.y }));
      }
      group.append(el("svg:text", {
        x, y: w.y, "text-anchor": side === "right" ? "start" : "end", "data-word": w.e.word,
      }, w.e.word.replaceAll("_", " ")));
    }
  }
}

// The wedge of a word's sector: from its lower edge to the next word's.
function wedge(word) {
  const es = profile.emotions;
  const i = es.findIndex((e) => e.word === word);
  if (i < 0) return "";
  const lo = es[i].lower_edge;
  let hi = es[(i + 1) % es.length].lower_edge;
  if (hi <= lo) hi += 360;
  const [x1, y1] = at(lo, 1);
  const [x2, y2] = at(hi, 1);
  const large = hi - lo > 180 ? 1 : 0;
  return `M0 0 L${x1} ${y1} A1 1 0 ${large} 0 ${x2} ${y2} Z`;
}

function stateOf(m) {
  if (m.inhibited) return "inhibited";
  if (m.active) return "active";
  return m.state; // engaged or idle
}

function drawMotives(tick) {
  for (const [name, r] of rows) {
    const m = tick ? tick.motives[name] : null;
    const s = m ? m.satisfaction : null;
    const state = m ? stateOf(m) : "idle";
    r.badge.textContent = state;
    r.badge.className = "badge " + state;
    r.row.classList.toggle("winner", !!tick && tick.winner === name);
    r.row.dataset.s = s === null ? "" : String(s);
    r.number.textContent = s === null ? "–" : fmt(s, 2);
    if (s === null) {
      r.fill.style.width = "0";
    } else {
      const c = Math.max(-1, Math.min(1, s));
      r.fill.style.left = c >= 0 ? "50%" : `${((c + 1) / 2) * 100}%`;
      r.fill.style.width = `${(Math.abs(c) / 2) * 100}%`;
      r.fill.classList.toggle("neg", c < 0);
    }
    r.row.title = m ? `S = ${fmt(s, 3)} (${m.event})` : "idle";
  }
}

function drawCircumplex(board) {
  const t = board.tick;
  const point = $("point");
  const last = board.history.length ? board.history[board.history.length - 1][0] : 0;
  const trail = board.history.filter((h) => last - h[0] <= TRAIL).map((h) => `${h[1]},${-h[2]}`);
  $("trail").setAttribute("points", trail.join(" "));
  for (const w of $("words").children) w.classList.toggle("on", !!t && w.dataset.word === t.emotion);
  if (!t) {
    $("emotion").textContent = "–";
    $("blend").textContent = "no frame yet";
    $("va").textContent = "";
    $("wedge").setAttribute("d", "");
    return;
  }
  point.setAttribute("cx", t.valence);
  point.setAttribute("cy", -t.arousal);
  $("emotion").textContent = t.emotion.replaceAll("_", " ");
  $("wedge").setAttribute("d", t.emotion === "neutral" ? "" : wedge(t.emotion));
  $("blend").textContent = Object.entries(t.blend).map(([w, x]) => `${w} ${Math.round(x * 100)}%`).join(" · ");
  $("va").textContent = `V ${fmt(t.valence)}  A ${fmt(t.arousal)}  ${fmt(t.angle_deg, 1)}°  r ${fmt(t.radius)}`;
}

// The mood (a profile with one): its point, and its trail kept by the page
// from the ticks it drew (the server's history is the emotion's).
function drawMood(t) {
  const mood = t && t.mood;
  // The trail: the kept ticks of the last MOOD_TRAIL seconds up to this one.
  if (mood) {
    moodTrail = recorder.entries
      .filter((x) => x.tick.mood && x.tick.t <= t.t && x.tick.t >= t.t - MOOD_TRAIL)
      .map((x) => [x.tick.t, x.tick.mood.valence, x.tick.mood.arousal]);
    if (!moodTrail.length) moodTrail = [[t.t, mood.valence, mood.arousal]];
  }
  const point = $("mood-point");
  const label = $("mood");
  if (!mood) {
    moodTrail = [];
    point.setAttribute("visibility", "hidden");
    $("mood-trail").setAttribute("points", "");
    label.hidden = true;
    return;
  }
  $("mood-trail").setAttribute("points", moodTrail.map((m) => `${m[1]},${-m[2]}`).join(" "));
  point.setAttribute("cx", mood.valence);
  point.setAttribute("cy", -mood.arousal);
  point.setAttribute("visibility", "visible");
  point.dataset.mood = mood.word;
  label.hidden = false;
  label.dataset.mood = mood.word;
  label.textContent = `mood ${mood.word.replaceAll("_", " ")} · V ${fmt(mood.valence)}  A ${fmt(mood.arousal)}`;
}

// The history: valence, arousal and the winner's S over the last
// HISTORY seconds (all of it while there is less), across the whole
// width, with the [-1, 1] axis and a labelled tick every few seconds.
const CHART = { left: 30, right: 512, top: 8, bottom: 142 };
// The face shows what the ROS node would publish for this tick, and the
// last action's speech and gesture.
function drawFace(board) {
  if (!face) face = window.AppraiseFace.mount($("face"));
  const t = board.tick;
  const shown = t ? window.AppraiseFace.expressionOf(profile, t) : { expression: "neutral", valence: 0, arousal: 0, confidence: 0 };
  face.show(shown.expression, shown.valence, shown.arousal, shown.confidence);
  const last = board.actions.length ? board.actions[board.actions.length - 1] : null;
  face.say(last && last.speech, last && last.gesture);
}

function drawSeries(history) {
  const grid = $("chart-grid");
  const xs = $("chart-x");
  grid.replaceChildren();
  xs.replaceChildren();
  const y = (v) => CHART.top + ((1 - Math.max(-1, Math.min(1, v))) / 2) * (CHART.bottom - CHART.top);
  for (const v of [-1, -0.5, 0, 0.5, 1]) {
    grid.append(el("svg:line", { class: v === 0 ? "zero" : "grid", x1: CHART.left, y1: y(v), x2: CHART.right, y2: y(v) }));
    if (v !== 0.5 && v !== -0.5) grid.append(el("svg:text", { x: CHART.left - 6, y: y(v) + 4, "text-anchor": "end" }, String(v)));
  }
  if (!history.length) {
    for (const k of ["v", "a", "s"]) $(`line-${k}`).setAttribute("points", "");
    return;
  }
  const end = history[history.length - 1][0];
  const start = Math.max(history[0][0], end - HISTORY);
  const span = Math.max(end - start, 5);
  const x = (t) => CHART.left + ((t - start) / span) * (CHART.right - CHART.left);
  // A tick every 1, 2, 5, 10 or 15 s: at least five across the window.
  const step = [1, 2, 5, 10, 15].find((d) => span / d <= 10) || 15;
  for (let t = Math.ceil(start / step) * step; t <= start + span + 1e-9; t += step) {
    grid.append(el("svg:line", { class: "grid", x1: x(t), y1: CHART.top, x2: x(t), y2: CHART.bottom }));
    xs.append(el("svg:text", { x: x(t), y: CHART.bottom + 16, "text-anchor": "middle", class: "tick" }, `${Math.round(t * 10) / 10} s`));
  }
  const line = (k) =>
    history.filter((h) => h[k] !== null && h[0] >= start).map((h) => `${x(h[0]).toFixed(1)},${y(h[k]).toFixed(1)}`).join(" ");
  $("line-v").setAttribute("points", line(1));
  $("line-a").setAttribute("points", line(2));
  $("line-s").setAttribute("points", line(3));
}

function drawPercepts(board) {
  const t = board.tick;
  const why = $("arousal-why");
  why.replaceChildren();
  if (t) {
    const pairs = [
      ["zone", t.zone],
      ["stimulus", board.stimulus_source ? `${board.stimulus_source} (${fmt(t.stimulus)})` : `none (${fmt(t.stimulus)})`],
      ["intensity I", fmt(t.intensity)],
      ["arousal", t.arousal_event === "set" ? `set from I: ${fmt(t.arousal)}` : `decayed to ${fmt(t.arousal)}`],
      ["winner", t.winner || "none"],
    ];
    for (const [k, v] of pairs) why.append(el("dt", {}, k), el("dd", { "data-key": k }, v));
  }
  const table = $("percepts");
  table.replaceChildren();
  for (const [name, value] of Object.entries(board.percepts)) {
    const tr = el("tr", { class: value === null ? "absent" : "", "data-percept": name });
    tr.append(el("td", {}, name), el("td", {}, value === null ? "not perceived" : String(value)));
    table.append(tr);
  }
}

function drawActions(actions) {
  const list = $("actions");
  list.replaceChildren();
  for (const a of [...actions].reverse()) {
    const li = el("li", { title: a.xml });
    li.append(el("span", { class: "muted" }, `${fmt(a.t, 1)} s ${a.emotion}${a.motive ? " · " + a.motive : ""}: `));
    if (a.speech) li.append(el("span", { class: "say" }, `“${a.speech}” `));
    const parts = [a.gesture && `gesture ${a.gesture}`, a.face && `face ${a.face}`].filter(Boolean);
    li.append(el("span", {}, parts.join(", ")));
    list.append(li);
  }
}

function drawReloads(reloads) {
  $("reload-panel").hidden = reloads.length === 0;
  const box = $("reloads");
  box.replaceChildren();
  for (const r of [...reloads].reverse()) {
    const head = el("div");
    head.append(el("span", { class: r.ok ? "ok" : "bad" }, r.ok ? "✓ reloaded" : "✗ edit has errors, still running the last good profile"));
    head.append(el("span", { class: "muted" }, ` (#${r.number}, at ${fmt(r.t, 1)} s)`));
    box.append(head);
    if (r.diagnostics) box.append(el("pre", {}, r.diagnostics));
  }
}

async function getJson(path) {
  const r = await fetch(path, { cache: "no-store" });
  if (!r.ok) throw new Error(`${path}: ${r.status}`);
  return r.json();
}

async function draw(board) {
  if (!profile || board.profile_version !== profile.version) drawProfile(await getJson("api/profile"));
  drawCircumplex(board);
  drawFace(board);
  drawMood(board.tick);
  drawMotives(board.tick);
  drawSeries(board.history);
  drawPercepts(board);
  drawActions(board.actions);
  drawReloads(board.reloads);
  $("why").replaceChildren(...(board.explain || []).map((s) => el("p", {}, s)));
  const clock = $("clock");
  clock.textContent = board.tick ? `t ${fmt(board.tick.t, 1)} s · tick ${board.tick.tick}` : "";
  if (board.tick) clock.dataset.tick = board.tick.tick;
  const stats = window.appraise;
  stats.updates += 1;
  stats.board = board;
  if (board.tick && !(board.tick.tick in stats.drawn)) {
    stats.drawn[board.tick.tick] = performance.timeOrigin + performance.now();
  }
}

// The newest board not drawn yet: a page that draws slower than boards
// come skips to the newest, as the server does for a slow client.
let pending = null;
let drawing = false;

async function drawPending() {
  if (drawing) return;
  drawing = true;
  try {
    while (pending) {
      const board = pending;
      pending = null;
      await draw(board);
    }
  } catch (err) {
    window.appraise.errors.push(String(err));
    console.error(err);
  } finally {
    drawing = false;
  }
}

function follow(agent) {
  if (source) source.close();
  pending = null;
  latest = null;
  recorder.entries.length = 0;
  recorder.actions.clear();
  setPaused(false);
  const url = new URL(location.href);
  url.searchParams.set("agent", agent);
  history.replaceState(null, "", url);
  source = new EventSource(`api/agents/${encodeURIComponent(agent)}/live`);
  const status = $("status");
  const mine = source;
  source.onopen = () => { status.textContent = "live"; status.className = "status live"; };
  source.onerror = () => {
    // A stream that will not come back (the agent was deleted) says so.
    const gone = mine.readyState === EventSource.CLOSED;
    status.textContent = gone ? `agent ${agent} is gone` : "reconnecting…";
    status.className = "status down";
  };
  // No board will come any more: the run's input ended (the last tick
  // stays shown, to pause and scrub), or the agent was deleted.
  source.addEventListener("ended", async () => {
    if (source !== mine) return;
    mine.close();
    const agents = await listAgents().catch(() => []);
    status.textContent = agents.includes(agent) ? "the run is over" : `agent ${agent} is gone`;
    status.className = "status ended";
  });
  source.addEventListener("board", (e) => {
    if (source !== mine) return;
    latest = JSON.parse(e.data);
    record(latest);
    const scrub = $("scrub");
    scrub.max = String(Math.max(0, recorder.entries.length - 1));
    if (paused) return;
    scrub.value = scrub.max;
    pending = latest;
    drawPending();
  });
}

// Agents come and go under `appraise serve`: the picker follows.
async function listAgents() {
  const { agents } = await getJson("api/agents");
  const pick = $("agent");
  const shown = [...pick.options].map((o) => o.value);
  if (shown.join("\n") !== agents.join("\n")) {
    const current = pick.value;
    pick.replaceChildren(...agents.map((id) => el("option", { value: id }, id)));
    if (agents.includes(current)) pick.value = current;
  }
  return agents;
}

async function start() {
  const agents = await listAgents();
  const pick = $("agent");
  const wanted = new URL(location.href).searchParams.get("agent");
  const agent = agents.includes(wanted) ? wanted : agents[0];
  pick.onchange = () => follow(pick.value);
  $("pause").onclick = () => setPaused(!paused);
  $("scrub").oninput = (e) => {
    if (!paused) setPaused(true);
    scrubTo(Number(e.target.value));
  };
  setInterval(() => listAgents().then((now) => {
    if (!source && now.length) { pick.value = now[0]; follow(now[0]); }
  }).catch(() => {}), 5000);
  if (agent === undefined) {
    $("status").textContent = "no agents yet (create one: POST /api/agents)";
    return;
  }
  pick.value = agent;
  follow(agent);
}

start().catch((err) => {
  window.appraise.errors.push(String(err));
  $("status").textContent = String(err);
  $("status").className = "status down";
});
