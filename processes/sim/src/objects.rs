//! The test objects (docs/design.md, section 4) as triangle meshes with masses, standing on the
//! table at the origin (base at z = 0): the four with YCB scans from those scans (built into
//! the program, `configs/objects/ycb/`), the other seven generated (four of them the stand-ins
//! of `generated`: a bowl, a mug, a curved bar and a heavy drill-like tool), plus any OBJ mesh
//! loaded from a file.

use std::path::Path;

use rapier3d::math::Vector;
use rapier3d::prelude::SharedShape;

use crate::config::{Placement, SimConfig};
use crate::error::SimError;
use crate::mesh::Mesh;

/// Names of the built-in objects.
pub const BUILTIN: [&str; 11] = [
    "chips_can",
    "pitcher",
    "bleach_cleanser",
    "softball",
    "wood_block",
    "book",
    "toy_robot",
    "bowl",
    "mug",
    "curved_bar",
    "drill",
];

/// Builds a generated object's surface.
type Surface = fn() -> Mesh;

/// The generated objects with a cavity or lying flat (`generated`): name, surface, mass (kg).
const STAND_INS: [(&str, Surface, f32); 3] = [
    ("bowl", crate::generated::bowl, 0.3),
    ("mug", crate::generated::mug, 0.3),
    ("curved_bar", crate::generated::curved_bar, 0.066),
];

/// One object: its parts (convex for the generated ones), whole mesh and mass.
#[derive(Debug, Clone)]
pub struct ObjectModel {
    /// Its name.
    pub name: String,
    /// The exact surface: for camera rays and as ground truth.
    pub mesh: Mesh,
    /// Convex pieces for the dynamic body (the generated objects are unions of convex parts).
    parts: Vec<Mesh>,
    /// Its mass, kilograms.
    pub mass_kg: f32,
}

const SEGMENTS: u32 = 64;

/// The built-in objects that are YCB scans: name, the OBJ text, the YCB mass (kg).
const SCANS: [(&str, &str, f32); 4] = [
    (
        "pitcher",
        include_str!("../../../configs/objects/ycb/pitcher_base.obj"),
        0.178,
    ),
    (
        "bleach_cleanser",
        include_str!("../../../configs/objects/ycb/bleach_cleanser.obj"),
        1.131,
    ),
    (
        "wood_block",
        include_str!("../../../configs/objects/ycb/wood_block.obj"),
        0.729,
    ),
    (
        "softball",
        include_str!("../../../configs/objects/ycb/softball.obj"),
        0.191,
    ),
];

fn v(x: f32, y: f32, z: f32) -> Vector {
    Vector::new(x, y, z)
}

fn centred_box(wx: f32, wy: f32, z0: f32, z1: f32) -> Mesh {
    Mesh::cuboid(v(-wx / 2.0, -wy / 2.0, z0), v(wx / 2.0, wy / 2.0, z1))
}

impl ObjectModel {
    fn from_parts(name: &str, parts: Vec<Mesh>, mass_kg: f32) -> Self {
        let mut mesh = Mesh::default();
        for p in &parts {
            mesh.append(p);
        }
        Self {
            name: name.to_owned(),
            mesh,
            parts,
            mass_kg,
        }
    }

    /// An object that is one convex mesh (a canonical test shape), with its mass.
    pub fn convex(name: &str, mesh: Mesh, mass_kg: f32) -> Self {
        Self::from_parts(name, vec![mesh], mass_kg)
    }

    /// The object of that name: an OBJ mesh of `config`'s objects, else a built-in one.
    pub fn named(name: &str, config: &SimConfig) -> Result<Self, SimError> {
        match config.objects.get(name) {
            Some(m) => Self::from_obj(name, &m.mesh, m.mass_kg, m.pose.as_ref()),
            None => Self::builtin(name),
        }
    }

    /// A built-in object by name (see [`BUILTIN`]).
    pub fn builtin(name: &str) -> Result<Self, SimError> {
        // One surface on the table, its body a convex decomposition of it.
        let on_table = |mut mesh: Mesh, mass_kg: f32| {
            mesh.place_on_table();
            Self {
                name: name.to_owned(),
                mesh,
                parts: Vec::new(),
                mass_kg,
            }
        };
        if let Some((_, text, mass)) = SCANS.iter().find(|(n, _, _)| *n == name) {
            let path = std::path::PathBuf::from(format!("configs/objects/ycb/{name}.obj"));
            let mesh = Mesh::from_obj(glance_mesh::parse_obj(&path, text)?);
            return Ok(on_table(mesh, *mass));
        }
        if let Some((_, surface, mass)) = STAND_INS.iter().find(|(n, _, _)| *n == name) {
            return Ok(on_table(surface(), *mass));
        }
        let parts = match name {
            "chips_can" => vec![Mesh::cylinder(
                0.0, 0.0, 0.0375, 0.0375, 0.0, 0.242, SEGMENTS,
            )],
            "book" => vec![centred_box(0.155, 0.03, 0.0, 0.23)],
            // Legs, torso, head and arms: 120 x 80 x 200 mm.
            "toy_robot" => vec![
                Mesh::cuboid(v(-0.04, -0.02, 0.0), v(-0.005, 0.02, 0.08)),
                Mesh::cuboid(v(0.005, -0.02, 0.0), v(0.04, 0.02, 0.08)),
                centred_box(0.08, 0.08, 0.08, 0.15),
                centred_box(0.05, 0.05, 0.15, 0.20),
                Mesh::cuboid(v(-0.06, -0.015, 0.09), v(-0.04, 0.015, 0.15)),
                Mesh::cuboid(v(0.04, -0.015, 0.09), v(0.06, 0.015, 0.15)),
            ],
            "drill" => crate::generated::drill_parts(),
            other => {
                return Err(SimError::UnknownObject {
                    name: other.to_owned(),
                    known: BUILTIN.join(", "),
                });
            }
        };
        let mass = match name {
            "chips_can" => 0.205,
            "book" => 0.45,
            "drill" => 0.9,
            _ => 0.3,
        };
        Ok(Self::from_parts(name, parts, mass))
    }

