//! `glance check`: every process of a pipeline loads and checks its own settings
//! (`--check-config`), and the driver resolves and loads the trials' objects, before anything
//! starts, so a misspelt object or a bad settings file is found in seconds, by the process
//! that would have failed on it.

use std::process::{Command, Stdio};

use glance_runtime::env;

use crate::config::Pipeline;

/// What one process said of its settings.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Verdict {
    /// The settings (and objects) are usable; the process's own words.
    Ok(String),
    /// They are not; the process's message.
    Refused(String),
    /// The program does not take `--check-config` (not a Glance process): not checked.
    Unchecked,
}

/// The verdict of one process.
#[derive(Debug, Clone)]
pub struct ProcessCheck {
    /// The process.
    pub name: String,
    /// What it said.
    pub verdict: Verdict,
}

/// Runs every process of `pipeline` with `--check-config` (its own args, env and folder as
/// in a run), `objects` (the trials' objects) in `GLANCE_CHECK_OBJECTS`.
pub fn check_processes(pipeline: &Pipeline, objects: &[String]) -> Vec<ProcessCheck> {
    let objects = objects.join(",");
    pipeline
        .processes
        .iter()
        .map(|spec| {
            let output = Command::new(&spec.exec)
                .args(&spec.args)
                .arg("--check-config")
                .envs(&spec.env)
                .env(env::CHECK_OBJECTS, &objects)
                // The message, not where in the program it was raised.
                .env("RUST_LIB_BACKTRACE", "0")
                .current_dir(&pipeline.base)
                .stdin(Stdio::null())
                .output();
            let verdict = match output {
                Err(e) => Verdict::Refused(format!("cannot run {}: {e}", spec.exec.display())),
                Ok(out) => {
                    let stdout = String::from_utf8_lossy(&out.stdout).trim().to_owned();
                    let stderr = String::from_utf8_lossy(&out.stderr).trim().to_owned();
                    if out.status.success() {
                        Verdict::Ok(stdout)
                    } else if stderr.contains("unexpected argument '--check-config'") {
                        Verdict::Unchecked
                    } else {
                        let said = if stderr.is_empty() { stdout } else { stderr };
                        Verdict::Refused(first_paragraph(&said))
                    }
                }
            };
            ProcessCheck {
                name: spec.name.clone(),
                verdict,
            }
        })
        .collect()
}

/// The error of a process's output: its first paragraph, without anyhow's "Error: ".
fn first_paragraph(text: &str) -> String {
    let first = text.split("\n\n").next().unwrap_or_default().trim();
    first.strip_prefix("Error: ").unwrap_or(first).to_owned()
}
