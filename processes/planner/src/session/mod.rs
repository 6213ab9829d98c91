//! The planner process's logic without IPC: it takes trial control, the camera cloud, shape
//! models and hand states, and says which hand command to send and which results to publish.
//! `main.rs` only moves payloads between it and the topics. Its rooms: the trial's state, the
//! search, the hold tests, the journal replay and the commands.

mod commands;
mod hold;
mod replay;
mod search;
mod state;

use std::path::PathBuf;

use glance_kinematics::HandModel;
use shared_types::{GpisModel, HandState, HandStatus, Method, Phase, TrialControl};
use tracing::{info, warn};

pub use commands::{EXPLORING_STEP, close_command, hand_command};

use crate::config::PlannerConfig;
use crate::reach::Reach;
use crate::records::Outbox;
use search::Scoring;
use state::{Context, Trial};

/// The planner between trials.
pub struct Session {
    ctx: Context,
    trial: Option<Trial>,
    journal_dir: Option<PathBuf>,
    /// The latest cloud and model whatever the trial: after a restart the topics' histories
    /// may arrive before the trial's start does.
    early_cloud: Option<(u32, state::CameraCloud)>,
    early_model: Option<Box<GpisModel>>,
}

impl Session {
    /// A planner; with `journal_dir` every result is journaled there first, and a trial that
    /// has a journal resumes from it.
    pub fn new(config: PlannerConfig, hand: HandModel, journal_dir: Option<PathBuf>) -> Self {
        Self {
            ctx: Context {
                config,
                hand,
                reach: None,
                stop: || false,
            },
            trial: None,
            journal_dir,
            early_cloud: None,
            early_model: None,
        }
    }

    /// The search asks only for wrist poses `reach` admits (`[reach] restrict = "arm"`).
    pub fn with_reach(mut self, reach: Reach) -> Self {
        self.ctx.reach = Some(reach);
        self
    }

    /// The search's asks end early once `stop` returns true (a stopping process).
    pub fn with_stop(mut self, stop: fn() -> bool) -> Self {
        self.ctx.stop = stop;
        self
    }

    fn current(&mut self, trial: u32) -> Option<&mut Trial> {
        self.trial.as_mut().filter(|t| t.number() == trial)
    }

    /// Acts on the running trial; a trial whose summary went out is over.
    fn act(&mut self, f: impl FnOnce(&mut Trial, &Context, &mut Outbox)) -> Outbox {
        let mut out = Outbox::default();
        if let Some(t) = self.trial.as_mut() {
            f(t, &self.ctx, &mut out);
        }
        if out.summary.is_some() {
            self.trial = None;
        }
        out
    }

    /// A trial starts (and starts searching at once when its cloud and model came first) or
    /// ends.
    pub fn on_control(&mut self, control: &TrialControl) -> Outbox {
        match Phase::try_from(control.phase) {
            Ok(Phase::Start) => {
                let trial = control.header.trial;
                if self.trial.as_ref().is_some_and(|t| t.number() == trial) {
                    return Outbox::default(); // the same start again (history to a late joiner)
                }
                info!(trial, object = control.object_name(), "trial start");
                let (journal, replay) = replay::open_journal(self.journal_dir.as_deref(), trial);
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
                    last_asked: None,
                    stable: Vec::new(),
                    touched: Vec::new(),
                    hold_queue: None,
                    hold_model: None,
                    hold: None,
                    holds: Vec::new(),
                    journal,
                    replay,
                });
                self.act(search::advance)
            }
            _ => {
                self.trial = None;
                Outbox::default()
            }
        }
    }

    /// The trial's raw camera cloud, taken from `view` when known (kept when it comes before
    /// the start). The object is segmented from it with the support of the first model.
    pub fn on_cloud(
        &mut self,
        trial: u32,
        points: &[[f32; 3]],
        view: Option<glance_gpis::CameraView>,
    ) -> Outbox {
        let cloud: Vec<[f64; 3]> = points.iter().map(|p| p.map(f64::from)).collect();
        match self.current(trial) {
            Some(t) => t.camera = Some((cloud, view)),
            None => self.early_cloud = Some((trial, (cloud, view))),
        }
        self.act(search::advance)
    }

    /// A shape model: it may complete the attempt that waits for it.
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
            return self.act(|t, ctx, out| search::finish_attempt(t, ctx, Scoring::Contacts, out));
        }
        self.act(search::advance)
    }

    /// The hand's answer to a command.
    pub fn on_state(&mut self, state: &HandState) -> Outbox {
        let holding = self
            .current(state.header.trial)
            .and_then(|t| t.hold.as_ref())
            .is_some_and(|h| h.attempt == state.header.attempt);
        if holding {
            return self.act(|t, ctx, out| hold::hold_step(t, ctx, state, out));
        }
        let Some(t) = self.current(state.header.trial) else {
            return Outbox::default();
        };
        let Some(p) = t
            .pending
            .as_mut()
            .filter(|p| p.attempt == state.header.attempt && !p.done)
        else {
            return Outbox::default();
        };
        let scoring = match HandStatus::try_from(state.status) {
            Ok(HandStatus::Done) => {
                p.done = true;
                p.contacts = state.contacts;
                // The shape model may have taken this attempt already (a replay after a
                // restart): then the model at hand includes it.
                let included = t
                    .model
                    .as_ref()
                    .is_some_and(|m| m.header.attempt >= state.header.attempt);
                if !included {
                    return Outbox::default();
                }
                Scoring::Contacts
            }
            Ok(HandStatus::Moving) | Ok(HandStatus::Idle) => return Outbox::default(),
            _ => Scoring::Refused,
        };
        self.act(|t, ctx, out| search::finish_attempt(t, ctx, scoring, out))
    }

    /// The shape model never published the model that includes the last attempt: the trial
    /// cannot go on (scoring with an older model would make the result depend on timing).
    pub fn on_model_timeout(&mut self) -> Outbox {
        self.act(|t, _, out| {
            if let Some(p) = t.pending.as_ref().filter(|p| p.done) {
                let reason = format!(
                    "the shape model never published a model that includes attempt {}",
                    p.attempt
                );
                out.fail(t.number(), reason);
            }
        })
    }

    /// The hand never answered the last command, sent again meanwhile (the driver died for
    /// good or hangs): the attempt is recorded as unanswered, which teaches the search
    /// nothing, a hold test fails, and the trial goes on.
    pub fn on_hand_timeout(&mut self) -> Outbox {
        self.act(|t, ctx, out| {
            if let Some(h) = t.hold.as_ref() {
                warn!(
                    attempt = h.attempt,
                    "no hand/state for the hold test: counted as failed"
                );
                let mut state: HandState = bytemuck::Zeroable::zeroed();
                state.header.trial = t.number();
                state.header.attempt = h.attempt;
                state.step = h.number;
                state.status = HandStatus::Fault.as_u32();
                hold::hold_step(t, ctx, &state, out);
            } else if t.pending.as_ref().is_some_and(|p| !p.done) {
                warn!("no hand/state for the last attempt: recorded as unanswered");
                search::finish_attempt(t, ctx, Scoring::NoAnswer, out);
            }
        })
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
}
