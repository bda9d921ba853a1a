//! Locality-aware planning (`planner.local`): an interval planned by parts of the team, each
//! part against its neighbours only, and the parts joined exactly.
//!
//! **Reach.** Within one interval UAV i stays within e_i = L·s_i + 2·r_i of its start, its
//! terminal circle included (s_i the longest step of (13), r_i its circle's radius). So:
//!
//! - two UAVs whose starts are farther apart than g_ih = e_i + e_h + r_i + r_h + d_safe + 2ρ
//!   (plus a metre) cannot break (11), in the interval nor on their circles with the
//!   certificate's margins;
//! - UAV i's SNR at node j, at every slot and on every point of its circle, is at least w_ij,
//!   the SNR at d_ij + e_i + 2ρ (d_ij from its start), whatever it flies, and at most u_ij, the
//!   SNR at d_ij − e_i (no nearer than the altitude band allows);
//! - UAV i keeps D_i from node j whatever it flies when d_ij − e_i − 2ρ exceeds D_i by a metre.
//!
//! UAV i is *relevant* to node j when u_ij ≥ [`RELEVANT`]·C or (12) is not certain.
//!
//! **Parts.** The starts are binned into square cells of side g = max g_ih from the team's
//! south-west corner, and the cells coloured by the parity of their column and row. Cells of one
//! colour are at least g apart, so no pair of UAVs in two of them can meet. The colours are
//! planned one after another (in a fixed order), and the cells of a colour in parallel. A cell is
//! planned as a team of its own UAVs, over the nodes they are relevant to, with:
//!
//! - the UAVs within g_ih of its UAVs, from other cells, flying what they fly now: their plan
//!   when their cell was planned before, else their loiter from the start (the circle certified
//!   last), which is what their own search starts from when their turn comes;
//! - at its nodes, every UAV counted exactly when its path is fixed by now (this cell's UAVs and
//!   those of cells planned before), and at w_ij otherwise (cells of this colour, planned at the
//!   same time, and cells still to come), which holds whatever they fly.
//!
//! A cell's search starts from its UAVs loitering, as the whole team's does; a cell that finds
//! no certified plan loiters. Every UAV's trees come from its own random streams, so the plan
//! does not depend on the thread count.
//!
//! **The join is exact.** A node's (10) was checked by the last cell to plan with it, with every
//! other UAV at its final path or below it; pairs in one cell or neighbouring cells were checked
//! by the later of the two; pairs farther apart cannot meet; (12) holds for a UAV's own nodes by
//! its plan and for the others by reach. The joined plan is then checked again on the whole team,
//! exactly as the whole-team search checks a combination: (10) at every instant and on every
//! circle point at every node, (12), obstacles and the circles of every UAV, and (11) for every
//! pair within reach. If it fails, the team loiters, which is checked the same way (and is
//! certified whenever the last plan was); failing that, the interval is planned as one team.
//! So the induction of certified plans holds for the joined plan with the same proof.
//!
//! A part's planning objective counts the nodes its UAVs are relevant to exactly and every other
//! node by [`FarField`]'s estimate; the reported (9) counts every node exactly. A team of fewer
//! than [`MIN_TEAM`] UAVs, a team where some cell's part holds more than three quarters of it (a
//! dense team gains nothing from parts), and problems whose checks couple every UAV (robust
//! acceptance, the outage criterion, moving nodes) are planned as one team.

use super::{Cand, Rrt};
use crate::model::channel::db_to_linear;
use crate::model::disguise::FarField;
use crate::model::dynamics::{Choice, Control, UavState};
use crate::model::loiter::Loiter;
use crate::model::{Background, Model, distance};
use crate::plan::candidates::Candidate;
use crate::plan::{IntervalPlan, IntervalProblem};
use crate::rng::Streams;
use rayon::prelude::*;
use std::collections::BTreeMap;

/// Teams smaller than this plan as one: their whole-team search is as cheap as the parts'.
pub(crate) const MIN_TEAM: usize = 16;

/// A UAV is relevant to a node where its SNR can reach this fraction of C.
pub(crate) const RELEVANT: f64 = 0.25;

