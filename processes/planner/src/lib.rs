//! Grasp quality and grasp search for Glance: friction-cone wrenches, the Ferrari-Canny
//! epsilon (qhull), the probability of force closure under explicit noise, a GP surrogate with
//! Expected Improvement behind an ask/tell optimiser, random pinches from the camera cloud (the
//! baselines and BO's pre-exploration), priors from pre-exploration grasps, and the target y = lambda * PFC - sum f_IS^2.

#![warn(missing_docs)]

pub mod attempt;
pub mod carry;
pub mod cloud;
pub mod config;
pub mod domain;
pub mod ei;
pub mod journal;
pub mod load;
pub mod pfc;
pub mod pinch;
/// The 12-D query layout, owned by the kinematics that turns a query into a hand command.
pub use glance_kinematics::query;
pub mod prior;
pub mod quality;
pub mod reach;
pub mod records;
pub mod search;
pub mod session;
pub mod surface;
pub mod surrogate;
pub mod target;
pub mod timeouts;
pub mod touch;
pub mod trial;
pub mod wrench;

pub use cloud::{CloudSurface, NoCameraPoints};
pub use config::PlannerConfig;
pub use domain::{Domain, DomainError};
pub use ei::{expected_improvement, log_expected_improvement};
pub use load::{LoadConfig, load_margin};
pub use pfc::{ComEstimate, NoiseModel, PfcConfig, nominal_epsilon, probability_of_force_closure};
pub use pinch::{PinchSampler, Spread};
pub use prior::{Evaluation, Prior, PriorConfig, pre_explore};
pub use quality::ferrari_canny;
pub use reach::{Reach, ReachConfig, Restrict};
pub use search::{BayesOpt, BoConfig, GaussianSearch, Optimizer};
pub use surface::{Sphere, Surface};
pub use surrogate::{Hyper, Surrogate};
pub use target::{ImplicitMean, target};
pub use wrench::{ConeModel, Contact, grasp_wrenches};
