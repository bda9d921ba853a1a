//! Local improvement of the chosen combination (`planner.polish`, `planner.polish_window`).
//!
//! The combination search picks the best combination among the trees' candidates; the best
//! path near a candidate is often better still. A pass tries, for each UAV in team order and
//! each slot in order, every other control of (13) at that slot (the rest of the sequence
//! kept, so the path from that slot on turns with it), the swaps of that slot's control with
//! the next three, and every sequence of turns over a window of up to `polish_window` slots
//! from it (climbs kept). It keeps the first change that raises
//! the UAV's (9) term while the whole combination still meets every check the search applies
//! ((10)–(12) at every instant, obstacles, the outage criterion, and, for a certified plan,
//! the terminal certificate). Passes repeat until one improves nothing or `polish` passes are
//! done. Every accepted change passes the search's exact checks, so the plan keeps its
//! status and the induction of certified plans; and nothing is random, so the result does
//! not depend on the thread count.
//!
//! A window re-chooses turns together because single changes stop at paths where one turn
//! alone cannot help but two can: a turn moved by a slot (+U, 0 into 0, +U), or a turn and
//! its reverse flown straight instead (+U, −U into 0, 0); docs/planners.md measures what the
//! windows give.

use super::search::{combination_ok, pair_ok};
use super::{Cand, Rrt};
use crate::model::Point;
use crate::model::channel::db_to_linear;
use crate::model::disguise::{FAST_ANGLE_MAX_ERROR, fast_angle, slot_change};
use crate::model::distance;
use crate::model::dynamics::{Choice, Control, UavState};
use crate::plan::candidates::{Candidate, objective_of};

/// A change must raise (9) by this much (relative) to count: far above rounding.
const MIN_GAIN: f64 = 1e-9;

/// What every change of one UAV in one pass is judged against.
struct Context<'a> {
    i: usize,
    start: &'a UavState,
    thresholds: &'a [f64],
    cert_db: f64,
    certify: bool,
    /// Linear (10) thresholds per (slot, node) and on the circles, with a relative slack:
    /// screens only, the final checks are exact.
    plan_min: &'a [f64],
    cert_min: f64,
    /// The other UAVs' SNR terms summed, per (slot, node) and per node on their circles.
    others_snr: Vec<f64>,
    others_cert: Vec<f64>,
    /// Robust acceptance: every UAV's fallback; `picks` are then hardened ([`super::robust`]).
    fallback: Option<&'a [Cand]>,
}

