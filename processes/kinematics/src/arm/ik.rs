//! Inverse kinematics of the arm for a palm pose: damped least squares on the palm's pose
//! error with the null-space motion pulling back towards the current configuration and out of
//! a margin inside each joint's limits, so of the arm's one-parameter family of solutions it
//! settles on one near where the arm is (least joint motion) with room left at the limits.
//! Joint limits are kept by clamping; when the search from the current
//! configuration stalls, it restarts from a fixed low-discrepancy set of configurations, so
//! the answer depends on the pose and the current configuration alone.

use nalgebra::{Isometry3, SMatrix, SVector, Vector3};

use super::{ARM_JOINTS, ArmAngles, ArmModel, Reach};

/// How hard the search tries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSettings {
    /// Iterations per start.
    pub iterations: usize,
    /// Starts after the current configuration.
    pub restarts: usize,
    /// A solution is within this of the pose's position, metres.
    pub position_tolerance: f64,
    /// ... and of its orientation, radians.
    pub orientation_tolerance: f64,
    /// The least damping of the least-squares step; it grows with the squared pose error
    /// (Sugihara's Levenberg-Marquardt choice), so the step is steady far from the pose and
    /// near singularities, and converges quadratically close to it.
    pub damping: f64,
    /// Gain of the null-space pull towards the current configuration, per iteration.
    pub nullspace_gain: f64,
    /// The longest step of one iteration in any joint, radians.
    pub max_step: f64,
    /// The self-motion keeps joints this far inside their limits where it can, radians, so
    /// a motion that starts from a solution has room to move on.
    pub limit_margin: f64,
}

impl Default for IkSettings {
    fn default() -> Self {
        Self {
            iterations: 150,
            restarts: 12,
            position_tolerance: 1e-5,
            orientation_tolerance: 1e-4,
            damping: 1e-6,
            nullspace_gain: 0.2,
            max_step: 0.4,
            limit_margin: 0.5,
        }
    }
}

/// A joint configuration that reaches the pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmSolution {
    /// The joint angles.
    pub joints: ArmAngles,
    /// How far the palm is from the pose, metres.
    pub position_error: f64,
    /// ... and radians.
    pub orientation_error: f64,
    /// Which start found it (0: the current configuration).
    pub start: usize,
}

/// Why no configuration reaches a palm pose.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Unreachable {
    /// The pose has a NaN or infinite component.
    #[error("the wrist pose is not finite")]
    NotFinite,
    /// The wrist centre is farther from the shoulder than the arm is long.
    #[error(
        "out of reach: the arm's wrist would be {:.3} m from its shoulder, the arm reaches {:.3} m",
        distance,
        reach
    )]
    TooFar {
        /// Shoulder to wrist centre, metres.
        distance: f64,
        /// The arm's reach, metres.
        reach: f64,
    },
    /// The wrist centre is closer to the shoulder than the elbow can fold.
    #[error(
        "too close to the arm: its wrist would be {:.3} m from its shoulder, the elbow folds to {:.3} m",
        distance,
        nearest
    )]
    TooClose {
        /// Shoulder to wrist centre, metres.
        distance: f64,
        /// The nearest the elbow's limits allow, metres.
        nearest: f64,
    },
    /// Within reach, but no configuration within the joint limits attains the pose.
    #[error(
        "no arm configuration within the joint limits reaches it: the nearest stays {:.1} mm and {:.3} rad off{}",
        position_error * 1e3,
        orientation_error,
        limited(at_limits)
    )]
    NoSolution {
        /// The nearest configuration's position error, metres.
        position_error: f64,
        /// ... and orientation error, radians.
        orientation_error: f64,
        /// Joints of the nearest configuration at their limits.
        at_limits: Vec<String>,
    },
}

fn limited(joints: &[String]) -> String {
    if joints.is_empty() {
        String::new()
    } else {
        format!(", with {} at a limit", joints.join(", "))
    }
}

type Twist = SVector<f64, 6>;

/// The pose error of the palm at `q`: (position, rotation vector), world frame.
fn error(arm: &ArmModel, q: &ArmAngles, target: &Isometry3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let palm = arm.palm(q);
    let dp = target.translation.vector - palm.translation.vector;
    let dr = (target.rotation * palm.rotation.inverse()).scaled_axis();
    (dp, dr)
}

