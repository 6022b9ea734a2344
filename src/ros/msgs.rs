//! The ROS 2 messages `appraise ros` reads and writes, and their CDR form:
//! the 4-byte encapsulation header (`00 01 00 00`: little-endian plain CDR)
//! followed by the message in XCDR1 (cdr-encoding, through serde).

use byteorder::LittleEndian;
use serde::{Deserialize, Serialize};

/// builtin_interfaces/msg/Time.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Time {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds.
    pub nanosec: u32,
}

impl Time {
    /// A time from seconds (clamped to what the message can hold).
    pub fn from_secs(t: f64) -> Time {
        let t = if t.is_finite() {
            t.clamp(0.0, f64::from(i32::MAX))
        } else {
            0.0
        };
        Time {
            sec: t.trunc() as i32,
            nanosec: (t.fract() * 1e9) as u32,
        }
    }
}

impl Time {
    /// Nanoseconds since the epoch.
    pub fn nanos(&self) -> i64 {
        i64::from(self.sec) * 1_000_000_000 + i64::from(self.nanosec)
    }

    /// A time from nanoseconds (clamped to what the message holds).
    pub fn from_nanos(ns: i64) -> Time {
        let ns = ns.max(0);
        Time {
            sec: i32::try_from(ns / 1_000_000_000).unwrap_or(i32::MAX),
            nanosec: u32::try_from(ns % 1_000_000_000).unwrap_or(0),
        }
    }
}

/// rosgraph_msgs/msg/Clock.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Clock {
    /// ROS time.
    pub clock: Time,
}

/// std_msgs/msg/Header.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Header {
    /// When.
    pub stamp: Time,
    /// In which frame.
    pub frame_id: String,
}

/// std_msgs/msg/String.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct StringMsg {
    /// The text.
    pub data: String,
}

/// hri_msgs/msg/IdsList.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct IdsList {
    /// Header.
    pub header: Header,
    /// The ids tracked now (one that is not UTF-8 is read lossily: one bad
    /// entry never drops the list).
    #[serde(deserialize_with = "lossy_strings")]
    pub ids: Vec<String>,
}

/// A CDR string read as its bytes, so that one not in UTF-8 (a C++ node's
/// Latin-1 name) becomes text with U+FFFD rather than an error that drops
/// the whole message. CDR lays a string out as a byte sequence: a `u32`
/// length that counts the terminating NUL, then the bytes.
struct LossyString(String);

impl<'de> Deserialize<'de> for LossyString {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Bytes;
        impl serde::de::Visitor<'_> for Bytes {
            type Value = LossyString;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a string")
            }
            fn visit_bytes<E: serde::de::Error>(self, b: &[u8]) -> Result<LossyString, E> {
                let text = b.strip_suffix(&[0]).unwrap_or(b);
                Ok(LossyString(String::from_utf8_lossy(text).into_owned()))
            }
            fn visit_str<E: serde::de::Error>(self, s: &str) -> Result<LossyString, E> {
                Ok(LossyString(s.to_string()))
            }
        }
        d.deserialize_bytes(Bytes)
    }
}

fn lossy_strings<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<String>, D::Error> {
    let v: Vec<LossyString> = Deserialize::deserialize(d)?;
    Ok(v.into_iter().map(|s| s.0).collect())
}

/// hri_msgs/msg/Expression.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Expression {
    /// Header.
    pub header: Header,
    /// One of the message's constants (`happy`, `sad`, ...).
    pub expression: String,
    /// In [-1, 1].
    pub valence: f32,
    /// In [-1, 1].
    pub arousal: f32,
    /// In [0, 1].
    pub confidence: f32,
}

/// hri_msgs/msg/EngagementLevel.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct EngagementLevel {
    /// Header.
    pub header: Header,
    /// UNKNOWN 0, DISENGAGED 1, ENGAGING 2, ENGAGED 3, DISENGAGING 4.
    pub level: u8,
}

