//! The fast trace writer writes the same bytes as the serde trace line, for
//! every tick of every shipped recording on both shipped profiles, with and
//! without an agent (one that needs escaping), an action and a resync
//! mark. (The profile's own names are identifiers: nothing to escape.)

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

use std::path::Path;

use appraise::output::fast_trace::FastTrace;
use appraise::output::{trace, xml};
use appraise::profile::{self, ProfileSource};
use appraise::replay::Session;

#[test]
fn the_fast_trace_is_the_serde_trace() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let profiles = [
        profile::load(ProfileSource::embedded()).model.unwrap(),
        profile::load(ProfileSource::from_dir(&root.join("profiles/lively")))
            .model
            .unwrap(),
    ];
    let mut compared = 0;
    for model in &profiles {
        let fast = FastTrace::new(model);
        for entry in std::fs::read_dir(root.join("examples")).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_none_or(|x| x != "jsonl") {
                continue;
            }
            let mut session = Session::new(model, appraise::config::SessionConfig::seeded(3));
            for (i, line) in std::fs::read_to_string(&path).unwrap().lines().enumerate() {
                let Ok(Some(tick)) = session.feed(line) else { continue };
                let id = tick.action.as_ref().map(xml::action_id);
                let (resync, agent) = (i % 7 == 0, (i % 3 == 0).then_some("npc\"7"));
                let mut want = Vec::new();
                trace::write_full(&mut want, model, &tick, id.as_deref(), resync, agent, None).unwrap();
                let mut got = Vec::new();
                fast.write(&mut got, &tick, id.as_deref(), resync, agent).unwrap();
                assert!(
                    want == got,
                    "{} line {}:\nserde {}\nfast  {}",
                    path.display(),
                    i + 1,
                    String::from_utf8_lossy(&want),
                    String::from_utf8_lossy(&got)
                );
                compared += 1;
            }
        }
    }
    assert!(compared > 3000, "{compared}");
}
