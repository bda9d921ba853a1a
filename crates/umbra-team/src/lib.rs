//! Umbra's team side: what runs beside the planner to fly real (or simulated) vehicles.
//!
//! - [`vehicle`]: [`MavlinkVehicles`], an [`umbra::execution::Execution`] that flies each
//!   interval's plan on vehicles behind MAVLink, as PX4's offboard mode and ArduPilot's
//!   guided mode take it: every fine step a `SET_POSITION_TARGET_GLOBAL_INT` with velocity
//!   feed-forward per UAV, and `GLOBAL_POSITION_INT`, `ATTITUDE` and `HEARTBEAT` read back.
//!   The next interval is planned from the state read back, as the paper's MATLAB–CoppeliaSim
//!   loop does (Fig. 4).
//! - [`link`]: the MAVLink connections (UDP) and the messages of that interface.
//!
//! docs/field.md has the message table, the lockstep convention that lets a simulator run
//! faster than real time, and the commands for PX4 and ArduPilot SITL.

#![deny(missing_docs)]

pub mod link;
pub mod vehicle;

pub use vehicle::{MavlinkConfig, MavlinkVehicles, Pace, VehicleError};
