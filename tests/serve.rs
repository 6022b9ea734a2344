//! The HTTP API and the dashboard's routes, in process: requests go to the
//! router as values (no sockets), answers are read whole or, for event
//! streams, frame by frame.
#![cfg(feature = "serve")]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing, clippy::panic)]

use std::sync::Arc;
use std::time::{Duration, Instant};

use appraise::output::xml::Dialect;
use appraise::profile::{self, ProfileSource};
use appraise::replay::Session;
use appraise::serve::board::Board;
use appraise::serve::publish::Publisher;
use appraise::serve::routes::{self, MAX_BODY};
use appraise::serve::{Origin, Registry};
use axum::Router;
use axum::body::Body;
use axum::http::{Method, Request, StatusCode};
use http_body_util::BodyExt;

mod common;
use serde_json::Value;
use tower::ServiceExt;

fn model() -> Arc<appraise::model::Model> {
    profile::load(ProfileSource::embedded()).model.unwrap()
}

fn hosting(limit: usize) -> Router {
    let registry = Registry::hosting(
        &model(),
        "the embedded profile",
        Dialect::Bml,
        appraise::config::Rate::default(),
        limit,
    );
    routes::router(Arc::new(registry), None)
}

/// A runtime whose worker reads event streams while the test thread ticks.
fn streaming_runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()
        .unwrap()
}

/// The router of `run --serve`'s one agent, `robot`, and its publisher.
fn run_dashboard(model: &Arc<appraise::model::Model>) -> (Publisher, Router) {
    let (mut publisher, subs) = Publisher::new(Board::new("robot", model), Dialect::Bml);
    let profile = publisher.profile_channel(model, "test", appraise::expression::Expressions::shipped());
    let app = routes::router(Arc::new(Registry::single("robot", subs, profile)), None);
    (publisher, app)
}

fn runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap()
}

/// One request, its status, content type and body; its own body is JSON,
/// as a client's must be to change agents.
fn call(app: &Router, method: Method, path: &str, body: &str) -> (StatusCode, String, String) {
    call_with(app, method, path, body, &[("content-type", "application/json")])
}

/// [`call`] with these headers only.
fn call_with(
    app: &Router,
    method: Method,
    path: &str,
    body: &str,
    headers: &[(&str, &str)],
) -> (StatusCode, String, String) {
    runtime().block_on(async {
        let mut request = Request::builder().method(method).uri(path);
        for (name, value) in headers {
            request = request.header(*name, *value);
        }
        let request = request.body(Body::from(body.to_string())).unwrap();
        let response = app.clone().oneshot(request).await.unwrap();
        let status = response.status();
        let kind = response
            .headers()
            .get("content-type")
            .map(|v| v.to_str().unwrap().to_string())
            .unwrap_or_default();
        let bytes = response.into_body().collect().await.unwrap().to_bytes();
        (status, kind, String::from_utf8(bytes.to_vec()).unwrap())
    })
}

fn json(text: &str) -> Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("not JSON ({e}): {text}"))
}

/// Frames of the first encounter recording.
fn recording() -> Vec<String> {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/first_encounter.jsonl")).unwrap();
    text.lines().map(str::to_string).collect()
}

#[test]
fn the_page_and_its_assets_are_served_from_the_binary() {
    let app = hosting(10);
    let (status, kind, body) = call(&app, Method::GET, "/", "");
    assert_eq!(status, StatusCode::OK);
    assert!(kind.starts_with("text/html"), "{kind}");
    assert!(body.contains("<script src=\"app.js\">"));
    // Nothing is fetched from elsewhere: every reference is relative.
    assert!(
        !body.contains("http://") && !body.contains("https://"),
        "the page loads nothing from the internet"
    );
    let (status, kind, js) = call(&app, Method::GET, "/app.js", "");
    assert_eq!((status, kind.starts_with("text/javascript")), (StatusCode::OK, true));
    assert!(!js.contains("https://") && js.contains("EventSource"));
    let (status, kind, _) = call(&app, Method::GET, "/app.css", "");
    assert_eq!((status, kind.starts_with("text/css")), (StatusCode::OK, true));
    assert!(
        body.contains("<script src=\"face.js\">"),
        "the dashboard draws the face"
    );
    let (status, kind, js) = call(&app, Method::GET, "/face.js", "");
    assert_eq!((status, kind.starts_with("text/javascript")), (StatusCode::OK, true));
    assert!(js.contains("AppraiseFace") && js.contains("data") && !js.contains("https://"));
    // The face alone, for a screen of its own.
    let (status, kind, page) = call(&app, Method::GET, "/face?agent=npc1", "");
    assert_eq!((status, kind.starts_with("text/html")), (StatusCode::OK, true));
    assert!(page.contains("<script src=\"face.js\">") && page.contains("/live"));
    assert!(!page.contains("http://") && !page.contains("https://"));
    let (status, kind, body) = call(&app, Method::GET, "/nowhere", "");
    assert_eq!((status, kind.as_str()), (StatusCode::NOT_FOUND, "application/json"));
    assert!(json(&body)["error"].as_str().unwrap().contains("no such route"));
}

