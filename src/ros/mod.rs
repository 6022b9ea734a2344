//! `appraise ros`: a ROS 2 participant that talks to nodes running
//! rmw_zenoh, in pure Rust (the `zenoh` crate), behind the `ros2` feature.
//!
//! - [`typehash`]: REP-2016 type hashes from the vendored `.msg` files;
//! - [`msgs`]: the messages and their CDR form;
//! - [`keys`]: key expressions, liveliness tokens and attachments;
//! - [`map`]: the mapping from REP-155 topics to the profile's channels
//!   (data, checked like the rest of a profile);
//! - [`people`]: who is tracked, where (TF, composed with nalgebra), and
//!   the percepts that follow, as update lines for the live time model;
//! - [`node`]: the zenoh session, its subscriptions and publications.
//!
//! The tick loop itself is `cli::ros`.

pub mod keys;
pub mod map;
pub mod mapfile;
pub mod msgs;
pub mod node;
pub mod people;
pub mod typehash;