/// What the team's reach gives for one interval ([module docs](self)).
pub(crate) struct Layout {
    /// Per UAV: e_i and r_i, m.
    reach: Vec<(f64, f64)>,
    /// The cells of side g by (column, row), each with its UAVs in team order.
    cells: BTreeMap<(i64, i64), Vec<usize>>,
    /// Each UAV's cell.
    cell_of: Vec<(i64, i64)>,
    /// Per UAV: the nodes it is relevant to, in increasing index.
    relevant: Vec<Vec<usize>>,
    /// w_ij at index i·M + j, and Σ_i w_ij per node.
    lower: Vec<f64>,
    lower_sum: Vec<f64>,
}

impl Layout {
    /// The layout of a team starting at `start`, for thresholds of at least `c_linear`; `None`
    /// when some UAV has no loiter circle (nothing can then be certified).
    pub(crate) fn of(m: &Model, start: &[UavState], c_linear: f64) -> Option<Self> {
        let (n, nodes) = (m.uav_count(), m.nodes.len());
        let rho = m.deviation_m;
        let slots = m.slots as f64;
        let reach: Vec<(f64, f64)> = m
            .kinematics
            .iter()
            .map(|k| {
                let half = (0.5 * k.turn_rad).sin().abs();
                (half >= 1e-6).then(|| {
                    let r = k.step_m / (2.0 * half);
                    (slots * k.step_m.hypot(k.climb_m) + 2.0 * r, r)
                })
            })
            .collect::<Option<_>>()?;
        let rows: Vec<(Vec<f64>, Vec<usize>)> = (0..n)
            .into_par_iter()
            .map(|i| {
                let (e, _) = reach[i];
                let kin = &m.kinematics[i];
                let p = &start[i].position_m;
                let mut relevant = Vec::new();
                let lower = m
                    .nodes
                    .iter()
                    .enumerate()
                    .map(|(j, q)| {
                        let d = distance(p, q);
                        let floor = (kin.airspace.z_min_m - q[2]).max(0.0).max(q[2] - kin.airspace.z_max_m);
                        let near = (d - e).max(floor);
                        let upper = if near > 0.0 { m.budget.snr_at_sq(near * near) } else { f64::INFINITY };
                        let keeps_12 = d - e - 2.0 * rho > m.mean_distance_min_m[i] + 1.0;
                        if upper >= RELEVANT * c_linear || !keeps_12 {
                            relevant.push(j);
                        }
                        m.budget.snr_at_sq((d + e + 2.0 * rho).powi(2))
                    })
                    .collect();
                (lower, relevant)
            })
            .collect();
        let (lower_rows, mut relevant): (Vec<Vec<f64>>, Vec<Vec<usize>>) = rows.into_iter().unzip();
        // A node nobody is relevant to: the nearest UAV, by its reach, takes it.
        let mut heard = vec![false; nodes];
        relevant.iter().flatten().for_each(|&j| heard[j] = true);
        for j in (0..nodes).filter(|&j| !heard[j]) {
            let gap = |i: usize| distance(&start[i].position_m, &m.nodes[j]) - reach[i].0;
            if let Some(i) = (0..n).min_by(|&a, &b| gap(a).total_cmp(&gap(b)).then(a.cmp(&b))) {
                let at = relevant[i].partition_point(|&k| k < j);
                relevant[i].insert(at, j);
            }
        }
        let lower: Vec<f64> = lower_rows.into_iter().flatten().collect();
        let lower_sum = (0..nodes).map(|j| (0..n).map(|i| lower[i * nodes + j]).sum()).collect();
        let (e_max, r_max) = reach.iter().fold((0.0f64, 0.0f64), |(e, r), &(a, b)| (e.max(a), r.max(b)));
        let side_m = 2.0 * (e_max + r_max) + m.d_safe_m + 2.0 * rho + 1.0;
        let x0 = start.iter().map(|s| s.position_m[0]).fold(f64::INFINITY, f64::min);
        let y0 = start.iter().map(|s| s.position_m[1]).fold(f64::INFINITY, f64::min);
        let cell_of: Vec<(i64, i64)> = start
            .iter()
            .map(|s| {
                let [x, y, _] = s.position_m;
                (((x - x0) / side_m).floor() as i64, ((y - y0) / side_m).floor() as i64)
            })
            .collect();
        let mut cells: BTreeMap<(i64, i64), Vec<usize>> = BTreeMap::new();
        for (i, c) in cell_of.iter().enumerate() {
            cells.entry(*c).or_default().push(i);
        }
        Some(Self { reach, cells, cell_of, relevant, lower, lower_sum })
    }

