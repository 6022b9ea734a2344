"""A ROS 2 node as rmw_zenoh would be, written against the Python
eclipse-zenoh wheel and pycdr2 (an independent zenoh and CDR
implementation): it declares liveliness tokens, publishes REP-155 topics
with rmw_zenoh keys, attachments and CDR, and records and checks what
appraise publishes. Prints one JSON object: what it saw and every problem.

usage: peer.py ENDPOINT SCENARIO   (SCENARIO: encounter | return)
"""

import hashlib
import json
import os
import struct
import sys
import time
from dataclasses import dataclass

import zenoh
import zenoh.ext
from pycdr2 import IdlStruct
from pycdr2.types import float32, float64, int32, sequence, uint8, uint32

DOMAIN = 0


# ---------------------------------------------------------------- types

@dataclass
class Time(IdlStruct, typename="builtin_interfaces/msg/Time"):
    sec: int32
    nanosec: uint32


@dataclass
class Header(IdlStruct, typename="std_msgs/msg/Header"):
    stamp: Time
    frame_id: str


@dataclass
class String(IdlStruct, typename="std_msgs/msg/String"):
    data: str


@dataclass
class IdsList(IdlStruct, typename="hri_msgs/msg/IdsList"):
    header: Header
    ids: sequence[str]


@dataclass
class Expression(IdlStruct, typename="hri_msgs/msg/Expression"):
    header: Header
    expression: str
    valence: float32
    arousal: float32
    confidence: float32


@dataclass
class EngagementLevel(IdlStruct, typename="hri_msgs/msg/EngagementLevel"):
    header: Header
    level: uint8


@dataclass
class Gesture(IdlStruct, typename="hri_msgs/msg/Gesture"):
    header: Header
    gesture: uint8


@dataclass
class BodyPosture(IdlStruct, typename="hri_msgs/msg/BodyPosture"):
    header: Header
    posture: uint8


@dataclass
class Intent(IdlStruct, typename="hri_actions_msgs/msg/Intent"):
    intent: str
    data: str
    source: str
    modality: str
    priority: uint8
    confidence: float32


@dataclass
class Vector3(IdlStruct, typename="geometry_msgs/msg/Vector3"):
    x: float64
    y: float64
    z: float64


@dataclass
class Quaternion(IdlStruct, typename="geometry_msgs/msg/Quaternion"):
    x: float64
    y: float64
    z: float64
    w: float64


@dataclass
class Transform(IdlStruct, typename="geometry_msgs/msg/Transform"):
    translation: Vector3
    rotation: Quaternion


@dataclass
class TransformStamped(IdlStruct, typename="geometry_msgs/msg/TransformStamped"):
    header: Header
    child_frame_id: str
    transform: Transform


@dataclass
class TFMessage(IdlStruct, typename="tf2_msgs/msg/TFMessage"):
    transforms: sequence[TransformStamped]


# REP-2016 type descriptions (fields only), to hash on our own.
PRIM = {"int8": 2, "uint8": 3, "int32": 6, "uint32": 7, "float32": 10, "float64": 11, "bool": 15, "string": 17}
FIELDS = {
    "builtin_interfaces/msg/Time": [("sec", "int32"), ("nanosec", "uint32")],
    "std_msgs/msg/Header": [("stamp", "builtin_interfaces/msg/Time"), ("frame_id", "string")],
    "std_msgs/msg/String": [("data", "string")],
    "hri_msgs/msg/IdsList": [("header", "std_msgs/msg/Header"), ("ids", "string[]")],
    "hri_msgs/msg/Expression": [("header", "std_msgs/msg/Header"), ("expression", "string"),
                                ("valence", "float32"), ("arousal", "float32"), ("confidence", "float32")],
    "hri_msgs/msg/EngagementLevel": [("header", "std_msgs/msg/Header"), ("level", "uint8")],
    "hri_msgs/msg/Gesture": [("header", "std_msgs/msg/Header"), ("gesture", "uint8")],
    "hri_msgs/msg/BodyPosture": [("header", "std_msgs/msg/Header"), ("posture", "uint8")],
    "hri_actions_msgs/msg/Intent": [("intent", "string"), ("data", "string"), ("source", "string"),
                                    ("modality", "string"), ("priority", "uint8"), ("confidence", "float32")],
    "geometry_msgs/msg/Vector3": [("x", "float64"), ("y", "float64"), ("z", "float64")],
    "geometry_msgs/msg/Quaternion": [("x", "float64"), ("y", "float64"), ("z", "float64"), ("w", "float64")],
    "geometry_msgs/msg/Transform": [("translation", "geometry_msgs/msg/Vector3"), ("rotation", "geometry_msgs/msg/Quaternion")],
    "geometry_msgs/msg/TransformStamped": [("header", "std_msgs/msg/Header"), ("child_frame_id", "string"),
                                           ("transform", "geometry_msgs/msg/Transform")],
    "tf2_msgs/msg/TFMessage": [("transforms", "geometry_msgs/msg/TransformStamped[]")],
}


