//! Robust acceptance (`planner.robust`): plans that stay safe whichever UAVs fly them.
//!
//! A team of agents that plan the same interval from the same snapshot fly one plan. An agent
//! that misses the snapshot, or whose plan is late, does not fly a guess: it loiters its last
//! certified circle. Every agent knows, without communication, each teammate's fallback: the
//! loiter from its boundary state with the turn of its last certified circle. So a
//! combination is accepted only if it holds with each UAV either flying it or loitering:
//!
//! - (11), on every slot's segment and on the terminal circles: every pair in all four cases
//!   (plan–plan, plan–loiter, loiter–plan, loiter–loiter), [`four_cases`];
//! - (10), at every slot and node (and on the terminal circles): Σ_i of the smaller of UAV i's
//!   two contributions (its plan's and its loiter's), which bounds F_j from below whichever
//!   subset flies the plan (the candidates are hardened so);
//! - (12): each UAV's own choice (its plan meets (12) and its circle's certificate covers
//!   the loiter), so nothing couples the UAVs.
//!
//! The end states are then certified for every subset: each UAV ends on its plan's terminal
//! circle or on its old circle, and the circles were checked in all combinations. So the
//! all-loiter plan of the next interval is robustly accepted too, and the induction of plain
//! `rrt` (docs/planners.md) carries over to any pattern of missed plans.
//!
//! Memory: only the turns ([`TeamMemory`]). A transit's targets are assigned again at every
//! interval, so that an agent that missed intervals plans exactly as the others do.

use super::{Cand, CombinationSearch, Rrt};
use crate::model::dynamics::Choice;
use crate::plan::candidates::{Candidate, plan_of, score};
use crate::plan::{IntervalPlan, IntervalProblem, PlanError, PlanStatus, Planner};
use crate::rng::Streams;

/// What a robust `rrt` remembers between intervals: each UAV's fallback turn, and whether the
/// circles it ends on are certified. Agents carry it in their boundary messages.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TeamMemory {
    /// The turn each UAV loiters when it does not fly the plan, in team order.
    pub turns: Vec<Choice>,
    /// Whether the last plan ended certified (for every UAV).
    pub certified: bool,
}

/// Whether (11) holds for candidates `a` of UAV i and `b` of UAV h in all four cases of each
/// flying its candidate or its fallback (`fa`, `fb`): `base(x, y)` checks one case.
pub fn four_cases(base: impl Fn(usize, usize) -> bool, a: usize, b: usize, fa: usize, fb: usize) -> bool {
    base(a, b) && (b == fb || base(a, fb)) && (a == fa || base(fa, b)) && (a == fa || b == fb || base(fa, fb))
}

/// The candidates with each SNR term (at slots, over segments, on the terminal circle)
/// replaced by the smaller of the candidate's and its UAV's fallback's: sums of these bound
/// F_j from below whichever UAVs fly their candidates ((10) for every subset). Under the
/// outage criterion the bound holds too: P(F_j < C) only grows as any term shrinks. Each
/// UAV's own checks, (12) and obstacles, are those of both its candidate and its fallback.
fn harden(sets: &[Vec<Cand>], fallback: &[usize]) -> Vec<Vec<Cand>> {
    sets.iter().zip(fallback).map(|(set, &f)| set.iter().map(|c| harden_one(c, &set[f])).collect()).collect()
}

/// One candidate hardened against its UAV's fallback `fb` ([`harden`]).
pub(super) fn harden_one(c: &Cand, fb: &Cand) -> Cand {
    let mut h = c.clone();
    let min = |x: &mut Vec<f64>, y: &[f64]| x.iter_mut().zip(y).for_each(|(a, b)| *a = a.min(*b));
    min(&mut h.path.snr, &fb.path.snr);
    min(&mut h.path.snr_low, &fb.path.snr_low);
    min(&mut h.cert_snr, &fb.cert_snr);
    // (12), obstacles and the circle's certificate must hold for the loiter too: with moving
    // nodes or obstacles, a circle certified for one interval may not hold for the next, when a
    // UAV misses two plans in a row.
    h.path.mean_distance_margin_m = h.path.mean_distance_margin_m.min(fb.path.mean_distance_margin_m);
    h.path.obstacle_clear &= fb.path.obstacle_clear;
    h.cert_distance_ok &= fb.cert_distance_ok;
    h
}

