//! The grasp search of one trial as a step machine the planner process drives. Every method
//! gets N_STOP hand attempts: BO spends them on pre-exploration (random antipodal pinches
//! until enough are good) and then Expected-Improvement asks seeded with every prior grasp;
//! the paper's baseline on widely spread random pinches with the thumb near the camera
//! cloud; `antipodal` on BO's pre-exploration sampler for the whole budget (the same draws
//! for the same seed, so BO's gain over its own prior is what the two differ by);
//! `active_touch` on pinches towards the shape model's least known surface.

use glance_gpis::SceneBox;
use shared_types::{GpisModel, Method};

use glance_kinematics::HandModel;

use crate::cloud::NoCameraPoints;
use crate::config::PlannerConfig;
use crate::domain::Domain;
use crate::pinch::{PinchSampler, Spread};
use crate::prior::Evaluation;
use crate::query::{APPROACH, DIM, FINGER1, FINGER3_PLANE, THUMB, WRIST_EULER};
use crate::search::{BayesOpt, Optimizer};
use crate::touch::ActiveTouch;

use shared_types::STABLE_PFC;

/// Finger targets stay this far above the lowest camera point (the support surface).
pub const FLOOR_CLEARANCE_M: f64 = 0.01;

/// The 12-D query box for a scene seen as `camera` points: finger targets in the cloud's box
/// widened sideways by half its largest extent (at least 2 cm; the hidden side is about as
/// deep as the seen side is wide) and kept above the lowest point (the object stands on
/// something the hand cannot reach through), up to at least the height of `hand`'s top-down
/// pinch of an object lying flat (its pads above the fingertips); finger 3 within 4 cm of finger 1's mirror; the wrist
/// within 30 degrees of the grasp frame in roll and yaw (the thumb's and finger 1's pads keep
/// facing each other) and swung up to 90 degrees about the grasp line (from top-down to
/// sideways, never from below); the palm from 2 cm nearer to 4 cm further than nominal.
/// `None` for an empty cloud.
pub fn grasp_domain(camera: &[[f64; 3]], hand: &HandModel) -> Option<Domain> {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_6};
    if camera.is_empty() {
        return None;
    }
    let cloud = SceneBox::around(camera, 0.0);
    let (lo, hi) = (cloud.min, cloud.max);
    let extent = cloud.extent().into_iter().fold(0.0, f64::max);
    let widen = (0.5 * extent).max(0.02);
    // A top-down pinch of an object lying flat holds its pads this high (crate::pinch).
    let at_support = lo[2] + crate::pinch::pads_above_support(hand);
    let mut lower = vec![0.0; DIM];
    let mut upper = vec![0.0; DIM];
    for range in [THUMB, FINGER1] {
        for (k, d) in range.enumerate() {
            (lower[d], upper[d]) = if k == 2 {
                (
                    lo[2] + FLOOR_CLEARANCE_M,
                    hi[2].max(at_support) + FLOOR_CLEARANCE_M,
                )
            } else {
                (lo[k] - widen, hi[k] + widen)
            };
        }
    }
    let plane = [(-0.04, 0.04), (-0.04, 0.04)];
    let wrist = [
        (-FRAC_PI_6, FRAC_PI_6),
        (-FRAC_PI_2, FRAC_PI_2),
        (-FRAC_PI_6, FRAC_PI_6),
    ];
    for (d, (lo, hi)) in FINGER3_PLANE
        .chain(WRIST_EULER)
        .zip(plane.into_iter().chain(wrist))
    {
        (lower[d], upper[d]) = (lo, hi);
    }
    (lower[APPROACH], upper[APPROACH]) = (-0.02, 0.04);
    Domain::new(lower, upper).ok()
}

/// Where the trial is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Baseline grasps building the BO prior.
    Prior,
    /// The method's own attempts, up to N_STOP with the prior's.
    Search,
    /// Done: the hold tests follow.
    Finished,
}

/// Best PFC, best y and stable grasps so far.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Progress {
    /// Attempts scored.
    pub attempts: u32,
    /// Best PFC.
    pub best_pfc: f64,
    /// Best objective y.
    pub best_y: f64,
    /// Grasps with PFC above the stable threshold.
    pub stable: u32,
}

/// What asks a trial's queries after any pre-exploration (boxed: both are large and a trial
/// holds one).
enum Search {
    /// Expected Improvement.
    Bo(Box<BayesOpt>),
    /// Random pinches.
    Pinch(Box<PinchSampler>),
    /// Pinches towards the least known surface.
    Touch(Box<ActiveTouch>),
}

