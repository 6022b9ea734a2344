#!/usr/bin/env python3
"""Drive many characters of `appraise serve` over HTTP (standard library only).

    appraise serve &                       # listens on http://127.0.0.1:7878
    python3 examples/client.py --agents 1000

Each agent is created with its own seed, fed one of the shipped recordings
(examples/*.jsonl) in batches of frames, as a game would post what each of
its characters perceives, and read back. The summary says what the agents
ended up feeling; open the printed dashboard address to watch any of them.
"""

import argparse
import collections
import concurrent.futures
import http.client
import json
import pathlib
import sys
import time
import urllib.parse

HERE = pathlib.Path(__file__).resolve().parent
RECORDINGS = sorted(p for p in HERE.glob("*.jsonl"))


class Client:
    """One keep-alive connection to the server."""

    def __init__(self, base):
        url = urllib.parse.urlsplit(base)
        self.conn = http.client.HTTPConnection(url.hostname, url.port or 80, timeout=60)

    def call(self, method, path, body=None):
        data = body.encode() if isinstance(body, str) else body
        self.conn.request(method, path, body=data, headers={"content-type": "application/json"})
        reply = self.conn.getresponse()
        text = reply.read().decode()
        return reply.status, (json.loads(text) if text else None)


def drive(base, ids, batch, seed0):
    """Create, feed and read the agents `ids` over one connection."""
    client = Client(base)
    done = []
    for n, agent in ids:
        status, body = client.call("POST", "/api/agents", json.dumps({"id": agent, "seed": seed0 + n}))
        if status == 409:
            raise RuntimeError(
                f"creating {agent}: it exists already (an earlier run?): use another --prefix, "
                "restart the server, or pass --delete to remove a run's agents at its end"
            )
        if status != 201:
            raise RuntimeError(f"creating {agent}: {status} {body}")
        frames = RECORDINGS[n % len(RECORDINGS)].read_text().splitlines()
        actions = 0
        for i in range(0, len(frames), batch):
            status, body = client.call("POST", f"/api/agents/{agent}/frames", "\n".join(frames[i : i + batch]))
            if status != 200:
                raise RuntimeError(f"feeding {agent}: {status} {body}")
            actions += len(body["actions"])
        status, board = client.call("GET", f"/api/agents/{agent}")
        done.append((agent, len(frames), actions, board["tick"]["emotion"], board["tick"]["winner"]))
    return done


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--url", default="http://127.0.0.1:7878", help="the server (default %(default)s)")
    p.add_argument("--agents", type=int, default=100, help="how many characters (default %(default)s)")
    p.add_argument("--batch", type=int, default=20, help="frames per request (default %(default)s)")
    p.add_argument("--workers", type=int, default=8, help="connections in parallel (default %(default)s)")
    p.add_argument("--seed", type=int, default=0, help="agent n gets seed SEED + n")
    p.add_argument("--prefix", default="npc", help="agent ids are PREFIX-n")
    p.add_argument("--delete", action="store_true", help="delete the agents at the end")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    args = p.parse_args()

    ids = [(n, f"{args.prefix}-{n}") for n in range(args.agents)]
    shares = [ids[w :: args.workers] for w in range(args.workers)]
    started = time.monotonic()
    with concurrent.futures.ThreadPoolExecutor(args.workers) as pool:
        jobs = [pool.submit(drive, args.url, share, args.batch, args.seed) for share in shares if share]
        results = [r for job in jobs for r in job.result()]
    seconds = time.monotonic() - started

    frames = sum(r[1] for r in results)
    summary = {
        "agents": len(results),
        "frames": frames,
        "actions": sum(r[2] for r in results),
        "seconds": round(seconds, 3),
        "frames_per_second": round(frames / seconds) if seconds > 0 else None,
        "emotions": dict(collections.Counter(r[3] for r in results).most_common()),
        "winners": dict(collections.Counter(str(r[4]) for r in results).most_common()),
    }
    if args.delete:
        client = Client(args.url)
        for _, agent in ids:
            status, _ = client.call("DELETE", f"/api/agents/{agent}")
            if status != 204:
                raise RuntimeError(f"deleting {agent}: {status}")
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"{summary['agents']} agents, {frames} frames, {summary['actions']} actions "
              f"in {seconds:.2f} s ({summary['frames_per_second']} frames/s)")
        print("feeling at the end:", ", ".join(f"{w} {n}" for w, n in summary["emotions"].items()))
        if not args.delete:
            print(f"watch one: {args.url}/?agent={ids[0][1]}")


if __name__ == "__main__":
    try:
        main()
    except (OSError, RuntimeError) as e:
        sys.exit(f"error: {e}")
