//! What the hand does with a command: the guarded close (the reflex loop, one tactile frame
//! and one contact set per step), squeezing, and the lift and shake tests.

use glance_kinematics::{Finger, JointAngles};
use nalgebra::Isometry3;
use rapier3d::math::Vector;
use shared_types::{FINGERS, FingerContact, HoldLoads, TactileFrame};

use glance_runtime::refusal_log::Cause;

use super::contacts::LoadMeter;
use super::{Infeasible, SimWorld};
use crate::convert::to_isometry;

/// How a guarded close went.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CloseOutcome {
    /// Steps (= tactile frames) the close took.
    pub steps: u32,
    /// Per finger, the step at which the tactile process first reported its contact.
    pub first_contact: [Option<u32>; FINGERS],
    /// Deadlines the reflex missed before its answers came (the frame was sent again).
    pub missed: u32,
    /// The contact set of the last frame and its sequence number (0: no frame).
    pub contacts: [FingerContact; FINGERS],
    /// See `contacts`.
    pub contacts_seq: u64,
    /// The reflex gave up because the process is stopping: the close did not finish.
    pub stopped: bool,
    /// Per finger, how its reflex met its contact.
    pub reactions: [Option<Reaction>; FINGERS],
}

/// How one finger's reflex met its contact: the frame whose contacts first showed the touch,
/// the step the finger stopped at, and how far its tip travelled in between. In lock-step the
/// two are the same step; in real time the contacts a step acts on are older.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reaction {
    /// The frame (= step) whose contacts showed the touch.
    pub touched: u32,
    /// The step at which the reflex stopped the finger.
    pub stopped: u32,
    /// The fingertip's travel from `touched` to `stopped`, metres.
    pub overshoot: f64,
}

/// Result of a lift or shake test.
#[derive(Debug, Clone, PartialEq)]
pub struct HoldOutcome {
    /// How far the object moved in the hand during the test, metres.
    pub displacement: f64,
    /// Whether the object was still held.
    pub held: bool,
    /// What the fingers did to the object during the test, with the palm's tracking error
    /// and whether the arm cut the path short.
    pub loads: HoldLoads,
    /// Why the arm stopped short of the test's path (a joint would pass its limit): the test
    /// was not done, and the object does not count as held.
    pub cut_short: Option<String>,
}

/// The reflex's answer to one frame: its contact set, the set's sequence number, and the
/// deadlines missed while waiting for it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReflexAnswer {
    /// The contact set's sequence number.
    pub seq: u64,
    /// Its contacts.
    pub contacts: [FingerContact; FINGERS],
    /// Deadlines missed waiting for it.
    pub missed: u32,
}

/// The reflex: the contacts of a frame, or `None` when the process is stopping. It waits as
/// long as the contacts take (a late answer is counted, never replaced by "no contact"), so a
/// close never depends on how fast the tactile process was.
pub trait Reflex {
    /// The contacts of `frame`, or none when the process is stopping.
    fn contacts(&mut self, frame: &TactileFrame) -> Option<ReflexAnswer>;
}

impl<F: FnMut(&TactileFrame) -> Option<ReflexAnswer>> Reflex for F {
    fn contacts(&mut self, frame: &TactileFrame) -> Option<ReflexAnswer> {
        self(frame)
    }
}

/// Joint targets that keep each distal link parallel to the palm normal, its axis `offsets[f]`
/// metres from finger f's base towards the closing side (negative: outwards): the simplest
/// pinch of a convex object, for scripted grasps and tests.
pub fn parallel_grasp(knuckle: f64, offsets: [f64; FINGERS], proximal_length: f64) -> JointAngles {
    let mut q = [0.0; 7];
    q[0] = knuckle;
    for f in Finger::ALL {
        let (p, d) = f.flexion_joints();
        let angle = (offsets[f as usize] / proximal_length)
            .clamp(-1.0, 1.0)
            .asin();
        q[p] = angle;
        q[d] = -angle;
    }
    q
}

/// Steps a finger may sit at the end of its closing path before it counts as done.
const SETTLE_STEPS: u32 = 50;

impl SimWorld {
    fn steps_for(&self, seconds: f32) -> u32 {
        (seconds / self.config.physics.dt).round() as u32
    }

    /// Moves the hand to `wrist` and joints `q`, the pose checked first (exploration holds
    /// the object): the floating hand is set there, the arm drives there (world::motion).
    pub fn place(&mut self, wrist: &Isometry3<f64>, q: &JointAngles) -> Result<(), Infeasible> {
        let q = self.hand.model.clamp(q);
        self.check_feasible(wrist, &q)?;
        self.set_object_held(true);
        self.bring(wrist, &q)
    }

    /// Takes the hand away from the object and puts the object back in place.
    pub fn park(&mut self) {
        self.set_object_held(true);
        self.rest();
    }

