//! Removal of shared memory and node records left behind by processes that died (SIGKILL,
//! crash) without releasing them.

use iceoryx2::node::{NodeState, NodeView};
use iceoryx2::prelude::*;

use crate::error::RuntimeError;
use crate::instance::Instance;

/// What a cleanup pass found.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct StaleCleanup {
    /// Nodes of the instance that are alive, as "name (pid N)".
    pub alive: Vec<String>,
    /// Dead nodes whose resources were removed.
    pub removed: usize,
    /// Dead nodes that could not be removed (in use by another cleaner, or no permission).
    pub failed: usize,
}

/// "name (pid N)" of a node, for messages that must say who holds an instance.
fn describe(view: &impl NodeView) -> String {
    let name = view
        .details()
        .as_ref()
        .map(|d| d.name().to_string())
        .unwrap_or_else(|| "unnamed node".to_owned());
    match view.id().pid::<ipc::Service>() {
        Ok(pid) => format!("{name} (pid {})", pid.value()),
        Err(_) => name,
    }
}

/// Removes the resources of every dead node of `instance`.
pub fn remove_stale_resources(instance: &Instance) -> Result<StaleCleanup, RuntimeError> {
    let config = instance.iceoryx_config();
    let mut dead = Vec::new();
    let mut summary = StaleCleanup::default();
    Node::<ipc::Service>::list(&config, |state| {
        match state {
            NodeState::Alive(view) => summary.alive.push(describe(&view)),
            NodeState::Dead(view) => dead.push(view),
            NodeState::Inaccessible(_) | NodeState::Undefined(_) => summary.failed += 1,
        }
        CallbackProgression::Continue
    })
    .map_err(|e| RuntimeError::ipc("list the nodes of", instance.name(), e))?;
    for view in dead {
        let name = view
            .details()
            .as_ref()
            .map(|d| d.name().to_string())
            .unwrap_or_default();
        match view.try_remove_stale_resources() {
            Ok(()) => {
                tracing::info!(instance = instance.name(), node = %name, "removed stale resources of a dead node");
                summary.removed += 1;
            }
            Err(e) => {
                tracing::warn!(instance = instance.name(), node = %name, "could not remove stale resources: {e:?}");
                summary.failed += 1;
            }
        }
    }
    Ok(summary)
}

/// Counts the nodes of `instance` by state: (alive, dead).
pub fn count_nodes(instance: &Instance) -> Result<(usize, usize), RuntimeError> {
    let config = instance.iceoryx_config();
    let (mut alive, mut dead) = (0, 0);
    Node::<ipc::Service>::list(&config, |state| {
        match state {
            NodeState::Alive(_) => alive += 1,
            NodeState::Dead(_) => dead += 1,
            _ => {}
        }
        CallbackProgression::Continue
    })
    .map_err(|e| RuntimeError::ipc("list the nodes of", instance.name(), e))?;
    Ok((alive, dead))
}
