//! `run --agents`: 1,000 agents' frames interleaved in one file give each
//! agent exactly the output it gets replayed alone, on one thread and on
//! two (and the two runs write the same bytes).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

use std::collections::BTreeMap;
use std::process::Command;

use appraise::crowd::{Crowd, Options, TraceKind, agent_seed};
use appraise::profile::{self, ProfileSource};

mod common;

use common::root;

const AGENTS: usize = 1000;

/// Each agent replays a stretch of one shipped recording, shifted in time;
/// the agents' lines are interleaved by time. Some agents end and start
/// again; some send a bad line.
fn interleaved() -> (Vec<String>, BTreeMap<String, Vec<String>>) {
    let mut recordings: Vec<Vec<serde_json::Value>> = std::fs::read_dir(root().join("examples"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "jsonl"))
        .map(|p| {
            std::fs::read_to_string(p)
                .unwrap()
                .lines()
                .map(|l| serde_json::from_str(l).unwrap())
                .collect()
        })
        .collect();
    recordings.sort_by_key(|r| r.len());
    let mut timed: Vec<(u64, usize, usize, String)> = Vec::new();
    for a in 0..AGENTS {
        let id = format!("npc{a}");
        let rec = &recordings[a % recordings.len()];
        let start = (a * 7) % (rec.len() - 40);
        let shift = (a % 13) as f64 * 0.05;
        for (k, frame) in rec[start..start + 40].iter().enumerate() {
            let mut f = frame.as_object().unwrap().clone();
            let t = f["t"].as_f64().unwrap() + shift;
            f.insert("t".into(), serde_json::json!(t));
            let mut line = serde_json::Map::new();
            line.insert("agent".into(), serde_json::json!(id));
            line.extend(f);
            let key = (t * 1000.0).round() as u64;
            timed.push((key, a, k, serde_json::Value::Object(line).to_string()));
            if a % 97 == 0 && k == 20 {
                timed.push((key, a, k, format!("{{\"agent\":\"{id}\",\"end\":true}}")));
            }
            if a % 89 == 0 && k == 30 {
                timed.push((
                    key,
                    a,
                    k,
                    format!("{{\"agent\":\"{id}\",\"t\":{t},\"no_such_channel\":1}}"),
                ));
            }
        }
    }
    timed.sort_by_key(|x| (x.0, x.1, x.2));
    let mut alone: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for (_, a, _, line) in &timed {
        alone.entry(format!("npc{a}")).or_default().push(line.clone());
    }
    (timed.into_iter().map(|x| x.3).collect(), alone)
}

fn options(model: &appraise::model::Model, threads: usize) -> Options {
    let key = appraise::AgentKey::new(model, "agent").unwrap();
    Options {
        trace: Some(TraceKind::Json),
        threads,
        ..Options::new(key, appraise::SessionConfig::seeded(11))
    }
}

/// Actions and trace of some lines, in process.
fn replay(
    model: &std::sync::Arc<appraise::model::Model>,
    lines: &[String],
    threads: usize,
) -> (Vec<u8>, Vec<u8>, usize) {
    let mut crowd = Crowd::new(model, options(model, threads));
    let numbered = common::numbered(lines);
    let (mut actions, mut trace) = (Vec::new(), Vec::new());
    let mut bad = 0;
    for chunk in numbered.chunks(4096) {
        bad += crowd.feed(chunk, &mut actions, &mut trace).unwrap().len();
    }
    (actions, trace, bad)
}

fn by_agent(actions: &[u8], trace: &[u8]) -> BTreeMap<String, (String, String)> {
    let mut out: BTreeMap<String, (String, String)> = BTreeMap::new();
    for line in String::from_utf8(actions.to_vec()).unwrap().lines() {
        let id = line.split("characterId=\"").nth(1).unwrap().split('"').next().unwrap();
        let e = out.entry(id.to_string()).or_default();
        e.0.push_str(line);
        e.0.push('\n');
    }
    for line in String::from_utf8(trace.to_vec()).unwrap().lines() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        let e = out.entry(v["agent"].as_str().unwrap().to_string()).or_default();
        e.1.push_str(line);
        e.1.push('\n');
    }
    out
}

