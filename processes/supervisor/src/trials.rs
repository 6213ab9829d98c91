//! The trials of an exploring pipeline: the supervisor announces each trial on
//! `trial/control` once every service is ready, collects the planner's `trial/result`
//! records (appending each attempt to `results.jsonl` as it comes), shows progress, and ends
//! the run when the last trial's summary arrives.

use std::collections::VecDeque;
use std::path::Path;
use std::sync::{Arc, Mutex};

use glance_runtime::{Instance, ProcessContext, Publisher, RuntimeError, Subscriber};
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};
use shared_types::text::encode_name;
use shared_types::{
    Method, Phase, ResultKind, Stage, TrialControl, TrialFault, TrialResult, topics,
};
use tracing::{error, info};

use crate::config::TrialsSection;
use crate::results::{ResultLine, ResultsFile};

/// One trial to run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialSpec {
    pub trial: u32,
    pub object: String,
    pub method: String,
    pub seed: u64,
    pub attempts: u32,
}

/// Every object with every method, `trials` times, numbered from 1.
pub fn plan(section: &TrialsSection) -> Vec<TrialSpec> {
    let mut out = Vec::new();
    for object in &section.objects {
        for method in &section.methods {
            for _ in 0..section.trials {
                let trial = out.len() as u32 + 1;
                out.push(TrialSpec {
                    trial,
                    object: object.clone(),
                    method: method.clone(),
                    seed: section.seed + u64::from(trial),
                    attempts: section.attempts,
                });
            }
        }
    }
    out
}

/// One finished trial, as `summary.json` lists it.
#[derive(Debug, Clone, Serialize)]
pub struct TrialSummary {
    pub trial: u32,
    pub object: String,
    pub method: String,
    pub seed: u64,
    pub n_stop: u32,
    pub attempts: u32,
    pub best_pfc: f64,
    pub best_y: f64,
    pub stable_grasps: u32,
    /// Stable grasps tested with lift and shake, and how many passed each.
    pub hold_tests: u32,
    pub lift_passed: u32,
    pub shake_passed: u32,
    /// How the shape model changed from the first to the last attempt (the report fills it).
    pub shape: Option<crate::report::evolution::Evolution>,
}

impl From<&ResultLine> for TrialSummary {
    /// The summary a trial's `summary` line holds (no shape evolution yet).
    fn from(line: &ResultLine) -> Self {
        Self {
            trial: line.trial,
            object: line.object.clone(),
            method: line.method.clone(),
            seed: line.seed,
            n_stop: line.n_stop,
            attempts: line.attempts,
            best_pfc: line.pfc,
            best_y: line.y,
            stable_grasps: line.stable_grasps,
            hold_tests: line.hold_tests,
            lift_passed: line.lift_passed,
            shake_passed: line.shake_passed,
            shape: None,
        }
    }
}

/// A trial that could not go on, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialFailure {
    pub trial: u32,
    pub object: String,
    pub method: String,
    pub reason: String,
}

impl std::fmt::Display for TrialFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "trial {} ({}, {}) failed: {}",
            self.trial, self.object, self.method, self.reason
        )
    }
}

/// Trials waiting to run, shared by the pipelines of an experiment (each takes the next when
/// it is free) or owned by one run.
#[derive(Debug, Clone, Default)]
pub struct TrialQueue(Arc<Mutex<VecDeque<TrialSpec>>>);

impl TrialQueue {
    pub fn new(trials: impl IntoIterator<Item = TrialSpec>) -> Self {
        Self(Arc::new(Mutex::new(trials.into_iter().collect())))
    }

    fn take(&self) -> Option<TrialSpec> {
        self.0.lock().expect("no holder panics").pop_front()
    }

    /// Keeps only the trials `keep` accepts.
    pub fn retain(&self, keep: impl FnMut(&TrialSpec) -> bool) {
        self.0.lock().expect("no holder panics").retain(keep)
    }