impl Rrt {
    /// Improves `picks` (a feasible combination, certified when `certify`) by up to `passes`
    /// passes of changes ([`changes`]).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn polish(
        &self,
        picks: &mut [Cand],
        starts: &[UavState],
        thresholds: &[f64],
        cert_db: f64,
        certify: bool,
        passes: u32,
        fallback: Option<&[Cand]>,
    ) {
        let m = &self.model;
        // Moving nodes: a certificate covers the next interval only, and a plan improved to the
        // edge of it can leave the interval after without a certified plan in reach.
        let passes = if m.world.has_moving_nodes() { 0 } else { passes };
        let (n, nodes) = (picks.len(), m.nodes.len());
        let window = self.polish_window;
        let slack = 1.0 - 1e-9;
        let plan_min: Vec<f64> =
            thresholds.iter().flat_map(|c| std::iter::repeat_n(db_to_linear(*c) * slack, nodes)).collect();
        let cert_min = db_to_linear(cert_db) * slack;
        // Per UAV, after a scan that changed nothing: the changes that passed the screen, with
        // their paths.
        let mut pending: Vec<Option<Vec<(usize, usize, Candidate)>>> = vec![None; n];
        for _ in 0..passes {
            let mut improved = false;
            for i in (0..n).filter(|&i| !self.is_frozen(i)) {
                let others = |f: fn(&Cand) -> &[f64], len: usize| -> Vec<f64> {
                    // From what the UAVs outside the model add at least.
                    let mut sum: Vec<f64> = (0..len).map(|e| m.background_snr(e % nodes)).collect();
                    for c in picks.iter().enumerate().filter(|(h, _)| *h != i).map(|(_, c)| c) {
                        sum.iter_mut().zip(f(c)).for_each(|(s, x)| *s += x);
                    }
                    sum
                };
                let ctx = Context {
                    i,
                    start: &starts[i],
                    thresholds,
                    cert_db,
                    certify,
                    plan_min: &plan_min,
                    cert_min,
                    others_snr: others(|c| &c.path.snr_low, plan_min.len()),
                    others_cert: others(|c| &c.cert_snr, nodes),
                    fallback,
                };
                let slots = picks[i].path.controls.len();
                // Screening depends on this UAV's path alone: when it has not changed since its
                // last scan, only the changes that passed the screen then can pass now.
                let mut resume = (0, 0);
                let mut pending_tries: Option<Vec<Vec<Control>>> = None;
                if let Some(list) = pending[i].take() {
                    let mut kept = Vec::with_capacity(list.len());
                    let mut taken = None;
                    for (l, k, path) in list {
                        if taken.is_some() {
                            break;
                        }
                        match self.couple(picks, &ctx, path.clone()) {
                            Some(c) => {
                                pending_tries = Some(changes(&picks[i].path.controls, l, window).collect());
                                picks[i] = self.exact(c, i, &starts[i]);
                                taken = Some((l, k + 1));
                            }
                            None => kept.push((l, k, path)),
                        }
                    }
                    match taken {
                        None => {
                            pending[i] = Some(kept);
                            continue;
                        }
                        Some(at) => {
                            improved = true;
                            resume = at;
                        }
                    }
                }
                let mut terms = Terms::of(m, i, &starts[i], &picks[i].path.states, window);
                let mut passed = Vec::new();
                let mut accepted = false;
                for l in resume.0..slots {
                    // Tried in order; after one is taken, the rest are tried on the new path.
                    let tries: Vec<Vec<Control>> = match (l == resume.0, resume.1) {
                        (true, k) if k > 0 => pending_tries.take().unwrap_or_default(),
                        _ => changes(&picks[i].path.controls, l, window).collect(),
                    };
                    let first = if l == resume.0 { resume.1 } else { 0 };
                    for (k, change) in tries.iter().enumerate().skip(first) {
                        let Some(path) = self.screen(&picks[i], &mut terms, &ctx, l, change) else { continue };
                        match self.couple(picks, &ctx, path.clone()) {
                            Some(c) => {
                                picks[i] = self.exact(c, i, &starts[i]);
                                terms = Terms::of(m, i, &starts[i], &picks[i].path.states, window);
                                improved = true;
                                accepted = true;
                            }
                            None => passed.push((l, k, path)),
                        }
                    }
                }
                pending[i] = (!accepted).then_some(passed);
            }
            if !improved {
                break;
            }
        }
    }

    /// The screen, which depends on UAV `ctx.i`'s path alone: its path with `change` flown
    /// from slot l, if that raises its (9) term and keeps (12) and clear of obstacles.
    fn screen(
        &self,
        cur: &Cand,
        terms: &mut Terms,
        ctx: &Context<'_>,
        l: usize,
        change: &[Control],
    ) -> Option<Candidate> {
        let m = &self.model;
        let (i, start) = (ctx.i, ctx.start);
        let slots = cur.path.controls.len();
        if cur.path.controls[l..].starts_with(change) {
            return None; // what an accepted change at this slot already flies
        }
        // (13) from slot l on, each heading the old one turned by whole steps of U_i·τ (no
        // sine or cosine); a step out of the altitude band ends the try.
        let kin = &m.kinematics[i];
        let old = &cur.path.controls;
        let new = |t: usize| if t - l < change.len() { change[t - l] } else { old[t] };
        let mut tail = std::mem::take(&mut terms.tail);
        tail.clear();
        let from = if l == 0 { *start } else { cur.path.states[l - 1] };
        let [mut x, mut y, mut z] = from.position_m;
        let mut turned = 0i64; // the new heading less the old, in steps of U_i·τ
        #[allow(clippy::needless_range_loop)] // t indexes the old path and the change alike
        for t in l..slots {
            let [c, s] = terms.dirs[t];
            let [c, s] = match terms.turns.get((turned + terms.max_turned) as usize) {
                Some(&[cr, sr]) if turned != 0 => [c * cr - s * sr, s * cr + c * sr],
                _ if turned == 0 => [c, s],
                _ => return None, // farther apart than any change turns: cannot happen
            };
            let Some(zn) = kin.climb_to(z, new(t).climb) else {
                terms.tail = tail;
                return None;
            };
            (x, y, z) = (x + kin.step_m * c, y + kin.step_m * s, zn);
            tail.push(UavState { position_m: [x, y, z], heading_rad: 0.0 });
            turned += (new(t).turn.sign() - old[t].turn.sign()) as i64;
        }
        // (9) and (12) from the prefix sums: only the changed slots cost anything.
        let d_min = m.mean_distance_min_m[i];
        let (estimate, margin_m) = terms.with_tail(m, l, &tail, d_min);
        terms.tail = tail;
        let current = cur.path.objective;
        let gain = MIN_GAIN * current.abs().max(1.0);
        // The estimate's angles are fast_angle's (each |Δα| within 2ε), and its positions are
        // within rounding (far below 10⁻⁹ m) of (13)'s.
        let pairs = (slots * m.nodes.len()) as f64;
        let tolerance = (2.0 * FAST_ANGLE_MAX_ERROR * m.eta + 1e-9) * pairs / d_min;
        if estimate + tolerance <= current + gain || margin_m < -1e-9 {
            return None;
        }
        let mut controls = cur.path.controls.clone();
        controls[l..l + change.len()].copy_from_slice(change);
        // The path itself, by (13) exactly.
        let mut states: Vec<UavState> = Vec::with_capacity(slots);
        states.extend_from_slice(&cur.path.states[..l]);
        let mut s = from;
        for c in &controls[l..] {
            s = kin.step(&s, *c)?;
            states.push(s);
        }
        // Only an estimate within the tolerance of the bar needs the exact (9) to decide; a
        // path that is taken gets its exact (9) then ([`exact`]).
        let objective = if estimate - tolerance > current + gain {
            estimate
        } else {
            let objective = objective_of(m, i, &points_of(start, &states)); // (9)
            if objective <= current + gain {
                return None;
            }
            objective
        };
        let path = Candidate::with_objective(m, i, start, states, controls, objective);
        (path.mean_distance_margin_m >= 0.0 && path.obstacle_clear).then_some(path) // (12)
    }

    /// `c` with its exact (9) term.
    fn exact(&self, mut c: Cand, i: usize, start: &UavState) -> Cand {
        c.path.objective = objective_of(&self.model, i, &points_of(start, &c.path.states)); // (9)
        c
    }

    /// The checks that couple UAV `ctx.i` to the team: `path` with one of its two terminal
    /// circles, if the combination with it passes every check the search applies.
    fn couple(&self, picks: &[Cand], ctx: &Context<'_>, path: Candidate) -> Option<Cand> {
        let m = &self.model;
        let i = ctx.i;
        if path.snr_low.iter().zip(&ctx.others_snr).zip(ctx.plan_min).any(|((s, o), min)| s + o < *min) {
            return None; // (10), screened
        }
        let keep = picks[i].loiter.map_or(Choice::Minus, |l| l.turn);
        let other = if keep == Choice::Minus { Choice::Plus } else { Choice::Minus };
        [keep, other].into_iter().find_map(|turn| {
            let cand = self.cand(i, ctx.start, path.clone(), turn);
            let cand = match ctx.fallback {
                Some(fb) => super::robust::harden_one(&cand, &fb[i]),
                None => cand,
            };
            let circle_ok = !ctx.certify
                || (cand.loiter.is_some()
                    && cand.cert_distance_ok
                    && cand.cert_snr.iter().zip(&ctx.others_cert).all(|(s, o)| s + o >= ctx.cert_min));
            let ok = circle_ok
                && (0..picks.len()).filter(|h| *h != i).all(|h| {
                    // Robust: against each teammate's plan and its fallback (the cases with
                    // this UAV's fallback do not change).
                    pair_ok(m, &cand, &picks[h], ctx.certify)
                        && ctx.fallback.is_none_or(|fb| pair_ok(m, &cand, &fb[h], ctx.certify))
                })
                && {
                    let trial: Vec<&Cand> = (0..picks.len()).map(|h| if h == i { &cand } else { &picks[h] }).collect();
                    combination_ok(m, &trial, ctx.thresholds, ctx.cert_db, ctx.certify)
                };
            ok.then_some(cand)
        })
    }
}

