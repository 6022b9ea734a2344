//! `--ros-args`, as `ros2 run` and launch_ros's `Node()` pass them: `-r`
//! (`--remap`) `from:=to` (`__node:=`, `__ns:=`, topics), `-p` (`--param`)
//! `name:=value`, `--params-file FILE` (the YAML launch writes: a node
//! key, or `/**`, then `ros__parameters`), `--log-level LEVEL`; up to `--`
//! or the end. The other rcl flags (`--enclave`, `--disable-rosout-logs`,
//! ...) are taken and ignored. Parameters set the flags of the same name
//! (`tick_rate`, `use_sim_time`, ...), after the flags: they come last on a
//! launch command line.

use std::path::Path;

/// A parameter's value, as ROS types it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Value {
    /// `true` / `false`.
    Bool(bool),
    /// An integer.
    Int(i64),
    /// A double.
    Double(f64),
    /// Anything else.
    Text(String),
}

impl Value {
    /// A `-p` value as YAML types a scalar.
    fn of(text: &str) -> Value {
        match text {
            "true" | "True" | "TRUE" => Value::Bool(true),
            "false" | "False" | "FALSE" => Value::Bool(false),
            _ => text
                .parse::<i64>()
                .map(Value::Int)
                .or_else(|_| text.parse::<f64>().map(Value::Double))
                .unwrap_or_else(|_| Value::Text(text.trim_matches(|c| c == '"' || c == '\'').to_string())),
        }
    }

    /// A number (an integer is one too).
    pub(crate) fn number(&self) -> Option<f64> {
        match self {
            Value::Int(i) => Some(*i as f64),
            Value::Double(d) => Some(*d),
            _ => None,
        }
    }
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Bool(b) => write!(f, "{b}"),
            Value::Int(i) => write!(f, "{i}"),
            Value::Double(d) => write!(f, "{d}"),
            Value::Text(t) => write!(f, "`{t}`"),
        }
    }
}

/// What `--ros-args` said.
#[derive(Debug, Default, Clone, PartialEq)]
pub(crate) struct RosArgs {
    /// `__node:=`.
    pub node: Option<String>,
    /// `__ns:=`.
    pub namespace: Option<String>,
    /// Topic remappings, `from:=to`, in order.
    pub remaps: Vec<(String, String)>,
    /// Parameters, in order (a later one wins).
    pub params: Vec<(String, Value)>,
    /// `--log-level`.
    pub log_level: Option<String>,
}

/// `name:=value`.
fn rule<'a>(flag: &str, text: &'a str) -> Result<(&'a str, &'a str), String> {
    text.split_once(":=")
        .filter(|(k, _)| !k.is_empty())
        .ok_or_else(|| format!("`{flag} {text}`: expected `name:=value`"))
}

/// The arguments after `--ros-args`, for the node `node` (params files
/// are read here: their keys name the nodes they are for).
pub(crate) fn parse(args: &[String], node: &str) -> Result<RosArgs, String> {
    let mut out = RosArgs::default();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        // A rule prefixed `name:` is for the node of that name: appraise
        // by its executable's name or by `__node`.
        let renamed = out.node.clone();
        let is_us = |n: &str| n == node || renamed.as_deref() == Some(n);
        let mut value = |flag: &str| it.next().cloned().ok_or_else(|| format!("`{flag}` needs a value"));
        match a.as_str() {
            "--" => break,
            "--ros-args" => {}
            "-r" | "--remap" => {
                let v = value(a)?;
                let (from, to) = rule(a, &v)?;
                // A remapping for another node (`other:from:=to`) is not ours.
                let (only_for, from) = match from.split_once(':') {
                    Some((n, f)) => (Some(n), f),
                    None => (None, from),
                };
                if only_for.is_some_and(|n| !is_us(n)) {
                    continue;
                }
                match from {
                    "__node" | "__name" => out.node = Some(to.to_string()),
                    "__ns" => out.namespace = Some(to.to_string()),
                    _ => out.remaps.push((from.to_string(), to.to_string())),
                }
            }
            "-p" | "--param" => {
                let v = value(a)?;
                let (name, text) = rule(a, &v)?;
                let (only_for, name) = match name.split_once(':') {
                    Some((n, p)) => (Some(n), p),
                    None => (None, name),
                };
                if only_for.is_none_or(is_us) {
                    out.params.push((name.to_string(), Value::of(text)));
                }
            }
            "--params-file" => {
                let path = value(a)?;
                let node = out.node.clone().unwrap_or_else(|| node.to_string());
                let ns = out.namespace.clone().unwrap_or_else(|| "/".into());
                out.params.extend(params_file(Path::new(&path), &ns, &node)?);
            }
            "--log-level" | "-l" => {
                let v = value(a)?;
                // `name:=level` is a logger's own; ours is the node's.
                let level = match v.split_once(":=") {
                    Some((n, l)) if is_us(n) => l.to_string(),
                    Some(_) => continue,
                    None => v,
                };
                out.log_level = Some(level.to_ascii_lowercase());
            }
            "-e" | "--enclave" | "--log-config-file" => {
                value(a)?;
            }
            "--disable-rosout-logs"
            | "--enable-rosout-logs"
            | "--disable-stdout-logs"
            | "--enable-stdout-logs"
            | "--disable-external-lib-logs"
            | "--enable-external-lib-logs" => {}
            other => return Err(format!("`--ros-args {other}` is not a ROS argument appraise knows")),
        }
    }
    Ok(out)
}

