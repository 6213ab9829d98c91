//! The planner process's logic without IPC: it takes trial control, the camera cloud, shape
//! models, contacts and hand states, and says which hand command to send and which results to
//! publish. `main.rs` only moves payloads between it and the topics.

use glance_kinematics::pose::from_isometry;
use std::path::PathBuf;

use glance_kinematics::{HandModel, HandTarget};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use shared_types::{
    FINGERS, FingerContact, GpisModel, HandCommand, HandMode, HandState, HandStatus, Method, Phase,
    TrialControl,
};
use tracing::{info, warn};

use crate::attempt::{score, score_refused};
use crate::config::PlannerConfig;
use crate::journal::{Entry, Journal};
use crate::prior::Evaluation;
use crate::query::DIM;
use crate::trial::{Progress, Stage, TrialPlanner, grasp_domain};

/// A scored attempt, for `trial/result`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttemptRecord {
    pub trial: u32,
    pub attempt: u32,
    /// False when the hand never answered: no score, and the search learns nothing from it.
    pub answered: bool,
    pub method: Method,
    pub query: [f64; DIM],
    pub contacts: [FingerContact; FINGERS],
    pub evaluation: Evaluation,
    pub progress: Progress,
}

/// The lift and shake test of one grasp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoldRecord {
    pub trial: u32,
    pub attempt: u32,
    pub method: Method,
    pub query: [f64; DIM],
    pub pfc: f64,
    pub lift_held: bool,
    pub lift_displacement: f64,
    /// `None` when the object was already lost in the lift.
    pub shake_held: Option<bool>,
    pub shake_displacement: f64,
}

/// A finished trial: its search progress and its hold tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialSummary {
    pub trial: u32,
    pub method: Method,
    pub progress: Progress,
    pub hold_tests: u32,
    pub lift_passed: u32,
    pub shake_passed: u32,
}

/// Grasps of a trial tested with lift and shake at its end: the best stable ones.
pub const HOLD_TESTS: usize = 3;

/// The step number of an exploring attempt's one command (its guarded close).
pub const EXPLORING_STEP: u32 = 1;

/// How an attempt is scored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Scoring {
    /// From the contacts the close ended on.
    Contacts,
    /// The hand refused the pose (infeasible): the fingertips count as off the surface.
    Refused,
    /// The hand never answered.
    NoAnswer,
}

/// What the process should publish after an input.
#[derive(Debug, Clone, Default)]
pub struct Outbox {
    pub command: Option<HandCommand>,
    /// Scored attempts: one as it is scored, or all of a journal replayed after a restart.
    pub attempts: Vec<AttemptRecord>,
    pub holds: Vec<HoldRecord>,
    /// The trial finished.
    pub summary: Option<TrialSummary>,
    /// The trial that cannot go on, and why, for the supervisor.
    pub fault: Option<(u32, String)>,
}

impl Outbox {
    fn fault(trial: u32, reason: String) -> Self {
        warn!(trial, "{reason}");
        Self {
            fault: Some((trial, reason)),
            ..Self::default()
        }
    }
}

/// Where a hold test is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum HoldStep {
    Close,
    Squeeze,
    Lift,
    Shake,
}

struct HoldTest {
    attempt: u32,
    query: [f64; DIM],
    pfc: f64,
    step: HoldStep,
    /// The command number of `step` (a test made again after a driver restart goes on
    /// counting, so the driver never takes a new command for one it answered).
    number: u32,
    lift: Option<(bool, f64)>,
}

struct Pending {
    attempt: u32,
    query: [f64; DIM],
    /// Fingertip targets (world) the IK reached, for a refused command.
    tips: [[f64; 3]; FINGERS],
    /// The contact set the hand reported the close done with.
    contacts: [FingerContact; FINGERS],
    /// The hand reported done: waiting for the model that includes this attempt.
    done: bool,
}

