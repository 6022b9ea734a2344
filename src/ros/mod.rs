//! `appraise ros`: a ROS 2 participant in pure Rust, behind the `ros2`
//! feature, on DDS (the default middleware, through `ros2-client`) or on
//! rmw_zenoh (the `zenoh` crate).
//!
//! - [`transport`]: the seam between the node loop and a middleware;
//! - [`dds`], [`node`]: the DDS and the zenoh backends;
//! - [`typehash`]: REP-2016 type hashes from the vendored `.msg` files;
//! - [`msgs`]: the messages and their CDR form;
//! - [`keys`]: key expressions, liveliness tokens and attachments;
//! - [`map`]: the mapping from REP-155 topics to the profile's channels
//!   (data, checked like the rest of a profile);
//! - [`names`]: private and relative names resolved, `-r` remappings;
//! - [`params`]: the node's parameters (`ros2 param`);
//! - [`simclock`]: ROS time from `/clock` (`use_sim_time`);
//! - [`tf`]: the TF tree, composed with nalgebra;
//! - [`face`]: the published expression, held and neutral when weak;
//! - [`address`]: the partner as the BML actions' gaze target;
//! - [`people`]: who is tracked (the partner, its face and body), where,
//!   and the percepts that follow, as updates for the live time model.
//!
//! The node is a port of the host's driver (`cli::ros`).

pub mod address;
pub mod dds;
pub mod face;
pub mod keys;
pub mod map;
pub mod mapfile;
pub mod msgs;
pub mod names;
pub mod node;
pub mod params;
pub mod people;
pub mod simclock;
pub mod tf;
pub mod transport;
pub mod typehash;
