//! The paper's Fig. 2a and 2c from the experiment's Table I trials: per object and method, the
//! best PFC so far and the stable grasps found so far against the attempt, mean and one-sd
//! band over the trials.

use glance_report::progress_curves::{ProgressCurves, bands, running};
use glance_trials::{ResultLine, TrialSpec};
use shared_types::{Method, STABLE_PFC};

/// The two figures: best PFC so far, and stable grasps so far. `attempts_of` gives a Table I
/// trial's result lines (none for a trial that has not finished).
pub fn curves<'a>(
    objects: &[String],
    methods: &[Method],
    table: &[TrialSpec],
    attempts_of: impl Fn(&TrialSpec) -> Option<&'a [ResultLine]>,
) -> [ProgressCurves; 2] {
    let figure = |title: &str, y_desc: &str, count_above: Option<f64>| ProgressCurves {
        title: title.into(),
        y_desc: y_desc.into(),
        // A best PFC is at most 1; a count has no ceiling.
        y_max: count_above.is_none().then_some(1.0),
        panels: objects
            .iter()
            .map(|object| {
                let per_method = methods
                    .iter()
                    .filter_map(|&method| {
                        let runs: Vec<Vec<f64>> = table
                            .iter()
                            .filter(|s| &s.object == object && s.method == method)
                            .filter_map(|s| {
                                let pfc: Vec<f64> = attempts_of(s)?
                                    .iter()
                                    .filter(|l| l.trial == s.trial && l.is_attempt())
                                    .map(|l| l.pfc)
                                    .collect();
                                Some(running(&pfc, count_above))
                            })
                            .collect();
                        (!runs.is_empty()).then(|| (method, bands(&runs)))
                    })
                    .collect();
                (object.clone(), per_method)
            })
            .collect(),
    };
    [
        figure(
            "best PFC so far against the attempt (mean and one sd over trials)",
            "best PFC",
            None,
        ),
        figure(
            &format!(
                "stable grasps (PFC > {STABLE_PFC}) found so far against the attempt (mean and one sd over trials)"
            ),
            "stable grasps",
            Some(STABLE_PFC),
        ),
    ]
}
