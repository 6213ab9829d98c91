//! Every setting of the simulated world, with the defaults a fresh run uses. Loaded from TOML
//! (unknown keys refused) and checked before use.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::error::SimError;

/// The whole simulator configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimConfig {
    /// Seeds the sensor noise; a trial's seed is mixed in, so trials differ but repeat.
    pub seed: u64,
    /// Physics step and contact settings.
    pub physics: PhysicsConfig,
    /// The depth camera.
    pub camera: CameraConfig,
    /// Tactile pads.
    pub taxels: TaxelConfig,
    /// The guarded close.
    pub closing: ClosingConfig,
    /// Squeeze, lift and shake.
    pub hold: HoldConfig,
    /// What carries the hand: `floating` (a wrist that goes anywhere) or `iiwa` (the arm of
    /// `GLANCE_ARM_URDF`, default `configs/iiwa7.urdf`).
    pub mount: Mount,
    /// The arm, when the hand is on one.
    pub arm: ArmConfig,
    /// Extra objects from OBJ meshes, by name.
    pub objects: BTreeMap<String, MeshObject>,
}

/// Time step and contact settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PhysicsConfig {
    /// Physics and control step, seconds (1 kHz like the hand's controller).
    pub dt: f32,
    /// Solver iterations (substeps) per step: each one refactors the hand's mass matrix.
    pub solver_iterations: usize,
    /// Velocity-solver passes per substep, on the same mass matrix (rapier's internal PGS
    /// iterations): accuracy for a fraction of a substep's cost.
    pub pgs_iterations: usize,
    /// Friction coefficient of the pads and objects.
    pub friction: f32,
    /// A manifold point counts as touch at this separation or less, metres.
    pub touch_distance: f32,
    /// Torsional friction of a pad (friction x contact patch radius), metres: the torque a
    /// pad resists the object turning about the contact normal with, per newton of normal
    /// force (soft fingers; 0: hard point contacts).
    pub torsion_m: f32,
    /// Natural frequency of the contact springs, hertz (rapier's contact softness): higher
    /// is stiffer, so a pad sinks less far into the object under the holding force.
    pub contact_frequency_hz: f32,
    /// How pads that stick keep the object where they took it.
    pub stick: StickConfig,
}

/// Sticking pads: a touching pad's friction also carries the object back to where the pad
/// took it, so a grasp that friction holds does not creep (rapier's friction alone is a
/// velocity constraint that forgets the position).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StickConfig {
    /// How fast the drift from the anchor is taken back, per second (0: rapier's friction
    /// alone).
    pub rate_hz: f32,
    /// The fastest the correction may move the object over a pad, m/s.
    pub max_speed: f32,
    /// Once the object has slid this far from its anchor the contact is sliding, and the
    /// anchor moves to where it is, metres.
    pub slip_distance: f32,
}

/// The fixed depth camera.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CameraConfig {
    /// Camera position, world frame, metres.
    pub position: [f32; 3],
    /// The point it looks at.
    pub target: [f32; 3],
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Horizontal field of view, degrees.
    pub fov_deg: f32,
    /// Standard deviation of the depth noise along each ray, metres.
    pub noise_sd: f32,
    /// The depth range: rays that hit nothing nearer return no point, metres.
    pub max_range_m: f32,
    /// What the cloud holds: `scene`, every hit (the table too, as a real camera gives it;
    /// the pipeline segments the object), or `object`, the object's hits alone.
    pub keep: CameraKeep,
}

/// Which of the camera's hits the cloud holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CameraKeep {
    /// Every hit within range: the object and the table.
    Scene,
    /// The object's hits alone (a segmented depth image).
    Object,
}

/// How contact forces become taxel readings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TaxelConfig {
    /// Spread of one contact's pressure over neighbouring taxels, in taxel pitches.
    pub footprint: f64,
    /// Standard deviation of the reading noise, counts.
    pub noise_sd: f64,
}