    /// The pre-shapes a close towards `targets` may start from, in order of preference (the
    /// knuckle always at its target): first each proximal joint opened by the configured angle
    /// with its distal joint turned back by as much, so the distal link keeps the planned
    /// orientation and its pad meets the surface as planned; then both joints opened by that
    /// angle, then by two, three and four times it, for targets where the turned-back distal
    /// link, or a finger opened less, would start inside the object (targets a pinch places
    /// inside the surface so the close meets it).
    pub fn preshapes(&self, targets: &JointAngles) -> [JointAngles; 5] {
        let a = self.config.closing.open_angle;
        let wider = |k: f64| (k * a, k * a);
        [(a, -a), wider(1.0), wider(2.0), wider(3.0), wider(4.0)].map(|(proximal, distal)| {
            let mut q = *targets;
            for f in Finger::ALL {
                let (p, d) = f.flexion_joints();
                q[p] -= proximal;
                q[d] -= distal;
            }
            self.hand.model.clamp(&q)
        })
    }

    /// The guarded close: from the first feasible pre-shape, each finger moves along the joint-space line
    /// through its targets (and past them by the overshoot) until the reflex reports its contact, then
    /// holds where it is. One physics step, one tactile frame, one reflex answer per step.
    pub fn close_guarded(
        &mut self,
        wrist: &Isometry3<f64>,
        targets: &JointAngles,
        frame: &mut TactileFrame,
        reflex: &mut impl Reflex,
    ) -> Result<CloseOutcome, Infeasible> {
        let targets = self.hand.model.clamp(targets);
        let mut refusal: Option<Infeasible> = None;
        let mut open = None;
        for candidate in self.preshapes(&targets) {
            match self.place(wrist, &candidate) {
                Ok(()) => {
                    open = Some(candidate);
                    break;
                }
                // The first refusal, unless a pre-shape the hand could take was then refused
                // for the arm: that is what stops the close, whichever pre-shape.
                Err(e) => match &refusal {
                    Some(first) if first.cause == Cause::Hand && e.cause != Cause::Hand => {
                        refusal = Some(e)
                    }
                    Some(_) => {}
                    None => refusal = Some(e),
                },
            }
        }
        let Some(open) = open else {
            return Err(refusal.expect("at least one pre-shape was tried"));
        };
        let c = self.config.closing;
        let dt = f64::from(self.config.physics.dt);
        let s_max = 1.0 + c.overshoot;
        let mut s = [0.0f64; FINGERS];
        let mut rate = [0.0f64; FINGERS];
        for f in Finger::ALL {
            let (p, d) = f.flexion_joints();
            let span = (targets[p] - open[p])
                .abs()
                .max((targets[d] - open[d]).abs());
            rate[f as usize] = if span > 1e-9 {
                c.speed * dt / span
            } else {
                s_max
            };
        }
        let mut active = [true; FINGERS];
        let mut at_end = [0u32; FINGERS];
        let mut command = open;
        let mut outcome = CloseOutcome {
            steps: 0,
            first_contact: [None; FINGERS],
            missed: 0,
            contacts: [FingerContact::default(); FINGERS],
            contacts_seq: 0,
            stopped: false,
            reactions: [None; FINGERS],
        };
        // Fingertip positions after each step: where a finger was when its touch was seen.
        let mut tips: Vec<[nalgebra::Vector3<f64>; FINGERS]> = Vec::new();
        let limit = (s_max / rate.iter().cloned().fold(f64::INFINITY, f64::min)).ceil() as u32
            + SETTLE_STEPS
            + 1;
        while active.iter().any(|&a| a) && outcome.steps < limit {
            for f in Finger::ALL {
                let i = f as usize;
                if !active[i] {
                    continue;
                }
                s[i] = (s[i] + rate[i]).min(s_max);
                let (p, d) = f.flexion_joints();
                for j in [p, d] {
                    command[j] = open[j] + s[i] * (targets[j] - open[j]);
                }
            }
            command = self.hand.model.clamp(&command);
            self.hand.set_targets(&mut self.physics, &command, 1.0);
            self.step();
            outcome.steps += 1;
            tips.push(
                self.hand
                    .fingertips(&self.physics)
                    .map(|t| t.translation.vector),
            );
            self.fill_tactile_frame(frame);
            let Some(answer) = reflex.contacts(frame) else {
                outcome.stopped = true;
                return Ok(outcome);
            };
            let contacts = answer.contacts;
            outcome.missed += answer.missed;
            outcome.contacts = contacts;
            outcome.contacts_seq = answer.seq;
            for f in Finger::ALL {
                let i = f as usize;
                if !active[i] {
                    continue;
                }
                if contacts[i].valid == 1 {
                    // The command stops where it is; it leads the joints a little, so the
                    // finger keeps a light touch instead of springing back off the surface.
                    active[i] = false;
                    outcome.first_contact[i] = Some(outcome.steps);
                    let touched =
                        ((answer.seq & u64::from(u32::MAX)) as u32).clamp(1, outcome.steps);
                    let at = |step: u32| tips[step as usize - 1][i];
                    outcome.reactions[i] = Some(Reaction {
                        touched,
                        stopped: outcome.steps,
                        overshoot: (at(outcome.steps) - at(touched)).norm(),
                    });
                } else if s[i] >= s_max {
                    at_end[i] += 1;
                    active[i] = at_end[i] < SETTLE_STEPS;
                }
            }
        }
        self.hand.set_targets(&mut self.physics, &command, 1.0);
        Ok(outcome)
    }

