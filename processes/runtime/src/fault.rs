//! Reporting a trial that cannot go on: the reason goes to the supervisor on `trial/fault`
//! (which fails the trial with it, on the terminal and in the results) and to the log.

use shared_types::TrialFault;

use crate::channel::Publisher;
use crate::error::RuntimeError;

impl Publisher<TrialFault> {
    /// Publishes `message` as the reason trial `trial` cannot go on, from this stage.
    pub fn report(&self, trial: u32, message: &str) -> Result<(), RuntimeError> {
        tracing::error!(trial, "the trial cannot go on: {message}");
        let stage = self.stage.as_u32();
        self.publish(|f| {
            f.header.trial = trial;
            f.stage = stage;
            f.set_message(message);
        })
    }
}
