"""How fast the engine runs from Python: `Agent.run` on a 200,000-frame
recording (a path, and a list of JSON lines), `Agent.feed` on dicts, and
`Crowd.run`. For people, not CI: figures move with the machine's load.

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
        crowd = [{"agent": f"npc{i % 100}", **f} for i, f in enumerate(frames)]
        report["Crowd.run(dicts), 100 agents"] = best(lambda: appraise.Crowd(profile).run(crowd), args.repeat)
        for what, seconds in report.items():
            print(f"{what:32} {n / seconds / 1e6:6.2f} M frames/s  ({seconds * 1e3:7.1f} ms, {seconds / n * 1e9:6.0f} ns a frame)")


if __name__ == "__main__":
    main()
