"""A REP-155 perception pipeline in real rclpy (ROS 2 Jazzy, FastDDS), and
`appraise ros --rmw dds` beside it, for tests/ros_dds.rs.

Run inside a loopback-only network namespace (tests/rclpy/netns) with the
environment of tests/rclpy/env.sh:

    python pipeline.py APPRAISE_BIN PROFILE_DIR TRACE_FILE

What it does, as a person manager, a face and body tracker, an intent
recogniser and a TF broadcaster would:

1. latches `/tf_static` (base_link -> head_camera) and starts appraise only
   then, so the static transform reaches appraise only if it is received as
   transient-local;
2. polls the ROS graph until node `appraise` is listed with its publishers
   and subscriptions (and says how long that took);
3. plays a story: a bystander (person p1, face f1 listed first, angry) and
   the partner (p2, engaged, face f2 smiling, body b2) at 2.5 m; p2 waves;
   p2 comes within 0.3 m; an intent; p2 leaves;
4. measures the latency from a percept message to the first trace line and
   expression that show it (the partner's face toggling smile and sad);

and prints one JSON object: the graph, the trace lines and expressions
received over DDS with their arrival times, the story's phase times, and the
latency samples. Assertions are the Rust test's.
"""

import json
import os
import subprocess
import sys
import time

import rclpy
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from geometry_msgs.msg import TransformStamped
from hri_actions_msgs.msg import Intent
from hri_msgs.msg import BodyPosture, EngagementLevel, Expression, Gesture, IdsList
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


class Pipeline:
    def __init__(self):
        self.node = rclpy.create_node("hri_pipeline")
        self.pubs = {}
        self.trace = []
        self.expressions = []
        self.node.create_subscription(String, "/appraise/trace", self.on_trace, RELIABLE)
        self.node.create_subscription(Expression, "/robot_face/expression", self.on_expression, RELIABLE)

    def on_trace(self, m):
        self.trace.append((time.monotonic(), json.loads(m.data)))

    def on_expression(self, m):
        self.expressions.append((time.monotonic(), m.expression, m.valence, m.arousal, m.confidence))

    def pub(self, ty, topic, qos=RELIABLE):
        if topic not in self.pubs:
            self.pubs[topic] = self.node.create_publisher(ty, topic, qos)
        return self.pubs[topic]

    def stamp(self, m, frame=""):
        m.header.stamp = self.node.get_clock().now().to_msg()
        m.header.frame_id = frame
        return m

    def tracked(self, persons, faces, bodies):
        for topic, ids in [("/humans/persons/tracked", persons), ("/humans/faces/tracked", faces),
                           ("/humans/bodies/tracked", bodies)]:
            self.pub(IdsList, topic).publish(self.stamp(IdsList(ids=ids)))

    def match(self, person, face, body):
        # As hri_person_manager does: latched, once.
        self.pub(String, f"/humans/persons/{person}/face_id", LATCHED).publish(String(data=face))
        self.pub(String, f"/humans/persons/{person}/body_id", LATCHED).publish(String(data=body))

    def transform(self, parent, child, x, y=0.0):
        t = TransformStamped()
        self.stamp(t, parent)
        t.child_frame_id = child
        t.transform.translation.x = x
        t.transform.translation.y = y
        t.transform.rotation.w = 1.0
        return t

    def people_at(self, partner_x, bystander_x=3.5):
        # Persons in the camera's frame, which only /tf_static ties to the robot.
        msg = TFMessage(transforms=[self.transform("head_camera", "person_p2", partner_x),
                                    self.transform("head_camera", "person_p1", bystander_x, 1.0)])
        self.pub(TFMessage, "/tf").publish(msg)

    def face(self, face, expression):
        self.pub(Expression, f"/humans/faces/{face}/expression").publish(
            self.stamp(Expression(expression=expression, valence=0.5, arousal=0.3, confidence=0.9)))

    def engaged(self, person, level):
        self.pub(EngagementLevel, f"/humans/persons/{person}/engagement_status").publish(
            self.stamp(EngagementLevel(level=level)))

    def scene(self, partner_x):
        """What the perception pipeline repeats at 10 Hz while both are there."""
        self.tracked(["p1", "p2"], ["f1", "f2"], ["b1", "b2"])
        self.people_at(partner_x)
        self.engaged("p1", EngagementLevel.DISENGAGED)
        self.engaged("p2", EngagementLevel.ENGAGED)
        self.face("f1", "angry")
        self.face("f2", "happy")
        self.pub(BodyPosture, "/humans/bodies/b2/posture").publish(self.stamp(BodyPosture(posture=BodyPosture.STANDING)))

    def spin_for(self, seconds, step=None):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if step:
                step()
            tick_end = time.monotonic() + 0.1
            while time.monotonic() < tick_end:
                rclpy.spin_once(self.node, timeout_sec=max(0.0, tick_end - time.monotonic()))


    def spin_exact(self, seconds):
        end = time.monotonic() + seconds
        while (left := end - time.monotonic()) > 0:
            rclpy.spin_once(self.node, timeout_sec=min(left, 0.005))