    /// The colour (0..4) of the cell in column x and row y: the parities of both.
    fn colour_of((x, y): (i64, i64)) -> usize {
        (x.rem_euclid(2) * 2 + y.rem_euclid(2)) as usize
    }

    /// The part a cell is planned as: its UAVs and those of other cells they may meet, in
    /// increasing index.
    fn part(&self, m: &Model, start: &[UavState], cell: &[usize]) -> Vec<usize> {
        let mut members: Vec<usize> =
            cell.iter().flat_map(|&i| self.neighbours(m, start, i)).chain(cell.iter().copied()).collect();
        members.sort_unstable();
        members.dedup();
        members
    }

    /// g_ih: how far apart the starts of UAVs i and h must be for them never to meet.
    fn apart_m(&self, m: &Model, i: usize, h: usize) -> f64 {
        let ((ei, ri), (eh, rh)) = (self.reach[i], self.reach[h]);
        ei + eh + ri + rh + m.d_safe_m + 2.0 * m.deviation_m + 1.0
    }

    /// The UAVs of other cells that UAV i may meet, in increasing index.
    fn neighbours(&self, m: &Model, start: &[UavState], i: usize) -> Vec<usize> {
        let (cx, cy) = self.cell_of[i];
        let mut out: Vec<usize> = (-1..=1)
            .flat_map(|dx| (-1..=1).map(move |dy| (cx + dx, cy + dy)))
            .filter(|c| *c != (cx, cy))
            .filter_map(|c| self.cells.get(&c))
            .flatten()
            .copied()
            .filter(|&h| distance(&start[i].position_m, &start[h].position_m) <= self.apart_m(m, i, h))
            .collect();
        out.sort_unstable();
        out
    }

    /// The pairs (i, h), h < i, whose starts are within g_ih: the only ones that may meet.
    fn pairs(&self, m: &Model, start: &[UavState]) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for cell in self.cells.values() {
            for (a, &i) in cell.iter().enumerate() {
                for &h in &cell[..a] {
                    if distance(&start[i].position_m, &start[h].position_m) <= self.apart_m(m, i, h) {
                        out.push((i, h));
                    }
                }
                out.extend(self.neighbours(m, start, i).into_iter().filter(|&h| h < i).map(|h| (i, h)));
            }
        }
        out
    }
}

/// A UAV's path for the interval and the turn of its terminal circle.
#[derive(Clone, Debug)]
struct Flight {
    states: Vec<UavState>,
    controls: Vec<Control>,
    turn: Choice,
}

