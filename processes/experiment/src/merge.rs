//! `glance experiment merge OUT DIR...`: Table I, the attempts-to-N-grasps study and the
//! report of one experiment from the folders its shards ran in, as if it had run in one.

use std::path::{Path, PathBuf};

use tracing::warn;

use crate::lanes::{ExperimentError, ExperimentOutcome, finished, write_tables};
use crate::plan::{ExperimentPlan, PlanError};

/// Merges the experiment folders `dirs` (shards of one plan, or whole runs of it) into `out`.
/// Refuses folders of different plans; trials no folder finished are listed as missing.
pub fn merge_experiments(
    out: &Path,
    dirs: &[PathBuf],
) -> Result<ExperimentOutcome, ExperimentError> {
    let Some(first_dir) = dirs.first() else {
        return Err(PlanError::Flag {
            flag: "merge",
            value: String::new(),
            problem: "names no experiment folder".into(),
        }
        .into());
    };
    let first = ExperimentPlan::read(first_dir)?;
    let mut shards = Vec::new();
    for dir in dirs {
        if same_folder(dir, out) {
            return Err(PlanError::Flag {
                flag: "merge",
                value: out.display().to_string(),
                problem: "OUT is one of the folders merged; name a new one".into(),
            }
            .into());
        }
        let plan = ExperimentPlan::read(dir)?;
        if let Some(detail) = first.differs_from(&plan) {
            return Err(PlanError::Mismatch {
                path: dir.join("experiment.json").display().to_string(),
                first: first_dir.join("experiment.json").display().to_string(),
                detail,
            }
            .into());
        }
        if plan.shard.is_some() && shards.contains(&plan.shard) {
            warn!(
                "{} runs shard {} again: its trials are taken from the first folder",
                dir.display(),
                plan.shard.map(|s| s.to_string()).unwrap_or_default()
            );
        }
        shards.push(plan.shard);
    }
    std::fs::create_dir_all(out).map_err(|source| ExperimentError::Io {
        path: out.to_owned(),
        source,
    })?;
    let plan = first.sharded(None);
    let folders: Vec<&Path> = dirs.iter().map(PathBuf::as_path).collect();
    let recorded = finished(&folders, &plan)?;
    let mut files =
        String::from("Merged from these experiment folders (each with its plan and lanes):\n\n");
    for (dir, shard) in dirs.iter().zip(&shards) {
        let share = shard.map_or("all trials".into(), |s| format!("shard {s}"));
        files.push_str(&format!("- `{}`: {share}\n", dir.display()));
    }
    write_tables(&plan, out, &recorded, None, &files)
}

fn same_folder(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}