/// The parameters of a params file for the node `/ns/node`: under `/**`,
/// the node's name or its full name, then `ros__parameters`.
fn params_file(path: &Path, ns: &str, node: &str) -> Result<Vec<(String, Value)>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("--params-file `{}`: {e}", path.display()))?;
    let yaml: serde_yaml::Value =
        serde_yaml::from_str(&text).map_err(|e| format!("--params-file `{}`: {e}", path.display()))?;
    let full = format!("{}/{node}", ns.trim_end_matches('/'));
    let ours = |key: &str| {
        let key = key.trim_start_matches('/');
        key == "**" || key == node || key == full.trim_start_matches('/') || key == format!("**/{node}")
    };
    let mut out = Vec::new();
    let Some(map) = yaml.as_mapping() else {
        return Err(format!("--params-file `{}`: not a map of nodes", path.display()));
    };
    for (key, body) in map {
        if !key.as_str().is_some_and(ours) {
            continue;
        }
        let Some(params) = body.get("ros__parameters").and_then(serde_yaml::Value::as_mapping) else {
            continue;
        };
        for (name, v) in params {
            let Some(name) = name.as_str() else { continue };
            let value = match v {
                serde_yaml::Value::Bool(b) => Value::Bool(*b),
                serde_yaml::Value::Number(n) => n
                    .as_i64()
                    .map(Value::Int)
                    .or_else(|| n.as_f64().map(Value::Double))
                    .unwrap_or(Value::Text(n.to_string())),
                serde_yaml::Value::String(s) => Value::Text(s.clone()),
                other => Value::Text(serde_yaml::to_string(other).unwrap_or_default().trim().to_string()),
            };
            out.push((name.to_string(), value));
        }
    }
    Ok(out)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests may panic
mod tests {
    use super::*;

    fn strings(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    /// What launch_ros's `Node(name=, namespace=, remappings=,
    /// parameters=)` appends.
    #[test]
    fn a_launch_command_line_is_understood() {
        let dir = std::env::temp_dir().join(format!("appraise-rosargs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("params.yaml");
        std::fs::write(
            &file,
            "/**:\n  ros__parameters:\n    tick_rate: 30\n    use_sim_time: true\nother_node:\n  ros__parameters:\n    tick_rate: 5.0\n",
        )
        .unwrap();
        let args = strings(&[
            "-r",
            "__node:=emotion",
            "-r",
            "__ns:=/robot1",
            "--params-file",
            file.to_str().unwrap(),
            "-r",
            "/humans/persons/tracked:=/people",
            "-r",
            "other_node:/tf:=/nope",
            "-p",
            "why:=true",
            "-p",
            "emotion:seed:=7",
            "--log-level",
            "WARN",
            "--",
            "-p",
            "ignored:=1",
        ]);
        let r = parse(&args, "appraise").unwrap();
        assert_eq!(r.node.as_deref(), Some("emotion"));
        assert_eq!(r.namespace.as_deref(), Some("/robot1"));
        assert_eq!(
            r.remaps,
            [("/humans/persons/tracked".to_string(), "/people".to_string())]
        );
        assert_eq!(
            r.params,
            [
                ("tick_rate".to_string(), Value::Int(30)),
                ("use_sim_time".to_string(), Value::Bool(true)),
                ("why".to_string(), Value::Bool(true)),
                ("seed".to_string(), Value::Int(7)),
            ]
        );
        assert_eq!(r.log_level.as_deref(), Some("warn"));
        let _ = std::fs::remove_dir_all(&dir);
        let e = parse(&strings(&["--bogus"]), "appraise").unwrap_err();
        assert!(e.contains("--bogus"), "{e}");
        assert!(parse(&strings(&["-r", "nocolon"]), "appraise").is_err());
    }
}
