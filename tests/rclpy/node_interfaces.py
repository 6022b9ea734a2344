"""The standard interfaces of a ROS 2 node, as launch and `ros2` use them,
against `appraise ros --rmw dds`, in real rclpy (Jazzy, FastDDS), for
tests/ros_dds.rs:

    python node_interfaces.py APPRAISE_BIN PARAMS_FILE

Run inside a loopback-only network namespace (tests/rclpy/netns) with the
environment of tests/rclpy/env.sh. appraise is started with the argument
vector launch_ros's `Node(name="emotion", namespace="robot1",
parameters=[PARAMS_FILE], remappings=[...])` gives it; then a `/clock`
publisher runs simulated time at half the wall clock's pace from 1000 s,
and `ros2 param`'s services are called: list, get, a set of a live
parameter, a set of a read-only one. Prints one JSON object: the graph,
the trace lines with arrival times, the service answers, `/rosout` lines
and appraise's stderr. Assertions are the Rust test's.
"""

import json
import subprocess
import sys
import time

import rclpy
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from builtin_interfaces.msg import Time
from hri_msgs.msg import Expression
from rcl_interfaces.msg import Log, Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, ListParameters, SetParameters
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
ROSOUT = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                    durability=DurabilityPolicy.TRANSIENT_LOCAL)


def main():
    binary, params_file = sys.argv[1:3]
    rclpy.init()
    node = rclpy.create_node("ros2cli_probe")
    got = {"trace": [], "rosout": [], "stamps": [], "trace_elsewhere": 0}
    node.create_subscription(String, "/robot1/emotion/trace",
                             lambda m: got["trace"].append((time.monotonic(), json.loads(m.data))), RELIABLE)
    node.create_subscription(String, "/appraise/trace",
                             lambda m: got.__setitem__("trace_elsewhere", got["trace_elsewhere"] + 1), RELIABLE)
    node.create_subscription(Expression, "/robot_face/expression",
                             lambda m: got["stamps"].append(m.header.stamp.sec + m.header.stamp.nanosec * 1e-9),
                             RELIABLE)
    node.create_subscription(Log, "/rosout",
                             lambda m: got["rosout"].append({"name": m.name, "level": m.level, "msg": m.msg}), ROSOUT)
    clock = node.create_publisher(Clock, "/clock", RELIABLE)
    # What launch_ros's Node() appends (remappings, then the params file).
    argv = [binary, "ros", "--rmw", "dds", "--duration", "40",
            "--ros-args", "-r", "__node:=emotion", "-r", "__ns:=/robot1",
            "--params-file", params_file, "-r", "/intents:=/robot1/intents"]
    appraise = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    started = time.monotonic()
    out = {"argv": argv[1:]}
    sim = [1000.0]

    def tick_clock(dt):
        sim[0] += dt
        secs = int(sim[0])
        clock.publish(Clock(clock=Time(sec=secs, nanosec=int((sim[0] - secs) * 1e9))))

    def spin_for(seconds, clock_rate=None):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if clock_rate is not None:
                tick_clock(0.05 * clock_rate)
            step_end = time.monotonic() + 0.05
            while time.monotonic() < step_end:
                rclpy.spin_once(node, timeout_sec=max(0.0, step_end - time.monotonic()))

    def call(srv_type, name, request):
        client = node.create_client(srv_type, name)
        if not client.wait_for_service(timeout_sec=10.0):
            return None
        future = client.call_async(request)
        end = time.monotonic() + 10.0
        while not future.done() and time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
        return future.result()

    try:
        graph = None
        while time.monotonic() - started < 30:
            names = node.get_node_names_and_namespaces()
            if ("emotion", "/robot1") in names:
                graph = {"node": "/robot1/emotion",
                         "publishers": {t: ty for t, ty in node.get_publisher_names_and_types_by_node("emotion", "/robot1")},
                         "subscriptions": {t: ty for t, ty in node.get_subscriber_names_and_types_by_node("emotion", "/robot1")},
                         "services": {t: ty for t, ty in node.get_service_names_and_types_by_node("emotion", "/robot1")}}
                if "/robot1/emotion/trace" in graph["publishers"] and "/robot1/emotion/set_parameters" in graph["services"]:
                    break
            spin_for(0.3)
        out["graph"] = graph
        # The type hashes rclpy reads from appraise's endpoints (USER_DATA).
        hashes = {}
        if graph:
            for side, topics in (("pub", graph["publishers"]), ("sub", graph["subscriptions"])):
                for topic in topics:
                    infos = (node.get_publishers_info_by_topic(topic) if side == "pub"
                             else node.get_subscriptions_info_by_topic(topic))
                    for i in infos:
                        if i.node_name == "emotion":
                            hashes[f"{side} {topic}"] = [i.topic_type, str(i.topic_type_hash)]
        out["type_hashes"] = hashes
        # Simulated time: nothing moves before the first /clock.
        before_clock = len(got["trace"])
        spin_for(1.0)
        out["lines_before_clock"] = len(got["trace"]) - before_clock
        out["clock_start"] = sim[0]
        out["sim_start_at"] = time.monotonic() - started
        spin_for(6.0, clock_rate=0.5)
        out["sim_end"] = sim[0]
        out["sim_end_at"] = time.monotonic() - started
        base = "/robot1/emotion/"
        r = call(ListParameters, base + "list_parameters", ListParameters.Request())
        out["list"] = list(r.result.names) if r else None
        r = call(GetParameters, base + "get_parameters", GetParameters.Request(names=["tick_rate", "use_sim_time", "nope"]))
        out["get"] = [{"type": v.type, "double": v.double_value, "bool": v.bool_value} for v in r.values] if r else None
        live = Parameter(name="dialect", value=ParameterValue(type=ParameterType.PARAMETER_STRING, string_value="robin"))
        fixed = Parameter(name="tick_rate", value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=30.0))
        r = call(SetParameters, base + "set_parameters", SetParameters.Request(parameters=[live, fixed]))
        out["set"] = [{"ok": x.successful, "reason": x.reason} for x in r.results] if r else None
        spin_for(1.0, clock_rate=0.5)
    finally:
        appraise.terminate()
        try:
            _, err = appraise.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            appraise.kill()
            _, err = appraise.communicate()
    out["appraise_status"] = appraise.returncode
    out["appraise_stderr"] = err.decode(errors="replace")
    out["trace"] = [[round(at - started, 3), line["t"]] for at, line in got["trace"]]
    out["stamps"] = got["stamps"][-5:]
    out["rosout"] = got["rosout"]
    out["trace_elsewhere"] = got["trace_elsewhere"]
    print(json.dumps(out))
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