impl Rrt {
    /// The plan of the interval by parts ([module docs](self)), or `None` when locality is off
    /// or does not apply, or when neither the joined plan nor the team loitering passes the
    /// whole-team checks.
    pub(super) fn plan_local(&mut self, problem: &IntervalProblem<'_>, streams: &Streams) -> Option<IntervalPlan> {
        let m = &self.model;
        let n = m.uav_count();
        if !self.local || self.robust || m.outage.is_some() || m.world.has_moving_nodes() || n < MIN_TEAM {
            return None;
        }
        let start = problem.start;
        let thresholds = problem.thresholds_db();
        let cert_db = problem.max_future_threshold_db();
        let c_linear = thresholds.iter().copied().chain([cert_db]).map(db_to_linear).fold(f64::INFINITY, f64::min);
        let layout = Layout::of(m, start, c_linear)?;
        let parts: Vec<Vec<usize>> = layout.cells.values().map(|cell| layout.part(m, start, cell)).collect();
        // A dense team: its parts are nearly the whole team, planned four times over.
        if parts.iter().any(|p| 4 * p.len() > 3 * n) {
            return None;
        }
        // Every UAV starts loitering the circle it was certified on (else turning Minus).
        let turns = self.certified_turns.clone().unwrap_or_else(|| vec![Choice::Minus; n]);
        let loiter: Vec<Flight> = (0..n)
            .map(|i| {
                let kin = &m.kinematics[i];
                let l = Loiter::from_state(kin, &start[i], turns[i])?;
                let (states, controls) = l.fly(kin, &start[i], m.slots);
                (states.len() == m.slots).then_some(Flight { states, controls, turn: turns[i] })
            })
            .collect::<Option<_>>()?;
        let mut flights = loiter.clone();
        let mut fixed = vec![false; n];
        for colour in 0..4 {
            let cells: Vec<(&Vec<usize>, &Vec<usize>)> = layout
                .cells
                .iter()
                .zip(&parts)
                .filter(|((c, _), _)| Layout::colour_of(**c) == colour)
                .map(|((_, cell), part)| (cell, part))
                .collect();
            let planned: Vec<Option<Vec<Flight>>> = cells
                .par_iter()
                .map(|(cell, members)| {
                    self.plan_cell(cell, members, &layout, &flights, &fixed, problem, &thresholds, cert_db, streams)
                })
                .collect();
            for ((cell, _), plan) in cells.iter().zip(planned) {
                if let Some(plan) = plan {
                    cell.iter().zip(plan).for_each(|(&i, f)| flights[i] = f);
                }
                cell.iter().for_each(|&i| fixed[i] = true);
            }
        }
        let pairs = layout.pairs(m, start);
        for candidate in [flights, loiter] {
            let team = self.team_of(&candidate, start);
            if self.joined_ok(&team, &pairs, &thresholds, cert_db) {
                return Some(self.adopt(&team, &thresholds, true));
            }
        }
        None
    }

    /// One cell's certified plan for its UAVs ([module docs](self)), or `None` without one.
    #[allow(clippy::too_many_arguments)]
    fn plan_cell(
        &self,
        cell: &[usize],
        members: &[usize],
        layout: &Layout,
        flights: &[Flight],
        fixed: &[bool],
        problem: &IntervalProblem<'_>,
        thresholds: &[f64],
        cert_db: f64,
        streams: &Streams,
    ) -> Option<Vec<Flight>> {
        let m = &self.model;
        let start = problem.start;
        let own = |i: usize| cell.binary_search(&i).is_ok();
        let mut nodes: Vec<usize> = cell.iter().flat_map(|&i| layout.relevant[i].iter().copied()).collect();
        nodes.sort_unstable();
        nodes.dedup();
        // At each node: every UAV outside the part at w_ij, with a guard against the rounding of
        // the subtraction (the whole-team check is exact).
        let count = m.nodes.len();
        let background = nodes
            .iter()
            .map(|&j| {
                let inside: f64 = members.iter().map(|&i| layout.lower[i * count + j]).sum();
                let total = layout.lower_sum[j];
                (total - inside - 1e-12 * total).max(0.0)
            })
            .collect();
        // The cell's UAVs' (9) terms at every other node, estimated.
        let mut left_out = vec![true; count];
        nodes.iter().for_each(|&j| left_out[j] = false);
        let far = members
            .iter()
            .map(|&i| {
                own(i).then(|| {
                    let others = m.nodes.iter().zip(&left_out).filter(|(_, out)| **out).map(|(q, _)| q);
                    let kin = &m.kinematics[i];
                    FarField::of(&start[i].position_m, others, m.eta, kin.step_m, kin.climb_m)
                })
            })
            .collect();
        let background = Background { snr: background, far };
        let planner = self.part_planner(members, &nodes, background, members.iter().map(|&i| !own(i)).collect());
        let sub = &planner.model;
        let starts: Vec<UavState> = members.iter().map(|&i| start[i]).collect();
        // The neighbours' paths: exact when fixed by now, else at w_ij (what they add whatever
        // they fly).
        let given: Vec<Option<Cand>> = members
            .iter()
            .enumerate()
            .map(|(k, &i)| {
                (!own(i)).then(|| {
                    let f = &flights[i];
                    let path = Candidate::new(sub, k, &starts[k], f.states.clone(), f.controls.clone());
                    let mut c = planner.cand(k, &starts[k], path, f.turn);
                    if !fixed[i] {
                        let w: Vec<f64> = nodes.iter().map(|&j| layout.lower[i * count + j]).collect();
                        let at_w = |v: &mut [f64]| v.iter_mut().enumerate().for_each(|(e, x)| *x = w[e % w.len()]);
                        at_w(&mut c.path.snr_low);
                        at_w(&mut c.path.snr);
                        at_w(&mut c.cert_snr);
                    }
                    c
                })
            })
            .collect();
        let search = |samples: usize| {
            let sets = planner.sets_for(&starts, problem.interval, thresholds, cert_db, streams, samples, Some(&given));
            planner.search_chosen(&sets, &starts, thresholds, cert_db, true, None)
        };
        let chosen = search(planner.samples).or_else(|| {
            (planner.samples < planner.escalation_samples).then(|| search(planner.escalation_samples)).flatten()
        })?;
        Some(
            members
                .iter()
                .zip(chosen)
                .filter(|(i, _)| own(**i))
                .map(|(_, c)| Flight {
                    states: c.path.states,
                    controls: c.path.controls,
                    turn: c.loiter.map_or(Choice::Plus, |l| l.turn),
                })
                .collect(),
        )
    }

