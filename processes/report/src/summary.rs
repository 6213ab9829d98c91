//! `summary.json`: the trials of a run with their GPIS evolution.

use glance_runtime::RunFolder;
use glance_trials::TrialSummary;

/// Writes `summary.json` into the run folder.
pub fn write_summary(folder: &RunFolder, trials: &[TrialSummary]) -> std::io::Result<()> {
    let text = serde_json::to_string_pretty(&serde_json::json!({ "trials": trials }))
        .expect("summaries serialise");
    std::fs::write(folder.summary(), text)
}
