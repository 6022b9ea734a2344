//! REP-2016 type hashes (`RIHS01_<sha256>`) computed from the vendored
//! `.msg` definitions in `ros/msg/`.
//!
//! The hash is SHA-256 of a JSON form of the type's description: its name
//! and fields (name, type id, capacities, nested type name; no comments,
//! constants or defaults), and the descriptions of every type it refers to,
//! transitively, sorted by name. The JSON is written exactly as rosidl's
//! Python does it (`json.dumps` with `", "` and `": "` separators), since a
//! byte of difference changes the hash and a subscriber on another hash
//! receives nothing.

use std::collections::BTreeSet;
use std::fmt::Write as _;

use sha2::{Digest, Sha256};

/// The vendored definitions: (`pkg/msg/Name`, text).
pub const MESSAGES: &[(&str, &str)] = &[
    (
        "builtin_interfaces/msg/Time",
        include_str!("../../ros/msg/builtin_interfaces/Time.msg"),
    ),
    ("std_msgs/msg/Header", include_str!("../../ros/msg/std_msgs/Header.msg")),
    ("std_msgs/msg/String", include_str!("../../ros/msg/std_msgs/String.msg")),
    (
        "geometry_msgs/msg/Vector3",
        include_str!("../../ros/msg/geometry_msgs/Vector3.msg"),
    ),
    (
        "geometry_msgs/msg/Quaternion",
        include_str!("../../ros/msg/geometry_msgs/Quaternion.msg"),
    ),
    (
        "geometry_msgs/msg/Transform",
        include_str!("../../ros/msg/geometry_msgs/Transform.msg"),
    ),
    (
        "geometry_msgs/msg/TransformStamped",
        include_str!("../../ros/msg/geometry_msgs/TransformStamped.msg"),
    ),
    (
        "tf2_msgs/msg/TFMessage",
        include_str!("../../ros/msg/tf2_msgs/TFMessage.msg"),
    ),
    (
        "hri_msgs/msg/IdsList",
        include_str!("../../ros/msg/hri_msgs/IdsList.msg"),
    ),
    (
        "hri_msgs/msg/Expression",
        include_str!("../../ros/msg/hri_msgs/Expression.msg"),
    ),
    (
        "hri_msgs/msg/EngagementLevel",
        include_str!("../../ros/msg/hri_msgs/EngagementLevel.msg"),
    ),
    (
        "hri_msgs/msg/Gesture",
        include_str!("../../ros/msg/hri_msgs/Gesture.msg"),
    ),
    (
        "hri_msgs/msg/BodyPosture",
        include_str!("../../ros/msg/hri_msgs/BodyPosture.msg"),
    ),
    (
        "hri_actions_msgs/msg/Intent",
        include_str!("../../ros/msg/hri_actions_msgs/Intent.msg"),
    ),
];

/// One field of a message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Field {
    /// Its name.
    pub name: String,
    /// rosidl's type id (primitive, or 1 for a nested type; +48 for an
    /// array, +96 for a bounded sequence, +144 for an unbounded one).
    pub type_id: u32,
    /// Array size or sequence bound, else 0.
    pub capacity: u64,
    /// The bound of a bounded string, else 0.
    pub string_capacity: u64,
    /// `pkg/msg/Name` of a nested type, else "".
    pub nested: String,
}

/// Why a definition could not be used.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TypeError(pub String);

/// rosidl's id of a primitive type.
fn primitive(name: &str) -> Option<u32> {
    Some(match name {
        "int8" => 2,
        "uint8" => 3,
        "int16" => 4,
        "uint16" => 5,
        "int32" => 6,
        "uint32" => 7,
        "int64" => 8,
        "uint64" => 9,
        "float32" => 10,
        "float64" => 11,
        "char" => 13,
        "bool" => 15,
        "byte" => 16,
        "string" => 17,
        _ => return None,
    })
}

/// The fields of a `.msg` text of package `pkg` (constants and comments
/// left out).
pub fn fields(pkg: &str, text: &str) -> Result<Vec<Field>, TypeError> {
    let mut out = Vec::new();
    for line in text.lines() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let mut words = line.split_whitespace();
        let (Some(ty), Some(name)) = (words.next(), words.next()) else {
            return Err(TypeError(format!("`{line}` is not `TYPE NAME`")));
        };
        // A constant: `TYPE NAME=VALUE` or `TYPE NAME = VALUE`.
        if name.contains('=') || words.next().is_some_and(|w| w.starts_with('=')) {
            continue;
        }
        let (base, suffix) = match ty.find('[') {
            Some(i) => (&ty[..i], &ty[i..]),
            None => (ty, ""),
        };
        let (mut type_id, nested) = match primitive(base) {
            Some(id) => (id, String::new()),
            None => (1, nested_name(pkg, base)),
        };
        let capacity = match suffix {
            "" => 0,
            "[]" => {
                type_id += 144;
                0
            }
            s => {
                let inner = s.trim_start_matches('[').trim_end_matches(']');
                match inner.strip_prefix("<=") {
                    Some(n) => {
                        type_id += 96;
                        n.parse().map_err(|_| TypeError(format!("bad bound in `{ty}`")))?
                    }
                    None => {
                        type_id += 48;
                        inner.parse().map_err(|_| TypeError(format!("bad size in `{ty}`")))?
                    }
                }
            }
        };
        out.push(Field {
            name: name.to_string(),
            type_id,
            capacity,
            string_capacity: 0,
            nested,
        });
    }
    Ok(out)
}

