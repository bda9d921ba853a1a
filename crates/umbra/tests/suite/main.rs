//! Integration tests of the umbra library, in one binary.
//!
//! - `docs`: the README's key table and schema defaults against the declarations.
//! - `evaluator`: hand-computed metrics of hand-made trajectories.
//! - `fuzz`: arbitrary and mutated scenario files and trajectory.csv files never panic.
//! - `flight`: the continuous model (1), its bounds, determinism, tracking, and the
//!   between-slot checks.
//! - `geometry`: the obstacle geometry against an exact integer reference, in every listing of a
//!   footprint; a UAV riding a no-fly zone's edge.
//! - `missions`: whole missions on the shipped cases, checked through the evaluator.
//! - `outputs`: every number written is finite or a documented null, at the edges of validity.
//! - `planners`: every planner on a shared fixture, with a minimum success rate each.
//! - `properties`: invariants over random scenarios (proptest).
//! - `regressions`: the library's conventions, one test per defect they guard against.
//! - `validation`: mismatched and malformed inputs to the public API are typed errors, never
//!   panics (proptest).
//! - `world`: moving nodes, obstacles and the outage criterion, by hand and end to end.

mod docs;
mod evaluator;
mod fixtures;
mod flight;
mod fuzz;
mod geometry;
mod missions;
mod outputs;
mod planners;
mod properties;
mod regressions;
mod validation;
mod world;
