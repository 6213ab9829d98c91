//! The ports of the driver role (`shared_types::topics::ROUTES`), opened together, and what a
//! driver does on every tick.

use shared_types::{
    ContactSet, HandCommand, HandState, PointCloud, TactileFrame, TrialControl, TrialFault, topics,
};

use crate::channel::{Publisher, Subscriber};
use crate::context::ProcessContext;
use crate::error::RuntimeError;
use crate::event_loop::Flow;

/// Every port a driver opens.
pub struct DriverPorts {
    /// Trial start, end and shutdown.
    pub control: Subscriber<TrialControl>,
    /// The planner's commands.
    pub commands: Subscriber<HandCommand>,
    /// The tactile process's answer to each frame.
    pub contacts: Subscriber<ContactSet>,
    /// The camera's view at each trial's start.
    pub clouds: Publisher<PointCloud>,
    /// One reply per command.
    pub states: Publisher<HandState>,
    /// The frames of a close.
    pub frames: Publisher<TactileFrame>,
    /// A trial this driver cannot run, with the reason.
    pub faults: Publisher<TrialFault>,
}

impl DriverPorts {
    /// Opens the driver's ports under `ctx` (a context of the `Driver` role).
    pub fn open(ctx: &ProcessContext) -> Result<Self, RuntimeError> {
        Ok(Self {
            control: ctx.subscriber(&topics::TRIAL_CONTROL)?,
            commands: ctx.subscriber(&topics::HAND_COMMAND)?,
            contacts: ctx.subscriber(&topics::TACTILE_CONTACTS)?,
            clouds: ctx.publisher(&topics::CAMERA_CLOUD)?,
            states: ctx.publisher(&topics::HAND_STATE)?,
            frames: ctx.publisher(&topics::TACTILE_FRAME)?,
            faults: ctx.publisher(&topics::TRIAL_FAULT)?,
        })
    }

    /// A driver's tick: a restarted consumer gets the trial's cloud and the last reply from
    /// the histories, and the metrics are dumped.
    pub fn tick(&self, ctx: &ProcessContext) -> Result<Flow, RuntimeError> {
        self.clouds.offer_history()?;
        self.states.offer_history()?;
        ctx.dump_metrics().map(|_| Flow::Continue)
    }
}
