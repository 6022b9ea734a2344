//! `appraise ros --rmw dds` beside real ROS 2: rclpy (Jazzy, FastDDS, from
//! PyPI) playing a REP-155 perception pipeline and a TF broadcaster
//! (`tests/rclpy/pipeline.py`), in a network namespace that has only
//! loopback (`tests/rclpy/netns`: DDS discovery multicasts on every
//! interface, and nothing of it may leave the machine). And the zenoh
//! keys' type hashes against the ones rosidl generated in the same venv.
//!
//! `tests/rclpy/setup.sh` makes the venv (cached in `target/ros-jazzy`);
//! `.ci/run` runs it first. Without root or the venv these tests say why
//! and pass, unless `CI` is set: then they must run.

#![cfg(feature = "ros2")]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

mod common;

use std::path::PathBuf;
use std::process::Command;

use serde_json::Value;

/// The venv of `tests/rclpy/setup.sh`, made if it is not there (the
/// script is cached: a second call takes a second), or why there is none.
fn venv() -> Result<PathBuf, String> {
    let out = Command::new(common::root().join("tests/rclpy/setup.sh"))
        .current_dir(common::root())
        .output()
        .map_err(|e| format!("tests/rclpy/setup.sh: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "tests/rclpy/setup.sh failed:\n{}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()))
}

/// Skip (say why) outside CI; fail in CI.
fn or_skip<T>(r: Result<T, String>) -> Option<T> {
    match r {
        Ok(v) => Some(v),
        Err(why) if std::env::var_os("CI").is_none() => {
            eprintln!("skipped: {why} (set CI to make this a failure)");
            None
        }
        Err(why) => panic!("{why} (CI is set, so the rclpy test must run)"),
    }
}

/// Can this process make a network namespace (root, or a user namespace)?
fn netns_works() -> Result<(), String> {
    let out = Command::new(common::root().join("tests/rclpy/netns"))
        .arg("true")
        .output()
        .map_err(|e| format!("tests/rclpy/netns: {e}"))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(format!(
            "no loopback-only network namespace here (unshare --net needs root): {}",
            String::from_utf8_lossy(&out.stderr).trim()
        ))
    }
}

/// The pipeline's report.
fn pipeline(venv: &std::path::Path, trace: &std::path::Path) -> Value {
    // The paper's profile: the motives the pipeline checks (Greeting
    // completes, SelfPreservation, ObeyHumans win) follow its dynamics.
    let args = format!("profiles/paper '{}'", trace.display());
    rclpy_script(venv, "pipeline.py", &args)
}

/// The JSON report of a script of `tests/rclpy/` run beside appraise in
/// the loopback namespace.
fn rclpy_script(venv: &std::path::Path, script: &str, args: &str) -> Value {
    let script = format!(
        ". tests/rclpy/env.sh '{}' && exec python tests/rclpy/{script} '{}' {args}",
        venv.display(),
        env!("CARGO_BIN_EXE_appraise"),
    );
    let out = Command::new(common::root().join("tests/rclpy/netns"))
        .args(["bash", "-c", &script])
        .current_dir(common::root())
        // The pipeline's own middleware is FastDDS, the Jazzy default.
        .env_remove("RMW_IMPLEMENTATION")
        .env_remove("ROS_DOMAIN_ID")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "the rclpy pipeline failed:\n{stderr}");
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}\n{stderr}", String::from_utf8_lossy(&out.stdout)))
}

/// The trace lines that arrived in `[from, to)` seconds of the pipeline's
/// clock.
fn between(report: &Value, from: f64, to: f64) -> Vec<&Value> {
    report["trace"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| (from..to).contains(&e[0].as_f64().unwrap()))
        .map(|e| &e[1])
        .collect()
}

fn percept<'a>(line: &'a Value, channel: &str) -> &'a Value {
    &line["why"]["percepts"][channel]
}

