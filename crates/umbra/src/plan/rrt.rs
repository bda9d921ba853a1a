//! `rrt`: Algorithm 1 made recursively feasible — Umbra's default planner.
//!
//! It keeps what makes Algorithm 1 attractive (randomised kinodynamic trees per UAV, paths
//! that look random to the nodes by (9), trees that any UAV can regrow from the seed) and
//! adds:
//!
//! 1. **A certified terminal set.** Every plan must end in states from which the whole team
//!    can loiter ([`Loiter`]) with (10)–(12) holding in the worst case over every point of
//!    every circle, at the largest threshold still to come. Loitering keeps the same circles,
//!    so the all-loiter plan is then feasible in the next interval and ends certified again:
//!    by induction no interval after a certified one can dead-end.
//! 2. **Trees that turn back.** Vertices are indexed by the point one step ahead along their
//!    heading (position + V_i·τ·(cos θ, sin θ)), not by position alone, so vertices that share
//!    a position but differ in heading are all extendable and paths can curve back into the
//!    feasible region instead of running radially out of it. Each vertex carries its (9)
//!    sum, so candidates are ranked without rebuilding paths.
//! 3. **Candidates chosen for the search.** Per UAV: root paths of L slots that meet (12)
//!    and whose loiter circle meets (12) everywhere; the β with the largest (9) and β more
//!    drawn at random; the best `planner.primitives` paths of a fixed family that turn, then
//!    fly straight at one climb choice (`rrt/primitives.rs`); plus loitering from the start, both
//!    ways.
//! 4. **An exact combination search** over the candidates (instead of γ blind draws):
//!    depth-first branch-and-bound, candidates in decreasing (9), bounded by the best (9)
//!    still reachable, with (11) pair checks cached and per-node SNR partial sums bounded
//!    against (10) (plan slots and loiter circles) while a combination is being built.
//!    Budget: `planner.search_nodes` (default 20 000) candidates tried. The search
//!    starts from the all-loiter combination (the turns certified last interval, else all
//!    clockwise, else all anticlockwise) as its incumbent, so the guarantee does not depend on
//!    the budget.
//! 5. **A deterministic fallback.** Without a certified feasible combination it flies the
//!    best feasible one (status `feasible-uncertified`); without any, the combination with the
//!    smallest shortfall on (10), then (11), then (12), then the largest (9), among loitering,
//!    the greedy pick and γ random draws, and reports the cause.

use super::candidates::{Candidate, Checks, Score, plan_of, score, score_checked};
use super::certificate;
use super::ingress;
use super::{Infeasibility, IntervalPlan, IntervalProblem, PlanError, PlanStatus, Planner};
use crate::model::dynamics::{Choice, UavState};
use crate::model::loiter::Loiter;
use crate::model::{Model, Point};
use crate::rng::{Purpose, Streams};
use crate::scenario::{Scenario, ScenarioError};
use rand::RngExt;
use rayon::prelude::*;

mod local;
mod polish;
mod primitives;
pub mod robust;
mod search;
mod sets;

pub use robust::TeamMemory;
use search::CombinationSearch;

/// Recursively feasible RRT planner. See the [module docs](self).
#[derive(Clone, Debug)]
pub struct Rrt {
    model: Model,
    samples: usize,
    /// Samples per tree when no certified plan is among the first trees' candidates
    /// (`planner.samples`, when larger).
    escalation_samples: usize,
    paths: usize,
    combinations: usize,
    search_nodes: u64,
    /// Passes of local improvement ([`polish`]).
    polish: u32,
    /// The longest window of slots whose turns a change re-chooses together.
    polish_window: usize,
    /// Candidates per UAV from the family of [`primitives`].
    primitives: usize,
    /// The turn of each UAV's certified circle at the end of the last plan, if it was certified.
    certified_turns: Option<Vec<Choice>>,
    /// The target formation for transits, once searched, keyed by the exact threshold it is
    /// certified at (`None` inside: none found). The search is a function of the scenario and
    /// that threshold alone, so the cache never makes two planners that saw different intervals
    /// (agents that missed some) hold different formations.
    formation: Option<(f64, Option<crate::plan::formation::Formation>)>,
    /// The targets of the transit under way.
    transit: Option<ingress::Targets>,
    /// Robust acceptance (`planner.robust`, [`robust`]).
    robust: bool,
    /// Robust acceptance: the turn each UAV loiters if it does not fly the plan (its last
    /// certified circle), once known.
    fallback_turns: Option<Vec<Choice>>,
    /// Locality-aware planning (`planner.local`, [`local`]).
    local: bool,
    /// For a planner of one part of the team ([`local`]): each of its UAVs' index in the team.
    team_index: Option<Vec<usize>>,
    /// For a planner of one part of the team: the UAVs whose paths are given (one candidate
    /// each), which its search and local improvement keep.
    frozen: Option<Vec<bool>>,
}

