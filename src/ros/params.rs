//! The node's parameters, as `ros2 param list/get/set/describe` see them:
//! every setting of `appraise ros` under the name of its flag, those that
//! can change while the node runs (`trace`, `dialect`) writable, the others
//! read-only (they are set at start, by a flag or `--ros-args -p`). The
//! backend serves this table (`rcl_interfaces` services on DDS); the node
//! applies what a `set` changed.

/// A parameter's value.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    /// A bool.
    Bool(bool),
    /// An integer.
    Int(i64),
    /// A double.
    Double(f64),
    /// A string.
    Text(String),
}

impl ParamValue {
    /// rcl_interfaces/ParameterType's constant.
    pub fn type_id(&self) -> u8 {
        match self {
            ParamValue::Bool(_) => 1,
            ParamValue::Int(_) => 2,
            ParamValue::Double(_) => 3,
            ParamValue::Text(_) => 4,
        }
    }
}

/// One parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Its name (the flag's, with `_`).
    pub name: String,
    /// Its value now.
    pub value: ParamValue,
    /// Set at start only.
    pub read_only: bool,
    /// What it is.
    pub description: String,
}

/// Which values a writable parameter takes.
pub type Check = fn(&ParamValue) -> Result<(), String>;

/// The node's parameters.
#[derive(Debug, Clone, Default)]
pub struct Params {
    list: Vec<(Param, Option<Check>)>,
}

impl Params {
    /// Declare a read-only parameter.
    pub fn fixed(&mut self, name: &str, value: ParamValue, description: &str) {
        self.declare(name, value, description, None);
    }

    /// Declare a parameter a `set` may change, within `check`.
    pub fn live(&mut self, name: &str, value: ParamValue, description: &str, check: Check) {
        self.declare(name, value, description, Some(check));
    }

    fn declare(&mut self, name: &str, value: ParamValue, description: &str, check: Option<Check>) {
        let p = Param {
            name: name.to_string(),
            value,
            read_only: check.is_none(),
            description: description.to_string(),
        };
        self.list.push((p, check));
    }

    /// A parameter by name.
    pub fn get(&self, name: &str) -> Option<&Param> {
        self.list.iter().map(|(p, _)| p).find(|p| p.name == name)
    }

    /// The names under any of `prefixes` (all, for none), sorted.
    pub fn names(&self, prefixes: &[String]) -> Vec<String> {
        let mut out: Vec<String> = self
            .list
            .iter()
            .map(|(p, _)| p.name.clone())
            .filter(|n| prefixes.is_empty() || prefixes.iter().any(|p| n.starts_with(p.as_str())))
            .collect();
        out.sort();
        out
    }

    /// Set a parameter: refused (with why) if unknown, read-only, of
    /// another type or out of its range.
    pub fn set(&mut self, name: &str, value: ParamValue) -> Result<(), String> {
        let Some((p, check)) = self.list.iter_mut().find(|(p, _)| p.name == name) else {
            return Err(format!("`{name}` is not a parameter of appraise"));
        };
        let Some(check) = check else {
            return Err(format!(
                "`{name}` is read-only: it is set at start (`--ros-args -p {name}:=...`)"
            ));
        };
        if value.type_id() != p.value.type_id() {
            return Err(format!("`{name}` takes a {}", type_name(p.value.type_id())));
        }
        check(&value)?;
        p.value = value;
        Ok(())
    }
}

/// rcl_interfaces/ParameterType's name of a constant.
fn type_name(t: u8) -> &'static str {
    match t {
        1 => "bool",
        2 => "integer",
        3 => "double",
        _ => "string",
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests may panic
mod tests {
    use super::*;

    #[test]
    fn live_parameters_change_and_the_others_say_why_not() {
        let mut p = Params::default();
        p.fixed("tick_rate", ParamValue::Double(10.0), "ticks per second");
        p.live("dialect", ParamValue::Text("bml".into()), "actions' XML", |v| match v {
            ParamValue::Text(t) if t == "bml" || t == "robin" => Ok(()),
            _ => Err("bml or robin".into()),
        });
        assert_eq!(p.names(&[]), ["dialect", "tick_rate"]);
        assert_eq!(p.names(&["tick".into()]), ["tick_rate"]);
        assert!(p.set("dialect", ParamValue::Text("robin".into())).is_ok());
        assert_eq!(p.get("dialect").unwrap().value, ParamValue::Text("robin".into()));
        let e = p.set("tick_rate", ParamValue::Double(30.0)).unwrap_err();
        assert!(e.contains("read-only"), "{e}");
        assert!(p.set("dialect", ParamValue::Int(1)).unwrap_err().contains("string"));
        assert!(p.set("dialect", ParamValue::Text("fml".into())).is_err());
        assert!(p.set("nope", ParamValue::Bool(true)).is_err());
        assert!(p.get("tick_rate").unwrap().read_only);
    }
}
