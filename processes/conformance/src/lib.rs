//! `glance driver-check`: runs one driver executable alone against a scripted pipeline (the
//! supervisor's trial control, the planner's commands, the tactile extraction's contacts) and
//! checks that it keeps the driver contract of docs/driver.md, one named check at a time.

#![warn(missing_docs)]

pub mod counterpart;
pub mod script;
pub mod verdict;

pub use script::{CheckError, CheckSettings, DriverUnderTest, check_driver};
pub use verdict::{Report, Verdict};
