//! Wide-area scenarios: nodes spread over a region by a seeded point process, and a team that
//! can eavesdrop on all of them, by construction.
//!
//! **Nodes** (on the ground, in the rectangle [−W/2, W/2] × [−H/2, H/2]), by [`Layout`]:
//!
//! - `uniform`: M independent uniform points (a Poisson process conditioned on M points);
//! - `clusters`: a Thomas process: ⌈M / [`CLUSTER_SIZE`]⌉ parents uniform in the area, node j
//!   a child of parent j mod k, displaced by a normal offset of σ = [`CLUSTER_SIGMA_M`] per axis;
//! - `city`: the same with parents drawn about the area's centre (normal, σ = W/6 and H/6) and
//!   children closer (σ = [`CITY_SIGMA_M`]), so that a dense centre thins out to suburbs.
//!
//! A point drawn outside the area is drawn again.
//!
//! **The team is placed so that E = 1 holds by construction.** With R the distance at which one
//! UAV alone hears a node at C + [`MARGIN_DB`] dB, each UAV loiters a circle centred above a
//! node (its group's seed), at an altitude z of at least D_i + 10 m: every node is then at least
//! z ≥ D_i away at every instant, which is (12) against every node. Nodes are grouped greedily,
//! in order: an unassigned node seeds a group of every unassigned node within the horizontal
//! reach √(R² − z_top²) − r − 10 m of it (r the largest turning radius, z_top the highest layer
//! used), so that its group's UAV hears each of them at C wherever on its circle it is: (10).
//! Seeds are farther apart than the reach, so circles of different groups are far apart
//! horizontally; the UAVs of one group are stacked in layers [`LAYER_GAP_M`] plus d_safe apart:
//! (11). The number of layers is the least that holds the team (⌈N / groups⌉ per group), and
//! the reach is taken at its top layer. The whole formation is then certified by
//! [`crate::plan::formation::certify`], and a formation that is not certified is an error, never
//! a scenario.
//!
//! With [`Start::InPlace`] each UAV starts on its circle (so the start itself is certified);
//! with [`Start::Depots`] the team starts at ⌈N / [`DEPOT_SIZE`]⌉ depots drawn uniformly in the
//! area, on a grid [`DEPOT_SPACING_M`] apart at the lowest layer, and must first fly to its
//! circles (`umbra check` gives the arrival bound). UAVs cycle through the paper's speeds and
//! D_i (30, 25, 20 m/s; 400, 350, 300 m), U = 1 rad/s, W = 10 m/s. The base scenario gives
//! everything else (mission, channel, C, airspace, d_safe, planner).

use crate::model::Model;
use crate::model::dynamics::{Choice, UavState};
use crate::model::loiter::Loiter;
use crate::plan::formation;
use crate::rng::{Purpose, Streams};
use crate::scenario::{Node, Scenario, ScenarioError, Uav, limits};
use rand::RngExt;
use rand_distr::{Distribution, Normal};

/// Nodes per parent of the `clusters` layout.
pub const CLUSTER_SIZE: usize = 6;
/// The spread of a `clusters` child about its parent, per axis, m.
pub const CLUSTER_SIGMA_M: f64 = 250.0;
/// The spread of a `city` child about its parent, per axis, m.
pub const CITY_SIGMA_M: f64 = 120.0;
/// Above C by this much each node is heard from its group's circle, dB.
pub const MARGIN_DB: f64 = 1.0;
/// Vertical gap between stacked circles beyond d_safe, m.
pub const LAYER_GAP_M: f64 = 10.0;
/// UAVs per depot.
pub const DEPOT_SIZE: usize = 100;
/// Spacing of a depot's launch grid, m.
pub const DEPOT_SPACING_M: f64 = 60.0;

/// How the nodes are spread. See the [module docs](self).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// Independent uniform points.
    Uniform,
    /// A Thomas cluster process.
    Clusters,
    /// Clusters about a dense centre.
    City,
}

impl Layout {
    /// The word on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Layout::Uniform => "uniform",
            Layout::Clusters => "clusters",
            Layout::City => "city",
        }
    }

    /// The layout of that word.
    pub fn from_name(s: &str) -> Option<Self> {
        [Layout::Uniform, Layout::Clusters, Layout::City].into_iter().find(|l| l.name() == s)
    }
}

/// Where the team starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Start {
    /// On the circles of the constructed formation.
    InPlace,
    /// At depots, on a launch grid.
    Depots,
}

