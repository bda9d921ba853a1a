//! The built-in planners, listed once.
//!
//! Each line names a planner: its [`PlannerKind`](crate::scenario::PlannerKind) variant, the
//! name used in files and on the command line, the type that implements it (with a
//! `new(&Scenario)` constructor), and a one-line summary for help texts. The enum, its name
//! table and [`crate::plan::build`] are all generated from this list, so adding a built-in
//! planner costs its own file in `plan/` and one line here.

/// Calls `$m! { … }` with the list of built-in planners.
macro_rules! with_planners {
    ($m:ident) => {
        $m! {
            Rrt, "rrt", crate::plan::Rrt,
                "Algorithm 1 made recursively feasible: certified loiter terminal set, exact combination search (the default)";
            RrtPaper, "rrt-paper", crate::plan::RrtPaper,
                "Algorithm 1 exactly as published: per-UAV kinodynamic RRTs, beta paths, gamma random combinations";
            Random, "random", crate::plan::RandomFlight,
                "the paper's first benchmark: every UAV draws one of the allowed controls of (13) uniformly each slot";
            Complete, "complete", crate::plan::Complete,
                "the paper's second benchmark: exact branch-and-bound over every control sequence, within a node budget";
            CompleteCertified, "complete-certified", crate::plan::CompleteCertified,
                "complete's exact search constrained to end on rrt's certified loiter circles, loitering as its incumbent";
            RandomWalk, "random-walk", crate::plan::RandomWalk,
                "random flight after the paper's reference 17: every UAV draws its heading uniformly in [0, 2π) each slot, unbound by U";
        }
    };
}