/// A candidate path with its terminal loiter circle.
#[derive(Clone, Debug)]
struct Cand {
    path: Candidate,
    loiter: Option<Loiter>,
    /// Worst-case SNR of the loiter circle at each node (linear), at the farthest point plus
    /// the certificate's deviation ([`Model::cert_deviation_m`]); 0 without a circle. Chords lie inside the circle, so they are covered too.
    cert_snr: Vec<f64>,
    /// The circle keeps (12) at every point: min distance − the certificate's deviation ≥ D_i
    /// for every node.
    cert_distance_ok: bool,
    /// How far the circle's chords (flown between slots) come inside it, m.
    sagitta_m: f64,
    /// Loitering from the interval's start.
    is_loiter: bool,
}

impl Rrt {
    /// The planner for `scenario`, with R, β, γ and the search budget from `[planner]`;
    /// validates the scenario.
    pub fn new(scenario: &Scenario) -> Result<Self, ScenarioError> {
        scenario.validate()?;
        let mut model = Model::planning(scenario);
        // Paths: every flown position within ρ of its plan, so two UAVs keep 2ρ more.
        model.set_deviation(scenario);
        model.d_safe_m += 2.0 * model.deviation_m;
        // Obstacles on every segment; the outage criterion by its Chernoff bound.
        model.check_obstacles = true;
        model.outage = scenario
            .eavesdropping
            .criterion
            .outage_max()
            .map(|max| crate::model::outage::OutageLimit { rician_k: scenario.channel.rician_k, max });
        Ok(Self {
            model,
            // Moving nodes: no local improvement (`polish`), so Algorithm 1's R.
            samples: if scenario.nodes.iter().any(|n| n.track.is_some()) {
                scenario.planner.tree.samples.max(scenario.planner.rrt.samples)
            } else {
                scenario.planner.rrt.samples
            },
            escalation_samples: scenario.planner.tree.samples,
            paths: scenario.planner.tree.paths,
            combinations: scenario.planner.tree.combinations,
            search_nodes: scenario.planner.rrt.search_nodes,
            polish: scenario.planner.rrt.polish,
            polish_window: scenario.planner.rrt.polish_window,
            primitives: scenario.planner.rrt.primitives,
            certified_turns: None,
            formation: None,
            transit: None,
            robust: scenario.planner.rrt.acceptance.is_robust(),
            fallback_turns: None,
            local: scenario.planner.rrt.local,
            team_index: None,
            frozen: None,
        })
    }

    fn cand(&self, i: usize, start: &UavState, path: Candidate, turn: Choice) -> Cand {
        let end = path.states.last().copied().unwrap_or(*start);
        let c = certificate::circle(&self.model, i, &end, turn, self.cert_rho());
        Cand {
            path,
            loiter: c.loiter,
            cert_snr: c.snr,
            cert_distance_ok: c.distance_ok,
            sagitta_m: c.sagitta_m,
            is_loiter: false,
        }
    }

    /// Under robust acceptance, the turn each UAV loiters when it misses the plan (the team
    /// memory, else the initial one); `None` otherwise.
    fn loiter_turns(&self, problem: &IntervalProblem<'_>) -> Option<Vec<Choice>> {
        self.robust.then(|| self.fallback_turns.clone().unwrap_or_else(|| self.initial_memory_of(problem).turns))
    }

