//! Payloads between real processes: intact delivery, rejection of invalid data, isolation of
//! instances. The peer is the `glance-fixture` process started directly.

use std::process::{Child, Command};
use std::time::Duration;

use glance_runtime::{Instance, MetricsDump, ProcessContext, env};
use glance_tests::{CLOUD_ECHO, binary, unique_instance, wait_for};
use shared_types::point_cloud::CLOUD_CAPACITY;
use shared_types::tactile::PADS;
use shared_types::{ContactSet, PointCloud, Pose, Stage, StageEvent, topics};

const TIMEOUT: Duration = Duration::from_secs(10);

/// A fixture `echo` process under `instance`, killed when dropped.
struct Peer {
    child: Child,
    _dir: tempfile::TempDir,
    metrics_dir: std::path::PathBuf,
}

impl Peer {
    fn start(instance: &str) -> Peer {
        let dir = tempfile::tempdir().unwrap();
        let ready = dir.path().join("ready");
        let metrics_dir = dir.path().join("metrics");
        std::fs::create_dir_all(&metrics_dir).unwrap();
        let child = Command::new(binary("glance-fixture"))
            .arg("echo")
            .env(env::INSTANCE, instance)
            .env(env::PROCESS, "echo")
            .env(env::READY_FILE, &ready)
            .env(env::METRICS_DIR, &metrics_dir)
            .spawn()
            .unwrap();
        wait_for(TIMEOUT, || ready.exists().then_some(())).expect("fixture did not get ready");
        Peer {
            child,
            _dir: dir,
            metrics_dir,
        }
    }

    fn rejected(&self, topic: &str) -> u64 {
        MetricsDump::load_dir(&self.metrics_dir)
            .unwrap()
            .iter()
            .map(|d| d.rejected.get(topic).copied().unwrap_or(0))
            .sum()
    }
}

impl Drop for Peer {
    fn drop(&mut self) {
        // SIGTERM: the peer closes its node, so the instance leaves nothing behind.
        let pid = nix::unistd::Pid::from_raw(self.child.id() as i32);
        let _ = nix::sys::signal::kill(pid, nix::sys::signal::Signal::SIGTERM);
        let _ = self.child.wait();
    }
}

fn context(instance: &str) -> ProcessContext {
    ProcessContext::new("test", Stage::Probe, Instance::new(instance).unwrap()).unwrap()
}

fn fill_cloud(cloud: &mut PointCloud, seq: u64, count: usize) {
    cloud.header.seq = seq;
    cloud.header.trial = 7;
    cloud.camera_pose = Pose::IDENTITY;
    cloud.count = count as u32;
    for (i, p) in cloud.points[..count].iter_mut().enumerate() {
        *p = [i as f32 * 1e-3, -(i as f32) * 2e-3, (i % 97) as f32 * 0.5];
    }
}

fn receive_clouds(sub: &glance_runtime::Subscriber<PointCloud>, want: usize) -> Vec<PointCloud> {
    let mut got = Vec::new();
    wait_for(TIMEOUT, || {
        sub.drain(|m| got.push(*m.payload)).unwrap();
        (got.len() >= want).then_some(())
    });
    got
}

#[test]
fn point_cloud_crosses_processes_intact() {
    let instance = unique_instance("intact");
    let _peer = Peer::start(&instance);
    let ctx = context(&instance);
    let echo = ctx.subscriber(&CLOUD_ECHO).unwrap();
    let publisher = ctx.publisher(&topics::CAMERA_CLOUD).unwrap();
    publisher
        .publish(|c| fill_cloud(c, 1, CLOUD_CAPACITY))
        .unwrap();

    let got = receive_clouds(&echo, 1);
    assert_eq!(got.len(), 1, "no echo of the cloud arrived");
    let mut expected = bytemuck::Zeroable::zeroed();
    fill_cloud(&mut expected, 1, CLOUD_CAPACITY);
    let cloud = &got[0];
    assert_eq!(cloud.count as usize, CLOUD_CAPACITY);
    assert_eq!(cloud.points, expected.points, "points changed on the way");
    assert_eq!(cloud.header.trial, 7);
    let events: Vec<_> = cloud
        .header
        .stamps()
        .iter()
        .map(|s| (s.stage, s.event))
        .collect();
    assert_eq!(
        events,
        vec![
            (Stage::Probe.as_u32(), StageEvent::Publish.as_u32()),
            (Stage::Probe.as_u32(), StageEvent::Receive.as_u32()),
            (Stage::Probe.as_u32(), StageEvent::Publish.as_u32()),
        ]
    );
    let stamps = cloud.header.stamps();
    assert!(
        stamps.windows(2).all(|w| w[0].t_ns <= w[1].t_ns),
        "stamps go back in time"
    );
}

