// The face: what `appraise ros` publishes as hri_msgs/Expression, drawn.
// The expression's name sets the shape (eyes, brows, mouth), valence and
// arousal shade it, confidence (the emotion's radius) sets how strongly it
// shows; the face eases from shape to shape. The speech and gesture of the
// last action sit beside it. Drawn here in SVG, with no asset. Used by the
// dashboard and by the standalone face page (/face?agent=ID).
"use strict";

(function () {
  const SVG = "http://www.w3.org/2000/svg";

  // Shapes per hri_msgs/Expression name: eye opening (0 shut .. 1 wide),
  // brow tilt (+ inner ends down: anger; - inner ends up: sorrow), brow
  // raise, smile (-1 .. 1), mouth opening.
  const NEUTRAL = { eye: 0.8, tilt: 0, raise: 0, smile: 0, open: 0 };
  const SHAPES = {
    neutral: NEUTRAL,
    happy: { eye: 0.75, tilt: 0, raise: 0.05, smile: 0.85, open: 0.12 },
    excited: { eye: 1, tilt: 0, raise: 0.3, smile: 0.95, open: 0.4 },
    amazed: { eye: 1, tilt: -0.1, raise: 0.45, smile: 0.15, open: 0.6 },
    surprised: { eye: 1, tilt: -0.1, raise: 0.45, smile: 0, open: 0.55 },
    scared: { eye: 1, tilt: -0.55, raise: 0.35, smile: -0.35, open: 0.35 },
    horrified: { eye: 1, tilt: -0.7, raise: 0.45, smile: -0.5, open: 0.5 },
    angry: { eye: 0.7, tilt: 0.75, raise: -0.15, smile: -0.55, open: 0.08 },
    furious: { eye: 0.75, tilt: 0.95, raise: -0.2, smile: -0.7, open: 0.25 },
    annoyed: { eye: 0.6, tilt: 0.45, raise: -0.05, smile: -0.3, open: 0 },
    disgusted: { eye: 0.5, tilt: 0.4, raise: -0.1, smile: -0.6, open: 0.05 },
    sad: { eye: 0.55, tilt: -0.7, raise: 0, smile: -0.6, open: 0 },
    despaired: { eye: 0.5, tilt: -0.9, raise: 0.1, smile: -0.8, open: 0.15 },
    disappointed: { eye: 0.55, tilt: -0.5, raise: 0, smile: -0.45, open: 0 },
    bored: { eye: 0.45, tilt: 0, raise: -0.1, smile: -0.1, open: 0 },
    tired: { eye: 0.3, tilt: -0.2, raise: -0.05, smile: -0.1, open: 0 },
    asleep: { eye: 0.02, tilt: 0, raise: -0.1, smile: 0, open: 0.02 },
    confused: { eye: 0.8, tilt: 0.3, raise: 0.2, smile: -0.15, open: 0.05 },
    skeptical: { eye: 0.6, tilt: 0.35, raise: 0.1, smile: -0.15, open: 0 },
  };
  const KEYS = Object.keys(NEUTRAL);
  const EASE_MS = 160; // time constant of the easing

  function el(tag, attrs = {}) {
    const e = document.createElementNS(SVG, tag);
    for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
    return e;
  }

  // The shape to show: the expression's, as strong as the confidence
  // (a faint emotion shows faintly), shaded by valence and arousal.
  function target(expression, valence, arousal, confidence) {
    const shape = SHAPES[expression] || NEUTRAL;
    const k = 0.6 + 0.4 * Math.max(0, Math.min(1, confidence));
    const out = {};
    for (const key of KEYS) out[key] = NEUTRAL[key] + (shape[key] - NEUTRAL[key]) * k;
    if (expression === "asleep") out.eye = shape.eye; // asleep is asleep, however faint
    out.smile = Math.max(-1, Math.min(1, out.smile + 0.2 * valence));
    if (expression !== "asleep") out.eye = Math.max(0.05, Math.min(1, out.eye + 0.12 * arousal));
    return out;
  }

  function mount(container) {
    const svg = el("svg", { viewBox: "-1.1 -1.1 2.2 2.2", class: "face", role: "img", "aria-label": "the robot's face" });
    svg.dataset.expression = "neutral";
    const head = el("circle", { class: "head", cx: 0, cy: 0, r: 0.95 });
    const cheeks = [-0.55, 0.55].map((x) => el("ellipse", { class: "cheek", cx: x, cy: 0.22, rx: 0.14, ry: 0.08 }));
    const eyes = [-0.34, 0.34].map((x) => {
      const white = el("ellipse", { class: "eye", cx: x, cy: -0.18, rx: 0.15, ry: 0.12 });
      const pupil = el("circle", { class: "pupil", cx: x, cy: -0.18, r: 0.06 });
      return { x, white, pupil };
    });
    const brows = [-0.34, 0.34].map((x) => ({ x, line: el("path", { class: "brow" }) }));
    const mouth = el("path", { class: "mouth" });
    svg.append(head, ...cheeks);
    for (const e of eyes) svg.append(e.white, e.pupil);
    for (const b of brows) svg.append(b.line);
    svg.append(mouth);
    const bubble = document.createElement("div");
    bubble.className = "bubble";
    bubble.hidden = true;
    const gesture = document.createElement("div");
    gesture.className = "gesture muted";
    const name = document.createElement("div");
    name.className = "expression-name";
    container.replaceChildren(svg, name, bubble, gesture);

    let now = { ...NEUTRAL };
    let want = { ...NEUTRAL };
    let last = null;
    let frame = null;

    function render(p) {
      for (const e of eyes) {
        e.white.setAttribute("ry", (0.16 * p.eye).toFixed(4));
        e.pupil.setAttribute("r", (0.065 * Math.min(1, p.eye * 1.6)).toFixed(4));
      }
      for (const b of brows) {
        const inner = b.x < 0 ? 0.2 : -0.2; // toward the nose
        const y = -0.42 - 0.12 * p.raise - 0.1 * (p.eye - 0.8);
        const yi = y + 0.09 * p.tilt;
        const yo = y - 0.03 * p.tilt;
        const xi = b.x + inner * 0.6;
        const xo = b.x - inner * 0.6;
        b.line.setAttribute("d", `M${xo.toFixed(3)} ${yo.toFixed(3)} L${xi.toFixed(3)} ${yi.toFixed(3)}`);
      }
      // Upper and lower lip: the corners rise with the smile, the lips
      // part with the opening.
      const w = 0.36;
      const corner = 0.42 - 0.13 * p.smile;
      const mid = 0.42 + 0.14 * p.smile;
      const gap = 0.22 * p.open;
      mouth.setAttribute(
        "d",
        `M${-w} ${corner.toFixed(3)} Q0 ${(mid - gap).toFixed(3)} ${w} ${corner.toFixed(3)} ` +
          `Q0 ${(mid + gap * 1.2 + 0.02).toFixed(3)} ${-w} ${corner.toFixed(3)} Z`,
      );
      for (const c of cheeks) c.setAttribute("opacity", Math.max(0, p.smile * 0.6).toFixed(3));
    }

    function step(t) {
      const dt = last === null ? 16 : t - last;
      last = t;
      const a = 1 - Math.exp(-dt / EASE_MS);
      let moving = false;
      for (const k of KEYS) {
        now[k] += (want[k] - now[k]) * a;
        if (Math.abs(want[k] - now[k]) > 1e-3) moving = true;
      }
      render(now);
      frame = moving ? requestAnimationFrame(step) : null;
      if (!moving) last = null;
    }

    render(now);
    return {
      element: svg,
      // Show an Expression: the name at once (a test reads it), the shape eased.
      show(expression, valence, arousal, confidence) {
        svg.dataset.expression = expression;
        svg.dataset.valence = String(valence);
        svg.dataset.arousal = String(arousal);
        svg.dataset.confidence = String(confidence);
        name.textContent = expression;
        want = target(expression, valence, arousal, confidence);
        if (frame === null) frame = requestAnimationFrame(step);
      },
      // The last action's speech (a bubble) and gesture.
      say(speech, gestureName) {
        bubble.hidden = !speech;
        bubble.textContent = speech || "";
        gesture.textContent = gestureName ? `gesture: ${gestureName.replaceAll("_", " ")}` : "";
      },
    };
  }

  // What `appraise ros` publishes for a trace line: the profile's
  // expression for the word, its valence and arousal, confidence the
  // radius (at most 1).
  function expressionOf(profile, tick) {
    const table = (profile && profile.expressions) || {};
    return {
      expression: table[tick.emotion] || "neutral",
      valence: tick.valence,
      arousal: tick.arousal,
      confidence: Math.min(1, tick.radius),
    };
  }

  window.AppraiseFace = { mount, expressionOf, SHAPES };
})();
