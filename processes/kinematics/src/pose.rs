//! Conversions between the payload [`Pose`] (plain arrays) and nalgebra isometries.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use shared_types::Pose;

/// The isometry of a validated payload pose (the quaternion is renormalised).
pub fn to_isometry(pose: &Pose) -> Isometry3<f64> {
    let [x, y, z, w] = pose.orientation;
    Isometry3::from_parts(
        Translation3::from(pose.position),
        UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)),
    )
}

/// The payload pose of an isometry.
pub fn from_isometry(iso: &Isometry3<f64>) -> Pose {
    let q = iso.rotation.quaternion();
    Pose {
        position: iso.translation.vector.into(),
        orientation: [q.i, q.j, q.k, q.w],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn round_trip() {
        let iso = Isometry3::new(Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.4, 0.5, -0.6));
        let back = to_isometry(&from_isometry(&iso));
        assert!((back.to_homogeneous() - iso.to_homogeneous()).norm() < 1e-12);
        assert_eq!(from_isometry(&Isometry3::identity()), Pose::IDENTITY);
    }
}
