//! Kinematics of the Schunk SDH2 hand: the URDF in `configs/sdh2.urdf` loaded with urdf-rs and
//! checked, forward kinematics of fingertips and tactile pads, and per-finger inverse
//! kinematics that returns the closest reachable point and how far it is from the target.

#![warn(missing_docs)]

pub mod error;
pub mod finger;
pub mod hand;
pub mod pad;
pub mod pose;

pub use hand::{ik, query};

pub use error::KinematicsError;
pub use finger::{Finger, FingerChain};
pub use hand::{HandModel, JOINT_NAMES, JointAngles};
pub use ik::{EndPoint, FingerSolution, HandSolution};
pub use query::HandTarget;

/// The SDH2 URDF shipped with Glance.
pub const SDH2_URDF: &str = include_str!("../../../configs/sdh2.urdf");
