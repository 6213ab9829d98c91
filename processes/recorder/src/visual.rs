//! What Foxglove draws of each payload: its own schemas where one fits (point clouds, scene
//! updates, frame transforms, images), JSON for the records.

use foxglove::Encode;
use foxglove::messages::{
    ArrowPrimitive, Color, FrameTransform, FrameTransforms, PackedElementField, Point3, PointCloud,
    Pose, Quaternion, RawImage, SceneEntity, SceneUpdate, SpherePrimitive, Timestamp,
    TriangleListPrimitive, Vector3, packed_element_field::NumericType,
};
use glance_kinematics::Finger;
use glance_trials::{ResultLine, TrialSpec};
use nalgebra::{Isometry3, UnitQuaternion};
use serde_json::json;
use shared_types::{
    ContactSet, FingerContact, GpisModel, HandCommand, HandState, Payload, Phase, Stage,
    StageEvent, TactileFrame, TrialControl, TrialFault, TrialResult,
};

pub use crate::scene::Scene;

/// The world frame every pose is given in.
pub const WORLD: &str = "world";
/// The palm's frame (the wrist pose of `hand/state`).
pub const PALM: &str = "palm";

/// One encoded view: its channel, schema and bytes.
pub struct View {
    /// The channel's topic, e.g. `/camera/cloud`.
    pub channel: &'static str,
    /// The schema's name, encoding and data (None: schemaless JSON).
    pub schema: Option<foxglove::Schema>,
    /// The message encoding (`protobuf` or `json`).
    pub encoding: String,
    /// The message.
    pub data: Vec<u8>,
}

/// The views of one payload, in the order written.
#[derive(Default)]
pub struct Views(pub Vec<View>);

impl Views {
    /// Adds `message` on `channel` with its Foxglove schema.
    pub fn push<M: Encode>(&mut self, channel: &'static str, message: &M) -> Result<(), String> {
        let mut data = Vec::with_capacity(message.encoded_len().unwrap_or(256));
        message.encode(&mut data).map_err(|e| e.to_string())?;
        self.0.push(View {
            channel,
            schema: M::get_schema(),
            encoding: M::get_message_encoding(),
            data,
        });
        Ok(())
    }

    /// Adds `value` on `channel` as schemaless JSON, its fields in their declared order.
    pub fn json(
        &mut self,
        channel: &'static str,
        value: &impl serde::Serialize,
    ) -> Result<(), String> {
        let data = serde_json::to_vec(value).map_err(|e| e.to_string())?;
        self.0.push(View {
            channel,
            schema: None,
            encoding: "json".to_owned(),
            data,
        });
        Ok(())
    }
}

/// A payload Foxglove can be shown.
pub trait Visualize: Payload {
    /// Adds this payload's views, received at `log_time` (CLOCK_MONOTONIC ns), to `out`.
    fn views(&self, scene: &mut Scene, log_time: u64, out: &mut Views) -> Result<(), String>;
}

/// Every payload's header stamps, for the latency plots: each stage's publish, receive and
/// done times, and how long after the first publish the recorder took it.
pub fn latency(topic: &str, payload: &impl Payload, log_time: u64) -> serde_json::Value {
    let h = payload.header();
    let stamps: Vec<_> = h
        .stamps()
        .iter()
        .map(|s| {
            json!({
                "stage": Stage::try_from(s.stage).map_or("?", |s| s.label()),
                "event": StageEvent::try_from(s.event).map_or("?", |e| e.label()),
                "t_ns": s.t_ns,
            })
        })
        .collect();
    let published = h.stamps().first().map_or(log_time, |s| s.t_ns);
    json!({
        "topic": topic,
        "trial": h.trial,
        "attempt": h.attempt,
        "seq": h.seq,
        "stamps": stamps,
        "recorded_after_ns": log_time.saturating_sub(published),
    })
}

fn timestamp(ns: u64) -> Option<Timestamp> {
    Some(Timestamp::new(
        (ns / 1_000_000_000) as u32,
        (ns % 1_000_000_000) as u32,
    ))
}

fn vector([x, y, z]: [f64; 3]) -> Vector3 {
    Vector3 { x, y, z }
}

fn pose_of(iso: &Isometry3<f64>) -> Pose {
    let q = iso.rotation.quaternion();
    Pose {
        position: Some(vector(iso.translation.vector.into())),
        orientation: Some(Quaternion {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        }),
    }
}

/// Blue (low) to red (high) for `t` in 0..=1, the variance colours of the PLY meshes.
fn heat(t: f64) -> Color {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        1.0
    };
    Color {
        r: t,
        g: 0.2,
        b: 1.0 - t,
        a: 1.0,
    }
}

