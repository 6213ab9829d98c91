//! Taxel readings from the contact manifolds: every touching point on a link's pad adds its
//! normal force, spread over the neighbouring taxels by a Gaussian footprint, as 12-bit
//! counts with the pad calibration of [`glance_kinematics::pad`], plus reading noise.

use glance_kinematics::pad::{LINK_RADIUS, TAXEL_FULL_SCALE_N, surface_coords, taxel_coords};
use glance_kinematics::pose::from_isometry;
use nalgebra::Isometry3;
use rand_distr::{Distribution, Normal};
use shared_types::{PAD_COLS, TAXEL_MAX, TactileFrame, TactilePad};

use super::SimWorld;
use super::contacts::acting_points;
use crate::convert::to_point;

/// Samples along a line contact.
const LINE_SAMPLES: usize = 16;

/// A touching point on a pad: where (pad frame surface coordinates) and how hard (newtons).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PadContact {
    /// Surface coordinate along the pad, metres.
    pub s: f64,
    /// Surface coordinate across the pad, metres.
    pub t: f64,
    /// Force, newtons.
    pub force_n: f64,
}

impl SimWorld {
    /// The touching manifold points on pad `pad`'s link, in its surface coordinates; points
    /// off the pad (link ends, back of the finger) are not sensed.
    pub fn pad_contacts(&self, pad: usize, pose: &Isometry3<f64>) -> Vec<PadContact> {
        let collider = self.hand.link_colliders[pad];
        let dt = f64::from(self.physics.integration_parameters.dt);
        let eps = self.config.physics.touch_distance;
        let rows = TactilePad::standard(pad).rows;
        let half_t = rows as f64 * glance_kinematics::pad::TAXEL_PITCH / 2.0;
        let half_s = PAD_COLS as f64 * glance_kinematics::pad::TAXEL_PITCH / 2.0;
        let link_pose = *self.physics.colliders[collider].position();
        let inverse = pose.inverse();
        let mut out = Vec::new();
        let mut on_pad = |p: rapier3d::math::Vector, force_n: f64| {
            let (s, t, r) = surface_coords(&(inverse * to_point(p)));
            let on_side = (r - LINK_RADIUS).abs() < 0.002;
            if on_side && s.abs() <= half_s && t.abs() <= half_t {
                out.push(PadContact { s, t, force_n });
            }
        };
        for pair in self.physics.contact_pairs_with(collider) {
            let first = pair.collider1 == collider;
            let other = if first {
                pair.collider2
            } else {
                pair.collider1
            };
            let other_pose = *self.physics.colliders[other].position();
            let (pose1, pose2) = if first {
                (link_pose, other_pose)
            } else {
                (other_pose, link_pose)
            };
            for manifold in pair.manifolds() {
                let acting: Vec<_> = acting_points(manifold, &pose1, &pose2, eps).collect();
                let touching: Vec<_> = acting
                    .iter()
                    .map(|p| link_pose.transform_point(if first { p.local_p1 } else { p.local_p2 }))
                    .collect();
                let force: f64 = acting
                    .iter()
                    .map(|p| f64::from(p.data.impulse.max(0.0)) / dt)
                    .sum();
                if touching.is_empty() || force <= 0.0 {
                    continue;
                }
                // A line contact (a link's side on a face) reaches the solver as its end
                // points, which carry the force in whatever split the solver found; the pad
                // feels an even pressure along the line, so spread the force along it.
                let (mut a, mut b) = (touching[0], touching[0]);
                for &p in &touching {
                    for &q in &touching {
                        if p.distance(q) > a.distance(b) {
                            (a, b) = (p, q);
                        }
                    }
                }
                let samples = if a.distance(b) > 1e-3 {
                    LINE_SAMPLES
                } else {
                    1
                };
                for k in 0..samples {
                    let u = (k as f32 + 0.5) / samples as f32;
                    on_pad(a.lerp(b, u), force / samples as f64);
                }
            }
        }
        out
    }

    /// Fills `frame`'s six pads (poses and taxels) from the current contacts.
    pub fn fill_tactile_frame(&mut self, frame: &mut TactileFrame) {
        let poses = self.hand.pad_poses(&self.physics);
        let footprint = self.config.taxels.footprint;
        let noise = Normal::new(0.0, self.config.taxels.noise_sd).expect("checked config");
        let per_newton = f64::from(TAXEL_MAX) / TAXEL_FULL_SCALE_N;
        for (i, pose) in poses.iter().enumerate() {
            let contacts = self.pad_contacts(i, pose);
            let pad: &mut TactilePad = &mut frame.pads[i];
            *pad = TactilePad::standard(i);
            pad.pose = from_isometry(pose);
            let (rows, cols) = (pad.rows as usize, pad.cols as usize);
            let mut counts = vec![0.0; rows * cols];
            for c in &contacts {
                let (row, col) = taxel_coords(rows, cols, c.s, c.t);
                let weight = |r: usize, k: usize| {
                    let d2 = (r as f64 - row).powi(2) + (k as f64 - col).powi(2);
                    (-d2 / (2.0 * footprint * footprint)).exp()
                };
                let total: f64 = (0..rows * cols).map(|j| weight(j / cols, j % cols)).sum();
                for (j, value) in counts.iter_mut().enumerate() {
                    *value += c.force_n * per_newton * weight(j / cols, j % cols) / total;
                }
            }
            for (taxel, value) in pad.taxels.iter_mut().zip(&counts) {
                let noisy = value + noise.sample(&mut self.rng);
                *taxel = noisy.round().clamp(0.0, f64::from(TAXEL_MAX)) as u16;
            }
        }
    }
}
