//! A process's place in the pipeline: its name, instance, iceoryx2 node, metrics and the
//! readiness signal to the supervisor.

use std::cell::{OnceCell, RefCell, RefMut};
use std::path::PathBuf;
use std::rc::Rc;

use iceoryx2::node::Node;
use iceoryx2::prelude::*;
use iceoryx2_bb_posix::signal::SignalHandler;
use shared_types::{Payload, Stage, Topic};

use crate::channel::{Publisher, Subscriber};
use crate::dump_writer::DumpWriter;
use crate::env;
use crate::error::RuntimeError;
use crate::instance::Instance;
use crate::metrics::Metrics;

/// One process's node, channels factory and metrics. Dropping it writes a final metrics dump.
///
/// A process opens its ports from it, publishes with a closure that fills the payload in
/// place in shared memory, and takes validated payloads from its subscribers:
///
/// ```
/// use glance_runtime::{Instance, ProcessContext};
/// use shared_types::{Stage, topics};
///
/// # fn main() -> Result<(), glance_runtime::RuntimeError> {
/// let instance = Instance::new(&format!("doc{}-context", std::process::id()))?;
/// // A probe may open any port; a pipeline role only those of shared_types::topics::ROUTES.
/// let ctx = ProcessContext::new("doc", Stage::Probe, instance.clone())?;
/// let contacts_in = ctx.subscriber(&topics::TACTILE_CONTACTS)?;
/// let contacts_out = ctx.publisher(&topics::TACTILE_CONTACTS)?;
/// contacts_out.publish(|set| set.header.trial = 7)?;
/// let mut trials = Vec::new();
/// contacts_in.drain(|m| trials.push(m.payload.header.trial))?;
/// assert_eq!(trials, [7]);
/// drop((contacts_in, contacts_out, ctx));
/// assert!(glance_runtime::remove_instance_files(&instance)?, "nothing is left");
/// # Ok(())
/// # }
/// ```
pub struct ProcessContext {
    name: String,
    stage: Stage,
    instance: Instance,
    node: Node<ipc::Service>,
    metrics: Rc<RefCell<Metrics>>,
    metrics_dir: Option<PathBuf>,
    dumps: OnceCell<DumpWriter>,
    ready_file: Option<PathBuf>,
}

impl std::fmt::Debug for ProcessContext {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ProcessContext")
            .field("name", &self.name)
            .field("instance", &self.instance)
            .finish()
    }
}

impl ProcessContext {
    /// Sets up from the environment the supervisor gives (`GLANCE_*`); `default_name` names
    /// the process when it runs on its own. Creating the node also removes the resources of
    /// dead nodes of the instance.
    pub fn from_env(default_name: &str, stage: Stage) -> Result<Self, RuntimeError> {
        let name = std::env::var(env::PROCESS).unwrap_or_else(|_| default_name.to_owned());
        if let Some(slice) = crate::sched::apply_from_env()? {
            tracing::info!(
                process = name,
                slice_us = slice.as_micros(),
                "scheduler slice"
            );
        }
        let instance = Instance::from_env()?;
        Self::new(&name, stage, instance).map(|ctx| {
            ctx.with_paths(
                std::env::var_os(env::METRICS_DIR).map(PathBuf::from),
                std::env::var_os(env::READY_FILE).map(PathBuf::from),
            )
        })
    }

    /// A context under an explicit instance, with no metrics dump and no readiness file.
    pub fn new(name: &str, stage: Stage, instance: Instance) -> Result<Self, RuntimeError> {
        let node_name = NodeName::new(name).map_err(|e| RuntimeError::InvalidName {
            what: "node",
            name: name.to_owned(),
            why: format!("{e:?}"),
        })?;
        let config = instance.iceoryx_config();
        let node = NodeBuilder::new()
            .name(&node_name)
            .config(&config)
            .create::<ipc::Service>()
            .map_err(|e| RuntimeError::ipc("create the node", name, e))?;
        Ok(Self {
            name: name.to_owned(),
            stage,
            instance,
            node,
            metrics: Rc::new(RefCell::new(Metrics::new(name))),
            metrics_dir: None,
            dumps: OnceCell::new(),
            ready_file: None,
        })
    }