struct Trial {
    control: TrialControl,
    method: Method,
    camera: Option<Vec<[f64; 3]>>,
    model: Option<Box<GpisModel>>,
    planner: Option<TrialPlanner>,
    pending: Option<Pending>,
    next_attempt: u32,
    /// Stable grasps (PFC, query) seen in the search.
    stable: Vec<(f64, [f64; DIM])>,
    /// Grasps still to test, best first, once the search is over.
    hold_queue: Option<Vec<(f64, [f64; DIM])>>,
    hold: Option<HoldTest>,
    holds: Vec<HoldRecord>,
    journal: Option<Journal>,
    /// Journal entries of this trial from before a restart, applied once the search starts.
    replay: Vec<Entry>,
}

/// The planner between trials.
pub struct Session {
    config: PlannerConfig,
    hand: HandModel,
    trial: Option<Trial>,
    journal_dir: Option<PathBuf>,
    /// The latest cloud and model whatever the trial: after a restart the topics' histories
    /// may arrive before the trial's start does.
    early_cloud: Option<(u32, Vec<[f64; 3]>)>,
    early_model: Option<Box<GpisModel>>,
    /// Whether the process is stopping (ends a search's ask early).
    stop: fn() -> bool,
}

impl Session {
    /// A planner; with `journal_dir` every result is journaled there first, and a trial that
    /// has a journal resumes from it.
    pub fn new(config: PlannerConfig, hand: HandModel, journal_dir: Option<PathBuf>) -> Self {
        Self {
            config,
            hand,
            trial: None,
            journal_dir,
            early_cloud: None,
            early_model: None,
            stop: || false,
        }
    }

    /// The search's asks end early once `stop` returns true (a stopping process).
    pub fn with_stop(mut self, stop: fn() -> bool) -> Self {
        self.stop = stop;
        self
    }

    /// The trial's journal and what it already holds (empty for a new trial).
    fn open_journal(&self, trial: u32) -> (Option<Journal>, Vec<Entry>) {
        let Some(dir) = &self.journal_dir else {
            return (None, Vec::new());
        };
        match Journal::open(dir, trial) {
            Ok((journal, entries)) => {
                if !entries.is_empty() {
                    info!(
                        trial,
                        entries = entries.len(),
                        "resuming from {}",
                        journal.path().display()
                    );
                }
                (Some(journal), entries)
            }
            Err(e) => {
                warn!(trial, "no journal, so no resume after a restart: {e}");
                (None, Vec::new())
            }
        }
    }

    fn current(&mut self, trial: u32) -> Option<&mut Trial> {
        self.trial
            .as_mut()
            .filter(|t| t.control.header.trial == trial)
    }

    /// A trial starts (and starts searching at once when its cloud and model came first) or
    /// ends.
    pub fn on_control(&mut self, control: &TrialControl) -> Outbox {
        match Phase::try_from(control.phase) {
            Ok(Phase::Start) => {
                let trial = control.header.trial;
                if self
                    .trial
                    .as_ref()
                    .is_some_and(|t| t.control.header.trial == trial)
                {
                    return Outbox::default(); // the same start again (history to a late joiner)
                }
                info!(trial, object = control.object_name(), "trial start");
                let (journal, replay) = self.open_journal(trial);
                let camera = self
                    .early_cloud
                    .take()
                    .filter(|(t, _)| *t == trial)
                    .map(|(_, c)| c);
                let model = self.early_model.take().filter(|m| m.header.trial == trial);
                self.trial = Some(Trial {
                    control: *control,
                    method: Method::try_from(control.method).unwrap_or(Method::Bo),
                    camera,
                    model,
                    planner: None,
                    pending: None,
                    next_attempt: 1,
                    stable: Vec::new(),
                    hold_queue: None,
                    hold: None,
                    holds: Vec::new(),
                    journal,
                    replay,
                });
                self.advance()
            }
            _ => {
                self.trial = None;
                Outbox::default()
            }
        }
    }

    pub fn on_cloud(&mut self, trial: u32, points: &[[f32; 3]]) -> Outbox {
        let cloud: Vec<[f64; 3]> = points.iter().map(|p| p.map(f64::from)).collect();
        match self.current(trial) {
            Some(t) => t.camera = Some(cloud),
            None => self.early_cloud = Some((trial, cloud)),
        }
        self.advance()
    }