def field_type(t):
    seq = t.endswith("[]")
    base = t[:-2] if seq else t
    tid, nested = (1, base) if "/" in base else (PRIM[base], "")
    return {"type_id": tid + (144 if seq else 0), "capacity": 0, "string_capacity": 0, "nested_type_name": nested}, nested


def rihs01(name):
    def desc(n):
        return {"type_name": n, "fields": [{"name": f, "type": field_type(t)[0]} for f, t in FIELDS[n]]}
    refs, todo = set(), [name]
    while todo:
        for _, t in FIELDS[todo.pop()]:
            nested = field_type(t)[1]
            if nested and nested not in refs:
                refs.add(nested)
                todo.append(nested)
    d = {"type_description": desc(name), "referenced_type_descriptions": [desc(r) for r in sorted(refs)]}
    text = json.dumps(d, ensure_ascii=True, separators=(", ", ": "))
    return "RIHS01_" + hashlib.sha256(text.encode()).hexdigest()


def dds(name):
    pkg, sub, n = name.split("/")
    return f"{pkg}::{sub}::dds_::{n}_"


def key(topic, ty):
    return f"{DOMAIN}/{topic.strip('/')}/{dds(ty)}/{rihs01(ty)}"


# ---------------------------------------------------------------- peer

class Peer:
    def __init__(self, endpoint):
        conf = zenoh.Config()
        conf.insert_json5("mode", '"peer"')
        conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
        conf.insert_json5("scouting/multicast/enabled", "false")
        # As rmw_zenoh's session config: advanced publishers need it.
        conf.insert_json5("timestamping/enabled", "true")
        self.session = zenoh.open(conf)
        self.zid = str(self.session.zid())
        self.tokens = [self.session.liveliness().declare_token(f"@ros2_lv/{DOMAIN}/{self.zid}/0/0/NN/%/%/hri_test")]
        self.pubs = {}
        self.seq = {}
        self.samples = []
        self.subs = []
        for topic, ty in [("/robot_face/expression", "hri_msgs/msg/Expression"),
                          ("/appraise/actions", "std_msgs/msg/String"),
                          ("/appraise/trace", "std_msgs/msg/String")]:
            self.subs.append(self.session.declare_subscriber(
                f"{DOMAIN}/{topic.strip('/')}/{dds(ty)}/*",
                lambda s, topic=topic, ty=ty: self.samples.append((topic, ty, s))))
        self.gid = bytes(range(16))

    def publish(self, topic, ty, msg):
        k = key(topic, ty)
        if k not in self.pubs:
            n = len(self.pubs) + 1
            mangled = topic.replace("/", "%")
            self.tokens.append(self.session.liveliness().declare_token(
                f"@ros2_lv/{DOMAIN}/{self.zid}/0/{n}/MP/%/%/hri_test/{mangled}/{dds(ty)}/{rihs01(ty)}/::,10:,:,:,,"))
            self.pubs[k] = self.session.declare_publisher(k)
            self.seq[k] = 0
        self.seq[k] += 1
        attachment = struct.pack("<qqB", self.seq[k], time.time_ns(), 16) + self.gid
        self.pubs[k].put(msg.serialize(), attachment=attachment)

    def latched(self, topic, ty, msg):
        """Publish once on a transient-local topic, as rmw_zenoh does: an
        advanced publisher that keeps the sample in its cache for
        subscribers that come later."""
        k = key(topic, ty)
        n = len(self.pubs) + 1
        mangled = topic.replace("/", "%")
        self.tokens.append(self.session.liveliness().declare_token(
            f"@ros2_lv/{DOMAIN}/{self.zid}/0/{n}/MP/%/%/hri_test/{mangled}/{dds(ty)}/{rihs01(ty)}/:1:,1:,:,:,,"))
        self.pubs[k] = zenoh.ext.declare_advanced_publisher(
            self.session, k, cache=zenoh.ext.CacheConfig(max_samples=1), publisher_detection=True)
        self.seq[k] = 1
        attachment = struct.pack("<qqB", 1, time.time_ns(), 16) + self.gid
        self.pubs[k].put(msg.serialize(), attachment=attachment)

    def header(self, frame=""):
        t = time.time()
        return Header(Time(int(t), int((t % 1) * 1e9)), frame)

    def tracked(self, persons, faces, bodies):
        self.publish("/humans/persons/tracked", "hri_msgs/msg/IdsList", IdsList(self.header(), persons))
        self.publish("/humans/faces/tracked", "hri_msgs/msg/IdsList", IdsList(self.header(), faces))
        self.publish("/humans/bodies/tracked", "hri_msgs/msg/IdsList", IdsList(self.header(), bodies))

    def person_at(self, pid, x):
        ident = Quaternion(0.0, 0.0, 0.0, 1.0)
        tf = TFMessage([
            TransformStamped(self.header("map"), "base_link", Transform(Vector3(0.0, 0.0, 0.0), ident)),
            TransformStamped(self.header("map"), f"person_{pid}", Transform(Vector3(x, 0.0, 1.6), ident)),
        ])
        self.publish("/tf", "tf2_msgs/msg/TFMessage", tf)

    def liveliness(self):
        return sorted(str(r.ok.key_expr) for r in self.session.liveliness().get(f"@ros2_lv/{DOMAIN}/**", timeout=2.0) if r.ok)


