//! The end of a trial: its best stable grasps made again and tested with squeeze, lift and
//! shake, one command per step, then the trial's summary.

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use shared_types::{CarryRating, GpisModel, HandMode, HandState, HandStatus};
use tracing::info;

use super::commands::{close_command, hand_command};
use super::state::{Context, HoldStep, HoldTest, Trial};
use crate::attempt::held_epsilon;
use crate::carry;
use crate::config::{HoldsConfig, PlannerConfig};
use crate::journal::Entry;
use crate::query::DIM;
use crate::records::{HoldRecord, Outbox, TrialSummary};

/// The grasps a trial tests, in order: its best stable ones, best first, then `sampled`
/// attempts on which every finger touched, drawn without replacement by a generator seeded
/// with the trial's seed (the same draw after a restart).
fn hold_plan(
    stable: &[(f64, [f64; DIM])],
    touched: &[(f64, [f64; DIM])],
    holds: HoldsConfig,
    seed: u64,
) -> Vec<(f64, [f64; DIM], bool)> {
    let mut best = stable.to_vec();
    best.sort_by(|a, b| b.0.total_cmp(&a.0));
    best.truncate(holds.best);
    let mut rest: Vec<_> = touched
        .iter()
        .filter(|(_, q)| !best.iter().any(|(_, b)| b == q))
        .copied()
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x686f_6c64);
    let (drawn, _) = rest.partial_shuffle(&mut rng, holds.sampled);
    let drawn: Vec<_> = drawn.to_vec();
    best.into_iter()
        .map(|(p, q)| (p, q, false))
        .chain(drawn.into_iter().map(|(p, q)| (p, q, true)))
        .collect()
}

/// Starts the next lift and shake test, or puts the trial's summary out when none is left.
pub(crate) fn next_hold_test(t: &mut Trial, ctx: &Context, out: &mut Outbox) {
    let done = t.holds.len();
    let (stable, touched) = (&t.stable, &t.touched);
    let holds = ctx.config.holds;
    let seed = t.control.seed;
    if t.hold_queue.is_none() {
        t.hold_model = t.model.clone();
    }
    let queue = t.hold_queue.get_or_insert_with(|| {
        let mut queue = hold_plan(stable, touched, holds, seed);
        // Tests done before a restart are in `holds` already.
        queue.drain(..done.min(queue.len()));
        queue.reverse();
        queue
    });
    let Some((pfc, query, sampled)) = queue.pop() else {
        // The trial's hold rates are those of its best stable grasps.
        let best = || t.holds.iter().filter(|h| !h.sampled);
        let count = |f: fn(&HoldRecord) -> bool| best().filter(|h| f(h)).count() as u32;
        out.summary = Some(TrialSummary {
            trial: t.number(),
            method: t.method,
            progress: t.planner.as_ref().map(|p| p.progress()).unwrap_or_default(),
            hold_tests: best().count() as u32,
            lift_passed: count(|h| h.lift_held),
            shake_passed: count(|h| h.shake_held == Some(true)),
        });
        return;
    };
    let attempt = t.take_attempt();
    t.hold = Some(HoldTest {
        attempt,
        query,
        pfc,
        step: HoldStep::Close,
        number: 1,
        lift: None,
        sampled,
        loads: Default::default(),
    });
    let target = ctx.hand.target_for(&query);
    info!(attempt, pfc, "lift and shake test of a stable grasp");
    out.send(close_command(t.number(), attempt, 1, &target));
}

/// The hand finished a step of a hold test: send the next one, or record the test.
pub(crate) fn hold_step(t: &mut Trial, ctx: &Context, state: &HandState, out: &mut Outbox) {
    let trial = t.number();
    let method = t.method;
    let Some(h) = t.hold.as_mut() else {
        return;
    };
    let status = HandStatus::try_from(state.status).unwrap_or(HandStatus::Fault);
    if matches!(status, HandStatus::Moving | HandStatus::Idle) || state.step != h.number {
        return;
    }
    if status == HandStatus::Lost {
        // The driver restarted since the grasp was made: make it again, from the close.
        info!(
            attempt = h.attempt,
            "the driver lost the grasp: the hold test starts again"
        );
        h.step = HoldStep::Close;
        h.number += 1;
        h.lift = None;
        h.loads = Default::default();
        let target = ctx.hand.target_for(&h.query);
        out.send(close_command(trial, h.attempt, h.number, &target));
        return;
    }
    let done = status == HandStatus::Done;
    let mut loads = state.loads;
    if let Some(model) = &t.hold_model {
        loads.epsilon = held_epsilon(&loads, &model.com_mean, &ctx.config.pfc);
    }
    match h.step {
        HoldStep::Squeeze => h.loads.squeeze = loads,
        HoldStep::Lift => h.loads.lift = loads,
        HoldStep::Shake => h.loads.shake = loads,
        HoldStep::Close => {}
    }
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
        out.send(hand_command(trial, h.attempt, h.number, mode));
        return;
    }
    let (lift_held, lift_displacement) = h.lift.unwrap_or((false, 0.0));
    let shaken = h.step == HoldStep::Shake;
    let carry = carry_rating(
        &t.holds,
        h,
        t.hold_model.as_deref(),
        t.control.seed,
        &ctx.config,
    );
    let record = HoldRecord {
        trial,
        attempt: h.attempt,
        method,
        query: h.query,
        pfc: h.pfc,
        lift_held,
        lift_displacement,
        shake_held: shaken.then_some(done),
        sampled: h.sampled,
        shake_displacement: if shaken {
            state.object_displacement
        } else {
            0.0
        },
        loads: h.loads,
        carry,
    };
    info!(attempt = h.attempt, lift = lift_held, shake = ?record.shake_held, "hold test done");
    t.journal(&Entry::hold(&record));
    t.holds.push(record);
    t.hold = None;
    out.holds.push(record);
    next_hold_test(t, ctx, out);
}

/// The carry rating of hold test `h` (zeros when rating is off, no mass is known or the
/// trial has no model), against the first weight the driver reported in the trial's tests
/// so far (`earlier`, then this one); seeded by the trial's seed and the attempt.
fn carry_rating(
    earlier: &[HoldRecord],
    h: &HoldTest,
    model: Option<&GpisModel>,
    seed: u64,
    config: &PlannerConfig,
) -> CarryRating {
    let steps = earlier.iter().map(|r| &r.loads).chain([&h.loads]);
    match (model, carry::rated_mass(steps, &config.pfc.load)) {
        (Some(model), Some(mass_kg)) if config.holds.rate_carry => {
            let seed = seed ^ (u64::from(h.attempt) << 20) ^ 0xCA77;
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            carry::rate(&h.loads.squeeze, model, config, mass_kg, &mut rng)
        }
        _ => CarryRating::default(),
    }
}
