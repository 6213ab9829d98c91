//! The supervision loop: start processes when their dependencies are ready, watch them,
//! restart the ones that fail (with back-off), forward SIGINT/SIGTERM, and stop everything
//! (signal, grace period, SIGKILL) when the run completes, fails or is interrupted.

use std::time::{Duration, Instant};

use nix::sys::signal::Signal;
use serde::Serialize;
use signal_hook::consts::{SIGINT, SIGTERM};
use signal_hook::iterator::Signals;
use tracing::{error, info, warn};

use crate::child::{RunPaths, RunningChild, log_tail};
use crate::config::{Pipeline, Readiness, RestartPolicy, Role};

/// How often the loop looks at its children.
const POLL: Duration = Duration::from_millis(10);
/// Log lines of a failed process shown in the error.
const TAIL_LINES: usize = 15;

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Ending {
    /// Every job finished successfully.
    Completed,
    /// Stopped by SIGINT or SIGTERM (the signal number).
    Interrupted(i32),
    /// A required process failed for good.
    Failed {
        /// The process.
        process: String,
        /// Why it failed, with its restarts.
        reason: String,
    },
}

enum State {
    /// Not started: waiting for its dependencies to be ready.
    Waiting,
    Starting {
        child: RunningChild,
        deadline: Instant,
    },
    Running {
        child: RunningChild,
    },
    Backoff {
        until: Instant,
    },
    /// Exited and will not be started again.
    Finished {
        success: bool,
    },
}

struct Slot {
    state: State,
    starts: u32,
    restarts: u32,
    /// When the restarts within the restart window happened.
    recent: std::collections::VecDeque<Instant>,
    last_exit: Option<String>,
}

/// The live state of one process, as written to `processes.json`.
#[derive(Debug, Serialize)]
struct ProcessStatus<'a> {
    name: &'a str,
    state: &'static str,
    pid: Option<u32>,
    starts: u32,
    restarts: u32,
    last_exit: Option<&'a str>,
}

/// What a run does besides keeping its processes alive (a trial protocol, say): polled on
/// every tick of the supervision loop, told once when the pipeline stops.
pub trait Protocol {
    /// What a failed tick says.
    type Error: std::fmt::Display;

    /// One tick; `services_ready` says every service has started and reported ready.
    /// `Ok(true)` completes the run; an error fails it.
    fn poll(&mut self, services_ready: bool) -> Result<bool, Self::Error>;

    /// The pipeline is stopping (completed, failed or interrupted).
    fn shutdown(&mut self) -> Result<(), Self::Error>;
}

/// The protocol of a pipeline that only runs its processes (and jobs).
pub struct NoProtocol;

impl Protocol for NoProtocol {
    type Error = std::convert::Infallible;

    fn poll(&mut self, _: bool) -> Result<bool, Self::Error> {
        Ok(false)
    }

    fn shutdown(&mut self) -> Result<(), Self::Error> {
        Ok(())
    }
}

/// Runs a pipeline until it completes, fails or is interrupted.
pub struct Supervisor<'a> {
    pipeline: &'a Pipeline,
    paths: &'a RunPaths,
    slots: Vec<Slot>,
    signals: Signals,
    last_status: String,
}

impl<'a> Supervisor<'a> {
    /// Registers the signal handlers; nothing starts yet.
    pub fn new(pipeline: &'a Pipeline, paths: &'a RunPaths) -> std::io::Result<Self> {
        let slots = pipeline
            .processes
            .iter()
            .map(|_| Slot {
                state: State::Waiting,
                starts: 0,
                restarts: 0,
                recent: std::collections::VecDeque::new(),
                last_exit: None,
            })
            .collect();
        Ok(Self {
            pipeline,
            paths,
            slots,
            signals: Signals::new([SIGINT, SIGTERM])?,
            last_status: String::new(),
        })
    }

