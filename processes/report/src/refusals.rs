//! The commands the driver refused (`refusals.jsonl`), by cause: how much of the search went
//! to poses the hand, or the arm carrying it, could not take, and which hold tests the arm
//! could not carry out.

use std::collections::BTreeMap;

use glance_runtime::RunFolder;
use glance_runtime::json_lines::JsonLinesError;
use glance_runtime::refusal_log::{Cause, RefusalLine, RefusalLog};
use glance_trials::TrialSummary;

/// The refusals of a run, counted.
#[derive(Debug, Clone, PartialEq)]
pub struct RefusalSummary {
    /// The search's attempts over every trial.
    pub attempts: u32,
    /// Per cause with any: refused search attempts, refused hold-test steps.
    pub causes: Vec<(Cause, u32, u32)>,
}

/// The counts of `lines`, one per command (a restarted driver may have written one twice),
/// for `trials` (each trial and the attempts of its search); an attempt beyond its trial's
/// search is a hold test's. None without refusals.
pub fn summarise(lines: &[RefusalLine], trials: &[(u32, u32)]) -> Option<RefusalSummary> {
    let unique: BTreeMap<_, _> = lines
        .iter()
        .map(|l| ((l.trial, l.attempt, l.step), l))
        .collect();
    if unique.is_empty() {
        return None;
    }
    let searched = |trial: u32| trials.iter().find(|t| t.0 == trial).map_or(0, |t| t.1);
    let causes = Cause::ALL
        .into_iter()
        .map(|cause| {
            let of: Vec<_> = unique.values().filter(|l| l.cause == cause).collect();
            let search = of.iter().filter(|l| l.attempt <= searched(l.trial)).count() as u32;
            (cause, search, of.len() as u32 - search)
        })
        .filter(|&(_, search, holds)| search + holds > 0)
        .collect();
    Some(RefusalSummary {
        attempts: trials.iter().map(|t| t.1).sum(),
        causes,
    })
}

/// The summary of a run folder's `refusals.jsonl`; None when the driver refused nothing.
pub fn read(
    folder: &RunFolder,
    trials: &[TrialSummary],
) -> Result<Option<RefusalSummary>, JsonLinesError> {
    let searched: Vec<(u32, u32)> = trials.iter().map(|t| (t.trial, t.attempts)).collect();
    Ok(summarise(&RefusalLog::read(&folder.refusals())?, &searched))
}

/// The report's section on the refusals.
pub fn markdown(s: &RefusalSummary) -> String {
    let mut out = String::from(
        "\n## Refused commands\n\n\
         Commands the driver refused, by cause ([refusals.jsonl](refusals.jsonl) has each with \
         its reason): the hand would start inside the table or the object (`hand`); the arm \
         cannot put the wrist there (`arm-reach`); a link of the arm would be inside the table \
         or the object (`arm-collision`); the arm could not follow a lift's or a shake's path \
         to its end (`arm-path`). A refused search attempt scores below any miss, so the \
         search learns to leave such poses.\n\n\
         | cause | search attempts | share of the search | hold-test steps |\n\
         |---|---:|---:|---:|\n",
    );
    for (cause, search, holds) in &s.causes {
        let share = 100.0 * f64::from(*search) / f64::from(s.attempts.max(1));
        out.push_str(&format!(
            "| {} | {search} | {share:.1} % | {holds} |\n",
            cause.label()
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(trial: u32, attempt: u32, step: u32, cause: Cause) -> RefusalLine {
        RefusalLine {
            trial,
            attempt,
            step,
            mode: "close-guarded".into(),
            cause,
            reason: "why".into(),
        }
    }

    #[test]
    fn refusals_are_counted_once_per_command_and_hold_tests_apart() {
        let lines = [
            line(1, 2, 1, Cause::ArmReach),
            line(1, 2, 1, Cause::ArmReach),
            line(1, 5, 1, Cause::Hand),
            line(1, 12, 3, Cause::ArmPath),
        ];
        let s = summarise(&lines, &[(1, 10)]).unwrap();
        assert_eq!(s.attempts, 10);
        assert_eq!(
            s.causes,
            vec![
                (Cause::Hand, 1, 0),
                (Cause::ArmReach, 1, 0),
                (Cause::ArmPath, 0, 1)
            ]
        );
        let text = markdown(&s);
        assert!(text.contains("| arm-reach | 1 | 10.0 % | 0 |"), "{text}");
        assert_eq!(summarise(&[], &[]), None);
    }
}
