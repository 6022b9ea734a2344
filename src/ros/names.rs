//! ROS 2 names as a node resolves them: a private name (`~/trace`) in the
//! node's own namespace (`/<ns>/<node>/trace`), a relative one
//! (`humans/persons/tracked`) in the node's namespace, an absolute one as
//! it is; then the `-r from:=to` remappings of `--ros-args`, whose names
//! resolve the same way.

/// The node's name, namespace and topic remappings.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Names {
    /// The namespace, `/` or `/a/b`.
    pub namespace: String,
    /// The node's name.
    pub node: String,
    /// `from:=to`, as given (resolved when applied).
    pub remaps: Vec<(String, String)>,
}

impl Names {
    /// A node `node` in `namespace`, nothing remapped.
    pub fn new(namespace: &str, node: &str) -> Self {
        Names {
            namespace: namespace.to_string(),
            node: node.to_string(),
            remaps: Vec::new(),
        }
    }

    /// `name` resolved in the node's namespace, without remapping.
    pub fn expand(&self, name: &str) -> String {
        let ns = self.namespace.trim_end_matches('/');
        if name.starts_with('/') {
            name.to_string()
        } else if name == "~" {
            format!("{ns}/{}", self.node)
        } else if let Some(rest) = name.strip_prefix("~/") {
            format!("{ns}/{}/{rest}", self.node)
        } else {
            format!("{ns}/{name}")
        }
    }

    /// `name` resolved, then remapped by the first rule whose `from`
    /// resolves to it (as rcl applies them: first match wins).
    pub fn resolve(&self, name: &str) -> String {
        let expanded = self.expand(name);
        self.remaps
            .iter()
            .find(|(from, _)| self.expand(from) == expanded)
            .map_or(expanded, |(_, to)| self.expand(to))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_resolve_in_the_nodes_namespace_and_remap() {
        let mut n = Names::new("/robot1", "emotion");
        assert_eq!(n.resolve("~/trace"), "/robot1/emotion/trace");
        assert_eq!(n.resolve("humans/persons/tracked"), "/robot1/humans/persons/tracked");
        assert_eq!(n.resolve("/tf"), "/tf");
        n.remaps.push(("humans/persons/tracked".into(), "/people".into()));
        n.remaps.push(("/tf".into(), "tf_relayed".into()));
        n.remaps.push(("~/actions".into(), "/bml".into()));
        assert_eq!(n.resolve("humans/persons/tracked"), "/people");
        assert_eq!(n.resolve("/robot1/humans/persons/tracked"), "/people");
        assert_eq!(n.resolve("/tf"), "/robot1/tf_relayed");
        assert_eq!(n.resolve("~/actions"), "/bml");
        let root = Names::new("/", "appraise");
        assert_eq!(root.resolve("~/trace"), "/appraise/trace");
        assert_eq!(root.resolve("tf"), "/tf");
    }
}