    pub fn on_model(&mut self, model: &GpisModel) -> Outbox {
        match self.current(model.header.trial) {
            Some(t) => t.model = Some(Box::new(*model)),
            None => self.early_model = Some(Box::new(*model)),
        }
        let includes_pending = self
            .trial
            .as_ref()
            .and_then(|t| t.pending.as_ref())
            .is_some_and(|p| p.done && model.header.attempt >= p.attempt);
        if includes_pending {
            return self.finish_attempt(Scoring::Contacts);
        }
        self.advance()
    }

    pub fn on_state(&mut self, state: &HandState) -> Outbox {
        let holding = self
            .current(state.header.trial)
            .and_then(|t| t.hold.as_ref())
            .is_some_and(|h| h.attempt == state.header.attempt);
        if holding {
            return self.hold_step(state);
        }
        let Some(p) = self
            .current(state.header.trial)
            .and_then(|t| t.pending.as_mut())
            .filter(|p| p.attempt == state.header.attempt && !p.done)
        else {
            return Outbox::default();
        };
        match HandStatus::try_from(state.status) {
            Ok(HandStatus::Done) => {
                p.done = true;
                p.contacts = state.contacts;
                // The shape model may have taken this attempt already (a replay after a
                // restart): then the model at hand includes it.
                let included = self
                    .trial
                    .as_ref()
                    .and_then(|t| t.model.as_ref())
                    .is_some_and(|m| m.header.attempt >= state.header.attempt);
                if included {
                    return self.finish_attempt(Scoring::Contacts);
                }
                Outbox::default()
            }
            Ok(HandStatus::Moving) | Ok(HandStatus::Idle) => Outbox::default(),
            _ => self.finish_attempt(Scoring::Refused),
        }
    }

    /// The shape model never published the model that includes the last attempt: the trial
    /// cannot go on (scoring with an older model would make the result depend on timing).
    pub fn on_model_timeout(&mut self) -> Outbox {
        let Some(t) = self.trial.as_ref() else {
            return Outbox::default();
        };
        match &t.pending {
            Some(p) if p.done => Outbox::fault(
                t.control.header.trial,
                format!(
                    "the shape model never published a model that includes attempt {}",
                    p.attempt
                ),
            ),
            _ => Outbox::default(),
        }
    }

    /// The hand never answered the last command, sent again meanwhile (the driver died for
    /// good or hangs): the attempt is recorded as unanswered, which teaches the search
    /// nothing, a hold test fails, and the trial goes on.
    pub fn on_hand_timeout(&mut self) -> Outbox {
        let Some(t) = self.trial.as_mut() else {
            return Outbox::default();
        };
        if let Some(h) = t.hold.as_ref() {
            warn!(
                attempt = h.attempt,
                "no hand/state for the hold test: counted as failed"
            );
            let mut state: HandState = bytemuck::Zeroable::zeroed();
            state.header.trial = t.control.header.trial;
            state.header.attempt = h.attempt;
            state.step = h.number;
            state.status = HandStatus::Fault.as_u32();
            return self.hold_step(&state);
        }
        if t.pending.as_ref().is_some_and(|p| !p.done) {
            warn!("no hand/state for the last attempt: recorded as unanswered");
            return self.finish_attempt(Scoring::NoAnswer);
        }
        Outbox::default()
    }

    /// The command (attempt, step) whose reply the session waits for, if any: the same value
    /// on consecutive ticks means no progress.
    pub fn awaited(&self) -> Option<(u32, u32)> {
        let t = self.trial.as_ref()?;
        if let Some(h) = &t.hold {
            return Some((h.attempt, h.number));
        }
        t.pending
            .as_ref()
            .filter(|p| !p.done)
            .map(|p| (p.attempt, EXPLORING_STEP))
    }

    /// Whether the last attempt waits for its shape model.
    pub fn waiting_for_model(&self) -> bool {
        self.trial
            .as_ref()
            .and_then(|t| t.pending.as_ref())
            .is_some_and(|p| p.done)
    }

