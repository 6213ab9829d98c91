//! A recording indexed the way a driver is asked: by trial, and by command
//! `(trial, attempt, step)`.

use std::collections::HashMap;

use glance_recorder::{RecordError, Recording};
use shared_types::{
    HandCommand, HandMode, HandState, Header, Method, Phase, PointCloud, TactileFrame,
    TrialControl, topics,
};

/// Which command `(trial, attempt, step)` a payload belongs to.
pub type CommandId = (u32, u32, u32);

/// Why a recording cannot be played, or a command not answered from it.
#[derive(Debug, thiserror::Error)]
pub enum ScriptError {
    /// The recording cannot be read.
    #[error(transparent)]
    Record(#[from] RecordError),
    /// The trial the pipeline starts is not the recorded one.
    #[error("trial {trial}: {problem}")]
    Trial {
        /// The trial.
        trial: u32,
        /// What differs.
        problem: String,
    },
    /// A command that the recording does not have, or has otherwise.
    #[error("trial {trial}, attempt {attempt}, step {step}: {problem}")]
    Command {
        /// The trial.
        trial: u32,
        /// The attempt.
        attempt: u32,
        /// The step.
        step: u32,
        /// What differs.
        problem: String,
    },
}

/// The recorded driver side of a run.
#[derive(Debug, Default)]
pub struct Script {
    starts: HashMap<u32, TrialControl>,
    clouds: HashMap<u32, PointCloud>,
    commands: HashMap<CommandId, HandCommand>,
    replies: HashMap<CommandId, HandState>,
    frames: HashMap<CommandId, Vec<TactileFrame>>,
    truths: HashMap<String, Vec<u8>>,
}

fn id_of(header: &Header, step: u32) -> CommandId {
    (header.trial, header.attempt, step)
}

/// A header with the identity of `header` and none of its stamps: a replayed payload is
/// stamped anew as it passes this run's stages.
pub fn fresh(header: &Header) -> Header {
    Header {
        seq: header.seq,
        trial: header.trial,
        attempt: header.attempt,
        ..Header::default()
    }
}

impl Script {
    /// Indexes `recording`. The first of a command's repeats is kept (a repeat is answered
    /// with the recorded reply); the frames of each attempt are split into its closes where
    /// their numbers start again from 1 (a resent frame repeats its number and is kept once),
    /// and the k-th close of an attempt goes to its k-th guarded-close command.
    pub fn from_recording(recording: &Recording) -> Result<Self, ScriptError> {
        let mut script = Self::default();
        for c in recording.payloads(&topics::TRIAL_CONTROL)? {
            if Phase::try_from(c.phase) == Ok(Phase::Start) {
                if let Some(obj) = recording.truth_mesh(c.object_name()) {
                    script
                        .truths
                        .insert(c.object_name().to_owned(), obj.to_vec());
                }
                script.starts.entry(c.header.trial).or_insert(c);
            }
        }
        for cloud in recording.payloads(&topics::CAMERA_CLOUD)? {
            script.clouds.entry(cloud.header.trial).or_insert(cloud);
        }
        let mut closes: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
        for cmd in recording.payloads(&topics::HAND_COMMAND)? {
            let id = id_of(&cmd.header, cmd.step);
            if script.commands.insert(id, cmd).is_none()
                && HandMode::try_from(cmd.mode) == Ok(HandMode::CloseGuarded)
            {
                closes.entry((id.0, id.1)).or_default().push(id.2);
            }
        }
        for state in recording.payloads(&topics::HAND_STATE)? {
            script
                .replies
                .entry(id_of(&state.header, state.step))
                .or_insert(state);
        }
        let mut runs: HashMap<(u32, u32), Vec<Vec<TactileFrame>>> = HashMap::new();
        for frame in recording.payloads(&topics::TACTILE_FRAME)? {
            let (trial, attempt) = (frame.header.trial, frame.header.attempt);
            let number = frame_number(&frame);
            let run = runs.entry((trial, attempt)).or_default();
            let lost = |from: u32| ScriptError::Command {
                trial,
                attempt,
                step: 0,
                problem: format!(
                    "the recording lost tactile frames {from}..{} of a close",
                    number - 1
                ),
            };
            match run.last().and_then(|close| close.last()).map(frame_number) {
                // A frame sent again after a missed deadline.
                Some(last) if number == last => {}
                Some(last) if number == last + 1 => {
                    run.last_mut().expect("a close is open").push(frame);
                }
                Some(last) if number > last + 1 => return Err(lost(last + 1)),
                // The attempt's first close, or the numbers start again: its next close.
                _ if number == 1 => run.push(vec![frame]),
                _ => return Err(lost(1)),
            }
        }
        for ((trial, attempt), run) in runs {
            let mut steps = closes.remove(&(trial, attempt)).unwrap_or_default();
            steps.sort_unstable();
            if steps.len() < run.len() {
                return Err(ScriptError::Command {
                    trial,
                    attempt,
                    step: 0,
                    problem: format!(
                        "{} closes' tactile frames but {} guarded-close commands",
                        run.len(),
                        steps.len()
                    ),
                });
            }
            for (step, frames) in steps.into_iter().zip(run) {
                script.frames.insert((trial, attempt, step), frames);
            }
        }
        Ok(script)
    }

