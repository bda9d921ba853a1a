//! Workloads for the divan benches and `umbra bench` (feature `bench`).
//!
//! Each function prepares or runs one measured piece of planning on the shipped scenarios,
//! so the benches and the command measure the same thing. The **floor** is the cost of the
//! nearest-neighbour work alone with a good general index: kiddo's k-d tree answering the
//! same R queries, and taking the same inserts, as Algorithm 1's tree growth does.
//! [`suite`] is what `umbra bench` measures with them.

pub mod scale;
pub mod suite;

use crate::model::dynamics::{Kinematics, UavState};
use crate::model::{Model, Point};
use crate::plan::tree::{Cylinder, Tree, grow_paper};
use crate::plan::{IntervalPlan, IntervalProblem, NearestIndex};
use crate::rng::{Purpose, Streams};
use crate::scenario::{PlannerKind, Scenario};
use kiddo::{MutableKdTree, SquaredEuclidean};
use std::collections::HashSet;

/// The shipped paper case `n` (1..=6), with the planner's defaults.
pub fn case(n: usize) -> Scenario {
    let (_, text) = crate::scenarios::PAPER_CASES[n.clamp(1, 6) - 1];
    Scenario::from_toml_str(text).unwrap_or_else(|e| unreachable!("shipped case {n}: {e}"))
}

/// Grows Algorithm 1's tree for UAV 0 of `s` from its start (seed 1, interval 0).
pub fn paper_tree(s: &Scenario, samples: usize) -> Tree {
    let m = Model::new(s);
    let mut rng = Streams::new(1).rng(Purpose::Tree, 0, 0);
    grow_paper(&m.kinematics[0], s.uavs[0].start, &m.nodes, samples, m.slots, &mut rng)
}

/// The UAV of Case 5 whose tree the OMPL peer benchmark (`benches/peers/`) grows: uav3,
/// V = 20 m/s, U = 1 rad/s, W = 10 m/s, from (0, 250, 400) heading π/2, τ = 1 s, L = 15.
pub const PEER_UAV: usize = 2;

/// The problem [`tree_of_size`] grows a tree for: the root, the per-slot increments, the
/// depth limit L and the sampling region.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TreeProblem {
    /// The root state.
    pub root: UavState,
    /// V·τ, W·τ, U·τ and the altitude band.
    pub kinematics: Kinematics,
    /// τ, s.
    pub slot_s: f64,
    /// L: vertices this many slots deep are leaves.
    pub slots: usize,
    /// Where samples are drawn.
    pub region: Cylinder,
}

impl TreeProblem {
    /// The problem of UAV `uav` of `s` at its start; `None` when `s` has no such UAV.
    pub fn of(s: &Scenario, uav: usize) -> Option<Self> {
        let m = Model::new(s);
        let kinematics = *m.kinematics.get(uav)?;
        let root = s.uavs[uav].start;
        Some(Self {
            root,
            kinematics,
            slot_s: s.mission.slot_s,
            slots: m.slots,
            region: Cylinder::around(&root, &kinematics, m.slots),
        })
    }
}

/// Grows Algorithm 1's tree for UAV `uav` of `s` from its start (seed 1, interval 0) until it
/// has `vertices` vertices, root included; `None` when `s` has no such UAV.
///
/// Without obstacles every sample of [`grow_paper`] grows exactly one vertex (the root stays
/// in the index, so a nearest vertex always exists, and leaves are never in it), so this is
/// `grow_paper` with R = `vertices` − 1 samples: R samples make R + 1 vertices. With
/// obstacles a sample may grow nothing, and the tree may be smaller.
pub fn tree_of_size(s: &Scenario, uav: usize, vertices: usize) -> Option<Tree> {
    let m = Model::new(s);
    let kin = m.kinematics.get(uav)?;
    let mut rng = Streams::new(1).rng(Purpose::Tree, 0, uav);
    Some(grow_paper(kin, s.uavs[uav].start, &m.nodes, vertices.saturating_sub(1), m.slots, &mut rng))
}

/// The nearest-neighbour work of [`paper_tree`]: per sample, the query point and the point
/// then inserted (none for leaves and for exact twins, which the tree does not index).
#[derive(Clone, Debug)]
pub struct Replay {
    steps: Vec<(Point, Option<Point>)>,
    root: Point,
}

impl Replay {
    /// Records the replay of [`paper_tree`]`(s, samples)`.
    pub fn record(s: &Scenario, samples: usize) -> Self {
        let m = Model::new(s);
        let tree = paper_tree(s, samples);
        let region = Cylinder::around(&s.uavs[0].start, &m.kinematics[0], m.slots);
        let mut rng = Streams::new(1).rng(Purpose::Tree, 0, 0);
        let root = s.uavs[0].start.position_m;
        let mut seen: HashSet<[u64; 3]> = HashSet::from([root.map(f64::to_bits)]);
        let steps = (1..tree.len() as u32)
            .map(|v| {
                let q = region.sample(&mut rng);
                let p = tree.state(v).position_m;
                let indexed = tree.depth(v) < m.slots as u32 && seen.insert(p.map(f64::to_bits));
                (q, indexed.then_some(p))
            })
            .collect();
        Self { steps, root }
    }

