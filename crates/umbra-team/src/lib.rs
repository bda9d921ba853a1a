//! Umbra's team side: what runs beside the planner to fly real (or simulated) vehicles.
//!
//! - [`vehicle`]: [`MavlinkVehicles`], an [`umbra::execution::Execution`] that flies each
//!   interval's plan on vehicles behind MAVLink, as PX4's offboard mode and ArduPilot's
//!   guided mode take it: every fine step a `SET_POSITION_TARGET_GLOBAL_INT` with velocity
//!   feed-forward per UAV, and `GLOBAL_POSITION_INT`, `ATTITUDE` and `HEARTBEAT` read back.
//!   The next interval is planned from the state read back, as the paper's MATLAB–CoppeliaSim
//!   loop does (Fig. 4).
//! - [`link`]: the MAVLink connections (UDP) and the messages of that interface.
//! - The team, one process per UAV (docs/team.md): [`agent`] (one UAV's onboard loop),
//!   [`protocol`] (its MAVLink 2 messages and the strict datagram check), [`signing`] (MAVLink 2
//!   message signing with the mission's key), [`teamfile`] (where everyone listens), [`faults`]
//!   (seeded loss, delay and jitter), [`setup`] (how the launcher configures its agents),
//!   [`launcher`] (starts the agents, injects faults, merges their logs into a run's outputs),
//!   [`counts`] (the message counters agents log and the merge adds up);
//!   every failure is a [`TeamError`].
//!
//! docs/field.md has the message table, the lockstep convention that lets a simulator run
//! faster than real time, and the commands for PX4 and ArduPilot SITL.

#![deny(missing_docs)]

pub mod agent;
pub mod counts;
pub mod error;
pub mod faults;
pub mod launcher;
pub mod link;
pub mod merge;
pub mod onboard;
pub mod protocol;
pub mod setup;
pub mod signing;
pub mod teamfile;
pub mod vehicle;

pub use error::TeamError;
pub use vehicle::{MavlinkConfig, MavlinkVehicles, Pace, VehicleError};
