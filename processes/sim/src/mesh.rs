//! Closed triangle meshes of primitives (outward winding) and OBJ loading.

use std::f32::consts::TAU;
use std::path::Path;

use nalgebra::Isometry3;
/// The point type of the meshes (rapier's, single precision).
pub use rapier3d::math::Vector;

use crate::error::SimError;

/// A triangle mesh: vertices in metres and counter-clockwise (outward) triangles.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    /// Vertices, metres.
    pub vertices: Vec<Vector>,
    /// Triangles as indices into `vertices`.
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// Appends another mesh (the parts of a composite object).
    pub fn append(&mut self, other: &Mesh) {
        let base = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.triangles
            .extend(other.triangles.iter().map(|t| t.map(|i| i + base)));
    }

    /// Axis-aligned bounds (min, max).
    pub fn bounds(&self) -> (Vector, Vector) {
        self.vertices.iter().fold(
            (Vector::splat(f32::MAX), Vector::splat(f32::MIN)),
            |(lo, hi), v| (lo.min(*v), hi.max(*v)),
        )
    }

    /// Writes the mesh as OBJ (metres, 1-based indices): the ground truth a report compares
    /// the shape model with.
    pub fn write_obj(&self, path: &Path, pose: &Isometry3<f64>) -> std::io::Result<()> {
        use std::io::Write;
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir)?;
        }
        let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
        writeln!(out, "# Glance ground truth, world frame, metres")?;
        for v in &self.vertices {
            let p = pose * nalgebra::Point3::new(f64::from(v.x), f64::from(v.y), f64::from(v.z));
            writeln!(out, "v {} {} {}", p.x as f32, p.y as f32, p.z as f32)?;
        }
        for t in &self.triangles {
            writeln!(out, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1)?;
        }
        out.flush()
    }

    /// The box from `min` to `max`.
    pub fn cuboid(min: Vector, max: Vector) -> Mesh {
        let corner = |i: u32| {
            Vector::new(
                if i & 1 == 0 { min.x } else { max.x },
                if i & 2 == 0 { min.y } else { max.y },
                if i & 4 == 0 { min.z } else { max.z },
            )
        };
        let quads = [
            [0, 2, 3, 1], // -z
            [4, 5, 7, 6], // +z
            [0, 1, 5, 4], // -y
            [2, 6, 7, 3], // +y
            [0, 4, 6, 2], // -x
            [1, 3, 7, 5], // +x
        ];
        Mesh {
            vertices: (0..8).map(corner).collect(),
            triangles: quads
                .iter()
                .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
                .collect(),
        }
    }

    /// An upright elliptic cylinder from `z0` to `z1` with semi-axes `rx`, `ry` about
    /// (`cx`, `cy`), with `segments` sides.
    pub fn cylinder(cx: f32, cy: f32, rx: f32, ry: f32, z0: f32, z1: f32, segments: u32) -> Mesh {
        let mut vertices = Vec::with_capacity(2 * segments as usize + 2);
        for z in [z0, z1] {
            for i in 0..segments {
                let a = TAU * i as f32 / segments as f32;
                vertices.push(Vector::new(cx + rx * a.cos(), cy + ry * a.sin(), z));
            }
        }
        let (bottom, top) = (2 * segments, 2 * segments + 1);
        vertices.push(Vector::new(cx, cy, z0));
        vertices.push(Vector::new(cx, cy, z1));
        let mut triangles = Vec::with_capacity(4 * segments as usize);
        for i in 0..segments {
            let j = (i + 1) % segments;
            let (bi, bj, ti, tj) = (i, j, segments + i, segments + j);
            triangles.push([bi, bj, tj]);
            triangles.push([bi, tj, ti]);
            triangles.push([bottom, bj, bi]);
            triangles.push([top, ti, tj]);
        }
        Mesh {
            vertices,
            triangles,
        }
    }

    /// A UV sphere with `rings` latitude bands and `2 * rings` longitude segments.
    pub fn sphere(centre: Vector, radius: f32, rings: u32) -> Mesh {
        let segments = 2 * rings;
        let mut vertices = vec![centre + Vector::new(0.0, 0.0, -radius)];
        for r in 1..rings {
            let polar = std::f32::consts::PI * r as f32 / rings as f32;
            let (z, rho) = (-radius * polar.cos(), radius * polar.sin());
            for s in 0..segments {
                let a = TAU * s as f32 / segments as f32;
                vertices.push(centre + Vector::new(rho * a.cos(), rho * a.sin(), z));
            }
        }
        let north = vertices.len() as u32;
        vertices.push(centre + Vector::new(0.0, 0.0, radius));
        let ring = |r: u32, s: u32| 1 + (r - 1) * segments + s % segments;
        let mut triangles = Vec::new();
        for s in 0..segments {
            triangles.push([0, ring(1, s + 1), ring(1, s)]);
            triangles.push([north, ring(rings - 1, s), ring(rings - 1, s + 1)]);
        }
        for r in 1..rings - 1 {
            for s in 0..segments {
                let (a, b, c, d) = (
                    ring(r, s),
                    ring(r, s + 1),
                    ring(r + 1, s),
                    ring(r + 1, s + 1),
                );
                triangles.push([a, b, d]);
                triangles.push([a, d, c]);
            }
        }
        Mesh {
            vertices,
            triangles,
        }
    }

    /// A surface of revolution about the z axis: `profile` is a polyline of (r, z) points
    /// walked with the solid on its left (counter-clockwise in the r-z plane), turned through
    /// `sweep` radians from the +x axis in `segments` steps. A full turn (TAU) is closed where
    /// the profile starts and ends on the axis (r = 0, a pole); a partial turn is closed by
    /// fan caps, so its profile must be a closed convex polygon off the axis.
    pub fn lathe(profile: &[[f32; 2]], sweep: f32, segments: u32) -> Mesh {
        let full = (sweep - TAU).abs() < 1e-6;
        let columns = if full { segments } else { segments + 1 };
        let mut vertices = Vec::new();
        // Per profile point: its first vertex and whether it is a pole (one vertex) or a
        // column (one per step); a closed profile's last point is its first.
        let closed = profile.len() > 2 && profile.first() == profile.last();
        let mut index: Vec<(u32, bool)> = Vec::with_capacity(profile.len());
        for (k, &[r, z]) in profile.iter().enumerate() {
            if closed && k == profile.len() - 1 {
                index.push(index[0]);
            } else if r <= 0.0 {
                index.push((vertices.len() as u32, true));
                vertices.push(Vector::new(0.0, 0.0, z));
            } else {
                index.push((vertices.len() as u32, false));
                for s in 0..columns {
                    let a = sweep * s as f32 / segments as f32;
                    vertices.push(Vector::new(r * a.cos(), r * a.sin(), z));
                }
            }
        }
        let at = |k: usize, s: u32| -> u32 {
            match index[k] {
                (first, false) => first + if full { s % segments } else { s },
                (pole, true) => pole,
            }
        };
        let mut triangles = Vec::new();
        for k in 0..profile.len() - 1 {
            for s in 0..segments {
                let (a, b, c, d) = (at(k, s), at(k, s + 1), at(k + 1, s), at(k + 1, s + 1));
                if !index[k].1 {
                    triangles.push([a, b, d]);
                }
                if !index[k + 1].1 {
                    triangles.push([a, d, c]);
                }
            }
        }
        if !full {
            // The start cap faces -y at angle 0, the end cap faces the other way.
            let n = profile.len() as u32 - 1;
            for k in 1..n - 1 {
                let (o, p, q) = (0, k as usize, k as usize + 1);
                triangles.push([at(o, 0), at(p, 0), at(q, 0)]);
                triangles.push([at(o, segments), at(q, segments), at(p, segments)]);
            }
        }
        Mesh {
            vertices,
            triangles,
        }
    }

    /// All shapes of an OBJ file as one mesh, in the file's units (metres expected).
    pub fn load_obj(path: &Path) -> Result<Mesh, SimError> {
        Ok(Self::from_obj(glance_mesh::load_obj(path)?))
    }

    /// The mesh of parsed OBJ geometry.
    pub fn from_obj(obj: glance_mesh::ObjMesh) -> Mesh {
        Mesh {
            vertices: obj.vertices.into_iter().map(Vector::from).collect(),
            triangles: obj.triangles,
        }
    }

    /// Moves the mesh so its bounding box is centred on the z axis and its lowest point
    /// touches z = 0: standing on the table at the origin, whatever the file's coordinates.
    pub fn place_on_table(&mut self) {
        let (lo, hi) = self.bounds();
        let shift = Vector::new(-(lo.x + hi.x) / 2.0, -(lo.y + hi.y) / 2.0, -lo.z);
        for v in &mut self.vertices {
            *v += shift;
        }
    }

    /// Moves every vertex by `pose`.
    pub fn transform(&mut self, pose: &Isometry3<f64>) {
        for v in &mut self.vertices {
            let p = pose * nalgebra::Point3::new(f64::from(v.x), f64::from(v.y), f64::from(v.z));
            *v = Vector::new(p.x as f32, p.y as f32, p.z as f32);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Signed volume by the divergence theorem: positive for outward winding.
    fn volume(mesh: &Mesh) -> f32 {
        mesh.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| mesh.vertices[i as usize]);
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }

    #[test]
    fn primitives_are_closed_outward_meshes_of_the_right_volume() {
        let cube = Mesh::cuboid(Vector::ZERO, Vector::new(0.1, 0.2, 0.3));
        assert!((volume(&cube) - 0.006).abs() < 1e-6);
        let can = Mesh::cylinder(0.0, 0.0, 0.0375, 0.0375, 0.0, 0.242, 128);
        let exact = std::f32::consts::PI * 0.0375f32.powi(2) * 0.242;
        assert!((volume(&can) / exact - 1.0).abs() < 1e-3);
        let ball = Mesh::sphere(Vector::new(0.0, 0.0, 0.048), 0.048, 32);
        let exact = 4.0 / 3.0 * std::f32::consts::PI * 0.048f32.powi(3);
        assert!(
            (volume(&ball) / exact - 1.0).abs() < 0.01,
            "{}",
            volume(&ball)
        );
        // A lathed cylinder (poles at both ends) and a half ring with caps.
        let turned = Mesh::lathe(
            &[[0.0, 0.0], [0.05, 0.0], [0.05, 0.1], [0.0, 0.1]],
            TAU,
            256,
        );
        let exact = std::f32::consts::PI * 0.05f32.powi(2) * 0.1;
        assert!(
            (volume(&turned) / exact - 1.0).abs() < 1e-3,
            "{}",
            volume(&turned)
        );
        let square = [
            [0.04, 0.0],
            [0.06, 0.0],
            [0.06, 0.02],
            [0.04, 0.02],
            [0.04, 0.0],
        ];
        let half = Mesh::lathe(&square, std::f32::consts::PI, 256);
        let exact = std::f32::consts::PI / 2.0 * (0.06f32.powi(2) - 0.04f32.powi(2)) * 0.02;
        assert!(
            (volume(&half) / exact - 1.0).abs() < 1e-3,
            "{}",
            volume(&half)
        );
    }
}
