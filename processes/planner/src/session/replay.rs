//! A restarted planner's trial: its journal opened, and every attempt and hold test it holds
//! applied again.

use std::path::Path;

use tracing::{info, warn};

use super::state::Trial;
use crate::journal::{self, Entry, Journal};
use crate::records::Outbox;

/// The trial's journal in `dir` and what it already holds (empty for a new trial).
pub(crate) fn open_journal(dir: Option<&Path>, trial: u32) -> (Option<Journal>, Vec<Entry>) {
    let Some(dir) = dir else {
        return (None, Vec::new());
    };
    match journal::open(dir, trial) {
        Ok((journal, entries)) => {
            if !entries.is_empty() {
                info!(
                    trial,
                    entries = entries.len(),
                    "resuming from {}",
                    journal.path().display()
                );
            }
            (Some(journal), entries)
        }
        Err(e) => {
            warn!(trial, "no journal, so no resume after a restart: {e}");
            (None, Vec::new())
        }
    }
}

/// The centre the trial's search was first built with, when the journal holds it.
pub(crate) fn journaled_centre(t: &Trial) -> Option<[f64; 3]> {
    t.replay.iter().find_map(|e| match e {
        Entry::Plan { centre } => Some(*centre),
        _ => None,
    })
}

/// Applies a restarted trial's journal: every attempt is told to the search again (in order)
/// and every hold test restored; the records go out again.
pub(crate) fn replay(t: &mut Trial, out: &mut Outbox) {
    let (trial, method) = (t.number(), t.method);
    if t.planner.is_none() {
        return;
    }
    for entry in std::mem::take(&mut t.replay) {
        if let Some(mut r) = entry.to_attempt(trial, method) {
            if let Some(planner) = t.planner.as_mut() {
                if r.answered {
                    planner.tell(&r.query, r.evaluation);
                }
                r.progress = planner.progress();
            }
            t.remember(&r);
            t.next_attempt = t.next_attempt.max(r.attempt + 1);
            out.attempts.push(r);
        } else if let Some(h) = entry.to_hold(trial, method) {
            t.next_attempt = t.next_attempt.max(h.attempt + 1);
            t.holds.push(h);
            out.holds.push(h);
        }
    }
}
