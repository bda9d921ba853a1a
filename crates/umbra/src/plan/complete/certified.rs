//! `complete-certified`: `complete`'s exact search, constrained to end on `rrt`'s certified
//! loiter terminal set ([`crate::plan::certificate`]).
//!
//! The search is `complete`'s ([`ControlSearch`]) with a terminal certificate: at the last slot
//! each UAV's end state (position and heading after the slot's turn, which now matters, so all
//! three turns are tried) must lie on a loiter circle, either turn direction, that keeps (12)
//! and the obstacle clearance at every point, (11) against the circles of the UAVs already
//! placed, and (10) summed over the team on every circle point, for the largest threshold
//! still to come. Before the last UAV of the slot is placed, (10) on the circles is bounded by
//! the SNR of each remaining UAV's largest slot-L term, which no point of its circle can beat
//! (its end position is on the circle).
//!
//! The search starts from the all-loiter plan on the last certified circles as its incumbent
//! (the turns certified last interval, else all clockwise, else all anticlockwise), and, with
//! `warm_start`, from `rrt`'s plan when it is certified; it returns a plan only if it is
//! strictly better. Once an interval ends certified, the all-loiter plan of the next one is
//! feasible and certified, so every later interval is too whatever the budget.
//!
//! Before the first certified interval (a start that is not certified, none found in the
//! budget) the planner flies what `complete` would, reported `feasible-uncertified` when it
//! meets (10)–(12); when `complete` finds nothing feasible, it flies `rrt`'s plan (a transit
//! towards a certified formation, or `rrt`'s fallback), which keeps clear of every obstacle.

use super::relaxation::{Incumbent, Relaxation};
use super::search::{ControlSearch, Rules};
use super::{CHECKS, Complete, build, own_controls, own_objectives, rescore, searched_plan};
use crate::model::Model;
use crate::model::channel::{db_to_linear, linear_to_db};
use crate::model::dynamics::{Choice, Control, UavState};
use crate::model::loiter::Loiter;
use crate::plan::candidates::{Candidate, Score, score_checked};
use crate::plan::certificate::{self, CERT_SLACK, circles_apart};
use crate::plan::{IntervalPlan, IntervalProblem, PlanError, PlanStatus, Planner, Rrt};
use crate::rng::Streams;
use crate::scenario::{Scenario, ScenarioError};
use std::time::{Duration, Instant};

/// The terminal certificate a search enforces at its last slot.
#[derive(Clone, Debug)]
pub(super) struct Terminal {
    /// Per node, the largest threshold still to come, dB (in a relaxation, the UAV's own share).
    cert_db: Vec<f64>,
    /// The same, linear and lowered a little: a sum below it surely breaks (10) on the circles.
    cert_min_low: Vec<f64>,
    /// The deviation the certificate covers, m.
    rho: f64,
}

impl Terminal {
    /// The team's certificate: `cert_db` at each of `nodes` nodes.
    pub(super) fn new(cert_db: f64, nodes: usize, rho: f64) -> Self {
        Self::per_node(vec![cert_db; nodes], rho)
    }

    /// A certificate with its own threshold at each node, dB.
    pub(super) fn per_node(cert_db: Vec<f64>, rho: f64) -> Self {
        let cert_min_low = cert_db.iter().map(|&c| db_to_linear(c) * (1.0 - 1e-9)).collect();
        Self { cert_db, cert_min_low, rho }
    }
}

impl ControlSearch<'_> {
    /// Makes the search end every plan on certified circles.
    pub(super) fn with_terminal(mut self, t: Terminal) -> Self {
        self.cert = Some(t);
        self
    }

    /// Whether the circle loitered from `child` turning `loiter`, for the UAV placed at level λ
    /// (the last slot), can end a certified plan: (12) and clearance everywhere on it, (11)
    /// against the circles already placed, (10) on the circles exactly once the slot is complete
    /// and, before that, with the best the UAVs still to place can add.
    pub(super) fn circle_ok(
        &self,
        lambda: usize,
        child: &UavState,
        loiter: Choice,
        sc: &mut super::search::Scratch,
    ) -> bool {
        let Some(t) = self.cert.as_ref() else { return true };
        let n = self.team.len();
        let mm = self.m.nodes.len();
        let (l, i) = (lambda / n, lambda % n);
        let c = certificate::circle(self.m, self.team[i], child, loiter, t.rho);
        let Some(lo) = c.loiter else { return false };
        if !c.distance_ok {
            return false; // (12) on the circle, and its clearance (O3)
        }
        for h in 0..i {
            let Some((lb, sb)) = self.lv_circle[l * n + h] else { return false };
            if !circles_apart(self.m, &lo, c.sagitta_m, &lb, sb) {
                return false; // (11) between circles
            }
        }
        sc.circle_snr.copy_from_slice(&c.snr);
        (0..mm).all(|j| {
            let before = if i > 0 { self.lv_cf[(lambda - 1) * mm + j] } else { 0.0 };
            let f = before + sc.circle_snr[j]; // (3)
            if i + 1 == n {
                linear_to_db(f) - t.cert_db[j] >= CERT_SLACK // (10) on every circle point
            } else {
                f + self.lv_rest[lambda * mm + j] >= t.cert_min_low[j]
            }
        })
    }

    /// Stores the circle of the child just assigned at level λ and the circles' SNR sums.
    pub(super) fn assign_circle(&mut self, lambda: usize, loiter: Choice) {
        let Some(t) = self.cert.as_ref() else { return };
        let n = self.team.len();
        let mm = self.m.nodes.len();
        let i = lambda % n;
        let c = certificate::circle(self.m, self.team[i], &self.lv_state[lambda], loiter, t.rho);
        self.lv_circle[lambda] = c.loiter.map(|l| (l, c.sagitta_m));
        for j in 0..mm {
            let before = if i > 0 { self.lv_cf[(lambda - 1) * mm + j] } else { 0.0 };
            self.lv_cf[lambda * mm + j] = before + c.snr[j];
        }
    }

    /// The loiter turns of a complete plan whose last UAV (level λ) loiters `last`.
    pub(super) fn leaf_turns(&self, lambda: usize, last: Choice) -> Vec<Choice> {
        let n = self.team.len();
        let l = lambda / n;
        (0..n - 1).map(|h| self.lv_circle[l * n + h].map_or(Choice::Zero, |(c, _)| c.turn)).chain([last]).collect()
    }
}