/// The `k`-th start of the restarts: a Halton point scaled into the limits, shrunk to the
/// middle 80 % (a start at a limit has half its directions clamped).
fn restart(arm: &ArmModel, k: usize) -> ArmAngles {
    const PRIMES: [usize; ARM_JOINTS] = [2, 3, 5, 7, 11, 13, 17];
    std::array::from_fn(|i| {
        let (mut f, mut r, mut n) = (1.0, 0.0, k + 1);
        while n > 0 {
            f /= PRIMES[i] as f64;
            r += f * (n % PRIMES[i]) as f64;
            n /= PRIMES[i];
        }
        let j = &arm.joints[i].revolute;
        let mid = 0.5 * (j.lower + j.upper);
        mid + 0.8 * (r - 0.5) * (j.upper - j.lower)
    })
}

/// The best configuration one start reaches, with its errors.
struct Attempt {
    q: ArmAngles,
    position: f64,
    orientation: f64,
}

impl Attempt {
    fn within(&self, s: &IkSettings) -> bool {
        self.position <= s.position_tolerance && self.orientation <= s.orientation_tolerance
    }

    /// Orders attempts by how near they come, a radian weighing as 10 cm.
    fn miss(&self) -> f64 {
        self.position + 0.1 * self.orientation
    }
}

impl ArmModel {
    /// The reach shell of this arm, if it is a shoulder-elbow-wrist arm.
    pub fn reach(&self) -> Option<Reach> {
        Reach::of(self)
    }

    /// A configuration whose palm is at `target`, found from `current` (see the module), or
    /// why there is none.
    pub fn solve(
        &self,
        target: &Isometry3<f64>,
        current: &ArmAngles,
        settings: &IkSettings,
    ) -> Result<ArmSolution, Unreachable> {
        self.solve_from(target, current, current, settings)
    }

    /// As [`ArmModel::solve`], the search starting at `start` and its self-motion pulled
    /// towards `home`: along a path of poses, starting each from the last solution and
    /// pulling towards the path's first keeps one branch of solutions and, the pull being a
    /// function of the pose alone, brings the joints back when the poses come back.
    pub fn solve_from(
        &self,
        target: &Isometry3<f64>,
        start: &ArmAngles,
        home: &ArmAngles,
        settings: &IkSettings,
    ) -> Result<ArmSolution, Unreachable> {
        let finite = target.translation.vector.iter().all(|v| v.is_finite())
            && target.rotation.coords.iter().all(|v| v.is_finite());
        if !finite {
            return Err(Unreachable::NotFinite);
        }
        if let Some(reach) = self.reach() {
            let distance = reach.distance(target);
            if distance > reach.max + settings.position_tolerance {
                return Err(Unreachable::TooFar {
                    distance,
                    reach: reach.max,
                });
            }
            if distance < reach.min - settings.position_tolerance {
                return Err(Unreachable::TooClose {
                    distance,
                    nearest: reach.min,
                });
            }
        }
        let home = self.clamp(home);
        let first = self.clamp(start);
        let mut best: Option<(usize, Attempt)> = None;
        for k in 0..=settings.restarts {
            let seed = if k == 0 { first } else { restart(self, k - 1) };
            let attempt = self.descend(target, seed, &home, settings);
            if attempt.within(settings) {
                return Ok(ArmSolution {
                    joints: attempt.q,
                    position_error: attempt.position,
                    orientation_error: attempt.orientation,
                    start: k,
                });
            }
            if best.as_ref().is_none_or(|(_, b)| attempt.miss() < b.miss()) {
                best = Some((k, attempt));
            }
        }
        let (_, nearest) = best.expect("one start at least");
        Err(Unreachable::NoSolution {
            position_error: nearest.position,
            orientation_error: nearest.orientation,
            at_limits: self
                .at_limits(&nearest.q, 1e-6)
                .into_iter()
                .map(str::to_owned)
                .collect(),
        })
    }

    /// How much room joint `i` at `angle` has before its limit, as a share of the margin
    /// (1 outside it; never quite 0, so a joint at its limit can still move off it).
    fn room(&self, i: usize, angle: f64, s: &IkSettings) -> f64 {
        let joint = &self.joints[i].revolute;
        let left = (angle - joint.lower).min(joint.upper - angle);
        (left / s.limit_margin).clamp(0.05, 1.0)
    }