    fn finish_attempt(&mut self, scoring: Scoring) -> Outbox {
        let config = self.config;
        let Some(t) = self.trial.as_mut() else {
            return Outbox::default();
        };
        let (Some(p), Some(model), Some(planner)) =
            (t.pending.take(), t.model.as_ref(), t.planner.as_mut())
        else {
            return Outbox::default();
        };
        let evaluation = match scoring {
            Scoring::Refused => score_refused(&p.tips, model, &config),
            Scoring::Contacts => {
                let seed = t.control.seed ^ (u64::from(p.attempt) << 20) ^ 0x5F0C;
                score(
                    &p.contacts,
                    model,
                    &config,
                    &mut ChaCha8Rng::seed_from_u64(seed),
                )
            }
            Scoring::NoAnswer => Evaluation { pfc: 0.0, y: 0.0 },
        };
        let answered = scoring != Scoring::NoAnswer;
        if answered {
            planner.tell(&p.query, evaluation);
        }
        if evaluation.pfc > shared_types::STABLE_PFC {
            t.stable.push((evaluation.pfc, p.query));
        }
        let record = AttemptRecord {
            trial: t.control.header.trial,
            attempt: p.attempt,
            answered,
            method: t.method,
            query: p.query,
            contacts: p.contacts,
            evaluation,
            progress: planner.progress(),
        };
        journal(t, &Entry::attempt(&record));
        info!(
            attempt = p.attempt,
            pfc = evaluation.pfc,
            y = evaluation.y,
            best_pfc = record.progress.best_pfc,
            stable = record.progress.stable,
            "attempt scored"
        );
        let mut out = self.advance();
        out.attempts.insert(0, record);
        out
    }

    /// Starts the search once the model and cloud are in, and sends the next attempt.
    fn advance(&mut self) -> Outbox {
        let config = self.config;
        let Some(t) = self.trial.as_mut() else {
            return Outbox::default();
        };
        if t.pending.is_some() || t.hold.is_some() {
            return Outbox::default();
        }
        if t.planner.is_none() {
            let (Some(model), Some(camera)) = (t.model.as_ref(), t.camera.as_ref()) else {
                return Outbox::default();
            };
            let Some(domain) = grasp_domain(camera) else {
                let reason = "the planner has nothing to grasp: the camera cloud is empty";
                return Outbox::fault(t.control.header.trial, reason.to_owned());
            };
            // After a restart the centre is the one the search was first built with.
            let journaled = t.replay.iter().find_map(|e| match e {
                Entry::Plan { centre } => Some(*centre),
                _ => None,
            });
            let centre = journaled.unwrap_or(model.com_mean);
            match TrialPlanner::new(
                t.method,
                config,
                domain,
                camera.clone(),
                centre,
                t.control.seed,
                t.control.n_stop,
            ) {
                Ok(p) => {
                    t.planner = Some(p.with_stop(self.stop));
                    if journaled.is_none() {
                        journal(t, &Entry::Plan { centre });
                    }
                }
                Err(e) => {
                    let reason = format!("the planner cannot plan the trial: {e}");
                    return Outbox::fault(t.control.header.trial, reason);
                }
            }
            let replayed = replay(t);
            if !replayed.attempts.is_empty() || !replayed.holds.is_empty() {
                let mut out = self.advance();
                out.attempts.splice(0..0, replayed.attempts);
                out.holds.splice(0..0, replayed.holds);
                return out;
            }
        }
        let planner = t.planner.as_mut().expect("set above");
        if planner.stage() == Stage::Finished {
            return self.next_hold_test();
        }
        let Some(x) = planner.ask() else {
            return Outbox::default();
        };
        let query: [f64; DIM] = x.try_into().expect("12-D domain");
        let target = self.hand.target_for(&query);
        let tips = target
            .solution
            .fingers
            .map(|f| (target.wrist * f.reached).coords.into());
        let attempt = t.next_attempt;
        t.next_attempt += 1;
        t.pending = Some(Pending {
            attempt,
            query,
            tips,
            contacts: [FingerContact::default(); FINGERS],
            done: false,
        });
        Outbox {
            command: Some(close_command(
                t.control.header.trial,
                attempt,
                EXPLORING_STEP,
                &target,
            )),
            ..Outbox::default()
        }
    }

