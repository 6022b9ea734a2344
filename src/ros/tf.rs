//! The TF tree as `appraise ros` keeps it: each frame's pose in its
//! parent, with its stamp, composed with nalgebra to give one frame's pose
//! (and distance) relative to another.
//!
//! Stamps order and age the tree as tf2 does: a transform older than the
//! one kept for its frame is ignored (a late arrival never wins), and a
//! chain with a link older than the age limit (`[tf] max_age`) gives no
//! pose, so a person whose frame stopped is not where it was last seen.
//! Static transforms (`/tf_static`) and unstamped ones (stamp zero) never
//! age.

use std::collections::HashMap;

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};

use super::msgs::TransformStamped;

/// One frame's pose in its parent.
#[derive(Debug, Clone)]
struct Link {
    parent: String,
    pose: Isometry3<f64>,
    /// The header's stamp in nanoseconds; `None`: it never ages (static,
    /// or stamp zero).
    stamp_ns: Option<i64>,
}

/// The TF tree: each frame's pose in its parent.
#[derive(Debug, Default)]
pub struct Frames {
    parent: HashMap<String, Link>,
}

/// Most frames followed up a TF chain (a cycle ends the walk).
const MAX_CHAIN: usize = 64;

impl Frames {
    /// Record a transform (child in parent); `latched`: from `/tf_static`,
    /// it never ages. One older than the frame's last is ignored.
    pub fn insert(&mut self, t: &TransformStamped, latched: bool) {
        let stamp = t.header.stamp;
        let ns = i64::from(stamp.sec) * 1_000_000_000 + i64::from(stamp.nanosec);
        let stamp_ns = (!latched && ns != 0).then_some(ns);
        if let (
            Some(new),
            Some(Link {
                stamp_ns: Some(old), ..
            }),
        ) = (stamp_ns, self.parent.get(&t.child_frame_id))
        {
            if new < *old {
                return;
            }
        }
        let tr = t.transform.translation;
        let r = t.transform.rotation;
        let q = UnitQuaternion::from_quaternion(Quaternion::new(r.w, r.x, r.y, r.z));
        let pose = Isometry3::from_parts(Translation3::new(tr.x, tr.y, tr.z), q);
        if pose.translation.vector.iter().all(|x| x.is_finite()) && q.coords.iter().all(|x| x.is_finite()) {
            let link = Link {
                parent: t.header.frame_id.clone(),
                pose,
                stamp_ns,
            };
            self.parent.insert(t.child_frame_id.clone(), link);
        }
    }

    /// Forget a frame.
    pub fn remove(&mut self, frame: &str) {
        self.parent.remove(frame);
    }

    /// A frame's pose in the root of its tree, that root, and the oldest
    /// stamp on the way (`None`: nothing ages).
    fn in_root(&self, frame: &str) -> (String, Isometry3<f64>, Option<i64>) {
        let mut pose = Isometry3::identity();
        let mut at = frame.to_string();
        let mut oldest: Option<i64> = None;
        for _ in 0..MAX_CHAIN {
            match self.parent.get(&at) {
                Some(link) => {
                    pose = link.pose * pose;
                    oldest = match (oldest, link.stamp_ns) {
                        (Some(a), Some(b)) => Some(a.min(b)),
                        (a, b) => a.or(b),
                    };
                    at = link.parent.clone();
                }
                None => break,
            }
        }
        (at, pose, oldest)
    }

    /// `frame`'s pose relative to `base`, if they are in one tree, and the
    /// oldest stamp of the links composed.
    fn relative_stamped(&self, base: &str, frame: &str) -> Option<(Isometry3<f64>, Option<i64>)> {
        let (root_a, a, old_a) = self.in_root(base);
        let (root_b, b, old_b) = self.in_root(frame);
        let oldest = match (old_a, old_b) {
            (Some(x), Some(y)) => Some(x.min(y)),
            (x, y) => x.or(y),
        };
        (root_a == root_b).then(|| (a.inverse() * b, oldest))
    }

    /// `frame`'s pose relative to `base`, if they are in one tree (however
    /// old).
    pub fn relative(&self, base: &str, frame: &str) -> Option<Isometry3<f64>> {
        self.relative_stamped(base, frame).map(|(p, _)| p)
    }

