//! `rrt-paper`: Algorithm 1 of Huang, Savkin & Ni (IEEE TVT 70(10), 2021), as published.
//!
//! For each UAV i:
//! 1. grow a kinodynamic RRT from its current state with R samples drawn uniformly in a
//!    cylinder of horizontal radius V_i·T and height 2·W_i·T around it, clipped to the
//!    altitude band ([`super::tree::grow_paper`]);
//! 2. take β root paths of exactly L slots, drawn uniformly without replacement from
//!    those that satisfy (12).
//!
//! Then draw γ random combinations (one path per UAV, uniformly and independently),
//! keep those that satisfy (10) and (11), and fly the one with the largest (9).
//!
//! Parameters (`[planner]`): `samples` = R (5000), `paths` = β (20), `combinations` = γ
//! (100). This planner is the faithful reference: it is not improved here.
//!
//! With obstacles it applies exactly the extension the paper names (Section IV): samples and
//! vertices inside an obstacle are removed from the trees ([`super::tree::grow_paper_in`]).
//! Nothing else changes: segments between vertices are not checked, and the evaluator judges
//! what it flies. With moving nodes its trees and (9)–(12) use the nodes' positions at each slot;
//! it plans the mean (10), as published, whatever the scenario's criterion.
//!
//! When no combination is valid the status names the cause, and the plan is the drawn
//! combination with the smallest shortfall on (10), then (11), then (12), then the largest
//! (9). When a UAV has no path meeting (12), its β paths with the largest (12) margins
//! stand in; when its tree never reached depth L (only possible for tiny R), its deepest
//! path continues straight and level to L slots.

use super::candidates::{Candidate, Score, plan_of, score};
use super::ops::NoOps;
use super::tree::{Env, Tree, grow_paper_in};
use super::{Infeasibility, IntervalPlan, IntervalProblem, PlanError, PlanStatus, Planner};
use crate::model::Model;
use crate::model::dynamics::{Control, UavState};
use crate::rng::{Purpose, Streams, UmbraRng};
use crate::scenario::{Scenario, ScenarioError};
use rand::RngExt;
use rayon::prelude::*;

/// Algorithm 1 as published. See the [module docs](self).
#[derive(Clone, Debug)]
pub struct RrtPaper {
    model: Model,
    samples: usize,
    paths: usize,
    combinations: usize,
}

/// One interval's candidate paths per UAV (lines 1–4 of Algorithm 1), for lines 5–11.
#[derive(Clone, Debug)]
pub struct PaperCandidates {
    sets: Vec<UavCandidates>,
    /// The fingerprint of the problem's scenario, and its first step.
    of: (crate::model::fingerprint::Fingerprint, usize),
}

impl PaperCandidates {
    /// Candidates per UAV.
    pub fn sizes(&self) -> Vec<usize> {
        self.sets.iter().map(|s| s.candidates.len()).collect()
    }
}

/// One UAV's candidate set and why it may be a stand-in.
#[derive(Clone, Debug)]
struct UavCandidates {
    candidates: Vec<Candidate>,
    problem: Option<Infeasibility>,
}

impl RrtPaper {
    /// The planner for `scenario`, with R, β and γ from its `[planner]` table; validates the
    /// scenario.
    pub fn new(scenario: &Scenario) -> Result<Self, ScenarioError> {
        scenario.validate()?;
        Ok(Self {
            model: Model::planning(scenario),
            samples: scenario.planner.tree.samples,
            paths: scenario.planner.tree.paths,
            combinations: scenario.planner.tree.combinations,
        })
    }

    /// Lines 2–3 of Algorithm 1 for UAV `i`, in the interval `m` is set to.
    fn candidates_for(
        &self,
        m: &Model,
        i: usize,
        start: &UavState,
        interval: usize,
        streams: &Streams,
    ) -> UavCandidates {
        let kin = &m.kinematics[i];
        let slots = m.slots;
        let mut tree_rng = streams.rng(Purpose::Tree, interval, i);
        let tree = grow_paper_in(kin, *start, Env::of(m), self.samples, slots, &mut tree_rng, &mut NoOps);
        let d_min = m.mean_distance_min_m[i];
        let leaves: Vec<u32> = tree.at_depth(slots as u32).collect();
        if leaves.is_empty() {
            return UavCandidates {
                candidates: vec![self.straight_extension(m, i, start, &tree)],
                problem: Some(Infeasibility::NoPath { uav: i }),
            };
        }
        let valid: Vec<u32> =
            leaves.iter().copied().filter(|&v| tree.mean_distance_margin_m(v, d_min) >= 0.0).collect(); // (12)
        let (chosen, problem) = if valid.is_empty() {
            // Stand-ins: the β leaves closest to meeting (12), best first, ties by id.
            let mut ranked: Vec<(f64, u32)> =
                leaves.iter().map(|&v| (tree.mean_distance_margin_m(v, d_min), v)).collect();
            ranked.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
            ranked.truncate(self.paths);
            (ranked.into_iter().map(|(_, v)| v).collect(), Some(Infeasibility::MeanDistance { uav: i }))
        } else {
            let mut rng = streams.rng(Purpose::Selection, interval, i);
            (choose_without_replacement(valid, self.paths, &mut rng), None)
        };
        let candidates = chosen
            .into_iter()
            .map(|v| {
                let (states, controls) = tree.path(v);
                Candidate::new(m, i, start, states, controls)
            })
            .collect();
        UavCandidates { candidates, problem }
    }

