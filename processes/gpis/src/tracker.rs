//! The GPIS process's state machine, free of IPC: which trial runs, the model of it, and when
//! an attempt's touches enter the model (when the driver reports the attempt's close as done,
//! with the contact set it ended on). Every input is logged before it is applied.

use std::collections::BTreeSet;
use std::path::PathBuf;

use shared_types::{HandState, HandStatus, Phase, TrialControl};

use crate::com::{CentreOfMass, CentreOfMassGrid};
use crate::config::GpisConfig;
use crate::error::GpisError;
use crate::model::Gpis;
use crate::observation::{Kind, Observation};
use crate::scan::{Scan, checked_cloud};
use crate::support::{CameraView, segment, support_plane, touches_support};
use crate::tracked::Stopped;
use crate::trial_log::{self, Entry, LogError, TrialLog};

/// Why an input could not be applied.
#[derive(Debug, thiserror::Error)]
pub enum TrackError {
    /// The model refused an input.
    #[error(transparent)]
    Model(#[from] GpisError),
    /// The trial log cannot be read or written.
    #[error(transparent)]
    Log(#[from] LogError),
}

/// The model of a raw camera cloud: its support found (or given), the object segmented from
/// it, the camera's free space carved.
pub fn scan_model(
    points: &[[f64; 3]],
    camera: Option<&CameraView>,
    config: GpisConfig,
) -> Result<Gpis, GpisError> {
    let plane = support_plane(points, &config.support);
    let parts = segment(points, plane, config.support.inlier_m, camera);
    if parts.object.is_empty() {
        return Err(GpisError::NoObject {
            count: points.len(),
            support: parts.support_points,
        });
    }
    Gpis::from_scan(
        &Scan {
            object: &parts.object,
            support: parts.plane,
            camera: camera.copied(),
        },
        config,
    )
}

/// File in the log folder naming the trial in progress.
const CURRENT_TRIAL: &str = "current-trial";

/// The model and the bookkeeping around it.
#[derive(Debug)]
pub struct Tracker {
    config: GpisConfig,
    log_dir: Option<PathBuf>,
    trial: Option<u32>,
    model: Option<Gpis>,
    log: Option<TrialLog>,
    applied: BTreeSet<u32>,
    /// A cloud that arrived before its trial's start (e.g. from history after a restart).
    early_cloud: Option<(u32, Vec<[f64; 3]>, Option<CameraView>)>,
    /// The centre-of-mass grid, following the model from update to update.
    com: CentreOfMassGrid,
}

impl Tracker {
    /// `log_dir`: where trial logs live (none: no persistence, no recovery).
    pub fn new(config: GpisConfig, log_dir: Option<PathBuf>) -> Self {
        Self {
            config,
            log_dir,
            trial: None,
            model: None,
            log: None,
            applied: BTreeSet::new(),
            early_cloud: None,
            com: CentreOfMassGrid::new(config.com_grid),
        }
    }

    /// The current model's centre of mass ([`CentreOfMassGrid::update`]); None before the
    /// trial's camera cloud.
    pub fn centre_of_mass(
        &mut self,
        stop: fn() -> bool,
    ) -> Option<Result<Option<CentreOfMass>, Stopped>> {
        let model = self.model.as_ref()?;
        Some(self.com.update(model, stop))
    }

    /// Where the last centre-of-mass update found the surface least known
    /// ([`CentreOfMassGrid::uncertain_surface`]).
    pub fn uncertain_surface(&self, k: usize) -> Vec<([f64; 3], f64)> {
        self.com.uncertain_surface(k)
    }

    /// The current model, once a camera cloud came.
    pub fn model(&self) -> Option<&Gpis> {
        self.model.as_ref()
    }

    /// The trial being modelled.
    pub fn trial(&self) -> Option<u32> {
        self.trial
    }

    /// Attempts whose touches are in the model.
    pub fn applied(&self) -> &BTreeSet<u32> {
        &self.applied
    }

    /// A trial starts (reset, then replay its log if one exists: a restart mid-trial) or ends.
    /// Returns true when a replayed model is ready to publish.
    pub fn on_control(&mut self, control: &TrialControl) -> Result<bool, TrackError> {
        match Phase::try_from(control.phase) {
            Ok(Phase::Start) if self.trial != Some(control.header.trial) => {
                self.start(control.header.trial)
            }
            _ => Ok(false),
        }
    }

    /// After a restart: continues the trial the previous run of the process was in (named in
    /// the log folder's `current-trial`), rebuilding its model. Returns true when it did.
    pub fn resume(&mut self) -> Result<bool, TrackError> {
        let Some(dir) = &self.log_dir else {
            return Ok(false);
        };
        let path = dir.join(CURRENT_TRIAL);
        let Ok(text) = std::fs::read_to_string(&path) else {
            return Ok(false);
        };
        match text.trim().parse::<u32>() {
            Ok(trial) => self.start(trial),
            Err(_) => {
                tracing::warn!("{}: not a trial number: {text:?}", path.display());
                Ok(false)
            }
        }
    }

    fn start(&mut self, trial: u32) -> Result<bool, TrackError> {
        self.trial = Some(trial);
        self.model = None;
        self.log = None;
        self.applied.clear();
        let replayed = self.replay(trial)?;
        match self.early_cloud.take() {
            Some((t, points, camera)) if t == trial && self.model.is_none() => {
                self.record(Entry::Camera { points, camera })?;
                Ok(true)
            }
            _ => Ok(replayed),
        }
    }

    fn replay(&mut self, trial: u32) -> Result<bool, TrackError> {
        let Some(dir) = self.log_dir.clone() else {
            return Ok(false);
        };
        let path = trial_log::path_for(&dir, trial);
        let entries = TrialLog::read(&path)?;
        self.replay_entries(&entries, |_, _, _| {})?;
        self.log = Some(TrialLog::open(&path)?);
        let current = dir.join(CURRENT_TRIAL);
        std::fs::write(&current, trial.to_string()).map_err(|source| LogError::Io {
            path: current,
            source,
        })?;
        if !entries.is_empty() {
            tracing::info!(
                trial,
                entries = entries.len(),
                "rebuilt the model from {}",
                path.display()
            );
        }
        Ok(self.model.is_some())
    }

    /// Applies logged entries in order (without logging them again), as a restarted process
    /// does, calling `after_attempt` with the model, each attempt's number and every contact
    /// taken in so far, once the model has taken that attempt in.
    pub fn replay_entries(
        &mut self,
        entries: &[Entry],
        mut after_attempt: impl FnMut(&Self, u32, &[[f64; 3]]),
    ) -> Result<(), GpisError> {
        let mut touched = Vec::new();
        for entry in entries {
            self.apply(entry)?;
            if let Entry::Attempt {
                attempt, contacts, ..
            } = entry
            {
                touched.extend_from_slice(contacts);
                after_attempt(self, *attempt, &touched);
            }
        }
        Ok(())
    }

    fn apply(&mut self, entry: &Entry) -> Result<(), GpisError> {
        match entry {
            Entry::Camera { points, camera } => {
                self.model = Some(scan_model(points, camera.as_ref(), self.config)?);
                self.applied.clear();
            }
            Entry::Attempt {
                attempt,
                contacts,
                normals,
                free_space,
                ..
            } => {
                if let Some(model) = &mut self.model {
                    // A touch outside the scene box grows the box; one the model cannot take
                    // (the model is full) is skipped, so one bad point never blocks a replay.
                    for (i, &point) in contacts.iter().enumerate() {
                        match model.add_contact_growing(point, normals.get(i).copied()) {
                            Ok(true) => tracing::info!(
                                attempt,
                                "grew the scene box to {:?} .. {:?} for a touch at {point:?}",
                                model.scene().min,
                                model.scene().max
                            ),
                            Ok(false) => {}
                            Err(e) => tracing::warn!(attempt, "skipped a touch: {e}"),
                        }
                    }
                    // Fingertips that closed past the object often end outside the box: no
                    // news, and no reason to grow it.
                    for &point in free_space {
                        let kind = Kind::FreeSpace;
                        if let Err(e) = model.add(Observation::new(point, kind)) {
                            tracing::debug!(attempt, "skipped a free-space point: {e}");
                        }
                    }
                }
                self.applied.insert(*attempt);
            }
        }
        Ok(())
    }

    /// Applies an input, then logs it: what the log holds always replays.
    fn record(&mut self, entry: Entry) -> Result<(), TrackError> {
        self.apply(&entry)?;
        if let Some(log) = &mut self.log {
            log.append(&entry)?;
        }
        Ok(())
    }

    /// The first camera cloud of the current trial builds its model; returns true when it did.
    /// Later clouds of the trial (or the same one again, from history after a restart) are
    /// ignored, and a cloud that comes before its trial's start waits for it. `camera` is
    /// where it was taken from, when known.
    pub fn on_cloud(
        &mut self,
        trial: u32,
        points: &[[f32; 3]],
        camera: Option<CameraView>,
    ) -> Result<bool, TrackError> {
        let points = checked_cloud(points)?;
        if self.trial != Some(trial) {
            // The driver answers the next trial's start with its cloud, which can come in
            // before that start does: keep it for the start (dropping it stalled the trial).
            self.early_cloud = Some((trial, points, camera));
            return Ok(false);
        }
        if self.model.is_some() {
            return Ok(false);
        }
        self.record(Entry::Camera { points, camera })?;
        Ok(true)
    }

    /// When the driver reports an attempt's close as done, the contacts it ended on enter the
    /// model (contacts as surface points, fingers without contact as free space), once: a
    /// repeated reply or a later step of the same attempt changes nothing. A contact on the
    /// support is no object contact: the finger missed the object, its tip is free space.
    /// Returns true when the model changed.
    pub fn on_hand_state(&mut self, state: &HandState) -> Result<bool, TrackError> {
        let attempt = state.header.attempt;
        if self.trial != Some(state.header.trial)
            || HandStatus::try_from(state.status) != Ok(HandStatus::Done)
            || self.applied.contains(&attempt)
            || self.model.is_none()
        {
            return Ok(false);
        }
        let support = self.model.as_ref().and_then(Gpis::support);
        let contact_m = self.config.support.contact_m;
        let on_support = |point: &[f64; 3]| {
            support.is_some_and(|plane| touches_support(&plane, contact_m, point))
        };
        let (mut contacts, mut normals, mut free_space, mut touched_support) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for finger in &state.contacts {
            if finger.valid == 1 && on_support(&finger.point) {
                touched_support.push(finger.point);
                free_space.push(finger.fingertip);
            } else if finger.valid == 1 {
                contacts.push(finger.point);
                normals.push(finger.normal);
            } else {
                free_space.push(finger.fingertip);
            }
        }
        self.record(Entry::Attempt {
            attempt,
            contacts,
            normals,
            free_space,
            support: touched_support,
        })?;
        Ok(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bytemuck::Zeroable;
    use shared_types::Method;

    fn control(trial: u32) -> TrialControl {
        let mut c = TrialControl::zeroed();
        c.header.trial = trial;
        c.phase = Phase::Start.as_u32();
        c.method = Method::Bo.as_u32();
        c
    }

    fn cloud() -> Vec<[f32; 3]> {
        (0..400)
            .map(|i| {
                let (a, b) = (i as f32 * 0.37, (i % 20) as f32 / 20.0 * 1.5);
                [
                    0.05 * b.cos() * a.cos(),
                    0.05 * b.cos() * a.sin(),
                    0.05 * b.sin(),
                ]
            })
            .collect()
    }

    fn attempt(trial: u32, attempt: u32) -> HandState {
        let mut state = HandState::zeroed();
        state.header.trial = trial;
        state.header.attempt = attempt;
        state.status = HandStatus::Done.as_u32();
        state.contacts_seq = 1;
        let fingers = &mut state.contacts;
        fingers[0].valid = 1;
        fingers[0].point = [0.0, -0.05, 0.02];
        fingers[0].normal = [0.0, -1.0, 0.0];
        fingers[1].fingertip = [0.0, 0.09, 0.02];
        fingers[2].fingertip = [0.09, 0.0, 0.02];
        state
    }

    #[test]
    fn touches_enter_once_and_a_restart_rebuilds_the_same_model() {
        let dir = tempfile::tempdir().unwrap();
        let mut t = Tracker::new(GpisConfig::default(), Some(dir.path().to_owned()));
        assert!(!t.on_control(&control(4)).unwrap());
        assert!(t.on_cloud(4, &cloud(), None).unwrap());
        let base = t.model().unwrap().len();
        let state = attempt(4, 1);
        assert!(t.on_hand_state(&state).unwrap());
        assert!(!t.on_hand_state(&state).unwrap(), "an attempt enters once");
        assert_eq!(
            t.model().unwrap().len(),
            base + 4,
            "one contact, the slope its normal gives and two free-space fingertips"
        );
        assert_eq!(
            t.model().unwrap().observations()[base + 1].kind,
            Kind::Slope
        );
        let other_state = attempt(5, 2);
        assert!(
            !t.on_hand_state(&other_state).unwrap(),
            "another trial's data is ignored"
        );

        let mut restarted = Tracker::new(GpisConfig::default(), Some(dir.path().to_owned()));
        assert!(restarted.resume().unwrap(), "the log rebuilds a model");
        assert_eq!(restarted.trial(), Some(4));
        assert!(
            !restarted.on_control(&control(4)).unwrap(),
            "the start it already knows changes nothing"
        );
        let (a, b) = (t.model().unwrap(), restarted.model().unwrap());
        assert_eq!(a.len(), b.len());
        assert!(
            a.observations() == b.observations(),
            "replayed observations differ"
        );
        assert!(a.weights() == b.weights(), "replayed weights differ");
        assert!(restarted.applied().contains(&1));
        assert!(
            !restarted.on_hand_state(&state).unwrap(),
            "no attempt is counted twice after a restart"
        );
    }

    #[test]
    fn a_cloud_before_its_start_waits_and_repeats_are_ignored() {
        let mut t = Tracker::new(GpisConfig::default(), None);
        assert!(
            !t.on_cloud(6, &cloud(), None).unwrap(),
            "no trial has started yet"
        );
        assert!(
            t.on_control(&control(6)).unwrap(),
            "the early cloud builds the model at the start"
        );
        let n = t.model().unwrap().len();
        assert!(!t.on_cloud(6, &cloud(), None).unwrap());
        assert_eq!(t.model().unwrap().len(), n);
    }

    #[test]
    fn the_next_trials_cloud_before_its_start_is_kept_for_it() {
        // The driver answers trial 2's start with its cloud; it can arrive while the model
        // still serves trial 1.
        let mut t = Tracker::new(GpisConfig::default(), None);
        t.on_control(&control(1)).unwrap();
        assert!(t.on_cloud(1, &cloud(), None).unwrap());
        assert!(
            !t.on_cloud(2, &cloud(), None).unwrap(),
            "trial 2 has not started"
        );
        assert_eq!(t.trial(), Some(1));
        assert!(
            t.on_control(&control(2)).unwrap(),
            "trial 2 starts with the cloud that came first"
        );
        assert!(t.model().is_some());
    }

    #[test]
    fn a_new_trial_starts_from_nothing() {
        let mut t = Tracker::new(GpisConfig::default(), None);
        t.on_control(&control(1)).unwrap();
        t.on_cloud(1, &cloud(), None).unwrap();
        t.on_control(&control(2)).unwrap();
        assert!(t.model().is_none());
        assert!(t.on_cloud(2, &[[f32::NAN, 0.0, 0.0]], None).is_err());
        assert!(t.model().is_none(), "a bad cloud builds nothing");
    }
}
