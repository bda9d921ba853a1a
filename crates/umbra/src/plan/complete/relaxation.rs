//! Per-UAV relaxations of an interval's search, and their Lagrangian dual.
//!
//! For each UAV, the largest (9) it can earn alone, keeping (12), the obstacles and, of (10),
//! the share that the other UAVs cannot supply even at their closest. Every plan the team search
//! accepts gives each UAV at most its relaxation's value, so these values bound the team
//! search's subtrees. Pricing the team's (10) (per slot and node, and on the terminal circles)
//! with multipliers w ≥ 0 gives the Lagrangian bound Σ_i V_i(w) − Σ w·C on the whole team's
//! (9); a projected subgradient step with Polyak's step length lowers it. Each UAV's priced
//! optimum, flown together, is offered to the caller as a team plan. The derivation is in
//! `docs/complete.md`.

use super::bounds::{BOUND_SLACK, relaxed_tie, vertical_gap};
use super::certified::Terminal;
use super::search::{ControlSearch, Rules};
use crate::model::channel::{db_to_linear, linear_to_db};
use crate::model::dynamics::{Choice, Control, UavState};
use crate::model::{Model, Point};
use crate::plan::candidates::Candidate;
use crate::plan::certificate::{self, CERT_SLACK};
use crate::scenario::SearchSettings;
use std::time::Instant;

/// A priced round starts only with at least this many nodes per UAV left.
const MIN_ROUND_NODES: u64 = 1000;

/// The relaxations' bounds: on each UAV's own (9), on the team's (9), and the nodes spent.
#[derive(Clone, Debug)]
pub(super) struct Relaxed {
    pub(super) bounds: Vec<f64>,
    pub(super) team_bound: f64,
    pub(super) nodes: u64,
}

impl Relaxed {
    fn none(n: usize) -> Self {
        Self { bounds: vec![f64::INFINITY; n], team_bound: f64::INFINITY, nodes: 0 }
    }
}

/// A plan the relaxations start from: each UAV's controls and own (9), and, when plans are
/// certified, its circle's loiter turn.
#[derive(Clone, Copy, Debug)]
pub(super) struct Incumbent<'a> {
    pub(super) controls: &'a [Vec<Control>],
    pub(super) own: &'a [f64],
    pub(super) turns: Option<&'a [Choice]>,
}

/// A team plan offered by the relaxations (level-major controls, loiter turns when certified);
/// the caller answers with its (9) if the team can fly it, meeting (10)–(12) (and certified).
pub(super) type Offer<'a> = dyn FnMut(&[Control], &[Choice]) -> Option<f64> + 'a;

/// An upper bound on the SNR that UAV `h`, starting at `start`, can have at node `q` after
/// `moves` slots: at the smallest distance it can reach, Vτ per slot horizontally and Wτ
/// vertically within its altitude band.
fn reachable_snr(m: &Model, h: usize, start: &UavState, q: &Point, moves: usize) -> f64 {
    let kin = &m.kinematics[h];
    let t = moves as f64;
    let [x, y, z] = start.position_m;
    let horizontal = (((x - q[0]).powi(2) + (y - q[1]).powi(2)).sqrt() - t * kin.step_m).max(0.0);
    let vertical = vertical_gap(kin, z, t * kin.climb_m, q[2]);
    // Shrunk a little for the rounding of the positions the search computes.
    m.budget.snr_at_sq((horizontal * horizontal + vertical * vertical) * (1.0 - BOUND_SLACK))
}

/// The threshold (dB) that one UAV must meet alone so that the team's sum can reach `need`
/// (linear) when every other UAV gives its largest term, `others` in all: −∞ when they can
/// supply it.
fn own_share_db(need: f64, others: f64) -> f64 {
    // The team's sums are rounded: the share is lowered by a rounding of `need`, not of itself.
    let own = need * (1.0 - BOUND_SLACK) - others;
    if own > 0.0 { linear_to_db(own) } else { f64::NEG_INFINITY }
}