    /// Starts the next lift and shake test, or ends the trial when none is left.
    fn next_hold_test(&mut self) -> Outbox {
        let Some(t) = self.trial.as_mut() else {
            return Outbox::default();
        };
        let queue = t.hold_queue.get_or_insert_with(|| {
            let mut best = t.stable.clone();
            best.sort_by(|a, b| b.0.total_cmp(&a.0));
            best.truncate(HOLD_TESTS);
            // Tests done before a restart are in `holds` already.
            best.drain(..t.holds.len().min(best.len()));
            best.reverse();
            best
        });
        let Some((pfc, query)) = queue.pop() else {
            let count = |f: fn(&HoldRecord) -> bool| t.holds.iter().filter(|h| f(h)).count() as u32;
            let summary = TrialSummary {
                trial: t.control.header.trial,
                method: t.method,
                progress: t.planner.as_ref().map(|p| p.progress()).unwrap_or_default(),
                hold_tests: t.holds.len() as u32,
                lift_passed: count(|h| h.lift_held),
                shake_passed: count(|h| h.shake_held == Some(true)),
            };
            self.trial = None;
            return Outbox {
                summary: Some(summary),
                ..Outbox::default()
            };
        };
        let attempt = t.next_attempt;
        t.next_attempt += 1;
        t.hold = Some(HoldTest {
            attempt,
            query,
            pfc,
            step: HoldStep::Close,
            number: 1,
            lift: None,
        });
        let target = self.hand.target_for(&query);
        info!(attempt, pfc, "lift and shake test of a stable grasp");
        Outbox {
            command: Some(close_command(t.control.header.trial, attempt, 1, &target)),
            ..Outbox::default()
        }
    }

    /// The hand finished a step of a hold test: send the next one, or record the test.
    fn hold_step(&mut self, state: &HandState) -> Outbox {
        let Some(t) = self.trial.as_mut() else {
            return Outbox::default();
        };
        let Some(h) = t.hold.as_mut() else {
            return Outbox::default();
        };
        let status = HandStatus::try_from(state.status).unwrap_or(HandStatus::Fault);
        if matches!(status, HandStatus::Moving | HandStatus::Idle) || state.step != h.number {
            return Outbox::default();
        }
        let trial = t.control.header.trial;
        if status == HandStatus::Lost {
            // The driver restarted since the grasp was made: make it again, from the close.
            info!(
                attempt = h.attempt,
                "the driver lost the grasp: the hold test starts again"
            );
            h.step = HoldStep::Close;
            h.number += 1;
            h.lift = None;
            let target = self.hand.target_for(&h.query);
            return Outbox {
                command: Some(close_command(trial, h.attempt, h.number, &target)),
                ..Outbox::default()
            };
        }
        let done = status == HandStatus::Done;
        let next = match (h.step, done) {
            (HoldStep::Close, true) => Some((HoldStep::Squeeze, HandMode::Squeeze)),
            (HoldStep::Squeeze, true) => Some((HoldStep::Lift, HandMode::Lift)),
            (HoldStep::Lift, true) => {
                h.lift = Some((true, state.object_displacement));
                Some((HoldStep::Shake, HandMode::Shake))
            }
            (HoldStep::Lift, false) => {
                h.lift = Some((false, state.object_displacement));
                None
            }
            (HoldStep::Shake, _) => None,
            // The grasp could not be made again: it fails the test.
            (HoldStep::Close | HoldStep::Squeeze, false) => None,
        };
        if let Some((step, mode)) = next {
            h.step = step;
            h.number += 1;
            return Outbox {
                command: Some(hand_command(trial, h.attempt, h.number, mode)),
                ..Outbox::default()
            };
        }
        let (lift_held, lift_displacement) = h.lift.unwrap_or((false, 0.0));
        let shaken = h.step == HoldStep::Shake;
        let record = HoldRecord {
            trial,
            attempt: h.attempt,
            method: t.method,
            query: h.query,
            pfc: h.pfc,
            lift_held,
            lift_displacement,
            shake_held: shaken.then_some(done),
            shake_displacement: if shaken {
                state.object_displacement
            } else {
                0.0
            },
        };
        info!(attempt = h.attempt, lift = lift_held, shake = ?record.shake_held, "hold test done");
        journal(t, &Entry::hold(&record));
        t.holds.push(record);
        t.hold = None;
        let mut out = self.next_hold_test();
        out.holds.insert(0, record);
        out
    }
}

