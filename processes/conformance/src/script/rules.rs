//! The rules that keep faults harmless, and the commands every driver answers: a move and an
//! open, `lost` for a grasp not made, silence for a trial not started.

use glance_planner::session::hand_command;
use shared_types::{HandMode, HandStatus};

use super::{CLOSE_TRIES, CheckError, IGNORED_FOR, Script, TRIAL};
use crate::verdict::{Report, Verdict};

impl Script<'_> {
    /// A move to the open hand's pose and an open, each answered (done, or infeasible for a
    /// pose the driver refuses).
    pub(super) fn move_and_open(&self, report: &mut Report) -> Result<(), CheckError> {
        const CHECK: &str = "reply to move and open";
        let mut statuses = Vec::new();
        for (step, mode) in [(1, HandMode::Move), (2, HandMode::Open)] {
            let mut command = hand_command(TRIAL, CLOSE_TRIES + 2, step, mode);
            command.wrist.position = [0.0, 0.0, 0.5];
            let reply = self
                .counterpart
                .ask(&command, self.settings.reply_timeout)?;
            match reply.map(|r| HandStatus::try_from(r.status)) {
                Some(Ok(status @ (HandStatus::Done | HandStatus::Infeasible))) => {
                    statuses.push(format!("{} '{}'", mode.label(), status.label()));
                }
                Some(Ok(other)) => {
                    report.push(Verdict::fail(
                        CHECK,
                        format!("{} answered '{}'", mode.label(), other.label()),
                    ));
                    return Ok(());
                }
                _ => {
                    report.push(Verdict::fail(
                        CHECK,
                        format!(
                            "no reply to {} within {:?}",
                            mode.label(),
                            self.settings.reply_timeout
                        ),
                    ));
                    return Ok(());
                }
            }
        }
        report.push(Verdict::pass(CHECK, statuses.join(", ")));
        Ok(())
    }

    /// A squeeze of an attempt that made no grasp.
    pub(super) fn lost(&self, report: &mut Report) -> Result<(), CheckError> {
        const CHECK: &str = "squeeze of a grasp not made answers lost";
        let command = hand_command(TRIAL, CLOSE_TRIES + 1, 2, HandMode::Squeeze);
        let reply = self
            .counterpart
            .ask(&command, self.settings.reply_timeout)?;
        report.push(match reply.map(|r| HandStatus::try_from(r.status)) {
            Some(Ok(HandStatus::Lost)) => Verdict::pass(CHECK, "status 'lost'"),
            Some(Ok(other)) => Verdict::fail(CHECK, format!("status '{}'", other.label())),
            _ => Verdict::fail(CHECK, "no reply"),
        });
        Ok(())
    }

    /// A command of a trial the driver was never told of.
    pub(super) fn not_started(&self, report: &mut Report) -> Result<(), CheckError> {
        const CHECK: &str = "command of a trial not started is ignored";
        let command = hand_command(TRIAL + 1, 1, 1, HandMode::Open);
        let reply = self.counterpart.ask(&command, IGNORED_FOR)?;
        report.push(match reply {
            None => Verdict::pass(CHECK, format!("no reply in {IGNORED_FOR:?}")),
            Some(r) => Verdict::fail(
                CHECK,
                format!(
                    "answered '{}'",
                    HandStatus::try_from(r.status).map_or("?", |s| s.label())
                ),
            ),
        });
        Ok(())
    }
}
