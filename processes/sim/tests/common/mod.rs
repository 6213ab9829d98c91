//! Grasps shared by the simulator tests.

#![allow(dead_code)]

use glance_kinematics::{HandModel, JointAngles};
use glance_sim::{ObjectModel, ReflexAnswer, SimConfig, SimWorld};
use glance_tactile::{Extractor, TactileConfig};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use shared_types::{FINGERS, TactileFrame};

pub fn world(object: &str, seed: u64) -> SimWorld {
    let hand = HandModel::sdh2().unwrap();
    SimWorld::new(
        SimConfig::default(),
        hand,
        ObjectModel::builtin(object).unwrap(),
        seed,
    )
    .unwrap()
}

/// The wood block as the generated 104 x 104 x 206 mm box of its mass: the built-in one is a
/// scan, not square to the axes, and these tests check contacts against exact faces.
pub fn block_world(seed: u64) -> SimWorld {
    let half = 0.052;
    let block = glance_sim::Mesh::cuboid(
        rapier3d::math::Vector::new(-half, -half, 0.0),
        rapier3d::math::Vector::new(half, half, 0.206),
    );
    SimWorld::new(
        SimConfig::default(),
        HandModel::sdh2().unwrap(),
        ObjectModel::convex("box", block, 0.729),
        seed,
    )
    .unwrap()
}

/// Palm above the object at `height`, facing down.
pub fn top_down(height: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(0.0, 0.0, height),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
    )
}

/// Distal links parallel to the palm normal, offset from each finger base.
pub fn parallel(knuckle: f64, offsets: [f64; FINGERS]) -> JointAngles {
    glance_sim::parallel_grasp(knuckle, offsets, 0.0865)
}

/// Chips can from the side: the palm faces -x at mid height, the fingers wrap the can in a
/// horizontal plane (palm x is world z), fingers 1 and 3 turned towards the thumb; each distal
/// link runs along x, its axis 14 mm outside the 37.5 mm can (plus 3 mm of squeeze), so the
/// pads meet the can halfway along the distal links.
pub fn can_grasp() -> (Isometry3<f64>, JointAngles) {
    let rotation =
        UnitQuaternion::from_basis_unchecked(&[Vector3::z(), Vector3::y(), -Vector3::x()]);
    let wrist = Isometry3::from_parts(Translation3::new(0.1365, 0.0, 0.12), rotation);
    let thumb = 0.0381 - 0.0515 - 0.003;
    let fingers = 0.01905 - 0.0515 - 0.003;
    (wrist, parallel(0.0, [thumb, fingers, fingers]))
}

/// Wood block (104 mm): thumb on one face, fingers 1 and 3 on the opposite face.
pub fn block_grasp() -> (Isometry3<f64>, JointAngles) {
    let thumb = 0.0381 - 0.066 - 0.003;
    let fingers = 0.01905 - 0.066 - 0.003;
    (top_down(0.31), parallel(0.0, [thumb, fingers, fingers]))
}

pub fn extractor() -> Extractor {
    Extractor::new(TactileConfig::default(), &HandModel::sdh2().unwrap())
}

pub fn close(
    world: &mut SimWorld,
    grasp: &(Isometry3<f64>, JointAngles),
) -> glance_sim::CloseOutcome {
    let ex = extractor();
    let mut frame: Box<TactileFrame> = bytemuck::zeroed_box();
    let mut reflex = answer_with(&ex);
    world
        .close_guarded(&grasp.0, &grasp.1, &mut frame, &mut reflex)
        .expect("the grasp is feasible")
}

/// A reflex that answers every frame at once with the extractor's contacts.
pub fn answer_with(ex: &Extractor) -> impl FnMut(&TactileFrame) -> Option<ReflexAnswer> + '_ {
    let mut seq = 0;
    move |f: &TactileFrame| {
        seq += 1;
        Some(ReflexAnswer {
            seq,
            contacts: ex.extract(f),
            missed: 0,
        })
    }
}