    /// Supervises until the end, polling `protocol` on every tick, and returns how the run
    /// ended; every child has exited then.
    pub fn run<P: Protocol>(mut self, protocol: &mut P) -> Ending {
        let has_jobs = self.pipeline.processes.iter().any(|p| p.role == Role::Job);
        let ending = loop {
            if let Some(sig) = self.signals.pending().next() {
                info!("received signal {sig}; stopping the pipeline");
                break Ending::Interrupted(sig);
            }
            if let Some(failure) = self.step() {
                break failure;
            }
            if has_jobs && self.jobs_done() {
                info!("every job finished; stopping the pipeline");
                break Ending::Completed;
            }
            match protocol.poll(self.services_ready()) {
                Ok(true) => {
                    info!("the protocol is done; stopping the pipeline");
                    break Ending::Completed;
                }
                Ok(false) => {}
                Err(e) => {
                    break Ending::Failed {
                        process: "supervisor".into(),
                        reason: e.to_string(),
                    };
                }
            }
            self.write_status();
            std::thread::sleep(POLL);
        };
        if let Err(e) = protocol.shutdown() {
            warn!("could not announce the shutdown: {e}");
        }
        let forward = match ending {
            Ending::Interrupted(SIGINT) => Signal::SIGINT,
            _ => Signal::SIGTERM,
        };
        self.stop_all(forward);
        self.write_status();
        ending
    }

    /// Every service has started and reported ready.
    fn services_ready(&self) -> bool {
        self.pipeline
            .processes
            .iter()
            .zip(&self.slots)
            .filter(|(p, _)| p.role == Role::Service)
            .all(|(_, s)| matches!(s.state, State::Running { .. }))
    }

    fn jobs_done(&self) -> bool {
        self.pipeline
            .processes
            .iter()
            .zip(&self.slots)
            .filter(|(p, _)| p.role == Role::Job)
            .all(|(_, s)| matches!(s.state, State::Finished { success: true }))
    }

    /// One pass over every process; returns the failure that ends the run, if any.
    fn step(&mut self) -> Option<Ending> {
        let now = Instant::now();
        let pipeline = self.pipeline;
        for &i in &pipeline.start_order {
            let spec = &pipeline.processes[i];
            let deps_ready = spec
                .after
                .iter()
                .all(|&d| matches!(self.slots[d].state, State::Running { .. }));
            let state = std::mem::replace(&mut self.slots[i].state, State::Waiting);
            let next = match state {
                State::Waiting if deps_ready => self.start(i),
                State::Backoff { until } if now >= until => self.start(i),
                State::Starting {
                    mut child,
                    deadline,
                } => match child.try_wait() {
                    Some(status) => self.exited(i, status.to_string(), status.success()),
                    None if spec.ready == Readiness::Started || child.is_ready() => {
                        info!(process = %spec.name, pid = child.pid(), "ready");
                        State::Running { child }
                    }
                    None if now >= deadline => {
                        warn!(process = %spec.name, "not ready within {:?}; killing it", spec.ready_timeout);
                        child.signal(Signal::SIGKILL);
                        let _ = child.child.wait();
                        self.exited(
                            i,
                            format!("not ready within {:?}", spec.ready_timeout),
                            false,
                        )
                    }
                    None => State::Starting { child, deadline },
                },
                State::Running { mut child } => match child.try_wait() {
                    Some(status) => self.exited(i, status.to_string(), status.success()),
                    None => State::Running { child },
                },
                other => other,
            };
            self.slots[i].state = next;
            if let State::Finished { success: false } = self.slots[i].state
                && spec.required
            {
                let reason = self.slots[i].last_exit.clone().unwrap_or_default();
                return Some(Ending::Failed {
                    process: spec.name.clone(),
                    reason,
                });
            }
        }
        None
    }

    fn start(&mut self, i: usize) -> State {
        let spec = &self.pipeline.processes[i];
        let paths = self.paths;
        let slot = &mut self.slots[i];
        slot.starts += 1;
        let start = slot.starts;
        match RunningChild::spawn(spec, paths, start, &self.pipeline.base) {
            Ok(child) => {
                info!(process = %spec.name, pid = child.pid(), start, "started");
                State::Starting {
                    child,
                    deadline: Instant::now() + spec.ready_timeout,
                }
            }
            Err(e) => self.exited(i, format!("could not be spawned: {e}"), false),
        }
    }

