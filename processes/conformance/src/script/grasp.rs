//! A grasp made and tested: the guarded close (with its tactile frames in lock-step), the
//! squeeze, lift and shake of a hold test, and the close sent again.

use glance_planner::query::DIM;
use glance_planner::session::{close_command, hand_command};
use glance_planner::trial::grasp_domain;
use glance_planner::{Optimizer, PinchSampler, Spread};
use shared_types::{HandMode, HandState, HandStatus};

use super::{CLOSE_TRIES, CheckError, Grasp, Script, TRIAL};
use crate::counterpart::FrameLog;
use crate::verdict::{Report, Verdict};

impl Script<'_> {
    /// Pinches from the cloud until one close completes; checks each reply and the tactile
    /// frames of the completed close.
    pub(super) fn close(
        &self,
        cloud: &[[f64; 3]],
        report: &mut Report,
    ) -> Result<Option<Grasp>, CheckError> {
        const CHECK: &str = "reply to close-guarded";
        let Some(domain) = grasp_domain(cloud, self.hand) else {
            report.push(Verdict::fail(
                CHECK,
                "no grasp domain fits the camera cloud",
            ));
            return Ok(None);
        };
        let n = cloud.len() as f64;
        let centre = [0, 1, 2].map(|k| cloud.iter().map(|p| p[k]).sum::<f64>() / n);
        let mut sampler = PinchSampler::new(
            domain,
            cloud.to_vec(),
            centre,
            self.hand.clone(),
            Spread::ANTIPODAL,
            self.settings.seed,
        )
        .expect("the cloud has points");
        let mut statuses = Vec::new();
        for attempt in 1..=CLOSE_TRIES {
            let query: [f64; DIM] = sampler.ask().try_into().expect("a 12-D query");
            let target = self.hand.target_for(&query);
            let close = close_command(TRIAL, attempt, 1, &target);
            let before = self.counterpart.frames().frames.len();
            let Some(reply) = self.counterpart.ask(&close, self.settings.reply_timeout)? else {
                report.push(Verdict::fail(
                    CHECK,
                    format!(
                        "no reply to attempt {attempt}'s close within {:?}",
                        self.settings.reply_timeout
                    ),
                ));
                return Ok(None);
            };
            let status = HandStatus::try_from(reply.status).unwrap_or(HandStatus::Fault);
            statuses.push(status.label());
            match status {
                HandStatus::Done => {
                    report.push(Verdict::pass(
                        CHECK,
                        format!("statuses {}", statuses.join(", ")),
                    ));
                    report.push(frames_of_close(
                        &self.counterpart.frames(),
                        before,
                        attempt,
                        &reply,
                        self.settings.rate_hz,
                    ));
                    return Ok(Some(Grasp {
                        attempt,
                        close,
                        reply,
                    }));
                }
                HandStatus::Infeasible => continue,
                other => {
                    report.push(Verdict::fail(
                        CHECK,
                        format!("attempt {attempt}'s close answered '{}'", other.label()),
                    ));
                    return Ok(None);
                }
            }
        }
        report.push(Verdict::fail(
            CHECK,
            format!(
                "none of {CLOSE_TRIES} closes completed: {}",
                statuses.join(", ")
            ),
        ));
        Ok(None)
    }

    /// Squeeze, lift and shake of the grasp, as a hold test sends them.
    pub(super) fn hold(&self, grasp: &Grasp, report: &mut Report) -> Result<(), CheckError> {
        let steps = [
            (
                HandMode::Squeeze,
                "reply to squeeze",
                &[HandStatus::Done][..],
            ),
            (
                HandMode::Lift,
                "reply to lift",
                &[HandStatus::Done, HandStatus::Dropped][..],
            ),
            (
                HandMode::Shake,
                "reply to shake",
                &[HandStatus::Done, HandStatus::Dropped][..],
            ),
        ];
        for (k, (mode, check, allowed)) in steps.into_iter().enumerate() {
            let command = hand_command(TRIAL, grasp.attempt, 2 + k as u32, mode);
            let reply = self
                .counterpart
                .ask(&command, self.settings.reply_timeout)?;
            let verdict = match reply.map(|r| HandStatus::try_from(r.status)) {
                Some(Ok(status)) => Verdict::of(
                    check,
                    allowed.contains(&status),
                    format!("status '{}'", status.label()),
                ),
                Some(Err(_)) | None => Verdict::fail(
                    check,
                    format!("no reply within {:?}", self.settings.reply_timeout),
                ),
            };
            if !report.push(verdict) {
                break;
            }
        }
        Ok(())
    }

    /// The close sent again: the recorded reply, and no new frames.
    pub(super) fn repeat(&self, grasp: &Grasp, report: &mut Report) -> Result<(), CheckError> {
        const CHECK: &str = "repeated command answered from the record";
        let before = self.counterpart.frames().frames.len();
        let again = self
            .counterpart
            .ask(&grasp.close, self.settings.reply_timeout)?;
        let frames = self.counterpart.frames().frames.len() - before;
        let verdict = match again {
            None => Verdict::fail(CHECK, "no reply to the repeated close"),
            Some(_) if frames > 0 => Verdict::fail(
                CHECK,
                format!("the close ran again ({frames} tactile frames)"),
            ),
            Some(r) if !same_reply(&r, &grasp.reply) => Verdict::fail(
                CHECK,
                "the reply differs from the first (joints, poses, status or contacts)",
            ),
            Some(_) => Verdict::pass(CHECK, "the same reply, no tactile frames"),
        };
        report.push(verdict);
        Ok(())
    }
}

