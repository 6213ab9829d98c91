//! Geometry of the SDH2 tactile pads, shared by whoever fills taxels (the simulator, a
//! hardware driver's calibration) and whoever reads them (tactile extraction).
//!
//! Each finger link is a cylinder of radius [`LINK_RADIUS`]; its pad wraps the inner side of
//! that cylinder. In the pad frame ([`crate::HandModel::pad_poses`]) the origin lies on the
//! surface at the middle of the pad, z is the outward surface normal at the origin (towards
//! the grasped object), y runs along the link (towards its base) and x across it. A point of
//! the pad has surface coordinates `(s, t)`: arc length across (along x at the origin) and
//! distance along y.

use nalgebra::{Point3, Unit, Vector3};

/// Radius of the finger links (the 29 x 28 mm cross-section as a cylinder), metres.
pub const LINK_RADIUS: f64 = 0.014;
/// Distance between taxel centres, metres.
pub const TAXEL_PITCH: f64 = 0.0034;
/// Force on one taxel that reads full scale (4095): about 250 kPa over the 3.4 mm square.
pub const TAXEL_FULL_SCALE_N: f64 = 2.9;

/// Surface coordinates `(s, t)` and radial distance from the link axis of a point given in
/// the pad frame.
pub fn surface_coords(p: &Point3<f64>) -> (f64, f64, f64) {
    let (x, z) = (p.x, p.z + LINK_RADIUS);
    (LINK_RADIUS * x.atan2(z), p.y, x.hypot(z))
}

/// The pad surface point at `(s, t)` and the finger's outward normal there, in the pad frame.
pub fn surface_point(s: f64, t: f64) -> (Point3<f64>, Unit<Vector3<f64>>) {
    let phi = s / LINK_RADIUS;
    let (sin, cos) = phi.sin_cos();
    let point = Point3::new(LINK_RADIUS * sin, t, LINK_RADIUS * cos - LINK_RADIUS);
    (point, Unit::new_unchecked(Vector3::new(sin, 0.0, cos)))
}

/// Surface coordinates of the centre of taxel (`row`, `col`) of a `rows` x `cols` pad.
pub fn taxel_centre(rows: usize, cols: usize, row: usize, col: usize) -> (f64, f64) {
    let centred = |i: usize, n: usize| (i as f64 - (n as f64 - 1.0) / 2.0) * TAXEL_PITCH;
    (centred(col, cols), centred(row, rows))
}

/// Continuous taxel coordinates `(row, col)` of surface coordinates `(s, t)`: taxel centres
/// sit at whole numbers.
pub fn taxel_coords(rows: usize, cols: usize, s: f64, t: f64) -> (f64, f64) {
    (
        t / TAXEL_PITCH + (rows as f64 - 1.0) / 2.0,
        s / TAXEL_PITCH + (cols as f64 - 1.0) / 2.0,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn surface_point_and_coords_invert_each_other() {
        for (s, t) in [(0.0, 0.0), (0.008, -0.02), (-0.01, 0.015)] {
            let (p, n) = surface_point(s, t);
            let (s2, t2, r) = surface_coords(&p);
            assert!((s - s2).abs() < 1e-12 && (t - t2).abs() < 1e-12);
            assert!((r - LINK_RADIUS).abs() < 1e-12);
            // The normal points away from the link axis.
            let axis = Point3::new(0.0, p.y, -LINK_RADIUS);
            assert!(((p - axis).normalize() - n.into_inner()).norm() < 1e-12);
        }
    }

    #[test]
    fn taxel_centres_map_to_whole_coordinates() {
        let (s, t) = taxel_centre(14, 6, 3, 5);
        let (r, c) = taxel_coords(14, 6, s, t);
        assert!((r - 3.0).abs() < 1e-9 && (c - 5.0).abs() < 1e-9);
        assert_eq!(taxel_centre(13, 6, 6, 0).1, 0.0);
    }

    #[test]
    fn the_urdf_links_are_cylinders_of_the_pad_radius() {
        let robot = urdf_rs::read_from_string(crate::SDH2_URDF).unwrap();
        let cylinders: Vec<f64> = robot
            .links
            .iter()
            .filter(|l| l.name.ends_with("_proximal") || l.name.ends_with("_distal"))
            .flat_map(|l| &l.collision)
            .map(|c| match c.geometry {
                urdf_rs::Geometry::Cylinder { radius, .. } => radius,
                _ => f64::NAN,
            })
            .collect();
        assert_eq!(cylinders.len(), 6);
        assert!(cylinders.iter().all(|&r| r == LINK_RADIUS), "{cylinders:?}");
    }
}