/// One path's bearings to every node at every point (angles by [`fast_angle`]), with prefix
/// sums of its (9) changes and of its distances, so that a path that differs from slot l on is
/// screened from slot l on.
struct Terms {
    /// (α, d) at point k (the start is point 0) and node j, index k·M + j.
    bearings: Vec<(f64, f64)>,
    /// Σ over points 1..=k and nodes of η|Δα| + |Δd|, before the 1/D_i weight of (9).
    changes: Vec<f64>,
    /// Σ over points 1..=k of d_kj, index k·M + j.
    distances: Vec<f64>,
    rho: f64,
    /// Room for [`Terms::with_tail`]'s per-node sums.
    scratch: Vec<f64>,
    /// Stationary nodes' x, y and z, each in its own slice.
    columns: Option<[Vec<f64>; 3]>,
    /// (cos θ, sin θ) of the path's heading at each point (the start is point 0).
    dirs: Vec<[f64; 2]>,
    /// (cos, sin) of k·U_i·τ for k = −`max_turned`..=`max_turned`, at index k + `max_turned`.
    turns: Vec<[f64; 2]>,
    /// The most steps of U_i·τ by which a change can turn the path: 2 per slot of its window.
    max_turned: i64,
    /// Room for a screened path's positions.
    tail: Vec<UavState>,
    /// The path's points (the start is point 0), and the estimate for nodes left out of the
    /// model ([`crate::model::disguise::FarField`]).
    points: Vec<Point>,
    far: Option<crate::model::disguise::FarField>,
}