/// Multipliers (or their subgradient): per slot and node (index l·M + j) on the terms of (3),
/// and per node on the circles' worst-case terms (empty when plans are not certified).
type Prices = (Vec<f64>, Vec<f64>);

/// One UAV's plan in the relaxations: controls, circle turn, own (9), its terms of (3) per slot
/// and node and its circle's worst-case term per node.
#[derive(Clone, Debug)]
struct Path {
    controls: Vec<Control>,
    turn: Choice,
    own: f64,
    snr: Vec<f64>,
    circle_snr: Vec<f64>,
}

/// The relaxations of one interval's problem.
pub(super) struct Relaxation<'a> {
    m: &'a Model,
    start: &'a [UavState],
    thresholds: &'a [f64],
    certify: Option<(f64, f64)>,
    deadline: Option<Instant>,
    /// Per UAV, its own threshold of (10) per slot and node (dB), and on its circle per node.
    shares: Vec<Vec<f64>>,
    circle_shares: Vec<Vec<f64>>,
    progress: crate::plan::PlanProgress,
    /// `relaxation_share`, `dual_rounds` and `dual_step` (the budget's share, the most priced
    /// rounds, the first round's fraction of Polyak's step).
    settings: SearchSettings,
}

impl<'a> Relaxation<'a> {
    /// The relaxations of the team starting at `start`; `certify`: the certificate's threshold
    /// (dB) and deviation (m) when plans must end on certified circles.
    pub(super) fn new(
        m: &'a Model,
        start: &'a [UavState],
        thresholds: &'a [f64],
        certify: Option<(f64, f64)>,
        deadline: Option<Instant>,
    ) -> Self {
        let n = start.len();
        let (mm, slots) = (m.nodes.len(), m.slots);
        // reach[(h·L + l)·M + j]: UAV h's largest term of (3) at node j in slot l + 1.
        let mut reach = vec![0.0; n * slots * mm];
        for (h, st) in start.iter().enumerate() {
            for l in 0..slots {
                for (j, q) in m.nodes.iter().enumerate() {
                    reach[(h * slots + l) * mm + j] = reachable_snr(m, h, st, q, l + 1);
                }
            }
        }
        let others = |i: usize, l: usize, j: usize| -> f64 {
            (0..n).filter(|&h| h != i).map(|h| reach[(h * slots + l) * mm + j]).sum()
        };
        let shares = (0..n)
            .map(|i| {
                (0..slots * mm)
                    .map(|k| {
                        let c = thresholds.get(k / mm).map_or(0.0, |&c| db_to_linear(c));
                        own_share_db(c, others(i, k / mm, k % mm)) // (10), UAV i's share
                    })
                    .collect()
            })
            .collect();
        // On the circles, the others' worst case is at most their term at slot L.
        let circle_shares = (0..n)
            .map(|i| match certify {
                Some((cert_db, _)) => {
                    let need = db_to_linear(cert_db + CERT_SLACK);
                    (0..mm).map(|j| own_share_db(need, others(i, slots - 1, j)) - CERT_SLACK).collect()
                }
                None => Vec::new(),
            })
            .collect();
        Self {
            m,
            start,
            thresholds,
            certify,
            deadline,
            shares,
            circle_shares,
            progress: Default::default(),
            settings: SearchSettings::default(),
        }
    }

    /// The relaxations with `settings`' share of the budget, rounds and step.
    pub(super) fn with_settings(mut self, settings: SearchSettings) -> Self {
        self.settings = settings;
        self
    }

    /// The relaxations, reporting their expansions to `progress` against the interval's budget.
    pub(super) fn with_progress(mut self, progress: crate::plan::PlanProgress) -> Self {
        self.progress = progress;
        self
    }

