//! Per-step figures of a flown mission, for plots and reports.
//!
//! [`Series::new`] records, from a scenario and a [`Trajectory`] alone, what
//! [`evaluate`](crate::evaluate()) aggregates: F_j of (3) in dB at every step and node, the
//! threshold C of (10) that applies, δ_ih of (11), d_ij and the interval means of (12), and
//! g_ij of (7) for every UAV, node and step. Both come from the same per-instant kernel, so
//! a figure can never mean one thing in a plot and another in metrics.json.
//!
//! [`LoneUavRegion`] is the set of horizontal positions from which one UAV at a given
//! altitude alone meets (10) for every node: the intersection of one disc per node.
//!
//! Steps are numbered as in trajectory.csv: 0 is the start, 1..=K·L are the slots flown.
//! Per-step vectors indexed by step have K·L + 1 entries; those of (7), which needs a
//! previous state, have K·L entries, index `step − 1`.

use crate::evaluate::kernel::{Tally, sweep};
use crate::evaluate::{EvaluateError, check_shape};
use crate::mission::Trajectory;
use crate::model::{Model, Point};
use crate::scenario::Scenario;

/// Per-step figures of one flown mission. See the [module docs](self).
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// L, slots per interval.
    pub slots: usize,
    /// t = step·τ in seconds, steps 0..=K·L.
    pub time_s: Vec<f64>,
    /// C in dB at steps 0..=K·L (step 0 shows the threshold of step 1).
    pub threshold_db: Vec<f64>,
    /// `snr_db[j][step]`: 10·log10 F_j of (3) at node j, steps 0..=K·L.
    pub snr_db: Vec<Vec<f64>>,
    /// `positions_m[i][step]`: UAV i's position, steps 0..=K·L.
    pub positions_m: Vec<Vec<Point>>,
    /// `distance_m[i][j][step]`: d_ij, steps 0..=K·L.
    pub distance_m: Vec<Vec<Vec<f64>>>,
    /// Minimum pairwise δ_ih of (11) at steps 0..=K·L; `None` for a lone UAV.
    pub min_separation_m: Option<Vec<f64>>,
    /// `disguise[i][j][step − 1]`: g_ij of (7), steps 1..=K·L.
    pub disguise: Vec<Vec<Vec<f64>>>,
    /// `interval_mean_distance_m[i][j][k]`: the mean of d_ij over interval k's L slots (12).
    pub interval_mean_distance_m: Vec<Vec<Vec<f64>>>,
    /// D_i of (12), m.
    pub mean_distance_min_m: Vec<f64>,
    /// d_safe of (11), m.
    pub d_safe_m: f64,
    /// `node_positions_m[j][step]`: node j's position (its track's, when it moves), steps
    /// 0..=K·L.
    pub node_positions_m: Vec<Vec<Point>>,
    /// Under the outage criterion, `outage[j][step]`: P(F_j < C) (O5), steps 0..=K·L.
    pub outage: Option<Vec<Vec<f64>>>,
    /// With obstacles, per step 0..=K·L: the smallest signed distance of any UAV to any
    /// obstacle (O1), m.
    pub obstacle_clearance_m: Option<Vec<f64>>,
}

