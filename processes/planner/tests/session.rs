//! The planner's session, driven as the process drives it: trial starts, clouds and models
//! that come early, journals resumed after a restart, hands that never answer.

use std::path::PathBuf;

use bytemuck::Zeroable;
use glance_kinematics::HandModel;
use glance_planner::PlannerConfig;
use glance_planner::records::Outbox;
use glance_planner::session::{EXPLORING_STEP, Session};
use shared_types::{GpisModel, HandMode, HandState, HandStatus, Method, Phase, TrialControl};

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
    s.on_cloud(trial, &cloud, None);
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

/// The hand's answer to attempt 1 of `trial`: every finger on a 5 cm sphere at the origin,
/// 120 degrees apart (or, with `miss`, finger 3 touching nothing).
fn tripod_answer(trial: u32, miss: bool) -> HandState {
    let mut state = HandState::zeroed();
    state.header.trial = trial;
    state.header.attempt = 1;
    state.step = EXPLORING_STEP;
    state.status = HandStatus::Done.as_u32();
    for (k, c) in state.contacts.iter_mut().enumerate() {
        let a = k as f64 * std::f64::consts::TAU / 3.0;
        let n = [a.cos(), a.sin(), 0.0];
        c.valid = u32::from(!(miss && k == 2));
        c.normal = n;
        c.point = n.map(|v| 0.05 * v);
        c.fingertip = c.point;
        c.force = 10.0;
    }
    state
}

/// Attempt 1 of `trial` answered with `state` and scored on the model that includes it.
fn scored(s: &mut Session, trial: u32, state: &HandState) -> Outbox {
    s.on_control(&start(trial));
    inputs(s, trial);
    assert!(s.on_state(state).attempts.is_empty(), "waits for the model");
    let mut model: Box<GpisModel> = bytemuck::zeroed_box();
    model.header.trial = trial;
    model.header.attempt = 1;
    s.on_model(&model)
}

#[test]
fn a_grasp_every_finger_touched_gets_a_confirmed_pfc_that_a_restart_keeps() {
    let dir = tempfile::tempdir().unwrap();
    let mut first = session(Some(dir.path().to_owned()));
    let out = scored(&mut first, 4, &tripod_answer(4, false));
    let record = out.attempts[0];
    let confirmed = record.confirmed_pfc.expect("every finger touched");
    assert!(
        confirmed > 0.9 && record.evaluation.pfc > 0.9,
        "an ideal tripod: confirmed {confirmed}, search {}",
        record.evaluation.pfc
    );

    let mut second = session(Some(dir.path().to_owned()));
    second.on_control(&start(4));
    let replayed = inputs(&mut second, 4);
    assert_eq!(replayed.attempts[0].confirmed_pfc, Some(confirmed));

    let mut missed = session(None);
    let out = scored(&mut missed, 5, &tripod_answer(5, true));
    assert_eq!(out.attempts[0].confirmed_pfc, None, "a finger missed");
    assert_eq!(out.attempts[0].evaluation.pfc, 0.0);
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