/// `complete`'s exact search over every control sequence, constrained to end on `rrt`'s
/// certified loiter circles, with loitering on the last certified circles as its incumbent
/// (docs/planners.md, `complete-certified`).
#[derive(Clone, Debug)]
pub struct CompleteCertified {
    plain: Complete,
    warm: Rrt,
    /// The turns of the circles the last plan ended on, if it ended certified.
    certified_turns: Option<Vec<Choice>>,
}

impl CompleteCertified {
    /// The planner for `scenario`, with `complete`'s budget keys; refuses what `complete` refuses.
    pub fn new(scenario: &Scenario) -> Result<Self, ScenarioError> {
        Ok(Self {
            plain: Complete::named(scenario, "complete-certified")?,
            warm: Rrt::new(scenario)?,
            certified_turns: None,
        })
    }

    /// The deviation the certificate covers ([`Model::cert_deviation_m`]; 0 for ideal
    /// execution).
    fn rho(model: &Model) -> f64 {
        model.cert_deviation_m
    }
}

/// A certified plan: candidates, score and the loiter turns of its end circles.
type Certified = (Vec<Candidate>, Score, Vec<Choice>);

/// The team loitering from `start` with `turns`, if it meets (10)–(12) and ends certified.
fn loiter_plan(
    model: &Model,
    start: &[UavState],
    turns: &[Choice],
    thresholds: &[f64],
    cert_db: f64,
) -> Option<Certified> {
    let candidates: Vec<Candidate> = start
        .iter()
        .zip(turns)
        .enumerate()
        .map(|(i, (s, &t))| {
            let kin = &model.kinematics[i];
            let l = Loiter::from_state(kin, s, t)?;
            let (states, controls) = l.fly(kin, s, model.slots);
            (states.len() == model.slots).then(|| Candidate::new(model, i, s, states, controls))
        })
        .collect::<Option<_>>()?;
    let picks: Vec<&Candidate> = candidates.iter().collect();
    let sc = score_checked(model, thresholds, &picks, CHECKS);
    let ends: Vec<UavState> = candidates.iter().map(|c| c.states[model.slots - 1]).collect();
    (sc.is_feasible() && certificate::certified(model, &ends, turns, cert_db, CompleteCertified::rho(model)))
        .then_some((candidates, sc, turns.to_vec()))
}

/// A plan's end states, if it has every slot.
fn ends_of(model: &Model, candidates: &[Candidate]) -> Option<Vec<UavState>> {
    candidates.iter().map(|c| (c.states.len() == model.slots).then(|| c.states[model.slots - 1])).collect()
}

