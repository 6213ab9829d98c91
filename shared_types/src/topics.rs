//! Topic names and their quality of service: one place, so every process opens a service with
//! the same settings (iceoryx2 refuses mismatched `open_or_create` calls).

use core::marker::PhantomData;

use crate::{
    ContactSet, GpisModel, HandCommand, HandState, PointCloud, Stage, TactileFrame, TrialControl,
    TrialFault, TrialResult,
};

/// Buffering of one pub-sub service.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct QoS {
    /// Publishers the service admits.
    pub max_publishers: usize,
    /// Subscribers the service admits.
    pub max_subscribers: usize,
    /// Samples a subscriber can hold before the oldest is overwritten (safe overflow).
    pub buffer: usize,
    /// Samples the deepest subscriber may hold: the recorder's, which must see every sample
    /// while it writes (at least `buffer`).
    pub max_buffer: usize,
    /// Samples a late subscriber receives on connect.
    pub history: usize,
}

/// A named service carrying payloads of type `T`.
#[derive(Debug)]
pub struct Topic<T> {
    /// The service name (under the instance prefix).
    pub name: &'static str,
    /// Its buffering.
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
    /// A topic named `name` with `qos`.
    pub const fn new(name: &'static str, qos: QoS) -> Self {
        Self {
            name,
            qos,
            _payload: PhantomData,
        }
    }
}

/// Small, frequent payloads: a few readers, room for bursts; the recorder holds a quarter of a
/// second of 1 kHz frames.
const FREQUENT: QoS = QoS {
    max_publishers: 2,
    max_subscribers: 6,
    buffer: 16,
    max_buffer: 256,
    history: 0,
};

/// Large payloads: a data segment is payload x subscribers x (buffer + borrowed), so keep
/// subscribers and buffer low; the latest sample is kept for late joiners.
const LARGE: QoS = QoS {
    max_publishers: 2,
    max_subscribers: 4,
    buffer: 2,
    max_buffer: 8,
    history: 1,
};

/// Supervisor -> driver, gpis, planner: trial start, end and the shutdown.
pub const TRIAL_CONTROL: Topic<TrialControl> = Topic::new(
    "trial/control",
    QoS {
        max_publishers: 2,
        max_subscribers: 8,
        buffer: 8,
        max_buffer: 8,
        history: 1,
    },
);
/// Driver -> gpis, planner: the camera's view of the object at the trial start.
pub const CAMERA_CLOUD: Topic<PointCloud> = Topic::new("camera/cloud", LARGE);
/// Planner -> driver: the next step of an attempt.
pub const HAND_COMMAND: Topic<HandCommand> = Topic::new("hand/command", FREQUENT);
/// The last reply is kept: a consumer restarted while the driver answered still gets it.
pub const HAND_STATE: Topic<HandState> = Topic::new(
    "hand/state",
    QoS {
        history: 1,
        ..FREQUENT
    },
);
/// Driver -> tactile: the taxel frame of each control step of a close.
pub const TACTILE_FRAME: Topic<TactileFrame> = Topic::new("tactile/frame", FREQUENT);
/// Tactile -> driver: the contacts of each frame.
pub const TACTILE_CONTACTS: Topic<ContactSet> = Topic::new("tactile/contacts", FREQUENT);
/// Gpis -> planner: the shape model after each update.
pub const GPIS_MODEL: Topic<GpisModel> = Topic::new("gpis/model", LARGE);
/// Planner -> supervisor: each attempt, hold test and trial summary.
pub const TRIAL_RESULT: Topic<TrialResult> = Topic::new(
    "trial/result",
    QoS {
        max_publishers: 2,
        max_subscribers: 4,
        buffer: 64,
        max_buffer: 256,
        history: 0,
    },
);
/// Any process -> supervisor: a trial that cannot go on, with the reason.
pub const TRIAL_FAULT: Topic<TrialFault> = Topic::new(
    "trial/fault",
    QoS {
        max_publishers: 8,
        max_subscribers: 3,
        buffer: 16,
        max_buffer: 16,
        history: 0,
    },
);

/// Who publishes and who subscribes one topic, by the role ([`Stage`]) a process plays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Route {
    /// The topic's name.
    pub topic: &'static str,
    /// The payload's type name.
    pub payload: &'static str,
    /// The roles that publish it.
    pub publishers: &'static [Stage],
    /// The roles that subscribe it.
    pub subscribers: &'static [Stage],
    /// When it is published.
    pub when: &'static str,
}