/// The largest team whose initial memory may mix turns: 2^N assignments are tried at most.
const MIXED_TURNS_UP_TO: usize = 10;

/// The index of each UAV's loiter-from-the-start candidate turning `turns[i]`.
fn loiter_indices(sets: &[Vec<Cand>], turns: &[Choice]) -> Option<Vec<usize>> {
    sets.iter()
        .zip(turns)
        .map(|(set, t)| set.iter().position(|c| c.is_loiter && c.loiter.is_some_and(|l| l.turn == *t)))
        .collect()
}

impl Rrt {
    /// What this planner remembers for robust acceptance, once it has planned (or been told).
    pub fn team_memory(&self) -> Option<TeamMemory> {
        let turns = self.certified_turns.as_ref().or(self.fallback_turns.as_ref())?;
        Some(TeamMemory { turns: turns.clone(), certified: self.certified_turns.is_some() })
    }

    /// Replaces the memory between intervals by `memory` (an agent's snapshot carries it), and
    /// forgets the transit under way, so that the next plan depends only on the problem and
    /// `memory`.
    ///
    /// An error when `memory` does not have one turn per UAV.
    pub fn set_team_memory(&mut self, memory: TeamMemory) -> Result<(), PlanError> {
        if memory.turns.len() != self.model.uav_count() {
            return Err(PlanError::MemoryLength {
                planner: self.name().to_string(),
                turns: memory.turns.len(),
                uavs: self.model.uav_count(),
            });
        }
        self.certified_turns = memory.certified.then(|| memory.turns.clone());
        self.fallback_turns = Some(memory.turns);
        self.transit = None;
        Ok(())
    }

    /// The fallback of interval 0, known to every UAV from the scenario alone: the first
    /// loitering from the start that is feasible and certified (`certified` true), all
    /// clockwise and all anticlockwise first, then mixed turns for small teams; else all
    /// clockwise (`certified` false). An error for a
    /// problem of another scenario than the planner's.
    pub fn initial_memory(&self, problem: &IntervalProblem<'_>) -> Result<TeamMemory, PlanError> {
        problem.expect_scenario(self.name(), self.model.fingerprint)?;
        Ok(self.initial_memory_of(problem))
    }

    /// [`Rrt::initial_memory`] of a problem of the planner's scenario.
    pub(super) fn initial_memory_of(&self, problem: &IntervalProblem<'_>) -> TeamMemory {
        let m = &self.model;
        let sets: Vec<Vec<Cand>> = (0..m.uav_count())
            .map(|i| {
                let (kin, start) = (&m.kinematics[i], &problem.start[i]);
                [Choice::Minus, Choice::Plus]
                    .into_iter()
                    .filter_map(|turn| {
                        let l = crate::model::loiter::Loiter::from_state(kin, start, turn)?;
                        let (states, controls) = l.fly(kin, start, m.slots);
                        (states.len() == m.slots).then(|| {
                            let mut c = self.cand(i, start, Candidate::new(m, i, start, states, controls), turn);
                            c.is_loiter = true;
                            c
                        })
                    })
                    .collect()
            })
            .collect();
        self.first_certified_loiter(&sets, problem).map_or(
            TeamMemory { turns: vec![Choice::Minus; m.uav_count()], certified: false },
            |turns| TeamMemory { turns, certified: true },
        )
    }