    /// Trials not taken yet.
    pub fn len(&self) -> usize {
        self.0.lock().expect("no holder panics").len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The progress line of trials: `trials` long, its message the latest attempt.
pub fn progress_bar(trials: u64) -> ProgressBar {
    let progress = ProgressBar::new(trials);
    progress.set_style(
        ProgressStyle::with_template(
            "{prefix} [{elapsed_precise}] {bar:20} {pos}/{len} trials  {msg}",
        )
        .expect("valid template"),
    );
    progress.set_prefix("glance");
    progress
}

/// Announces trials and collects their results.
pub struct TrialRunner {
    queue: TrialQueue,
    running: Option<TrialSpec>,
    best_pfc: f64,
    /// Records already written (this session or one before, in the same run folder), so a
    /// restarted planner's replays are not written twice.
    seen: std::collections::HashSet<(u32, u32, String)>,
    last_offer: std::time::Instant,
    /// Summaries of the finished trials.
    pub summaries: Vec<TrialSummary>,
    /// Trials that could not go on.
    pub failures: Vec<TrialFailure>,
    results: ResultsFile,
    progress: ProgressBar,
    // The node goes last: the ports above must close before it.
    control: Publisher<TrialControl>,
    results_in: Subscriber<TrialResult>,
    faults_in: Subscriber<TrialFault>,
    _ctx: ProcessContext,
}

impl TrialRunner {
    /// Runs the trials of `queue`, appending results in `run_dir` and advancing `progress`.
    /// `written` is what the run folder's `results.jsonl` already holds (a resumed run): those
    /// records are not written again, and trials with a summary there are not run again.
    pub fn new(
        queue: TrialQueue,
        progress: ProgressBar,
        instance: &Instance,
        run_dir: &Path,
        written: &[ResultLine],
    ) -> Result<Self, RuntimeError> {
        let ctx = ProcessContext::new("supervisor", Stage::Supervisor, instance.clone())?;
        let control = ctx.publisher(&topics::TRIAL_CONTROL)?;
        let results_in = ctx.subscriber(&topics::TRIAL_RESULT)?;
        let faults_in = ctx.subscriber(&topics::TRIAL_FAULT)?;
        let results = ResultsFile::open(run_dir)?;
        let mut summaries = Vec::new();
        let mut seen = std::collections::HashSet::new();
        for line in written {
            seen.insert((line.trial, line.attempt, line.kind.clone()));
            if line.is_summary() {
                summaries.push(TrialSummary::from(line));
            }
        }
        queue.retain(|spec| !summaries.iter().any(|s| s.trial == spec.trial));
        Ok(Self {
            queue,
            running: None,
            best_pfc: 0.0,
            seen,
            last_offer: std::time::Instant::now(),
            summaries,
            failures: Vec::new(),
            results,
            progress,
            control,
            results_in,
            faults_in,
            _ctx: ctx,
        })
    }

    /// One look at the trials; `ready` tells whether every service is up. Returns true when
    /// every trial has finished.
    pub fn poll(&mut self, ready: bool) -> Result<bool, RuntimeError> {
        if self.running.is_none() {
            if !ready {
                return Ok(self.queue.is_empty());
            }
            let Some(spec) = self.queue.take() else {
                return Ok(true);
            };
            self.start(&spec)?;
            self.running = Some(spec);
            self.best_pfc = 0.0;
        }
        if self.last_offer.elapsed() > std::time::Duration::from_secs(1) {
            // A restarted process learns the running trial from the history.
            self.control.offer_history()?;
            self.last_offer = std::time::Instant::now();
        }
        let mut records = Vec::new();
        self.results_in.drain(|m| records.push(*m.payload))?;
        for r in records {
            self.record(&r)?;
        }
        let mut faults = Vec::new();
        self.faults_in
            .drain(|m| faults.push((m.payload.header.trial, m.payload.message().to_owned())))?;
        for (trial, reason) in faults {
            self.fail(trial, reason)?;
        }
        Ok(self.running.is_none() && self.queue.is_empty())
    }

    /// A process says the running trial cannot go on: it is recorded as failed with the
    /// reason (terminal, log, `results.jsonl`) and the next trial starts.
    fn fail(&mut self, trial: u32, reason: String) -> Result<(), RuntimeError> {
        let Some(spec) = self.running.clone().filter(|s| s.trial == trial) else {
            return Ok(());
        };
        let failure = TrialFailure {
            trial,
            object: spec.object.clone(),
            method: spec.method.clone(),
            reason,
        };
        error!("{failure}");
        self.progress.println(format!("error: {failure}"));
        let line = ResultLine {
            reason: Some(failure.reason.clone()),
            ..ResultLine::empty(&spec, ResultKind::Failed, 0)
        };
        if self.seen.insert((trial, 0, line.kind.clone())) {
            self.results.append(&line)?;
        }
        self.failures.push(failure);
        self.progress.inc(1);
        self.end(trial)
    }

    fn end(&mut self, trial: u32) -> Result<(), RuntimeError> {
        self.running = None;
        self.control.publish(|c| {
            c.header.trial = trial;
            c.phase = Phase::End.as_u32();
            c.method = Method::Bo.as_u32();
        })
    }

    fn start(&mut self, spec: &TrialSpec) -> Result<(), RuntimeError> {
        info!(trial = spec.trial, object = %spec.object, method = %spec.method, "trial start");
        let object = encode_name(&spec.object).expect("checked in the config");
        let method = Method::from_label(&spec.method).expect("checked in the config");
        self.control.publish(|c| {
            c.header.trial = spec.trial;
            c.object = object;
            c.seed = spec.seed;
            c.method = method.as_u32();
            c.phase = Phase::Start.as_u32();
            c.n_stop = spec.attempts;
        })
    }

    fn record(&mut self, r: &TrialResult) -> Result<(), RuntimeError> {
        let Some(spec) = self.running.clone().filter(|s| s.trial == r.header.trial) else {
            return Ok(());
        };
        let kind = ResultKind::try_from(r.kind).unwrap_or(ResultKind::Attempt);
        if !self
            .seen
            .insert((r.header.trial, r.header.attempt, kind.label().to_owned()))
        {
            return Ok(());
        }
        let summary = kind == ResultKind::Summary;
        let line = ResultLine {
            pfc: r.pfc,
            y: r.y,
            stable_grasps: r.stable_grasps,
            attempts: r.attempts,
            query: r.query,
            hold_tests: r.hold_tests,
            lift_passed: r.lift_passed,
            shake_passed: r.shake_passed,
            lift_displacement: r.lift_displacement,
            shake_displacement: r.shake_displacement,
            touched: r.contacts.map(|c| c.valid == 1),
            contacts: r.contacts.map(|c| c.point),
            ..ResultLine::empty(&spec, kind, r.header.attempt)
        };
        self.results.append(&line)?;
        if kind == ResultKind::Hold {
            self.progress.set_message(format!(
                "trial {} {} {}: lift and shake of a stable grasp",
                spec.trial, spec.object, spec.method
            ));
            return Ok(());
        }
        self.best_pfc = self.best_pfc.max(r.pfc);
        self.progress.set_message(format!(
            "trial {} {} {}: attempt {}, best PFC {:.2}, stable grasps {}",
            spec.trial, spec.object, spec.method, r.attempts, self.best_pfc, r.stable_grasps
        ));
        if summary {
            self.progress.inc(1);
            self.summaries.push(TrialSummary::from(&line));
            self.end(r.header.trial)?;
        }
        Ok(())
    }

    /// Tells every process the pipeline is stopping.
    pub fn shutdown(&mut self) -> Result<(), RuntimeError> {
        self.control.publish(|c| {
            c.phase = Phase::Shutdown.as_u32();
            c.method = Method::Bo.as_u32();
        })
    }
}
