//! The outcome of each check and the report that prints them.

use std::fmt;

/// One check of the contract: its name, whether the driver passed it, and what was seen.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Verdict {
    /// The check's name, as the report prints it.
    pub check: &'static str,
    /// Whether the driver kept this part of the contract.
    pub passed: bool,
    /// What was seen: the measurement on a pass, the broken rule on a failure.
    pub detail: String,
}

impl Verdict {
    /// A passed check.
    pub fn pass(check: &'static str, detail: impl Into<String>) -> Self {
        Self {
            check,
            passed: true,
            detail: detail.into(),
        }
    }

    /// A failed check.
    pub fn fail(check: &'static str, detail: impl Into<String>) -> Self {
        Self {
            check,
            passed: false,
            detail: detail.into(),
        }
    }

    /// `pass` when `ok`, else `fail`, with the same detail.
    pub fn of(check: &'static str, ok: bool, detail: impl Into<String>) -> Self {
        if ok {
            Self::pass(check, detail)
        } else {
            Self::fail(check, detail)
        }
    }
}

/// Every check run against one driver, in the order run.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Report {
    /// The verdicts.
    pub verdicts: Vec<Verdict>,
}

impl Report {
    /// Whether every check passed (and at least one ran).
    pub fn passed(&self) -> bool {
        !self.verdicts.is_empty() && self.verdicts.iter().all(|v| v.passed)
    }

    /// The verdict of the check named `check`, if it ran.
    pub fn get(&self, check: &str) -> Option<&Verdict> {
        self.verdicts.iter().find(|v| v.check == check)
    }

    pub(crate) fn push(&mut self, verdict: Verdict) -> bool {
        let passed = verdict.passed;
        self.verdicts.push(verdict);
        passed
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let width = self
            .verdicts
            .iter()
            .map(|v| v.check.len())
            .max()
            .unwrap_or(0);
        for v in &self.verdicts {
            let mark = if v.passed { "pass" } else { "FAIL" };
            writeln!(f, "{mark}  {:<width$}  {}", v.check, v.detail)?;
        }
        let failed = self.verdicts.iter().filter(|v| !v.passed).count();
        write!(
            f,
            "{} of {} checks passed",
            self.verdicts.len() - failed,
            self.verdicts.len()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_report_passes_only_when_every_check_did() {
        let mut report = Report::default();
        assert!(!report.passed(), "an empty report proves nothing");
        report.push(Verdict::pass("ready", "in 12 ms"));
        assert!(report.passed());
        report.push(Verdict::fail("reply to close-guarded", "no reply in 2 s"));
        assert!(!report.passed());
        let text = report.to_string();
        assert!(
            text.contains("FAIL  reply to close-guarded  no reply in 2 s"),
            "{text}"
        );
        assert!(text.ends_with("1 of 2 checks passed"), "{text}");
        assert_eq!(report.get("ready").map(|v| v.passed), Some(true));
    }
}
