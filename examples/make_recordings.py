#!/usr/bin/env python3
"""Writes the example percept recordings (JSON Lines, 10 Hz) of the paper's
scenarios. Run from the repository root: python3 examples/make_recordings.py

Each scenario is a list of segments (start, end, fields); `distance` may be a
(from, to) pair, ramped linearly over the segment. Keys left out mean "not
perceived"."""
import json

RATE = 10.0


def frames(segments, end):
    out = []
    n = int(round(end * RATE))
    for i in range(n):
        t = round(i / RATE, 3)
        frame = {"t": t}
        for (a, b, fields) in segments:
            if a <= t < b:
                for k, v in fields.items():
                    if isinstance(v, tuple):
                        f = (t - a) / (b - a)
                        v = round(v[0] + (v[1] - v[0]) * f, 3)
                    frame[k] = v
        out.append(frame)
    return out


def person(pid, distance, **kw):
    d = {"human_present": True, "partner": pid, "face": True, "distance": distance}
    d.update(kw)
    return d


SCENARIOS = {
    # Someone walks up, is asked to step into view, is greeted, greets back
    # and talks while looking at the robot.
    "first_encounter": ([
        (1.0, 2.5, person("p1", (4.0, 2.2), looking="forward")),
        (2.5, 14.0, person("p1", 1.8, skeleton=True, looking="forward")),
        (4.0, 5.0, {"hand_gesture": "wave_both_hands", "facial_expression": "smile"}),
        (6.0, 6.5, {"head_gesture": "nod"}),
        (8.0, 9.0, {"facial_expression": "laugh", "body_posture": "open"}),
        (11.0, 11.5, {"head_gesture": "nod"}),
    ], 14.0),
    # A greeted partner stops looking at the robot and finally walks away.
    "engagement_lost": ([
        (0.0, 10.0, person("p1", 1.5, skeleton=True, looking="forward")),
        (0.5, 1.5, {"hand_gesture": "wave_one_hand", "facial_expression": "smile"}),
        (4.0, 10.0, {"looking": "away", "facial_expression": "neutral"}),
        (7.0, 7.5, {"head_gesture": "shake"}),
    ], 14.0),
    # Someone comes far too close, stays, then steps back.
    "too_close": ([
        (0.0, 12.0, person("p1", 2.0, skeleton=True, looking="forward")),
        (0.3, 1.0, {"hand_gesture": "wave_one_hand"}),
        (2.0, 3.0, {"distance": (2.0, 0.3)}),
        (3.0, 7.0, {"distance": 0.3, "facial_expression": "laugh"}),
        (7.0, 8.0, {"distance": (0.3, 1.5)}),
        (8.0, 12.0, {"distance": 1.5}),
    ], 12.0),
    # A greeted partner gives the robot a command and watches it carry it out.
    "command": ([
        (0.0, 9.0, person("p1", 1.5, skeleton=True, looking="forward")),
        (0.3, 1.0, {"hand_gesture": "wave_one_hand"}),
        (2.0, 2.2, {"command": "come_here", "hand_gesture": "pointing"}),
    ], 9.0),
    # Nobody is there: after a while the robot entertains itself.
    "nobody": ([], 20.0),
    # One partner leaves, another arrives and is greeted in turn.
    "two_partners": ([
        (0.0, 5.0, person("p1", 1.6, skeleton=True, looking="forward")),
        (0.5, 1.5, {"hand_gesture": "wave_both_hands", "facial_expression": "smile"}),
        (6.0, 13.0, person("p2", (3.0, 1.4), skeleton=True, looking="forward")),
        (8.0, 9.0, {"hand_gesture": "wave_one_hand", "facial_expression": "smile"}),
    ], 13.0),
    # Annotated sessions for the lively profile (profiles/lively/).
    # Someone walks up, greets the robot first with one hand and a smile,
    # nods along and keeps looking at it.
    "greeted_back": ([
        (0.0, 2.0, person("p3", (3.5, 1.6), looking="forward")),
        (2.0, 15.0, person("p3", 1.6, skeleton=True, looking="forward")),
        (3.0, 4.0, {"hand_gesture": "wave_one_hand", "facial_expression": "smile"}),
        (7.0, 7.5, {"head_gesture": "nod"}),
        (10.0, 11.0, {"facial_expression": "smile", "body_posture": "leaning_forward"}),
    ], 15.0),
    # Someone stands in front of the robot, never greets it back and looks
    # away, arms crossed.
    "ignored": ([
        (0.0, 16.0, person("p4", 1.7, skeleton=True, looking="away")),
        (5.0, 16.0, {"body_posture": "arms_crossed"}),
    ], 16.0),
    # Someone walks up to talk, but never greets the robot back and keeps
    # looking down at their phone.
    "turned_away": ([
        (0.0, 2.0, person("p8", (3.0, 1.4), looking="down")),
        (2.0, 22.0, person("p8", 1.4, skeleton=True, looking="down")),
        (6.0, 6.5, {"head_gesture": "tilt"}),
    ], 22.0),
    # A greeted partner walks right up to the robot and stays there.
    "crowded": ([
        (0.0, 14.0, person("p5", 2.2, skeleton=True, looking="forward")),
        (0.5, 1.5, {"hand_gesture": "wave_both_hands", "facial_expression": "smile"}),
        (3.0, 4.0, {"distance": (2.2, 0.35)}),
        (4.0, 9.0, {"distance": 0.35}),
        (9.0, 10.0, {"distance": (0.35, 2.0)}),
        (10.0, 14.0, {"distance": 2.0}),
    ], 14.0),
    # A partner says goodbye and leaves; the robot is alone for half a minute.
    "left_alone": ([
        (0.0, 4.0, person("p6", 1.5, skeleton=True, looking="forward")),
        (0.5, 1.5, {"hand_gesture": "wave_one_hand", "facial_expression": "smile"}),
        (3.0, 4.0, {"distance": (1.5, 4.5), "looking": "away"}),
    ], 34.0),
    # A greeted partner tells the robot to stop, with the stop sign.
    "stop_command": ([
        (0.0, 10.0, person("p7", 1.4, skeleton=True, looking="forward")),
        (0.3, 1.0, {"hand_gesture": "wave_one_hand"}),
        (4.0, 4.3, {"command": "stop", "hand_gesture": "stop_sign"}),
    ], 10.0),
}

for name, (segments, end) in SCENARIOS.items():
    with open(f"examples/{name}.jsonl", "w") as f:
        for frame in frames(segments, end):
            f.write(json.dumps(frame, separators=(",", ":")) + "\n")
