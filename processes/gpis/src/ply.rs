//! PLY export of a surface mesh with its variance as vertex colour (blue low, red high) and as
//! a `quality` property, readable by MeshLab and Blender.

use std::io::Write;
use std::path::Path;

use crate::mesh::SurfaceMesh;

/// Variance colour, blue (0) to red (1) through purple: the PLY files and the report's
/// pictures share it, so one reads like the other.
pub fn colour(t: f64) -> [u8; 3] {
    let t = t.clamp(0.0, 1.0);
    [
        (255.0 * t).round() as u8,
        0,
        (255.0 * (1.0 - t)).round() as u8,
    ]
}

/// Writes `mesh` as ASCII PLY; colours span the mesh's own variance range.
pub fn write_ply(path: &Path, mesh: &SurfaceMesh) -> std::io::Result<()> {
    let shades = mesh.variance_shades();
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(
        out,
        "ply\nformat ascii 1.0\ncomment Glance GPIS zero level set; quality = variance"
    )?;
    writeln!(out, "element vertex {}", mesh.vertices.len())?;
    writeln!(out, "property float x\nproperty float y\nproperty float z")?;
    writeln!(
        out,
        "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty float quality"
    )?;
    writeln!(
        out,
        "element face {}\nproperty list uchar int vertex_indices\nend_header",
        mesh.triangles.len()
    )?;
    for ((p, &v), &shade) in mesh.vertices.iter().zip(&mesh.variance).zip(&shades) {
        let [r, g, b] = colour(shade);
        writeln!(
            out,
            "{} {} {} {r} {g} {b} {v:e}",
            p[0] as f32, p[1] as f32, p[2] as f32
        )?;
    }
    for t in &mesh.triangles {
        writeln!(out, "3 {} {} {}", t[0], t[1], t[2])?;
    }
    out.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_a_valid_header_and_colours() {
        let mesh = SurfaceMesh {
            vertices: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            triangles: vec![[0, 1, 2]],
            variance: vec![0.0, 0.5, 1.0],
        };
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.ply");
        write_ply(&path, &mesh).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("ply\nformat ascii 1.0\n"));
        assert!(text.contains("element vertex 3") && text.contains("element face 1"));
        assert!(
            text.contains("0 0 0 0 0 255 "),
            "lowest variance is blue:\n{text}"
        );
        assert!(
            text.contains("0 1 0 255 0 0 "),
            "highest variance is red:\n{text}"
        );
        assert!(text.trim_end().ends_with("3 0 1 2"));
    }
}
