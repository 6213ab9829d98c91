//! The search of a trial: built once the trial's cloud and first model are in, one guarded
//! close per query it asks, each attempt scored from the contacts the close ended on and the
//! model that includes it, and told back to the search.

use glance_gpis::snapshot;
use glance_gpis::support::{segment, touches_support};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use shared_types::{FINGERS, FingerContact, GpisModel};
use tracing::info;

use super::commands::{EXPLORING_STEP, close_command};
use super::hold::next_hold_test;
use super::replay::{journaled_centre, replay};
use super::state::{Context, Pending, Trial};
use crate::attempt::{confirmed_pfc, score, score_refused};
use crate::journal::Entry;
use crate::prior::Evaluation;
use crate::query::DIM;
use crate::records::{AttemptRecord, Outbox};
use crate::trial::{Stage, TrialPlanner, grasp_domain};

/// How an attempt is scored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Scoring {
    /// From the contacts the close ended on.
    Contacts,
    /// The hand refused the pose (infeasible): the fingertips count as off the surface.
    Refused,
    /// The hand never answered.
    NoAnswer,
}

/// Builds the trial's search once its model and cloud are in (applying the journal of a
/// restarted planner), then sends the next attempt, or starts the hold tests when the search
/// is over.
pub(crate) fn advance(t: &mut Trial, ctx: &Context, out: &mut Outbox) {
    if t.pending.is_some() || t.hold.is_some() {
        return;
    }
    if t.planner.is_none() && !build_search(t, ctx, out) {
        return;
    }
    let planner = t.planner.as_mut().expect("built above");
    if planner.stage() == Stage::Finished {
        next_hold_test(t, ctx, out);
        return;
    }
    let asked = std::time::Instant::now();
    if let Some(last) = t.last_asked.replace(asked) {
        out.timed("stage/planner/attempt-wall", last);
    }
    if let Some(model) = &t.model {
        planner.observe(model);
    }
    let x = match &ctx.reach {
        Some(reach) => planner.ask_within(&|x| reach.admits(x)),
        None => planner.ask(),
    };
    out.timed("stage/planner/ask", asked);
    let Some(x) = x else {
        return;
    };
    let query: [f64; DIM] = x.try_into().expect("12-D domain");
    let target = ctx.hand.target_for(&query);
    let tips = target
        .solution
        .fingers
        .map(|f| (target.wrist * f.reached).coords.into());
    let attempt = t.take_attempt();
    t.pending = Some(Pending {
        attempt,
        query,
        tips,
        contacts: [FingerContact::default(); FINGERS],
        done: false,
    });
    out.send(close_command(t.number(), attempt, EXPLORING_STEP, &target));
}

/// Builds the trial's search; false while the model or the cloud is missing, or when the
/// trial cannot be planned (the fault is in `out`).
fn build_search(t: &mut Trial, ctx: &Context, out: &mut Outbox) -> bool {
    let (Some(model), Some((cloud, view))) = (t.model.as_ref(), t.camera.as_ref()) else {
        return false;
    };
    // The object as the shape model segmented it: above the model's support, the cluster
    // the camera centres on.
    let camera = match snapshot::payload_support(model) {
        Some((plane, inlier_m, _)) => segment(cloud, Some(plane), inlier_m, view.as_ref()).object,
        None => cloud.clone(),
    };
    let camera = &camera;
    let Some(domain) = grasp_domain(camera, &ctx.hand) else {
        let reason = "the planner has nothing to grasp: the camera cloud is empty";
        out.fail(t.number(), reason.to_owned());
        return false;
    };
    // After a restart the centre is the one the search was first built with.
    let journaled = journaled_centre(t);
    let centre = journaled.unwrap_or(model.com_mean);
    match TrialPlanner::new(
        t.method,
        ctx.config,
        domain,
        camera.clone(),
        centre,
        &ctx.hand,
        t.control.seed,
        t.control.n_stop,
    ) {
        Ok(p) => {
            let goal = (t.control.goal_grasps, t.control.goal_pfc);
            t.planner = Some(p.with_stop(ctx.stop).with_goal(goal.0, goal.1));
            if journaled.is_none() {
                t.journal(&Entry::Plan { centre });
            }
        }
        Err(e) => {
            out.fail(
                t.number(),
                format!("the planner cannot plan the trial: {e}"),
            );
            return false;
        }
    }
    replay(t, out);
    true
}