    /// Distance in the floor plane (x, y) from `base` to `frame`, however
    /// old the transforms.
    pub fn distance(&self, base: &str, frame: &str) -> Option<f64> {
        self.distance_at(base, frame, None)
    }

    /// Distance in the floor plane from `base` to `frame`, where `fresh` is
    /// `(now_ns, max_age_ns)`: no distance if a link of the chain is older
    /// than `max_age_ns` at `now_ns`.
    pub fn distance_at(&self, base: &str, frame: &str, fresh: Option<(i64, i64)>) -> Option<f64> {
        let (pose, oldest) = self.relative_stamped(base, frame)?;
        if let (Some((now, max_age)), Some(oldest)) = (fresh, oldest) {
            if now.saturating_sub(oldest) > max_age {
                return None;
            }
        }
        let t = pose.translation.vector;
        Some(t.x.hypot(t.y))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ros::msgs::{Header, Quaternion as Q, Transform, Vector3};

    fn tf(parent: &str, child: &str, x: f64, y: f64, yaw_deg: f64) -> TransformStamped {
        stamped(parent, child, x, y, yaw_deg, 0)
    }

    fn stamped(parent: &str, child: &str, x: f64, y: f64, yaw_deg: f64, sec: i32) -> TransformStamped {
        let half = yaw_deg.to_radians() / 2.0;
        TransformStamped {
            header: Header {
                frame_id: parent.into(),
                stamp: crate::ros::msgs::Time { sec, nanosec: 0 },
            },
            child_frame_id: child.into(),
            transform: Transform {
                translation: Vector3 { x, y, z: 1.0 },
                rotation: Q {
                    x: 0.0,
                    y: 0.0,
                    z: half.sin(),
                    w: half.cos(),
                },
            },
        }
    }

    /// map -> odom -> base_link (turned 90 degrees), map -> person_1: the
    /// person's distance from the robot composes the chain.
    #[test]
    fn distance_composes_the_tf_chain() {
        let mut f = Frames::default();
        f.insert(&tf("map", "odom", 1.0, 0.0, 0.0), false);
        f.insert(&tf("odom", "base_link", 1.0, 0.0, 90.0), false);
        f.insert(&tf("map", "person_1", 2.0, 3.0, 0.0), false);
        // The robot is at (2, 0) facing +y; the person at (2, 3): 3 m ahead.
        let rel = f.relative("base_link", "person_1").unwrap_or_else(Isometry3::identity);
        assert!((rel.translation.vector.x - 3.0).abs() < 1e-9, "{rel}");
        assert!(rel.translation.vector.y.abs() < 1e-9);
        assert!((f.distance("base_link", "person_1").unwrap_or(0.0) - 3.0).abs() < 1e-9);
        assert_eq!(f.distance("base_link", "person_9"), None);
    }

    /// An older transform received later does not win; a chain with a link
    /// older than the limit is no distance, a static one never ages.
    #[test]
    fn stamps_order_and_age_the_tree() {
        let s = 1_000_000_000;
        let mut f = Frames::default();
        f.insert(&stamped("base_link", "person_1", 2.0, 0.0, 0.0, 100), false);
        f.insert(&stamped("base_link", "person_1", 0.3, 0.0, 0.0, 99), false);
        assert_eq!(
            f.distance("base_link", "person_1"),
            Some(2.0),
            "a late, older transform won"
        );
        f.insert(&stamped("base_link", "person_1", 1.0, 0.0, 0.0, 101), false);
        assert_eq!(f.distance("base_link", "person_1"), Some(1.0));
        let limit = 2 * s;
        assert_eq!(
            f.distance_at("base_link", "person_1", Some((102 * s, limit))),
            Some(1.0)
        );
        assert_eq!(
            f.distance_at("base_link", "person_1", Some((104 * s, limit))),
            None,
            "a stale frame counted"
        );
        // A static link ages never, a dynamic one on the chain does.
        f.insert(&stamped("base_link", "camera", 0.0, 0.0, 0.0, 1), true);
        f.insert(&stamped("camera", "face_1", 3.0, 0.0, 0.0, 200), false);
        assert_eq!(f.distance_at("base_link", "face_1", Some((201 * s, limit))), Some(3.0));
        assert_eq!(f.distance_at("base_link", "face_1", Some((203 * s, limit))), None);
    }
}
