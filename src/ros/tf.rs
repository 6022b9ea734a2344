//! The TF tree as `appraise ros` keeps it: each frame's pose in its
//! parent, composed with nalgebra to give one frame's pose (and distance)
//! relative to another.

use std::collections::HashMap;

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};

use super::msgs::TransformStamped;

/// The TF tree: each frame's pose in its parent.
#[derive(Debug, Default)]
pub struct Frames {
    parent: HashMap<String, (String, Isometry3<f64>)>,
}

/// Most frames followed up a TF chain (a cycle ends the walk).
const MAX_CHAIN: usize = 64;

impl Frames {
    /// Record a transform (child in parent).
    pub fn insert(&mut self, t: &TransformStamped) {
        let tr = t.transform.translation;
        let r = t.transform.rotation;
        let q = UnitQuaternion::from_quaternion(Quaternion::new(r.w, r.x, r.y, r.z));
        let pose = Isometry3::from_parts(Translation3::new(tr.x, tr.y, tr.z), q);
        if pose.translation.vector.iter().all(|x| x.is_finite()) && q.coords.iter().all(|x| x.is_finite()) {
            self.parent
                .insert(t.child_frame_id.clone(), (t.header.frame_id.clone(), pose));
        }
    }

    /// Forget a frame.
    pub fn remove(&mut self, frame: &str) {
        self.parent.remove(frame);
    }

    /// A frame's pose in the root of its tree, and that root.
    fn in_root(&self, frame: &str) -> (String, Isometry3<f64>) {
        let mut pose = Isometry3::identity();
        let mut at = frame.to_string();
        for _ in 0..MAX_CHAIN {
            match self.parent.get(&at) {
                Some((parent, p)) => {
                    pose = p * pose;
                    at = parent.clone();
                }
                None => break,
            }
        }
        (at, pose)
    }

    /// `frame`'s pose relative to `base`, if they are in one tree.
    pub fn relative(&self, base: &str, frame: &str) -> Option<Isometry3<f64>> {
        let (root_a, a) = self.in_root(base);
        let (root_b, b) = self.in_root(frame);
        (root_a == root_b).then(|| a.inverse() * b)
    }

    /// Distance in the floor plane (x, y) from `base` to `frame`.
    pub fn distance(&self, base: &str, frame: &str) -> Option<f64> {
        let t = self.relative(base, frame)?.translation.vector;
        Some(t.x.hypot(t.y))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ros::msgs::{Header, Quaternion as Q, Transform, Vector3};

    fn tf(parent: &str, child: &str, x: f64, y: f64, yaw_deg: f64) -> TransformStamped {
        let half = yaw_deg.to_radians() / 2.0;
        TransformStamped {
            header: Header {
                frame_id: parent.into(),
                ..Header::default()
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
        f.insert(&tf("map", "odom", 1.0, 0.0, 0.0));
        f.insert(&tf("odom", "base_link", 1.0, 0.0, 90.0));
        f.insert(&tf("map", "person_1", 2.0, 3.0, 0.0));
        // The robot is at (2, 0) facing +y; the person at (2, 3): 3 m ahead.
        let rel = f.relative("base_link", "person_1").unwrap_or_else(Isometry3::identity);
        assert!((rel.translation.vector.x - 3.0).abs() < 1e-9, "{rel}");
        assert!(rel.translation.vector.y.abs() < 1e-9);
        assert!((f.distance("base_link", "person_1").unwrap_or(0.0) - 3.0).abs() < 1e-9);
        assert_eq!(f.distance("base_link", "person_9"), None);
    }
}
