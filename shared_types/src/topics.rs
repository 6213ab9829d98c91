//! Topic names and their quality of service: one place, so every process opens a service with
//! the same settings (iceoryx2 refuses mismatched `open_or_create` calls).

use core::marker::PhantomData;

use crate::{
    ContactSet, GpisModel, HandCommand, HandState, PointCloud, TactileFrame, TrialControl,
    TrialFault, TrialResult,
};

/// Buffering of one pub-sub service.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct QoS {
    pub max_publishers: usize,
    pub max_subscribers: usize,
    /// Samples a subscriber can hold before the oldest is overwritten (safe overflow).
    pub buffer: usize,
    /// Samples a late subscriber receives on connect.
    pub history: usize,
}

/// A named service carrying payloads of type `T`.
#[derive(Debug)]
pub struct Topic<T> {
    pub name: &'static str,
    pub qos: QoS,
    _payload: PhantomData<fn() -> T>,
}

impl<T> Clone for Topic<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for Topic<T> {}

impl<T> Topic<T> {
    pub const fn new(name: &'static str, qos: QoS) -> Self {
        Self {
            name,
            qos,
            _payload: PhantomData,
        }
    }
}

/// Small, frequent payloads: a few readers, room for bursts.
const FREQUENT: QoS = QoS {
    max_publishers: 2,
    max_subscribers: 6,
    buffer: 16,
    history: 0,
};

/// Large payloads: a data segment is payload x subscribers x (buffer + borrowed), so keep
/// subscribers and buffer low; the latest sample is kept for late joiners.
const LARGE: QoS = QoS {
    max_publishers: 2,
    max_subscribers: 4,
    buffer: 2,
    history: 1,
};

pub const TRIAL_CONTROL: Topic<TrialControl> = Topic::new(
    "trial/control",
    QoS {
        max_publishers: 2,
        max_subscribers: 8,
        buffer: 8,
        history: 1,
    },
);
pub const CAMERA_CLOUD: Topic<PointCloud> = Topic::new("camera/cloud", LARGE);
pub const HAND_COMMAND: Topic<HandCommand> = Topic::new("hand/command", FREQUENT);
/// The last reply is kept: a consumer restarted while the driver answered still gets it.
pub const HAND_STATE: Topic<HandState> = Topic::new(
    "hand/state",
    QoS {
        history: 1,
        ..FREQUENT
    },
);
pub const TACTILE_FRAME: Topic<TactileFrame> = Topic::new("tactile/frame", FREQUENT);
pub const TACTILE_CONTACTS: Topic<ContactSet> = Topic::new("tactile/contacts", FREQUENT);
pub const GPIS_MODEL: Topic<GpisModel> = Topic::new("gpis/model", LARGE);
pub const TRIAL_RESULT: Topic<TrialResult> = Topic::new(
    "trial/result",
    QoS {
        max_publishers: 2,
        max_subscribers: 4,
        buffer: 64,
        history: 0,
    },
);
/// Any process -> supervisor: a trial that cannot go on, with the reason.
pub const TRIAL_FAULT: Topic<TrialFault> = Topic::new(
    "trial/fault",
    QoS {
        max_publishers: 8,
        max_subscribers: 2,
        buffer: 16,
        history: 0,
    },
);