    /// Where to dump metrics and which file signals readiness.
    pub fn with_paths(mut self, metrics_dir: Option<PathBuf>, ready_file: Option<PathBuf>) -> Self {
        self.metrics_dir = metrics_dir;
        self.ready_file = ready_file;
        self
    }

    /// The node's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The instance the node lives under.
    pub fn instance(&self) -> &Instance {
        &self.instance
    }

    /// A publisher on `topic` that stamps payloads with this process's stage.
    pub fn publisher<T: Payload>(&self, topic: &Topic<T>) -> Result<Publisher<T>, RuntimeError> {
        self.routed(topic.name, true)?;
        Publisher::open(&self.node, topic, self.stage)
    }

    /// A validating subscriber on `topic` that records hop latency into this process's metrics.
    pub fn subscriber<T: Payload>(&self, topic: &Topic<T>) -> Result<Subscriber<T>, RuntimeError> {
        self.routed(topic.name, false)?;
        Subscriber::open(
            &self.node,
            topic,
            topic.qos.buffer,
            Rc::clone(&self.metrics),
        )
    }

    /// A subscriber with the topic's deepest buffer (`QoS::max_buffer`), for a process that
    /// must see every sample although it does slower work between drains (the recorder).
    pub fn deep_subscriber<T: Payload>(
        &self,
        topic: &Topic<T>,
    ) -> Result<Subscriber<T>, RuntimeError> {
        self.routed(topic.name, false)?;
        let depth = topic.qos.max_buffer.max(topic.qos.buffer);
        Subscriber::open(&self.node, topic, depth, Rc::clone(&self.metrics))
    }

    /// Refuses a port the topic graph (`shared_types::topics::ROUTES`) does not give this
    /// process's role.
    fn routed(&self, topic: &'static str, publish: bool) -> Result<(), RuntimeError> {
        if shared_types::topics::may_open(self.stage, topic, publish) {
            Ok(())
        } else {
            Err(RuntimeError::NotRouted {
                stage: self.stage,
                topic,
                port: if publish { "publish" } else { "subscribe" },
            })
        }
    }

    /// The role the process plays (stamped on what it publishes).
    pub fn stage(&self) -> Stage {
        self.stage
    }

    /// Its latency histograms and counters.
    pub fn metrics(&self) -> RefMut<'_, Metrics> {
        self.metrics.borrow_mut()
    }

    /// Tells the supervisor the process is ready (creates the readiness file, if one was given).
    pub fn notify_ready(&self) -> Result<(), RuntimeError> {
        if let Some(path) = &self.ready_file {
            std::fs::write(path, std::process::id().to_string())
                .map_err(|e| RuntimeError::io(path, e))?;
        }
        tracing::info!(process = %self.name, instance = self.instance.name(), "ready");
        Ok(())
    }

    /// Hands the metrics dump of now to the dump thread (when a metrics directory was given),
    /// which writes it without holding up the caller's loop; a write that failed since the
    /// last call is returned here, and the final dump is on disk once the context is dropped.
    pub fn dump_metrics(&self) -> Result<(), RuntimeError> {
        let Some(dir) = &self.metrics_dir else {
            return Ok(());
        };
        let dumps = match self.dumps.get() {
            Some(dumps) => dumps,
            None => {
                let writer = DumpWriter::new(dir.clone())?;
                self.dumps.get_or_init(|| writer)
            }
        };
        dumps.submit(self.metrics.borrow().encode())
    }

    /// Whether SIGINT or SIGTERM has arrived.
    pub fn termination_requested(&self) -> bool {
        termination_requested()
    }
}

/// Set once SIGINT or SIGTERM has been seen: iceoryx2's own check consumes the signal, so
/// every part of a process asks this latch instead.
static STOPPING: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Whether SIGINT or SIGTERM has arrived, now or before (for long loops in libraries, which
/// take it as their stop check, and for the event loop).
pub fn termination_requested() -> bool {
    use std::sync::atomic::Ordering;
    if SignalHandler::termination_requested() {
        STOPPING.store(true, Ordering::Relaxed);
    }
    STOPPING.load(Ordering::Relaxed)
}

impl Drop for ProcessContext {
    fn drop(&mut self) {
        let finished = self
            .dump_metrics()
            .and_then(|()| self.dumps.take().map_or(Ok(()), |mut w| w.finish()));
        if let Err(e) = finished {
            tracing::warn!(process = %self.name, "final metrics dump failed: {e}");
        }
    }
}