/// A float32 x, y, z cloud in the world frame.
fn cloud(points: impl Iterator<Item = [f64; 3]>, log_time: u64) -> PointCloud {
    let mut data = Vec::new();
    for p in points {
        for v in p {
            data.extend_from_slice(&(v as f32).to_le_bytes());
        }
    }
    let field = |name: &str, offset| PackedElementField {
        name: name.to_owned(),
        offset,
        r#type: NumericType::Float32 as i32,
    };
    PointCloud {
        timestamp: timestamp(log_time),
        frame_id: WORLD.to_owned(),
        pose: Some(pose_of(&Isometry3::identity())),
        point_stride: 12,
        fields: vec![field("x", 0), field("y", 4), field("z", 8)],
        data: data.into(),
    }
}

fn entity(id: &str, frame: &str, log_time: u64) -> SceneEntity {
    SceneEntity {
        timestamp: timestamp(log_time),
        frame_id: frame.to_owned(),
        id: id.to_owned(),
        ..Default::default()
    }
}

impl Visualize for TrialControl {
    fn views(&self, scene: &mut Scene, _: u64, _: &mut Views) -> Result<(), String> {
        scene.feed(|t| t.on_control(self));
        if Phase::try_from(self.phase) == Ok(Phase::Start) {
            scene
                .trials
                .insert(self.header.trial, TrialSpec::of_control(self));
        }
        Ok(())
    }
}

impl Visualize for shared_types::PointCloud {
    fn views(&self, scene: &mut Scene, log_time: u64, out: &mut Views) -> Result<(), String> {
        scene.feed(|t| {
            t.on_cloud(
                self.header.trial,
                self.points(),
                Some(glance_gpis::CameraView::from_pose(&self.camera_pose)),
            )
        });
        let points = self.points().iter().map(|p| p.map(f64::from));
        out.push("/camera/cloud", &cloud(points, log_time))
    }
}

impl Visualize for GpisModel {
    fn views(&self, scene: &mut Scene, log_time: u64, out: &mut Views) -> Result<(), String> {
        let n = (self.count as usize).min(self.points.len());
        out.push(
            "/gpis/support",
            &cloud(self.points[..n].iter().copied(), log_time),
        )?;
        // Coloured by the variance when the rebuilt model is this one; else the mean's surface.
        let (mesh, colors) = match scene.surface(self) {
            Some(mesh) => {
                let colors = mesh
                    .variance_shades()
                    .into_iter()
                    .map(|shade| {
                        let [r, g, b] = glance_gpis::ply::colour(shade);
                        Color {
                            r: f64::from(r) / 255.0,
                            g: f64::from(g) / 255.0,
                            b: f64::from(b) / 255.0,
                            a: 1.0,
                        }
                    })
                    .collect();
                (mesh, Some(colors))
            }
            None => {
                let bounds = glance_gpis::SceneBox {
                    min: self.bounds_min,
                    max: self.bounds_max,
                };
                let mesh = glance_gpis::level_set(&bounds, scene.mesh_grid, |p| {
                    glance_gpis::snapshot::payload_mean(self, p)
                });
                (mesh, None)
            }
        };
        let corners: Vec<u32> = mesh.triangles.iter().flatten().copied().collect();
        let mut surface = entity("surface", WORLD, log_time);
        surface.triangles.push(TriangleListPrimitive {
            pose: Some(pose_of(&Isometry3::identity())),
            points: corners
                .iter()
                .map(|&v| {
                    let [x, y, z] = mesh.vertices[v as usize];
                    Point3 { x, y, z }
                })
                .collect(),
            color: Some(Color {
                r: 0.6,
                g: 0.7,
                b: 0.9,
                a: 0.8,
            }),
            colors: colors.map_or_else(Vec::new, |c: Vec<Color>| {
                corners.iter().map(|&v| c[v as usize]).collect()
            }),
            ..Default::default()
        });
        out.push(
            "/gpis/surface",
            &SceneUpdate {
                entities: vec![surface],
                ..Default::default()
            },
        )?;
        let u = (self.uncertain_count as usize).min(self.uncertain.len());
        let top = self.uncertain[..u]
            .iter()
            .map(|p| p[3])
            .fold(f64::MIN_POSITIVE, f64::max);
        let mut uncertain = entity("uncertain", WORLD, log_time);
        uncertain.spheres = self.uncertain[..u]
            .iter()
            .map(|&[x, y, z, sd]| SpherePrimitive {
                pose: Some(pose_of(&Isometry3::translation(x, y, z))),
                size: Some(vector([0.006; 3])),
                color: Some(heat(sd / top)),
            })
            .collect();
        out.push(
            "/gpis/uncertain",
            &SceneUpdate {
                entities: vec![uncertain],
                ..Default::default()
            },
        )
    }
}