    /// The recorded camera cloud of the trial `start` announces, after checking that the start
    /// is the recorded one (object, method, seed, N_STOP, goal).
    pub fn start(&self, start: &TrialControl) -> Result<&PointCloud, ScriptError> {
        let trial = start.header.trial;
        let error = |problem: String| ScriptError::Trial { trial, problem };
        let recorded = self.starts.get(&trial).ok_or_else(|| {
            error(format!(
                "the recording has no trial {trial} (it has {})",
                self.trials()
            ))
        })?;
        let said = |c: &TrialControl| {
            format!(
                "{} with {}, seed {}, N_STOP {}, goal {} grasps over {}",
                c.object_name(),
                Method::try_from(c.method).map_or("an unknown method", |m| m.label()),
                c.seed,
                c.n_stop,
                c.goal_grasps,
                c.goal_pfc
            )
        };
        if said(recorded) != said(start) {
            return Err(error(format!(
                "the pipeline starts {}, the recording has {}",
                said(start),
                said(recorded)
            )));
        }
        self.clouds
            .get(&trial)
            .ok_or_else(|| error("the recording has no camera cloud for it".to_owned()))
    }

    /// The true surface (OBJ) of `object` the recorded driver wrote, if it wrote one.
    pub fn truth_mesh(&self, object: &str) -> Option<&[u8]> {
        self.truths.get(object).map(Vec::as_slice)
    }

    /// What the script holds, for `--check-config`.
    pub fn summary(&self) -> String {
        format!(
            "{}, {} commands, {} closes with tactile frames",
            self.trials(),
            self.commands.len(),
            self.frames.len()
        )
    }

    fn trials(&self) -> String {
        let mut trials: Vec<u32> = self.starts.keys().copied().collect();
        trials.sort_unstable();
        let list: Vec<String> = trials.iter().map(u32::to_string).collect();
        if list.is_empty() {
            "none".to_owned()
        } else {
            format!("trials {}", list.join(", "))
        }
    }

    /// The recorded frames and reply of `cmd`, after checking that it is the recorded command.
    pub fn answer(&self, cmd: &HandCommand) -> Result<(&[TactileFrame], &HandState), ScriptError> {
        let id = id_of(&cmd.header, cmd.step);
        let error = |problem: String| ScriptError::Command {
            trial: id.0,
            attempt: id.1,
            step: id.2,
            problem,
        };
        let recorded = self
            .commands
            .get(&id)
            .ok_or_else(|| error("the recording has no such command".to_owned()))?;
        if let Some(field) = differing_field(recorded, cmd) {
            return Err(error(format!(
                "the command differs from the recorded one in {field}: the planner has left the recording"
            )));
        }
        let reply = self
            .replies
            .get(&id)
            .ok_or_else(|| error("the recording has the command but not its reply".to_owned()))?;
        let frames = self.frames.get(&id).map_or(&[][..], Vec::as_slice);
        Ok((frames, reply))
    }
}

/// A frame's number within its close (its tag is `attempt << 32 | frame`).
pub fn frame_number(frame: &TactileFrame) -> u32 {
    (frame.header.seq & u64::from(u32::MAX)) as u32
}

/// The first field in which two commands differ, their stamps aside.
fn differing_field(a: &HandCommand, b: &HandCommand) -> Option<&'static str> {
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    if a.header.seq != b.header.seq {
        Some("header.seq")
    } else if a.mode != b.mode {
        Some("mode")
    } else if bits(&a.wrist.position) != bits(&b.wrist.position) {
        Some("wrist.position")
    } else if bits(&a.wrist.orientation) != bits(&b.wrist.orientation) {
        Some("wrist.orientation")
    } else if bits(&a.joint_targets) != bits(&b.joint_targets) {
        Some("joint_targets")
    } else if a.holding_force.to_bits() != b.holding_force.to_bits() {
        Some("holding_force")
    } else {
        None
    }
}