#[test]
fn a_thousand_interleaved_agents_each_get_their_output_alone() {
    let model = profile::load(ProfileSource::embedded()).model.unwrap();
    let (lines, alone) = interleaved();
    assert_eq!(alone.len(), AGENTS);
    let (actions1, trace1, bad1) = replay(&model, &lines, 1);
    let (actions2, trace2, bad2) = replay(&model, &lines, 2);
    // (Compared as booleans: the outputs are megabytes.)
    assert!(actions1 == actions2, "two threads wrote other actions");
    assert!(trace1 == trace2, "two threads wrote another trace");
    assert_eq!((bad1, bad2), (12, 12));
    let crowd = by_agent(&actions1, &trace1);
    let mut with_actions = 0;
    for (id, own) in &alone {
        let (a, t, _) = replay(&model, own, 1);
        let (a, t) = (String::from_utf8(a).unwrap(), String::from_utf8(t).unwrap());
        let got = crowd.get(id).cloned().unwrap_or_default();
        assert!(got.1 == t, "{id}: its trace differs from its trace alone");
        assert!(got.0 == a, "{id}: its actions differ from its actions alone");
        assert_eq!(t.lines().count(), 40, "{id}");
        with_actions += usize::from(!a.is_empty());
    }
    assert!(with_actions > AGENTS / 2, "{with_actions}");
    // Seeds differ by agent and follow the base seed.
    assert_ne!(agent_seed(11, "npc1"), agent_seed(11, "npc2"));
    assert_ne!(agent_seed(11, "npc1"), agent_seed(12, "npc1"));

    // The binary, on one thread and two: the same bytes as in process.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("crowd.jsonl");
    std::fs::write(&file, lines.join("\n") + "\n").unwrap();
    for threads in ["1", "2"] {
        let trace = dir.path().join(format!("trace{threads}.jsonl"));
        let out = Command::new(env!("CARGO_BIN_EXE_appraise"))
            .args([
                "run",
                file.to_str().unwrap(),
                "--agents",
                "--seed",
                "11",
                "--threads",
                threads,
            ])
            .args(["--trace", trace.to_str().unwrap()])
            .current_dir(root())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{err}");
        assert!(out.stdout == actions1, "--threads {threads}: the actions differ");
        assert!(
            std::fs::read(&trace).unwrap() == trace1,
            "--threads {threads}: the trace differs"
        );
        assert!(err.contains("1011 agents (11 ended, 1000 still running)"), "{err}");
        assert!(
            err.contains("(agent `npc0`): unknown channel `no_such_channel`"),
            "{err}"
        );
    }
}

/// `--strict` stops at the first bad line, on any number of threads: the
/// output is exactly that of the lines before it, the summary counts what
/// was written, and that line is the one reported.
#[test]
fn strict_stops_at_the_first_bad_line() {
    let model = profile::load(ProfileSource::embedded()).model.unwrap();
    let (lines, _) = interleaved();
    let first_bad = lines.iter().position(|l| l.contains("no_such_channel")).unwrap();
    assert!(first_bad > 100 && first_bad + 100 < 4096, "a bad line mid-batch");
    let (before_actions, before_trace, _) = replay(&model, &lines[..first_bad], 1);
    let mut before = Crowd::new(&model, options(&model, 1));
    let numbered = common::numbered(&lines);
    before
        .feed(&numbered[..first_bad], &mut Vec::new(), &mut Vec::new())
        .unwrap();
    for threads in [1, 2] {
        let mut crowd = Crowd::new(&model, options(&model, threads)).stopping_at_the_first_bad_line();
        let (mut actions, mut trace) = (Vec::new(), Vec::new());
        let bad = crowd.feed(&numbered[..4096], &mut actions, &mut trace).unwrap();
        assert_eq!(bad.len(), 1, "{bad:?}");
        assert_eq!(bad[0].line, first_bad as u64 + 1);
        assert!(
            actions == before_actions,
            "{threads} threads: actions after the bad line"
        );
        assert!(trace == before_trace, "{threads} threads: trace after the bad line");
        let ticks = String::from_utf8(trace).unwrap().lines().count() as u64;
        assert_eq!(crowd.stats().ticks, ticks, "{threads} threads");
        // Agents started and ended count up to the bad line, too.
        assert_eq!(crowd.stats(), before.stats(), "{threads} threads");
    }
}

