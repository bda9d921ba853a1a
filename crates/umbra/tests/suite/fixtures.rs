//! Scenario fixtures shared by the integration tests.

use umbra::Scenario;
use umbra::mission::MissionRecord;
use umbra::model::dynamics::UavState;
use umbra::scenario::{Node, PlannerKind, Uav};

/// `s` flown by its own planner kind with `seed` (and its `[execution]`).
pub fn fly_seeded(s: &Scenario, seed: u64) -> MissionRecord {
    fly_kind(s, s.planner.kind, seed)
}

/// `s` flown by planner `kind` with `seed` (and its `[execution]`).
pub fn fly_kind(s: &Scenario, kind: PlannerKind, seed: u64) -> MissionRecord {
    let mut s = s.clone();
    s.mission.seed = seed;
    let mut p = umbra::plan::build_as(kind, &s).expect("valid scenario");
    umbra::mission::fly(&s, p.as_mut()).expect("the mission flies")
}

/// A shipped paper case, optionally shortened (fewer intervals, fewer samples) for speed.
pub fn case(text: &str, intervals: usize, samples: usize) -> Scenario {
    let mut s = Scenario::from_toml_str(text).expect("shipped scenario parses");
    s.mission.intervals = intervals;
    s.planner.tree.samples = samples;
    s
}

/// A random but valid scenario from a few numbers (used by the property tests).
pub struct Random {
    pub uavs: usize,
    pub nodes: usize,
    pub slots: usize,
    pub intervals: usize,
    pub samples: usize,
    pub paths: usize,
    pub combinations: usize,
    pub layout: Vec<f64>,
}

impl Random {
    pub fn build(&self) -> Scenario {
        let mut s = case(umbra::scenarios::CASE1, self.intervals, self.samples);
        s.mission.slots = self.slots;
        s.planner.tree.paths = self.paths;
        s.planner.tree.combinations = self.combinations;
        let v = |k: usize| self.layout[k % self.layout.len()];
        s.uavs = (0..self.uavs)
            .map(|i| Uav {
                name: format!("uav{}", i + 1),
                // 60 m apart along x, so starts respect d_safe = 20 m.
                start: UavState {
                    position_m: [
                        i as f64 * 60.0 - 300.0 + 20.0 * v(i),
                        400.0 * v(i + 1) - 200.0,
                        200.0 + 400.0 * v(i + 2),
                    ],
                    heading_rad: 6.0 * v(i + 3) - 3.0,
                },
                speed_mps: 10.0 + 30.0 * v(i + 4),
                turn_rate_rps: 0.2 + v(i + 5),
                climb_rate_mps: 2.0 + 15.0 * v(i + 6),
                mean_distance_min_m: 100.0 + 400.0 * v(i + 7),
            })
            .collect();
        // uav starts are ≥ 40 m apart in x only if the jitter (≤ 20 m) does not close the gap.
        s.nodes = (0..self.nodes)
            .map(|j| Node {
                name: format!("node{}", j + 1),
                position_m: [1200.0 * v(j + 8) - 600.0, 1200.0 * v(j + 9) - 600.0, 0.0],
                track: None,
            })
            .collect();
        s.validate().expect("generated scenario is valid");
        s
    }
}