    /// The first loitering (from the start) that is feasible and certified among `sets`: all
    /// clockwise, all anticlockwise, then, for up to [`MIXED_TURNS_UP_TO`] UAVs, every mixed
    /// assignment in order (UAV 1's turn the slowest to change, Minus before Plus).
    fn first_certified_loiter(&self, sets: &[Vec<Cand>], problem: &IntervalProblem<'_>) -> Option<Vec<Choice>> {
        let n = self.model.uav_count();
        let (thresholds, cert_db) = (problem.thresholds_db(), problem.max_future_threshold_db());
        let uniform = [Choice::Minus, Choice::Plus].into_iter().map(|t| vec![t; n]);
        // Every mask but the two uniform ones (0 and all ones), for small teams only.
        let masks = if n <= MIXED_TURNS_UP_TO { 1..(1u32 << n) - 1 } else { 0..0 };
        let mixed = masks.map(move |mask| crate::plan::certificate::turn_assignment(n, mask));
        uniform.chain(mixed).find(|turns| {
            let Some(chosen) = loiter_indices(sets, turns) else { return false };
            let mut search = CombinationSearch::new(&self.model, sets, &thresholds, cert_db, true, 1);
            search.try_incumbent(&chosen)
        })
    }
}

/// Robust acceptance for one interval: the certified (at each horizon, longest first), then the
/// uncertified combination search over the hardened candidates with the four-case pair checks,
/// from the fallback turns as incumbent; when none finds a combination (the current circles are
/// not certified together), plain `rrt`.
pub(super) fn choose(
    rrt: &mut Rrt,
    sets: &[Vec<Cand>],
    problem: &IntervalProblem<'_>,
    streams: &Streams,
) -> IntervalPlan {
    rrt.transit = None;
    let turns = match &rrt.fallback_turns {
        Some(t) => t.clone(),
        None => rrt.initial_memory_of(problem).turns,
    };
    if let Some(fallback) = loiter_indices(sets, &turns) {
        // Certified at each horizon, longest first, then uncertified.
        let mut tries: Vec<(bool, usize)> = rrt.horizons().into_iter().map(|h| (true, h)).collect();
        tries.push((false, 1));
        for (certify, horizon) in tries {
            rrt.model.cert_horizon = horizon;
            let found = if !certify && let Some(clear) = rrt.clear_ending(sets, Some(&turns)) {
                // Uncertified among obstacles: every end (flown or loitered) must let its UAV loiter
                // clear, turning the way it will be remembered.
                loiter_indices(&clear, &turns).and_then(|f| robust_search(rrt, &clear, &f, &turns, problem, false))
            } else if horizon == 1 {
                robust_search(rrt, sets, &fallback, &turns, problem, certify)
            } else {
                let at_horizon = rrt.recertified(sets, problem.start);
                robust_search(rrt, &at_horizon, &fallback, &turns, problem, certify)
            };
            rrt.model.cert_horizon = 1;
            if let Some(plan) = found {
                return plan;
            }
        }
    }
    // Nothing holds for every subset: plain rrt (its guarantee needs every UAV to fly it).
    let plan = rrt.choose_plain(sets, problem, streams);
    rrt.transit = None;
    rrt.fallback_turns = Some(rrt.certified_turns.clone().unwrap_or(turns));
    plan
}

