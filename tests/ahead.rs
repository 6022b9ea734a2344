//! `run` on a file decodes its lines on a second core (`replay::ahead`); from
//! a pipe it decodes each line as it comes. Both must write the same bytes,
//! report the same bad lines in the same words, and stop at the same line
//! under `--strict`.

#![allow(clippy::unwrap_used)]

mod common;

use common::{appraise, appraise_stdin, arg, root, tempdir};

/// Every shipped recording three times over (their clocks jump back at each
/// seam), with bad lines of every kind in between: several batches' worth.
fn input() -> Vec<u8> {
    let mut recordings: Vec<_> = std::fs::read_dir(root().join("examples"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "jsonl"))
        .collect();
    recordings.sort();
    let bad: [&[u8]; 6] = [
        b"not json\n",
        b"{\"bogus\": 1}\n",
        b"\n",
        b"{\"t\": -5}\n",
        b"{\"human_present\": \"\xff\"}\n",
        b"{\"human_present\": true, \"human_present\": false}\n",
    ];
    let mut all = Vec::new();
    for round in 0..3 {
        for (i, path) in recordings.iter().enumerate() {
            all.extend(std::fs::read(path).unwrap());
            all.extend_from_slice(bad.get((round + i) % bad.len()).unwrap());
        }
    }
    all
}

/// Exit status, stdout, stderr and the trace of one run.
type Run = (i32, String, String, String);

fn runs(extra: &[&str]) -> (Run, Run) {
    let dir = tempdir();
    let file = dir.path().join("frames.jsonl");
    std::fs::write(&file, input()).unwrap();
    let (ahead_trace, piped_trace) = (dir.path().join("ahead.jsonl"), dir.path().join("piped.jsonl"));
    let mut ahead_args = vec!["run", arg(&file), "--trace", arg(&ahead_trace)];
    ahead_args.extend_from_slice(extra);
    let mut piped_args = vec!["run", "-", "--trace", arg(&piped_trace)];
    piped_args.extend_from_slice(extra);
    let (code, out, err) = appraise(&ahead_args).parts();
    // The messages name their source: the file, or stdin.
    let err = err.replace(arg(&file), "<stdin>");
    let ahead = (code, out, err, std::fs::read_to_string(&ahead_trace).unwrap());
    let (code, out, err) = appraise_stdin(&piped_args, &input()).parts();
    let piped = (code, out, err, std::fs::read_to_string(&piped_trace).unwrap());
    (ahead, piped)
}

#[test]
fn decoding_ahead_changes_nothing() {
    let (ahead, piped) = runs(&[]);
    assert_eq!(ahead.0, 0);
    assert!(ahead.1.matches("<bml").count() > 100, "actions were written");
    assert!(ahead.3.lines().count() > 4000, "more lines than a batch");
    assert!(ahead.2.contains("unknown channel `bogus`"), "{}", ahead.2);
    assert_eq!(ahead, piped);
}

#[test]
fn decoding_ahead_stops_where_strict_stops() {
    let (ahead, piped) = runs(&["--strict"]);
    assert_eq!(ahead.0, 1, "{}", ahead.2);
    assert_eq!(ahead, piped);
}