    /// The relaxations and their dual for a team of two or more UAVs, within their share of the
    /// interval's `budget` (nothing for a lone UAV: its relaxation is its search), from
    /// `incumbent`, offering each round's plans. Relaxations that do not finish still bound
    /// by their open bounds.
    pub(super) fn bounds(&self, incumbent: Option<Incumbent<'_>>, budget: u64, offer: &mut Offer<'_>) -> Relaxed {
        let n = self.start.len();
        if n < 2 || self.settings.relaxation_share == 0.0 {
            return Relaxed::none(n);
        }
        self.run(incumbent, (budget as f64 * self.settings.relaxation_share) as u64, budget, offer)
    }

    /// UAV i's relaxation, priced by `prices` (empty: unpriced), from the value `from`.
    /// `done`: expansions so far in the interval, of `total`.
    fn solve(
        &self,
        i: usize,
        prices: &Prices,
        from: f64,
        budget: u64,
        done: u64,
        total: u64,
    ) -> super::search::Outcome {
        let team = [i];
        let mut search = ControlSearch::new(self.m, &team, &self.start[i..=i], self.thresholds, Rules::ALL)
            .with_node_thresholds(self.shares[i].clone())
            .with_progress_after(self.progress.clone(), done, total);
        if let Some((_, rho)) = self.certify {
            search = search.with_terminal(Terminal::per_node(self.circle_shares[i].clone(), rho));
        }
        if !prices.0.is_empty() {
            search = search.with_prices(prices.0.clone(), prices.1.clone());
        }
        search.run(from, budget, self.deadline)
    }

    /// UAV i flying `controls` (with circle turn `turn`): its own (9) and terms of (3).
    fn path(&self, i: usize, controls: Vec<Control>, turn: Choice) -> Path {
        let kin = &self.m.kinematics[i];
        let mut state = self.start[i];
        let mut states = Vec::with_capacity(controls.len());
        for &c in &controls {
            state = kin.step(&state, c).unwrap_or(state);
            states.push(state);
        }
        let snr =
            states.iter().flat_map(|s| self.m.nodes.iter().map(|q| self.m.budget.snr(&s.position_m, q))).collect();
        let circle_snr = match (self.certify, states.last()) {
            (Some((_, rho)), Some(end)) => certificate::circle(self.m, i, end, turn, rho).snr,
            _ => Vec::new(),
        };
        let own = Candidate::new(self.m, i, &self.start[i], states, controls.clone()).objective;
        Path { controls, turn, own, snr, circle_snr }
    }

    /// A path's priced value: own (9) plus the priced terms of (3).
    fn priced(path: &Path, prices: &Prices) -> f64 {
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        path.own + dot(&path.snr, &prices.0) + dot(&path.circle_snr, &prices.1)
    }