impl Terms {
    fn of(m: &crate::model::Model, i: usize, start: &UavState, states: &[UavState], window: usize) -> Self {
        let nodes = m.nodes.len();
        let max_turned = 2 * window.max(2) as i64;
        let turn_rad = m.kinematics[i].turn_rad;
        let mut t = Self {
            bearings: Vec::with_capacity((states.len() + 1) * nodes),
            changes: vec![0.0; states.len() + 1],
            distances: vec![0.0; (states.len() + 1) * nodes],
            rho: m.deviation_m,
            scratch: Vec::with_capacity(4 * nodes),
            columns: m
                .interval_nodes
                .nodes
                .is_empty()
                .then(|| [0, 1, 2].map(|c| m.nodes.iter().map(|q| q[c]).collect())),
            dirs: std::iter::once(start)
                .chain(states)
                .map(|s| {
                    let (sn, c) = s.heading_rad.sin_cos();
                    [c, sn]
                })
                .collect(),
            turns: (-max_turned..=max_turned)
                .map(|k| {
                    let (sn, c) = (k as f64 * turn_rad).sin_cos();
                    [c, sn]
                })
                .collect(),
            max_turned,
            tail: Vec::with_capacity(states.len()),
            points: points_of(start, states),
            far: m.far_field(i).cloned(),
        };
        t.bearings.extend(m.nodes_at(0).iter().map(|q| quick_bearing(&start.position_m, q)));
        for (k, s) in states.iter().enumerate().map(|(k, s)| (k + 1, s)) {
            let mut change = t.changes[k - 1];
            for (j, q) in m.nodes_at(k).iter().enumerate() {
                let b = quick_bearing(&s.position_m, q);
                change += slot_change(m.eta, t.bearings[(k - 1) * nodes + j], b);
                t.distances[k * nodes + j] = t.distances[(k - 1) * nodes + j] + b.1;
                t.bearings.push(b);
            }
            if let Some(far) = &t.far {
                change += far.change(&t.points[k - 1], &t.points[k]);
            }
            t.changes[k] = change;
        }
        t
    }