impl Planner for CompleteCertified {
    fn name(&self) -> &'static str {
        "complete-certified"
    }

    /// Forgets the last certified turns, and the warm start's and fallback's memory.
    fn reset(&mut self) {
        self.certified_turns = None;
        self.warm.reset();
        self.plain.reset();
    }

    fn observe(&mut self, progress: super::super::PlanProgress) {
        self.plain.observe(progress);
    }

    fn plan(&mut self, problem: &IntervalProblem<'_>, streams: &Streams) -> Result<IntervalPlan, PlanError> {
        problem.expect_scenario(self.name(), self.plain.model.fingerprint)?;
        if self.plain.model.needs_interval(problem.first_step) {
            self.plain.model.set_interval(problem.first_step);
        }
        let deadline = self.plain.budget_s.map(|s| Instant::now() + Duration::from_secs_f64(s.clamp(0.0, 1e9)));
        let thresholds = problem.thresholds_db();
        let cert_db = problem.max_future_threshold_db();
        let model = &self.plain.model;
        let rho = Self::rho(model);
        let start = problem.start;
        let n = model.uav_count();

        // Incumbents: loitering on the last certified circles (always certified after a
        // certified interval), then rrt's plan if it is certified and better.
        let mut tries: Vec<Vec<Choice>> = self.certified_turns.iter().cloned().collect();
        tries.push(vec![Choice::Minus; n]);
        tries.push(vec![Choice::Plus; n]);
        let mut incumbent: Option<Certified> =
            tries.iter().find_map(|t| loiter_plan(model, start, t, &thresholds, cert_db));
        let mut rrt_plan = None;
        if self.plain.warm_start.is_heuristic() {
            let warm = self.warm.plan(problem, streams)?;
            rrt_plan = Some(warm.clone());
            let (candidates, sc) = rescore(model, start, &thresholds, warm);
            let turns = ends_of(model, &candidates).filter(|_| sc.is_feasible()).and_then(|ends| {
                certificate::certifying_turns(model, &ends, self.warm.certified_turns(), cert_db, rho)
            });
            if let Some(turns) = turns
                && incumbent.as_ref().is_none_or(|inc| sc.objective > inc.1.objective)
            {
                incumbent = Some((candidates, sc, turns));
            }
        }

        let (controls, own) = incumbent.as_ref().map(|inc| (own_controls(&inc.0), own_objectives(&inc.0))).unzip();
        let inc = controls.as_deref().zip(own.as_deref()).zip(incumbent.as_ref()).map(|((c, o), inc)| Incumbent {
            controls: c,
            own: o,
            turns: Some(inc.2.as_slice()),
        });
        let budget = self.plain.budget_nodes;
        // The relaxations' plans flown together: the best the team can fly, certified.
        let mut offered: Option<Certified> = None;
        let mut offer = |controls: &[Control], turns: &[Choice]| {
            let (candidates, sc) = build(model, start, &thresholds, controls);
            let ok = sc.is_feasible()
                && ends_of(model, &candidates)
                    .is_some_and(|ends| certificate::certified(model, &ends, turns, cert_db, rho));
            if ok && offered.as_ref().is_none_or(|o| sc.objective > o.1.objective) {
                let value = sc.objective;
                offered = Some((candidates, sc, turns.to_vec()));
                return Some(value);
            }
            ok.then_some(sc.objective)
        };
        let relaxed = Relaxation::new(model, start, &thresholds, Some((cert_db, rho)), deadline)
            .with_settings(self.plain.search)
            .with_progress(self.plain.progress.clone())
            .bounds(inc, budget, &mut offer);
        if let Some(o) = offered
            && incumbent.as_ref().is_none_or(|inc| o.1.objective > inc.1.objective)
        {
            incumbent = Some(o);
        }
        let team: Vec<usize> = (0..n).collect();
        let mut search = ControlSearch::new(model, &team, start, &thresholds, Rules::ALL)
            .with_terminal(Terminal::new(cert_db, model.nodes.len(), rho))
            .with_own_bounds(&relaxed.bounds)
            .with_team_bound(relaxed.team_bound)
            .with_progress_after(self.plain.progress.clone(), relaxed.nodes, budget);
        let value = incumbent.as_ref().map_or(f64::NEG_INFINITY, |inc| inc.1.objective);
        let mut out = search.run(value, budget.saturating_sub(relaxed.nodes), deadline);
        out.nodes += relaxed.nodes;

        // The search's plan, rebuilt, scored and certified exactly as the incumbents were.
        if let (Some(controls), Some(turns)) = (&out.best, &out.turns) {
            let (candidates, sc) = build(model, start, &thresholds, controls);
            let ok = sc.is_feasible()
                && ends_of(model, &candidates)
                    .is_some_and(|ends| certificate::certified(model, &ends, turns, cert_db, rho));
            if ok && incumbent.as_ref().is_none_or(|inc| sc.objective >= inc.1.objective) {
                incumbent = Some((candidates, sc, turns.clone()));
            }
        }
        if let Some((candidates, sc, turns)) = incumbent {
            self.certified_turns = Some(turns);
            let mut plan = searched_plan(model, &thresholds, &candidates, &sc, &out);
            plan.certification = certificate::certification(model);
            return Ok(plan);
        }

        // Nothing certified: what `complete` flies, and its status, not claiming a certificate;
        // when `complete` finds nothing feasible, `rrt`'s plan instead, whose transit and
        // fallback never enter an obstacle (complete's fallback is not checked against them).
        self.certified_turns = None;
        let mut plan = self.plain.plan(problem, streams)?;
        if plan.status.is_infeasible() {
            let rrt = match rrt_plan {
                Some(p) => p,
                None => self.warm.plan(problem, streams)?,
            };
            plan = IntervalPlan { search: plan.search, certification: crate::plan::Certification::None, ..rrt };
        }
        if matches!(plan.status, PlanStatus::Optimal | PlanStatus::BestFound) {
            plan.status = PlanStatus::FeasibleUncertified;
        }
        if let Some(r) = plan.search.as_mut() {
            r.nodes += out.nodes;
        }
        Ok(plan)
    }
}

#[cfg(test)]
#[path = "certified_tests.rs"]
mod tests;