/// One robust combination search over `sets` hardened against the fallbacks, at the model's
/// current horizon, from the fallback turns as incumbent, then the local improvement; `None`
/// when it finds no combination.
fn robust_search(
    rrt: &mut Rrt,
    sets: &[Vec<Cand>],
    fallback: &[usize],
    turns: &[Choice],
    problem: &IntervalProblem<'_>,
    certify: bool,
) -> Option<IntervalPlan> {
    let thresholds = problem.thresholds_db();
    let cert_db = problem.max_future_threshold_db();
    let hard = harden(sets, fallback);
    let mut search = CombinationSearch::new(&rrt.model, &hard, &thresholds, cert_db, certify, rrt.search_nodes);
    search.fallback = Some(fallback.to_vec());
    if certify {
        let mut tries: Vec<Vec<Choice>> = rrt.certified_turns.iter().cloned().collect();
        tries.push(turns.to_vec());
        tries.push(vec![Choice::Minus; turns.len()]);
        tries.push(vec![Choice::Plus; turns.len()]);
        for t in tries {
            if let Some(chosen) = loiter_indices(sets, &t)
                && search.try_incumbent(&chosen)
            {
                break;
            }
        }
    }
    search.run();
    let (_, chosen) = search.best?;
    // The local improvement over the hardened candidates, each change checked against every
    // teammate's plan and fallback.
    let mut polished: Vec<Cand> = chosen.iter().zip(&hard).map(|(&c, s)| s[c].clone()).collect();
    let fallbacks: Vec<Cand> = fallback.iter().zip(sets).map(|(&f, s)| s[f].clone()).collect();
    let unpolished = (!certify && rrt.model.world.has_obstacles()).then(|| polished.clone());
    rrt.polish(&mut polished, problem.start, &thresholds, cert_db, certify, rrt.polish, Some(&fallbacks));
    if let Some(before) = unpolished
        && !polished.iter().enumerate().all(|(i, c)| rrt.ends_clear(i, c, Some(turns[i])))
    {
        polished = before;
    }
    let ends: Vec<Choice> = polished.iter().map(|c| c.loiter.map_or(Choice::Plus, |l| l.turn)).collect();
    if certify {
        rrt.certified_turns = Some(ends.clone());
        rrt.fallback_turns = Some(ends);
    } else {
        rrt.certified_turns = None;
        rrt.fallback_turns = Some(turns.to_vec());
    }
    // Scored as flown, not hardened.
    let picks: Vec<Candidate> = polished
        .iter()
        .enumerate()
        .map(|(i, c)| Candidate::new(&rrt.model, i, &problem.start[i], c.path.states.clone(), c.path.controls.clone()))
        .collect();
    let picks: Vec<&Candidate> = picks.iter().collect();
    let status = if certify { PlanStatus::Feasible } else { PlanStatus::FeasibleUncertified };
    let mut plan = plan_of(&picks, &score(&rrt.model, &thresholds, &picks), status);
    if certify {
        plan.certification = crate::plan::certificate::certification(&rrt.model);
    }
    Some(plan)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::Planner;

    #[test]
    fn four_cases_checks_each_pairing_once() {
        use std::cell::RefCell;
        let seen = RefCell::new(Vec::new());
        let base = |x: usize, y: usize| {
            seen.borrow_mut().push((x, y));
            true
        };
        assert!(four_cases(base, 3, 5, 0, 1));
        assert_eq!(*seen.borrow(), vec![(3, 5), (3, 1), (0, 5), (0, 1)]);
        seen.borrow_mut().clear();
        // A UAV whose candidate is its fallback: the duplicate cases are skipped.
        assert!(four_cases(base, 0, 5, 0, 1));
        assert_eq!(*seen.borrow(), vec![(0, 5), (0, 1)]);
        // Any failing case rejects the pair.
        assert!(!four_cases(|x, y| !(x == 0 && y == 1), 3, 5, 0, 1));
        assert!(!four_cases(|x, y| !(x == 3 && y == 1), 3, 5, 0, 1));
    }

    #[test]
    fn the_initial_memory_is_the_first_certified_all_loiter() {
        let s = crate::Scenario::from_toml_str(crate::scenarios::CASE5).unwrap();
        let rrt = Rrt::new(&s).unwrap();
        let start = s.start_states();
        let problem = IntervalProblem::new(&s, &start, 0).unwrap();
        let m = rrt.initial_memory(&problem).unwrap();
        // Case 5 starts certified (umbra check), clockwise first.
        assert_eq!(m, TeamMemory { turns: vec![Choice::Minus; 3], certified: true });
        // The same plan as the all-clockwise loiter flown with the plain rule, a budget of one
        // and no local improvement.
        let mut plain = s.clone();
        plain.planner.rrt.search_nodes = 1;
        plain.planner.rrt.polish = 0;
        let problem = IntervalProblem::new(&plain, &start, 0).unwrap();
        let p = Rrt::new(&plain).unwrap().plan(&problem, &Streams::new(1)).unwrap();
        assert!(p.controls.iter().flatten().all(|c| c.turn == Choice::Minus && c.climb == Choice::Zero));
    }

    #[test]
    fn the_initial_memory_mixes_turns_when_no_uniform_loiter_is_certified() {
        use crate::plan::certificate;
        for text in [
            include_str!("../../../../../scenarios/jsbsim/case5.toml"),
            include_str!("../../../../../scenarios/jsbsim/case6.toml"),
        ] {
            let mut s = crate::Scenario::from_toml_str(text).unwrap();
            s.planner.rrt.acceptance = crate::scenario::Acceptance::Robust;
            let rrt = Rrt::new(&s).unwrap();
            let start = s.start_states();
            let problem = IntervalProblem::new(&s, &start, 0).unwrap();
            let memory = rrt.initial_memory(&problem).unwrap();
            // The certificate itself, planned from the plan's end: it covers ρ (the airframe's
            // envelope, tens of metres).
            let rho = s.planner.rrt.deviation_m;
            assert!(rho >= 50.0, "{}", s.name);
            let mut model = crate::model::Model::planning(&s);
            model.set_deviation(&s);
            assert_eq!(model.cert_deviation_m, rho, "{}", s.name);
            model.d_safe_m += 2.0 * model.deviation_m;
            let cert_db = problem.max_future_threshold_db();
            let n = start.len();
            for t in [Choice::Minus, Choice::Plus] {
                assert!(!certificate::certified(&model, &start, &vec![t; n], cert_db, rho), "{}", s.name);
            }
            assert!(memory.certified, "{}", s.name);
            assert!(certificate::certified(&model, &start, &memory.turns, cert_db, rho), "{}", s.name);
            // From flown states, the certificate covers 2ρ: nothing from this start.
            let mut flown = s.clone();
            flown.execution.replan_from = crate::scenario::ReplanFrom::Flown;
            let rrt = Rrt::new(&flown).unwrap();
            let problem = IntervalProblem::new(&flown, &start, 0).unwrap();
            assert!(!rrt.initial_memory(&problem).unwrap().certified, "{}", s.name);
        }
    }

    /// Flies `s` with each UAV adopting each interval's plan or loitering its fallback as
    /// `adopt(k, i)` says; returns the trajectory and how many intervals were planned
    /// `feasible`.
    fn fly_subsets(
        s: &crate::Scenario,
        adopt: impl FnMut(usize, usize) -> bool,
    ) -> (crate::mission::Trajectory, usize) {
        let run = crate::experiment::adoption::fly_adopting_with(s, adopt).unwrap();
        (run.trajectory, run.certified_intervals)
    }

    #[test]
    fn any_subset_of_adopters_keeps_10_to_12_at_slots_and_between() {
        use rand::{RngExt, SeedableRng};
        for (text, seed) in [(crate::scenarios::CASE5, 3u64), (crate::scenarios::CASE6, 4)] {
            let mut s = crate::Scenario::from_toml_str(text).unwrap();
            s.planner.rrt.acceptance = crate::scenario::Acceptance::Robust;
            s.planner.rrt.samples = 800;
            s.mission.intervals = 8;
            s.mission.seed = seed;
            let n = s.uavs.len();
            let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
            let draws: Vec<bool> = (0..s.mission.intervals * n).map(|_| rng.random_bool(0.6)).collect();
            let (traj, feasible) = fly_subsets(&s, |k, i| draws[k * n + i]);
            assert_eq!(feasible, s.mission.intervals, "{}: every interval robustly certified", s.name);
            let e = crate::evaluate(&s, &traj).unwrap();
            assert_eq!(e.violation_counts.total(), 0, "{}: {:?}", s.name, e.violation_counts);
            let c = crate::evaluate::continuous::evaluate_segments(&s, &traj, 20).unwrap();
            assert_eq!(c.violations.total(), 0, "{}: between slots {:?}", s.name, c.violations);
            assert!(c.min_separation_m.unwrap() >= s.safety.d_safe_m);
        }
    }

    #[test]
    fn robust_plans_that_everyone_flies_are_the_robust_mission() {
        // Every UAV adopting every plan, with the memory carried as agents carry it, is
        // `umbra run` with planner.robust: the same trajectory, bit for bit.
        let mut s = crate::Scenario::from_toml_str(crate::scenarios::CASE5).unwrap();
        s.planner.rrt.acceptance = crate::scenario::Acceptance::Robust;
        s.planner.rrt.samples = 800;
        s.mission.intervals = 5;
        let (traj, _) = fly_subsets(&s, |_, _| true);
        let run = crate::mission::fly(&s, &mut Rrt::new(&s).unwrap()).unwrap();
        assert_eq!(traj, run.trajectory);
    }
}
