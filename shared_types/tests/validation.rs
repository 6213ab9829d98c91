//! Every payload's `validate()`: well-formed payloads pass, and each kind of corruption is
//! refused with an error that names the payload and the field.

use bytemuck::Zeroable;
use proptest::prelude::*;
use shared_types::gpis::GPIS_CAPACITY;
use shared_types::header::MAX_STAMPS;
use shared_types::point_cloud::CLOUD_CAPACITY;
use shared_types::*;

fn error_text<T: Payload>(p: &T) -> String {
    p.validate()
        .expect_err("the payload should be refused")
        .to_string()
}

fn good_frame() -> TactileFrame {
    let mut f = TactileFrame::zeroed();
    f.set_standard_pads();
    f
}

fn good_cloud(n: usize) -> Box<PointCloud> {
    let mut c: Box<PointCloud> = bytemuck::allocation::zeroed_box();
    c.camera_pose = Pose::IDENTITY;
    c.count = n as u32;
    c
}

#[test]
fn zeroed_payloads_with_enums_are_refused() {
    assert!(error_text(&TrialControl::zeroed()).contains("method"));
    assert!(error_text(&HandCommand::zeroed()).contains("wrist.orientation"));
    assert!(error_text(&TactileFrame::zeroed()).contains("pads.pose.orientation[0]"));
    assert!(error_text(&TrialResult::zeroed()).contains("kind"));
}

#[test]
fn well_formed_payloads_pass() {
    good_frame().validate().unwrap();
    good_cloud(CLOUD_CAPACITY).validate().unwrap();
    ContactSet::zeroed().validate().unwrap();
    let mut control = TrialControl::zeroed();
    control.object = text::encode_name("softball").unwrap();
    control.method = Method::Bo.as_u32();
    control.phase = Phase::Start.as_u32();
    control.validate().unwrap();
    assert_eq!(control.object_name(), "softball");
    control.goal_pfc = f64::NAN;
    assert!(error_text(&control).contains("goal_pfc"));
    control.goal_pfc = 1.5;
    assert!(error_text(&control).contains("goal_pfc"));
    let mut state = HandState::zeroed();
    state.wrist = Pose::IDENTITY;
    state.fingertips = [Pose::IDENTITY; FINGERS];
    state.status = HandStatus::Idle.as_u32();
    state.validate().unwrap();
}

#[test]
fn cloud_count_over_capacity_is_named() {
    let mut c = good_cloud(0);
    c.count = CLOUD_CAPACITY as u32 + 1;
    let e = error_text(c.as_ref());
    assert_eq!(
        e,
        format!(
            "invalid PointCloud: count: count {} exceeds the capacity {CLOUD_CAPACITY}",
            CLOUD_CAPACITY + 1
        )
    );
}

#[test]
fn contact_normals_must_be_unit_only_when_valid() {
    let mut s = ContactSet::zeroed();
    s.fingers[1].normal = [0.0, 0.0, 3.0];
    s.validate().unwrap();
    s.fingers[1].valid = 1;
    assert!(error_text(&s).contains("fingers.normal[1]"));
    s.fingers[1].normal = [0.0, 0.6, 0.8];
    s.validate().unwrap();
    s.fingers[1].valid = 2;
    assert!(error_text(&s).contains("fingers.valid[1]"));
    s.fingers[1].valid = 1;
    s.fingers[1].force = -1.0;
    assert!(error_text(&s).contains("fingers.force[1]"));
}

#[test]
fn tactile_pads_are_checked() {
    let mut f = good_frame();
    f.pads[3].taxels[7] = 4096;
    assert!(error_text(&f).contains("pads.taxels[3]"));
    let mut f = good_frame();
    f.pads[1].rows = 14;
    assert!(error_text(&f).contains("pads.rows[1]"));
    let mut f = good_frame();
    f.pads[0].finger = 3;
    assert!(error_text(&f).contains("pads.finger[0]"));
    let mut f = good_frame();
    f.pads[2].kind = 9;
    assert!(error_text(&f).contains("9 is not a known pad kind"));
}