/// The contacts with each touch of the model's support marked as such (`support` 1, `valid`
/// 0): the finger missed the object, so no touch of the table is scored as an object contact.
pub(crate) fn without_support(
    contacts: &[FingerContact; FINGERS],
    model: &GpisModel,
) -> [FingerContact; FINGERS] {
    let Some((plane, _, contact_m)) = snapshot::payload_support(model) else {
        return *contacts;
    };
    contacts.map(|mut c| {
        if c.valid == 1 && touches_support(&plane, contact_m, &c.point) {
            c.valid = 0;
            c.support = 1;
        }
        c
    })
}

/// Scores the attempt in flight, tells the search, records it and goes on.
pub(crate) fn finish_attempt(t: &mut Trial, ctx: &Context, scoring: Scoring, out: &mut Outbox) {
    let config = &ctx.config;
    let (Some(p), Some(model), Some(planner)) =
        (t.pending.take(), t.model.as_ref(), t.planner.as_mut())
    else {
        return;
    };
    let seed = t.control.seed ^ (u64::from(p.attempt) << 20) ^ 0x5F0C;
    let mut p = p;
    p.contacts = without_support(&p.contacts, model);
    let scoring_started = std::time::Instant::now();
    let (evaluation, confirmed_pfc) = match scoring {
        Scoring::Refused => (score_refused(&p.tips, model, config), None),
        Scoring::Contacts => {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let evaluation = score(&p.contacts, model, config, &mut rng);
            let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xC0F1);
            let confirmed = confirmed_pfc(&p.contacts, &evaluation, model, config, &mut rng);
            (evaluation, confirmed)
        }
        Scoring::NoAnswer => (Evaluation { pfc: 0.0, y: 0.0 }, None),
    };
    out.timed("stage/planner/score", scoring_started);
    let answered = scoring != Scoring::NoAnswer;
    if answered {
        let told = std::time::Instant::now();
        planner.tell(&p.query, evaluation);
        out.timed("stage/planner/tell", told);
    }
    let record = AttemptRecord {
        trial: t.control.header.trial,
        attempt: p.attempt,
        answered,
        method: t.method,
        query: p.query,
        contacts: p.contacts,
        evaluation,
        confirmed_pfc,
        progress: planner.progress(),
    };
    t.remember(&record);
    t.journal(&Entry::attempt(&record));
    info!(
        attempt = p.attempt,
        pfc = evaluation.pfc,
        y = evaluation.y,
        best_pfc = record.progress.best_pfc,
        stable = record.progress.stable,
        "attempt scored"
    );
    out.attempts.push(record);
    advance(t, ctx, out);
}

#[cfg(test)]
mod tests {
    use super::*;
    use bytemuck::Zeroable;

    #[test]
    fn a_touch_of_the_support_is_no_object_contact() {
        let mut model: Box<GpisModel> = bytemuck::zeroed_box();
        let mut contacts = [FingerContact::zeroed(); FINGERS];
        for (c, z) in contacts.iter_mut().zip([-0.001, 0.004, 0.05]) {
            c.valid = 1;
            c.point = [0.1, 0.0, z];
            c.normal = [0.0, 0.0, 1.0];
        }
        assert_eq!(
            without_support(&contacts, &model),
            contacts,
            "no support known"
        );
        model.support = [0.0, 0.0, 1.0, 0.0];
        model.support_inlier_m = 0.005;
        model.support_contact_m = 0.005;
        model.support_known = 1;
        let marked = without_support(&contacts, &model);
        assert_eq!(
            marked.map(|c| (c.valid, c.support)),
            [(0, 1), (0, 1), (1, 0)]
        );
        assert_eq!(
            marked[0].point, contacts[0].point,
            "where it touched is kept"
        );
    }
}
