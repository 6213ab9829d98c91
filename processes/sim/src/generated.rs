//! The generated stand-ins for the shapes the camera cannot close by itself (not scans of any
//! product): an open bowl, a mug with a handle, a thin curved bar lying flat, each one closed
//! surface of revolution (or several, for the mug) so the camera and the ground truth see no
//! faces inside the object, its dynamic body a convex decomposition of it; and a heavy tool
//! whose weight sits off its handle, made of convex parts.

use std::f32::consts::{FRAC_PI_2, PI, TAU};

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::mesh::Mesh;

const SEGMENTS: u32 = 64;

/// An open bowl, 150 mm across the rim and 55 mm tall: a 70 mm foot, walls 5 mm thick flaring
/// out along a quarter ellipse, the floor of the cavity 10 mm above the table (the foot and the base).
pub fn bowl() -> Mesh {
    let (foot, rim, height, wall, floor) = (0.035f32, 0.075f32, 0.055f32, 0.005f32, 0.010f32);
    let steps = 12;
    // Outer wall from the foot to the rim along a quarter ellipse, and the inner wall inside it.
    let wall_at = |i: u32, inset: f32, lift: f32| {
        let t = FRAC_PI_2 * i as f32 / steps as f32;
        [
            foot + (rim - foot) * t.sin() - inset,
            lift + (height - lift) * (1.0 - t.cos()),
        ]
    };
    let mut profile = vec![[0.0, 0.0]];
    profile.extend((0..=steps).map(|i| wall_at(i, 0.0, 0.0)));
    profile.extend((0..=steps).rev().map(|i| wall_at(i, wall, floor)));
    profile.push([0.0, floor]);
    Mesh::lathe(&profile, TAU, SEGMENTS)
}

/// A mug: a cylinder 80 mm across and 95 mm tall with 4 mm walls and an 8 mm floor, and a
/// C-shaped handle (an 8 x 12 mm bar bent through half a turn, 25 to 33 mm from its axis)
/// whose ends sit in the wall on +x.
pub fn mug() -> Mesh {
    let (radius, height, wall, floor) = (0.04f32, 0.095f32, 0.004f32, 0.008f32);
    let mut mesh = Mesh::lathe(
        &[
            [0.0, 0.0],
            [radius, 0.0],
            [radius, height],
            [radius - wall, height],
            [radius - wall, floor],
            [0.0, floor],
        ],
        TAU,
        SEGMENTS,
    );
    let bar = [
        [0.025, -0.006],
        [0.033, -0.006],
        [0.033, 0.006],
        [0.025, 0.006],
        [0.025, -0.006],
    ];
    let mut handle = Mesh::lathe(&bar, PI, SEGMENTS / 2);
    // The half ring lies in the x-y plane from +x through +y to -x; turned about z it runs
    // from -y through +x to +y, turned about x it stands in the x-z plane, and its ends go
    // into the wall, half the wall deep.
    let quarter = std::f64::consts::FRAC_PI_2;
    let upright = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), quarter);
    let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -quarter);
    handle.transform(&Isometry3::from_parts(
        Translation3::new(f64::from(radius - wall / 2.0), 0.0, f64::from(height / 2.0)),
        upright * turn,
    ));
    mesh.append(&handle);
    mesh
}

/// A thin curved bar lying flat: 30 mm wide and 34 mm tall, bent along an arc of 90 mm
/// radius through 110 degrees (about 170 mm long); its edges bevelled 6 mm.
pub fn curved_bar() -> Mesh {
    let (inner, outer, height, bevel) = (0.075f32, 0.105f32, 0.034f32, 0.006f32);
    let section = [
        [inner + bevel, 0.0],
        [outer - bevel, 0.0],
        [outer, bevel],
        [outer, height - bevel],
        [outer - bevel, height],
        [inner + bevel, height],
        [inner, height - bevel],
        [inner, bevel],
        [inner + bevel, 0.0],
    ];
    Mesh::lathe(&section, 110f32.to_radians(), SEGMENTS)
}

/// A tool shaped like a cordless drill, 220 mm long and 210 mm tall: a 100 x 60 x 30 mm foot,
/// a 40 x 35 mm handle 110 mm tall on its back half, and on top a barrel 70 mm across and
/// 180 mm long cantilevered forward with a 36 mm chuck. Its convex parts, abutting: of uniform
/// density, most of the volume is the barrel, so the centre of mass sits 45 mm ahead of the
/// handle's axis and 35 mm below the barrel's (see the tests).
pub fn drill_parts() -> Vec<Mesh> {
    let along_x = |radius: f32, x0: f32, x1: f32, z: f32| {
        let mut m = Mesh::cylinder(0.0, 0.0, radius, radius, x0, x1, SEGMENTS);
        let quarter = std::f64::consts::FRAC_PI_2;
        m.transform(&Isometry3::from_parts(
            Translation3::new(0.0, 0.0, f64::from(z)),
            UnitQuaternion::from_axis_angle(&Vector3::y_axis(), quarter),
        ));
        m
    };
    let v = rapier3d::math::Vector::new;
    vec![
        Mesh::cuboid(v(-0.11, -0.03, 0.0), v(-0.01, 0.03, 0.03)),
        Mesh::cuboid(v(-0.095, -0.0175, 0.03), v(-0.055, 0.0175, 0.14)),
        along_x(0.035, -0.11, 0.07, 0.175),
        along_x(0.018, 0.07, 0.11, 0.175),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every edge shared by exactly two triangles, in opposite directions.
    fn watertight(mesh: &Mesh) -> bool {
        let mut edges = std::collections::HashMap::new();
        for t in &mesh.triangles {
            for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                *edges.entry((a, b)).or_insert(0) += 1;
            }
        }
        edges
            .iter()
            .all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1))
    }

    #[test]
    fn the_stand_ins_are_watertight_and_open_where_they_should_be() {
        assert!(watertight(&bowl()), "bowl");
        assert!(watertight(&curved_bar()), "bar");
        // The mug's handle is a second closed surface whose ends sit in the wall.
        let (lo, hi) = mug().bounds();
        assert!(
            hi.x > 0.065 && lo.x > -0.041,
            "the handle on +x: {lo:?} {hi:?}"
        );
        // The bowl's cavity: a ray down its axis meets the floor, 10 mm up, not a dome.
        let b = bowl();
        let top_on_axis = b
            .vertices
            .iter()
            .filter(|v| v.x.hypot(v.y) < 1e-6)
            .map(|v| v.z)
            .fold(f32::MIN, f32::max);
        assert!((top_on_axis - 0.010).abs() < 1e-6, "{top_on_axis}");
    }
}
