//! The active-touch baseline (the classic shape-exploration strategy): every query a pinch
//! that touches where the shape model's surface is least known, the most uncertain surface
//! point of the latest `gpis/model` snapshot, scored like every other method's attempts. It
//! explores the shape and ignores grasp quality, so it shows what BO's grasp search adds over
//! touching for the shape's sake.

use shared_types::GpisModel;

use crate::pinch::PinchSampler;
use crate::search::Optimizer;

/// Pinches towards the most uncertain surface point.
#[derive(Debug, Clone)]
pub struct ActiveTouch {
    pinches: PinchSampler,
    aim: Option<[f64; 3]>,
}

impl ActiveTouch {
    /// Active touch with `pinches` (before any model: random pinches).
    pub fn new(pinches: PinchSampler) -> Self {
        Self { pinches, aim: None }
    }

    /// Takes the latest model's most uncertain surface point as the next aim (none when the
    /// snapshot has no uncertain point).
    pub fn observe(&mut self, model: &GpisModel) {
        let n = (model.uncertain_count as usize).min(model.uncertain.len());
        self.aim = model.uncertain[..n].first().map(|u| [u[0], u[1], u[2]]);
    }

    /// The point the next ask aims at.
    pub fn aim(&self) -> Option<[f64; 3]> {
        self.aim
    }
}

impl Optimizer for ActiveTouch {
    fn ask(&mut self) -> Vec<f64> {
        match self.aim {
            Some(aim) => self.pinches.ask_towards(aim),
            None => self.pinches.ask(),
        }
    }

    fn tell(&mut self, x: &[f64], y: f64) {
        self.pinches.tell(x, y);
    }

    fn best(&self) -> Option<(&[f64], f64)> {
        self.pinches.best()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pinch::Spread;
    use crate::query::{FINGER1, THUMB};
    use crate::trial::grasp_domain;
    use glance_kinematics::HandModel;

    /// The near half of a 5 cm ball at 10 cm height, seen from +x.
    fn cloud() -> Vec<[f64; 3]> {
        (0..400)
            .map(|i| {
                let a = (i % 20) as f64 / 19.0 * std::f64::consts::PI - std::f64::consts::FRAC_PI_2;
                let e = (i / 20) as f64 / 19.0 * std::f64::consts::PI - std::f64::consts::FRAC_PI_2;
                [
                    0.05 * e.cos() * a.cos(),
                    0.05 * e.cos() * a.sin(),
                    0.1 + 0.05 * e.sin(),
                ]
            })
            .collect()
    }

    #[test]
    fn it_aims_a_finger_at_the_least_known_point() {
        let camera = cloud();
        let hand = HandModel::sdh2().unwrap();
        let domain = grasp_domain(&camera, &hand).unwrap();
        let pinches =
            PinchSampler::new(domain, camera, [0.0, 0.0, 0.1], hand, Spread::ANTIPODAL, 4).unwrap();
        let mut touch = ActiveTouch::new(pinches);
        let mut model: Box<GpisModel> = bytemuck::zeroed_box();
        touch.observe(&model);
        assert_eq!(touch.aim(), None, "no uncertain point: a random pinch");
        let x = touch.ask();
        touch.tell(&x, 0.0);
        // The far side, where the camera saw nothing.
        let far = [-0.05, 0.0, 0.1];
        model.uncertain_count = 2;
        model.uncertain[0] = [far[0], far[1], far[2], 0.3];
        model.uncertain[1] = [0.0, 0.05, 0.1, 0.2];
        touch.observe(&model);
        assert_eq!(touch.aim(), Some(far));
        let x = touch.ask();
        let finger1 = &x[FINGER1];
        let thumb = &x[THUMB];
        // Finger 1 goes to the far side (inset by at most 2 cm, spread by 1 cm), the thumb to
        // the seen point across from it.
        assert!(finger1[0] < -0.015, "finger 1 at {finger1:?}");
        assert!(thumb[0] > 0.015, "thumb at {thumb:?}");
    }
}
