//! What the physics actually does at each finger: the contact forces the solver applied, how
//! far the object slides over the pad, how deep the shapes overlap. Read from the narrow phase
//! after a step, so a hold that fails can say whether the force was missing or the contact
//! slipped.

use glance_kinematics::Finger;
use nalgebra::{Isometry3, Point3, Vector3};
use rapier3d::prelude::*;
use rapier3d::utils::OrthonormalBasis;
use shared_types::{FINGERS, FingerLoad, HoldLoads};

use super::SimWorld;
use crate::convert::{to_isometry, to_point};

/// One finger's contacts with the object after one step, summed over its two links.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepLoad {
    /// Contact points with a positive normal impulse.
    pub points: usize,
    /// Normal force the finger applies, newtons.
    pub normal: f64,
    /// Friction force over the pad (magnitude of the summed tangential forces), newtons.
    pub tangential: f64,
    /// The object's pose and the pose of the finger's link that carries most of the force
    /// (its collider), world frame: where the object sits on the pad (none without contact).
    pub poses: Option<StepPoses>,
    /// Deepest overlap of finger and object, metres.
    pub penetration: f64,
    /// Force-weighted contact point, world frame (the origin when there is no contact).
    pub point: Point3<f64>,
    /// Force-weighted contact normal into the object, world frame (zero without contact).
    pub normal_dir: Vector3<f64>,
    /// The torques about the finger's proximal and distal joints that its contact forces
    /// need (J^T f, magnitudes), N m: what its motors hold against (zero for a pad's load).
    pub torques: [f64; 2],
}

/// The object's pose against a finger link's after a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepPoses {
    /// The object body's pose.
    pub object: Isometry3<f64>,
    /// The loaded link's collider.
    pub link: ColliderHandle,
    /// That link body's pose.
    pub link_pose: Isometry3<f64>,
}

impl StepLoad {
    /// Whether the finger pushes on the object at all.
    pub fn touches(&self) -> bool {
        self.points > 0 && self.normal > 0.0
    }
}

/// Whether a manifold point of two colliders at `pose1` and `pose2` is a touch: at most
/// `eps` apart, and close on both shapes (which drops manifolds left over from before a
/// teleport of the hand, whose two sides no longer meet).
fn touching(
    point: &TrackedContact<ContactData>,
    pose1: &rapier3d::math::Pose,
    pose2: &rapier3d::math::Pose,
    eps: f32,
) -> bool {
    let gap = pose1
        .transform_point(point.local_p1)
        .distance(pose2.transform_point(point.local_p2));
    point.dist <= eps && gap <= eps + point.dist.abs()
}

/// The points of `manifold` (of two colliders at `pose1` and `pose2`) that the solver acted
/// on in the last step and that touch ([`touching`]): the forces that act. A manifold point
/// the solver left out keeps the impulse of the last step that solved it: on a wood block
/// held still, one such point read 38.03 N for hundreds of steps, with the pad's motors cut
/// to 0.1 N m and nothing opposite it, where the pad's solved points carried 9 N.
pub(super) fn acting_points<'a>(
    manifold: &'a ContactManifold,
    pose1: &'a rapier3d::math::Pose,
    pose2: &'a rapier3d::math::Pose,
    eps: f32,
) -> impl Iterator<Item = &'a TrackedContact<ContactData>> + 'a {
    let solved: Vec<usize> = manifold
        .data
        .solver_contacts
        .iter()
        .map(|c| c.contact_indices()[0] as usize)
        .collect();
    manifold
        .points
        .iter()
        .enumerate()
        .filter(move |(i, p)| solved.contains(i) && touching(p, pose1, pose2, eps))
        .map(|(_, p)| p)
}

impl SimWorld {
    /// The load of each finger on the object after the last step.
    pub fn finger_loads(&self) -> [StepLoad; FINGERS] {
        Finger::ALL.map(|f| {
            let f_index = f as usize;
            let colliders = [
                self.hand.link_colliders[2 * f_index],
                self.hand.link_colliders[2 * f_index + 1],
            ];
            self.link_load(&colliders, &self.hand.flexion_axes(&self.physics, f))
        })
    }

    /// The load of each pad (link) on the object after the last step.
    pub(super) fn pad_loads(&self) -> [StepLoad; 6] {
        std::array::from_fn(|pad| self.link_load(&[self.hand.link_colliders[pad]], &[]))
    }