    /// Whether UAV i, ending candidate `c`, can loiter from its end, turning `turn` (either way
    /// when `None`), clear of every obstacle to the end of the mission (O3), with the
    /// certificate's margin: from such an end some way of flying on always stays clear, so an
    /// uncertified plan never corners a UAV where an obstacle, moving or not, will reach it.
    fn ends_clear(&self, i: usize, c: &Cand, turn: Option<Choice>) -> bool {
        let m = &self.model;
        let kin = &m.kinematics[i];
        let Some(end) = c.path.states.last() else { return true };
        let (t0, t1) = m.cert_obstacle_window_s();
        let margin = self.cert_rho() + m.obstacle_margin_m;
        let both = [Choice::Minus, Choice::Plus];
        let turns = turn.as_ref().map_or(&both[..], std::slice::from_ref);
        Loiter::can_loiter_clear(kin, end, turns, &m.world, t0, t1, margin)
    }

    /// `sets` with only the candidates that end clear ([`Rrt::ends_clear`], turning `turns[i]`
    /// when given); `None` without obstacles, where every end is clear.
    fn clear_ending(&self, sets: &[Vec<Cand>], turns: Option<&[Choice]>) -> Option<Vec<Vec<Cand>>> {
        if !self.model.world.has_obstacles() {
            return None;
        }
        Some(
            sets.iter()
                .enumerate()
                .map(|(i, set)| {
                    set.iter()
                        .filter(|c| self.ends_clear(i, c, turns.and_then(|t| t.get(i).copied())))
                        .cloned()
                        .collect()
                })
                .collect(),
        )
    }

    /// Whether UAV i's path is given ([`Rrt::frozen`]).
    fn is_frozen(&self, i: usize) -> bool {
        self.frozen.as_ref().is_some_and(|f| f[i])
    }

    /// The turns of the circles the last plan ended on, when it ended certified.
    pub fn certified_turns(&self) -> Option<&[Choice]> {
        self.certified_turns.as_deref()
    }

    /// The deviation the terminal certificate covers ([`Model::cert_deviation_m`]).
    fn cert_rho(&self) -> f64 {
        self.model.cert_deviation_m
    }

    /// An upper bound on the SNR UAV `h` can give node j at slot l (index l·M + j), and on its
    /// worst-case circle SNR at node j: it closes at most one step per slot, and never comes
    /// nearer than the altitude band allows.
    fn reach_bounds(&self, h: usize, start: &UavState) -> (Vec<f64>, Vec<f64>) {
        let m = &self.model;
        let kin = &m.kinematics[h];
        let step = kin.step_m.hypot(kin.climb_m);
        let floor = |q: &Point| (kin.airspace.z_min_m - q[2]).max(0.0).max(q[2] - kin.airspace.z_max_m);
        let bound = |l: usize, q: &Point| {
            let d = (crate::model::distance(&start.position_m, q) - l as f64 * step).max(floor(q));
            if d > 0.0 { m.budget.snr_at_sq(d * d) } else { f64::INFINITY }
        };
        let slots: Vec<f64> = (1..=m.slots).flat_map(|l| m.nodes_at(l).iter().map(move |q| bound(l, q))).collect();
        let cert = m.nodes_at(m.slots).iter().map(|q| bound(m.slots, q)).collect();
        (slots, cert)
    }
}

/// One interval's candidate paths per UAV: what tree growth and path selection produce and
/// the combination search consumes.
#[derive(Clone, Debug)]
pub struct RrtCandidates {
    sets: Vec<Vec<Cand>>,
    /// The fingerprint of the problem's scenario, and its first step.
    of: (crate::model::fingerprint::Fingerprint, usize),
}

impl RrtCandidates {
    /// Candidates per UAV.
    pub fn sizes(&self) -> Vec<usize> {
        self.sets.iter().map(Vec::len).collect()
    }
}