    /// The (9) term (within the tolerance of [`fast_angle`]) and the (12) margin of the path
    /// that keeps points 0..=l and then flies `tail` (points l + 1 onwards).
    fn with_tail(&mut self, m: &crate::model::Model, l: usize, tail: &[UavState], d_min: f64) -> (f64, f64) {
        let nodes = m.nodes.len();
        // Per node: the last angle and distance, the running (9) change and distance sum, kept
        // apart so that the loop over nodes has no dependence from one node to the next.
        self.scratch.clear();
        self.scratch.resize(4 * nodes, 0.0);
        let (alpha, rest) = self.scratch.split_at_mut(nodes);
        let (dist, rest) = rest.split_at_mut(nodes);
        let (change, sum) = rest.split_at_mut(nodes);
        for (j, b) in self.bearings[l * nodes..(l + 1) * nodes].iter().enumerate() {
            (alpha[j], dist[j]) = *b;
        }
        sum.copy_from_slice(&self.distances[l * nodes..(l + 1) * nodes]);
        for (k, s) in tail.iter().enumerate().map(|(k, s)| (l + 1 + k, s)) {
            let p = s.position_m;
            let sums = (&mut *alpha, &mut *dist, &mut *change, &mut *sum);
            match &self.columns {
                // Stationary nodes, one coordinate per slice: the loop over nodes vectorises.
                Some([xs, ys, zs]) => accumulate(m.eta, &p, |j| [xs[j], ys[j], zs[j]], sums),
                None => {
                    let at = m.nodes_at(k);
                    accumulate(m.eta, &p, |j| at[j], sums);
                }
            }
        }
        let far = match &self.far {
            Some(far) => {
                let mut prev = self.points[l];
                tail.iter()
                    .map(|s| {
                        let step = far.change(&prev, &s.position_m);
                        prev = s.position_m;
                        step
                    })
                    .sum()
            }
            None => 0.0,
        };
        let slots = (l + tail.len()) as f64;
        let margin = sum.iter().map(|d| d / slots - self.rho - d_min).fold(f64::INFINITY, f64::min); // (12)
        ((self.changes[l] + change.iter().sum::<f64>() + far) / d_min, margin) // (9)
    }
}

/// Adds point `p`'s (9) change and distance to each node `node(j)` to the per-node sums, and
/// makes its angle and distance the last ones.
#[inline]
fn accumulate(
    eta: f64,
    p: &Point,
    node: impl Fn(usize) -> Point,
    (alpha, dist, change, sum): (&mut [f64], &mut [f64], &mut [f64], &mut [f64]),
) {
    for j in 0..alpha.len() {
        let q = node(j);
        let a = fast_angle(p, &q);
        let d = distance(p, &q);
        change[j] += eta * (a - alpha[j]).abs() + (d - dist[j]).abs(); // (9)'s summand
        sum[j] += d;
        alpha[j] = a;
        dist[j] = d;
    }
}

/// The start, then one point per slot.
fn points_of(start: &UavState, states: &[UavState]) -> Vec<Point> {
    std::iter::once(start.position_m).chain(states.iter().map(|s| s.position_m)).collect()
}

/// (α, d) with α by [`fast_angle`].
#[inline]
fn quick_bearing(p: &Point, q: &Point) -> (f64, f64) {
    (fast_angle(p, q), distance(p, q))
}

