//! How rmw_zenoh names things on the wire: the key expression of a topic's
//! data, the liveliness tokens that make a node and its endpoints visible
//! to `ros2 node list` / `ros2 topic list`, and the attachment every sample
//! carries. zenoh-bridge-ros2dds's simpler scheme (the topic alone, no
//! attachment) is supported too.

use std::fmt::Write as _;

/// Which naming scheme the peers use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scheme {
    /// rmw_zenoh on Jazzy or later: keys carry the type hash.
    RmwZenoh,
    /// rmw_zenoh on Humble: no type hashes (`TypeHashNotSupported`).
    Humble,
    /// zenoh-bridge-ros2dds: the topic name is the key.
    Bridge,
}

/// What Humble's rmw_zenoh writes where a type hash would go.
pub const NO_TYPE_HASH: &str = "TypeHashNotSupported";

/// The name rmw_zenoh gives a topic: leading and trailing `/` stripped
/// (inner ones stay, one key chunk a level).
pub fn strip_slashes(topic: &str) -> &str {
    let t = topic.strip_prefix('/').unwrap_or(topic);
    t.strip_suffix('/').unwrap_or(t)
}

/// The key expression of a topic's data.
pub fn data_key(scheme: Scheme, domain: u32, topic: &str, dds_type: &str, hash: &str) -> String {
    match scheme {
        Scheme::RmwZenoh => format!("{domain}/{}/{dds_type}/{hash}", strip_slashes(topic)),
        Scheme::Humble => format!("{domain}/{}/{dds_type}/{NO_TYPE_HASH}", strip_slashes(topic)),
        Scheme::Bridge => strip_slashes(topic).to_string(),
    }
}

/// The key expression a subscriber listens on: any type hash, so that a
/// publisher on either rmw_zenoh scheme is heard.
pub fn subscription_key(scheme: Scheme, domain: u32, topic: &str, dds_type: &str) -> String {
    match scheme {
        Scheme::RmwZenoh | Scheme::Humble => format!("{domain}/{}/{dds_type}/*", strip_slashes(topic)),
        Scheme::Bridge => strip_slashes(topic).to_string(),
    }
}

/// `/` becomes `%` inside one chunk of a liveliness token.
pub fn mangle(name: &str) -> String {
    name.replace('/', "%")
}

/// What a liveliness token announces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Entity {
    /// The node itself.
    Node,
    /// A publisher.
    Publisher,
    /// A subscription.
    Subscription,
}

/// The QoS chunk of rmw_zenoh's default publisher and subscription
/// (reliable, volatile, keep last 10; a field at rmw_zenoh's own default is
/// left empty).
pub const DEFAULT_QOS: &str = "::,10:,:,:,,";

/// The same, transient-local (`RMW_QOS_POLICY_DURABILITY_TRANSIENT_LOCAL`
/// is 1): a latched topic's subscription.
pub const LATCHED_QOS: &str = ":1:,10:,:,:,,";

/// Who the node is on the wire.
#[derive(Debug, Clone)]
pub struct NodeName {
    /// ROS domain id.
    pub domain: u32,
    /// The zenoh session id, as zenoh prints it.
    pub zid: String,
    /// The node's entity id.
    pub node_id: u32,
    /// Its namespace (`/` for none).
    pub namespace: String,
    /// Its name.
    pub name: String,
}

/// A liveliness token: `@ros2_lv/<domain>/<zid>/<nid>/<id>/<NN|MP|MS>/<enclave>/<namespace>/<node>[/<topic>/<type>/<hash>/<qos>]`,
/// with the default QoS.
pub fn liveliness(node: &NodeName, id: u32, entity: Entity, topic: Option<(&str, &str, &str)>) -> String {
    liveliness_with(node, id, entity, topic, DEFAULT_QOS)
}

/// A liveliness token with the QoS chunk `qos`.
pub fn liveliness_with(
    node: &NodeName,
    id: u32,
    entity: Entity,
    topic: Option<(&str, &str, &str)>,
    qos: &str,
) -> String {
    let kind = match entity {
        Entity::Node => "NN",
        Entity::Publisher => "MP",
        Entity::Subscription => "MS",
    };
    let mut key = format!(
        "@ros2_lv/{}/{}/{}/{id}/{kind}/%/{}/{}",
        node.domain,
        node.zid,
        node.node_id,
        mangle(&node.namespace),
        mangle(&node.name)
    );
    if let Some((topic, dds_type, hash)) = topic {
        let _ = write!(key, "/{}/{}/{}/{qos}", mangle(topic), mangle(dds_type), mangle(hash));
    }
    key
}