/// The guarded close.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ClosingConfig {
    /// The clock of a close's tactile frames: `lock-step` (each physics step waits for its
    /// frame's contacts: reproducible to the byte) or `realtime` (the physics advances with
    /// wall time, one step and one frame per `physics.dt`, and the reflex acts on the newest
    /// contacts that have arrived, as with a hand streaming 1 kHz frames: not reproducible).
    pub clock: ClockSetting,
    /// Each flexion joint starts this much more open than its target, radians.
    pub open_angle: f64,
    /// Closing continues past the target by this fraction of the opening before giving up.
    pub overshoot: f64,
    /// Speed of the fastest joint, rad/s (the SDH2's 100 deg/s).
    pub speed: f64,
    /// How long the driver waits for the contacts of a frame, milliseconds.
    pub deadline_ms: u64,
    /// How long the wait for a frame's contacts polls before it blocks, microseconds (0: block
    /// at once). A blocked wait wakes through the kernel, tens of microseconds on a VM.
    pub poll_us: u64,
    /// Position gain (N m/rad) and damping (N m s/rad) of the joint motors.
    pub stiffness: f32,
    /// See `stiffness`.
    pub damping: f32,
}

/// The clock of a close (`[closing] clock`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ClockSetting {
    /// Each step waits for its frame's contacts.
    #[default]
    LockStep,
    /// One step per `physics.dt` of wall time; contacts are taken as they arrive.
    Realtime,
}

/// What carries the hand (`mount`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mount {
    /// A kinematic wrist: every wrist pose is reachable, motions are exact.
    #[default]
    Floating,
    /// The KUKA iiwa (or the arm `GLANCE_ARM_URDF` names): wrist poses it cannot reach or
    /// that put its links into the table or the object are refused, and every motion is a
    /// joint trajectory its servos track.
    Iiwa,
}

/// The arm's servos and motions (`[arm]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ArmConfig {
    /// Where the arm waits between attempts, and where every motion starts, degrees.
    pub ready_deg: [f64; 7],
    /// Servo position gain per N m of the joint's torque limit, 1/rad.
    pub stiffness_per_nm: f32,
    /// Servo damping per N m of the joint's torque limit, s/rad.
    pub damping_per_nm: f32,
    /// The last stretch of an approach, along the palm's normal, that the arm drives with
    /// the physics running, metres (the free-space motion before it is not simulated).
    pub approach_distance: f64,
    /// Speed of that stretch, m/s.
    pub approach_speed: f64,
}

/// Squeeze, lift and shake.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HoldConfig {
    /// Default holding force per finger, newtons (a command may give its own).
    pub holding_force: f64,
    /// Squeeze duration, seconds.
    pub squeeze_s: f32,
    /// Lift height, metres.
    pub lift_height: f32,
    /// Lift speed, m/s.
    pub lift_speed: f32,
    /// The lift's acceleration up to its speed, m/s^2 (what the arm can give a load: a
    /// speed reached in one step would jerk the object out of the fingers).
    pub lift_acceleration: f32,
    /// Settling time after a lift, seconds.
    pub settle_s: f32,
    /// Shake frequency, hertz.
    pub shake_frequency: f32,
    /// Peak angular speed of the shake, rad/s.
    pub shake_peak: f32,
    /// Shake cycles.
    pub shake_cycles: f32,
    /// The object counts as held while it moved less than this in the hand, metres.
    pub max_displacement: f32,
    /// Position gain of a finger holding an object, N m/rad: how hard its servo resists
    /// being pushed from where it pressed (its target lies the holding torque / this past).
    pub stiffness: f32,
}

/// An object given as a mesh file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshObject {
    /// The OBJ file (relative: to the settings file's folder).
    pub mesh: PathBuf,
    /// The object's mass, kilograms.
    pub mass_kg: f32,
    /// Where the mesh goes: left out, it is centred on the table at the origin, resting on
    /// it; given, the file's coordinates are moved by it.
    #[serde(default)]
    pub pose: Option<Placement>,
}

/// A rigid placement of a mesh: a translation and roll, pitch, yaw.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Placement {
    /// Translation, metres.
    pub position: [f64; 3],
    /// Roll, pitch and yaw about the fixed x, y and z axes, degrees.
    #[serde(default)]
    pub rpy_deg: [f64; 3],
}