/// The topic graph of a Glance pipeline: the one place that says which role publishes and
/// which subscribes each topic; the recorder, when a run records, subscribes every one. A process of one of these roles can open only the ports its
/// role has here ([`may_open`]).
pub const ROUTES: &[Route] = &[
    Route {
        topic: TRIAL_CONTROL.name,
        payload: "TrialControl",
        publishers: &[Stage::Supervisor],
        subscribers: &[Stage::Driver, Stage::Gpis, Stage::Planner, Stage::Recorder],
        when: "each trial's start and end, and the shutdown",
    },
    Route {
        topic: CAMERA_CLOUD.name,
        payload: "PointCloud",
        publishers: &[Stage::Driver],
        subscribers: &[Stage::Gpis, Stage::Planner, Stage::Recorder],
        when: "each trial's start",
    },
    Route {
        topic: HAND_COMMAND.name,
        payload: "HandCommand",
        publishers: &[Stage::Planner],
        subscribers: &[Stage::Driver, Stage::Recorder],
        when: "each step of an attempt (sent again while unanswered)",
    },
    Route {
        topic: HAND_STATE.name,
        payload: "HandState",
        publishers: &[Stage::Driver],
        subscribers: &[Stage::Gpis, Stage::Planner, Stage::Recorder],
        when: "each command's end, with the contact set it ended on",
    },
    Route {
        topic: TACTILE_FRAME.name,
        payload: "TactileFrame",
        publishers: &[Stage::Driver],
        subscribers: &[Stage::Tactile, Stage::Recorder],
        when: "each control step of a close",
    },
    Route {
        topic: TACTILE_CONTACTS.name,
        payload: "ContactSet",
        publishers: &[Stage::Tactile],
        subscribers: &[Stage::Driver, Stage::Recorder],
        when: "each tactile frame",
    },
    Route {
        topic: GPIS_MODEL.name,
        payload: "GpisModel",
        publishers: &[Stage::Gpis],
        subscribers: &[Stage::Planner, Stage::Recorder],
        when: "each update of the shape model",
    },
    Route {
        topic: TRIAL_RESULT.name,
        payload: "TrialResult",
        publishers: &[Stage::Planner],
        subscribers: &[Stage::Supervisor, Stage::Recorder],
        when: "each attempt, hold test and trial summary",
    },
    Route {
        topic: TRIAL_FAULT.name,
        payload: "TrialFault",
        publishers: &[Stage::Driver, Stage::Gpis, Stage::Planner],
        subscribers: &[Stage::Supervisor, Stage::Recorder],
        when: "a trial that cannot go on",
    },
];

/// The route of `topic`, when it is one of the pipeline's.
pub fn route(topic: &str) -> Option<&'static Route> {
    ROUTES.iter().find(|r| r.topic == topic)
}

/// Whether a process of role `stage` may publish (`publish`) or subscribe `topic`. A probe
/// (tests, benchmarks) may open anything; a pipeline role only what its routes give it.
pub fn may_open(stage: Stage, topic: &str, publish: bool) -> bool {
    if stage == Stage::Probe {
        return true;
    }
    route(topic).is_some_and(|r| {
        let roles = if publish { r.publishers } else { r.subscribers };
        roles.contains(&stage)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_topic_has_one_route_and_every_route_a_publisher_and_a_subscriber() {
        for topic in [
            TRIAL_CONTROL.name,
            CAMERA_CLOUD.name,
            HAND_COMMAND.name,
            HAND_STATE.name,
            TACTILE_FRAME.name,
            TACTILE_CONTACTS.name,
            GPIS_MODEL.name,
            TRIAL_RESULT.name,
            TRIAL_FAULT.name,
        ] {
            assert_eq!(
                ROUTES.iter().filter(|r| r.topic == topic).count(),
                1,
                "{topic}"
            );
        }
        for r in ROUTES {
            assert!(
                !r.publishers.is_empty() && !r.subscribers.is_empty(),
                "{r:?}"
            );
        }
    }

    #[test]
    fn a_role_opens_only_its_own_ports() {
        assert!(may_open(Stage::Planner, HAND_COMMAND.name, true));
        assert!(!may_open(Stage::Planner, HAND_COMMAND.name, false));
        assert!(!may_open(Stage::Tactile, GPIS_MODEL.name, false));
        assert!(!may_open(Stage::Driver, "no/such/topic", true));
        assert!(may_open(Stage::Probe, "bench/anything", true));
    }
}
