//! Triangle meshes from OBJ files: every shape of the file as one mesh, checked (it has
//! triangles, every vertex is finite, every index names a vertex), with errors that name the
//! file and, for a bad vertex, its line. The simulator loads its objects with it and the report
//! the true surfaces the driver left.

#![warn(missing_docs)]

use std::path::{Path, PathBuf};

/// Why an OBJ file gives no usable mesh.
#[derive(Debug, thiserror::Error)]
#[error("{}: {reason}", path.display())]
pub struct ObjError {
    /// The file.
    pub path: PathBuf,
    /// What is wrong with it.
    pub reason: String,
}

/// Vertices (in the file's units) and triangles (indices into them).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ObjMesh {
    /// Vertex positions, in the file's units.
    pub vertices: Vec<[f32; 3]>,
    /// Triangles as indices into `vertices`.
    pub triangles: Vec<[u32; 3]>,
}

/// All shapes of the OBJ file at `path` as one mesh.
pub fn load_obj(path: &Path) -> Result<ObjMesh, ObjError> {
    let text = std::fs::read_to_string(path).map_err(|e| ObjError {
        path: path.to_owned(),
        reason: e.to_string(),
    })?;
    parse_obj(path, &text)
}

/// All shapes of OBJ `text` as one mesh; `path` names it in errors (meshes built into a
/// program have no file to read). Material libraries are not read: only the geometry counts.
pub fn parse_obj(path: &Path, text: &str) -> Result<ObjMesh, ObjError> {
    let bad = |reason: String| ObjError {
        path: path.to_owned(),
        reason,
    };
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let (models, _) = tobj::load_obj_buf(&mut text.as_bytes(), &options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| bad(e.to_string()))?;
    let mut mesh = ObjMesh::default();
    for model in &models {
        let m = &model.mesh;
        let base = mesh.vertices.len() as u32;
        mesh.vertices
            .extend(m.positions.chunks_exact(3).map(|p| [p[0], p[1], p[2]]));
        mesh.triangles.extend(
            m.indices
                .chunks_exact(3)
                .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
        );
    }
    if mesh.triangles.is_empty() {
        return Err(bad("no triangles".into()));
    }
    if mesh.vertices.iter().flatten().any(|c| !c.is_finite()) {
        // The loader renumbers vertices: name the line of the file instead.
        let at = first_non_finite_vertex(text);
        return Err(bad(match at {
            Some((line, k, text)) => format!("line {line}: vertex {k} is not finite: '{text}'"),
            None => "a vertex is not finite".into(),
        }));
    }
    let n = mesh.vertices.len() as u32;
    if let Some(t) = mesh
        .triangles
        .iter()
        .position(|t| t.iter().any(|&i| i >= n))
    {
        return Err(bad(format!("triangle {t} indexes a missing vertex")));
    }
    Ok(mesh)
}

/// The first `v` line of OBJ text with a coordinate that is not a finite number: its line
/// number and vertex number (both from 1, as in the file) and the line.
fn first_non_finite_vertex(text: &str) -> Option<(usize, usize, String)> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| l.trim_start().starts_with("v "))
        .enumerate()
        .find(|(_, (_, l))| {
            l.split_whitespace()
                .skip(1)
                .take(3)
                .any(|c| !c.parse::<f32>().is_ok_and(f32::is_finite))
        })
        .map(|(k, (line, l))| (line + 1, k + 1, l.trim().to_owned()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_obj_files_are_named() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("broken.obj");
        std::fs::write(&path, "v 0 0 0\nv 1 0 0\nf 1 2 3\n").unwrap();
        let err = load_obj(&path).unwrap_err().to_string();
        assert!(err.contains("broken.obj"), "{err}");
        std::fs::write(&path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        assert_eq!(load_obj(&path).unwrap().triangles.len(), 1);
        std::fs::write(
            &path,
            "# two triangles\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 nan\nf 1 2 3\nf 1 2 4\n",
        )
        .unwrap();
        let err = load_obj(&path).unwrap_err().to_string();
        assert!(err.contains("line 5: vertex 4"), "{err}");
    }

    #[test]
    fn the_shapes_of_a_file_become_one_mesh() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("two.obj");
        std::fs::write(
            &path,
            "o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\no b\nv 0 0 1\nv 1 0 1\nv 0 1 1\nf 4 5 6\n",
        )
        .unwrap();
        let mesh = load_obj(&path).unwrap();
        assert_eq!(mesh.vertices.len(), 6);
        assert_eq!(mesh.triangles, [[0, 1, 2], [3, 4, 5]]);
    }
}