/// Journals an entry; a failing disk costs the resume, not the trial.
fn journal(t: &mut Trial, entry: &Entry) {
    if let Some(j) = t.journal.as_mut()
        && let Err(e) = j.append(entry)
    {
        warn!("{}: {e}", j.path().display());
    }
}

/// Applies a restarted trial's journal: every attempt is told to the search again (in order)
/// and every hold test restored; returns the records to publish again.
fn replay(t: &mut Trial) -> Outbox {
    let mut out = Outbox::default();
    let (trial, method) = (t.control.header.trial, t.method);
    let Some(planner) = t.planner.as_mut() else {
        return out;
    };
    for entry in std::mem::take(&mut t.replay) {
        if let Some(mut r) = entry.to_attempt(trial, method) {
            if r.answered {
                planner.tell(&r.query, r.evaluation);
            }
            if r.evaluation.pfc > shared_types::STABLE_PFC {
                t.stable.push((r.evaluation.pfc, r.query));
            }
            r.progress = planner.progress();
            t.next_attempt = t.next_attempt.max(r.attempt + 1);
            out.attempts.push(r);
        } else if let Some(h) = entry.to_hold(trial, method) {
            t.next_attempt = t.next_attempt.max(h.attempt + 1);
            t.holds.push(h);
            out.holds.push(h);
        }
    }
    out
}

/// The guarded close of a grasp target, as command `step` of its attempt.
fn close_command(trial: u32, attempt: u32, step: u32, target: &HandTarget) -> HandCommand {
    let mut command = hand_command(trial, attempt, step, HandMode::CloseGuarded);
    command.wrist = from_isometry(&target.wrist);
    command.joint_targets = target.solution.joints;
    command
}

/// A command of `mode` for an attempt; the wrist and joints are the caller's to set (the
/// squeeze, lift and shake act on the grasp in place).
fn hand_command(trial: u32, attempt: u32, step: u32, mode: HandMode) -> HandCommand {
    let mut command: HandCommand = bytemuck::Zeroable::zeroed();
    command.header.trial = trial;
    command.header.attempt = attempt;
    command.step = step;
    command.wrist = shared_types::Pose::IDENTITY;
    command.mode = mode.as_u32();
    command
}

#[cfg(test)]
mod tests {
    use super::*;
    use bytemuck::Zeroable;

    fn start(trial: u32) -> TrialControl {
        let mut c = TrialControl::zeroed();
        c.header.trial = trial;
        c.method = Method::Baseline.as_u32();
        c.phase = Phase::Start.as_u32();
        c.n_stop = 2;
        c
    }

    fn session(dir: Option<PathBuf>) -> Session {
        Session::new(PlannerConfig::default(), HandModel::sdh2().unwrap(), dir)
    }

    fn inputs(s: &mut Session, trial: u32) -> Outbox {
        inputs_with_centre(s, trial, [0.0; 3])
    }

    /// The cloud, and a model whose object centre is `centre` (a later model, with touches,
    /// has another centre than the first).
    fn inputs_with_centre(s: &mut Session, trial: u32, centre: [f64; 3]) -> Outbox {
        let cloud = [[0.0, 0.0, 0.05], [0.02, 0.01, 0.07], [-0.01, 0.02, 0.03]];
        let mut model: Box<GpisModel> = bytemuck::zeroed_box();
        model.header.trial = trial;
        model.com_mean = centre;
        s.on_cloud(trial, &cloud);
        s.on_model(&model)
    }