    /// The self-motion at `q` (Jacobian `j`) towards `home` and out of the limit margins:
    /// the pull projected onto the null space of the Jacobian's well-conditioned directions,
    /// so it leaves the palm where it is to first order, even near a singularity.
    fn self_motion(
        &self,
        j: &super::Jacobian,
        q: &ArmAngles,
        home: &ArmAngles,
        s: &IkSettings,
    ) -> SVector<f64, ARM_JOINTS> {
        let svd = j.svd(false, true);
        let mut null = SMatrix::<f64, ARM_JOINTS, ARM_JOINTS>::identity();
        if let Some(v_t) = &svd.v_t {
            for (k, sigma) in svd.singular_values.iter().enumerate() {
                if *sigma > 1e-3 {
                    let v = v_t.row(k).transpose();
                    null -= v * v.transpose();
                }
            }
        }
        let pull = SVector::<f64, ARM_JOINTS>::from_fn(|i, _| {
            let joint = &self.joints[i].revolute;
            let m = s.limit_margin;
            let inside = (joint.lower + m - q[i]).max(0.0) - (q[i] - (joint.upper - m)).max(0.0);
            home[i] - q[i] + LIMIT_WEIGHT * inside
        });
        null * pull
    }

    /// Damped least squares from `q` towards `target`, the null space pulled towards `home`
    /// until the pull no longer moves the arm: of the configurations that reach the pose, one
    /// where the distance to `home` is least along the arm's self-motion.
    fn descend(
        &self,
        target: &Isometry3<f64>,
        mut q: ArmAngles,
        home: &ArmAngles,
        s: &IkSettings,
    ) -> Attempt {
        let measure = |q: &ArmAngles| {
            let (dp, dr) = error(self, q, target);
            Attempt {
                q: *q,
                position: dp.norm(),
                orientation: dr.norm(),
            }
        };
        let better = |a: &Attempt, b: &Attempt| match (a.within(s), b.within(s)) {
            (true, true) => distance(&a.q, home) < distance(&b.q, home),
            (a_in, b_in) => !b_in && (a_in || a.miss() < b.miss()),
        };
        let mut best = measure(&q);
        for iteration in 0..s.iterations {
            let (dp, dr) = error(self, &q, target);
            let e = Twist::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z);
            let j = self.jacobian(&q);
            // Weighted least norm: a joint inside its limit margin takes a share of the
            // pose's motion in proportion to the room it has left, the others the rest.
            let room =
                SMatrix::<f64, ARM_JOINTS, ARM_JOINTS>::from_diagonal(
                    &SVector::<f64, ARM_JOINTS>::from_fn(|i, _| self.room(i, q[i], s)),
                );
            let jw = j * room;
            let eye = SMatrix::<f64, 6, 6>::identity();
            let lambda = 0.5 * e.norm_squared() + s.damping;
            let Some(damped) = (jw * jw.transpose() + eye * lambda).try_inverse() else {
                break;
            };
            let pull = self.self_motion(&j, &q, home, s);
            // The last iterations only close the pose's error: the pull's second-order
            // disturbance would otherwise keep it at the tolerance's edge.
            let polishing = iteration + POLISH >= s.iterations;
            let drift = if polishing {
                SVector::<f64, ARM_JOINTS>::zeros()
            } else {
                pull * s.nullspace_gain
            };
            if best.within(s) && drift.amax() < s.orientation_tolerance {
                break;
            }
            let mut dq = room * jw.transpose() * damped * e + drift;
            let largest = dq.amax();
            if largest > s.max_step {
                dq *= s.max_step / largest;
            }
            q = self.clamp(&std::array::from_fn(|i| q[i] + dq[i]));
            let now = measure(&q);
            if better(&now, &best) {
                best = now;
            }
        }
        best
    }
}

/// How much more a joint inside its limit margin is pushed out than the arm is pulled home.
const LIMIT_WEIGHT: f64 = 50.0;

/// Iterations at the end of a descent without the null-space pull.
const POLISH: usize = 10;

/// The joint-space distance between two configurations, radians.
fn distance(a: &ArmAngles, b: &ArmAngles) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}