#[test]
fn lines_without_an_agent_and_unusable_options_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("f.jsonl");
    std::fs::write(
        &file,
        "{\"t\":0,\"human_present\":true}\n{\"agent\":\"\",\"t\":0}\n{\"agent\":7,\"t\":0}\n{\"agent\":\"a\",\"t\":0,\"human_present\":true}\n",
    )
    .unwrap();
    let run = |extra: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_appraise"))
            .args(["run", file.to_str().unwrap(), "--agents"])
            .args(extra)
            .current_dir(root())
            .output()
            .unwrap();
        (
            out.status.code().unwrap_or(-1),
            String::from_utf8(out.stdout).unwrap(),
            String::from_utf8(out.stderr).unwrap(),
        )
    };
    let (code, _, err) = run(&["--trace", "-"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("f.jsonl:1: field `agent`: no `agent`: in a stream of many agents every line names its agent"),
        "{err}"
    );
    assert!(
        err.contains("f.jsonl:2: field `agent`: an agent id is 1 to 256 bytes"),
        "{err}"
    );
    assert!(
        err.contains("f.jsonl:3: field `agent`: expected an agent id string, found the number 7"),
        "{err}"
    );
    assert!(
        err.contains("1 agent (0 ended, 1 still running), 1 tick, 0 actions, 3 bad lines"),
        "{err}"
    );
    // The same counts as one JSON object, the last line on stderr.
    let (code, _, err) = run(&["--summary", "json"]);
    assert_eq!(code, 0, "{err}");
    let summary: serde_json::Value = serde_json::from_str(err.lines().last().unwrap()).unwrap();
    assert_eq!(
        summary,
        serde_json::json!({"agents": 1, "ended": 0, "running": 1, "ticks": 1, "actions": 0, "bad_lines": 3})
    );
    let (code, _, err) = run(&["--strict"]);
    assert_eq!(code, 1, "{err}");
    let (code, _, err) = run(&["--realtime"]);
    assert_eq!(code, 2);
    assert!(err.contains("--realtime is not available with --agents"), "{err}");
    let (code, _, err) = run(&["--agent-key", "human_present"]);
    assert_eq!(code, 2);
    assert!(err.contains("`human_present` is a channel of the profile"), "{err}");
}

/// One message per mistake: a one-agent recording read as many agents
/// says so once, with what to do, not once per line; and a line that is
/// not valid JSON is blamed on the field it broke in, at its column, as
/// one agent's run says it, not on the agent key.
#[test]
fn a_one_agent_file_and_broken_json_each_say_their_cause_once() {
    let out = common::appraise(&["run", "examples/nobody.jsonl", "--agents", "-q"]);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    assert_eq!(
        out.stderr,
        "examples/nobody.jsonl:1: field `agent`: no `agent`: in a stream of many agents every line names its agent; skipped\n\
         hint: a recording of one agent names none; replay it without --agents (`appraise run FILE`); lines without an agent are not reported again\n\
         199 more lines named no agent (not shown)\n"
    );
    let lines = "{\"agent\":\"a\",\"t\":0.5,\"face\":tru}\n{\"agent\":\"a\",\"t\":0.6,\"looking\":forward}\n{\"t\":0.7,\"agent\":\"b\",\"face\":true,}\n";
    let out = common::appraise_stdin(&["run", "--agents", "-", "-q"], lines.as_bytes());
    assert_eq!(
        out.stderr,
        "<stdin>:1:32: field `face`: not valid JSON: expected `true`, `false` or `null` (a frame is one JSON object a line); skipped\n\
         <stdin>:2:33: field `looking`: not valid JSON: expected `true`, `false` or `null` (a frame is one JSON object a line); skipped\n\
         <stdin>:3:34: not valid JSON: a comma before the end of the object; skipped\n"
    );
}