/// hri_msgs/msg/Gesture.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Gesture {
    /// Header.
    pub header: Header,
    /// OTHER 0, HANDS_ON_FACE 1, ARMS_CROSSED 2, LEFT_HAND_RAISED 3,
    /// RIGHT_HAND_RAISED 4, BOTH_HANDS_RAISED 5, WAVING 6.
    pub gesture: u8,
}

/// hri_msgs/msg/BodyPosture.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct BodyPosture {
    /// Header.
    pub header: Header,
    /// OTHER 0, STANDING 1, SITTING 2, CROUCHING 3, LAYING 4.
    pub posture: u8,
}

/// hri_actions_msgs/msg/Intent.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Intent {
    /// `__intent_greet__`, ...
    pub intent: String,
    /// A JSON object.
    pub data: String,
    /// Who wants it.
    pub source: String,
    /// How it was expressed.
    pub modality: String,
    /// 128 by default.
    pub priority: u8,
    /// In [0, 1].
    pub confidence: f32,
}

/// geometry_msgs/msg/Vector3.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// geometry_msgs/msg/Quaternion.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

/// geometry_msgs/msg/Transform.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Transform {
    /// Translation.
    pub translation: Vector3,
    /// Rotation.
    pub rotation: Quaternion,
}

/// geometry_msgs/msg/TransformStamped.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TransformStamped {
    /// Header: the parent frame.
    pub header: Header,
    /// The child frame.
    pub child_frame_id: String,
    /// Child in parent.
    pub transform: Transform,
}

/// tf2_msgs/msg/TFMessage.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TfMessage {
    /// The transforms.
    pub transforms: Vec<TransformStamped>,
}

/// The encapsulation header of little-endian plain CDR.
pub const CDR_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// A message as a ROS 2 payload.
pub fn encode<T: Serialize>(msg: &T) -> Vec<u8> {
    let mut out = CDR_LE.to_vec();
    // Serialising plain structs of numbers, strings and vectors into memory
    // cannot fail; an empty body would still be a well-formed header.
    out.extend(cdr_encoding::to_vec::<T, LittleEndian>(msg).unwrap_or_default());
    out
}

/// Why a payload is not a message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DecodeError(pub String);