/// The changes tried at slot l of `controls`: every other control of (13) at slot l alone, then
/// the control of slot l swapped with that of slot l + d for d = 1, 2, 3 (which keeps the
/// heading and altitude after both), then, for windows of w = 2..=`window` slots from l, every
/// sequence of turns over the window with the climbs kept whose first and last turns both
/// differ from the path's (the others are windows that start later or end sooner).
fn changes(controls: &[Control], l: usize, window: usize) -> impl Iterator<Item = Vec<Control>> + '_ {
    let single = Control::ALL.into_iter().filter(move |c| *c != controls[l]).map(|c| vec![c]);
    let swaps = (1..=3).filter(move |d| l + d < controls.len() && controls[l] != controls[l + d]).map(move |d| {
        let mut w = controls[l..=l + d].to_vec();
        w.swap(0, d);
        w
    });
    let windows = (2..=window).filter(move |w| l + w <= controls.len()).flat_map(move |w| {
        let old = &controls[l..l + w];
        (0..3usize.pow(w as u32)).filter_map(move |code| {
            let mut code = code;
            let turns: Vec<Choice> = (0..w)
                .map(|_| {
                    let t = Choice::ALL[code % 3];
                    code /= 3;
                    t
                })
                .collect();
            (turns[0] != old[0].turn && turns[w - 1] != old[w - 1].turn)
                .then(|| old.iter().zip(turns).map(|(c, turn)| Control { turn, climb: c.climb }).collect())
        })
    });
    single.chain(swaps).chain(windows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::{IntervalPlan, IntervalProblem, PlanStatus, Planner};
    use crate::rng::Streams;
    use crate::{Scenario, scenarios};

    fn first_plan(s: &Scenario, polish: u32) -> IntervalPlan {
        first_plan_with(s, polish, s.planner.rrt.polish_window)
    }

    fn first_plan_with(s: &Scenario, polish: u32, window: usize) -> IntervalPlan {
        let mut s = s.clone();
        s.planner.rrt.polish = polish;
        s.planner.rrt.polish_window = window;
        let seed = s.mission.seed;
        let start = s.start_states();
        Rrt::new(&s).unwrap().plan(&IntervalProblem::new(&s, &start, 0).unwrap(), &Streams::new(seed)).unwrap()
    }

    #[test]
    fn polish_raises_9_and_keeps_every_constraint_and_the_certificate() {
        for text in [scenarios::CASE1, scenarios::CASE5, scenarios::CASE6] {
            let mut s = Scenario::from_toml_str(text).unwrap();
            let (plain, polished) = (first_plan(&s, 0), first_plan(&s, 2));
            assert_eq!((plain.status, polished.status), (PlanStatus::Feasible, PlanStatus::Feasible), "{}", s.name);
            assert!(
                polished.claim.objective > plain.claim.objective * 1.01,
                "{}: {:?} {:?}",
                s.name,
                plain.claim,
                polished.claim
            );
            // Flown for a few intervals: every interval certified, and the evaluator finds no
            // violation at slots or between them.
            s.mission.intervals = 4;
            let r = crate::mission::fly(&s, &mut Rrt::new(&s).unwrap()).unwrap();
            assert!(r.intervals.iter().all(|i| i.status == PlanStatus::Feasible), "{}", s.name);
            let e = crate::evaluate(&s, &r.trajectory).unwrap();
            assert_eq!(e.violation_counts.total(), 0, "{}: {:?}", s.name, e.violation_counts);
            let c = crate::evaluate::continuous::evaluate_record(&s, &r).unwrap();
            assert_eq!(c.violations.total(), 0, "{}: {:?}", s.name, c.violations);
        }
    }

    #[test]
    fn windows_of_turns_raise_d_beyond_single_changes_and_keep_every_check() {
        // Whole missions (K = 10) of seeds 1 and 2 at the default passes, with single changes
        // and swaps only, then with windows of two slots as well. A window can lead the
        // first-improvement search elsewhere and lower one interval's (9), so the claim is
        // about the mission's D; the evaluator finds no violation in either. Tree paths only:
        // the straight paths of `primitives` leave windows less to find.
        for text in [scenarios::CASE1, scenarios::CASE5, scenarios::CASE6] {
            let base = Scenario::from_toml_str(text).unwrap();
            let d = |w: usize| {
                crate::plan::rrt::tests::mission_d(&base, |s| {
                    s.planner.rrt.polish_window = w;
                    s.planner.rrt.primitives = 0;
                })
            };
            let (single, two) = (d(1), d(2));
            eprintln!("{}: {single} {two}", base.name);
            assert!(two > single * 1.01, "{}: D {single} with single changes, {two} with windows", base.name);
        }
    }

    #[test]
    fn the_screen_is_within_its_tolerance_of_the_exact_9_and_12() {
        // Every change the local improvement would try on Case 5's first plan, screened by the
        // prefix sums and the fast angle, against (9) and (12) computed afresh from the states.
        let s = Scenario::from_toml_str(scenarios::CASE5).unwrap();
        let plan = first_plan(&s, 0);
        let rrt = Rrt::new(&s).unwrap();
        let m = &rrt.model;
        let start = s.start_states();
        let mut tried = 0;
        for (i, start_i) in start.iter().enumerate() {
            let (kin, d_min) = (&m.kinematics[i], m.mean_distance_min_m[i]);
            let mut terms = Terms::of(m, i, start_i, &plan.states[i], 3);
            let tolerance = 2.0 * FAST_ANGLE_MAX_ERROR * m.eta * (s.mission.slots * m.nodes.len()) as f64 / d_min;
            for l in 0..s.mission.slots {
                for change in changes(&plan.controls[i], l, 3) {
                    let mut controls = plan.controls[i].clone();
                    controls[l..l + change.len()].copy_from_slice(&change);
                    let states: Vec<UavState> = controls
                        .iter()
                        .scan(*start_i, |st, c| {
                            *st = kin.step(st, *c)?;
                            Some(*st)
                        })
                        .collect();
                    if states.len() < s.mission.slots {
                        continue; // out of the altitude band
                    }
                    let (estimate, margin) = terms.with_tail(m, l, &states[l..], d_min);
                    let exact = objective_of(m, i, &points_of(start_i, &states));
                    assert!((estimate - exact).abs() <= tolerance, "uav {i} slot {l}: {estimate} vs {exact}");
                    let c = Candidate::new(m, i, start_i, states, controls);
                    assert!(
                        (margin - c.mean_distance_margin_m).abs() < 1e-9,
                        "{margin} vs {}",
                        c.mean_distance_margin_m
                    );
                    tried += 1;
                }
            }
        }
        assert!(tried > 300, "{tried}");
    }

    #[test]
    fn changes_are_the_other_controls_then_the_swaps() {
        let (a, b) = (Control::STRAIGHT, Control { turn: Choice::Plus, climb: Choice::Zero });
        let controls = [a, b, a, a, b];
        let at0: Vec<Vec<Control>> = changes(&controls, 0, 1).collect();
        // 8 other controls; swaps with slots 1 and 4 are beyond d = 3 or equal, so only d = 1.
        assert_eq!(at0.len(), 9);
        assert!(at0[..8].iter().all(|c| c.len() == 1 && c[0] != a));
        assert_eq!(at0[8], vec![b, a]);
        // Slot 2: slot 3 holds the same control (no swap), slot 4 differs (d = 2).
        let at2: Vec<Vec<Control>> = changes(&controls, 2, 1).collect();
        assert_eq!(at2.len(), 9);
        assert_eq!(at2[8], vec![b, a, a]);
        // The last slot has nothing to swap with.
        assert_eq!(changes(&controls, 4, 1).count(), 8);
    }

    #[test]
    fn windows_re_choose_turns_with_first_and_last_changed_and_climbs_kept() {
        let up = |turn| Control { turn, climb: Choice::Plus };
        let controls = [up(Choice::Zero), up(Choice::Plus), up(Choice::Minus), up(Choice::Zero)];
        // Slot 0: 8 other controls and 2 swaps (slot 3 holds the same control), then window 2:
        // 2 first turns × 2 last turns; window 3 adds 2 × 3 × 2.
        let at0: Vec<Vec<Control>> = changes(&controls, 0, 3).skip(8 + 2).collect();
        assert_eq!(at0.len(), 4 + 12);
        for w in &at0 {
            assert!(w.iter().all(|c| c.climb == Choice::Plus), "{w:?}");
            assert!(w[0].turn != Choice::Zero && w[w.len() - 1].turn != controls[w.len() - 1].turn, "{w:?}");
        }
        let distinct: std::collections::BTreeSet<Vec<(i8, i8)>> =
            at0.iter().map(|w| w.iter().map(|c| (c.turn.sign() as i8, c.climb.sign() as i8)).collect()).collect();
        assert_eq!(distinct.len(), at0.len());
        // Near the end a window is cut to the slots left: slot 2 has windows of 2 only.
        assert_eq!(
            changes(&controls, 2, 3).skip(8).filter(|w| w.len() == 2 && w[0].climb == w[1].climb).count(),
            1 + 4
        );
    }
}
