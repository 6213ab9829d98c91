//! How the wrist gets where a command wants it: the floating hand is set there, the arm drives
//! there. The arm's approach solves the grasp pose and a stand-off behind it along the palm's
//! normal (each from the ready configuration, see glance_kinematics::arm::ik), refuses them
//! when a link of the arm or the hand would be inside the table or the object, and drives the
//! last stretch with the physics running; the free-space motion from the ready configuration
//! to the stand-off is taken as planned around the scene, and is not simulated; lift and shake are palm paths the arm
//! follows through per-step inverse kinematics, its servos tracking the joint targets within
//! their speed and torque limits.

use glance_kinematics::{ArmAngles, JointAngles};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d::math::Vector;

use glance_runtime::refusal_log::Cause;

use super::contacts::LoadMeter;
use super::{Infeasible, SimWorld, park_pose, ready};

fn refused(cause: Cause, what: &str, e: impl std::fmt::Display) -> Infeasible {
    Infeasible {
        cause,
        reason: format!("the arm cannot take the wrist {what}: {e}"),
    }
}

fn to_nalgebra(v: Vector) -> Vector3<f64> {
    Vector3::new(f64::from(v.x), f64::from(v.y), f64::from(v.z))
}

impl SimWorld {
    /// Brings the palm to `wrist` with the fingers at `q` (checked feasible for the hand).
    pub(super) fn bring(
        &mut self,
        wrist: &Isometry3<f64>,
        q: &JointAngles,
    ) -> Result<(), Infeasible> {
        if self.arm.is_none() {
            self.hand.teleport(&mut self.physics, wrist, q);
            return Ok(());
        }
        self.approach(wrist, q)
    }

    /// Puts the hand where it waits: far above the table, or on the arm in its ready
    /// configuration; fingers open.
    pub(super) fn rest(&mut self) {
        let open = [0.0; 7];
        match &self.arm {
            None => self.hand.teleport(&mut self.physics, &park_pose(), &open),
            Some(arm) => {
                let q = ready(&self.config);
                arm.teleport(&mut self.physics, &q);
                let palm = arm.model.palm(&q);
                self.hand.teleport(&mut self.physics, &palm, &open);
            }
        }
    }

    fn approach(&mut self, wrist: &Isometry3<f64>, q: &JointAngles) -> Result<(), Infeasible> {
        let arm = self.arm.as_ref().expect("an approach is the arm's");
        let config = *arm.config();
        let home = ready(&self.config);
        let goal = arm
            .solve(wrist, &home)
            .map_err(|e| refused(Cause::ArmReach, "to the grasp", e))?;
        let standoff = wrist * Translation3::new(0.0, 0.0, -config.approach_distance);
        let start = arm
            .solve(&standoff, &goal)
            .map_err(|e| refused(Cause::ArmReach, "to the approach's start", e))?;
        self.check_arm(&goal, "at the grasp")?;
        self.check_arm(&start, "at the approach's start")?;
        self.check_feasible(&standoff, q).map_err(|e| Infeasible {
            reason: format!("at the approach's start: {}", e.reason),
            ..e
        })?;
        let palm = arm.model.palm(&start);
        arm.teleport(&mut self.physics, &start);
        self.hand.teleport(&mut self.physics, &palm, q);
        let dt = f64::from(self.config.physics.dt);
        let steps = (config.approach_distance / config.approach_speed / dt).ceil() as u32;
        let mut last = start;
        for k in 1..=steps {
            if self.stopping() {
                break;
            }
            let s = f64::from(k) / f64::from(steps);
            let along = Translation3::from(
                standoff
                    .translation
                    .vector
                    .lerp(&wrist.translation.vector, s),
            );
            self.follow(
                &Isometry3::from_parts(along, wrist.rotation),
                &mut last,
                &goal,
            )?;
            self.step();
        }
        self.path_home = Some(goal);
        self.hold_arm(&last);
        Ok(())
    }

    /// Sets the arm's servos one step along towards the palm pose `target`, from the last
    /// targets `last` (updated), and notes how far the palm is from it.
    fn follow(
        &mut self,
        target: &Isometry3<f64>,
        last: &mut ArmAngles,
        reference: &ArmAngles,
    ) -> Result<(), Infeasible> {
        let arm = self.arm.as_ref().expect("following is the arm's");
        let dt = f64::from(self.config.physics.dt);
        let goal = arm
            .track(target, last, reference)
            .map_err(|e| refused(Cause::ArmPath, "along its path", e))?;
        let (q, v) = arm.step_towards(last, &goal, dt);
        arm.set_targets(&mut self.physics, &q, &v);
        *last = q;
        let off =
            (arm.palm_pose(&self.physics).translation.vector - target.translation.vector).norm();
        self.tracking = self.tracking.max(off);
        Ok(())
    }

    fn hold_arm(&mut self, at: &ArmAngles) {
        if let Some(arm) = &self.arm {
            arm.set_targets(&mut self.physics, at, &[0.0; 7]);
        }
    }

    /// Moves the wrist for `seconds` with the velocities `motion(t)` gives (linear, angular,
    /// world frame): the floating wrist moves so exactly, the arm follows the path they draw.
    /// Returns why the arm stopped short of the path's end, if it did.
    pub(super) fn drive_wrist(
        &mut self,
        seconds: f32,
        meter: &mut LoadMeter,
        motion: impl Fn(f32) -> (Vector, Vector),
    ) -> Option<String> {
        let dt = self.config.physics.dt;
        let steps = (seconds / dt).round() as u32;
        let mut path = self.hand.palm_pose(&self.physics);
        let mut last = self.arm.as_ref().map(|a| a.joint_angles(&self.physics));
        if let (Some(arm), Some(q)) = (&self.arm, &mut last) {
            // Start from the targets the servos hold, not from where they sag to.
            *q = arm.targets(&self.physics);
            path = arm.model.palm(q);
        }
        let reference = self.path_home.or(last).unwrap_or_default();
        let mut cut_short = None;
        for k in 0..steps {
            if self.stopping() {
                break;
            }
            let (linvel, angvel) = motion(k as f32 * dt);
            match &mut last {
                None => {
                    let wrist = &mut self.physics.bodies[self.hand.wrist];
                    wrist.set_linvel(linvel, true);
                    wrist.set_angvel(angvel, true);
                }
                Some(q) => {
                    let h = f64::from(dt);
                    let turn = UnitQuaternion::from_scaled_axis(to_nalgebra(angvel) * h);
                    path = Isometry3::from_parts(
                        Translation3::from(path.translation.vector + to_nalgebra(linvel) * h),
                        turn * path.rotation,
                    );
                    let mut at = *q;
                    if let Err(e) = self.follow(&path, &mut at, &reference) {
                        // The path leaves what the arm can do: it stops where it got to.
                        cut_short = Some(e.reason);
                        break;
                    }
                    *q = at;
                }
            }
            self.step();
            meter.add(&self.finger_loads());
        }
        match last {
            None => {
                let wrist = &mut self.physics.bodies[self.hand.wrist];
                wrist.set_linvel(Vector::ZERO, true);
                wrist.set_angvel(Vector::ZERO, true);
            }
            Some(q) => self.hold_arm(&q),
        }
        cut_short
    }

    /// The farthest the palm strayed from its planned path since the last call, metres (0
    /// for the floating hand), and starts a new count.
    pub fn take_tracking(&mut self) -> f64 {
        std::mem::take(&mut self.tracking)
    }
}