impl Planner for Rrt {
    fn name(&self) -> &'static str {
        "rrt"
    }

    fn plan(&mut self, problem: &IntervalProblem<'_>, streams: &Streams) -> Result<IntervalPlan, PlanError> {
        problem.expect_scenario(self.name(), self.model.fingerprint)?;
        if self.model.needs_interval(problem.first_step) {
            self.model.set_interval(problem.first_step);
        }
        if let Some(plan) = self.plan_local(problem, streams) {
            return Ok(plan);
        }
        let sets = self.candidate_sets(problem, streams)?;
        if self.robust || self.samples >= self.escalation_samples {
            return self.choose(&sets, problem, streams);
        }
        // choose_plain, with the first trees' candidates dropped before larger trees are grown:
        // the two sets never need to be held at once.
        let plan = match self.search(&sets.sets, problem, true) {
            Some(plan) => plan,
            None => {
                drop(sets);
                self.escalated(problem, streams)
            }
        };
        Ok(self.settled(plan))
    }

    /// Forgets the turns certified at the end of the last plan, the formation and the transit.
    fn reset(&mut self) {
        self.certified_turns = None;
        self.formation = None;
        self.transit = None;
        self.fallback_turns = None;
    }
}

impl Rrt {
    /// Tree growth and path selection for every UAV, in parallel (each UAV has its own
    /// streams, so the result does not depend on the thread count); an error for a problem of
    /// another scenario than the planner's.
    pub fn candidate_sets(&self, problem: &IntervalProblem<'_>, streams: &Streams) -> Result<RrtCandidates, PlanError> {
        problem.expect_scenario(self.name(), self.model.fingerprint)?;
        Ok(self.candidate_sets_of(problem, streams, self.samples))
    }

    /// [`Rrt::candidate_sets`] with `samples` per tree. Each tree's samples come from its own
    /// stream in order, so a larger tree extends the smaller one.
    fn candidate_sets_of(&self, problem: &IntervalProblem<'_>, streams: &Streams, samples: usize) -> RrtCandidates {
        if self.model.needs_interval(problem.first_step) {
            let mut this = self.clone();
            this.model.set_interval(problem.first_step);
            return this.candidate_sets_of(problem, streams, samples);
        }
        let sets = self.sets_for(
            problem.start,
            problem.interval,
            &problem.thresholds_db(),
            problem.max_future_threshold_db(),
            streams,
            samples,
            None,
        );
        RrtCandidates { sets, of: (problem.fingerprint(), problem.first_step) }
    }

    /// Every UAV's candidates from `start` in interval `k`, with trees of `samples`; a UAV with
    /// a `given` candidate has that one alone.
    #[allow(clippy::too_many_arguments)]
    fn sets_for(
        &self,
        start: &[UavState],
        k: usize,
        thresholds: &[f64],
        cert_db: f64,
        streams: &Streams,
        samples: usize,
        given: Option<&[Option<Cand>]>,
    ) -> Vec<Vec<Cand>> {
        let n = self.model.uav_count();
        let bounds: Vec<(Vec<f64>, Vec<f64>)> = (0..n).map(|h| self.reach_bounds(h, &start[h])).collect();
        (0..n)
            .into_par_iter()
            .map(|i| {
                if let Some(Some(c)) = given.map(|g| &g[i]) {
                    return vec![c.clone()];
                }
                // From what the UAVs outside the model add at least.
                let m_nodes = self.model.nodes.len();
                let background = |len: usize| (0..len).map(|e| self.model.background_snr(e % m_nodes)).collect();
                let mut others: (Vec<f64>, Vec<f64>) = (background(bounds[0].0.len()), background(bounds[0].1.len()));
                for (_, b) in bounds.iter().enumerate().filter(|(h, _)| *h != i) {
                    others.0.iter_mut().zip(&b.0).for_each(|(o, x)| *o += x);
                    others.1.iter_mut().zip(&b.1).for_each(|(o, x)| *o += x);
                }
                self.candidates_for(i, &start[i], &others, thresholds, cert_db, k, streams, samples)
            })
            .collect()
    }

