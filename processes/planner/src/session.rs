//! The planner process's logic without IPC: it takes trial control, the camera cloud, shape
//! models, contacts and hand states, and says which hand command to send and which results to
//! publish. `main.rs` only moves payloads between it and the topics.

use glance_kinematics::HandModel;
use glance_kinematics::pose::from_isometry;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use shared_types::{
    ContactSet, FINGERS, FingerContact, GpisModel, HandCommand, HandMode, HandState, HandStatus,
    Method, Phase, TrialControl,
};
use tracing::{info, warn};

use crate::attempt::{score, score_refused};
use crate::config::PlannerConfig;
use crate::prior::Evaluation;
use crate::query::DIM;
use crate::trial::{Progress, Stage, TrialPlanner, grasp_domain};

/// A scored attempt, for `trial/result`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttemptRecord {
    pub trial: u32,
    pub attempt: u32,
    pub method: Method,
    pub query: [f64; DIM],
    pub contacts: [FingerContact; FINGERS],
    pub evaluation: Evaluation,
    pub progress: Progress,
}

/// What the process should publish after an input.
#[derive(Debug, Clone, Default)]
pub struct Outbox {
    pub command: Option<HandCommand>,
    pub attempt: Option<AttemptRecord>,
    /// The trial finished: its last progress.
    pub summary: Option<(u32, Method, Progress)>,
}

struct Pending {
    attempt: u32,
    query: [f64; DIM],
    /// Fingertip targets (world) the IK reached, for a refused command.
    tips: [[f64; 3]; FINGERS],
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
}

/// The planner between trials.
pub struct Session {
    config: PlannerConfig,
    hand: HandModel,
    trial: Option<Trial>,
}

impl Session {
    pub fn new(config: PlannerConfig, hand: HandModel) -> Self {
        Self {
            config,
            hand,
            trial: None,
        }
    }

    fn current(&mut self, trial: u32) -> Option<&mut Trial> {
        self.trial
            .as_mut()
            .filter(|t| t.control.header.trial == trial)
    }

    pub fn on_control(&mut self, control: &TrialControl) {
        match Phase::try_from(control.phase) {
            Ok(Phase::Start) => {
                info!(
                    trial = control.header.trial,
                    object = control.object_name(),
                    "trial start"
                );
                self.trial = Some(Trial {
                    control: *control,
                    method: Method::try_from(control.method).unwrap_or(Method::Bo),
                    camera: None,
                    model: None,
                    planner: None,
                    pending: None,
                    next_attempt: 1,
                });
            }
            _ => self.trial = None,
        }
    }

    pub fn on_cloud(&mut self, trial: u32, points: &[[f32; 3]]) -> Outbox {
        if let Some(t) = self.current(trial) {
            t.camera = Some(points.iter().map(|p| p.map(f64::from)).collect());
        }
        self.advance()
    }

    pub fn on_model(&mut self, model: &GpisModel) -> Outbox {
        if let Some(t) = self.current(model.header.trial) {
            t.model = Some(Box::new(*model));
        }
        let includes_pending = self
            .trial
            .as_ref()
            .and_then(|t| t.pending.as_ref())
            .is_some_and(|p| p.done && model.header.attempt >= p.attempt);
        if includes_pending {
            return self.finish_attempt(false);
        }
        self.advance()
    }

    pub fn on_contacts(&mut self, contacts: &ContactSet) {
        let attempt = contacts.header.attempt;
        if let Some(p) = self
            .current(contacts.header.trial)
            .and_then(|t| t.pending.as_mut())
            .filter(|p| p.attempt == attempt && !p.done)
        {
            p.contacts = contacts.fingers;
        }
    }

    pub fn on_state(&mut self, state: &HandState) -> Outbox {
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
                Outbox::default()
            }
            Ok(HandStatus::Moving) | Ok(HandStatus::Idle) => Outbox::default(),
            _ => self.finish_attempt(true),
        }
    }

    /// Scores the attempt without waiting for its model (the shape model is late or absent).
    pub fn on_model_timeout(&mut self) -> Outbox {
        let waiting = self
            .trial
            .as_ref()
            .and_then(|t| t.pending.as_ref())
            .is_some_and(|p| p.done);
        if waiting {
            warn!("no gpis/model for the last attempt: scoring it with the model at hand");
            return self.finish_attempt(false);
        }
        Outbox::default()
    }

    /// Whether the last attempt waits for its shape model.
    pub fn waiting_for_model(&self) -> bool {
        self.trial
            .as_ref()
            .and_then(|t| t.pending.as_ref())
            .is_some_and(|p| p.done)
    }

    fn finish_attempt(&mut self, refused: bool) -> Outbox {
        let config = self.config;
        let Some(t) = self.trial.as_mut() else {
            return Outbox::default();
        };
        let (Some(p), Some(model), Some(planner)) =
            (t.pending.take(), t.model.as_ref(), t.planner.as_mut())
        else {
            return Outbox::default();
        };
        let evaluation = if refused {
            score_refused(&p.tips, model, &config)
        } else {
            let seed = t.control.seed ^ (u64::from(p.attempt) << 20) ^ 0x5F0C;
            score(
                &p.contacts,
                model,
                &config,
                &mut ChaCha8Rng::seed_from_u64(seed),
            )
        };
        planner.tell(&p.query, evaluation);
        let record = AttemptRecord {
            trial: t.control.header.trial,
            attempt: p.attempt,
            method: t.method,
            query: p.query,
            contacts: p.contacts,
            evaluation,
            progress: planner.progress(),
        };
        info!(
            attempt = p.attempt,
            pfc = evaluation.pfc,
            y = evaluation.y,
            best_pfc = record.progress.best_pfc,
            stable = record.progress.stable,
            "attempt scored"
        );
        let mut out = self.advance();
        out.attempt = Some(record);
        out
    }

    /// Starts the search once the model and cloud are in, and sends the next attempt.
    fn advance(&mut self) -> Outbox {
        let config = self.config;
        let Some(t) = self.trial.as_mut() else {
            return Outbox::default();
        };
        if t.pending.is_some() {
            return Outbox::default();
        }
        if t.planner.is_none() {
            let (Some(model), Some(camera)) = (t.model.as_ref(), t.camera.as_ref()) else {
                return Outbox::default();
            };
            let Some(domain) = grasp_domain(camera) else {
                warn!("the camera cloud is empty: nothing to grasp");
                return Outbox::default();
            };
            match TrialPlanner::new(
                t.method,
                config,
                domain,
                camera.clone(),
                model.com_mean,
                t.control.seed,
                t.control.n_stop,
            ) {
                Ok(p) => t.planner = Some(p),
                Err(e) => {
                    warn!("cannot plan this trial: {e}");
                    return Outbox::default();
                }
            }
        }
        let planner = t.planner.as_mut().expect("set above");
        if planner.stage() == Stage::Finished {
            let summary = (t.control.header.trial, t.method, planner.progress());
            self.trial = None;
            return Outbox {
                summary: Some(summary),
                ..Outbox::default()
            };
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
        let mut command: HandCommand = bytemuck::Zeroable::zeroed();
        command.header.trial = t.control.header.trial;
        command.header.attempt = attempt;
        command.wrist = from_isometry(&target.wrist);
        command.joint_targets = target.solution.joints;
        command.mode = HandMode::CloseGuarded.as_u32();
        Outbox {
            command: Some(command),
            ..Outbox::default()
        }
    }
}
