//! How touch changed the shape model over a trial: the GPIS rebuilt from its trial log after
//! chosen attempts, each snapshot's mesh, mean variance and distance to the true surface.

use std::path::PathBuf;

use glance_gpis::trial_log::{self, TrialLog};
use glance_gpis::{GpisConfig, SurfaceDistance, SurfaceMesh, Tracker, extract, surface_distance};
use glance_runtime::RunFolder;
use glance_trials::summary::{Accuracy, Evolution};
use parry3d::shape::TriMesh;

use super::ReportError;

/// The true surface of the trial's object, when the driver left one.
pub struct Truth {
    /// The OBJ file.
    pub path: PathBuf,
    /// Vertices, metres, world frame.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles as indices into `vertices`.
    pub triangles: Vec<[u32; 3]>,
    mesh: TriMesh,
}

impl Truth {
    /// Reads `truth/<object>.obj` of the run folder; `None` when the driver wrote none.
    pub fn load(folder: &RunFolder, object: &str) -> Result<Option<Self>, ReportError> {
        let path = folder.truth_mesh(object);
        if !path.exists() {
            return Ok(None);
        }
        let obj = glance_mesh::load_obj(&path).map_err(|e| ReportError::Truth {
            path: path.clone(),
            detail: e.reason,
        })?;
        let vertices: Vec<[f64; 3]> = obj.vertices.iter().map(|v| v.map(f64::from)).collect();
        let triangles = obj.triangles;
        let mesh =
            glance_gpis::trimesh("the true surface", &vertices, &triangles).map_err(|e| {
                ReportError::Truth {
                    path: path.clone(),
                    detail: e.to_string(),
                }
            })?;
        Ok(Some(Self {
            path,
            vertices,
            triangles,
            mesh,
        }))
    }
}

/// The model after one attempt.
pub struct Snapshot {
    /// The attempt the model is taken after.
    pub attempt: u32,
    /// The model's zero level set, with variance per vertex.
    pub mesh: SurfaceMesh,
    /// Against the true surface, when known.
    pub distance: Option<SurfaceDistance>,
    /// Every contact the model had taken in by then.
    pub contacts: Vec<[f64; 3]>,
}

/// The GPIS settings the run used (`gpis/settings.toml`), else the defaults.
pub fn gpis_settings(folder: &RunFolder) -> Result<GpisConfig, ReportError> {
    let path = folder.gpis_settings();
    if !path.exists() {
        return Ok(GpisConfig::default());
    }
    glance_runtime::load_settings(Some(&path)).map_err(ReportError::from)
}

/// Which attempts to take snapshots after, given those in the log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pick {
    /// First and last: enough for the evolution figures.
    Ends,
    /// First, middle and last: for the pictures.
    FirstMiddleLast,
}

fn picked(attempts: &[u32], pick: Pick) -> Vec<u32> {
    let (Some(&first), Some(&last)) = (attempts.first(), attempts.last()) else {
        return Vec::new();
    };
    let mut out = vec![first];
    if pick == Pick::FirstMiddleLast {
        out.push(attempts[(attempts.len() - 1) / 2]);
    }
    out.push(last);
    out.dedup();
    out
}

/// Rebuilds the trial's model from `gpis/trial-<n>.jsonl` after the picked attempts among
/// 1..=`attempts` (the closes of the hold tests come later); empty when the log is missing or
/// holds no attempt.
pub fn snapshots(
    folder: &RunFolder,
    trial: u32,
    attempts: u32,
    config: GpisConfig,
    truth: Option<&Truth>,
    pick: Pick,
) -> Result<Vec<Snapshot>, ReportError> {
    let path = trial_log::path_for(&folder.gpis(), trial);
    let entries = TrialLog::read(&path)?;
    let logged: Vec<u32> = trial_log::logged_attempts(&entries)
        .into_iter()
        .filter(|&a| a <= attempts)
        .collect();
    let wanted = picked(&logged, pick);
    let mut out: Vec<Snapshot> = Vec::new();
    let mut failed = None;
    let mut tracker = Tracker::new(config, None);
    let replayed = tracker.replay_entries(&entries, |tracker, attempt, contacts| {
        if failed.is_some()
            || !wanted.contains(&attempt)
            || out.iter().any(|s| s.attempt == attempt)
        {
            return;
        }
        let Some(model) = tracker.model() else {
            return;
        };
        let mesh = extract(model, config.mesh_grid);
        let distance = match truth {
            Some(t) if !mesh.triangles.is_empty() => match surface_distance(&mesh, &t.mesh) {
                Ok(d) => Some(d),
                Err(e) => {
                    failed = Some(e);
                    return;
                }
            },
            _ => None,
        };
        out.push(Snapshot {
            attempt,
            mesh,
            distance,
            contacts: contacts.to_vec(),
        });
    });
    replayed.map_err(|e| ReportError::Model {
        path: path.clone(),
        detail: e.to_string(),
    })?;
    if let Some(e) = failed {
        return Err(e.into());
    }
    Ok(out)
}

/// A distance to the truth as the summaries carry it.
pub fn accuracy(d: &SurfaceDistance) -> Accuracy {
    let [fscore_2mm, fscore_5mm, fscore_10mm] = d.fscore;
    Accuracy {
        hausdorff_m: d.hausdorff,
        chamfer_m: d.chamfer,
        fscore_2mm,
        fscore_5mm,
        fscore_10mm,
    }
}

/// The paper's GPIS evolution of a trial from its first and last snapshot; `None` without
/// snapshots.
pub fn evolution_of(snapshots: &[Snapshot]) -> Option<Evolution> {
    let (first, last) = (snapshots.first()?, snapshots.last()?);
    let a = |s: &Snapshot| s.distance.as_ref().map(accuracy);
    Some(Evolution::new(
        (first.attempt, last.attempt),
        (a(first), a(last)),
        (first.mesh.mean_variance(), last.mesh.mean_variance()),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn picks_first_middle_and_last_once_each() {
        assert_eq!(picked(&[], Pick::Ends), Vec::<u32>::new());
        assert_eq!(picked(&[4], Pick::FirstMiddleLast), vec![4]);
        assert_eq!(
            picked(&[1, 2, 3, 4, 5], Pick::FirstMiddleLast),
            vec![1, 3, 5]
        );
        assert_eq!(picked(&[1, 2, 3, 4], Pick::Ends), vec![1, 4]);
    }
}