/// A sample's attachment: sequence number, source time stamp (ns since the
/// Unix epoch) and the publisher's GID, in zenoh's serialization (two
/// little-endian i64, the length 16 as a one-byte LEB128, the 16 bytes):
/// 33 bytes.
pub fn attachment(sequence: i64, timestamp_ns: i64, gid: &[u8; 16]) -> Vec<u8> {
    let mut out = Vec::with_capacity(33);
    out.extend(sequence.to_le_bytes());
    out.extend(timestamp_ns.to_le_bytes());
    out.push(16);
    out.extend(gid);
    out
}

/// An attachment read back: (sequence, timestamp), in the 33-byte form or
/// the older labelled one (each value preceded by its name as a string).
pub fn read_attachment(bytes: &[u8]) -> Option<(i64, i64)> {
    let i64_at = |b: &[u8], at: usize| -> Option<i64> { Some(i64::from_le_bytes(b.get(at..at + 8)?.try_into().ok()?)) };
    if bytes.len() == 33 && bytes.get(16) == Some(&16) {
        return Some((i64_at(bytes, 0)?, i64_at(bytes, 8)?));
    }
    // Labelled: len("sequence_number") 15, the label, the i64; likewise.
    let label = |name: &str, at: usize| -> Option<usize> {
        (bytes.get(at) == Some(&(name.len() as u8)) && bytes.get(at + 1..at + 1 + name.len()) == Some(name.as_bytes()))
            .then_some(at + 1 + name.len())
    };
    let at = label("sequence_number", 0)?;
    let seq = i64_at(bytes, at)?;
    let at = label("source_timestamp", at + 8)?;
    Some((seq, i64_at(bytes, at)?))
}

/// A stable GID for an entity: 16 bytes from its liveliness token (FNV-1a
/// over two seeds; rmw_zenoh uses a hash of the token the same way, and
/// peers only copy it).
pub fn gid(token: &str) -> [u8; 16] {
    let h = |seed: u64| {
        token
            .bytes()
            .fold(seed, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
    };
    let mut out = [0u8; 16];
    out[..8].copy_from_slice(&h(0xcbf2_9ce4_8422_2325).to_le_bytes());
    out[8..].copy_from_slice(&h(0x6c62_272e_07bb_0142).to_le_bytes());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_as_rmw_zenoh_writes_them() {
        let ty = "hri_msgs::msg::dds_::IdsList_";
        assert_eq!(
            data_key(Scheme::RmwZenoh, 0, "/humans/persons/tracked", ty, "RIHS01_ab"),
            "0/humans/persons/tracked/hri_msgs::msg::dds_::IdsList_/RIHS01_ab"
        );
        assert_eq!(
            data_key(
                Scheme::Humble,
                3,
                "/chatter",
                "std_msgs::msg::dds_::String_",
                "RIHS01_ab"
            ),
            "3/chatter/std_msgs::msg::dds_::String_/TypeHashNotSupported"
        );
        assert_eq!(
            data_key(Scheme::Bridge, 0, "/humans/persons/tracked", ty, "x"),
            "humans/persons/tracked"
        );
        assert_eq!(
            subscription_key(Scheme::RmwZenoh, 0, "/tf", "tf2_msgs::msg::dds_::TFMessage_"),
            "0/tf/tf2_msgs::msg::dds_::TFMessage_/*"
        );
    }

    #[test]
    fn liveliness_tokens() {
        let node = NodeName {
            domain: 0,
            zid: "aabb".into(),
            node_id: 0,
            namespace: "/".into(),
            name: "appraise".into(),
        };
        assert_eq!(
            liveliness(&node, 0, Entity::Node, None),
            "@ros2_lv/0/aabb/0/0/NN/%/%/appraise"
        );
        assert_eq!(
            liveliness(
                &node,
                1,
                Entity::Publisher,
                Some(("/chatter", "std_msgs::msg::dds_::String_", "RIHS01_df"))
            ),
            "@ros2_lv/0/aabb/0/1/MP/%/%/appraise/%chatter/std_msgs::msg::dds_::String_/RIHS01_df/::,10:,:,:,,"
        );
    }

    #[test]
    fn attachments_in_both_forms() {
        let a = attachment(1, 1_700_000_000_123_456_789, &[7; 16]);
        assert_eq!(a.len(), 33);
        assert_eq!(&a[..8], &[1, 0, 0, 0, 0, 0, 0, 0]);
        assert_eq!(&a[8..16], &[0x15, 0xcd, 0x85, 0x3d, 0xfe, 0x9c, 0x97, 0x17]);
        assert_eq!(read_attachment(&a), Some((1, 1_700_000_000_123_456_789)));
        let mut old = vec![15];
        old.extend(b"sequence_number");
        old.extend(5i64.to_le_bytes());
        old.push(16);
        old.extend(b"source_timestamp");
        old.extend(9i64.to_le_bytes());
        assert_eq!(read_attachment(&old), Some((5, 9)));
        assert_eq!(read_attachment(&[1, 2, 3]), None);
    }
}