impl Start {
    /// The word on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Start::InPlace => "in-place",
            Start::Depots => "depots",
        }
    }

    /// The start of that word.
    pub fn from_name(s: &str) -> Option<Self> {
        [Start::InPlace, Start::Depots].into_iter().find(|l| l.name() == s)
    }
}

/// What to generate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WideArea {
    /// The area's width (x), m.
    pub width_m: f64,
    /// The area's height (y), m.
    pub height_m: f64,
    /// How the nodes are spread.
    pub layout: Layout,
    /// N.
    pub uavs: usize,
    /// M.
    pub nodes: usize,
    /// The seed of the node placement (and the scenario's `mission.seed`).
    pub seed: u64,
    /// Where the team starts.
    pub start: Start,
}

/// Why no scenario was generated.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum WideAreaError {
    /// A size or count out of range.
    #[error("{0}")]
    Argument(String),
    /// The base's channel, threshold or airspace leaves no circle from which a UAV hears a node
    /// and keeps D_i.
    #[error("{0}")]
    NoReach(String),
    /// Fewer UAVs than groups of nodes, or more than the layers hold.
    #[error("{0}")]
    TeamSize(String),
    /// The constructed formation did not certify (a bug, reported rather than written).
    #[error("the constructed formation is not certified: {0}")]
    NotCertified(String),
    /// The generated scenario is not valid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
}

/// The paper's roster of speeds and D_i, in turn.
const ROSTER: [(f64, f64); 3] = [(30.0, 400.0), (25.0, 350.0), (20.0, 300.0)];

/// A point of the layout, drawn again until it lies in the area.
fn inside(
    rng: &mut crate::rng::UmbraRng,
    half: [f64; 2],
    draw: impl Fn(&mut crate::rng::UmbraRng) -> [f64; 2],
) -> [f64; 2] {
    loop {
        let p = draw(rng);
        if p[0].abs() <= half[0] && p[1].abs() <= half[1] {
            return p;
        }
    }
}

/// The nodes of `w`'s layout, seeded by `w.seed`.
pub fn nodes(w: &WideArea) -> Vec<[f64; 2]> {
    let mut rng = Streams::new(w.seed).rng(Purpose::Generate, 0, 0);
    let half = [w.width_m / 2.0, w.height_m / 2.0];
    let uniform =
        |rng: &mut crate::rng::UmbraRng| [rng.random_range(-half[0]..=half[0]), rng.random_range(-half[1]..=half[1])];
    let children = |rng: &mut crate::rng::UmbraRng, parents: &[[f64; 2]], sigma: f64| -> Vec<[f64; 2]> {
        let offset = Normal::new(0.0, sigma).expect("a positive spread");
        (0..w.nodes)
            .map(|j| {
                let c = parents[j % parents.len()];
                inside(rng, half, |r| [c[0] + offset.sample(r), c[1] + offset.sample(r)])
            })
            .collect()
    };
    let parents = w.nodes.div_ceil(CLUSTER_SIZE);
    match w.layout {
        Layout::Uniform => (0..w.nodes).map(|_| uniform(&mut rng)).collect(),
        Layout::Clusters => {
            let p: Vec<[f64; 2]> = (0..parents).map(|_| uniform(&mut rng)).collect();
            children(&mut rng, &p, CLUSTER_SIGMA_M)
        }
        Layout::City => {
            let (sx, sy) = (Normal::new(0.0, w.width_m / 6.0), Normal::new(0.0, w.height_m / 6.0));
            let (Ok(sx), Ok(sy)) = (sx, sy) else { return Vec::new() };
            let p: Vec<[f64; 2]> =
                (0..parents).map(|_| inside(&mut rng, half, |r| [sx.sample(r), sy.sample(r)])).collect();
            children(&mut rng, &p, CITY_SIGMA_M)
        }
    }
}

/// Greedy groups of `nodes` within `reach_m` of their seed (the first unassigned node): each
/// group's seed index, then its members.
fn groups(nodes: &[[f64; 2]], reach_m: f64) -> Vec<(usize, Vec<usize>)> {
    let mut group_of = vec![usize::MAX; nodes.len()];
    let mut out: Vec<(usize, Vec<usize>)> = Vec::new();
    for seed in 0..nodes.len() {
        if group_of[seed] != usize::MAX {
            continue;
        }
        let g = out.len();
        let c = nodes[seed];
        let members: Vec<usize> = (seed..nodes.len())
            .filter(|&j| group_of[j] == usize::MAX && (nodes[j][0] - c[0]).hypot(nodes[j][1] - c[1]) <= reach_m)
            .collect();
        for &j in &members {
            group_of[j] = g;
        }
        out.push((seed, members));
    }
    out
}