#[test]
fn the_profile_shape_has_every_word_and_motive() {
    let (status, _, body) = call(&hosting(1), Method::GET, "/api/profile", "");
    assert_eq!(status, StatusCode::OK);
    let p = json(&body);
    let words: Vec<&str> = p["emotions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["word"].as_str().unwrap())
        .collect();
    assert_eq!(words.len(), 28);
    assert!(words.contains(&"annoyed"));
    let motives: Vec<&str> = p["motives"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    assert_eq!(motives[0], "ObeyHumans");
    assert!(motives.contains(&"Interact"));
    let interact = p["motives"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["name"] == "Interact")
        .unwrap();
    assert_eq!(interact["groups"], serde_json::json!(["Social"]));
    assert!(p["neutral_radius"].as_f64().unwrap() > 0.0);
    // The face's expressions, as `appraise ros` publishes them by default.
    let e = &p["expressions"];
    assert_eq!(
        (e["happy"].as_str(), e["sleepy"].as_str()),
        (Some("happy"), Some("asleep"))
    );
    assert_eq!(
        (e["astonished"].as_str(), e["neutral"].as_str()),
        (Some("amazed"), Some("neutral"))
    );
    assert_eq!(e.as_object().unwrap().len(), 29, "every word and neutral");
}

#[test]
fn agents_are_created_fed_read_and_deleted() {
    let app = hosting(10);
    let (status, _, body) = call(&app, Method::POST, "/api/agents", r#"{"id": "npc1", "seed": 3}"#);
    assert_eq!(status, StatusCode::CREATED, "{body}");
    assert_eq!(json(&body)["agents"], serde_json::json!(["npc1"]));
    let (status, _, body) = call(&app, Method::POST, "/api/agents", "");
    assert_eq!(status, StatusCode::CREATED);
    assert_eq!(json(&body)["agents"], serde_json::json!(["agent-1"]));
    let (_, _, body) = call(&app, Method::GET, "/api/agents", "");
    assert_eq!(json(&body)["agents"], serde_json::json!(["agent-1", "npc1"]));

    let frames = recording();
    let (status, _, body) = call(&app, Method::POST, "/api/agents/npc1/frames", &frames.join("\n"));
    assert_eq!(status, StatusCode::OK, "{body}");
    let fed = json(&body);
    assert_eq!(fed["ticks"].as_u64(), Some(frames.len() as u64));
    assert!(
        !fed["actions"].as_array().unwrap().is_empty(),
        "the first encounter sends actions"
    );
    assert!(fed["actions"][0].as_str().unwrap().starts_with("<bml "));

    let (status, _, body) = call(&app, Method::GET, "/api/agents/npc1", "");
    assert_eq!(status, StatusCode::OK);
    let board = json(&body);
    assert_eq!(board["ticks"].as_u64(), Some(frames.len() as u64));
    assert_eq!(board["tick"]["tick"].as_u64(), Some(frames.len() as u64 - 1));
    assert!(!board["history"].as_array().unwrap().is_empty());
    let last = json(frames.last().unwrap());
    assert_eq!(board["percepts"]["distance"], last["distance"], "{}", board["percepts"]);
    assert_eq!(board["percepts"]["looking"], last["looking"], "{}", board["percepts"]);

    let (status, _, _) = call(&app, Method::DELETE, "/api/agents/npc1", "");
    assert_eq!(status, StatusCode::NO_CONTENT);
    let (status, _, body) = call(&app, Method::GET, "/api/agents/npc1", "");
    assert_eq!(status, StatusCode::NOT_FOUND);
    assert!(json(&body)["error"].as_str().unwrap().contains("no agent `npc1`"));
    let (status, _, _) = call(&app, Method::DELETE, "/api/agents/npc1", "");
    assert_eq!(status, StatusCode::NOT_FOUND);
}

/// An agent fed over HTTP, in pieces, between another agent's frames,
/// ends exactly where a session fed the same frames alone ends.
#[test]
fn an_agent_over_http_is_the_session_alone() {
    let app = hosting(10);
    for id in ["a", "b"] {
        let body = format!(r#"{{"id": "{id}", "seed": 7}}"#);
        assert_eq!(call(&app, Method::POST, "/api/agents", &body).0, StatusCode::CREATED);
    }
    let frames = recording();
    for (i, chunk) in frames.chunks(17).enumerate() {
        let noise: Vec<String> = (0..10)
            .map(|k| format!(r#"{{"t": {}, "human_present": true, "distance": 0.3}}"#, i * 10 + k))
            .collect();
        let noise = noise.join("\n");
        let (status, _, body) = call(&app, Method::POST, "/api/agents/a/frames", &chunk.join("\r\n"));
        assert_eq!(status, StatusCode::OK, "{body}");
        let (status, _, _) = call(&app, Method::POST, "/api/agents/b/frames", &noise);
        assert_eq!(status, StatusCode::OK);
    }
    let model = model();
    let mut alone = Session::new(&model, appraise::config::SessionConfig::seeded(7));
    let mut board = Board::new("a", &model);
    for f in &frames {
        alone.feed(f).unwrap();
        board.observe(alone.last_ticked(), String::new);
    }
    let (_, _, body) = call(&app, Method::GET, "/api/agents/a", "");
    let over_http = json(&body);
    let expected = json(&appraise::serve::json::board(&board));
    assert_eq!(over_http["tick"], expected["tick"]);
    assert_eq!(over_http["history"], expected["history"]);
}

#[test]
fn a_bad_frame_is_a_400_naming_line_and_field_and_touches_no_other_agent() {
    let app = hosting(10);
    for id in ["good", "bad"] {
        let body = format!(r#"{{"id": "{id}"}}"#);
        call(&app, Method::POST, "/api/agents", &body);
    }
    let frames = recording();
    call(&app, Method::POST, "/api/agents/good/frames", &frames[..20].join("\n"));
    let (_, _, before) = call(&app, Method::GET, "/api/agents/good", "");

    let body = format!(
        "{}\n{}\n{{\"t\": 0.3, \"distance\": \"far\"}}\n{}",
        frames[0], frames[1], frames[3]
    );
    let (status, kind, reply) = call(&app, Method::POST, "/api/agents/bad/frames", &body);
    assert_eq!((status, kind.as_str()), (StatusCode::BAD_REQUEST, "application/json"));
    let e = json(&reply);
    assert_eq!(e["line"].as_u64(), Some(3), "{reply}");
    assert_eq!(e["field"].as_str(), Some("distance"), "{reply}");
    assert_eq!(e["applied"].as_u64(), Some(2), "{reply}");
    let message = e["error"].as_str().unwrap();
    // The value "far" starts at column 24 of `{"t": 0.3, "distance": "far"}`.
    assert!(message.starts_with("line 3, column 24: field `distance`:"), "{message}");

    // Not JSON at all: positioned by serde_json's column.
    let (status, _, reply) = call(&app, Method::POST, "/api/agents/bad/frames", "{\"t\": 1.0,, }");
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert!(
        json(&reply)["error"]
            .as_str()
            .unwrap()
            .starts_with("line 1, column 11: not valid JSON"),
        "{reply}"
    );

    let (_, _, after) = call(&app, Method::GET, "/api/agents/good", "");
    assert_eq!(before, after, "a bad request to one agent changed another");
    let (_, _, bad) = call(&app, Method::GET, "/api/agents/bad", "");
    assert_eq!(
        json(&bad)["ticks"].as_u64(),
        Some(2),
        "the lines before the bad one were applied"
    );
}

#[test]
fn bad_requests_get_4xx_with_a_message() {
    let app = hosting(2);
    let cases: &[(&str, &str, StatusCode, &str)] = &[
        (
            "/api/agents",
            r#"{"name": "x"}"#,
            StatusCode::BAD_REQUEST,
            "unknown field `name`",
        ),
        (
            "/api/agents",
            r#"{"id": "a b"}"#,
            StatusCode::BAD_REQUEST,
            "bad agent id",
        ),
        ("/api/agents", r#"{"id": ""}"#, StatusCode::BAD_REQUEST, "bad agent id"),
        (
            "/api/agents",
            r#"{"seed": -1}"#,
            StatusCode::BAD_REQUEST,
            "line 1 column",
        ),
        (
            "/api/agents/nobody/frames",
            "{}",
            StatusCode::NOT_FOUND,
            "no agent `nobody`",
        ),
    ];
    for (path, body, status, says) in cases {
        let (got, _, reply) = call(&app, Method::POST, path, body);
        assert_eq!(got, *status, "{path} {body}: {reply}");
        let message = json(&reply)["error"].as_str().unwrap().to_string();
        assert!(message.contains(says), "{path} {body}: {message}");
    }
    assert_eq!(
        call(&app, Method::POST, "/api/agents", r#"{"id": "x"}"#).0,
        StatusCode::CREATED
    );
    let (status, _, reply) = call(&app, Method::POST, "/api/agents", r#"{"id": "x"}"#);
    assert_eq!(status, StatusCode::CONFLICT, "{reply}");
    assert_eq!(call(&app, Method::POST, "/api/agents", "").0, StatusCode::CREATED);
    let (status, _, reply) = call(&app, Method::POST, "/api/agents", "");
    assert_eq!(status, StatusCode::TOO_MANY_REQUESTS);
    assert!(
        json(&reply)["error"].as_str().unwrap().contains("--max-agents"),
        "{reply}"
    );

    let huge = "{}\n".repeat(MAX_BODY / 3 + 1);
    let (status, _, reply) = call(&app, Method::POST, "/api/agents/x/frames", &huge);
    assert_eq!(status, StatusCode::PAYLOAD_TOO_LARGE);
    assert!(
        json(&reply)["error"].as_str().unwrap().contains("larger than"),
        "{reply}"
    );

    let (status, _, reply) = runtime().block_on(async {
        let request = Request::builder()
            .method(Method::POST)
            .uri("/api/agents/x/frames")
            .header("content-type", "application/json")
            .body(Body::from(vec![b'{', 0xff, b'}']))
            .unwrap();
        let r = app.clone().oneshot(request).await.unwrap();
        let s = r.status();
        let b = r.into_body().collect().await.unwrap().to_bytes();
        (s, (), String::from_utf8(b.to_vec()).unwrap())
    });
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert!(reply.contains("not UTF-8 (byte 1)"), "{reply}");
}

#[test]
fn a_run_dashboard_refuses_to_host() {
    let model = model();
    let (mut publisher, app) = run_dashboard(&model);
    let (_, _, body) = call(&app, Method::GET, "/api/agents", "");
    assert_eq!(json(&body)["agents"], serde_json::json!(["robot"]));
    let (status, _, body) = call(&app, Method::POST, "/api/agents", "");
    assert_eq!(status, StatusCode::METHOD_NOT_ALLOWED, "{body}");
    let (status, _, _) = call(&app, Method::POST, "/api/agents/robot/frames", "{}");
    assert_eq!(status, StatusCode::METHOD_NOT_ALLOWED);
    let (status, _, _) = call(&app, Method::DELETE, "/api/agents/robot", "");
    assert_eq!(status, StatusCode::METHOD_NOT_ALLOWED);
    // What the run published is what the board route shows.
    let mut session = Session::new(&model, appraise::config::SessionConfig::seeded(0));
    for f in recording().iter().take(5) {
        session.feed(f).unwrap();
        publisher.observe(session.last_ticked());
    }
    publisher.flush();
    let (_, _, body) = call(&app, Method::GET, "/api/agents/robot", "");
    assert_eq!(json(&body)["ticks"].as_u64(), Some(5));
}

/// Read SSE frames from a response body until `enough` says stop or the
/// deadline passes; the events as (name, data).
async fn read_events(
    body: Body,
    deadline: Duration,
    mut enough: impl FnMut(&[(String, String)]) -> bool,
) -> Vec<(String, String)> {
    let mut body = body;
    let mut text = String::new();
    let mut events = Vec::new();
    let end = tokio::time::Instant::now() + deadline;
    while !enough(&events) {
        let Ok(Some(Ok(frame))) = tokio::time::timeout_at(end, body.frame()).await else {
            break;
        };
        if let Ok(data) = frame.into_data() {
            text.push_str(std::str::from_utf8(&data).unwrap());
        }
        while let Some(i) = text.find("\n\n") {
            let block: String = text.drain(..i + 2).collect();
            let mut name = String::from("message");
            let mut data = String::new();
            for line in block.lines() {
                if let Some(n) = line.strip_prefix("event: ") {
                    name = n.to_string();
                } else if let Some(d) = line.strip_prefix("data: ") {
                    data.push_str(d);
                }
            }
            if !data.is_empty() {
                events.push((name, data));
            }
        }
    }
    events
}

#[test]
fn the_live_stream_sends_the_board_at_once_then_about_30_a_second_at_most() {
    let model = model();
    let (mut publisher, app) = run_dashboard(&model);
    let rt = streaming_runtime();
    let request = Request::builder()
        .uri("/api/agents/robot/live")
        .body(Body::empty())
        .unwrap();
    let response = rt.block_on(app.clone().oneshot(request)).unwrap();
    assert_eq!(response.headers()["content-type"], "text/event-stream");
    // A client gets the board as it is at once, before anything ticks.
    let request = Request::builder()
        .uri("/api/agents/robot/live")
        .body(Body::empty())
        .unwrap();
    let first = rt.block_on(app.clone().oneshot(request)).unwrap();
    let first = rt.block_on(read_events(first.into_body(), Duration::from_secs(2), |e| {
        !e.is_empty()
    }));
    assert_eq!(first.len(), 1, "no board at once");
    assert_eq!(json(&first[0].1)["ticks"], 0);
    let reader = rt.spawn(read_events(response.into_body(), Duration::from_millis(1500), |_| {
        false
    }));
    // The engine side: ticks as fast as it can for a second, publishing
    // whenever a board is due (the publisher's own limit).
    // Each board is sent out at once (`flush`, past the publisher's own
    // limit): the stream alone keeps the client's rate.
    let mut session = Session::new(
        &model,
        appraise::SessionConfig::new(1000.0, appraise::clock::DEFAULT_MAX_GAP, 0).unwrap(),
    );
    let started = Instant::now();
    let mut ticks = 0u64;
    while started.elapsed() < Duration::from_secs(1) {
        session.feed("{\"human_present\": true, \"distance\": 1.0}").unwrap();
        publisher.observe(session.last_ticked());
        publisher.flush();
        ticks += 1;
    }
    publisher.flush();
    let events = rt.block_on(reader).unwrap();
    assert!(ticks > 1000, "only {ticks} ticks in a second");
    assert!(events.len() >= 2, "{} boards", events.len());
    assert!(events.iter().all(|(name, _)| name == "board"));
    // At most one per 33 ms over the 1.5 s read, and one at once.
    assert!(
        events.len() <= 47,
        "{} boards in 1.5 s: a client must get at most ~30 a second",
        events.len()
    );
    let last = json(&events.last().unwrap().1);
    assert!(last["ticks"].as_u64().unwrap() > 1000, "the last board shown is recent");
}

#[test]
fn the_event_stream_carries_every_tick_in_order() {
    let app = hosting(10);
    call(&app, Method::POST, "/api/agents", r#"{"id": "npc"}"#);
    let rt = streaming_runtime();
    let request = Request::builder()
        .uri("/api/agents/npc/events")
        .body(Body::empty())
        .unwrap();
    let response = rt.block_on(app.clone().oneshot(request)).unwrap();
    assert_eq!(response.status(), StatusCode::OK);
    let frames = recording();
    let n = frames.len();
    let reader = rt.spawn(read_events(response.into_body(), Duration::from_secs(10), move |e| {
        e.iter().filter(|(k, _)| k == "tick").count() >= n
    }));
    // The subscription exists before the frames go in.
    std::thread::sleep(Duration::from_millis(100));
    let (status, _, _) = call(&app, Method::POST, "/api/agents/npc/frames", &frames.join("\n"));
    assert_eq!(status, StatusCode::OK);
    let events = rt.block_on(reader).unwrap();
    let ticks: Vec<u64> = events
        .iter()
        .filter(|(k, _)| k == "tick")
        .map(|(_, d)| json(d)["tick"].as_u64().unwrap())
        .collect();
    assert_eq!(ticks, (0..n as u64).collect::<Vec<_>>());
    let actions = events.iter().filter(|(k, _)| k == "action").count();
    assert!(actions > 0);
    let action = &events.iter().find(|(k, _)| k == "action").unwrap().1;
    assert!(json(action)["xml"].as_str().unwrap().starts_with("<bml "));
}

#[test]
fn cors_only_when_asked() {
    let origin = Origin::parse("http://localhost:3000").unwrap();
    assert!(Origin::parse("localhost:3000").is_err());
    assert!(Origin::parse("http://x/").is_err());
    let registry = Arc::new(Registry::hosting(
        &model(),
        "x",
        Dialect::Bml,
        appraise::config::Rate::default(),
        1,
    ));
    let with = routes::router(Arc::clone(&registry), Some(origin.clone()));
    let without = routes::router(registry, None);
    let header = |app: Router| {
        runtime().block_on(async {
            let request = Request::builder()
                .uri("/api/agents")
                .header("origin", "http://localhost:3000")
                .body(Body::empty())
                .unwrap();
            let r = app.oneshot(request).await.unwrap();
            r.headers()
                .get("access-control-allow-origin")
                .map(|v| v.to_str().unwrap().to_string())
        })
    };
    assert_eq!(header(with).as_deref(), Some("http://localhost:3000"));
    assert_eq!(header(without), None);
}

/// The actions `run --agents --seed SEED` writes for these lines, one
/// document a line (in process, through `Crowd`).
fn run_agents(model: &Arc<appraise::model::Model>, seed: u64, lines: &[String]) -> Vec<String> {
    use appraise::crowd::{Crowd, Options};
    let key = appraise::AgentKey::new(model, "agent").unwrap();
    let options = Options::new(key, appraise::SessionConfig::seeded(seed));
    let mut crowd = Crowd::new(model, options);
    let numbered = common::numbered(lines);
    let (mut actions, mut trace) = (Vec::new(), Vec::new());
    assert!(crowd.feed(&numbered, &mut actions, &mut trace).unwrap().is_empty());
    String::from_utf8(actions)
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect()
}

/// An agent `appraise serve` creates without a seed gets the seed and the
/// name `run --agents` gives it: fed the same frames, it sends the very
/// actions that agent sends in a many-agent run with the same base seed.
#[test]
fn a_served_agent_acts_as_in_a_many_agent_run() {
    let model = model();
    let registry = Registry::hosting(
        &model,
        "the embedded profile",
        Dialect::Bml,
        appraise::config::Rate::default(),
        10,
    )
    .seeded(5);
    let app = routes::router(Arc::new(registry), None);
    assert_eq!(
        call(&app, Method::POST, "/api/agents", r#"{"id": "npc7"}"#).0,
        StatusCode::CREATED
    );
    let frames: Vec<String> = ["first_encounter", "two_partners", "command"]
        .iter()
        .flat_map(|name| {
            let path = format!("{}/examples/{name}.jsonl", env!("CARGO_MANIFEST_DIR"));
            std::fs::read_to_string(path)
                .unwrap()
                .lines()
                .map(str::to_string)
                .collect::<Vec<_>>()
        })
        .collect();
    // The recordings' clocks restart: give them one running time.
    let timed: Vec<String> = frames
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let mut v: serde_json::Map<String, Value> = serde_json::from_str(l).unwrap();
            v.insert("t".into(), serde_json::json!(i as f64 * 0.1));
            Value::Object(v).to_string()
        })
        .collect();
    let (status, _, body) = call(&app, Method::POST, "/api/agents/npc7/frames", &timed.join("\n"));
    assert_eq!(status, StatusCode::OK, "{body}");
    let served = common::strings(&json(&body)["actions"]);

    let tagged: Vec<String> = timed
        .iter()
        .map(|l| format!("{{\"agent\": \"npc7\", {}", &l[1..]))
        .collect();
    let crowd_actions = run_agents(&model, 5, &tagged);
    assert!(served.len() > 5, "{served:?}");
    assert!(served[0].contains("characterId=\"npc7\""), "{}", served[0]);
    assert_eq!(served, crowd_actions);
}

/// `POST /api/frames` takes the many-agent stream of `run --agents`: agents
/// appear on their first line and end with `"end": true`, and the actions
/// are the very bytes `run --agents` writes for the same lines.
#[test]
fn a_many_agent_stream_is_served_as_run_agents_runs_it() {
    let model = model();
    let registry = Registry::hosting(
        &model,
        "the embedded profile",
        Dialect::Bml,
        appraise::config::Rate::default(),
        10,
    )
    .seeded(3);
    let app = routes::router(Arc::new(registry), None);
    let read = |name: &str| -> Vec<String> {
        let path = format!("{}/examples/{name}.jsonl", env!("CARGO_MANIFEST_DIR"));
        std::fs::read_to_string(path)
            .unwrap()
            .lines()
            .map(str::to_string)
            .collect()
    };
    let tagged = |agent: &str, line: &str| format!("{{\"agent\": \"{agent}\", {}", &line[1..]);
    let (a, b, c) = (read("first_encounter"), read("two_partners"), read("command"));
    let mut lines = Vec::new();
    for i in 0..a.len().max(b.len()).max(c.len()) {
        for (agent, rec) in [("npc1", &a), ("npc2", &b), ("npc3", &c)] {
            if let Some(l) = rec.get(i) {
                lines.push(tagged(agent, l));
            }
        }
        if i == 60 {
            // npc2 ends, and comes back as a new agent.
            lines.push(r#"{"agent": "npc2", "end": true}"#.to_string());
        }
    }
    let (status, _, body) = call(&app, Method::POST, "/api/frames", &lines.join("\n"));
    assert_eq!(status, StatusCode::OK, "{body}");
    let fed = json(&body);
    let served = common::strings(&fed["actions"]);
    assert_eq!(fed["ticks"].as_u64(), Some((a.len() + b.len() + c.len()) as u64));
    let (_, _, agents) = call(&app, Method::GET, "/api/agents", "");
    assert_eq!(json(&agents)["agents"], serde_json::json!(["npc1", "npc2", "npc3"]));

    let expected = run_agents(&model, 3, &lines);
    assert!(served.len() > 10, "{}", served.len());
    assert_eq!(served, expected);

    // A bad line stops there, saying which and how many ticks ran.
    let bad = format!("{}\n{{\"t\": 1}}", tagged("npc9", r#"{"t": 0}"#));
    let (status, _, body) = call(&app, Method::POST, "/api/frames", &bad);
    assert_eq!(status, StatusCode::BAD_REQUEST);
    let err = json(&body);
    assert_eq!(
        (err["line"].as_u64(), err["applied"].as_u64()),
        (Some(2), Some(1)),
        "{body}"
    );
    assert!(err["error"].as_str().unwrap().contains("no `agent`"), "{body}");

    // Past --max-agents, the first line of one more agent stops the stream.
    let small = routes::router(
        Arc::new(Registry::hosting(
            &model,
            "the embedded profile",
            Dialect::Bml,
            appraise::config::Rate::default(),
            2,
        )),
        None,
    );
    let three: Vec<String> = ["x", "y", "z"].iter().map(|a| tagged(a, r#"{"t": 0}"#)).collect();
    let (status, _, body) = call(&small, Method::POST, "/api/frames", &three.join("\n"));
    assert_eq!(status, StatusCode::TOO_MANY_REQUESTS, "{body}");
    let err = json(&body);
    assert_eq!(
        (err["line"].as_u64(), err["applied"].as_u64()),
        (Some(3), Some(2)),
        "{body}"
    );
}

/// The server's door: a cross-site "simple" POST (text/plain, a form), a
/// state change from another page's origin and a `Host` that is not the
/// loopback server's are refused, each with its reason; ids are names,
/// never `.` or `..`.
#[test]
fn cross_site_posts_foreign_hosts_and_path_ids_are_refused() {
    let app = hosting(10);
    let reason = |r: &(StatusCode, String, String)| json(&r.2)["error"].as_str().unwrap().to_string();
    let plain = call_with(&app, Method::POST, "/api/agents", "", &[("content-type", "text/plain")]);
    assert_eq!(plain.0, StatusCode::UNSUPPORTED_MEDIA_TYPE);
    assert!(reason(&plain).contains("application/json"), "{}", plain.2);
    let form = call_with(
        &app,
        Method::POST,
        "/api/agents",
        "id=x",
        &[("content-type", "application/x-www-form-urlencoded")],
    );
    assert_eq!(form.0, StatusCode::UNSUPPORTED_MEDIA_TYPE);
    // A DELETE cannot be a simple cross-site request: only its origin counts.
    let bare = call_with(&app, Method::DELETE, "/api/agents/x", "", &[]);
    assert_eq!(bare.0, StatusCode::NOT_FOUND);
    let json_type = ("content-type", "application/json");
    let foreign = call_with(
        &app,
        Method::POST,
        "/api/agents",
        "",
        &[json_type, ("host", "127.0.0.1:8484"), ("origin", "http://evil.example")],
    );
    assert_eq!(foreign.0, StatusCode::FORBIDDEN);
    assert!(reason(&foreign).contains("http://evil.example"), "{}", foreign.2);
    let own = call_with(
        &app,
        Method::POST,
        "/api/agents",
        r#"{"id": "mine"}"#,
        &[
            json_type,
            ("host", "127.0.0.1:8484"),
            ("origin", "http://127.0.0.1:8484"),
        ],
    );
    assert_eq!(own.0, StatusCode::CREATED, "{}", own.2);
    for id in [".", "..", ".hidden"] {
        let r = call(&app, Method::POST, "/api/agents", &format!(r#"{{"id": "{id}"}}"#));
        assert_eq!(r.0, StatusCode::BAD_REQUEST, "{id}: {}", r.2);
    }
    // A loopback server checks `Host` on every request, reads included.
    let registry = Arc::new(Registry::hosting(
        &model(),
        "x",
        Dialect::Bml,
        appraise::config::Rate::default(),
        4,
    ));
    let bound = "127.0.0.1:8484".parse().unwrap();
    let served = routes::router_at(registry, None, Some(bound));
    let rebound = call_with(
        &served,
        Method::GET,
        "/api/agents",
        "",
        &[("host", "evil.example:8484")],
    );
    assert_eq!(rebound.0, StatusCode::FORBIDDEN);
    assert!(reason(&rebound).contains("DNS rebinding"), "{}", rebound.2);
    for host in ["127.0.0.1:8484", "localhost:8484", "[::1]:8484", "localhost"] {
        let ok = call_with(&served, Method::GET, "/api/agents", "", &[("host", host)]);
        assert_eq!(ok.0, StatusCode::OK, "{host}");
    }
}

/// A server on every interface (`0.0.0.0`) checks `Host` too (before, a
/// wildcard bind skipped it, and a DNS-rebinding page with a matching
/// `Origin` could create agents): a name is served only when allowed
/// (`--allow-host`); IP addresses and `localhost` always are. Driven in
/// process: tests listen on loopback only.
#[test]
fn a_wildcard_bind_checks_host_by_its_allow_list() {
    let registry = Arc::new(Registry::hosting(
        &model(),
        "x",
        Dialect::Bml,
        appraise::config::Rate::default(),
        4,
    ));
    let access = appraise::serve::Access {
        hosts: vec!["robot.example".to_string()],
        ..Default::default()
    };
    let app = routes::router_with(registry, access, Some("0.0.0.0:8484".parse().unwrap()));
    let json_type = ("content-type", "application/json");
    for (method, path, body) in [
        (Method::POST, "/api/agents", r#"{"id": "r"}"#),
        (Method::GET, "/api/agents", ""),
    ] {
        let rebound = call_with(
            &app,
            method.clone(),
            path,
            body,
            &[
                json_type,
                ("host", "evil.example:8484"),
                ("origin", "http://evil.example:8484"),
            ],
        );
        assert_eq!(rebound.0, StatusCode::FORBIDDEN, "{method} {}", rebound.2);
        assert!(
            json(&rebound.2)["error"].as_str().unwrap().contains("--allow-host"),
            "{}",
            rebound.2
        );
    }
    for (host, id) in [
        ("robot.example:8484", "a"),
        ("192.168.1.20:8484", "b"),
        ("[fe80::1]:8484", "c"),
    ] {
        let made = call_with(
            &app,
            Method::POST,
            "/api/agents",
            &format!(r#"{{"id": "{id}"}}"#),
            &[json_type, ("host", host), ("origin", &format!("http://{host}"))],
        );
        assert_eq!(made.0, StatusCode::CREATED, "{host}: {}", made.2);
    }
}

/// On a manual clock the publisher's rate is exact, with no sleeping: a
/// burst of ticks sends one board, the next leaves once 30 ms have passed,
/// and a change held back meanwhile is said to be due.
#[test]
fn on_a_manual_clock_the_publisher_sends_one_board_per_30_ms_exactly() {
    let model = model();
    let clock = appraise::host::Manual::new();
    let (mut publisher, subs) = Publisher::with_clock(Board::new("robot", &model), Dialect::Bml, clock.clone());
    let mut rx = subs.board;
    rx.borrow_and_update();
    let mut session = Session::new(
        &model,
        appraise::SessionConfig::new(1000.0, appraise::clock::DEFAULT_MAX_GAP, 0).unwrap(),
    );
    let mut tick = |publisher: &mut Publisher| {
        session.feed("{\"human_present\": true, \"distance\": 1.0}").unwrap();
        publisher.observe(session.last_ticked());
    };
    let sent = |rx: &mut tokio::sync::watch::Receiver<Arc<str>>| {
        let changed = rx.has_changed().unwrap();
        rx.borrow_and_update();
        changed
    };
    tick(&mut publisher);
    assert!(sent(&mut rx), "the first board leaves at once");
    for _ in 0..50 {
        tick(&mut publisher);
    }
    assert!(!sent(&mut rx), "no second board within the same instant");
    assert!(publisher.due().is_some(), "the change held back is due");
    clock.advance(Duration::from_millis(29));
    tick(&mut publisher);
    assert!(!sent(&mut rx), "29 ms later: still held back");
    clock.advance(Duration::from_millis(1));
    tick(&mut publisher);
    assert!(sent(&mut rx), "30 ms later: the next board leaves");
}

/// With a token, creating, feeding and deleting agents needs it
/// (`Authorization: Bearer …`, 401 with the challenge otherwise); reading
/// stays open, for the dashboard.
#[test]
fn a_token_guards_every_change() {
    let token = "0123456789abcdef-token";
    let registry = Registry::hosting(&model(), "test", Dialect::Bml, appraise::config::Rate::default(), 10);
    let access = appraise::serve::Access {
        token: Some(token.to_string()),
        ..Default::default()
    };
    let app = routes::router_with(Arc::new(registry), access, None);
    let json_type = ("content-type", "application/json");
    let bearer = format!("Bearer {token}");
    for wrong in [
        None,
        Some("Bearer 0123456789abcdef-tokeN"),
        Some("Bearer "),
        Some(token),
    ] {
        let mut headers = vec![json_type];
        if let Some(w) = wrong {
            headers.push(("authorization", w));
        }
        let (status, _, body) = call_with(&app, Method::POST, "/api/agents", r#"{"id": "a"}"#, &headers);
        assert_eq!(status, StatusCode::UNAUTHORIZED, "{wrong:?}: {body}");
        assert!(json(&body)["error"].as_str().unwrap().contains("--token"));
    }
    let ok = [json_type, ("authorization", bearer.as_str())];
    let (status, _, body) = call_with(&app, Method::POST, "/api/agents", r#"{"id": "a"}"#, &ok);
    assert_eq!(status, StatusCode::CREATED, "{body}");
    let (status, _, _) = call_with(&app, Method::POST, "/api/agents/a/frames", r#"{"t": 0}"#, &[json_type]);
    assert_eq!(status, StatusCode::UNAUTHORIZED);
    let (status, _, _) = call_with(&app, Method::POST, "/api/agents/a/frames", r#"{"t": 0}"#, &ok);
    assert_eq!(status, StatusCode::OK);
    let (status, _, _) = call_with(&app, Method::DELETE, "/api/agents/a", "", &[]);
    assert_eq!(status, StatusCode::UNAUTHORIZED);
    // Reading needs nothing.
    let (status, _, body) = call(&app, Method::GET, "/api/agents", "");
    assert_eq!(
        (status, json(&body)["agents"].clone()),
        (StatusCode::OK, serde_json::json!(["a"]))
    );
    let (status, _, _) = call(&app, Method::GET, "/api/agents/a", "");
    assert_eq!(status, StatusCode::OK);
    let (status, _, _) = call_with(
        &app,
        Method::DELETE,
        "/api/agents/a",
        "",
        &[("authorization", bearer.as_str())],
    );
    assert_eq!(status, StatusCode::NO_CONTENT);
}

/// Every rejection says why: the second stamp in a row on a new clock (not
/// reported again by `run`) is explained to an HTTP client too.
#[test]
fn a_second_stamp_on_a_new_clock_says_why() {
    let app = hosting(2);
    call(&app, Method::POST, "/api/agents", r#"{"id": "a"}"#);
    let (status, _, body) = call(&app, Method::POST, "/api/agents/a/frames", "{\"t\": 5}\n{\"t\": 1}");
    assert_eq!(status, StatusCode::BAD_REQUEST, "{body}");
    let (status, _, body) = call(&app, Method::POST, "/api/agents/a/frames", r#"{"t": 1.1}"#);
    assert_eq!(status, StatusCode::BAD_REQUEST, "{body}");
    let error = json(&body)["error"].as_str().unwrap().to_string();
    assert!(
        error.contains("time 1.1 agrees with the 1 stamp(s) before it on a new clock"),
        "{error}"
    );
    let (status, _, body) = call(&app, Method::POST, "/api/agents/a/frames", r#"{"t": 1.2}"#);
    assert_eq!(
        status,
        StatusCode::OK,
        "the third agreeing stamp resynchronises: {body}"
    );
}

/// When the run's input ends (its publisher goes), the live stream sends
/// `ended` after the last board and stays open, keep-alives only: a closed
/// stream would have the page reconnect, red, for good.
#[test]
fn the_live_stream_says_the_run_is_over_and_stays_open() {
    let model = model();
    let (publisher, app) = run_dashboard(&model);
    let rt = streaming_runtime();
    let request = Request::builder()
        .uri("/api/agents/robot/live")
        .body(Body::empty())
        .unwrap();
    let response = rt.block_on(app.clone().oneshot(request)).unwrap();
    drop(publisher);
    let started = Instant::now();
    let events = rt.block_on(read_events(response.into_body(), Duration::from_millis(1200), |_| {
        false
    }));
    let names: Vec<&str> = events.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["board", "ended"]);
    assert!(started.elapsed() >= Duration::from_millis(1100), "the stream closed");
}

/// An id channel's value is shown as `why` shows it (the hash of its
/// text), so that the dashboard shows the partner change, not `true`.
#[test]
fn the_board_shows_which_partner() {
    let model = model();
    let (mut publisher, app) = run_dashboard(&model);
    let mut session = Session::new(&model, appraise::config::SessionConfig::seeded(0));
    let mut shown = Vec::new();
    for partner in ["p1", "p2"] {
        session
            .feed(&format!("{{\"human_present\": true, \"partner\": \"{partner}\"}}"))
            .unwrap();
        publisher.observe(session.last_ticked());
        publisher.flush();
        let (status, _, body) = call(&app, Method::GET, "/api/agents/robot", "");
        assert_eq!(status, StatusCode::OK, "{body}");
        shown.push(json(&body)["percepts"]["partner"].clone());
    }
    let hash = |text: &str| match appraise::engine::Slot::id(text) {
        appraise::engine::Slot::Id(h) => format!("#{h:016x}"),
        _ => unreachable!(),
    };
    assert_eq!(shown, [hash("p1"), hash("p2")]);
}

/// The HTTP API's answers pinned whole, one snapshot: each route's body
/// for a short session (the profile, creating an agent, feeding it, its
/// board, the list, the many-agent stream, the errors a client meets,
/// deleting), on the manual clock, so that every byte repeats.
#[test]
fn the_api_bodies_are_pinned_whole() {
    let clock = appraise::host::Manual::new();
    let registry = Registry::hosting(
        &model(),
        "the embedded profile",
        Dialect::Bml,
        appraise::config::Rate::default(),
        4,
    )
    .on_clock(clock);
    let app = routes::router(Arc::new(registry), None);
    let frames: String = recording().iter().take(25).map(|l| format!("{l}\n")).collect();
    let stream =
        "{\"agent\":\"a\",\"t\":0}\n{\"agent\":\"b\",\"t\":0,\"human_present\":true}\n{\"agent\":\"a\",\"end\":true}\n";
    let asks: &[(&str, Method, &str, &str)] = &[
        ("create", Method::POST, "/api/agents", r#"{"id": "kiosk", "seed": 7}"#),
        ("create again", Method::POST, "/api/agents", r#"{"id": "kiosk"}"#),
        (
            "create with an unknown field",
            Method::POST,
            "/api/agents",
            r#"{"name": "x"}"#,
        ),
        ("feed", Method::POST, "/api/agents/kiosk/frames", &frames),
        (
            "feed a bad frame",
            Method::POST,
            "/api/agents/kiosk/frames",
            "{\"t\": 9, \"distance\": \"far\"}\n",
        ),
        ("board", Method::GET, "/api/agents/kiosk", ""),
        ("list", Method::GET, "/api/agents", ""),
        ("stream of many agents", Method::POST, "/api/frames", stream),
        ("no such agent", Method::GET, "/api/agents/nobody", ""),
        ("no such route", Method::GET, "/api/nothing", ""),
        ("delete", Method::DELETE, "/api/agents/kiosk", ""),
    ];
    let mut pinned = String::new();
    for (name, method, path, body) in asks {
        let (status, kind, text) = call(&app, method.clone(), path, body);
        // Bodies are JSON: written pretty, so that a change shows as its field.
        let shown = serde_json::from_str::<Value>(&text)
            .map(|v| serde_json::to_string_pretty(&v).unwrap())
            .unwrap_or(text);
        pinned.push_str(&format!(
            "## {name}: {method} {path} -> {} {kind}\n{shown}\n\n",
            status.as_u16()
        ));
    }
    let (status, _, profile) = call(&app, Method::GET, "/api/profile", "");
    assert_eq!(status, StatusCode::OK);
    assert!(json(&profile)["motives"].is_array(), "{profile}");
    insta::assert_snapshot!("api_bodies", pinned);
}