    /// The planner of one part: the model restricted to its UAVs `members` and its `nodes`, with
    /// its `background`, the members' turns certified last, and the `frozen` ones kept.
    fn part_planner(&self, members: &[usize], nodes: &[usize], background: Background, frozen: Vec<bool>) -> Rrt {
        let m = &self.model;
        let model = Model {
            kinematics: members.iter().map(|&i| m.kinematics[i]).collect(),
            nodes: nodes.iter().map(|&j| m.nodes[j]).collect(),
            mean_distance_min_m: members.iter().map(|&i| m.mean_distance_min_m[i]).collect(),
            background: Some(std::sync::Arc::new(background)),
            ..m.clone()
        };
        Rrt {
            model,
            samples: self.samples,
            escalation_samples: self.escalation_samples,
            paths: self.paths,
            combinations: self.combinations,
            search_nodes: self.search_nodes,
            polish: self.polish,
            polish_window: self.polish_window,
            primitives: self.primitives,
            certified_turns: self.certified_turns.as_ref().map(|t| members.iter().map(|&i| t[i]).collect()),
            formation: None,
            transit: None,
            robust: false,
            fallback_turns: None,
            local: false,
            team_index: Some(members.to_vec()),
            frozen: Some(frozen),
        }
    }

    /// The whole team's candidates flying `flights`, on the whole model.
    fn team_of(&self, flights: &[Flight], start: &[UavState]) -> Vec<Cand> {
        flights
            .par_iter()
            .enumerate()
            .map(|(i, f)| {
                let path = Candidate::new(&self.model, i, &start[i], f.states.clone(), f.controls.clone());
                self.cand(i, &start[i], path, f.turn)
            })
            .collect()
    }

    /// The whole-team checks of a joined plan, as the whole-team search applies them: (12),
    /// obstacles and the circles of every UAV, (11) for every pair in `pairs` (the others
    /// cannot meet), and (10) at every instant and on every circle point.
    fn joined_ok(&self, team: &[Cand], pairs: &[(usize, usize)], thresholds: &[f64], cert_db: f64) -> bool {
        use super::search::{CombinationSearch, combination_ok, pair_ok};
        team.iter().all(|c| CombinationSearch::usable(c, true))
            && pairs.par_iter().all(|&(i, h)| pair_ok(&self.model, &team[i], &team[h], true))
            && combination_ok(&self.model, &team.iter().collect::<Vec<_>>(), thresholds, cert_db, true)
    }
}

#[cfg(test)]
mod tests;