    #[test]
    fn a_cloud_and_model_that_come_before_the_start_are_kept() {
        let mut s = session(None);
        assert!(inputs(&mut s, 4).command.is_none(), "no trial yet");
        let out = s.on_control(&start(4));
        let command = out.command.expect("the start sends the first close");
        assert_eq!((command.header.trial, command.header.attempt), (4, 1));
        assert_eq!(command.mode, HandMode::CloseGuarded.as_u32());
        assert!(
            s.on_control(&start(4)).command.is_none(),
            "a repeated start is ignored"
        );
    }

    #[test]
    fn a_restarted_planner_resumes_from_its_journal() {
        let dir = tempfile::tempdir().unwrap();
        let mut first = session(Some(dir.path().to_owned()));
        first.on_control(&start(2));
        inputs(&mut first, 2);
        let mut state = HandState::zeroed();
        state.header.trial = 2;
        state.header.attempt = 1;
        state.step = EXPLORING_STEP;
        state.status = HandStatus::Infeasible.as_u32();
        let scored = first.on_state(&state);
        assert_eq!(scored.attempts.len(), 1);
        assert_eq!(scored.command.expect("next close").header.attempt, 2);

        // A new process: the journal gives attempt 1 back and the search goes on at 2.
        let mut second = session(Some(dir.path().to_owned()));
        second.on_control(&start(2));
        let out = inputs(&mut second, 2);
        assert_eq!(out.attempts.len(), 1, "attempt 1 is published again");
        assert_eq!(out.attempts[0].attempt, 1);
        assert_eq!(out.command.expect("next close").header.attempt, 2);
    }

    #[test]
    fn an_unanswered_attempt_is_recorded_apart_and_teaches_the_search_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let mut s = session(Some(dir.path().to_owned()));
        let first = s.on_control(&start(3)).command;
        assert!(first.is_none(), "no cloud and model yet");
        let asked = inputs(&mut s, 3).command.expect("the first close");
        let out = s.on_hand_timeout();
        assert_eq!(out.attempts.len(), 1);
        let record = out.attempts[0];
        assert!(!record.answered, "recorded as unanswered, not as a refusal");
        assert_eq!(record.progress.attempts, 0, "the search was told nothing");
        let next = out.command.expect("the trial goes on");
        assert_eq!(next.header.attempt, 2);
        // Told nothing, the search asks the same grasp again.
        assert_eq!(next.joint_targets, asked.joint_targets);
        let journal = std::fs::read_to_string(dir.path().join("trial-3.jsonl")).unwrap();
        assert!(journal.contains("\"kind\":\"no-answer\""), "{journal}");
    }

    #[test]
    fn a_planner_restarted_in_the_prior_asks_what_the_first_one_would_have_asked() {
        // BO's pre-exploration pinches through the object's centre in the trial's first
        // model; a restarted planner sees a later model, with another centre.
        let bo_start = |trial| TrialControl {
            method: Method::Bo.as_u32(),
            ..start(trial)
        };
        let refused = |attempt| {
            let mut state = HandState::zeroed();
            state.header.trial = 2;
            state.header.attempt = attempt;
            state.step = EXPLORING_STEP;
            state.status = HandStatus::Infeasible.as_u32();
            state
        };
        let unfaulted_dir = tempfile::tempdir().unwrap();
        let mut unfaulted = session(Some(unfaulted_dir.path().to_owned()));
        unfaulted.on_control(&bo_start(2));
        inputs_with_centre(&mut unfaulted, 2, [0.0, 0.0, 0.05]);
        let second_close = unfaulted.on_state(&refused(1)).command.unwrap();

        let dir = tempfile::tempdir().unwrap();
        let mut first = session(Some(dir.path().to_owned()));
        first.on_control(&bo_start(2));
        inputs_with_centre(&mut first, 2, [0.0, 0.0, 0.05]);
        first.on_state(&refused(1));
        let mut restarted = session(Some(dir.path().to_owned()));
        restarted.on_control(&bo_start(2));
        let out = inputs_with_centre(&mut restarted, 2, [0.01, -0.02, 0.06]);
        let again = out.command.expect("the close in flight, again");
        assert_eq!(
            bytemuck::bytes_of(&again),
            bytemuck::bytes_of(&second_close),
            "the restarted planner's attempt 2 differs"
        );
    }
}
