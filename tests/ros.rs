//! `appraise ros` against an independent implementation: a ROS 2 node as
//! rmw_zenoh would be, written with the Python eclipse-zenoh wheel and
//! pycdr2 (`tests/ros/peer.py`; `.ci/run` installs both). On loopback only:
//! appraise listens, the peer connects, no router.

#![cfg(feature = "ros2")]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

mod common;

use std::process::{Command, Stdio};

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn peer(endpoint: &str, scenario: &str) -> serde_json::Value {
    let out = Command::new("python3")
        .args([
            concat!(env!("CARGO_MANIFEST_DIR"), "/tests/ros/peer.py"),
            endpoint,
            scenario,
        ])
        .output()
        .expect("python3 runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "the peer failed (it needs `pip install eclipse-zenoh==1.10.2 pycdr2`):\n{stderr}"
    );
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}\n{stderr}", String::from_utf8_lossy(&out.stdout)))
}

/// A person appears, engaged, waves, comes too close and leaves; then the
/// peer goes away, and another comes: appraise hears both, publishes valid
/// keys, attachments, CDR and liveliness throughout.
#[test]
fn a_rep155_encounter_through_an_independent_zenoh_peer() {
    let dir = common::tempdir();
    let trace = dir.path().join("trace.jsonl");
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let dashboard = format!("127.0.0.1:{}", free_port());
    let appraise = Command::new(env!("CARGO_BIN_EXE_appraise"))
        .args([
            "ros",
            "--rmw",
            "zenoh",
            // The paper's profile: what the encounter asserts (the wave
            // completes Greeting, too close makes SelfPreservation win) is
            // the paper's dynamics, which this bridge test holds fixed.
            "--profile",
            "profiles/paper",
            "--why",
            "--serve",
            &dashboard,
            "--listen",
            &endpoint,
            "--duration",
            "30",
            "--trace",
            common::arg(&trace),
        ])
        .current_dir(common::root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let first = peer(&endpoint, "encounter");
    assert_eq!(first["problems"], serde_json::json!([]), "{first:#}");

    // `--serve`: the node's dashboard shows its agent, named after the node.
    #[cfg(feature = "serve")]
    {
        use std::io::{Read, Write};
        let mut s = std::net::TcpStream::connect(&dashboard).unwrap();
        write!(
            s,
            "GET /api/agents/appraise HTTP/1.1\r\nhost: {dashboard}\r\nconnection: close\r\n\r\n"
        )
        .unwrap();
        let mut reply = String::new();
        s.read_to_string(&mut reply).unwrap();
        let body = reply.split_once("\r\n\r\n").map_or("", |(_, b)| b);
        let board: serde_json::Value = serde_json::from_str(body).unwrap_or_else(|e| panic!("{e}: {reply}"));
        assert!(board["ticks"].as_u64().unwrap() > 10, "{board}");
        assert!(board["percepts"].get("human_present").is_some(), "{board}");
    }

    // Liveliness: the node, its three publishers and its subscriptions, as
    // `ros2 node list` / `ros2 topic list` read them.
    let tokens = common::strings(&first["tokens"]);
    let has = |part: &str| tokens.iter().any(|t| t.contains(part));
    assert!(has("/NN/%/%/appraise"), "{tokens:#?}");
    let expression_hash = first["hashes"]["hri_msgs/msg/Expression"].as_str().unwrap();
    let string_hash = first["hashes"]["std_msgs/msg/String"].as_str().unwrap();
    assert!(has(&format!(
        "/MP/%/%/appraise/%robot_face%expression/hri_msgs::msg::dds_::Expression_/{expression_hash}/"
    )));
    assert!(has(&format!(
        "/MP/%/%/appraise/%appraise%actions/std_msgs::msg::dds_::String_/{string_hash}/"
    )));
    assert!(has(
        "/MS/%/%/appraise/%humans%persons%tracked/hri_msgs::msg::dds_::IdsList_/RIHS01_"
    ));
    assert!(has("/MS/%/%/appraise/%tf/tf2_msgs::msg::dds_::TFMessage_/RIHS01_"));
    // Per-id subscriptions follow `tracked`: there while b1 is, gone after.
    let middle = common::strings(&first["tokens_while_tracked"]);
    for per_id in [
        "%humans%bodies%b1%gesture",
        "%humans%faces%f1%expression",
        "%humans%persons%p1%engagement_status",
    ] {
        assert!(
            middle.iter().any(|t| t.contains(per_id)),
            "{per_id} not subscribed while tracked: {middle:#?}"
        );
        assert!(!has(per_id), "{per_id} still subscribed after the id left: {tokens:#?}");
    }
    // The person's face is the one its face_id names, latched before the
    // person was tracked (so fetched from the publisher's cache): f1's
    // smile, never the unowned f9's anger listed first.
    let faces = common::strings(&first["faces"]);
    assert!(faces.iter().any(|f| f == "smile"), "{faces:?}");
    assert!(!faces.iter().any(|f| f == "angry"), "{faces:?}");
    assert!(
        middle.iter().any(
            |t| t.contains("/MS/%/%/appraise/%humans%persons%p1%face_id/std_msgs::msg::dds_::String_/")
                && t.ends_with("/:1:,10:,:,:,,")
        ),
        "the face_id subscription is not transient-local: {middle:#?}"
    );
    // The smile (an expression) is a stimulus before the wave; the wave
    // (a gesture) greets: Greeting is set to 1 (`on_satisfy set 1.0`) and,
    // being `once per partner`, completes.
    let stimulus: Vec<f64> = first["stimulus"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(stimulus.iter().any(|s| *s > 0.0), "{stimulus:?}");
    let greeting: Vec<&str> = first["greeting"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(serde_json::Value::as_str)
        .collect();
    assert!(greeting.contains(&"completed"), "the wave did not greet: {greeting:?}");

    // What the robot did: greeted and engaged the person, protected itself
    // when they came too close; actions as BML; an expression every tick.
    let winners: Vec<String> = first["winners"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap_or("-").to_string())
        .collect();
    let at = |w: &str| winners.iter().position(|x| x == w);
    let (greeting, preservation) = (at("Greeting"), at("SelfPreservation"));
    assert!(
        greeting.is_some() && preservation.is_some() && greeting < preservation,
        "{winners:?}"
    );
    let actions = first["actions"].as_array().unwrap();
    assert!(!actions.is_empty());
    assert!(actions.iter().all(|a| {
        a.as_str()
            .unwrap()
            .starts_with("<bml xmlns=\"http://www.bml-initiative.org/bml/bml-1.0\"")
    }));
    // One expression a tick (the peer stops listening at some instant, so
    // the last tick's trace line may come without its expression or so).
    let expressions = first["expressions"].as_array().unwrap().len();
    assert!(
        expressions.abs_diff(winners.len()) <= 1,
        "{expressions} expressions for {} ticks",
        winners.len()
    );

    // The peer went away; another one comes: the session goes on.
    let second = peer(&endpoint, "return");
    assert_eq!(second["problems"], serde_json::json!([]), "{second:#}");
    let winners: Vec<&str> = second["winners"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|w| w.as_str())
        .collect();
    assert!(
        winners.contains(&"CaptureSkeleton"),
        "the second person was not perceived: {winners:?}"
    );

    let out = appraise.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    // Every payload decoded (a problem is reported as `ros: KEY: why`).
    assert!(
        !stderr
            .lines()
            .any(|l| l.starts_with("ros: ") && !l.starts_with("ros: node")),
        "{stderr}"
    );
    let lines = std::fs::read_to_string(&trace).unwrap().lines().count();
    assert!(lines > 200, "{lines} trace lines in 30 s at 10 Hz");
}

/// With no router where it connects (a router not started is the usual
/// mistake), the node says so after two seconds, and goes on ticking.
#[test]
fn a_node_that_reaches_nobody_says_so() {
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let out = Command::new(env!("CARGO_BIN_EXE_appraise"))
        .args(["ros", "--rmw", "zenoh", "--connect", &endpoint, "--duration", "3", "-q"])
        .current_dir(common::root())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let said = format!(
        "ros: no zenoh router or peer reached after 2 s (connecting to {endpoint}, listening on nothing): is `rmw_zenohd` running? still trying\n"
    );
    assert!(stderr.contains(&said), "{stderr}");
}

/// A mapping file that cannot be read is a usage error (2), as a file
/// is for every command; before any network.
#[test]
fn a_mapping_that_cannot_be_read_is_a_usage_error() {
    let out = Command::new(env!("CARGO_BIN_EXE_appraise"))
        .args(["ros", "--rmw", "zenoh", "--map", "nope.toml", "--duration", "1"])
        .current_dir(common::root())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("error: cannot read `nope.toml`: no such file"),
        "{stderr}"
    );
}

/// One misspelt channel in a mapping is one diagnostic, however many
/// outputs name it; before any network.
#[test]
fn a_misspelt_channel_in_the_mapping_is_said_once() {
    let dir = common::tempdir();
    let map = std::fs::read_to_string(common::root().join("ros/map.toml")).unwrap();
    let bad = map.replacen("channel = \"facial_expression\"", "channel = \"facial_expresion\"", 1);
    assert_ne!(bad, map);
    let path = dir.path().join("badmap.toml");
    std::fs::write(&path, bad).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_appraise"))
        .args(["ros", "--rmw", "zenoh", "--map", common::arg(&path), "--duration", "1"])
        .current_dir(common::root())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.matches("error[E0100]").count(), 1, "{stderr}");
}
