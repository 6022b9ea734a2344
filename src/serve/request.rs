//! The bodies of HTTP API requests other than frames: what `appraise serve`
//! reads from a client.

use serde::Deserialize;

/// `POST /api/agents`: an agent to create.
#[derive(Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(deny_unknown_fields)]
pub(super) struct NewAgent {
    /// Its id (default: `agent-N`).
    pub(super) id: Option<String>,
    /// The seed of its behaviour choice (default 0).
    pub(super) seed: Option<u64>,
}

/// Read a `POST /api/agents` body; an empty body asks for the defaults.
/// The error names the place and the field, as serde_json says them.
pub(super) fn new_agent(body: &str) -> Result<NewAgent, String> {
    if body.trim().is_empty() {
        return Ok(NewAgent::default());
    }
    serde_json::from_str(body).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bodies() {
        assert_eq!(new_agent(""), Ok(NewAgent::default()));
        let a = new_agent(r#"{"id": "npc1", "seed": 7}"#);
        assert_eq!(
            a,
            Ok(NewAgent {
                id: Some("npc1".into()),
                seed: Some(7)
            })
        );
        let e = new_agent(r#"{"name": "x"}"#).err().unwrap_or_default();
        assert!(e.contains("unknown field `name`") && e.contains("column"), "{e}");
        let e = new_agent(r#"{"seed": -1}"#).err().unwrap_or_default();
        assert!(e.contains("line 1"), "{e}");
    }
}