/// The wide-area scenario of `w` on `base`'s mission, channel, threshold, airspace, safety and
/// planner. Deterministic. See the [module docs](self).
pub fn wide_area(base: &Scenario, w: &WideArea) -> Result<Scenario, WideAreaError> {
    let arg = |m: String| Err(WideAreaError::Argument(m));
    if !(w.width_m.is_finite() && w.height_m.is_finite() && w.width_m > 0.0 && w.height_m > 0.0)
        || w.width_m.max(w.height_m) > limits::MAX_EXTENT_M
    {
        return arg(format!("the area must be positive and at most {:e} m a side", limits::MAX_EXTENT_M));
    }
    if !(1..=limits::MAX_UAVS).contains(&w.uavs) || !(1..=limits::MAX_NODES).contains(&w.nodes) {
        return arg(format!(
            "needs 1 to {} UAVs and 1 to {} nodes, got {} and {}",
            limits::MAX_UAVS,
            limits::MAX_NODES,
            w.uavs,
            w.nodes
        ));
    }
    let mut s = base.clone();
    s.name = format!(
        "wide-{}-n{}-m{}-{}x{}km-s{}",
        w.layout.name(),
        w.uavs,
        w.nodes,
        w.width_m / 1e3,
        w.height_m / 1e3,
        w.seed
    );
    s.mission.seed = w.seed;
    s.obstacles.clear();
    s.operating_area = None;
    let points = nodes(w);
    s.nodes = points
        .iter()
        .enumerate()
        .map(|(j, p)| Node { name: format!("node{}", j + 1), position_m: [p[0], p[1], 0.0], track: None })
        .collect();
    s.uavs = (0..w.uavs)
        .map(|i| {
            let (speed_mps, mean_distance_min_m) = ROSTER[i % ROSTER.len()];
            Uav {
                name: format!("uav{}", i + 1),
                start: UavState { position_m: [0.0, 0.0, 0.0], heading_rad: 0.0 },
                speed_mps,
                turn_rate_rps: 1.0,
                climb_rate_mps: 10.0,
                mean_distance_min_m,
            }
        })
        .collect();

    let c_db = s.eavesdropping.max_threshold_db() + formation_margin_db(&s);
    let model = Model::new(&s);
    let range_m = model.budget.range_m(c_db + MARGIN_DB);
    let shapes: Vec<Loiter> = s
        .uavs
        .iter()
        .zip(&model.kinematics)
        .map(|(u, k)| Loiter::from_state(k, &u.start, Choice::Plus))
        .collect::<Option<_>>()
        .ok_or_else(|| WideAreaError::NoReach("a UAV of the roster cannot loiter a circle".into()))?;
    let radius_m = shapes.iter().map(|c| c.radius_m).fold(0.0, f64::max);
    let d_max = s.uavs.iter().map(|u| u.mean_distance_min_m).fold(0.0, f64::max);
    let gap = s.safety.d_safe_m + s.planner.margin_m + LAYER_GAP_M;
    let z_lo = (d_max + 10.0).max(s.airspace.z_min_m);
    let max_layers =
        if z_lo > s.airspace.z_max_m { 0 } else { ((s.airspace.z_max_m - z_lo) / gap).floor() as usize + 1 };
    let reach = |layers: usize| {
        (range_m.powi(2) - (z_lo + (layers - 1) as f64 * gap).powi(2)).max(0.0).sqrt() - radius_m - 10.0
    };
    if max_layers == 0 || reach(1) <= 2.0 * radius_m + gap {
        return Err(WideAreaError::NoReach(format!(
            "no circle hears a node at C + {MARGIN_DB} dB (range {range_m:.1} m) from an altitude of at least D_i + 10 m ({z_lo:.0} m) within the airspace [{}, {}] m",
            s.airspace.z_min_m, s.airspace.z_max_m
        )));
    }
    // The fewest layers that hold the team: more layers reach less far, so more groups.
    let mut chosen = None;
    for layers in 1..=max_layers {
        let r = reach(layers);
        // Seeds are farther apart than the reach: beyond two circles and d_safe, the first
        // layers of neighbouring groups keep clear of each other.
        if r <= 2.0 * radius_m + gap {
            break;
        }
        let g = groups(&points, r);
        if g.len() <= w.uavs && w.uavs.div_ceil(g.len()) <= layers {
            chosen = Some((layers, g));
            break;
        }
        if g.len() > w.uavs {
            return Err(WideAreaError::TeamSize(format!(
                "{} nodes over {} × {} km fall into {} groups that one loitering UAV each can hear (reach {:.0} m): give --uavs {} or more",
                w.nodes,
                w.width_m / 1e3,
                w.height_m / 1e3,
                g.len(),
                r,
                g.len()
            )));
        }
    }
    let Some((_, groups)) = chosen else {
        return Err(WideAreaError::TeamSize(format!(
            "{} UAVs do not fit the {max_layers} altitude layers above the groups of nodes: give fewer UAVs or more nodes",
            w.uavs
        )));
    };
    // UAV i to group i mod G, in the layer of its rank within the group.
    let mut circles = Vec::with_capacity(w.uavs);
    for (i, shape) in shapes.iter().enumerate() {
        let (seed, _) = &groups[i % groups.len()];
        let layer = i / groups.len();
        let centre = points[*seed];
        let z_m = z_lo + layer as f64 * gap;
        let circle = Loiter { centre, z_m, ..*shape };
        // The state on the circle whose circle is this one: the shape's offset from its own
        // state, reversed.
        let start =
            UavState { position_m: [centre[0] - shape.centre[0], centre[1] - shape.centre[1], z_m], heading_rad: 0.0 };
        s.uavs[i].start = start;
        circles.push(circle);
    }
    let model = Model::new(&s);
    let f = formation::certify(&model, &circles, c_db, 0.0);
    if !f.is_certified() {
        return Err(WideAreaError::NotCertified(format!("{f:?}")));
    }
    if w.start == Start::Depots {
        let mut rng = Streams::new(w.seed).rng(Purpose::Generate, 1, 0);
        let half = [w.width_m / 2.0, w.height_m / 2.0];
        let side = (DEPOT_SIZE as f64).sqrt().ceil() as usize;
        // Launch grids apart by a grid's width and d_safe: drawn again (at most 1000 times)
        // where one would overlap an earlier one.
        let apart = side as f64 * DEPOT_SPACING_M + s.safety.d_safe_m;
        let mut depots: Vec<[f64; 2]> = Vec::new();
        for _ in 0..w.uavs.div_ceil(DEPOT_SIZE) {
            let mut tries = 0;
            let d = loop {
                let d = [rng.random_range(-half[0]..=half[0]), rng.random_range(-half[1]..=half[1])];
                tries += 1;
                if depots.iter().all(|e| (e[0] - d[0]).abs().max((e[1] - d[1]).abs()) >= apart) {
                    break d;
                }
                if tries == 1000 {
                    return Err(WideAreaError::Argument(format!(
                        "the area is too small for {} depots of up to {DEPOT_SIZE} UAVs, {apart:.0} m apart",
                        w.uavs.div_ceil(DEPOT_SIZE)
                    )));
                }
            };
            depots.push(d);
        }
        for (i, u) in s.uavs.iter_mut().enumerate() {
            let (d, k) = (i % depots.len(), i / depots.len());
            let (col, row) = ((k % side) as f64, (k / side) as f64);
            let c = depots[d];
            let offset = (side as f64 - 1.0) / 2.0;
            u.start = UavState {
                position_m: [c[0] + (col - offset) * DEPOT_SPACING_M, c[1] + (row - offset) * DEPOT_SPACING_M, z_lo],
                heading_rad: 0.0,
            };
        }
    }
    s.validate()?;
    Ok(s)
}

