//! Kinematics of the Schunk SDH2 hand and of the arm it can be mounted on: the URDFs in
//! `configs/sdh2.urdf` and `configs/iiwa7.urdf` loaded with urdf-rs and checked; forward
//! kinematics of fingertips and tactile pads, per-finger inverse kinematics that returns the
//! closest reachable point and how far it is from the target; the arm's forward kinematics,
//! Jacobian, and inverse kinematics of a wrist pose that says why when there is none.

#![warn(missing_docs)]

pub mod arm;
pub mod error;
pub mod finger;
pub mod hand;
pub mod pad;
pub mod pose;
mod urdf;

pub use hand::{ik, query};

pub use arm::{ArmAngles, ArmModel, ArmSolution, IkSettings, Unreachable};
pub use error::KinematicsError;
pub use finger::{Finger, FingerChain};
pub use hand::{HandModel, JOINT_NAMES, JointAngles};
pub use ik::{EndPoint, FingerSolution, HandSolution};
pub use query::HandTarget;

/// The SDH2 URDF shipped with Glance.
pub const SDH2_URDF: &str = include_str!("../../../configs/sdh2.urdf");

/// The KUKA LBR iiwa 7 R800 with the SDH2 on its flange, placed beside the table, shipped
/// with Glance.
pub const IIWA7_URDF: &str = include_str!("../../../configs/iiwa7.urdf");
