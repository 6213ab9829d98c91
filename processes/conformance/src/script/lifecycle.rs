//! The driver's life seen from outside: it gets ready, shows the camera the trial's object,
//! and stops on SIGTERM.

use std::time::{Duration, Instant};

use glance_supervisor::child::RunningChild;
use nix::sys::signal::Signal;

use super::{CheckError, Script, TRIAL};
use crate::verdict::{Report, Verdict};

impl Script<'_> {
    pub(super) fn cloud(&self, report: &mut Report) -> Result<Option<Vec<[f64; 3]>>, CheckError> {
        let started = Instant::now();
        self.counterpart
            .start_trial(TRIAL, self.object, self.settings.seed)?;
        let cloud = self.counterpart.cloud(TRIAL, self.settings.reply_timeout)?;
        let faults = self.counterpart.faults(TRIAL)?;
        let verdict = match &cloud {
            Some(points) if !points.is_empty() => Verdict::pass(
                "camera cloud",
                format!("{} points in {:.0?}", points.len(), started.elapsed()),
            ),
            Some(_) => Verdict::fail("camera cloud", "the cloud has no points"),
            None if !faults.is_empty() => Verdict::fail(
                "camera cloud",
                format!("trial/fault instead: {}", faults.join("; ")),
            ),
            None => Verdict::fail(
                "camera cloud",
                format!(
                    "no valid cloud of trial {TRIAL} within {:?} ({} payloads failed \
                     validation; the log above names the field)",
                    self.settings.reply_timeout,
                    self.counterpart.rejected()
                ),
            ),
        };
        let passed = report.push(verdict);
        Ok(cloud.filter(|_| passed))
    }
}

/// Waits for the readiness file, or the driver's early exit.
pub(super) fn ready(child: &mut RunningChild, timeout: Duration) -> Verdict {
    const CHECK: &str = "ready";
    let started = Instant::now();
    while started.elapsed() < timeout {
        if child.is_ready() {
            return Verdict::pass(CHECK, format!("in {:.0?}", started.elapsed()));
        }
        if let Some(status) = child.try_wait() {
            return Verdict::fail(CHECK, format!("exited before it was ready ({status})"));
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    Verdict::fail(CHECK, format!("not ready within {timeout:?}"))
}

/// SIGTERM, then the exit within `timeout`, successful.
pub(super) fn stops_on_sigterm(child: &mut RunningChild, timeout: Duration) -> Verdict {
    const CHECK: &str = "clean stop on SIGTERM";
    child.signal(Signal::SIGTERM);
    let started = Instant::now();
    while started.elapsed() < timeout {
        if let Some(status) = child.try_wait() {
            return Verdict::of(
                CHECK,
                status.success(),
                format!("exited in {:.0?} ({status})", started.elapsed()),
            );
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    Verdict::fail(CHECK, format!("still running {timeout:?} after SIGTERM"))
}