impl Placement {
    /// The placement as an isometry.
    pub fn isometry(&self) -> nalgebra::Isometry3<f64> {
        let [r, p, y] = self.rpy_deg.map(f64::to_radians);
        nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::from(nalgebra::Vector3::from(self.position)),
            nalgebra::UnitQuaternion::from_euler_angles(r, p, y),
        )
    }
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            seed: 1,
            physics: PhysicsConfig::default(),
            camera: CameraConfig::default(),
            taxels: TaxelConfig::default(),
            closing: ClosingConfig::default(),
            hold: HoldConfig::default(),
            mount: Mount::Floating,
            arm: ArmConfig::default(),
            objects: BTreeMap::new(),
        }
    }
}

impl Default for PhysicsConfig {
    fn default() -> Self {
        Self {
            dt: 0.001,
            solver_iterations: 2,
            pgs_iterations: 4,
            friction: 1.0,
            touch_distance: 0.0005,
            torsion_m: 0.005,
            contact_frequency_hz: 120.0,
            stick: StickConfig::default(),
        }
    }
}

impl Default for StickConfig {
    fn default() -> Self {
        Self {
            rate_hz: 100.0,
            max_speed: 0.05,
            slip_distance: 0.001,
        }
    }
}

impl Default for CameraConfig {
    fn default() -> Self {
        Self {
            position: [0.55, 0.0, 0.35],
            target: [0.0, 0.0, 0.1],
            width: 160,
            height: 120,
            fov_deg: 45.0,
            noise_sd: 0.002,
            max_range_m: 1.5,
            keep: CameraKeep::Scene,
        }
    }
}

impl Default for TaxelConfig {
    fn default() -> Self {
        Self {
            footprint: 0.8,
            noise_sd: 4.0,
        }
    }
}

impl Default for ClosingConfig {
    fn default() -> Self {
        Self {
            clock: ClockSetting::LockStep,
            open_angle: 0.35,
            overshoot: 1.0,
            speed: 1.745,
            deadline_ms: 200,
            poll_us: 1000,
            stiffness: 20.0,
            damping: 1.0,
        }
    }
}

impl Default for ArmConfig {
    fn default() -> Self {
        Self {
            ready_deg: glance_kinematics::arm::READY_DEG,
            stiffness_per_nm: 100.0,
            damping_per_nm: 2.0,
            approach_distance: 0.05,
            approach_speed: 0.2,
        }
    }
}

impl Default for HoldConfig {
    fn default() -> Self {
        Self {
            holding_force: 15.0,
            squeeze_s: 0.3,
            lift_height: 0.2,
            lift_speed: 0.2,
            lift_acceleration: 2.0,
            settle_s: 0.3,
            shake_frequency: 0.4,
            shake_peak: 0.59,
            shake_cycles: 3.0,
            max_displacement: 0.02,
            stiffness: 40.0,
        }
    }
}

fn positive(field: &'static str, value: f64) -> Result<(), SimError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SimError::Config {
            field,
            value: value.to_string(),
            reason: "must be a positive number",
        })
    }
}

fn non_negative(field: &'static str, value: f64) -> Result<(), SimError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(SimError::Config {
            field,
            value: value.to_string(),
            reason: "must be zero or a positive number",
        })
    }
}