    /// The deepest root path (smallest id on ties), continued straight and level to L slots.
    fn straight_extension(&self, m: &Model, i: usize, start: &UavState, tree: &Tree) -> Candidate {
        let deepest = (0..tree.len() as u32).max_by_key(|&v| (tree.depth(v), std::cmp::Reverse(v))).unwrap_or(0);
        let (mut states, mut controls) = tree.path(deepest);
        let kin = &self.model.kinematics[i];
        while states.len() < self.model.slots {
            let last = *states.last().unwrap_or(start);
            // Level flight never leaves the band, so this always yields a state.
            let Some(next) = kin.step(&last, Control::STRAIGHT) else { break };
            states.push(next);
            controls.push(Control::STRAIGHT);
        }
        Candidate::new(m, i, start, states, controls)
    }
}

/// `k` items drawn uniformly without replacement (a partial Fisher–Yates shuffle), in draw
/// order; all of them, shuffled, when there are at most `k`.
fn choose_without_replacement(mut items: Vec<u32>, k: usize, rng: &mut UmbraRng) -> Vec<u32> {
    let k = k.min(items.len());
    for a in 0..k {
        let b = rng.random_range(a..items.len());
        items.swap(a, b);
    }
    items.truncate(k);
    items
}

impl Planner for RrtPaper {
    fn name(&self) -> &'static str {
        "rrt-paper"
    }

    fn plan(&mut self, problem: &IntervalProblem<'_>, streams: &Streams) -> Result<IntervalPlan, PlanError> {
        let sets = self.candidate_sets(problem, streams)?;
        self.choose(&sets, problem, streams)
    }
}

impl RrtPaper {
    /// Lines 1–4: the trees are independent, so they grow in parallel; each has its own
    /// stream, so the result does not depend on the thread count. An error for a problem of
    /// another scenario than the planner's.
    pub fn candidate_sets(
        &self,
        problem: &IntervalProblem<'_>,
        streams: &Streams,
    ) -> Result<PaperCandidates, PlanError> {
        problem.expect_scenario(self.name(), self.model.fingerprint)?;
        let k = problem.interval;
        let model = self.model.at_interval(problem.first_step);
        Ok(PaperCandidates {
            sets: (0..self.model.uav_count())
                .into_par_iter()
                .map(|i| self.candidates_for(&model, i, &problem.start[i], k, streams))
                .collect(),
            of: (problem.fingerprint(), problem.first_step),
        })
    }

    /// Lines 5–11: γ random combinations of `sets`, and the fallback. An error for a problem of
    /// another scenario than the planner's, or for candidates of another problem.
    pub fn choose(
        &self,
        sets: &PaperCandidates,
        problem: &IntervalProblem<'_>,
        streams: &Streams,
    ) -> Result<IntervalPlan, PlanError> {
        problem.expect_scenario(self.name(), self.model.fingerprint)?;
        problem.expect_candidates(self.name(), sets.of)?;
        let sets = &sets.sets;
        let k = problem.interval;
        let thresholds = problem.thresholds_db();

        // Lines 5–11: γ random combinations.
        let mut rng = streams.rng(Purpose::Combination, k, 0);
        let mut best_valid: Option<(Score, Vec<usize>)> = None;
        let mut best_fallback: Option<(Score, Vec<usize>)> = None;
        let (mut any_meets_10, mut any_meets_11) = (false, false);
        let mut pick = vec![0usize; sets.len()];
        for _ in 0..self.combinations {
            for (p, set) in pick.iter_mut().zip(sets) {
                *p = rng.random_range(0..set.candidates.len());
            }
            let picks: Vec<&Candidate> = pick.iter().zip(sets).map(|(&p, s)| &s.candidates[p]).collect();
            let sc = score(&self.model, &thresholds, &picks);
            any_meets_10 |= sc.meets_eavesdropping();
            any_meets_11 |= sc.meets_safety();
            if sc.is_feasible() {
                if best_valid.as_ref().is_none_or(|(b, _)| sc.objective > b.objective) {
                    best_valid = Some((sc, pick.clone()));
                }
            } else if best_fallback.as_ref().is_none_or(|(b, _)| sc.fallback_cmp(b).is_gt()) {
                best_fallback = Some((sc, pick.clone()));
            }
        }
        let (status, (sc, chosen)) = match best_valid {
            Some(valid) => (PlanStatus::Feasible, valid),
            None => {
                let cause = sets.iter().find_map(|s| s.problem).unwrap_or(if !any_meets_10 {
                    Infeasibility::Eavesdropping
                } else if !any_meets_11 {
                    Infeasibility::Safety
                } else {
                    Infeasibility::EavesdroppingOrSafety
                });
                // With γ = 0 (only possible for an unvalidated scenario) fly the first paths.
                let fallback = best_fallback.unwrap_or_else(|| {
                    let first: Vec<&Candidate> = sets.iter().map(|s| &s.candidates[0]).collect();
                    (score(&self.model, &thresholds, &first), vec![0; sets.len()])
                });
                (PlanStatus::Infeasible(cause), fallback)
            }
        };
        let picks: Vec<&Candidate> = chosen.iter().zip(sets).map(|(&p, s)| &s.candidates[p]).collect();
        Ok(plan_of(&picks, &sc, status))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn choose_without_replacement_is_a_uniform_subset() {
        let mut rng = UmbraRng::seed_from_u64(9);
        let mut counts = [0usize; 10];
        for _ in 0..20_000 {
            let mut got = choose_without_replacement((0..10).collect(), 3, &mut rng);
            assert_eq!(got.len(), 3);
            for &g in &got {
                counts[g as usize] += 1;
            }
            got.sort();
            got.dedup();
            assert_eq!(got.len(), 3, "no repeats");
        }
        // Each item is chosen with probability 3/10: 6000 of 20000, sd ≈ 65.
        for c in counts {
            assert!((c as i64 - 6000).abs() < 400, "{counts:?}");
        }
        assert_eq!(choose_without_replacement(vec![4, 5], 3, &mut rng).len(), 2);
    }
}