    /// The load of `links` (a chain's links, base first) on the object; `joints[j]` (a point
    /// on its axis and the axis) carries link j and every link after it, and gets the torque
    /// their contact forces need.
    pub(super) fn link_load(
        &self,
        links: &[ColliderHandle],
        joints: &[(Point3<f64>, Vector3<f64>)],
    ) -> StepLoad {
        let dt = f64::from(self.physics.integration_parameters.dt);
        let eps = self.config.physics.touch_distance;
        let mut load = StepLoad::default();
        let mut tangential = Vector3::zeros();
        let mut weighted_point = Vector3::zeros();
        let object = &self.physics.bodies[self.object_body];
        let mut heaviest: Option<(f64, ColliderHandle, Isometry3<f64>)> = None;
        let mut torques = [0.0f64; 2];
        for (link_index, &link) in links.iter().enumerate() {
            let Some(pair) = self
                .physics
                .narrow_phase
                .contact_pair(self.object_collider, link)
            else {
                continue;
            };
            let object_first = pair.collider1 == self.object_collider;
            let link_collider = &self.physics.colliders[link];
            let Some(link_body) = link_collider.parent().map(|h| &self.physics.bodies[h]) else {
                continue;
            };
            let before = load.normal;
            for manifold in pair.manifolds() {
                // Manifold normals point from collider 1 into collider 2; the load's normal
                // points from the finger into the object.
                let n = manifold.data.normal;
                let into_object = if object_first { -n } else { n };
                let into_object = Vector3::new(
                    f64::from(into_object.x),
                    f64::from(into_object.y),
                    f64::from(into_object.z),
                );
                let dir1 = -n;
                let tangent1 = dir1.orthonormal_vector();
                let basis = [tangent1, dir1.cross(tangent1)];
                let first_pose = self.physics.colliders[pair.collider1].position();
                let second_pose = self.physics.colliders[pair.collider2].position();
                for point in acting_points(manifold, first_pose, second_pose, eps) {
                    load.penetration = load.penetration.max(f64::from(-point.dist));
                    let impulse = f64::from(point.data.impulse);
                    if impulse <= 0.0 {
                        continue;
                    }
                    let force = impulse / dt;
                    let world = first_pose.transform_point(point.local_p1);
                    // The solver's friction basis (rapier's generic contact constraint).
                    let t = point.data.tangent_impulse;
                    let t = basis[0] * t.x + basis[1] * t.y;
                    let t = Vector3::new(f64::from(t.x), f64::from(t.y), f64::from(t.z)) / dt;
                    tangential += t;
                    // The solver pushes collider 1 along dir1 = -n with the normal impulse,
                    // and along its tangents with the friction impulse; collider 2 the
                    // other way. The finger's share, as the force the object puts on it.
                    let on_first =
                        t - Vector3::new(f64::from(n.x), f64::from(n.y), f64::from(n.z)) * force;
                    let on_finger = if object_first { -on_first } else { on_first };
                    let at = to_point(world);
                    for (torque, (origin, axis)) in
                        torques.iter_mut().zip(joints).take(link_index + 1)
                    {
                        *torque += axis.dot(&(at - origin).cross(&on_finger));
                    }
                    load.points += 1;
                    load.normal += force;
                    weighted_point += at.coords * force;
                    load.normal_dir += into_object * force;
                }
            }
            let carried = load.normal - before;
            if carried > 0.0 && heaviest.is_none_or(|(most, _, _)| carried > most) {
                heaviest = Some((carried, link, to_isometry(link_body.position())));
            }
        }
        load.tangential = tangential.norm();
        load.torques = torques.map(f64::abs);
        if let Some((_, link, link_pose)) = heaviest {
            load.poses = Some(StepPoses {
                object: to_isometry(object.position()),
                link,
                link_pose,
            });
        }
        if load.normal > 0.0 {
            load.point = Point3::from(weighted_point / load.normal);
            load.normal_dir = load.normal_dir.normalize();
        }
        load
    }
}

