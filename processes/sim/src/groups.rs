//! Collision groups of the world's colliders: which parts touch which, and what the camera's
//! rays see (the hand's own group is in [`crate::hand`]).

use rapier3d::prelude::Group;

/// Collision group of the table.
pub const TABLE_GROUP: Group = Group::GROUP_2;
/// Collision group of the object's body.
pub const OBJECT_GROUP: Group = Group::GROUP_3;
/// Group of the object's exact mesh: seen by camera rays only, never by contacts.
pub const RAY_GROUP: Group = Group::GROUP_4;