/// An arrow along `c.normal` from its contact point, coloured by its force.
fn contact_arrow(c: &FingerContact) -> ArrowPrimitive {
    let normal = nalgebra::Vector3::from(c.normal);
    let rotation = UnitQuaternion::rotation_between(&nalgebra::Vector3::x(), &normal)
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&nalgebra::Vector3::z_axis(), 0.0));
    let origin = nalgebra::Translation3::from(nalgebra::Vector3::from(c.point));
    ArrowPrimitive {
        pose: Some(pose_of(&Isometry3::from_parts(origin, rotation))),
        shaft_length: 0.02,
        shaft_diameter: 0.002,
        head_length: 0.006,
        head_diameter: 0.005,
        color: Some(heat(c.force / 10.0)),
    }
}

impl Visualize for HandState {
    fn views(&self, scene: &mut Scene, log_time: u64, out: &mut Views) -> Result<(), String> {
        scene.feed(|t| t.on_hand_state(self));
        let wrist = glance_kinematics::pose::to_isometry(&self.wrist);
        let frame = |parent: &str, child: String, iso: &Isometry3<f64>| {
            let p = pose_of(iso);
            FrameTransform {
                timestamp: timestamp(log_time),
                parent_frame_id: parent.to_owned(),
                child_frame_id: child,
                translation: p.position,
                rotation: p.orientation,
            }
        };
        let mut transforms = vec![frame(WORLD, PALM.to_owned(), &wrist)];
        for finger in Finger::ALL {
            let (p, d) = finger.flexion_joints();
            let links =
                scene
                    .hand
                    .chain(finger)
                    .frames(self.joints[0], self.joints[p], self.joints[d]);
            let name = finger.name();
            transforms.push(frame(PALM, format!("{name}_proximal"), &links.proximal));
            transforms.push(frame(PALM, format!("{name}_distal"), &links.distal));
        }
        out.push("/tf", &FrameTransforms { transforms })?;
        let mut contacts = entity("contacts", WORLD, log_time);
        contacts.arrows = self
            .contacts
            .iter()
            .filter(|c| c.valid == 1)
            .map(contact_arrow)
            .collect();
        out.push(
            "/hand/contacts",
            &SceneUpdate {
                entities: vec![contacts],
                ..Default::default()
            },
        )
    }
}

/// Columns between two pads in the taxel image.
const PAD_GAP: usize = 1;

impl Visualize for TactileFrame {
    fn views(&self, _: &mut Scene, log_time: u64, out: &mut Views) -> Result<(), String> {
        use shared_types::tactile::{PAD_COLS, PROXIMAL_ROWS};
        // The six pads side by side, thumb first, proximal then distal; 12-bit pressures
        // scaled to the 16-bit range so a viewer's default range shows them.
        let width = self.pads.len() * (PAD_COLS + PAD_GAP) - PAD_GAP;
        let mut pixels = vec![0u16; width * PROXIMAL_ROWS];
        for (i, pad) in self.pads.iter().enumerate() {
            let (rows, cols) = (pad.rows as usize, pad.cols as usize);
            for (t, &v) in pad.used().iter().enumerate() {
                let (r, c) = (t / cols, t % cols);
                if r < rows.min(PROXIMAL_ROWS) && c < PAD_COLS {
                    pixels[r * width + i * (PAD_COLS + PAD_GAP) + c] = v.saturating_mul(16);
                }
            }
        }
        let data: Vec<u8> = pixels.iter().flat_map(|v| v.to_le_bytes()).collect();
        out.push(
            "/tactile/pads",
            &RawImage {
                timestamp: timestamp(log_time),
                frame_id: PALM.to_owned(),
                width: width as u32,
                height: PROXIMAL_ROWS as u32,
                encoding: "mono16".to_owned(),
                step: (width * 2) as u32,
                data: data.into(),
            },
        )
    }
}

impl Visualize for TrialResult {
    fn views(&self, scene: &mut Scene, _: u64, out: &mut Views) -> Result<(), String> {
        if let Some(spec) = scene.trials.get(&self.header.trial) {
            out.json("/trial/result", &ResultLine::of(spec, self))?;
        }
        Ok(())
    }
}

impl Visualize for TrialFault {
    fn views(&self, _: &mut Scene, _: u64, out: &mut Views) -> Result<(), String> {
        out.json(
            "/trial/fault",
            &json!({
                "trial": self.header.trial,
                "stage": Stage::try_from(self.stage).map_or("?", |s| s.label()),
                "reason": self.message(),
            }),
        )
    }
}

/// Commands and contact sets are drawn through the replies that carry them (`hand/state`).
impl Visualize for HandCommand {
    fn views(&self, _: &mut Scene, _: u64, _: &mut Views) -> Result<(), String> {
        Ok(())
    }
}

impl Visualize for ContactSet {
    fn views(&self, _: &mut Scene, _: u64, _: &mut Views) -> Result<(), String> {
        Ok(())
    }
}