/// Accumulates the steps of a squeeze, lift or shake into its [`HoldLoads`].
#[derive(Debug, Clone, Default)]
pub struct LoadMeter {
    steps: u32,
    touched: [u32; FINGERS],
    sums: [FingerLoad; FINGERS],
    /// Per finger, since its contact began: the object's point under the pad then, in the
    /// object's frame and in the link's.
    under_pad: [Option<UnderPad>; FINGERS],
    /// Per finger, the last [`PEAK_WINDOW`] steps' normal force and joint torques (zero where
    /// it did not touch), oldest first.
    recent: [std::collections::VecDeque<[f64; 3]>; FINGERS],
}

/// Steps a peak force or torque is averaged over: 10 ms at the 1 kHz step, the bandwidth of
/// a joint's current reading. A single step's impulse, where a falling object strikes a
/// pad, is a collision's, not a force a joint holds.
pub const PEAK_WINDOW: usize = 10;

/// Where a contact began: which link, and the object's point under it then, in the object's
/// frame and in the link's.
#[derive(Debug, Clone, Copy)]
struct UnderPad {
    link: ColliderHandle,
    on_object: Point3<f64>,
    on_link: Point3<f64>,
}

impl LoadMeter {
    /// A meter before its first step.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds one step's loads. The slip is measured from poses, not from the bodies'
    /// velocities: how far the object's point that was under the pad when the contact began
    /// has moved over the pad since (the largest such distance of the step), so a contact the
    /// solver holds still reads 0 and a slide reads its length.
    pub fn add(&mut self, loads: &[StepLoad; FINGERS]) {
        self.steps += 1;
        for ((((load, sum), touched), under), recent) in loads
            .iter()
            .zip(&mut self.sums)
            .zip(&mut self.touched)
            .zip(&mut self.under_pad)
            .zip(&mut self.recent)
        {
            sum.penetration = sum.penetration.max(load.penetration);
            let sample = if load.touches() {
                [load.normal, load.torques[0], load.torques[1]]
            } else {
                [0.0; 3]
            };
            recent.push_back(sample);
            if recent.len() > PEAK_WINDOW {
                recent.pop_front();
            }
            if recent.len() == PEAK_WINDOW {
                let mean = |k: usize| recent.iter().map(|s| s[k]).sum::<f64>() / PEAK_WINDOW as f64;
                sum.peak_normal_force = sum.peak_normal_force.max(mean(0));
                for (k, peak) in sum.joint_torques.iter_mut().enumerate() {
                    *peak = peak.max(mean(k + 1));
                }
            }
            let (true, Some(poses)) = (load.touches(), load.poses) else {
                *under = None;
                continue;
            };
            match under {
                Some(start) if start.link == poses.link => {
                    let now = poses.link_pose.inverse() * (poses.object * start.on_object);
                    sum.slip_distance = sum.slip_distance.max((now - start.on_link).norm());
                }
                _ => {
                    *under = Some(UnderPad {
                        link: poses.link,
                        on_object: poses.object.inverse() * load.point,
                        on_link: poses.link_pose.inverse() * load.point,
                    });
                }
            }
            *touched += 1;
            sum.normal_force += load.normal;
            sum.tangential_force += load.tangential;
            for k in 0..3 {
                sum.point[k] += load.point[k];
                // Out of the object, like every normal the pipeline passes on.
                sum.normal[k] -= load.normal_dir[k];
            }
        }
    }

    /// The step's loads with `friction` and the object's `weight` (newtons).
    pub fn finish(&self, friction: f64, weight: f64) -> HoldLoads {
        let mut fingers = [FingerLoad::default(); FINGERS];
        for ((out, sum), &touched) in fingers.iter_mut().zip(&self.sums).zip(&self.touched) {
            out.slip_distance = sum.slip_distance;
            out.penetration = sum.penetration;
            out.peak_normal_force = sum.peak_normal_force;
            out.joint_torques = sum.joint_torques;
            if touched == 0 {
                continue;
            }
            let n = f64::from(touched);
            out.contact_time = n / f64::from(self.steps.max(1));
            out.normal_force = sum.normal_force / n;
            out.tangential_force = sum.tangential_force / n;
            out.point = sum.point.map(|v| v / n);
            let normal = Vector3::from(sum.normal);
            if normal.norm() > 0.0 {
                out.normal = normal.normalize().into();
            }
        }
        HoldLoads {
            friction_capacity: friction * fingers.iter().map(|f| f.normal_force).sum::<f64>(),
            weight,
            friction,
            fingers,
            ..HoldLoads::default()
        }
    }
}