#[test]
fn header_stamps_are_checked() {
    let mut s = ContactSet::zeroed();
    for i in 0..MAX_STAMPS {
        assert!(
            s.header
                .push_stamp(Stage::Driver, StageEvent::Publish, i as u64)
        );
    }
    assert!(
        !s.header.push_stamp(Stage::Driver, StageEvent::Publish, 99),
        "a full header takes no more stamps"
    );
    s.validate().unwrap();
    s.header.stamp_count = MAX_STAMPS as u32 + 1;
    assert!(error_text(&s).contains("header.stamp_count"));
    s.header.stamp_count = 1;
    s.header.stamps[0].stage = 0;
    assert!(error_text(&s).contains("header.stamps.stage[0]"));
}

#[test]
fn gpis_model_is_checked() {
    let mut m: Box<GpisModel> = bytemuck::allocation::zeroed_box();
    m.kernel_radius = 0.3;
    m.count = 2;
    m.validate().unwrap();
    m.com_cov[0][1] = 1e-3;
    assert!(error_text(m.as_ref()).contains("not symmetric"));
    m.com_cov[1][0] = 1e-3;
    m.validate().unwrap();
    m.bounds_min = [0.1, 0.0, 0.0];
    assert!(error_text(m.as_ref()).contains("bounds_min"));
    m.bounds_min = [0.0; 3];
    m.weights[1] = f64::INFINITY;
    assert!(error_text(m.as_ref()).contains("weights"));
    m.weights[1] = 0.0;
    m.count = GPIS_CAPACITY as u32 + 1;
    assert!(error_text(m.as_ref()).contains("count"));
    m.count = 0;
    m.uncertain_count = 1;
    m.uncertain[0] = [0.0, 0.0, 0.0, -1.0];
    assert!(error_text(m.as_ref()).contains("uncertain[0]"));
    m.uncertain[0][3] = f64::NAN;
    assert!(error_text(m.as_ref()).contains("uncertain[0]"));
    m.uncertain[0][3] = 0.1;
    m.validate().unwrap();
    m.uncertain_count = shared_types::gpis::UNCERTAIN_CAPACITY as u32 + 1;
    assert!(error_text(m.as_ref()).contains("uncertain_count"));
    m.uncertain_count = 0;
    m.kernel_radius = 0.0;
    assert!(error_text(m.as_ref()).contains("kernel_radius"));
}

#[test]
fn results_keep_pfc_in_the_unit_interval() {
    let mut r = TrialResult::zeroed();
    r.kind = ResultKind::Attempt.as_u32();
    r.method = Method::Baseline.as_u32();
    r.pfc = 0.7;
    r.validate().unwrap();
    r.pfc = 1.5;
    assert!(error_text(&r).contains("pfc"));
    r.pfc = f64::NAN;
    assert!(error_text(&r).contains("not a finite number"));
}

#[test]
fn enums_round_trip_and_refuse_unknown_values() {
    for &m in HandMode::ALL {
        assert_eq!(HandMode::try_from(m.as_u32()), Ok(m));
    }
    assert_eq!(HandMode::try_from(0), Err(0));
    assert_eq!(Method::Bo.label(), "bo");
}

proptest! {
    #[test]
    fn any_finite_cloud_passes(points in prop::collection::vec(prop::array::uniform3(-10.0f32..10.0), 0..200)) {
        let mut c = good_cloud(points.len());
        c.points[..points.len()].copy_from_slice(&points);
        prop_assert!(c.validate().is_ok());
    }

    #[test]
    fn a_non_finite_coordinate_is_found_where_it_is(
        n in 1usize..300,
        at in any::<prop::sample::Index>(),
        axis in 0usize..3,
        bad in prop::sample::select(vec![f32::NAN, f32::INFINITY, f32::NEG_INFINITY]),
    ) {
        let i = at.index(n);
        let mut c = good_cloud(n);
        c.points[i][axis] = bad;
        let e = c.validate().unwrap_err();
        prop_assert_eq!(e.field, Field::at("points", i));
    }

    #[test]
    fn a_non_finite_point_beyond_count_is_ignored(n in 0usize..100) {
        let mut c = good_cloud(n);
        c.points[n][0] = f32::NAN;
        prop_assert!(c.validate().is_ok());
    }
}