    /// Queries.
    pub fn queries(&self) -> usize {
        self.steps.len()
    }

    /// Inserts (distinct indexed vertices).
    pub fn inserts(&self) -> usize {
        self.steps.iter().filter(|s| s.1.is_some()).count()
    }

    /// Runs the replay on kiddo's mutable k-d tree alone (the floor); returns a checksum of
    /// the answers and the inserts kiddo refused.
    pub fn run_kiddo(&self) -> (u64, usize) {
        let mut t: MutableKdTree<f64, 3> = MutableKdTree::default();
        let mut refused = usize::from(t.add(&self.root, 0).is_err());
        let mut sum = 0u64;
        for (k, (q, insert)) in self.steps.iter().enumerate() {
            let nn = t.query(q).nearest_one::<SquaredEuclidean<f64>>().execute();
            sum = sum.wrapping_add(nn.item as u64);
            if let Some(p) = insert
                && t.add(p, (k + 1) as u32).is_err()
            {
                refused += 1;
            }
        }
        (sum, refused)
    }

    /// Runs the replay on Umbra's [`NearestIndex`] (kiddo plus its overflow list).
    pub fn run_index(&self) -> u64 {
        let mut idx = NearestIndex::new();
        idx.insert(0, self.root);
        let mut sum = 0u64;
        for (k, (q, insert)) in self.steps.iter().enumerate() {
            sum = sum.wrapping_add(idx.nearest(q).map_or(0, |(id, _)| id as u64));
            if let Some(p) = insert {
                idx.insert((k + 1) as u32, *p);
            }
        }
        sum
    }
}

/// `umbra generate --uavs n`'s scenario: Case 5 with the first `n` UAVs of the roster.
pub fn team(n: usize) -> Scenario {
    crate::experiment::generate::variant(&case(5), Some(n), None)
        .unwrap_or_else(|e| unreachable!("the roster's {n} UAVs: {e}"))
}

/// `umbra generate --uavs n --nodes m`'s scenario.
pub fn team_of(n: usize, m: usize) -> Scenario {
    crate::experiment::generate::variant(&case(5), Some(n), Some(m))
        .unwrap_or_else(|e| unreachable!("the roster's {n} UAVs and {m} nodes: {e}"))
}

/// What `umbra check` computes for `s`.
pub fn check(s: &Scenario) -> crate::analysis::Diagnosis {
    crate::analysis::diagnose(s)
}

/// The formation search of `umbra check` (and of `rrt`'s ingress), on `s`.
pub fn placement_search(s: &Scenario) -> Option<crate::plan::formation::Formation> {
    crate::plan::formation::search(
        s,
        s.eavesdropping.max_threshold_db(),
        &crate::plan::formation::FormationSearch::default(),
    )
}

/// Plans the first interval of `s` from its start with planner `kind` (seed 1); an error for a
/// scenario the planner refuses.
pub fn first_interval(s: &Scenario, kind: PlannerKind) -> Result<IntervalPlan, crate::mission::MissionError> {
    use crate::mission::MissionError;
    let start = s.start_states();
    let mut planner = crate::plan::build_as(kind, s)?;
    let problem = IntervalProblem::new(s, &start, 0).map_err(|error| MissionError::Problem { interval: 0, error })?;
    planner.plan(&problem, &Streams::new(1)).map_err(|error| MissionError::Plan {
        planner: kind.name().to_string(),
        interval: 0,
        error,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_replay_is_the_tree_growth_nearest_neighbour_work() {
        let s = case(5);
        let tree = paper_tree(&s, 2000);
        let r = Replay::record(&s, 2000);
        assert_eq!(r.queries(), 2000);
        // Each sample's nearest vertex is the parent of the vertex it grew.
        let parents: u64 = (1..tree.len() as u32).map(|v| tree.parent(v).unwrap_or(0) as u64).sum();
        assert_eq!(r.run_index(), parents);
        let (_, refused) = r.run_kiddo();
        assert!(refused < r.inserts(), "kiddo took most inserts");
    }

    #[test]
    fn trees_of_a_size_have_that_many_vertices() {
        let s = case(5);
        for n in [1, 2, 500, 5000] {
            assert_eq!(tree_of_size(&s, PEER_UAV, n).map(|t| t.len()), Some(n.max(1)));
        }
        // R samples grow R + 1 vertices.
        assert_eq!(paper_tree(&s, 5000).len(), 5001);
        assert!(tree_of_size(&s, 3, 10).is_none());
        let p = TreeProblem::of(&s, PEER_UAV).unwrap();
        assert_eq!((p.kinematics.step_m, p.kinematics.climb_m, p.kinematics.turn_rad), (20.0, 10.0, 1.0));
        assert_eq!((p.region.radius_m, p.region.z_lo_m, p.region.z_hi_m, p.slots), (300.0, 250.0, 550.0, 15));
    }
}