impl Series {
    /// Recomputes the per-step figures of `trajectory` flown in `scenario`.
    ///
    /// Fails, like [`evaluate`](crate::evaluate()), when the trajectory does not have one
    /// row of K·L + 1 states per UAV of the scenario.
    pub fn new(scenario: &Scenario, trajectory: &Trajectory) -> Result<Self, EvaluateError> {
        check_shape(scenario, trajectory)?;
        let model = Model::new(scenario);
        let (n, m) = (scenario.uavs.len(), scenario.nodes.len());
        let steps = scenario.mission.total_steps();
        let positions_m: Vec<Vec<Point>> =
            trajectory.states.iter().map(|s| s.iter().map(|st| st.position_m).collect()).collect();
        let mut threshold_db = Vec::with_capacity(steps + 1);
        let mut snr_db = vec![Vec::with_capacity(steps + 1); m];
        let mut separation = Vec::with_capacity(steps + 1);
        let mut distance_m = vec![vec![Vec::with_capacity(steps + 1); m]; n];
        let mut disguise = vec![vec![Vec::with_capacity(steps); m]; n];
        let mut outage = vec![Vec::with_capacity(steps + 1); m];
        let mut clearance = Vec::with_capacity(steps + 1);
        let mut tally = Tally::new(scenario, &model, 1);
        sweep(
            scenario,
            &model,
            1,
            |i, k| positions_m[i][k],
            |at| {
                threshold_db.push(at.threshold_db);
                for (j, s) in at.snr_db.iter().enumerate() {
                    snr_db[j].push(*s); // (3)
                }
                if let Some((d, _, _)) = at.closest {
                    separation.push(d); // (11)
                }
                for (o, p) in outage.iter_mut().zip(at.outage) {
                    o.push(*p); // (O5)
                }
                if let Some((d, _, _)) = at.obstacle {
                    clearance.push(d); // (O1)
                }
                for (ij, d) in at.distance.iter().enumerate() {
                    distance_m[ij / m][ij % m].push(*d);
                    if at.k > 0 {
                        disguise[ij / m][ij % m].push(at.change[ij] / model.slot_s); // (7)
                    }
                }
                tally.visit(at);
            },
        );
        let tau = scenario.mission.slot_s;
        let node_positions_m = (0..m)
            .map(|j| (0..=steps).map(|k| model.world.node_at(j, k as f64 * tau, &model.nodes[j])).collect())
            .collect();
        let interval_mean_distance_m = (0..n)
            .map(|i| (0..m).map(|j| tally.interval_mean_distance_m.iter().map(|v| v[i * m + j]).collect()).collect())
            .collect(); // (12)
        Ok(Self {
            slots: scenario.mission.slots,
            time_s: (0..=steps).map(|k| k as f64 * scenario.mission.slot_s).collect(),
            threshold_db,
            snr_db,
            positions_m,
            distance_m,
            min_separation_m: (n > 1).then_some(separation),
            disguise,
            interval_mean_distance_m,
            mean_distance_min_m: model.mean_distance_min_m,
            d_safe_m: model.d_safe_m,
            node_positions_m,
            outage: scenario.eavesdropping.criterion.outage_max().map(|_| outage),
            obstacle_clearance_m: scenario.has_obstacles().then_some(clearance),
        })
    }

    /// K·L, the number of slots flown.
    pub fn steps(&self) -> usize {
        self.time_s.len() - 1
    }

    /// Per step 0..=K·L, the smallest F_j over the nodes, dB.
    pub fn min_snr_db(&self) -> Vec<f64> {
        (0..=self.steps()).map(|k| self.snr_db.iter().map(|s| s[k]).fold(f64::INFINITY, f64::min)).collect()
    }

    /// Whether (10) holds for every node at `step` (under the mean criterion; see
    /// [`Series::node_ok`]).
    pub fn eavesdropping_at(&self, step: usize) -> bool {
        self.snr_db.iter().all(|s| s[step] - self.threshold_db[step] >= 0.0)
    }

    /// Whether node j meets (10) at `step` under the scenario's criterion: F_j ≥ C, or under the
    /// outage criterion P(F_j < C) ≤ `outage_max`.
    pub fn node_ok(&self, j: usize, step: usize, outage_max: Option<f64>) -> bool {
        match (&self.outage, outage_max) {
            (Some(o), Some(max)) => o[j][step] <= max,
            _ => self.snr_db[j][step] - self.threshold_db[step] >= 0.0,
        }
    }

    /// UAV i's g_ij over every node and step 1..=K·L, sorted ascending: the sample of its
    /// disguise CDF.
    pub fn disguise_sorted(&self, uav: usize) -> Vec<f64> {
        let mut v: Vec<f64> = self.disguise[uav].iter().flatten().copied().collect();
        v.sort_by(f64::total_cmp);
        v
    }

    /// The team's mean altitude over UAVs and steps 0..=K·L, m.
    pub fn mean_altitude_m(&self) -> f64 {
        let count: usize = self.positions_m.iter().map(Vec::len).sum();
        self.positions_m.iter().flatten().map(|p| p[2]).sum::<f64>() / count as f64
    }
}

/// The largest threshold C of a scenario's mission, dB ([`crate::scenario::Eavesdropping::max_threshold_db`]).
pub fn max_threshold_db(scenario: &Scenario) -> f64 {
    scenario.eavesdropping.max_threshold_db()
}