    /// Grips with the holding force (N per finger) while the object stands free on the table,
    /// as a real one would: the fingers' forces settle it into the grasp instead of resting
    /// on a body that cannot move. Each finger holds where it touched, with the torques that
    /// press its distal pad with the force, on a servo stiff enough to resist being pushed
    /// (`hold.stiffness`) and never saturated. Returns the loads of the squeeze.
    pub fn squeeze(&mut self, holding_force: f64) -> HoldLoads {
        self.set_object_held(false);
        self.hand
            .hold_at_pads(&mut self.physics, holding_force, self.config.hold.stiffness);
        let mut meter = LoadMeter::new();
        for _ in 0..self.steps_for(self.config.hold.squeeze_s) {
            if self.stopping() {
                break;
            }
            self.step();
            meter.add(&self.finger_loads());
        }
        self.finish_loads(&meter)
    }

    fn finish_loads(&self, meter: &LoadMeter) -> HoldLoads {
        let weight = f64::from(self.object.mass_kg) * f64::from(self.physics.gravity.length());
        meter.finish(self.pad_friction(), weight)
    }

    /// The object's centre of mass in the palm frame: what "moved in the hand" measures (its
    /// body origin sits at its base, far from the fingers, where a slight tilt would count
    /// as centimetres).
    fn object_in_hand(&self) -> nalgebra::Point3<f64> {
        let com = self.physics.bodies[self.object_body].center_of_mass();
        self.hand.palm_pose(&self.physics).inverse() * crate::convert::to_point(com)
    }

    fn hold_test(
        &mut self,
        motion: impl FnOnce(&mut Self, &mut LoadMeter) -> Option<String>,
    ) -> HoldOutcome {
        let before = self.object_in_hand();
        let mut meter = LoadMeter::new();
        self.take_tracking();
        let cut_short = motion(self, &mut meter);
        let settle = self.config.hold.settle_s;
        self.drive_wrist(settle, &mut meter, |_| (Vector::ZERO, Vector::ZERO));
        let after = self.object_in_hand();
        let displacement = (after - before).norm();
        let loads = HoldLoads {
            tracking: self.take_tracking(),
            cut_short: u32::from(cut_short.is_some()),
            ..self.finish_loads(&meter)
        };
        HoldOutcome {
            displacement,
            held: cut_short.is_none()
                && displacement <= f64::from(self.config.hold.max_displacement),
            loads,
            cut_short,
        }
    }

    /// Frees the object and raises the wrist by the lift height, accelerating to the lift
    /// speed at `hold.lift_acceleration` (a speed reached in one step would need a force no
    /// grasp carries: 1.1 kg to 0.2 m/s in 1 ms is 226 N).
    pub fn lift(&mut self) -> HoldOutcome {
        self.set_object_held(false);
        let h = self.config.hold;
        // The object settles into the hand before the test's reference pose is taken.
        let mut settling = LoadMeter::new();
        self.drive_wrist(h.settle_s, &mut settling, |_| (Vector::ZERO, Vector::ZERO));
        self.hold_test(|world, meter| {
            // Up to speed at the lift's acceleration, then at speed: the same height.
            let ramp = h.lift_speed / h.lift_acceleration;
            world.drive_wrist(h.lift_height / h.lift_speed + ramp / 2.0, meter, move |t| {
                let up = h.lift_speed * (t / ramp).min(1.0);
                (Vector::new(0.0, 0.0, up), Vector::ZERO)
            })
        })
    }

    /// Rotates the wrist about its x axis with angular speed peak * sin(2 pi f t).
    pub fn shake(&mut self) -> HoldOutcome {
        self.set_object_held(false);
        let h = self.config.hold;
        let palm = match &self.arm {
            None => to_isometry(self.physics.bodies[self.hand.wrist].position()),
            Some(arm) => arm.model.palm(&arm.targets(&self.physics)),
        };
        let x = palm.rotation * nalgebra::Vector3::x();
        let axis = Vector::new(x.x as f32, x.y as f32, x.z as f32);
        self.hold_test(|world, meter| {
            world.drive_wrist(h.shake_cycles / h.shake_frequency, meter, |t| {
                let w = h.shake_peak * (std::f32::consts::TAU * h.shake_frequency * t).sin();
                (Vector::ZERO, axis * w)
            })
        })
    }
}