def graph_of(node, name):
    found = [(n, ns) for n, ns in node.get_node_names_and_namespaces() if n == name]
    if not found:
        return None
    n, ns = found[0]
    pubs = node.get_publisher_names_and_types_by_node(n, ns)
    subs = node.get_subscriber_names_and_types_by_node(n, ns)
    return {"namespace": ns,
            "publishers": {t: types for t, types in pubs},
            "subscriptions": {t: types for t, types in subs}}


def main():
    binary, profile, trace_file = sys.argv[1:4]
    rclpy.init()
    p = Pipeline()
    # Latched before appraise exists.
    static = p.pub(TFMessage, "/tf_static", LATCHED)
    static.publish(TFMessage(transforms=[p.transform("base_link", "head_camera", 0.0)]))
    p.spin_for(0.5)
    appraise = subprocess.Popen(
        [binary, "ros", "--rmw", "dds", "--profile", profile, "--duration", "60", "--why", "--trace", trace_file],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    started = time.monotonic()
    out = {"phases": {}}
    try:
        graph = None
        # Data flows before the graph lists the node: poll for up to 30 s.
        while time.monotonic() - started < 30:
            graph = graph_of(p.node, "appraise")
            if graph and "/robot_face/expression" in graph["publishers"] \
                    and "/humans/persons/tracked" in graph["subscriptions"]:
                break
            p.spin_for(0.5)
        out["graph"] = graph
        out["graph_after_s"] = round(time.monotonic() - started, 2)
        out["graph_topics"] = {t: types for t, types in p.node.get_topic_names_and_types()}

        p.match("p1", "f1", "b1")
        p.match("p2", "f2", "b2")
        phases = out["phases"]
        phases["appears"] = time.monotonic()
        p.spin_for(6.0, lambda: p.scene(2.5))
        phases["waves"] = time.monotonic()

        def wave():
            p.scene(2.5)
            p.pub(Gesture, "/humans/bodies/b2/gesture").publish(p.stamp(Gesture(gesture=Gesture.WAVING)))
            # The bystander crosses its arms: not the partner's gesture.
            p.pub(Gesture, "/humans/bodies/b1/gesture").publish(p.stamp(Gesture(gesture=Gesture.ARMS_CROSSED)))
        p.spin_for(1.5, wave)
        phases["too_close"] = time.monotonic()
        p.spin_for(3.0, lambda: p.scene(0.3))
        phases["intent"] = time.monotonic()

        def intent():
            p.scene(1.5)
            p.pub(Intent, "/intents").publish(Intent(intent=Intent.STOP_ACTIVITY, data="{}",
                                                     source="__remote_supervisor__", modality="__modality_speech__",
                                                     priority=128, confidence=1.0))
        p.spin_for(1.0, intent)
        # Latency: the partner's face toggles; each change is timed to the
        # first trace line (and expression message after it) that shows it.
        phases["latency"] = time.monotonic()
        samples = []
        face = "happy"
        for i in range(40):
            face = "sad" if face == "happy" else "happy"
            symbol = {"happy": "smile", "sad": "sad"}[face]
            seen_before = len(p.trace)
            p.tracked(["p1", "p2"], ["f1", "f2"], ["b1", "b2"])
            sent = time.monotonic()
            p.face("f2", face)
            got = None
            while time.monotonic() - sent < 2.0 and got is None:
                rclpy.spin_once(p.node, timeout_sec=0.005)
                for at, line in p.trace[seen_before:]:
                    if line.get("why", {}).get("percepts", {}).get("facial_expression") == symbol:
                        got = at
                        break
            if got is not None:
                samples.append(round((got - sent) * 1000, 2))
            # A pause that puts the next change at another phase of the
            # tick (the golden ratio's steps cover the period evenly).
            p.spin_exact(0.15 + 0.1 * ((i * 0.618034) % 1.0))
        out["latency_ms"] = samples
        phases["leaves"] = time.monotonic()
        p.spin_for(3.0, lambda: p.tracked([], [], []))
        phases["end"] = time.monotonic()
    finally:
        appraise.terminate()
        try:
            _, err = appraise.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            appraise.kill()
            _, err = appraise.communicate()
    out["appraise_status"] = appraise.returncode
    out["appraise_stderr"] = err.decode(errors="replace")
    out["trace"] = [[round(at - started, 3), line] for at, line in p.trace]
    out["expressions"] = [[round(at - started, 3), *rest] for at, *rest in p.expressions]
    out["phases"] = {k: round(v - started, 3) for k, v in out["phases"].items()}
    print(json.dumps(out))
    p.node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