/// Where one UAV alone, at a given altitude, meets (10) for every node: within the lone
/// link range `LinkBudget::range_m(C)` of every node in 3-D, i.e. inside one horizontal
/// disc per node. The region is convex (an intersection of discs) and may be empty.
#[derive(Clone, Debug, PartialEq)]
pub struct LoneUavRegion {
    /// The UAV's altitude, m.
    pub altitude_m: f64,
    /// The threshold C, dB.
    pub threshold_db: f64,
    /// The lone link range at C, m.
    pub range_m: f64,
    /// Per node: the disc's centre (x, y) and horizontal radius, or `None` when the node is
    /// out of range at this altitude whatever the horizontal position.
    pub discs: Vec<Option<([f64; 2], f64)>>,
}

impl LoneUavRegion {
    /// The region of a scenario's channel and nodes for a UAV at `altitude_m` and threshold
    /// `threshold_db`.
    pub fn new(scenario: &Scenario, altitude_m: f64, threshold_db: f64) -> Self {
        let range_m = Model::new(scenario).budget.range_m(threshold_db);
        let discs = scenario
            .nodes
            .iter()
            .map(|n| {
                let [x, y, z] = n.position_m;
                let dz = altitude_m - z;
                (range_m > dz.abs()).then(|| ([x, y], (range_m * range_m - dz * dz).sqrt()))
            })
            .collect();
        Self { altitude_m, threshold_db, range_m, discs }
    }