impl SimConfig {
    /// Refuses settings that would make the world meaningless (non-positive step, NaN, ...).
    pub fn check(&self) -> Result<(), SimError> {
        let p = &self.physics;
        positive("physics.dt", f64::from(p.dt))?;
        positive("physics.solver_iterations", p.solver_iterations as f64)?;
        positive("physics.pgs_iterations", p.pgs_iterations as f64)?;
        non_negative("physics.friction", f64::from(p.friction))?;
        non_negative("physics.touch_distance", f64::from(p.touch_distance))?;
        non_negative("physics.torsion_m", f64::from(p.torsion_m))?;
        positive(
            "physics.contact_frequency_hz",
            f64::from(p.contact_frequency_hz),
        )?;
        non_negative("physics.stick.rate_hz", f64::from(p.stick.rate_hz))?;
        non_negative("physics.stick.max_speed", f64::from(p.stick.max_speed))?;
        positive(
            "physics.stick.slip_distance",
            f64::from(p.stick.slip_distance),
        )?;
        let c = &self.camera;
        positive("camera.width", f64::from(c.width))?;
        positive("camera.height", f64::from(c.height))?;
        positive("camera.fov_deg", f64::from(c.fov_deg))?;
        non_negative("camera.noise_sd", f64::from(c.noise_sd))?;
        positive("camera.max_range_m", f64::from(c.max_range_m))?;
        if c.fov_deg >= 170.0 {
            return Err(SimError::Config {
                field: "camera.fov_deg",
                value: c.fov_deg.to_string(),
                reason: "must be below 170 degrees",
            });
        }
        let eye = rapier3d::math::Vector::from(c.position);
        let view = rapier3d::math::Vector::from(c.target) - eye;
        if !(eye.is_finite() && view.is_finite() && view.length() > 1e-3) {
            return Err(SimError::Config {
                field: "camera.target",
                value: format!("{:?}", c.target),
                reason: "must be finite and away from camera.position",
            });
        }
        positive("taxels.footprint", self.taxels.footprint)?;
        non_negative("taxels.noise_sd", self.taxels.noise_sd)?;
        let k = &self.closing;
        positive("closing.open_angle", k.open_angle)?;
        non_negative("closing.overshoot", k.overshoot)?;
        positive("closing.speed", k.speed)?;
        positive("closing.deadline_ms", k.deadline_ms as f64)?;
        positive("closing.stiffness", f64::from(k.stiffness))?;
        non_negative("closing.damping", f64::from(k.damping))?;
        let h = &self.hold;
        positive("hold.holding_force", h.holding_force)?;
        non_negative("hold.squeeze_s", f64::from(h.squeeze_s))?;
        non_negative("hold.lift_height", f64::from(h.lift_height))?;
        positive("hold.lift_speed", f64::from(h.lift_speed))?;
        positive("hold.lift_acceleration", f64::from(h.lift_acceleration))?;
        non_negative("hold.settle_s", f64::from(h.settle_s))?;
        positive("hold.shake_frequency", f64::from(h.shake_frequency))?;
        non_negative("hold.shake_peak", f64::from(h.shake_peak))?;
        non_negative("hold.shake_cycles", f64::from(h.shake_cycles))?;
        positive("hold.max_displacement", f64::from(h.max_displacement))?;
        positive("hold.stiffness", f64::from(h.stiffness))?;
        let a = &self.arm;
        for v in a.ready_deg {
            if !v.is_finite() {
                return Err(SimError::Config {
                    field: "arm.ready_deg",
                    value: format!("{:?}", a.ready_deg),
                    reason: "must be finite angles",
                });
            }
        }
        positive("arm.stiffness_per_nm", f64::from(a.stiffness_per_nm))?;
        non_negative("arm.damping_per_nm", f64::from(a.damping_per_nm))?;
        non_negative("arm.approach_distance", a.approach_distance)?;
        positive("arm.approach_speed", a.approach_speed)?;
        Ok(())
    }
}

impl glance_runtime::Settings for SimConfig {
    type Error = SimError;
    fn check(&self) -> Result<(), SimError> {
        SimConfig::check(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_config_is_the_default_and_bad_values_are_named() {
        let text = include_str!("../../../configs/sim.toml");
        let shipped: SimConfig = toml::from_str(text).unwrap();
        assert_eq!(shipped, SimConfig::default());
        let err = toml::from_str::<SimConfig>("[camera]\nwidht = 3\n").unwrap_err();
        assert!(err.to_string().contains("widht"), "{err}");
        let mut bad = SimConfig::default();
        bad.physics.dt = 0.0;
        assert!(bad.check().unwrap_err().to_string().contains("physics.dt"));
        let mut bad = SimConfig::default();
        bad.camera.target = bad.camera.position;
        assert!(
            bad.check()
                .unwrap_err()
                .to_string()
                .contains("camera.target")
        );
    }
}
