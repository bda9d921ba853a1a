//! Umbra plans trajectories for a team of UAVs that eavesdrop, covertly and
//! collaboratively, on ground radio transmitters.
//!
//! It implements the model and Algorithm 1 of Huang, Savkin & Ni, "Navigation of a UAV
//! Team for Collaborative Eavesdropping on Multiple Ground Transmitters", IEEE
//! Transactions on Vehicular Technology 70(10), 2021. Equations in the code name their
//! number in the paper, e.g. `// (10)`.
//!
//! # Where things are
//!
//! The modules form layers: each uses only the layers below it, and no two modules use each
//! other (`tools/layers.py` checks this in CI). From the bottom up:
//!
//! 1. [`rng`]: the seeded ChaCha8 streams of a run; [`scenarios`]: the paper's six cases as
//!    text.
//! 2. [`model`]: the flight model (13), channel (3), disguise (7)/(9), constraints (10)–(12),
//!    obstacles, outage, the loiter circle ([`model::loiter`]) and the local frame on the
//!    Earth ([`model::geodetic`]: ENU at the scenario's `[origin]`, WGS84).
//! 3. [`scenario`]: the validated problem, [`Scenario`] (fleet, nodes, channel, limits,
//!    planner settings), parsed from TOML.
//! 4. [`plan`]: the [`Planner`] trait and the planners, one file each, and the target
//!    formation of certified loiter circles ([`plan::formation`]).
//! 5. `planners`: the table of built-in planners, one line each, from which
//!    [`scenario::PlannerKind`] and [`plan::build`] are generated.
//! 6. [`analysis`]: proofs, before flying, that no plan can meet (10)–(12); [`team`]: what the
//!    agents of a team exchange and hash.
//! 7. [`execution`]: how plans are flown: (13) exactly, or the continuous model (1) with a
//!    tracking controller, wind, gusts and noise.
//! 8. [`mission`]: [`mission::fly`], the receding-horizon loop that plans and flies K
//!    intervals; [`mission::fly_with`] flies them with any [`execution::Execution`].
//! 9. [`evaluate()`]: every metric, recomputed from what was flown;
//!    [`evaluate::continuous`]: the same checks between slots, on the fine-step track;
//!    [`evaluate::series`]: the per-step figures of plots and reports.
//! 10. [`experiment`]: many runs of several planners, seeds, statistics, sweeps.
//! 11. [`format`](mod@format): the bytes of every file a run or an experiment writes, the
//!     trajectory.csv reader, and the exports that field tools read ([`format::export`]:
//!     QGroundControl plans, MAVLink waypoint files, KML, GeoJSON).
//! 12. `bench` (feature `bench`): the workloads of the benchmarks and `umbra bench`.
//!
//! The library does no file or terminal I/O; the `umbra` binary does. Every random draw
//! comes from a ChaCha8 stream derived from the run's seed ([`rng::Streams`]), so the same
//! scenario and seed give the same trajectory whatever the thread count.
//!
//! ```
//! use umbra::{Scenario, evaluate, mission, plan};
//!
//! let mut scenario = Scenario::from_toml_str(umbra::scenarios::CASE1).unwrap();
//! scenario.mission.intervals = 2; // keep the example quick
//! scenario.planner.tree.samples = 500;
//! let mut planner = plan::build(&scenario).unwrap();
//! let record = mission::fly(&scenario, planner.as_mut()).unwrap();
//! let eval = evaluate(&scenario, &record.trajectory).unwrap();
//! assert_eq!(eval.steps, 30);
//! assert_eq!(eval.dynamics.violations, 0);
//! ```

#![deny(missing_docs)]

#[macro_use]
mod planners;

pub mod analysis;
#[cfg(feature = "bench")]
pub mod bench;
pub mod evaluate;
pub mod execution;
pub mod experiment;
pub mod format;
pub mod mission;
pub mod model;
pub mod plan;
pub mod rng;
pub mod scenario;
pub mod scenarios;
pub mod team;

pub use evaluate::{Evaluation, evaluate};
pub use plan::{IntervalPlan, IntervalProblem, PlanError, PlanStatus, Planner};
pub use scenario::{Scenario, ScenarioError};
