//! What the physics actually does at each finger: the contact forces the solver applied, how
//! far the object slides over the pad, how deep the shapes overlap. Read from the narrow phase
//! after a step, so a hold that fails can say whether the force was missing or the contact
//! slipped.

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

impl SimWorld {
    /// The load of each finger on the object after the last step.
    pub fn finger_loads(&self) -> [StepLoad; FINGERS] {
        std::array::from_fn(|f| {
            let colliders = [
                self.hand.link_colliders[2 * f],
                self.hand.link_colliders[2 * f + 1],
            ];
            self.link_load(&colliders)
        })
    }

    /// The load of each pad (link) on the object after the last step.
    pub(super) fn pad_loads(&self) -> [StepLoad; 6] {
        std::array::from_fn(|pad| self.link_load(&[self.hand.link_colliders[pad]]))
    }

    pub(super) fn link_load(&self, links: &[ColliderHandle]) -> StepLoad {
        let dt = f64::from(self.physics.integration_parameters.dt);
        let mut load = StepLoad::default();
        let mut tangential = Vector3::zeros();
        let mut weighted_point = Vector3::zeros();
        let object = &self.physics.bodies[self.object_body];
        let mut heaviest: Option<(f64, ColliderHandle, Isometry3<f64>)> = None;
        for &link in links {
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
                for point in &manifold.points {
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
                    tangential += Vector3::new(f64::from(t.x), f64::from(t.y), f64::from(t.z)) / dt;
                    load.points += 1;
                    load.normal += force;
                    weighted_point += to_point(world).coords * force;
                    load.normal_dir += into_object * force;
                }
            }
            let carried = load.normal - before;
            if carried > 0.0 && heaviest.is_none_or(|(most, _, _)| carried > most) {
                heaviest = Some((carried, link, to_isometry(link_body.position())));
            }
        }
        load.tangential = tangential.norm();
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
}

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
        for (((load, sum), touched), under) in loads
            .iter()
            .zip(&mut self.sums)
            .zip(&mut self.touched)
            .zip(&mut self.under_pad)
        {
            sum.penetration = sum.penetration.max(load.penetration);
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
            epsilon: 0.0,
        }
    }
}
