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

/// Where POSIX shared memory lives on Linux, and so iceoryx2's segments.
const SHM_DIR: &str = "/dev/shm";

/// Removes everything an ended instance leaves behind: the resources of its dead nodes and
/// iceoryx2's per-prefix node counter (its `global_mgmt` segment, which iceoryx2 keeps after
/// the last node and creates world-writable). Refused, removing nothing more than dead
/// nodes' resources, while a node of the instance is alive. Returns whether it was clean.
pub fn remove_instance_files(instance: &Instance) -> Result<bool, RuntimeError> {
    let cleanup = remove_stale_resources(instance)?;
    if !cleanup.alive.is_empty() || cleanup.failed > 0 {
        return Ok(false);
    }
    let config = instance.iceoryx_config();
    // SAFETY: iceoryx2 asks that no process use the prefix while its segment goes; no node
    // of the instance is alive, and a starting pipeline takes the instance lock first.
    unsafe { iceoryx2::testing::remove_global_mgmt_segment::<ipc::Service>(&config) }
        .map_err(|e| RuntimeError::ipc("remove the node counter of", instance.name(), e))?;
    Ok(true)
}

/// Makes the instance's node counter owner-only (iceoryx2 creates it for every user); call
/// after the instance's first node exists.
pub fn restrict_instance_files(instance: &Instance) -> Result<(), RuntimeError> {
    use std::os::unix::fs::PermissionsExt;
    let prefix = format!("glance_{}_", instance.name());
    let shm = std::path::Path::new(SHM_DIR);
    let Ok(entries) = std::fs::read_dir(shm) else {
        return Ok(());
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if name.starts_with(&prefix) && name.ends_with(".global_mgmt") {
            let path = entry.path();
            std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o600))
                .map_err(|e| RuntimeError::io(&path, e))?;
        }
    }
    Ok(())
}

/// Every file of `instance` in shared memory and in iceoryx2's folder (what a clean end must
/// leave none of).
pub fn files_of(instance: &Instance) -> Vec<std::path::PathBuf> {
    let prefix = format!("glance_{}_", instance.name());
    let config = instance.iceoryx_config();
    let root = std::path::PathBuf::from(config.global.root_path().to_string());
    let mut found = Vec::new();
    let mut dirs = vec![std::path::PathBuf::from(SHM_DIR), root];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).into_iter().flatten().flatten() {
            let path = entry.path();
            if entry.file_type().is_ok_and(|t| t.is_dir()) {
                dirs.push(path);
            } else if entry.file_name().to_string_lossy().starts_with(&prefix) {
                found.push(path);
            }
        }
    }
    found.sort();
    found
}
