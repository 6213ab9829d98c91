//! The trial protocol of an exploring pipeline: the supervisor announces each trial on
//! `trial/control` once every service is ready, collects the planner's `trial/result`
//! records (appending each attempt to `results.jsonl` as it comes), shows progress, and ends
//! the run when the last trial's summary arrives.

use std::collections::HashSet;

use glance_runtime::{Instance, ProcessContext, Publisher, RunFolder, RuntimeError, Subscriber};
use glance_supervisor::supervise::Protocol;
use indicatif::{ProgressBar, ProgressStyle};
use shared_types::text::encode_name;
use shared_types::{
    Method, Phase, ResultKind, Stage, TrialControl, TrialFault, TrialResult, topics,
};
use tracing::{error, info};

use crate::results::{ResultLine, ResultsFile};
use crate::spec::{TrialQueue, TrialSpec};
use crate::summary::{TrialFailure, TrialSummary};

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
    seen: HashSet<(u32, u32, ResultKind)>,
    last_offer: std::time::Instant,
    /// Summaries of the finished trials.
    summaries: Vec<TrialSummary>,
    /// Trials that could not go on.
    failures: Vec<TrialFailure>,
    results: ResultsFile,
    progress: ProgressBar,
    // The node goes last: the ports above must close before it.
    control: Publisher<TrialControl>,
    results_in: Subscriber<TrialResult>,
    faults_in: Subscriber<TrialFault>,
    _ctx: ProcessContext,
}

impl TrialRunner {
    /// The summaries of the finished trials and the failed ones; the runner's node goes
    /// with it.
    pub fn into_records(self) -> (Vec<TrialSummary>, Vec<TrialFailure>) {
        (self.summaries, self.failures)
    }

    /// Runs the trials of `queue`, appending results in `run_dir` and advancing `progress`.
    /// `written` is what the run folder's `results.jsonl` already holds (a resumed run): those
    /// records are not written again, and trials with a summary there are not run again.
    pub fn new(
        queue: TrialQueue,
        progress: ProgressBar,
        instance: &Instance,
        folder: &RunFolder,
        written: &[ResultLine],
    ) -> Result<Self, RuntimeError> {
        let ctx = ProcessContext::new("supervisor", Stage::Supervisor, instance.clone())?;
        let control = ctx.publisher(&topics::TRIAL_CONTROL)?;
        let results_in = ctx.subscriber(&topics::TRIAL_RESULT)?;
        let faults_in = ctx.subscriber(&topics::TRIAL_FAULT)?;
        let results = crate::results::open(folder)?;
        let mut summaries = Vec::new();
        let mut seen = HashSet::new();
        for line in written {
            seen.insert((line.trial, line.attempt, line.kind));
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

    /// A process says the running trial cannot go on: it is recorded as failed with the
    /// reason (terminal, log, `results.jsonl`) and the next trial starts.
    fn fail(&mut self, trial: u32, reason: String) -> Result<(), RuntimeError> {
        let Some(spec) = self.running.clone().filter(|s| s.trial == trial) else {
            return Ok(());
        };
        let failure = TrialFailure {
            trial,
            object: spec.object.clone(),
            method: spec.method,
            reason,
        };
        error!("{failure}");
        self.progress.println(format!("error: {failure}"));
        let line = ResultLine {
            reason: Some(failure.reason.clone()),
            ..ResultLine::empty(&spec, ResultKind::Failed, 0)
        };
        if self.seen.insert((trial, 0, line.kind)) {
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
        let method = spec.method;
        self.control.publish(|c| {
            c.header.trial = spec.trial;
            c.object = object;
            c.seed = spec.seed;
            c.method = method.as_u32();
            c.phase = Phase::Start.as_u32();
            c.n_stop = spec.attempts;
            c.goal_grasps = spec.goal.map_or(0, |g| g.grasps);
            c.goal_pfc = spec.goal.map_or(0.0, |g| g.pfc);
        })
    }

    fn record(&mut self, r: &TrialResult) -> Result<(), RuntimeError> {
        let Some(spec) = self.running.clone().filter(|s| s.trial == r.header.trial) else {
            return Ok(());
        };
        let kind = ResultKind::try_from(r.kind).unwrap_or(ResultKind::Attempt);
        if !self.seen.insert((r.header.trial, r.header.attempt, kind)) {
            return Ok(());
        }
        let summary = kind == ResultKind::Summary;
        let line = ResultLine::of(&spec, r);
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
}

/// The protocol failed: the supervisor's nodes or the results file.
#[derive(Debug, thiserror::Error)]
#[error("running the trials: {0}")]
pub struct RunnerError(#[from] RuntimeError);

impl Protocol for TrialRunner {
    type Error = RunnerError;

    /// One look at the trials; `ready` tells whether every service is up. Returns true when
    /// every trial has finished.
    fn poll(&mut self, ready: bool) -> Result<bool, RunnerError> {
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

    /// Tells every process the pipeline is stopping.
    fn shutdown(&mut self) -> Result<(), RunnerError> {
        Ok(self.control.publish(|c| {
            c.phase = Phase::Shutdown.as_u32();
            c.method = Method::Bo.as_u32();
        })?)
    }
}
