//! The trials of an exploring pipeline: the supervisor announces each trial on
//! `trial/control` once every service is ready, collects the planner's `trial/result`
//! records (appending each attempt to `results.jsonl` as it comes), shows progress, and ends
//! the run when the last trial's summary arrives.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use glance_runtime::{Instance, ProcessContext, Publisher, RuntimeError, Subscriber};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use shared_types::text::encode_name;
use shared_types::{Method, Phase, ResultKind, Stage, TrialControl, TrialResult, topics};
use tracing::info;

use crate::config::TrialsSection;

/// One trial to run.
#[derive(Debug, Clone, PartialEq, Serialize)]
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
}

/// One line of `results.jsonl`.
#[derive(Debug, Clone, Serialize)]
pub struct ResultLine<'a> {
    pub trial: u32,
    pub object: &'a str,
    pub method: &'a str,
    pub kind: &'static str,
    pub attempt: u32,
    pub pfc: f64,
    pub y: f64,
    pub stable_grasps: u32,
    pub attempts: u32,
    pub query: [f64; 12],
    /// Hold records: 1/0; summary: counts over the tested grasps.
    pub hold_tests: u32,
    pub lift_passed: u32,
    pub shake_passed: u32,
    pub lift_displacement: f64,
    pub shake_displacement: f64,
    /// Per finger: whether it touched, and the contact point.
    pub touched: [bool; 3],
    pub contacts: [[f64; 3]; 3],
}

/// Announces trials and collects their results.
pub struct TrialRunner {
    plan: Vec<TrialSpec>,
    next: usize,
    running: Option<TrialSpec>,
    best_pfc: f64,
    /// Records already written, so a restarted planner's replays are not counted twice.
    seen: std::collections::HashSet<(u32, u32, u32)>,
    last_offer: std::time::Instant,
    /// Summaries of the finished trials.
    pub summaries: Vec<TrialSummary>,
    results: File,
    results_path: PathBuf,
    progress: ProgressBar,
    // The node goes last: the ports above must close before it.
    control: Publisher<TrialControl>,
    results_in: Subscriber<TrialResult>,
    _ctx: ProcessContext,
}

fn io_error(path: &Path, e: std::io::Error) -> RuntimeError {
    RuntimeError::io(path, e)
}

impl TrialRunner {
    pub fn new(
        section: &TrialsSection,
        instance: &Instance,
        run_dir: &Path,
    ) -> Result<Self, RuntimeError> {
        let ctx = ProcessContext::new("supervisor", Stage::Supervisor, instance.clone())?;
        let control = ctx.publisher(&topics::TRIAL_CONTROL)?;
        let results_in = ctx.subscriber(&topics::TRIAL_RESULT)?;
        let results_path = run_dir.join("results.jsonl");
        let results = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&results_path)
            .map_err(|e| io_error(&results_path, e))?;
        let plan = plan(section);
        let progress = ProgressBar::new(plan.len() as u64);
        progress.set_style(
            ProgressStyle::with_template(
                "{prefix} [{elapsed_precise}] {bar:20} {pos}/{len} trials  {msg}",
            )
            .expect("valid template"),
        );
        progress.set_prefix("glance");
        Ok(Self {
            plan,
            next: 0,
            running: None,
            best_pfc: 0.0,
            seen: std::collections::HashSet::new(),
            last_offer: std::time::Instant::now(),
            summaries: Vec::new(),
            results,
            results_path,
            progress,
            control,
            results_in,
            _ctx: ctx,
        })
    }

    /// One look at the trials; `ready` tells whether every service is up. Returns true when
    /// every trial has finished.
    pub fn poll(&mut self, ready: bool) -> Result<bool, RuntimeError> {
        if self.running.is_none() {
            if self.next >= self.plan.len() {
                return Ok(true);
            }
            if !ready {
                return Ok(false);
            }
            let spec = self.plan[self.next].clone();
            self.next += 1;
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
        Ok(self.running.is_none() && self.next >= self.plan.len())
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
        if !self.seen.insert((r.header.trial, r.header.attempt, r.kind)) {
            return Ok(());
        }
        let kind = ResultKind::try_from(r.kind).unwrap_or(ResultKind::Attempt);
        let summary = kind == ResultKind::Summary;
        let line = ResultLine {
            trial: spec.trial,
            object: &spec.object,
            method: &spec.method,
            kind: kind.label(),
            attempt: r.header.attempt,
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
        };
        let mut text = serde_json::to_string(&line).expect("a result line serialises");
        text.push('\n');
        self.results
            .write_all(text.as_bytes())
            .and_then(|()| self.results.sync_data())
            .map_err(|e| io_error(&self.results_path, e))?;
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
            self.summaries.push(TrialSummary {
                trial: spec.trial,
                object: spec.object.clone(),
                method: spec.method.clone(),
                seed: spec.seed,
                n_stop: spec.attempts,
                attempts: r.attempts,
                best_pfc: r.pfc,
                best_y: r.y,
                stable_grasps: r.stable_grasps,
                hold_tests: r.hold_tests,
                lift_passed: r.lift_passed,
                shake_passed: r.shake_passed,
            });
            self.running = None;
            self.control.publish(|c| {
                c.header.trial = r.header.trial;
                c.phase = Phase::End.as_u32();
                c.method = Method::Bo.as_u32();
            })?;
        }
        Ok(())
    }

    /// Tells every process the pipeline is stopping, and clears the progress line.
    pub fn shutdown(&mut self) -> Result<(), RuntimeError> {
        self.progress.finish_and_clear();
        self.control.publish(|c| {
            c.phase = Phase::Shutdown.as_u32();
            c.method = Method::Bo.as_u32();
        })
    }
}