    /// An object from an OBJ file (metres, z up) with the given mass, placed centred on the
    /// table at the origin and resting on it, or at `pose` (the file's coordinates moved by
    /// it) when given; its dynamic body is a convex decomposition of the mesh.
    pub fn from_obj(
        name: &str,
        path: &Path,
        mass_kg: f32,
        pose: Option<&Placement>,
    ) -> Result<Self, SimError> {
        if !(mass_kg.is_finite() && mass_kg > 0.0) {
            return Err(SimError::Mesh(glance_mesh::ObjError {
                path: path.to_owned(),
                reason: format!("mass {mass_kg} kg must be a positive number"),
            }));
        }
        let mut mesh = Mesh::load_obj(path)?;
        match pose {
            Some(p) => mesh.transform(&p.isometry()),
            None => mesh.place_on_table(),
        }
        Ok(Self {
            name: name.to_owned(),
            mesh,
            parts: Vec::new(),
            mass_kg,
        })
    }

    /// The collision shape of the dynamic body: the convex parts, or a convex decomposition
    /// of the mesh when the parts are not known.
    pub fn body_shape(&self) -> Result<SharedShape, SimError> {
        let shapes: Option<Vec<_>> = self
            .parts
            .iter()
            .map(|p| {
                SharedShape::convex_hull(&p.vertices).map(|s| (rapier3d::math::Pose::IDENTITY, s))
            })
            .collect();
        match shapes {
            Some(s) if !s.is_empty() => Ok(SharedShape::compound(s)),
            Some(_) => Ok(SharedShape::convex_decomposition(
                &self.mesh.vertices,
                &self.mesh.triangles,
            )),
            None => Err(SimError::Shape {
                object: self.name.clone(),
                reason: "a part has no convex hull (flat or degenerate)".into(),
            }),
        }
    }

    /// The exact surface as a parry triangle mesh (for rays and ground truth).
    pub fn trimesh(&self) -> Result<SharedShape, SimError> {
        SharedShape::trimesh(self.mesh.vertices.clone(), self.mesh.triangles.clone()).map_err(|e| {
            SimError::Shape {
                object: self.name.clone(),
                reason: format!("invalid triangle mesh: {e}"),
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_objects_have_the_design_dimensions() {
        let size = |name: &str| {
            let (lo, hi) = ObjectModel::builtin(name).unwrap().mesh.bounds();
            let d = hi - lo;
            assert!(lo.z.abs() < 1e-6, "{name} stands on the table");
            assert!(
                (lo.x + hi.x).abs() < 1e-6 && (lo.y + hi.y).abs() < 1e-6,
                "{name} centred"
            );
            [d.x, d.y, d.z].map(|x| (x * 1000.0).round())
        };
        assert_eq!(size("chips_can"), [75.0, 75.0, 242.0]);
        assert_eq!(size("toy_robot"), [120.0, 80.0, 200.0]);
        // The scans, with the YCB list's sizes.
        assert_eq!(size("wood_block"), [104.0, 103.0, 206.0]);
        assert_eq!(size("softball"), [95.0, 96.0, 95.0]);
        assert_eq!(size("bleach_cleanser"), [102.0, 68.0, 251.0]);
        assert_eq!(size("pitcher"), [149.0, 145.0, 242.0]);
        assert_eq!(size("bowl"), [150.0, 150.0, 55.0]);
        assert_eq!(size("mug"), [111.0, 80.0, 95.0]);
        assert_eq!(size("curved_bar")[2], 34.0);
        assert_eq!(size("drill"), [220.0, 70.0, 210.0]);
        for name in BUILTIN {
            let object = ObjectModel::builtin(name).unwrap();
            assert!(
                object.body_shape().is_ok() && object.trimesh().is_ok(),
                "{name}"
            );
        }
        let err = ObjectModel::builtin("teapot").unwrap_err().to_string();
        assert!(err.contains("teapot") && err.contains("chips_can"), "{err}");
    }

    #[test]
    fn the_drills_weight_sits_ahead_of_its_handle_and_over_its_foot() {
        let drill = ObjectModel::builtin("drill").unwrap();
        let com = drill.body_shape().unwrap().mass_properties(1.0).local_com;
        // The handle's axis is at x = -75 mm, the foot runs from -110 to -10 mm.
        assert!((com.x + 0.075) > 0.04, "{com:?}");
        assert!(com.x > -0.11 && com.x < -0.01, "stands: {com:?}");
        assert!(com.z > 0.13 && com.z < 0.15, "{com:?}");
    }
}
