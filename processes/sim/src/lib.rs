//! The Glance simulator, the first "driver": a rapier3d world with a table, one object, the
//! SDH2 hand on a kinematic wrist, a depth camera and tactile pads. Everything it reports is
//! what a real hand and camera give (joint angles, taxel frames, a point cloud).

#![warn(missing_docs)]

pub mod arm;
pub mod bench;
pub mod config;
pub mod convert;
pub mod driver;
pub mod error;
pub mod generated;
pub mod groups;
pub mod hand;
pub mod mesh;
pub mod objects;
pub mod reflex;
pub mod world;

pub use config::SimConfig;
pub use error::SimError;
pub use mesh::Mesh;
pub use objects::ObjectModel;
pub use world::grasp::{CloseOutcome, HoldOutcome, Reflex, ReflexAnswer, parallel_grasp};
pub use world::{Infeasible, SimWorld};