def run_for(seconds, step):
    end = time.time() + seconds
    while time.time() < end:
        step()
        time.sleep(0.1)


def main():
    endpoint, scenario = sys.argv[1], sys.argv[2]
    p = Peer(endpoint)
    problems = []
    time.sleep(1.0)  # let the sessions meet
    middle = []
    if scenario == "encounter":
        # Someone appears 2.5 m away, engaged, smiling, standing; waves;
        # comes too close; leaves. A face no person owns (f9, angry) is
        # listed first; p1's face is named by its face_id, latched before
        # p1 is tracked (appraise subscribes to it only then).
        p.latched("/humans/persons/p1/face_id", "std_msgs/msg/String", String("f1"))
        time.sleep(0.3)

        def engaged():
            p.tracked(["p1"], ["f9", "f1"], ["b1"])
            p.publish("/humans/faces/f9/expression", "hri_msgs/msg/Expression",
                      Expression(p.header(), "angry", -0.8, 0.6, 0.9))
            p.person_at("p1", 2.5)
            p.publish("/humans/persons/p1/engagement_status", "hri_msgs/msg/EngagementLevel",
                      EngagementLevel(p.header(), 3))
            p.publish("/humans/faces/f1/expression", "hri_msgs/msg/Expression",
                      Expression(p.header(), "happy", 0.8, 0.4, 0.9))
            p.publish("/humans/bodies/b1/posture", "hri_msgs/msg/BodyPosture", BodyPosture(p.header(), 1))
        run_for(1.5, engaged)
        middle = p.liveliness()
        run_for(1.0, lambda: (p.tracked(["p1"], ["f9", "f1"], ["b1"]), p.person_at("p1", 2.5),
                              p.publish("/humans/bodies/b1/gesture", "hri_msgs/msg/Gesture", Gesture(p.header(), 6))))
        run_for(2.0, lambda: (p.tracked(["p1"], ["f9", "f1"], ["b1"]), p.person_at("p1", 0.3)))
        run_for(1.5, lambda: p.tracked([], [], []))
    else:
        run_for(1.5, lambda: (p.tracked(["p2"], [], []), p.person_at("p2", 1.5)))
        run_for(1.0, lambda: (p.tracked(["p2"], [], []), p.person_at("p2", 1.5),
                              p.publish("/intents", "hri_actions_msgs/msg/Intent",
                                        Intent("__intent_stop_activity__", "{}", "__remote_supervisor__",
                                               "__modality_speech__", 128, 1.0))))
    tokens = p.liveliness()
    time.sleep(0.3)
    seen = {"expression": [], "actions": [], "trace": []}
    seqs = {}
    for topic, ty, s in list(p.samples):
        k = str(s.key_expr)
        want = key(topic, ty)
        if k != want:
            problems.append(f"key {k} is not {want}")
        att = s.attachment
        raw = att.to_bytes() if att is not None else b""
        if len(raw) != 33 or raw[16] != 16:
            problems.append(f"{topic}: attachment {raw.hex()} is not seq, timestamp, gid")
        else:
            seq, stamp = struct.unpack("<qq", raw[:16])
            if seq <= seqs.get(topic, 0):
                problems.append(f"{topic}: sequence {seq} after {seqs.get(topic)}")
            seqs[topic] = seq
            if abs(stamp - time.time_ns()) > 60e9:
                problems.append(f"{topic}: timestamp {stamp} is not now")
        payload = s.payload.to_bytes()
        if payload[:4] != b"\x00\x01\x00\x00":
            problems.append(f"{topic}: encapsulation {payload[:4].hex()}")
        if ty == "hri_msgs/msg/Expression":
            e = Expression.deserialize(payload)
            seen["expression"].append([e.expression, round(e.valence, 3), round(e.arousal, 3)])
        else:
            text = String.deserialize(payload).data
            seen["actions" if topic.endswith("actions") else "trace"].append(text)
    lines = [json.loads(line) for line in seen["trace"]]
    winners = [line["winner"] for line in lines]
    greeting = [line["motives"]["Greeting"]["event"] for line in lines]
    stimulus = [line["stimulus"] for line in lines]
    faces = [line.get("why", {}).get("percepts", {}).get("facial_expression") or "-" for line in lines]
    print(json.dumps({
        "zid": p.zid,
        "tokens": [t for t in tokens if "/hri_test" not in t],
        "tokens_while_tracked": [t for t in middle if "/hri_test" not in t],
        "greeting": greeting,
        "stimulus": stimulus,
        "faces": faces,
        "problems": problems,
        "expressions": seen["expression"],
        "actions": seen["actions"],
        "winners": winners,
        "hashes": {t: rihs01(t) for t in ["hri_msgs/msg/Expression", "std_msgs/msg/String"]},
    }))


if __name__ == "__main__":
    main()
    sys.stdout.flush()
    # Closing the zenoh session at interpreter exit can wait on the network;
    # everything is printed, so leave at once.
    os._exit(0)
