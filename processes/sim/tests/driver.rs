//! The driver contract that makes faults harmless: a repeated command gets its recorded reply
//! instead of a second execution, a close depends on its command alone (not on the closes
//! before it, nor on whether this process made them), and a step that acts on a grasp the
//! driver did not make answers `lost`.

mod common;

use common::{answer_with, can_grasp, extractor};
use glance_kinematics::HandModel;
use glance_kinematics::pose::from_isometry;
use glance_sim::SimConfig;
use glance_sim::driver::{Answer, Driver};
use shared_types::{HandCommand, HandMode, HandStatus};

fn driver() -> Driver {
    let mut d = Driver::new(SimConfig::default(), HandModel::sdh2().unwrap());
    d.start_trial("chips_can", 3, 5).unwrap();
    d
}

fn command(attempt: u32, step: u32, mode: HandMode) -> HandCommand {
    let (wrist, q) = can_grasp();
    let mut c: HandCommand = bytemuck::Zeroable::zeroed();
    c.header.trial = 3;
    c.header.attempt = attempt;
    c.step = step;
    c.mode = mode.as_u32();
    c.wrist = from_isometry(&wrist);
    c.joint_targets = q;
    c
}

fn answer(d: &mut Driver, cmd: &HandCommand) -> Answer {
    let ex = extractor();
    d.answer(cmd, &mut answer_with(&ex))
}

fn executed(a: Answer) -> glance_sim::driver::Report {
    match a {
        Answer::Executed(r) => r,
        other => panic!("expected an execution, got {other:?}"),
    }
}

#[test]
fn a_repeated_command_gets_the_recorded_reply_and_is_not_executed_again() {
    let mut d = driver();
    let close = command(1, 1, HandMode::CloseGuarded);
    let first = executed(answer(&mut d, &close));
    assert_eq!(first.status, HandStatus::Done);
    assert!(first.contacts_seq > 0, "the reply names its contact set");
    assert!(first.contacts.iter().all(|c| c.valid == 1), "{first:?}");
    // A squeeze in between: were the close executed again, the hand would move.
    executed(answer(&mut d, &command(1, 2, HandMode::Squeeze)));
    assert_eq!(answer(&mut d, &close), Answer::Repeated(first));
}

#[test]
fn a_close_depends_on_its_command_not_on_the_closes_before_it() {
    let mut busy = driver();
    executed(answer(&mut busy, &command(1, 1, HandMode::CloseGuarded)));
    executed(answer(&mut busy, &command(1, 2, HandMode::Squeeze)));
    executed(answer(&mut busy, &command(2, 1, HandMode::CloseGuarded)));
    let after_others = executed(answer(&mut busy, &command(3, 1, HandMode::CloseGuarded)));
    // A driver that restarted before attempt 3 answers it the same.
    let fresh = executed(answer(
        &mut driver(),
        &command(3, 1, HandMode::CloseGuarded),
    ));
    assert_eq!(after_others, fresh);
}

#[test]
fn a_squeeze_of_a_grasp_this_driver_did_not_make_is_lost() {
    let mut d = driver();
    let squeeze = command(4, 2, HandMode::Squeeze);
    assert_eq!(executed(answer(&mut d, &squeeze)).status, HandStatus::Lost);
    executed(answer(&mut d, &command(4, 3, HandMode::CloseGuarded)));
    let after_close = executed(answer(&mut d, &command(4, 4, HandMode::Squeeze)));
    assert_eq!(after_close.status, HandStatus::Done);
}