impl Search {
    fn optimizer(&mut self) -> &mut dyn Optimizer {
        match self {
            Search::Bo(bo) => bo.as_mut(),
            Search::Pinch(sampler) => sampler.as_mut(),
            Search::Touch(touch) => touch.as_mut(),
        }
    }
}

/// One trial's search.
pub struct TrialPlanner {
    method: Method,
    config: PlannerConfig,
    n_stop: u32,
    prior: PinchSampler,
    search: Search,
    prior_attempts: usize,
    prior_good: usize,
    progress: Progress,
    /// Stop once this many grasps with PFC above the second value are found (see
    /// [`TrialPlanner::with_goal`]).
    goal: Option<(u32, f64)>,
    reached: u32,
}

impl TrialPlanner {
    /// A trial of `method` over `domain` for `hand`; `camera` is the cloud the samplers'
    /// thumbs stay near, `centre` the object's estimated centre their pinches cross.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        method: Method,
        config: PlannerConfig,
        domain: Domain,
        camera: Vec<[f64; 3]>,
        centre: [f64; 3],
        hand: &HandModel,
        seed: u64,
        n_stop: u32,
    ) -> Result<Self, NoCameraPoints> {
        let pinches = |spread, seed| {
            PinchSampler::new(
                domain.clone(),
                camera.clone(),
                centre,
                hand.clone(),
                spread,
                seed,
            )
        };
        let prior = pinches(Spread::ANTIPODAL, seed ^ 0x9A)?;
        let search = match method {
            Method::Bo => Search::Bo(Box::new(BayesOpt::new(
                domain.clone(),
                config.bo,
                seed ^ 0xB0,
            ))),
            Method::Baseline => Search::Pinch(Box::new(pinches(Spread::PAPER, seed)?)),
            Method::Antipodal => Search::Pinch(Box::new(prior.clone())),
            Method::ActiveTouch => Search::Touch(Box::new(ActiveTouch::new(prior.clone()))),
        };
        Ok(Self {
            method,
            config,
            n_stop,
            prior,
            search,
            prior_attempts: 0,
            prior_good: 0,
            progress: Progress {
                best_y: f64::NEG_INFINITY,
                ..Progress::default()
            },
            goal: None,
            reached: 0,
        })
    }

    /// The trial also ends once `grasps` attempts (pre-exploration included) scored a PFC
    /// above `pfc`; `grasps` 0 sets no goal.
    pub fn with_goal(mut self, grasps: u32, pfc: f64) -> Self {
        self.goal = (grasps > 0).then_some((grasps, pfc));
        self
    }

    /// BO's asks end early once `stop` returns true (a stopping process).
    pub fn with_stop(mut self, stop: fn() -> bool) -> Self {
        self.search = match self.search {
            Search::Bo(bo) => Search::Bo(Box::new(bo.with_stop(stop))),
            other => other,
        };
        self
    }

    /// Where the trial is. N_STOP is the budget of hand attempts of every method: BO's
    /// pre-exploration spends from it, so every method gets the same number of attempts.
    pub fn stage(&self) -> Stage {
        let prior = &self.config.prior;
        if self.goal.is_some_and(|(grasps, _)| self.reached >= grasps)
            || self.progress.attempts >= self.n_stop
        {
            Stage::Finished
        } else if self.method == Method::Bo
            && self.prior_good < prior.min_good
            && self.prior_attempts < prior.max_attempts
        {
            Stage::Prior
        } else {
            Stage::Search
        }
    }

    /// Its progress.
    pub fn progress(&self) -> Progress {
        self.progress
    }

    /// Shows the search the latest shape model (active touch aims at its least known surface;
    /// the other methods do not look).
    pub fn observe(&mut self, model: &GpisModel) {
        if let Search::Touch(touch) = &mut self.search {
            touch.observe(model);
        }
    }

    /// The next query, or `None` when the trial is finished.
    pub fn ask(&mut self) -> Option<Vec<f64>> {
        match self.stage() {
            Stage::Prior => Some(self.prior.ask()),
            Stage::Search => Some(self.search.optimizer().ask()),
            Stage::Finished => None,
        }
    }

    /// The next query `admissible` admits where the search finds one (see
    /// [`Optimizer::ask_within`]), or `None` when the trial is finished.
    pub fn ask_within(&mut self, admissible: &dyn Fn(&[f64]) -> bool) -> Option<Vec<f64>> {
        match self.stage() {
            Stage::Prior => Some(self.prior.ask_within(admissible)),
            Stage::Search => Some(self.search.optimizer().ask_within(admissible)),
            Stage::Finished => None,
        }
    }

    /// What the query asked last scored.
    pub fn tell(&mut self, x: &[f64], e: Evaluation) {
        match self.stage() {
            Stage::Prior => {
                // The prior sampler's next draws follow from how many it has made.
                self.prior.tell(x, e.y);
                self.prior_attempts += 1;
                self.prior_good += usize::from(e.pfc > self.config.prior.good_pfc);
            }
            Stage::Search => {}
            Stage::Finished => return,
        }
        self.search.optimizer().tell(x, e.y);
        let p = &mut self.progress;
        p.attempts += 1;
        p.best_pfc = p.best_pfc.max(e.pfc);
        p.best_y = p.best_y.max(e.y);
        p.stable += u32::from(e.pfc > STABLE_PFC);
        if let Some((_, pfc)) = self.goal {
            self.reached += u32::from(e.pfc > pfc);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn planner(method: Method) -> TrialPlanner {
        let domain = Domain::new(vec![-0.1; DIM], vec![0.1; DIM]).unwrap();
        let camera = vec![[0.0, 0.0, 0.05], [0.01, 0.0, 0.06]];
        let mut config = PlannerConfig::default();
        config.bo.candidates = 50;
        let hand = HandModel::sdh2().unwrap();
        TrialPlanner::new(
            method,
            config,
            domain,
            camera,
            [0.0, 0.0, 0.05],
            &hand,
            3,
            10,
        )
        .unwrap()
    }

    #[test]
    fn bo_explores_a_prior_then_searches_within_the_same_budget() {
        let mut t = planner(Method::Bo);
        let mut stages = Vec::new();
        let mut k = 0;
        while let Some(x) = t.ask() {
            stages.push(t.stage());
            // Every second grasp is good: the prior needs 3 good ones, so 6 attempts.
            let pfc = if k % 2 == 1 { 0.9 } else { 0.1 };
            t.tell(&x, Evaluation { pfc, y: pfc });
            k += 1;
        }
        assert_eq!(stages.iter().filter(|&&s| s == Stage::Prior).count(), 6);
        assert_eq!(stages.iter().filter(|&&s| s == Stage::Search).count(), 4);
        let p = t.progress();
        assert_eq!(p.attempts, 10);
        assert_eq!(p.best_pfc, 0.9);
        assert_eq!(p.stable, 5);
        assert_eq!(t.stage(), Stage::Finished);
    }

    #[test]
    fn a_planner_told_the_same_attempts_asks_the_same_next_query() {
        // A restarted planner replays its journal with tells only: its next ask must be the
        // one the first planner made, or a restart changes the trial's results.
        for method in [Method::Bo, Method::Baseline] {
            let mut first = planner(method);
            let mut told = Vec::new();
            // BO: past its prior into the search; the baseline: short of its 10 attempts.
            let n = if method == Method::Bo { 8 } else { 3 };
            for k in 0..n {
                let x = first.ask().unwrap();
                let pfc = if k % 2 == 1 { 0.9 } else { 0.1 };
                first.tell(&x, Evaluation { pfc, y: pfc });
                told.push((x, pfc));
            }
            let mut replayed = planner(method);
            for (x, pfc) in &told {
                replayed.tell(x, Evaluation { pfc: *pfc, y: *pfc });
            }
            assert_eq!(replayed.ask(), first.ask(), "{method:?}");
        }
    }

    #[test]
    fn a_trial_with_a_goal_ends_at_its_nth_good_grasp_prior_included() {
        for method in [Method::Bo, Method::Baseline] {
            let mut t = planner(method).with_goal(1, 0.8);
            let mut n = 0;
            while let Some(x) = t.ask() {
                let pfc = if n % 2 == 1 { 0.9 } else { 0.8 };
                t.tell(&x, Evaluation { pfc, y: pfc });
                n += 1;
            }
            // 0.8 does not exceed the goal's 0.8; the first 0.9 is the second attempt (BO's
            // prior alone would take 6).
            assert_eq!(n, 2, "{method:?}");
            assert_eq!(t.stage(), Stage::Finished);
        }
        let mut unbounded = planner(Method::Baseline).with_goal(0, 0.5);
        let mut n = 0;
        while let Some(x) = unbounded.ask() {
            unbounded.tell(&x, Evaluation { pfc: 1.0, y: 1.0 });
            n += 1;
        }
        assert_eq!(n, 10, "no goal: N_STOP");
    }

    #[test]
    fn the_baseline_has_no_prior() {
        let mut t = planner(Method::Baseline);
        assert_eq!(t.stage(), Stage::Search);
        let mut n = 0;
        while let Some(x) = t.ask() {
            t.tell(&x, Evaluation { pfc: 0.0, y: -1.0 });
            n += 1;
        }
        assert_eq!(n, 10);
    }
}