/// A ROS 2 payload as a message: the header says the byte order.
pub fn decode<'de, T: Deserialize<'de>>(payload: &'de [u8]) -> Result<T, DecodeError> {
    let (header, body) = (payload.get(..4), payload.get(4..));
    let (Some(header), Some(body)) = (header, body) else {
        return Err(DecodeError(format!(
            "{} bytes is too short for a CDR payload",
            payload.len()
        )));
    };
    let result = match header.get(1) {
        Some(1) => cdr_encoding::from_bytes::<T, LittleEndian>(body),
        Some(0) => cdr_encoding::from_bytes::<T, byteorder::BigEndian>(body),
        _ => return Err(DecodeError(format!("unknown CDR encapsulation {header:02x?}"))),
    };
    result.map(|(m, _)| m).map_err(|e| DecodeError(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(sec: i32, nanosec: u32, frame: &str) -> Header {
        Header {
            stamp: Time { sec, nanosec },
            frame_id: frame.to_string(),
        }
    }

    /// Golden bytes, laid out by hand from the XCDR1 rules (alignment to
    /// each primitive's size, counted after the encapsulation header;
    /// strings as a u32 length with the NUL, then the bytes and the NUL).
    #[test]
    fn golden_bytes_of_every_message_used() {
        let hello = StringMsg { data: "hello".into() };
        assert_eq!(
            encode(&hello),
            [0, 1, 0, 0, 6, 0, 0, 0, b'h', b'e', b'l', b'l', b'o', 0]
        );

        let ids = IdsList {
            header: header(1, 2, "map"),
            ids: vec!["p1".into(), "p22".into()],
        };
        #[rustfmt::skip]
        let golden: &[u8] = &[0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 4, 0, 0, 0, b'm', b'a', b'p', 0,
            2, 0, 0, 0, 3, 0, 0, 0, b'p', b'1', 0, 0, 4, 0, 0, 0, b'p', b'2', b'2', 0];
        assert_eq!(encode(&ids), golden);

        let e = Expression {
            header: header(0, 0, ""),
            expression: "happy".into(),
            valence: 0.5,
            arousal: -0.25,
            confidence: 1.0,
        };
        #[rustfmt::skip]
        let golden: &[u8] = &[0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0,
            6, 0, 0, 0, b'h', b'a', b'p', b'p', b'y', 0, 0, 0,
            0x00, 0x00, 0x00, 0x3f, 0x00, 0x00, 0x80, 0xbe, 0x00, 0x00, 0x80, 0x3f];
        assert_eq!(encode(&e), golden);

        for (level, bytes) in [
            (
                encode(&EngagementLevel {
                    header: header(3, 0, "a"),
                    level: 3,
                }),
                3u8,
            ),
            (
                encode(&Gesture {
                    header: header(3, 0, "a"),
                    gesture: 6,
                }),
                6,
            ),
            (
                encode(&BodyPosture {
                    header: header(3, 0, "a"),
                    posture: 2,
                }),
                2,
            ),
        ] {
            assert_eq!(level, [0, 1, 0, 0, 3, 0, 0, 0, 0, 0, 0, 0, 2, 0, 0, 0, b'a', 0, bytes]);
        }

        let i = Intent {
            intent: "__intent_greet__".into(),
            data: "{}".into(),
            source: "s".into(),
            modality: "m".into(),
            priority: 128,
            confidence: 0.5,
        };
        let mut golden = vec![0, 1, 0, 0, 17, 0, 0, 0];
        golden.extend(b"__intent_greet__\0");
        golden.extend([0, 0, 0]); // to 4
        golden.extend([3, 0, 0, 0, b'{', b'}', 0, 0]);
        golden.extend([2, 0, 0, 0, b's', 0, 0, 0]);
        golden.extend([2, 0, 0, 0, b'm', 0]);
        golden.extend([128, 0]); // u8, then to 4
        golden.extend(0.5f32.to_le_bytes());
        assert_eq!(encode(&i), golden);

        let tf = TfMessage {
            transforms: vec![TransformStamped {
                header: header(0, 0, "b"),
                child_frame_id: "c".into(),
                transform: Transform {
                    translation: Vector3 { x: 1.0, y: 2.0, z: 3.0 },
                    rotation: Quaternion {
                        x: 0.0,
                        y: 0.0,
                        z: 0.0,
                        w: 1.0,
                    },
                },
            }],
        };
        let mut golden = vec![
            0, 1, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 2, 0, 0, 0, b'b', 0, 0, 0, 2, 0, 0, 0, b'c', 0,
        ];
        golden.extend([0, 0, 0, 0, 0, 0]); // offset 26 after the header, to 32
        for x in [1.0f64, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0] {
            golden.extend(x.to_le_bytes());
        }
        assert_eq!(encode(&tf), golden);
        assert_eq!(decode::<TfMessage>(&golden), Ok(tf));
    }

    /// An id that is not UTF-8 is read lossily; the list keeps the others.
    #[test]
    #[allow(clippy::unwrap_used, clippy::indexing_slicing)] // tests may panic
    fn one_bad_id_keeps_the_list() {
        let mut payload = encode(&IdsList {
            header: header(1, 2, "x"),
            ids: vec!["pA".into(), "p\u{e9}".into(), "pB".into()],
        });
        // "pé" in UTF-8 is 70 c3 a9: make it Latin-1's 70 e9 and a pad.
        let at = payload.windows(3).position(|w| w == [0x70, 0xc3, 0xa9]).unwrap();
        payload[at + 1] = 0xe9;
        payload[at + 2] = b'x';
        let list: IdsList = decode(&payload).unwrap();
        assert_eq!(list.ids, ["pA", "p\u{fffd}x", "pB"]);
    }

    #[test]
    fn bad_payloads_are_errors() {
        assert!(decode::<IdsList>(&[0, 1]).is_err());
        assert!(decode::<IdsList>(&[0, 9, 0, 0, 1]).is_err());
        assert!(decode::<IdsList>(&[0, 1, 0, 0, 0xff, 0xff, 0xff, 0xff]).is_err());
    }
}
