"""What a ROS 2 engineer expects of `appraise ros --rmw dds` as a node, in
real rclpy (Jazzy, FastDDS), for tests/ros_dds.rs:

    python node_checks.py APPRAISE_BIN PROFILE_DIR

Run inside a loopback-only network namespace (tests/rclpy/netns) with the
environment of tests/rclpy/env.sh. A perception pipeline that publishes
everything with sensor-data QoS (best effort, volatile) and a `face_id` that
is not latched; a `/tf_static` publisher whose QoS cannot match (best effort,
transient-local); a late, latched subscriber of `/appraise/partner`; then the
pipeline dies (stops publishing). Prints one JSON object: the trace lines,
BML documents and partner messages with their arrival times, the phase times
and appraise's stderr. Assertions are the Rust test's.
"""

import json
import subprocess
import sys
import time

import rclpy
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data

from geometry_msgs.msg import TransformStamped
from hri_msgs.msg import EngagementLevel, Expression, IdsList
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
VOLATILE = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                      durability=DurabilityPolicy.VOLATILE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
# Cannot match a reliable reader.
BEST_EFFORT_LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT, history=HistoryPolicy.KEEP_LAST,
                                 durability=DurabilityPolicy.TRANSIENT_LOCAL)


def main():
    binary, profile = sys.argv[1:3]
    rclpy.init()
    node = rclpy.create_node("hri_sensor_pipeline")
    got = {"trace": [], "actions": [], "partner": []}
    node.create_subscription(String, "/appraise/trace", lambda m: got["trace"].append((time.monotonic(), json.loads(m.data))), RELIABLE)
    node.create_subscription(String, "/appraise/actions", lambda m: got["actions"].append((time.monotonic(), m.data)), RELIABLE)
    sensor = qos_profile_sensor_data
    persons = node.create_publisher(IdsList, "/humans/persons/tracked", sensor)
    faces = node.create_publisher(IdsList, "/humans/faces/tracked", sensor)
    tf = node.create_publisher(TFMessage, "/tf", sensor)
    expression = node.create_publisher(Expression, "/humans/faces/fA/expression", sensor)
    engagement = node.create_publisher(EngagementLevel, "/humans/persons/pA/engagement_status", sensor)
    face_id = node.create_publisher(String, "/humans/persons/pA/face_id", VOLATILE)
    bad_static = node.create_publisher(TFMessage, "/tf_static", BEST_EFFORT_LATCHED)

    def stamp(m):
        m.header.stamp = node.get_clock().now().to_msg()
        return m

    def scene():
        persons.publish(stamp(IdsList(ids=["pA"])))
        faces.publish(stamp(IdsList(ids=["fA"])))
        t = TransformStamped()
        stamp(t)
        t.header.frame_id = "base_link"
        t.child_frame_id = "person_pA"
        t.transform.translation.x = 1.5
        t.transform.rotation.w = 1.0
        tf.publish(TFMessage(transforms=[t]))
        expression.publish(stamp(Expression(expression="happy", valence=0.5, arousal=0.3, confidence=0.9)))
        engagement.publish(stamp(EngagementLevel(level=EngagementLevel.ENGAGED)))
        face_id.publish(String(data="fA"))

    def spin_for(seconds, step=None):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if step:
                step()
            tick_end = time.monotonic() + 0.1
            while time.monotonic() < tick_end:
                rclpy.spin_once(node, timeout_sec=max(0.0, tick_end - time.monotonic()))

    appraise = subprocess.Popen(
        [binary, "ros", "--rmw", "dds", "--profile", profile, "--duration", "40", "--why"],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    started = time.monotonic()
    phases = {}
    try:
        # Until appraise's trace arrives (its node is up).
        while time.monotonic() - started < 20 and not got["trace"]:
            spin_for(0.2)
        bad_static.publish(TFMessage(transforms=[]))
        phases["present"] = time.monotonic()
        spin_for(7.0, scene)
        # A late joiner: a latched subscriber still learns the partner.
        node.create_subscription(String, "/appraise/partner",
                                 lambda m: got["partner"].append((time.monotonic(), m.data)), LATCHED)
        spin_for(2.0, scene)
        # The pipeline dies: nothing more is published.
        phases["silent"] = time.monotonic()
        spin_for(5.0)
        phases["end"] = time.monotonic()
    finally:
        appraise.terminate()
        try:
            _, err = appraise.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            appraise.kill()
            _, err = appraise.communicate()
    rel = lambda at: round(at - started, 3)
    out = {
        "appraise_status": appraise.returncode,
        "appraise_stderr": err.decode(errors="replace"),
        "phases": {k: rel(v) for k, v in phases.items()},
        "trace": [[rel(at), line] for at, line in got["trace"]],
        "actions": [[rel(at), doc] for at, doc in got["actions"]],
        "partner": [[rel(at), text] for at, text in got["partner"]],
    }
    print(json.dumps(out))
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
