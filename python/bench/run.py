"""How fast the engine runs from Python: `Agent.run` on a 200,000-frame
recording (a path, a list of JSON lines, a list of dicts, and a path into
columns), `Agent.feed` on dicts, `Tick.to_dict`, `to_columns`, and
`Crowd.run` of 1,000 agents. For people, not CI: figures move with the
machine's load.

    python python/bench/run.py [--frames N] [--repeat R]

The recording is the example recordings repeated with a running `t`.
"""

import argparse
import json
import pathlib
import tempfile
import time

import appraise

ROOT = pathlib.Path(__file__).resolve().parents[2]


def recording(n):
    """n frames: the examples one after another, again and again, `t` running on."""
    frames = []
    for path in sorted((ROOT / "examples").glob("*.jsonl")):
        frames += [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    out, t = [], 0.0
    while len(out) < n:
        for f in frames:
            if len(out) == n:
                break
            out.append({**f, "t": round(t, 3)})
            t += 0.1
    return out


def best(fn, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=200_000)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    frames = recording(args.frames)
    lines = [json.dumps(f) for f in frames]
    with tempfile.TemporaryDirectory() as tmp:
        path = pathlib.Path(tmp) / "long.jsonl"
        path.write_text("\n".join(lines) + "\n")
        profile = appraise.Profile()
        n = len(frames)
        report = {}
        report["run(path)"] = best(lambda: appraise.Agent(profile).run(path), args.repeat)
        report["run(lines)"] = best(lambda: appraise.Agent(profile).run(lines), args.repeat)
        report["run(dicts)"] = best(lambda: appraise.Agent(profile).run(frames), args.repeat)

        def feed_all():
            agent = appraise.Agent(profile)
            for f in frames:
                agent.feed(f)

        report["feed(dict) each"] = best(feed_all, args.repeat)
        report["run(path, columns=True)"] = best(lambda: appraise.Agent(profile).run(path, columns=True), args.repeat)
        ticks = appraise.Agent(profile).run(path)
        some = ticks[:20_000]
        per_tick = {}
        per_tick["to_dict() each"] = best(lambda: [t.to_dict() for t in some], args.repeat) * n / len(some)
        per_tick["to_columns(ticks)"] = best(lambda: appraise.to_columns(ticks), args.repeat)
        # 1,000 agents at once, each replaying the start of the recording:
        # frame k of every agent, then frame k + 1 of every agent.
        agents = 1000
        crowd = [{"agent": f"npc{a}", **f} for f in frames[: n // agents] for a in range(agents)]
        crowd_path = pathlib.Path(tmp) / "crowd.jsonl"
        crowd_path.write_text("".join(json.dumps(f) + "\n" for f in crowd))
        report_crowd = {
            "Crowd.run(path), 1,000 agents": best(lambda: appraise.Crowd(profile).run(crowd_path), args.repeat),
            "Crowd.run(dicts), 1,000 agents": best(lambda: appraise.Crowd(profile).run(crowd), args.repeat),
        }
        for what, seconds in report.items():
            print(f"{what:32} {n / seconds / 1e6:6.2f} M frames/s  ({seconds * 1e3:7.1f} ms, {seconds / n * 1e9:6.0f} ns a frame)")
        for what, seconds in per_tick.items():
            print(f"{what:32} {n / seconds / 1e6:6.2f} M ticks/s   ({seconds * 1e3:7.1f} ms, {seconds / n * 1e9:6.0f} ns a tick)")
        for what, seconds in report_crowd.items():
            m = len(crowd)
            print(f"{what:32} {m / seconds / 1e6:6.2f} M frames/s  ({seconds * 1e3:7.1f} ms, {seconds / m * 1e9:6.0f} ns a frame)")


if __name__ == "__main__":
    main()