    /// Decides what follows an exit: restart after back-off, or finished.
    fn exited(&mut self, i: usize, how: String, success: bool) -> State {
        let spec = &self.pipeline.processes[i];
        let slot = &mut self.slots[i];
        slot.last_exit = Some(how.clone());
        let job_done = spec.role == Role::Job && success;
        let wants_restart = !job_done
            && match spec.restart.policy {
                RestartPolicy::Never => false,
                RestartPolicy::OnFailure => !success,
                RestartPolicy::Always => true,
            };
        let now = Instant::now();
        let window = Duration::from_millis(spec.restart.window_ms);
        while slot
            .recent
            .front()
            .is_some_and(|&t| now.duration_since(t) > window)
        {
            slot.recent.pop_front();
        }
        if wants_restart && (slot.recent.len() as u32) < spec.restart.max_restarts {
            slot.restarts += 1;
            slot.recent.push_back(now);
            let wait = spec.restart.backoff(slot.recent.len() as u32);
            warn!(
                process = %spec.name,
                "{how}; restarting in {wait:?} (restart {} of {} within {window:?})",
                slot.recent.len(), spec.restart.max_restarts
            );
            return State::Backoff {
                until: Instant::now() + wait,
            };
        }
        if success {
            info!(process = %spec.name, "finished ({how})");
        } else {
            let log = self.paths.log_file(&spec.name);
            let tail = log_tail(&log, TAIL_LINES);
            let reason = if wants_restart {
                format!(
                    "{how}, after {} restarts within {window:?}",
                    slot.recent.len()
                )
            } else {
                how
            };
            slot.last_exit = Some(reason.clone());
            error!(process = %spec.name, "failed for good: {reason}\n--- last lines of {} ---\n{tail}", log.display());
        }
        State::Finished { success }
    }

    /// Sends `signal` to every live child, waits the grace period, then SIGKILLs the rest.
    /// A second SIGINT/SIGTERM during the grace period kills at once.
    fn stop_all(&mut self, signal: Signal) {
        for slot in &self.slots {
            if let State::Starting { child, .. } | State::Running { child } = &slot.state {
                child.signal(signal);
            }
        }
        let deadline =
            Instant::now() + Duration::from_millis(self.pipeline.section.stop_timeout_ms);
        loop {
            let mut alive = 0;
            for (spec, slot) in self.pipeline.processes.iter().zip(&mut self.slots) {
                if let State::Starting { child, .. } | State::Running { child } = &mut slot.state {
                    match child.try_wait() {
                        Some(status) => {
                            info!(process = %spec.name, "stopped ({status})");
                            slot.last_exit = Some(status.to_string());
                            slot.state = State::Finished {
                                success: status.success(),
                            };
                        }
                        None => alive += 1,
                    }
                }
            }
            if alive == 0 {
                return;
            }
            let hurry = self.signals.pending().next().is_some();
            if hurry || Instant::now() >= deadline {
                for (spec, slot) in self.pipeline.processes.iter().zip(&mut self.slots) {
                    if let State::Starting { child, .. } | State::Running { child } =
                        &mut slot.state
                    {
                        warn!(process = %spec.name, "still running; sending SIGKILL");
                        child.signal(Signal::SIGKILL);
                        let status = child.child.wait().ok();
                        slot.last_exit = status.map(|s| s.to_string());
                        slot.state = State::Finished { success: false };
                    }
                }
                return;
            }
            std::thread::sleep(POLL);
        }
    }

    /// Writes `processes.json` when something changed, atomically.
    fn write_status(&mut self) {
        let statuses: Vec<ProcessStatus<'_>> = self
            .pipeline
            .processes
            .iter()
            .zip(&self.slots)
            .map(|(spec, slot)| {
                let (state, pid) = match &slot.state {
                    State::Waiting => ("waiting", None),
                    State::Starting { child, .. } => ("starting", Some(child.pid())),
                    State::Running { child } => ("running", Some(child.pid())),
                    State::Backoff { .. } => ("backoff", None),
                    State::Finished { success: true } => ("finished", None),
                    State::Finished { success: false } => ("failed", None),
                };
                ProcessStatus {
                    name: &spec.name,
                    state,
                    pid,
                    starts: slot.starts,
                    restarts: slot.restarts,
                    last_exit: slot.last_exit.as_deref(),
                }
            })
            .collect();
        let text = serde_json::to_string_pretty(&statuses).expect("status always serialises");
        if text == self.last_status {
            return;
        }
        let path = self.paths.folder.processes();
        let tmp = path.with_extension("json.tmp");
        if let Err(e) = std::fs::write(&tmp, &text).and_then(|_| std::fs::rename(&tmp, &path)) {
            warn!("cannot write {}: {e}", path.display());
        }
        self.last_status = text;
    }
}
