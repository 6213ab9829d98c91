//! Per pad: total force and pressure-weighted centroid of the taxels above the noise floor.
//! Per finger: the stronger pad decides; the contact point is its centroid mapped onto the pad
//! surface, the normal is the pad's surface normal there (turned to point out of the object),
//! the force is the sum over both pads.

use glance_kinematics::pad::{TAXEL_FULL_SCALE_N, surface_point, taxel_centre};
use glance_kinematics::pose::to_isometry;
use glance_kinematics::{Finger, HandModel};
use nalgebra::Point3;
use shared_types::{FINGERS, FingerContact, TAXEL_MAX, TactileFrame, TactilePad};

use crate::config::TactileConfig;

/// What one pad reads: force in newtons and the centroid in surface coordinates `(s, t)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PadReading {
    /// Summed pad force, newtons.
    pub force_n: f64,
    /// Force-weighted centroid in the pad's surface coordinates `(s, t)`.
    pub centroid: (f64, f64),
}

/// Turns taxel frames into contacts with the SDH2 pad geometry.
#[derive(Debug, Clone)]
pub struct Extractor {
    config: TactileConfig,
    tips: [Point3<f64>; FINGERS],
}

impl Extractor {
    /// An extractor of `hand`'s pads with `config`'s thresholds.
    pub fn new(config: TactileConfig, hand: &HandModel) -> Self {
        Self {
            config,
            tips: Finger::ALL.map(|f| hand.fingertip_in_distal_pad(f)),
        }
    }

    /// The force and centroid of one pad, `None` when no taxel is above the noise floor.
    pub fn read_pad(&self, pad: &TactilePad) -> Option<PadReading> {
        let (rows, cols) = (pad.rows as usize, pad.cols as usize);
        let per_count = TAXEL_FULL_SCALE_N / f64::from(TAXEL_MAX);
        let (mut total, mut s, mut t) = (0.0, 0.0, 0.0);
        for (i, &v) in pad.used().iter().enumerate() {
            if v <= self.config.noise_floor {
                continue;
            }
            let force = f64::from(v) * per_count;
            let (sc, tc) = taxel_centre(rows, cols, i / cols, i % cols);
            total += force;
            s += force * sc;
            t += force * tc;
        }
        (total > 0.0).then(|| PadReading {
            force_n: total,
            centroid: (s / total, t / total),
        })
    }

    /// One contact per finger (thumb, finger 1, finger 3) from a validated frame.
    pub fn extract(&self, frame: &TactileFrame) -> [FingerContact; FINGERS] {
        let mut out = [FingerContact::default(); FINGERS];
        for (f, contact) in out.iter_mut().enumerate() {
            let (proximal, distal) = (&frame.pads[2 * f], &frame.pads[2 * f + 1]);
            contact.fingertip = (to_isometry(&distal.pose) * self.tips[f]).coords.into();
            let readings = [self.read_pad(proximal), self.read_pad(distal)];
            let force: f64 = readings.iter().flatten().map(|r| r.force_n).sum();
            let strongest = readings
                .iter()
                .zip([proximal, distal])
                .filter_map(|(r, pad)| r.map(|r| (r, pad)))
                .max_by(|a, b| a.0.force_n.total_cmp(&b.0.force_n));
            let Some((reading, pad)) = strongest else {
                continue;
            };
            if reading.force_n < self.config.contact_force_n {
                continue;
            }
            let pose = to_isometry(&pad.pose);
            let (point, outward) = surface_point(reading.centroid.0, reading.centroid.1);
            contact.valid = 1;
            contact.point = (pose * point).coords.into();
            contact.normal = (-(pose.rotation * outward.into_inner())).into();
            contact.force = force;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glance_kinematics::pad::taxel_coords;
    use glance_kinematics::pose::from_isometry;
    use nalgebra::{Isometry3, Vector3};

    fn frame_with_pads(hand: &HandModel, q: &[f64; 7]) -> Box<TactileFrame> {
        let mut frame: Box<TactileFrame> = bytemuck::zeroed_box();
        frame.set_standard_pads();
        for (pad, pose) in frame.pads.iter_mut().zip(hand.pad_poses(q)) {
            pad.pose = from_isometry(&pose);
        }
        frame
    }

    #[test]
    fn an_empty_frame_has_no_contacts_but_fingertips() {
        let hand = HandModel::sdh2().unwrap();
        let q = [0.3, 0.2, 0.4, 0.1, 0.5, 0.0, 0.2];
        let frame = frame_with_pads(&hand, &q);
        let out = Extractor::new(TactileConfig::default(), &hand).extract(&frame);
        for (c, tip) in out.iter().zip(hand.fingertips(&q)) {
            assert_eq!(c.valid, 0);
            assert!((Point3::from(c.fingertip) - tip).norm() < 1e-9);
        }
    }

    #[test]
    fn a_pressed_taxel_block_gives_its_centre_and_the_pad_normal() {
        let hand = HandModel::sdh2().unwrap();
        let q = [0.0; 7];
        let mut frame = frame_with_pads(&hand, &q);
        // Finger 1's distal pad (index 3): a symmetric 2x2 block around rows 4-5, cols 1-2.
        let pad = &mut frame.pads[3];
        for (r, c) in [(4, 1), (4, 2), (5, 1), (5, 2)] {
            pad.taxels[r * 6 + c] = 1000;
        }
        frame.pads[2].taxels[0] = 10; // below the noise floor
        let out = Extractor::new(TactileConfig::default(), &hand).extract(&frame);
        let c = out[1];
        assert_eq!((out[0].valid, c.valid, out[2].valid), (0, 1, 0));
        let pose: Isometry3<f64> = to_isometry(&frame.pads[3].pose);
        let local = pose.inverse() * Point3::from(c.point);
        let (s, t, _) = glance_kinematics::pad::surface_coords(&local);
        let (row, col) = taxel_coords(13, 6, s, t);
        assert!(
            (row - 4.5).abs() < 1e-9 && (col - 1.5).abs() < 1e-9,
            "{row} {col}"
        );
        // The normal points out of the object, towards the finger: against the pad's z near
        // its middle, tilted by the arc angle of the off-centre column.
        let inward = pose.rotation * Vector3::z();
        let angle = Vector3::from(c.normal).angle(&-inward);
        let expected =
            (1.5 - 2.5) * glance_kinematics::pad::TAXEL_PITCH / glance_kinematics::pad::LINK_RADIUS;
        assert!(
            (angle - expected.abs()).abs() < 1e-9,
            "{angle} vs {expected}"
        );
        let force = 4000.0 * TAXEL_FULL_SCALE_N / 4095.0;
        assert!((c.force - force).abs() < 1e-9);
    }
}