    /// The combination search over `sets`, then the fallback; with `planner.robust`, the
    /// robust acceptance first ([`robust`]). An error for a problem of another scenario than the
    /// planner's, or for candidates of another problem.
    pub fn choose(
        &mut self,
        sets: &RrtCandidates,
        problem: &IntervalProblem<'_>,
        streams: &Streams,
    ) -> Result<IntervalPlan, PlanError> {
        problem.expect_scenario(self.name(), self.model.fingerprint)?;
        problem.expect_candidates(self.name(), sets.of)?;
        if self.model.needs_interval(problem.first_step) {
            self.model.set_interval(problem.first_step);
        }
        let plan = if self.robust {
            robust::choose(self, &sets.sets, problem, streams)
        } else {
            self.choose_plain(&sets.sets, problem, streams)
        };
        Ok(self.settled(plan))
    }

    /// `plan` as reported: predicted node tracks prove nothing, so a plan certified against
    /// them is only feasible.
    fn settled(&self, mut plan: IntervalPlan) -> IntervalPlan {
        let uncertain = !self.model.world.tracks_known && self.model.world.has_moving_nodes();
        if uncertain && plan.status == PlanStatus::Feasible {
            plan.status = PlanStatus::FeasibleUncertified;
            plan.certification = super::Certification::None;
        }
        plan
    }

    /// The combination search of plain `rrt`: certified; if none, certified again over trees
    /// grown to `planner.samples` (when that is more than `rrt_samples`); then uncertified;
    /// then the transit or the fallback.
    fn choose_plain(&mut self, sets: &[Vec<Cand>], problem: &IntervalProblem<'_>, streams: &Streams) -> IntervalPlan {
        if let Some(plan) = self.search(sets, problem, true) {
            return plan;
        }
        if self.samples < self.escalation_samples {
            return self.escalated(problem, streams);
        }
        self.uncertified(sets, problem, streams)
    }

    /// [`Rrt::choose_plain`] after its first search: over trees grown to `planner.samples`,
    /// certified, then uncertified, then the transit or the fallback.
    fn escalated(&mut self, problem: &IntervalProblem<'_>, streams: &Streams) -> IntervalPlan {
        let grown = self.candidate_sets_of(problem, streams, self.escalation_samples);
        if let Some(plan) = self.search(&grown.sets, problem, true) {
            return plan;
        }
        self.uncertified(&grown.sets, problem, streams)
    }

    /// The uncertified search, then the transit, then the fallback.
    fn uncertified(&mut self, sets: &[Vec<Cand>], problem: &IntervalProblem<'_>, streams: &Streams) -> IntervalPlan {
        if let Some(plan) = self.search(sets, problem, false) {
            return plan;
        }
        self.certified_turns = None;
        let thresholds = problem.thresholds_db();
        // Nothing feasible within reach: fly towards the target formation, if there is one.
        if let Some(plan) = self.ingress(problem, &thresholds) {
            return plan;
        }
        self.fallback(sets, &thresholds, problem.interval, streams)
    }

    /// The horizons a certificate is tried at, longest first: H..=1 with moving nodes (whose
    /// windows grow with h), else 1 alone (loiter circles then hear the nodes for ever).
    fn horizons(&self) -> Vec<usize> {
        if self.model.world.has_moving_nodes() {
            (1..=self.model.cert_intervals.max(1)).rev().collect()
        } else {
            vec![1]
        }
    }

    /// `sets` with each candidate's circle certified again at the model's current horizon.
    fn recertified(&self, sets: &[Vec<Cand>], start: &[UavState]) -> Vec<Vec<Cand>> {
        sets.iter()
            .enumerate()
            .map(|(i, set)| {
                set.iter()
                    .map(|c| {
                        let turn = c.loiter.map_or(Choice::Plus, |l| l.turn);
                        Cand { is_loiter: c.is_loiter, ..self.cand(i, &start[i], c.path.clone(), turn) }
                    })
                    .collect()
            })
            .collect()
    }

    /// The exact combination search over `sets`, certified at the longest horizon it can be
    /// ([`Rrt::horizons`]) or not certified, then the local improvement of what it finds.
    fn search(&mut self, sets: &[Vec<Cand>], problem: &IntervalProblem<'_>, certify: bool) -> Option<IntervalPlan> {
        if !certify {
            return self.search_at(sets, problem, false);
        }
        for h in self.horizons() {
            self.model.cert_horizon = h;
            let plan = if h == 1 {
                self.search_at(sets, problem, true)
            } else {
                let sets = self.recertified(sets, problem.start);
                self.search_at(&sets, problem, true)
            };
            self.model.cert_horizon = 1;
            if plan.is_some() {
                return plan;
            }
        }
        None
    }