/// `Header` is std_msgs'; `Name` alone is of the same package; `pkg/Name`
/// becomes `pkg/msg/Name`.
fn nested_name(pkg: &str, base: &str) -> String {
    match base.split_once('/') {
        Some((p, n)) => format!("{p}/msg/{n}"),
        None if base == "Header" => "std_msgs/msg/Header".to_string(),
        None => format!("{pkg}/msg/{base}"),
    }
}

/// The fields of a vendored type.
pub fn definition(type_name: &str) -> Result<Vec<Field>, TypeError> {
    let text = MESSAGES
        .iter()
        .find(|(n, _)| *n == type_name)
        .map(|(_, t)| *t)
        .ok_or_else(|| TypeError(format!("no definition of `{type_name}`")))?;
    fields(type_name.split('/').next().unwrap_or(""), text)
}

fn describe(out: &mut String, type_name: &str, fields: &[Field]) {
    let _ = write!(out, "{{\"type_name\": \"{type_name}\", \"fields\": [");
    for (i, f) in fields.iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        let _ = write!(
            out,
            "{{\"name\": \"{}\", \"type\": {{\"type_id\": {}, \"capacity\": {}, \"string_capacity\": {}, \"nested_type_name\": \"{}\"}}}}",
            f.name, f.type_id, f.capacity, f.string_capacity, f.nested
        );
    }
    out.push_str("]}");
}

/// The JSON that is hashed.
pub fn hashable(type_name: &str) -> Result<String, TypeError> {
    let main = definition(type_name)?;
    let mut referenced = BTreeSet::new();
    let mut todo: Vec<String> = main
        .iter()
        .map(|f| f.nested.clone())
        .filter(|n| !n.is_empty())
        .collect();
    while let Some(n) = todo.pop() {
        if referenced.insert(n.clone()) {
            todo.extend(definition(&n)?.into_iter().map(|f| f.nested).filter(|n| !n.is_empty()));
        }
    }
    let mut out = String::from("{\"type_description\": ");
    describe(&mut out, type_name, &main);
    out.push_str(", \"referenced_type_descriptions\": [");
    for (i, r) in referenced.iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        describe(&mut out, r, &definition(r)?);
    }
    out.push_str("]}");
    Ok(out)
}

/// `RIHS01_<64 hex digits>` of a vendored type.
pub fn rihs01(type_name: &str) -> Result<String, TypeError> {
    let digest = Sha256::digest(hashable(type_name)?.as_bytes());
    let mut out = String::from("RIHS01_");
    for b in digest {
        let _ = write!(out, "{b:02x}");
    }
    Ok(out)
}

/// The DDS type name rmw_zenoh puts in keys: `std_msgs::msg::dds_::String_`.
pub fn dds_name(type_name: &str) -> String {
    let mut parts = type_name.split('/');
    let (pkg, sub, name) = (
        parts.next().unwrap_or(""),
        parts.next().unwrap_or("msg"),
        parts.next().unwrap_or(""),
    );
    format!("{pkg}::{sub}::dds_::{name}_")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hashes as a ROS 2 installation publishes them (`ros2 topic info -v`
    /// and rosidl's generated type descriptions).
    #[test]
    fn hashes_match_the_published_ones() {
        for (ty, hash) in [
            (
                "std_msgs/msg/String",
                "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18",
            ),
            (
                "std_msgs/msg/Header",
                "RIHS01_f49fb3ae2cf070f793645ff749683ac6b06203e41c891e17701b1cb597ce6a01",
            ),
            (
                "builtin_interfaces/msg/Time",
                "RIHS01_b106235e25a4c5ed35098aa0a61a3ee9c9b18d197f398b0e4206cea9acf9c197",
            ),
            (
                "geometry_msgs/msg/Vector3",
                "RIHS01_cc12fe83e4c02719f1ce8070bfd14aecd40f75a96696a67a2a1f37f7dbb0765d",
            ),
            (
                "geometry_msgs/msg/Transform",
                "RIHS01_beb83fbe698636351461f6f35d1abb20010c43d55374d81bd041f1ba2581fddc",
            ),
            (
                "geometry_msgs/msg/TransformStamped",
                "RIHS01_0a241f87d04668d94099cbb5ba11691d5ad32c2f29682e4eb5653424bd275206",
            ),
            (
                "tf2_msgs/msg/TFMessage",
                "RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087",
            ),
        ] {
            assert_eq!(rihs01(ty).as_deref(), Ok(hash), "{ty}");
        }
    }

    #[test]
    fn dds_names_are_mangled_as_rmw_zenoh_does() {
        assert_eq!(dds_name("std_msgs/msg/String"), "std_msgs::msg::dds_::String_");
        assert_eq!(dds_name("hri_msgs/msg/IdsList"), "hri_msgs::msg::dds_::IdsList_");
    }

    #[test]
    fn constants_and_comments_are_not_fields() {
        let f = fields(
            "hri_msgs",
            "Header header\nuint8 WAVING = 6 # a wave\nuint8 X=1\nuint8 gesture\nstring[] ids\n",
        )
        .unwrap_or_default();
        let names: Vec<&str> = f.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["header", "gesture", "ids"]);
        assert_eq!((f[0].type_id, f[0].nested.as_str()), (1, "std_msgs/msg/Header"));
        assert_eq!(f[2].type_id, 17 + 144);
    }
}
