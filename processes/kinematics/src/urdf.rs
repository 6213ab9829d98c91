//! Reading joints out of a urdf-rs robot, each checked, for the hand's and the arm's models.

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use urdf_rs::{Joint, JointType, Robot};

use crate::error::KinematicsError;
use crate::finger::Revolute;

pub(crate) fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]),
        UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]),
    )
}

pub(crate) fn find<'a>(robot: &'a Robot, name: &str) -> Result<&'a Joint, KinematicsError> {
    robot
        .joints
        .iter()
        .find(|j| j.name == name)
        .ok_or_else(|| KinematicsError::MissingJoint(name.to_owned()))
}

pub(crate) fn type_name(t: &JointType) -> String {
    format!("{t:?}").to_lowercase()
}

pub(crate) fn revolute(joint: &Joint) -> Result<Revolute, KinematicsError> {
    if !matches!(joint.joint_type, JointType::Revolute) {
        return Err(KinematicsError::WrongType {
            joint: joint.name.clone(),
            found: type_name(&joint.joint_type),
            expected: "revolute",
        });
    }
    let (lower, upper) = (joint.limit.lower, joint.limit.upper);
    if !(lower.is_finite() && upper.is_finite() && lower < upper) {
        return Err(KinematicsError::BadLimits {
            joint: joint.name.clone(),
            lower,
            upper,
        });
    }
    if joint.limit.velocity.is_nan() || joint.limit.velocity <= 0.0 {
        return Err(KinematicsError::BadVelocity {
            joint: joint.name.clone(),
            velocity: joint.limit.velocity,
        });
    }
    let effort = joint.limit.effort;
    if !(effort.is_finite() && effort > 0.0) {
        return Err(KinematicsError::BadEffort {
            joint: joint.name.clone(),
            effort,
        });
    }
    let axis = Vector3::new(joint.axis.xyz[0], joint.axis.xyz[1], joint.axis.xyz[2]);
    let axis = Unit::try_new(axis, 1e-9)
        .filter(|a| a.iter().all(|v| v.is_finite()))
        .ok_or_else(|| KinematicsError::BadAxis {
            joint: joint.name.clone(),
        })?;
    Ok(Revolute {
        origin: pose(&joint.origin),
        axis,
        lower,
        upper,
        effort,
    })
}

pub(crate) fn fixed(joint: &Joint) -> Result<Isometry3<f64>, KinematicsError> {
    if !matches!(joint.joint_type, JointType::Fixed) {
        return Err(KinematicsError::WrongType {
            joint: joint.name.clone(),
            found: type_name(&joint.joint_type),
            expected: "fixed",
        });
    }
    Ok(pose(&joint.origin))
}

/// The model of the URDF file at `path`, or of the `shipped` text without one, built by
/// `build`; a problem with the file names it.
pub(crate) fn load<T>(
    path: Option<&std::path::Path>,
    shipped: &str,
    build: fn(&str) -> Result<T, KinematicsError>,
) -> Result<T, KinematicsError> {
    let Some(path) = path else {
        return build(shipped);
    };
    let in_file = |detail: String| KinematicsError::File {
        path: path.to_owned(),
        detail,
    };
    let text = std::fs::read_to_string(path).map_err(|e| in_file(e.to_string()))?;
    build(&text).map_err(|e| in_file(e.to_string()))
}