    /// [`Rrt::search`] at the model's current horizon.
    fn search_at(&mut self, sets: &[Vec<Cand>], problem: &IntervalProblem<'_>, certify: bool) -> Option<IntervalPlan> {
        let thresholds = problem.thresholds_db();
        let cert_db = problem.max_future_threshold_db();
        // An uncertified plan among obstacles still ends where each UAV can loiter clear of them
        // (the way it will be remembered, under robust acceptance).
        let turns = if certify { None } else { self.loiter_turns(problem) };
        let chosen = self.search_chosen(sets, problem.start, &thresholds, cert_db, certify, turns.as_deref())?;
        Some(self.adopt(&chosen, &thresholds, certify))
    }

    /// The combination the search finds over `sets` from `start`, improved by [`polish`];
    /// uncertified ones among obstacles end where each UAV can loiter clear of them, turning
    /// `turns[i]` when given.
    fn search_chosen(
        &self,
        sets: &[Vec<Cand>],
        start: &[UavState],
        thresholds: &[f64],
        cert_db: f64,
        certify: bool,
        turns: Option<&[Choice]>,
    ) -> Option<Vec<Cand>> {
        let clear = if certify { None } else { self.clear_ending(sets, turns) };
        let sets = clear.as_deref().unwrap_or(sets);
        let n = self.model.uav_count();
        let mut search = CombinationSearch::new(&self.model, sets, thresholds, cert_db, certify, self.search_nodes);
        if certify {
            // The all-loiter plan is certified whenever the last plan was: start from it,
            // so the guarantee does not depend on the search budget.
            let mut tries: Vec<Vec<Choice>> = self.certified_turns.iter().cloned().collect();
            tries.push(vec![Choice::Minus; n]);
            tries.push(vec![Choice::Plus; n]);
            for turns in tries {
                let chosen: Option<Vec<usize>> = sets
                    .iter()
                    .zip(&turns)
                    .enumerate()
                    .map(|(i, (set, t))| match self.is_frozen(i) {
                        true => Some(0),
                        false => set.iter().position(|c| c.is_loiter && c.loiter.is_some_and(|l| l.turn == *t)),
                    })
                    .collect();
                if let Some(chosen) = chosen
                    && search.try_incumbent(&chosen)
                {
                    break;
                }
            }
        }
        search.run();
        let (_, chosen) = search.best?;
        let mut chosen: Vec<Cand> = chosen.iter().zip(sets).map(|(&c, s)| s[c].clone()).collect();
        let unpolished = clear.is_some().then(|| chosen.clone());
        self.polish(&mut chosen, start, thresholds, cert_db, certify, self.polish, None);
        if let Some(before) = unpolished
            && !chosen.iter().enumerate().all(|(i, c)| self.ends_clear(i, c, turns.and_then(|t| t.get(i).copied())))
        {
            chosen = before;
        }
        Some(chosen)
    }

    /// The plan of a chosen combination (certified when `certify`), remembered as the last one.
    fn adopt(&mut self, chosen: &[Cand], thresholds: &[f64], certify: bool) -> IntervalPlan {
        self.certified_turns =
            certify.then(|| chosen.iter().map(|c| c.loiter.map_or(Choice::Plus, |l| l.turn)).collect());
        if certify {
            self.transit = None;
        }
        let status = if certify { PlanStatus::Feasible } else { PlanStatus::FeasibleUncertified };
        let picks: Vec<&Candidate> = chosen.iter().map(|c| &c.path).collect();
        let mut plan = plan_of(&picks, &score(&self.model, thresholds, &picks), status);
        if certify {
            plan.certification = certificate::certification(&self.model);
        }
        plan
    }

