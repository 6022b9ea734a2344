"""Whether `appraise ros --rmw dds` leaves the graph clean, in real rclpy
(Jazzy, FastDDS), for tests/ros_dds.rs:

    python graph_clean.py APPRAISE_BIN

Run inside a loopback-only network namespace (tests/rclpy/netns) with the
environment of tests/rclpy/env.sh. A person pQ (face fQ, latched face_id)
is tracked, then leaves, three times: how long until FastDDS no longer
counts appraise's per-id readers as matched, how many it counts while pQ is
back, and whether `ros2 node info` still lists them. Then a tracker that
gives a fresh person id every 66 ms (as ROS4HRI does on re-detection in a
crowd) for CHURN_S seconds: appraise's subscriptions in the graph and its
memory over time. Then appraise gets SIGINT: how long until its publishers
are gone. Prints one JSON object; assertions are the Rust test's.

    python graph_clean.py APPRAISE_BIN [CHURN_S]
"""

import json
import signal
import subprocess
import sys
import time

import rclpy
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from hri_msgs.msg import Expression, IdsList
from std_msgs.msg import String

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def main():
    binary = sys.argv[1]
    churn_s = float(sys.argv[2]) if len(sys.argv) > 2 else 30.0
    rclpy.init()
    n = rclpy.create_node("hri_face_detect")
    persons = n.create_publisher(IdsList, "/humans/persons/tracked", RELIABLE)
    faces = n.create_publisher(IdsList, "/humans/faces/tracked", RELIABLE)
    fid = n.create_publisher(String, "/humans/persons/pQ/face_id", LATCHED)
    fid.publish(String(data="fQ"))
    expr = n.create_publisher(Expression, "/humans/faces/fQ/expression", RELIABLE)
    appraise = subprocess.Popen([binary, "ros", "--rmw", "dds", "--duration", "120"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    out = {"cycles": []}

    def spin(seconds, ids=None):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if ids is not None:
                persons.publish(IdsList(ids=ids[0]))
                faces.publish(IdsList(ids=ids[1]))
                if ids[1]:
                    expr.publish(Expression(expression="happy"))
            step = time.monotonic() + 0.1
            while time.monotonic() < step:
                rclpy.spin_once(n, timeout_sec=max(0.0, step - time.monotonic()))

    def until(cond, limit, ids):
        t0 = time.monotonic()
        while time.monotonic() - t0 < limit:
            if cond():
                return round(time.monotonic() - t0, 2)
            spin(0.1, ids)
        return None

    try:
        started = time.monotonic()
        while time.monotonic() - started < 30 and n.count_publishers("/appraise/trace") == 0:
            spin(0.2)
        for _ in range(3):
            here = until(lambda: expr.get_subscription_count() > 0 and fid.get_subscription_count() > 0, 10,
                         (["pQ"], ["fQ"]))
            spin(1.0, (["pQ"], ["fQ"]))
            matched = {"expression": expr.get_subscription_count(), "face_id": fid.get_subscription_count()}
            gone = until(lambda: expr.get_subscription_count() == 0 and fid.get_subscription_count() == 0, 10,
                         ([], []))
            listed = [t for t, _ in n.get_subscriber_names_and_types_by_node("appraise", "/")]
            out["cycles"].append({"matched_after_s": here, "matched": matched, "unmatched_after_s": gone,
                                  "listed_after_leaving": [t for t in listed if "Q" in t]})
        # Churn: a fresh id every 66 ms, with a latched face_id each.
        rss = []
        t0 = time.monotonic()
        i = 0
        next_sample = 0.0
        while time.monotonic() - t0 < churn_s:
            pid = f"c{i}"
            persons.publish(IdsList(ids=[pid]))
            i += 1
            step = time.monotonic() + 0.066
            while time.monotonic() < step:
                rclpy.spin_once(n, timeout_sec=max(0.0, step - time.monotonic()))
            if time.monotonic() - t0 >= next_sample:
                with open(f"/proc/{appraise.pid}/status") as f:
                    kb = next(int(l.split()[1]) for l in f if l.startswith("VmRSS:"))
                subs = len(n.get_subscriber_names_and_types_by_node("appraise", "/"))
                rss.append({"at_s": round(time.monotonic() - t0, 1), "rss_kb": kb, "subscriptions": subs})
                next_sample += churn_s / 6
        persons.publish(IdsList(ids=[]))
        spin(2.0, ([], []))
        out["churn"] = {"ids": i, "samples": rss,
                        "subscriptions_after": len(n.get_subscriber_names_and_types_by_node("appraise", "/"))}
        out["publishers_before_exit"] = n.count_publishers("/appraise/trace")
        appraise.send_signal(signal.SIGINT)
        t0 = time.monotonic()
        appraise.wait(timeout=10)
        out["exit_s"] = round(time.monotonic() - t0, 3)
        left = until(lambda: n.count_publishers("/appraise/trace") == 0, 10, None)
        out["publishers_gone_after_exit_s"] = left
    finally:
        if appraise.poll() is None:
            appraise.kill()
        _, err = appraise.communicate()
    out["appraise_status"] = appraise.returncode
    out["appraise_stderr"] = err.decode(errors="replace")
    print(json.dumps(out))
    n.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