/// The story of `tests/ros.rs`, over DDS, against real rclpy, with a
/// bystander listed first and the robot's TF tied to the camera only by a
/// static transform latched before appraise started.
#[test]
fn appraise_on_dds_beside_a_real_rclpy_rep155_pipeline() {
    let Some(venv) = or_skip(netns_works().and_then(|()| venv())) else {
        return;
    };
    let dir = common::tempdir();
    let trace = dir.path().join("trace.jsonl");
    let r = pipeline(&venv, &trace);
    let stderr = r["appraise_stderr"].as_str().unwrap();
    assert_eq!(r["appraise_status"], 0, "{stderr}");
    // Every message decoded and every subscription made.
    assert!(
        !stderr
            .lines()
            .any(|l| l.starts_with("ros: ") && !l.starts_with("ros: node")),
        "{stderr}"
    );

    // The ROS graph lists the node with its endpoints and their types.
    let graph = &r["graph"];
    assert!(graph.is_object(), "node `appraise` never appeared in the graph: {r:#}");
    let types = |side: &str, topic: &str| graph[side][topic].clone();
    assert_eq!(
        types("publishers", "/robot_face/expression"),
        serde_json::json!(["hri_msgs/msg/Expression"])
    );
    assert_eq!(
        types("publishers", "/appraise/trace"),
        serde_json::json!(["std_msgs/msg/String"])
    );
    assert_eq!(
        types("publishers", "/appraise/actions"),
        serde_json::json!(["std_msgs/msg/String"])
    );
    for (topic, ty) in [
        ("/humans/persons/tracked", "hri_msgs/msg/IdsList"),
        ("/humans/faces/tracked", "hri_msgs/msg/IdsList"),
        ("/tf", "tf2_msgs/msg/TFMessage"),
        ("/tf_static", "tf2_msgs/msg/TFMessage"),
        ("/intents", "hri_actions_msgs/msg/Intent"),
    ] {
        assert_eq!(types("subscriptions", topic), serde_json::json!([ty]), "{graph:#}");
    }
    eprintln!("the graph listed appraise after {} s", r["graph_after_s"]);

    let phase = |name: &str| r["phases"][name].as_f64().unwrap();
    // Appears, engaged and smiling at 2.5 m: the partner is p2 (engaged),
    // its face f2 (named by its latched face_id), not the bystander's f1
    // listed first (angry); its distance through the latched /tf_static.
    // (Per-id topics are subscribed once their id is tracked, and DDS takes
    // a moment to match them: the first second or so has no face yet. A
    // late reader gets a transient-local writer's history after the
    // writer's next heartbeat, 3 s apart in FastDDS: the static transform
    // can take that long.)
    let appears = between(&r, phase("appears") + 2.5, phase("waves"));
    assert!(!appears.is_empty());
    for line in &appears {
        assert_eq!(percept(line, "facial_expression"), "smile", "{line}");
        assert_eq!(percept(line, "human_present"), true);
    }
    let settled = between(&r, phase("appears") + 4.5, phase("waves"));
    assert!(!settled.is_empty());
    for line in &settled {
        let d = percept(line, "distance").as_f64().unwrap_or(f64::NAN);
        assert!(
            (d - 2.5).abs() < 0.01,
            "distance {d} without the static transform? {line}"
        );
    }
    // Until the partner's engagement arrives, the first tracked (the
    // bystander) is the partner by the policy; from then on, whenever the
    // engaged p2 is the partner, neither the bystander's face nor its
    // gesture is read as p2's.
    let all = between(&r, 0.0, f64::INFINITY);
    let p2 = percept(appears[0], "partner").clone();
    let as_p2: Vec<&&Value> = all.iter().filter(|l| percept(l, "partner") == &p2).collect();
    assert!(
        as_p2.len() * 2 > all.len(),
        "p2 was the partner in {} of {} ticks",
        as_p2.len(),
        all.len()
    );
    assert!(
        as_p2.iter().all(|l| percept(l, "facial_expression") != "angry"),
        "the bystander's face stood for the partner's"
    );
    assert!(
        as_p2.iter().all(|l| percept(l, "hand_gesture") != "fist"),
        "the bystander's gesture stood for the partner's"
    );
    // Trace and expression at the tick rate (10 Hz), over DDS.
    let (start, end) = (phase("appears"), phase("end"));
    let lines = between(&r, start, end).len() as f64;
    let rate = lines / (end - start);
    assert!((8.0..=11.0).contains(&rate), "{lines} trace lines in {} s", end - start);
    let expressions = r["expressions"].as_array().unwrap();
    let in_run = expressions
        .iter()
        .filter(|e| (start..end).contains(&e[0].as_f64().unwrap()))
        .count() as f64;
    assert!(
        (in_run - lines).abs() <= 2.0,
        "{in_run} expressions for {lines} trace lines"
    );

    // Waves: Greeting completes.
    let waves = between(&r, phase("waves"), phase("too_close"));
    assert!(
        waves.iter().any(|l| l["motives"]["Greeting"]["event"] == "completed"),
        "the wave did not greet"
    );
    // Too close (0.3 m): self-preservation wins.
    let close = between(&r, phase("too_close"), phase("intent"));
    assert!(
        close.iter().any(|l| l["winner"] == "SelfPreservation"),
        "never protected itself"
    );
    // An intent: the robot obeys.
    let intent = between(&r, phase("intent"), phase("latency"));
    assert!(
        intent.iter().any(|l| l["winner"] == "ObeyHumans"),
        "the intent was not obeyed"
    );
    // Leaves: nobody is there.
    let left = between(&r, phase("leaves") + 1.0, phase("end"));
    assert!(!left.is_empty());
    assert!(
        left.iter().all(|l| percept(l, "human_present") == false),
        "the person did not leave"
    );

    // Every face change reached the trace (the figures go to the README:
    // a measurement, not a timed assertion).
    let mut latency: Vec<f64> = r["latency_ms"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(latency.len() >= 38, "{} of 40 face changes seen", latency.len());
    latency.sort_by(f64::total_cmp);
    let at = |q: f64| latency[((latency.len() - 1) as f64 * q).round() as usize];
    eprintln!(
        "percept -> trace over DDS at 10 Hz: p50 {:.1} ms, p99 {:.1} ms, max {:.1} ms",
        at(0.5),
        at(0.99),
        at(1.0)
    );
    // And the trace file holds what was published.
    let written = std::fs::read_to_string(&trace).unwrap().lines().count() as f64;
    assert!(
        written >= all.len() as f64 - 2.0,
        "{written} lines written, {} received",
        all.len()
    );
}

/// As a node among others: a pipeline on sensor-data QoS (best effort)
/// with a face_id that is not latched is read; a writer whose QoS cannot
/// match is said once, with what to change; the partner is latched on
/// `/appraise/partner` and every BML action gazes at its frame; and when
/// the pipeline dies, the person is gone within `forget_after` (2 s) and
/// the robot says it addresses nobody.
#[test]
fn a_node_that_meets_the_pipelines_qos_and_forgets_a_dead_one() {
    let Some(venv) = or_skip(netns_works().and_then(|()| venv())) else {
        return;
    };
    let r = rclpy_script(&venv, "node_checks.py", "profiles/paper");
    let stderr = r["appraise_stderr"].as_str().unwrap();
    assert_eq!(r["appraise_status"], 0, "{stderr}");
    let said: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("ros: ") && !l.starts_with("ros: node"))
        .collect();
    assert_eq!(said.len(), 1, "{stderr}");
    assert!(
        said[0].starts_with("ros: /tf_static: a writer's QoS does not match")
            && said[0].contains("reliability = \"best_effort\""),
        "{stderr}"
    );
    let phase = |name: &str| r["phases"][name].as_f64().unwrap();
    let (present, silent) = (phase("present"), phase("silent"));
    // Best-effort lists, /tf and expression, a volatile face_id: all read.
    let seen = between(&r, present + 3.0, silent);
    assert!(seen.len() > 40, "{} trace lines", seen.len());
    for line in &seen {
        assert_eq!(percept(line, "human_present"), true, "{line}");
        assert_eq!(percept(line, "facial_expression"), "smile", "{line}");
        let d = percept(line, "distance").as_f64().unwrap_or(f64::NAN);
        assert!((d - 1.5).abs() < 0.01, "{line}");
    }
    // Each action addressed to the partner's frame while it is there.
    let actions: Vec<&str> = r["actions"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|a| (present + 3.0..silent).contains(&a[0].as_f64().unwrap()))
        .map(|a| a[1].as_str().unwrap())
        .collect();
    assert!(!actions.is_empty(), "no action while someone was there: {r:#}");
    for a in &actions {
        assert!(a.contains(r#"target="person_pA""#), "{a}");
    }
    // The late, latched subscriber got the partner, then nobody.
    let partner: Vec<&str> = r["partner"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p[1].as_str().unwrap())
        .collect();
    assert_eq!(partner, ["pA", ""], "{r:#}");
    // The pipeline died: no distance once the frame is older than 1 s,
    // nobody once the lists are 2 s old.
    for line in between(&r, silent + 1.5, phase("end")) {
        assert!(percept(line, "distance").is_null(), "a stale frame counted: {line}");
    }
    let gone = between(&r, silent + 2.5, phase("end"));
    assert!(!gone.is_empty());
    for line in gone {
        assert_eq!(percept(line, "human_present"), false, "a phantom person: {line}");
    }
}

/// Started as launch_ros's `Node(name=, namespace=, parameters=,
/// remappings=)` starts a node: named and namespaced, its private topics
/// in its namespace, remapped; parameters from the file; on `/clock`'s
/// time; `ros2 param` answered (a live parameter set, a read-only one
/// refused with why); its log on `/rosout`.
#[test]
fn a_node_started_as_launch_starts_it_with_parameters_sim_time_and_rosout() {
    let Some(venv) = or_skip(netns_works().and_then(|()| venv())) else {
        return;
    };
    let dir = common::tempdir();
    let params = dir.path().join("params.yaml");
    // As launch_ros writes `parameters=[{...}]`.
    std::fs::write(
        &params,
        "/**:\n  ros__parameters:\n    use_sim_time: true\n    tick_rate: 10.0\n",
    )
    .unwrap();
    let r = rclpy_script(&venv, "node_interfaces.py", &format!("'{}'", params.display()));
    let stderr = r["appraise_stderr"].as_str().unwrap();
    assert_eq!(r["appraise_status"], 0, "{stderr}");
    let graph = &r["graph"];
    assert!(graph.is_object(), "no /robot1/emotion in the graph: {r:#}");
    for topic in [
        "/robot1/emotion/trace",
        "/robot1/emotion/actions",
        "/robot1/emotion/partner",
        "/rosout",
    ] {
        assert!(graph["publishers"][topic].is_array(), "{topic}: {graph:#}");
    }
    for topic in ["/robot1/intents", "/clock"] {
        assert!(graph["subscriptions"][topic].is_array(), "{topic}: {graph:#}");
    }
    assert_eq!(r["trace_elsewhere"], 0, "a trace on /appraise/trace");
    // Simulated time: no tick before the first /clock; then the trace's
    // time moves as /clock does (half the wall clock's pace).
    assert_eq!(r["lines_before_clock"], 0, "ticks before any /clock");
    let sim = r["sim_end"].as_f64().unwrap() - r["clock_start"].as_f64().unwrap();
    let t: Vec<f64> = r["trace"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l[1].as_f64().unwrap())
        .collect();
    let moved = t.last().unwrap() - t.first().unwrap();
    assert!(
        (moved - sim).abs() < 0.6,
        "the trace moved {moved} s while /clock moved {sim} s"
    );
    let stamp = r["stamps"][0].as_f64().unwrap();
    assert!(
        (1000.0..1010.0).contains(&stamp),
        "expression stamped {stamp}, not in sim time"
    );
    // ros2 param list / get / set.
    let list = common::strings(&r["list"]);
    for p in ["tick_rate", "use_sim_time", "dialect", "trace", "seed"] {
        assert!(list.iter().any(|n| n == p), "{p} not listed: {list:?}");
    }
    assert_eq!(r["get"][0]["double"], 10.0);
    assert_eq!(r["get"][1]["bool"], true);
    assert_eq!(r["get"][2]["type"], 0, "an unknown parameter is NOT_SET");
    assert_eq!(r["set"][0]["ok"], true, "{r:#}");
    assert_eq!(r["set"][1]["ok"], false);
    assert!(r["set"][1]["reason"].as_str().unwrap().contains("read-only"));
    // rclpy shows the type hash of each endpoint whose type appraise
    // vendors, equal to rosidl's (the others, rcl_interfaces' and
    // rosgraph_msgs', have none).
    let hashes = r["type_hashes"].as_object().unwrap();
    let mut checked = 0;
    for (endpoint, th) in hashes {
        let (ty, hash) = (th[0].as_str().unwrap(), th[1].as_str().unwrap());
        if ty.starts_with("rcl_interfaces/") || ty.starts_with("rosgraph_msgs/") {
            continue;
        }
        assert_eq!(hash, rosidl_hash(&venv, ty), "{endpoint}");
        checked += 1;
    }
    assert!(checked >= 8, "{checked} endpoints' hashes checked: {hashes:#?}");
    // The log line of the set, on /rosout under the node's name.
    let rosout = r["rosout"].as_array().unwrap();
    assert!(
        rosout
            .iter()
            .any(|l| l["name"] == "emotion" && l["msg"] == "parameter `dialect` set"),
        "{rosout:?}"
    );
}

/// The graph stays clean: a reader dropped when its id leaves is no longer
/// matched by FastDDS within a few seconds nor listed, one that comes back
/// adds no reader, a churn of fresh ids keeps the subscriptions at what is
/// needed, and after SIGINT appraise's publishers are gone within 2 s.
#[test]
fn dropped_readers_and_an_ended_node_leave_the_graph() {
    let Some(venv) = or_skip(netns_works().and_then(|()| venv())) else {
        return;
    };
    let r = rclpy_script(&venv, "graph_clean.py", "10");
    let stderr = r["appraise_stderr"].as_str().unwrap();
    assert_eq!(r["appraise_status"], 0, "{stderr}");
    for (i, c) in r["cycles"].as_array().unwrap().iter().enumerate() {
        assert!(c["matched_after_s"].is_number(), "cycle {i}: never matched: {r:#}");
        assert_eq!(c["matched"]["expression"], 1, "cycle {i}: readers added: {r:#}");
        let gone = c["unmatched_after_s"].as_f64();
        assert!(
            gone.is_some_and(|s| s < 3.0),
            "cycle {i}: still matched after the id left: {r:#}"
        );
        assert_eq!(c["listed_after_leaving"], serde_json::json!([]), "cycle {i}: {r:#}");
    }
    let samples = r["churn"]["samples"].as_array().unwrap();
    let subs: Vec<u64> = samples.iter().map(|s| s["subscriptions"].as_u64().unwrap()).collect();
    assert!(r["churn"]["ids"].as_u64().unwrap() > 100, "{r:#}");
    assert!(
        subs.iter().all(|s| *s <= 12),
        "subscriptions grew under churn: {subs:?}"
    );
    let left = r["publishers_gone_after_exit_s"].as_f64();
    assert!(left.is_some_and(|s| s <= 2.0), "publishers stayed after SIGINT: {r:#}");
    eprintln!(
        "churn of {} ids in 10 s: RSS {} -> {} kB",
        r["churn"]["ids"],
        samples[0]["rss_kb"],
        samples[samples.len() - 1]["rss_kb"]
    );
}

/// The type hash rosidl generated for `ty` in the venv.
fn rosidl_hash(venv: &std::path::Path, ty: &str) -> String {
    let file = venv.join("share").join(format!("{ty}.json"));
    let text = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    let json: Value = serde_json::from_str(&text).unwrap();
    json["type_hashes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|h| h["type_name"] == ty)
        .and_then(|h| h["hash_string"].as_str())
        .unwrap()
        .to_string()
}

/// Every type hash appraise puts in zenoh keys equals the one rosidl
/// generated for the same message in the venv.
#[test]
fn zenoh_type_hashes_equal_rosidls() {
    let Some(venv) = or_skip(venv()) else { return };
    let mut checked = 0;
    for ty in [
        "hri_msgs/msg/IdsList",
        "hri_msgs/msg/Expression",
        "hri_msgs/msg/Gesture",
        "hri_msgs/msg/BodyPosture",
        "hri_msgs/msg/EngagementLevel",
        "hri_actions_msgs/msg/Intent",
        "tf2_msgs/msg/TFMessage",
        "std_msgs/msg/String",
        "std_msgs/msg/Header",
        "geometry_msgs/msg/TransformStamped",
        "builtin_interfaces/msg/Time",
    ] {
        let file = venv.join("share").join(format!("{ty}.json"));
        let text = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        let json: Value = serde_json::from_str(&text).unwrap();
        let theirs = json["type_hashes"]
            .as_array()
            .unwrap()
            .iter()
            .find(|h| h["type_name"] == ty)
            .and_then(|h| h["hash_string"].as_str())
            .unwrap();
        let ours = appraise::ros::typehash::rihs01(ty).unwrap();
        assert_eq!(ours, theirs, "{ty}");
        checked += 1;
    }
    assert_eq!(checked, 11);
}