/// The certificate's threshold increase under the outage criterion (0 under the mean one).
fn formation_margin_db(s: &Scenario) -> f64 {
    let mut model = Model::new(s);
    model.outage = s
        .eavesdropping
        .criterion
        .outage_max()
        .map(|max| crate::model::outage::OutageLimit { rician_k: s.channel.rician_k, max });
    formation::outage_margin_db(&model)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::distance;

    fn case5() -> Scenario {
        Scenario::from_toml_str(crate::scenarios::CASE5).unwrap()
    }

    fn area(layout: Layout, n: usize, m: usize, seed: u64, start: Start) -> WideArea {
        WideArea { width_m: 5000.0, height_m: 4000.0, layout, uavs: n, nodes: m, seed, start }
    }

    #[test]
    fn every_layout_gives_a_valid_scenario_whose_start_is_certified() {
        let base = case5();
        for layout in [Layout::Uniform, Layout::Clusters, Layout::City] {
            let w = area(layout, 40, 30, 7, Start::InPlace);
            let s = wide_area(&base, &w).unwrap();
            assert_eq!((s.uavs.len(), s.nodes.len()), (40, 30));
            assert!(s.nodes.iter().all(|n| n.position_m[0].abs() <= 2500.0 && n.position_m[1].abs() <= 2000.0));
            // Deterministic, and the seed matters.
            assert_eq!(wide_area(&base, &w).unwrap(), s);
            assert_ne!(wide_area(&base, &WideArea { seed: 8, ..w }).unwrap().nodes, s.nodes);
            // Each UAV's circle from its start state, certified from scratch for the team.
            let model = Model::new(&s);
            let circles: Vec<Loiter> = s
                .uavs
                .iter()
                .zip(&model.kinematics)
                .map(|(u, k)| Loiter::from_state(k, &u.start, Choice::Plus).unwrap())
                .collect();
            let f = formation::certify(&model, &circles, s.eavesdropping.max_threshold_db(), 0.0);
            assert!(f.is_certified(), "{layout:?}: {f:?}");
            // Independently: every node within the hearing range of some UAV at every point of
            // its circle (3-D distance ≤ range at C), and every UAV above its D_i.
            let range = model.budget.range_m(s.eavesdropping.max_threshold_db());
            for n in &s.nodes {
                let heard = circles.iter().any(|c| {
                    let h = (c.centre[0] - n.position_m[0]).hypot(c.centre[1] - n.position_m[1]) + c.radius_m;
                    h.hypot(c.z_m) <= range
                });
                assert!(heard, "{layout:?}: {} is heard by no circle", n.name);
            }
            for (u, c) in s.uavs.iter().zip(&circles) {
                assert!(c.z_m >= u.mean_distance_min_m, "{layout:?}: {} loiters below D_i", u.name);
            }
        }
    }

    #[test]
    fn clusters_are_denser_than_uniform_points() {
        // The mean distance to the nearest other node: a Thomas process's is far smaller.
        let nearest = |l: Layout| {
            let p = nodes(&area(l, 1, 120, 3, Start::InPlace));
            let sum: f64 = (0..p.len())
                .map(|j| {
                    (0..p.len())
                        .filter(|&k| k != j)
                        .map(|k| (p[j][0] - p[k][0]).hypot(p[j][1] - p[k][1]))
                        .fold(f64::INFINITY, f64::min)
                })
                .sum();
            sum / p.len() as f64
        };
        let (u, c, city) = (nearest(Layout::Uniform), nearest(Layout::Clusters), nearest(Layout::City));
        // Uniform: about 0.5/√density = 0.5·√(20 km² / 120) ≈ 204 m.
        assert!(u > 150.0 && u < 260.0, "{u}");
        assert!(c < 0.75 * u && city < c, "uniform {u}, clusters {c}, city {city}");
    }

    #[test]
    fn too_small_a_team_is_refused_with_the_team_it_needs() {
        let e = wide_area(&case5(), &area(Layout::Uniform, 3, 60, 1, Start::InPlace)).unwrap_err();
        let WideAreaError::TeamSize(m) = &e else { panic!("{e}") };
        assert!(m.contains("give --uavs"), "{m}");
        // The number it names is enough.
        let need: usize = m.split("--uavs ").nth(1).and_then(|t| t.split(' ').next()).unwrap().parse().unwrap();
        assert!(wide_area(&case5(), &area(Layout::Uniform, need, 60, 1, Start::InPlace)).is_ok());
    }

    #[test]
    fn depots_launch_the_team_apart_and_inside_the_band() {
        let s = wide_area(&case5(), &area(Layout::City, 150, 100, 2, Start::Depots)).unwrap();
        for i in 0..s.uavs.len() {
            for h in 0..i {
                assert!(distance(&s.uavs[i].start.position_m, &s.uavs[h].start.position_m) >= s.safety.d_safe_m);
            }
        }
        // Two depots of up to 100 UAVs, 75 each, on grids that do not overlap.
        let mut corners: Vec<[i64; 2]> = s
            .uavs
            .iter()
            .map(|u| [u.start.position_m[0].round() as i64, u.start.position_m[1].round() as i64])
            .collect();
        corners.sort();
        corners.dedup();
        assert_eq!(corners.len(), 150);
    }
}
