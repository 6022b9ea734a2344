#!/usr/bin/env python3
"""Compare the last `cargo bench` run with the committed baseline.

    cargo bench --bench engine            # criterion writes target/criterion/
    python3 benches/compare.py            # a table: baseline, now, ratio
    python3 benches/compare.py --save     # make the last run the baseline

Reads each benchmark's median (criterion's `new/estimates.json`) and its
name (`new/benchmark.json`), and `benches/baseline.json` (medians in
nanoseconds, with the machine they were measured on). Exits 1 when a
benchmark is more than --tolerance (default 25 %) slower than its
baseline, so a person (not CI: this machine is shared and noisy) sees a
regression at once. Standard library only.
"""
import argparse
import json
import os
import platform
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BASELINE = os.path.join(ROOT, "benches", "baseline.json")
CRITERION = os.path.join(ROOT, "target", "criterion")


def latest():
    """{benchmark id: median ns} of the last run."""
    out = {}
    for top, _dirs, files in os.walk(CRITERION):
        if os.path.basename(top) != "new" or "estimates.json" not in files:
            continue
        with open(os.path.join(top, "benchmark.json")) as f:
            name = json.load(f)["full_id"]
        with open(os.path.join(top, "estimates.json")) as f:
            out[name] = json.load(f)["median"]["point_estimate"]
    return out


def machine():
    """The CPU model and core count, as far as the system says."""
    name = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    name = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{name}, {os.cpu_count()} cores, {platform.system()}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--save", action="store_true", help="write the last run as the baseline")
    ap.add_argument("--tolerance", type=float, default=0.25, help="slower than this fraction fails")
    args = ap.parse_args()
    now = latest()
    if not now:
        sys.exit("no criterion results: run `cargo bench --bench engine` first")
    if args.save:
        doc = {
            "machine": machine(),
            "median_ns": dict(sorted(now.items())),
        }
        with open(BASELINE, "w") as f:
            json.dump(doc, f, indent=2)
            f.write("\n")
        print(f"saved {len(now)} medians to {os.path.relpath(BASELINE, ROOT)}")
        return
    with open(BASELINE) as f:
        base = json.load(f)
    print(f"baseline measured on: {base.get('machine', '?')}")
    print(f"{'benchmark':<40} {'baseline':>12} {'now':>12} {'now/base':>9}")
    worse = []
    for name in sorted(set(base["median_ns"]) | set(now)):
        b, n = base["median_ns"].get(name), now.get(name)
        if b is None or n is None:
            print(f"{name:<40} {fmt(b):>12} {fmt(n):>12} {'-':>9}")
            continue
        ratio = n / b
        mark = "  SLOWER" if ratio > 1 + args.tolerance else ""
        print(f"{name:<40} {fmt(b):>12} {fmt(n):>12} {ratio:>8.2f}x{mark}")
        if mark:
            worse.append(name)
    if worse:
        print(f"{len(worse)} benchmark(s) more than {args.tolerance:.0%} slower: {', '.join(worse)}")
        sys.exit(1)


def fmt(ns):
    if ns is None:
        return "-"
    for unit, div in (("s", 1e9), ("ms", 1e6), ("us", 1e3)):
        if ns >= div:
            return f"{ns / div:.2f} {unit}"
    return f"{ns:.1f} ns"


if __name__ == "__main__":
    main()