    /// Whether (x, y) lies in the region.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        self.discs.iter().all(|d| d.is_some_and(|([cx, cy], r)| (x - cx).hypot(y - cy) <= r))
    }

    /// How deep (x, y) lies inside the region: min over nodes of radius − distance to the
    /// centre (negative outside).
    fn depth(&self, x: f64, y: f64) -> f64 {
        self.discs
            .iter()
            .map(|d| d.map_or(f64::NEG_INFINITY, |([cx, cy], r)| r - (x - cx).hypot(y - cy)))
            .fold(f64::INFINITY, f64::min)
    }

    /// The region's boundary as a closed polygon of `points` vertices, or `None` when the
    /// region is empty (or thinner than about 1/200 of the smallest disc's diameter).
    ///
    /// Finds the deepest point of a 201 × 201 grid over the smallest disc, then casts rays
    /// from it: the exit distance along each ray is exact for every disc.
    pub fn boundary(&self, points: usize) -> Option<Vec<[f64; 2]>> {
        let discs: Vec<([f64; 2], f64)> = self.discs.iter().copied().collect::<Option<_>>()?;
        let &([cx, cy], r) = discs.iter().min_by(|a, b| a.1.total_cmp(&b.1))?;
        let grid = 200;
        let mut best = (f64::NEG_INFINITY, [cx, cy]);
        for a in 0..=grid {
            for b in 0..=grid {
                let x = cx - r + 2.0 * r * a as f64 / grid as f64;
                let y = cy - r + 2.0 * r * b as f64 / grid as f64;
                let d = self.depth(x, y);
                if d > best.0 {
                    best = (d, [x, y]);
                }
            }
        }
        if best.0 <= 0.0 || points < 3 {
            return None;
        }
        let [px, py] = best.1;
        let polygon = (0..points)
            .map(|k| {
                let (s, c) = (std::f64::consts::TAU * k as f64 / points as f64).sin_cos();
                let t = discs
                    .iter()
                    .map(|&([qx, qy], r)| {
                        // |p + t·u − q| = r with p inside: t = −b + √(b² − (|p − q|² − r²)).
                        let (dx, dy) = (px - qx, py - qy);
                        let b = dx * c + dy * s;
                        -b + (b * b - (dx * dx + dy * dy - r * r)).max(0.0).sqrt()
                    })
                    .fold(f64::INFINITY, f64::min);
                [px + t * c, py + t * s]
            })
            .collect();
        Some(polygon)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::PlannerKind;
    use crate::{evaluate, mission, plan};

    fn flown(text: &str, kind: PlannerKind, intervals: usize) -> (Scenario, Trajectory) {
        let mut s = Scenario::from_toml_str(text).unwrap();
        s.mission.intervals = intervals;
        s.planner.tree.samples = 300;
        let mut p = plan::build_as(kind, &s).unwrap();
        let record = mission::fly(&s, p.as_mut()).unwrap();
        (s, record.trajectory)
    }

    #[test]
    fn figures_equal_the_model_functions_and_the_evaluator() {
        use crate::model::channel::{LinkBudget, linear_to_db};
        use crate::model::constraints::min_separation_m;
        use crate::model::disguise::{bearing, slot_change};
        for (text, kind) in [
            (crate::scenarios::CASE1, PlannerKind::Random),
            (crate::scenarios::CASE5, PlannerKind::Random),
            (crate::scenarios::CASE5, PlannerKind::RrtPaper),
        ] {
            let (mut s, t) = flown(text, kind, 3);
            s.eavesdropping.schedule = vec![crate::scenario::ThresholdChange { from_step: 20, threshold_db: 3.5 }];
            let e = evaluate(&s, &t).unwrap();
            let series = Series::new(&s, &t).unwrap();
            assert_eq!(series.steps(), e.steps);
            assert_eq!((series.threshold_db[0], series.threshold_db[19], series.threshold_db[20]), (3.0, 3.0, 3.5));
            let budget = LinkBudget::new(&s.channel);
            for k in 0..=e.steps {
                let at: Vec<Point> = t.states.iter().map(|st| st[k].position_m).collect();
                for (j, n) in s.nodes.iter().enumerate() {
                    assert_eq!(series.snr_db[j][k], linear_to_db(budget.combined(&at, &n.position_m)));
                    for (i, p) in at.iter().enumerate() {
                        assert_eq!(series.distance_m[i][j][k], crate::model::distance(p, &n.position_m));
                        if k > 0 {
                            let prev = bearing(&t.states[i][k - 1].position_m, &n.position_m);
                            let g = slot_change(s.disguise.eta, prev, bearing(p, &n.position_m)) / s.mission.slot_s;
                            assert_eq!(series.disguise[i][j][k - 1], g);
                        }
                    }
                }
                if let Some(sep) = &series.min_separation_m {
                    assert!((sep[k] - min_separation_m(&at).unwrap()).abs() < 1e-9);
                }
            }
            for (j, nd) in e.nodes.iter().enumerate() {
                let min =
                    (1..=e.steps).map(|k| series.snr_db[j][k] - series.threshold_db[k]).fold(f64::INFINITY, f64::min);
                assert_eq!(min, nd.min_snr_margin_db);
            }
            for (i, u) in e.uavs.iter().enumerate() {
                let mean = series.disguise_sorted(i).iter().sum::<f64>() / (e.steps * s.nodes.len()) as f64;
                assert!((mean - u.mean_disguise).abs() <= 1e-12 * u.mean_disguise.abs().max(1.0));
            }
        }
    }

    #[test]
    fn shape_errors_are_reported() {
        let (s, mut t) = flown(crate::scenarios::CASE1, PlannerKind::Random, 1);
        t.states[0].pop();
        assert!(Series::new(&s, &t).is_err());
        t.states.clear();
        assert!(Series::new(&s, &t).is_err());
    }

    #[test]
    fn lone_region_by_hand() {
        // Case 1: one node at the origin; range at 3 dB is 10^((60 − 3)/20) = 707.9 m; at 400 m
        // altitude the disc's radius is √(707.9² − 400²) = 584.1 m.
        let s = Scenario::from_toml_str(crate::scenarios::CASE1).unwrap();
        let r = LoneUavRegion::new(&s, 400.0, 3.0);
        let expect = (10f64.powf(57.0 / 20.0).powi(2) - 400.0f64.powi(2)).sqrt();
        assert!((r.discs[0].unwrap().1 - expect).abs() < 1e-9);
        assert!(r.contains(0.0, 584.0) && !r.contains(0.0, 585.0));
        let poly = r.boundary(64).unwrap();
        for p in &poly {
            assert!((p[0].hypot(p[1]) - expect).abs() < 1e-6, "{p:?}");
        }
        // Case 5's three nodes: (0, 200) is within 584 m of all three; every boundary vertex
        // lies on the edge of the intersection.
        let mut c5 = Scenario::from_toml_str(crate::scenarios::CASE5).unwrap();
        let r5 = LoneUavRegion::new(&c5, 400.0, 3.0);
        assert!(r5.contains(0.0, 200.0));
        for [x, y] in r5.boundary(90).unwrap() {
            let depth = r5.depth(x, y);
            assert!(depth.abs() < 1e-6, "({x}, {y}): {depth}");
        }
        // Spread nodes: no single position reaches them all.
        c5.nodes[2].position_m = [0.0, 2000.0, 0.0];
        assert!(LoneUavRegion::new(&c5, 400.0, 3.0).boundary(64).is_none());
        // Too high to reach any node at all.
        assert!(LoneUavRegion::new(&s, 800.0, 3.0).discs[0].is_none());
        assert_eq!(max_threshold_db(&s), 3.0);
    }
}
