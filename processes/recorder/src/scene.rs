//! What the views of a run's payloads keep between payloads: the hand's kinematics, the trials
//! announced, and the shape model rebuilt beside the run for the variance on its surface.

use std::collections::HashMap;

use glance_kinematics::HandModel;
use glance_trials::TrialSpec;
use shared_types::GpisModel;

/// What the views of one payload need beyond it: the hand's kinematics (link frames from the
/// joints), the trials announced so far (a result line names its trial's object and seed),
/// and the grid of the shape model's surface.
pub struct Scene {
    pub(crate) hand: HandModel,
    pub(crate) trials: HashMap<u32, TrialSpec>,
    pub(crate) mesh_grid: usize,
    shape: ShapeModel,
}

/// The shape model rebuilt beside the recording, for the variance on its surface (the
/// `gpis/model` payload carries the mean only): fed what `glance-gpis` is fed, with the
/// settings it ran with.
enum ShapeModel {
    /// Not yet: the settings file `glance-gpis` writes at its start, once it is there.
    Pending(Option<std::path::PathBuf>),
    /// Following the run.
    Tracking(Box<glance_gpis::Tracker>),
    /// No settings, or the model refused an input: surfaces are drawn without variance.
    Off,
}

impl Scene {
    /// The scene of a run with `hand`, drawing the model's surface on a `mesh_grid`^3 grid;
    /// with `gpis_settings` (the run folder's), coloured by the model's variance.
    pub fn new(
        hand: HandModel,
        mesh_grid: usize,
        gpis_settings: Option<std::path::PathBuf>,
    ) -> Self {
        Self {
            hand,
            trials: HashMap::new(),
            mesh_grid,
            shape: ShapeModel::Pending(gpis_settings),
        }
    }

    /// The rebuilt model, loading the settings on first use.
    fn tracker(&mut self) -> Option<&mut glance_gpis::Tracker> {
        if let ShapeModel::Pending(path) = &self.shape {
            self.shape = match path {
                Some(path) if path.exists() => {
                    match glance_runtime::load_settings::<glance_gpis::GpisConfig>(Some(path)) {
                        Ok(config) => {
                            ShapeModel::Tracking(Box::new(glance_gpis::Tracker::new(config, None)))
                        }
                        Err(e) => {
                            tracing::warn!("the surfaces are drawn without variance: {e}");
                            ShapeModel::Off
                        }
                    }
                }
                Some(_) => return None,
                None => ShapeModel::Off,
            };
        }
        match &mut self.shape {
            ShapeModel::Tracking(t) => Some(t),
            _ => None,
        }
    }

    /// Feeds the rebuilt model; an input it refuses turns the variance off.
    pub(crate) fn feed(
        &mut self,
        input: impl FnOnce(&mut glance_gpis::Tracker) -> Result<bool, glance_gpis::TrackError>,
    ) {
        if let Some(tracker) = self.tracker()
            && let Err(e) = input(tracker)
        {
            tracing::warn!("the surfaces are drawn without variance from here: {e}");
            self.shape = ShapeModel::Off;
        }
    }

    /// The rebuilt model's surface with its variance, when the model is the one `payload`
    /// carries (the same attempts applied; the recorder takes the topics in their own order).
    pub(crate) fn surface(&mut self, payload: &GpisModel) -> Option<glance_gpis::SurfaceMesh> {
        let grid = self.mesh_grid;
        let tracker = self.tracker()?;
        let last = tracker.applied().last().copied().unwrap_or(0);
        if tracker.trial() != Some(payload.header.trial) || last != payload.header.attempt {
            return None;
        }
        tracker.model().map(|m| glance_gpis::extract(m, grid))
    }
}