#[test]
fn tactile_frame_round_trip_gives_contacts() {
    let instance = unique_instance("tactile");
    let _peer = Peer::start(&instance);
    let ctx = context(&instance);
    let contacts = ctx.subscriber(&topics::TACTILE_CONTACTS).unwrap();
    let frames = ctx.publisher(&topics::TACTILE_FRAME).unwrap();
    frames
        .publish(|f| {
            f.header.seq = 42;
            f.set_standard_pads();
            for (i, pad) in f.pads[..PADS].iter_mut().enumerate() {
                pad.pose = Pose {
                    position: [i as f64, 0.5, -1.0],
                    orientation: [0.0, 0.0, 0.0, 1.0],
                };
                // finger 0 presses 1000 per pad, finger 1 nothing, finger 2 4095 on one taxel
                match i / 2 {
                    0 => pad.taxels[0] = 1000,
                    2 if i % 2 == 1 => pad.taxels[5] = 4095,
                    _ => {}
                }
            }
        })
        .unwrap();
    let mut got: Vec<ContactSet> = Vec::new();
    wait_for(TIMEOUT, || {
        contacts.drain(|m| got.push(*m.payload)).unwrap();
        (!got.is_empty()).then_some(())
    })
    .expect("no contact set came back");
    let set = &got[0];
    assert_eq!(set.header.seq, 42);
    assert_eq!(set.fingers[0].valid, 1);
    assert_eq!(set.fingers[0].force, 2.0);
    assert_eq!(set.fingers[0].point, [0.0, 0.5, -1.0]);
    assert_eq!(set.fingers[1].valid, 0);
    assert_eq!(set.fingers[2].force, 4.095);
}

#[test]
fn invalid_payloads_are_rejected_and_counted() {
    let instance = unique_instance("reject");
    let peer = Peer::start(&instance);
    let ctx = context(&instance);
    let echo = ctx.subscriber(&CLOUD_ECHO).unwrap();
    let publisher = ctx.publisher(&topics::CAMERA_CLOUD).unwrap();
    // The cloud topic keeps only the latest samples, so send one bad cloud at a time.
    let corruptions: [fn(&mut PointCloud); 3] = [
        |c| c.count = CLOUD_CAPACITY as u32 + 1,
        |c| c.points[3][1] = f32::NAN,
        |c| c.camera_pose.orientation = [0.0, 0.0, 0.0, 2.0],
    ];
    for (i, corrupt) in corruptions.iter().enumerate() {
        publisher
            .publish(|c| {
                fill_cloud(c, i as u64 + 1, 10);
                corrupt(c);
            })
            .unwrap();
        let counted = wait_for(TIMEOUT, || {
            let n = peer.rejected(topics::CAMERA_CLOUD.name);
            (n == i as u64 + 1).then_some(n)
        });
        assert_eq!(
            counted,
            Some(i as u64 + 1),
            "rejection {} was not counted",
            i + 1
        );
    }
    publisher.publish(|c| fill_cloud(c, 4, 10)).unwrap();

    let got = receive_clouds(&echo, 1);
    assert_eq!(
        got.iter().map(|c| c.header.seq).collect::<Vec<_>>(),
        vec![4]
    );
    std::thread::sleep(Duration::from_millis(100));
    echo.drain(|m| {
        panic!(
            "an invalid cloud was forwarded: seq {}",
            m.payload.header.seq
        )
    })
    .unwrap();
}

#[test]
fn instances_do_not_see_each_other() {
    let (a, b) = (unique_instance("iso-a"), unique_instance("iso-b"));
    let _peer_a = Peer::start(&a);
    let _peer_b = Peer::start(&b);
    let ctx_a = context(&a);
    let ctx_b = context(&b);
    let echo_a = ctx_a.subscriber(&CLOUD_ECHO).unwrap();
    let echo_b = ctx_b.subscriber(&CLOUD_ECHO).unwrap();
    // The publisher must outlive delivery: samples of a dropped publisher are discarded.
    let publisher = ctx_a.publisher(&topics::CAMERA_CLOUD).unwrap();
    publisher.publish(|c| fill_cloud(c, 9, 100)).unwrap();
    assert_eq!(receive_clouds(&echo_a, 1).len(), 1);
    std::thread::sleep(Duration::from_millis(200));
    echo_b
        .drain(|_| panic!("instance B received a cloud published under instance A"))
        .unwrap();
    let (alive_a, _) = glance_runtime::cleanup::count_nodes(&Instance::new(&a).unwrap()).unwrap();
    assert_eq!(
        alive_a, 2,
        "instance A has its fixture and this test's node, nothing of B"
    );
}
