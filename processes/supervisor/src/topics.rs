//! The topic graph of a pipeline (`shared_types::topics::ROUTES`) as `run.json` records it and
//! `glance check` prints it.

use serde::{Deserialize, Serialize};
use shared_types::topics::ROUTES;

use crate::text_table::{Align, TextTable};

/// One topic: who publishes it, who subscribes it (by role), and when.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct TopicLine {
    /// The topic's name.
    pub topic: String,
    /// Its payload's type.
    pub payload: String,
    /// The roles that publish it.
    pub publishers: Vec<String>,
    /// The roles that subscribe it.
    pub subscribers: Vec<String>,
    /// When it is published.
    pub when: String,
}

/// Every topic of the graph.
pub fn graph() -> Vec<TopicLine> {
    let labels =
        |roles: &[shared_types::Stage]| roles.iter().map(|r| r.label().to_owned()).collect();
    ROUTES
        .iter()
        .map(|r| TopicLine {
            topic: r.topic.to_owned(),
            payload: r.payload.to_owned(),
            publishers: labels(r.publishers),
            subscribers: labels(r.subscribers),
            when: r.when.to_owned(),
        })
        .collect()
}

/// The graph as a table.
pub fn table(lines: &[TopicLine]) -> TextTable {
    let mut t = TextTable::new(&[
        ("topic", Align::Left),
        ("payload", Align::Left),
        ("published by", Align::Left),
        ("subscribed by", Align::Left),
        ("when", Align::Left),
    ]);
    for l in lines {
        t.row(vec![
            l.topic.clone(),
            l.payload.clone(),
            l.publishers.join(", "),
            l.subscribers.join(", "),
            l.when.clone(),
        ]);
    }
    t
}