    /// A transit towards the target formation ([`ingress`]), or `None` when no certified
    /// formation exists. The formation's slack covers a UAV that arrives within half a step of
    /// its circle ([`crate::plan::formation::arrival_slack_m`]), so that a certified plan is
    /// within reach when the transit arrives.
    fn ingress(&mut self, problem: &IntervalProblem<'_>, thresholds: &[f64]) -> Option<IntervalPlan> {
        // Under the outage criterion the formation meets its sufficient mean condition (O7).
        let cert_db = problem.max_future_threshold_db() + crate::plan::formation::outage_margin_db(&self.model);
        // Moving nodes: the formation of this interval's next one.
        if self.formation.as_ref().is_none_or(|(c, _)| c.to_bits() != cert_db.to_bits())
            || self.model.world.has_moving_nodes()
        {
            let opts = crate::plan::formation::FormationSearch {
                slack_m: crate::plan::formation::arrival_slack_m(&self.model),
                ..Default::default()
            };
            let found = crate::plan::formation::search_with(problem.scenario, &self.model, cert_db, &opts)
                .filter(crate::plan::formation::Formation::is_certified);
            self.formation = Some((cert_db, found));
            self.transit = None;
        }
        let formation = self.formation.as_ref()?.1.as_ref()?;
        // Under robust acceptance a UAV that misses the plan loiters its remembered turn.
        let loiter_turns = self.loiter_turns(problem);
        let targets = self.transit.get_or_insert_with(|| ingress::assign(&self.model, problem.start, formation));
        let lower_bound_s = ingress::team_arrival_lower_bound_s(&self.model, problem.start, targets);
        let ingress::Transit { paths, eta_s, trouble } =
            ingress::transit(&self.model, problem.start, targets, loiter_turns.as_deref());
        let picks: Vec<&Candidate> = paths.iter().collect();
        let status = trouble.map_or(PlanStatus::Ingress { eta_s }, PlanStatus::Infeasible);
        let mut plan = plan_of(&picks, &score(&self.model, thresholds, &picks), status);
        plan.ingress = Some(super::IngressReport { targets: targets.circles.clone(), lower_bound_s, eta_s });
        Some(plan)
    }
    /// No feasible combination among the candidates: the one with the smallest shortfall.
    fn fallback(&self, sets: &[Vec<Cand>], thresholds: &[f64], interval: usize, streams: &Streams) -> IntervalPlan {
        let n = sets.len();
        let mut tries: Vec<Vec<usize>> = Vec::new();
        // Loitering from the start, then the greedy pick (each UAV's largest (9)), then γ draws.
        tries.push(sets.iter().map(|s| s.iter().position(|c| c.is_loiter).unwrap_or(0)).collect());
        tries.push(vec![0; n]);
        let mut rng = streams.rng(Purpose::Combination, interval, 0);
        for _ in 0..self.combinations {
            tries.push(sets.iter().map(|s| rng.random_range(0..s.len())).collect());
        }
        let scored: Vec<Score> = tries
            .iter()
            .map(|chosen| {
                let picks: Vec<&Candidate> = chosen.iter().zip(sets).map(|(&c, s)| &s[c].path).collect();
                score_checked(&self.model, thresholds, &picks, Checks::CONTINUOUS)
            })
            .collect();
        let any_10 = scored.iter().any(Score::meets_eavesdropping);
        let any_11 = scored.iter().any(Score::meets_safety);
        let mut t = 0;
        for (u, sc) in scored.iter().enumerate().skip(1) {
            if sc.fallback_cmp(&scored[t]).is_gt() {
                t = u;
            }
        }
        let cause = (0..n)
            .find(|&i| sets[i].iter().all(|c| c.path.mean_distance_margin_m < 0.0))
            .map(|uav| Infeasibility::MeanDistance { uav })
            .unwrap_or(if !any_10 {
                Infeasibility::Eavesdropping
            } else if !any_11 {
                Infeasibility::Safety
            } else {
                Infeasibility::EavesdroppingOrSafety
            });
        let picks: Vec<&Candidate> = tries[t].iter().zip(sets).map(|(&c, s)| &s[c].path).collect();
        plan_of(&picks, &score(&self.model, thresholds, &picks), PlanStatus::Infeasible(cause))
    }
}

#[cfg(test)]
mod tests;