    fn run(&self, incumbent: Option<Incumbent<'_>>, budget: u64, total: u64, offer: &mut Offer<'_>) -> Relaxed {
        let n = self.start.len();
        let (mm, slots) = (self.m.nodes.len(), self.m.slots);
        let mut out = Relaxed::none(n);
        // The unpriced round may spend the whole budget; priced rounds what it leaves.
        let per_solve = (budget / n as u64).max(1);
        let mut lower = f64::NEG_INFINITY; // the best team plan known
        if let Some(inc) = incumbent {
            lower = inc.own.iter().sum();
        }
        let mut paths: Vec<Option<Path>> = (0..n)
            .map(|i| {
                incumbent.map(|inc| self.path(i, inc.controls[i].clone(), inc.turns.map_or(Choice::Zero, |t| t[i])))
            })
            .collect();
        // The team's thresholds as linear ratios, lowered for rounding, per slot and node.
        let need: Vec<f64> = (0..slots * mm)
            .map(|k| self.thresholds.get(k / mm).map_or(0.0, |&c| db_to_linear(c)) * (1.0 - BOUND_SLACK))
            .collect();
        let circle_need = match self.certify {
            Some((cert_db, _)) => vec![db_to_linear(cert_db + CERT_SLACK) * (1.0 - BOUND_SLACK); mm],
            None => Vec::new(),
        };
        let mut prices: Prices = (Vec::new(), Vec::new());
        // Polyak's step towards `lower`, scaled; a round that does not lower the bound goes back
        // to the best multipliers with half the step.
        let mut step_scale = self.settings.dual_step;
        // The lowest bound so far, its multipliers and their subgradient.
        let mut best: Option<(f64, Prices, Prices)> = None;
        for round in 0..=self.settings.dual_rounds as usize {
            if round > 0 && budget.saturating_sub(out.nodes) < MIN_ROUND_NODES * n as u64 {
                break;
            }
            let mut dual = 0.0;
            let mut finished = true;
            for (i, path) in paths.iter_mut().enumerate() {
                let from = path.as_ref().map_or(f64::NEG_INFINITY, |p| Self::priced(p, &prices));
                // What is left, shared with the UAVs still to solve in this round.
                let left = budget.saturating_sub(out.nodes) / (n - i) as u64;
                let r = self.solve(i, &prices, from, per_solve.min(left).max(1), out.nodes, total);
                out.nodes += r.nodes;
                finished &= r.complete;
                let value = if r.complete { r.value } else { r.value.max(r.open_bound) };
                let value = if value.is_finite() { value * (1.0 + BOUND_SLACK) + 1e-12 } else { value };
                dual += value;
                if round == 0 {
                    out.bounds[i] = value;
                }
                if let Some(controls) = r.best {
                    *path = Some(self.path(i, controls, r.turns.map_or(Choice::Zero, |t| t[0])));
                }
            }
            // Σ_i V_i(w) − Σ w·C bounds the team's (9) for every w ≥ 0.
            let priced_need: f64 = prices.0.iter().zip(&need).map(|(w, c)| w * c).sum::<f64>()
                + prices.1.iter().zip(&circle_need).map(|(w, c)| w * c).sum::<f64>();
            let bound = dual - priced_need;
            out.team_bound = out.team_bound.min(bound);
            let Some(all) = paths.iter().cloned().collect::<Option<Vec<Path>>>() else { break };
            let controls: Vec<Control> = (0..slots).flat_map(|l| all.iter().map(move |p| p.controls[l])).collect();
            let turns: Vec<Choice> = all.iter().map(|p| p.turn).collect();
            if let Some(v) = offer(&controls, &turns) {
                lower = lower.max(v);
            }
            if !lower.is_finite() || out.team_bound <= lower + relaxed_tie(lower, all.len()) {
                break; // proven, or nothing to aim at
            }
            if round > 0 && !finished {
                break; // priced rounds do not fit: the team search gets the rest
            }
            // Projected subgradient: the team's slack of each priced constraint, where it can move w.
            let mut g: Vec<f64> =
                (0..slots * mm).map(|k| all.iter().map(|p| p.snr[k]).sum::<f64>() - need[k]).collect();
            let mut gc: Vec<f64> = (0..circle_need.len())
                .map(|j| all.iter().map(|p| p.circle_snr[j]).sum::<f64>() - circle_need[j])
                .collect();
            if prices.0.is_empty() {
                prices = (vec![0.0; slots * mm], vec![0.0; circle_need.len()]);
            }
            for (gk, wk) in g.iter_mut().zip(&prices.0).chain(gc.iter_mut().zip(&prices.1)) {
                if *wk <= 0.0 && *gk > 0.0 {
                    *gk = 0.0;
                }
            }
            match &best {
                Some((b, ..)) if bound >= *b => step_scale *= 0.5,
                _ => best = Some((bound, prices.clone(), (g, gc))),
            }
            let Some((b, from, (g, gc))) = &best else { break };
            let norm: f64 = g.iter().chain(gc).map(|x| x * x).sum();
            if norm == 0.0 {
                break; // every priced constraint is met with w·slack = 0: the bound is the dual's
            }
            let theta = step_scale * (b - lower) / norm;
            prices = from.clone();
            for (w, gk) in prices.0.iter_mut().zip(g).chain(prices.1.iter_mut().zip(gc)) {
                *w = (*w - theta * gk).max(0.0);
            }
        }
        out
    }
}

#[cfg(test)]
#[path = "relaxation_tests.rs"]
mod tests;