/// The frames of attempt `attempt`'s close (those after the first `before`): tagged
/// `attempt << 32 | 1, 2, ...` in order, stamped in order, the reply names one of them, and a
/// driver on its own clock (`rate_hz`) publishes them at that rate (median interval within
/// 10 %).
fn frames_of_close(
    log: &FrameLog,
    before: usize,
    attempt: u32,
    reply: &HandState,
    rate_hz: Option<f64>,
) -> Verdict {
    let check = if rate_hz.is_some() {
        "tactile frames at the declared rate"
    } else {
        "tactile frames in lock-step"
    };
    let frames = &log.frames[before.min(log.frames.len())..];
    if frames.is_empty() {
        return Verdict::fail(check, "a completed close published no tactile frame");
    }
    for (k, f) in frames.iter().enumerate() {
        let want = (u64::from(attempt) << 32) | (k as u64 + 1);
        if f.seq != want || f.attempt != attempt || f.trial != TRIAL {
            return Verdict::fail(
                check,
                format!(
                    "frame {} is tagged trial {}, attempt {}, seq {:#x}; want trial {TRIAL}, attempt {attempt}, seq {want:#x}",
                    k + 1,
                    f.trial,
                    f.attempt,
                    f.seq
                ),
            );
        }
    }
    if frames
        .windows(2)
        .any(|w| w[1].published_ns < w[0].published_ns)
    {
        return Verdict::fail(check, "publish stamps go backwards");
    }
    if reply.contacts_seq != 0 && !frames.iter().any(|f| f.seq == reply.contacts_seq) {
        return Verdict::fail(
            check,
            format!(
                "the reply names contact set {:#x}, which answers no frame of the close",
                reply.contacts_seq
            ),
        );
    }
    let Some(rate) = rate_hz else {
        return Verdict::pass(
            check,
            format!("{} frames, tags and stamps in order", frames.len()),
        );
    };
    let mut gaps: Vec<u64> = frames
        .windows(2)
        .map(|w| w[1].published_ns - w[0].published_ns)
        .collect();
    if gaps.is_empty() {
        return Verdict::fail(check, "one frame: no rate to measure");
    }
    gaps.sort_unstable();
    let at = |p: f64| gaps[((gaps.len() - 1) as f64 * p).round() as usize] as f64 / 1e3;
    let (median_us, p99_us, period_us) = (at(0.5), at(0.99), 1e6 / rate);
    Verdict::of(
        check,
        (median_us - period_us).abs() <= 0.1 * period_us,
        format!(
            "{} frames, median interval {median_us:.0} us (p99 {p99_us:.0} us) against the declared {period_us:.0} us",
            frames.len()
        ),
    )
}

/// Whether two replies report the same outcome (their stage stamps aside).
fn same_reply(a: &HandState, b: &HandState) -> bool {
    a.status == b.status
        && a.step == b.step
        && a.joints == b.joints
        && bytemuck::bytes_of(&a.wrist) == bytemuck::bytes_of(&b.wrist)
        && bytemuck::bytes_of(&a.fingertips) == bytemuck::bytes_of(&b.fingertips)
        && a.contacts_seq == b.contacts_seq
        && a.contacts == b.contacts
}
