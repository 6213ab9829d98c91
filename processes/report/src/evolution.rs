//! How touch changed the shape model over a trial: the GPIS rebuilt from its trial log after
//! chosen attempts, each snapshot's mesh, mean variance and distance to the true surface.

use std::path::PathBuf;

use glance_gpis::trial_log::{Entry, TrialLog};
use glance_gpis::{GpisConfig, SurfaceDistance, SurfaceMesh, Tracker, extract, surface_distance};
use glance_runtime::RunFolder;
use glance_trials::summary::Evolution;
use parry3d::shape::TriMesh;

use super::ReportError;

/// The true surface of the trial's object, when the driver left one.
pub struct Truth {
    pub path: PathBuf,
    pub vertices: Vec<[f64; 3]>,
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
        let options = tobj::LoadOptions {
            triangulate: true,
            single_index: true,
            ..Default::default()
        };
        let (models, _) = tobj::load_obj(&path, &options).map_err(|e| ReportError::Truth {
            path: path.clone(),
            detail: e.to_string(),
        })?;
        let mut vertices = Vec::new();
        let mut triangles = Vec::new();
        for model in &models {
            let base = vertices.len() as u32;
            let m = &model.mesh;
            vertices.extend(
                m.positions
                    .chunks_exact(3)
                    .map(|p| [f64::from(p[0]), f64::from(p[1]), f64::from(p[2])]),
            );
            triangles.extend(
                m.indices
                    .chunks_exact(3)
                    .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
            );
        }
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
    pub attempt: u32,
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
    let path = TrialLog::path_for(&folder.gpis(), trial);
    let entries = TrialLog::read(&path)?;
    let logged: Vec<u32> = entries
        .iter()
        .filter_map(|e| match e {
            Entry::Attempt { attempt, .. } if *attempt <= attempts => Some(*attempt),
            _ => None,
        })
        .collect();
    let wanted = picked(&logged, pick);
    let mut tracker = Tracker::new(config, None);
    let mut contacts = Vec::new();
    let mut out = Vec::new();
    for entry in &entries {
        tracker
            .replay_entries(std::slice::from_ref(entry))
            .map_err(|e| ReportError::Model {
                path: path.clone(),
                detail: e.to_string(),
            })?;
        let Entry::Attempt {
            attempt,
            contacts: touched,
            ..
        } = entry
        else {
            continue;
        };
        contacts.extend_from_slice(touched);
        if !wanted.contains(attempt) || out.iter().any(|s: &Snapshot| s.attempt == *attempt) {
            continue;
        }
        let Some(model) = tracker.model() else {
            continue;
        };
        let mesh = extract(model, config.mesh_grid);
        let distance = match truth {
            Some(t) if !mesh.triangles.is_empty() => Some(surface_distance(&mesh, &t.mesh)?),
            _ => None,
        };
        out.push(Snapshot {
            attempt: *attempt,
            mesh,
            distance,
            contacts: contacts.clone(),
        });
    }
    Ok(out)
}

/// The paper's GPIS evolution of a trial from its first and last snapshot; `None` without
/// snapshots.
pub fn evolution_of(snapshots: &[Snapshot]) -> Option<Evolution> {
    let (first, last) = (snapshots.first()?, snapshots.last()?);
    let h = |s: &Snapshot| s.distance.map(|d| d.hausdorff);
    Some(Evolution::new(
        (first.attempt, last.attempt),
        (h(first), h(last)),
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
