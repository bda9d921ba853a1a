//! Kinodynamic trees under (13), and the sample-and-extend growth of Algorithm 1.

use super::NearestIndex;
use super::ops::{NoOps, Ops};
use crate::model::disguise::{bearing, slot_change};
use crate::model::dynamics::{Choice, Control, Kinematics, UavState};
use crate::model::{Model, Point, distance};
use crate::rng::UmbraRng;
use rand::RngExt;

/// What a tree grows among: the nodes at each depth of the interval, and its obstacles.
#[derive(Clone, Copy, Debug)]
pub struct Env<'a> {
    model: Option<&'a Model>,
    nodes: &'a [Point],
}

impl<'a> Env<'a> {
    /// Stationary nodes at `nodes`, no obstacles.
    pub fn fixed(nodes: &'a [Point]) -> Self {
        Self { model: None, nodes }
    }

    /// The nodes and obstacles of the interval `model` is set to ([`Model::set_interval`]).
    pub fn of(model: &'a Model) -> Self {
        Self { model: Some(model), nodes: &model.nodes }
    }

    /// The nodes at slot `depth` of the interval.
    #[inline]
    pub fn nodes(&self, depth: u32) -> &'a [Point] {
        match self.model {
            Some(m) => m.nodes_at(depth as usize),
            None => self.nodes,
        }
    }

    /// Whether `p` is strictly inside an obstacle, or outside the operating area, at slot `depth`
    /// of the interval (O1), (O9).
    #[inline]
    pub fn inside(&self, p: &Point, depth: u32) -> bool {
        self.model.is_some_and(|m| {
            let t = m.slot_time_s(depth as usize);
            m.world.forbids(p, t)
        })
    }

    /// Whether the segment of slot `depth` (from depth − 1 to depth), `a` → `b`, keeps `margin_m`
    /// (plus the model's [`Model::obstacle_margin_m`]) from every obstacle (O2).
    #[inline]
    pub fn segment_clear(&self, a: &Point, b: &Point, depth: u32, margin_m: f64) -> bool {
        self.model.is_none_or(|m| {
            !m.world.has_obstacles()
                || m.world.segment_clear(
                    a,
                    b,
                    m.slot_time_s(depth as usize - 1),
                    m.slot_time_s(depth as usize),
                    margin_m + m.obstacle_margin_m,
                )
        })
    }
}

/// A tree of states reachable under (13), rooted at a UAV's state at the interval start.
///
/// Each vertex records its parent, the control that reached it, its depth (slots from the
/// root) and, per node j, Σ d_ij over its root path, so that (12) is an O(M) check.
#[derive(Clone, Debug)]
pub struct Tree {
    states: Vec<UavState>,
    /// (cos θ, sin θ) of each vertex's heading: vertices are extended many times.
    dirs: Vec<[f64; 2]>,
    parents: Vec<u32>,
    controls: Vec<Control>,
    depths: Vec<u32>,
    distance_sums: Vec<f64>,
    nodes: usize,
    /// With [`Tree::tracking_disguise`].
    disguise: Option<DisguiseTrack>,
}

/// η, per vertex and node the bearing (α, d), and per vertex Σ_j Σ_l (η|Δα| + |Δd|) along
/// its root path.
#[derive(Clone, Debug)]
struct DisguiseTrack {
    eta: f64,
    bearings: Vec<(f64, f64)>,
    sums: Vec<f64>,
    /// The estimate for nodes left out of the model, added to every step's change.
    far: Option<crate::model::disguise::FarField>,
}

impl Tree {
    /// A tree holding only `root`, measuring distances to `nodes`.
    pub fn new(root: UavState, nodes: &[Point]) -> Self {
        Self::with_capacity(root, nodes, 1)
    }

    /// [`Tree::new`] with room for `vertices` vertices.
    pub fn with_capacity(root: UavState, nodes: &[Point], vertices: usize) -> Self {
        let (s, c) = root.heading_rad.sin_cos();
        let mut t = Self {
            states: Vec::with_capacity(vertices),
            dirs: Vec::with_capacity(vertices),
            parents: Vec::with_capacity(vertices),
            controls: Vec::with_capacity(vertices),
            depths: Vec::with_capacity(vertices),
            distance_sums: Vec::with_capacity(vertices * nodes.len()),
            nodes: nodes.len(),
            disguise: None,
        };
        t.states.push(root);
        t.dirs.push([c, s]);
        t.parents.push(u32::MAX);
        t.controls.push(Control::STRAIGHT);
        t.depths.push(0);
        t.distance_sums.extend(std::iter::repeat_n(0.0, nodes.len()));
        t
    }

    /// A tree that also accumulates (9)'s changes along every root path, with weight `eta`.
    pub fn tracking_disguise(root: UavState, nodes: &[Point], eta: f64, vertices: usize) -> Self {
        let mut t = Self::with_capacity(root, nodes, vertices);
        let mut bearings = Vec::with_capacity(vertices * nodes.len());
        bearings.extend(nodes.iter().map(|q| bearing(&root.position_m, q)));
        let mut sums = Vec::with_capacity(vertices);
        sums.push(0.0);
        t.disguise = Some(DisguiseTrack { eta, bearings, sums, far: None });
        t
    }

    /// This tree, also adding `far`'s estimate of the nodes left out to every step's (9) change.
    pub fn with_far_field(mut self, far: Option<crate::model::disguise::FarField>) -> Self {
        if let Some(d) = &mut self.disguise {
            d.far = far;
        }
        self
    }

    /// (cos θ, sin θ) of vertex `v`'s heading, as `f64::sin_cos` gives them.
    pub fn dir(&self, v: u32) -> [f64; 2] {
        self.dirs[v as usize]
    }

    /// Σ_j Σ_l (η|Δα| + |Δd|) along the root path of `v` (the (9) term before 1/D_i), when
    /// the tree tracks it.
    pub fn disguise_sum(&self, v: u32) -> Option<f64> {
        self.disguise.as_ref().map(|d| d.sums[v as usize])
    }

    /// Number of vertices, root included.
    pub fn len(&self) -> usize {
        self.states.len()
    }

    /// Whether the tree is only its root (never empty).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The state of vertex `v`.
    pub fn state(&self, v: u32) -> &UavState {
        &self.states[v as usize]
    }

    /// The parent of vertex `v` (`None` for the root).
    pub fn parent(&self, v: u32) -> Option<u32> {
        let p = self.parents[v as usize];
        (p != u32::MAX).then_some(p)
    }

    /// The depth of vertex `v` in slots.
    pub fn depth(&self, v: u32) -> u32 {
        self.depths[v as usize]
    }

    /// Adds a child of `parent` reached by `control`; returns its id.
    pub fn push(&mut self, parent: u32, control: Control, state: UavState, nodes: &[Point]) -> u32 {
        self.push_with(parent, control, state, nodes, &mut NoOps)
    }

    /// [`Tree::push`], counting its operations into `ops`.
    pub fn push_with<O: Ops>(
        &mut self,
        parent: u32,
        control: Control,
        state: UavState,
        nodes: &[Point],
        ops: &mut O,
    ) -> u32 {
        ops.fpo(9 * nodes.len() as u64); // per node: a distance (8) and a running sum (1)
        ops.calls(nodes.len() as u64); // and its square root
        let id = self.states.len() as u32;
        let p = parent as usize;
        match &mut self.disguise {
            None => {
                for (j, q) in nodes.iter().enumerate() {
                    let sum = self.distance_sums[p * self.nodes + j] + distance(&state.position_m, q);
                    self.distance_sums.push(sum);
                }
            }
            Some(d) => {
                // One bearing per node gives both the (9) change and the (12) distance.
                let mut change = 0.0;
                for (j, q) in nodes.iter().enumerate() {
                    let next = bearing(&state.position_m, q);
                    change += slot_change(d.eta, d.bearings[p * self.nodes + j], next); // (9)
                    d.bearings.push(next);
                    self.distance_sums.push(self.distance_sums[p * self.nodes + j] + next.1);
                }
                if let Some(far) = &d.far {
                    change += far.change(&self.states[p].position_m, &state.position_m);
                }
                d.sums.push(d.sums[p] + change);
                ops.fpo(11 * nodes.len() as u64);
                ops.calls(2 * nodes.len() as u64);
            }
        }
        let (sn, cs) = state.heading_rad.sin_cos();
        ops.calls(1);
        self.states.push(state);
        self.dirs.push([cs, sn]);
        self.parents.push(parent);
        self.controls.push(control);
        self.depths.push(self.depths[p] + 1);
        id
    }

    /// Vertex ids at exactly `depth` slots from the root, in id order.
    pub fn at_depth(&self, depth: u32) -> impl Iterator<Item = u32> + '_ {
        self.depths.iter().enumerate().filter(move |(_, d)| **d == depth).map(|(v, _)| v as u32)
    }

    /// (12) along the root path of `v`: (1/depth)·Σ d_ij for node j.
    pub fn mean_distance_m(&self, v: u32, node: usize) -> f64 {
        let v = v as usize;
        self.distance_sums[v * self.nodes + node] / self.depths[v] as f64
    }

    /// The smallest (12) margin along the root path of `v`: min_j mean d_ij − D_i.
    pub fn mean_distance_margin_m(&self, v: u32, mean_distance_min_m: f64) -> f64 {
        (0..self.nodes).map(|j| self.mean_distance_m(v, j) - mean_distance_min_m).fold(f64::INFINITY, f64::min)
    }

    /// The root path of `v`, root excluded: its states and the controls that reach them.
    pub fn path(&self, v: u32) -> (Vec<UavState>, Vec<Control>) {
        let depth = self.depths[v as usize] as usize;
        let mut states = Vec::with_capacity(depth);
        let mut controls = Vec::with_capacity(depth);
        let mut u = v as usize;
        while self.parents[u] != u32::MAX {
            states.push(self.states[u]);
            controls.push(self.controls[u]);
            u = self.parents[u] as usize;
        }
        states.reverse();
        controls.reverse();
        (states, controls)
    }
}

/// The cylinder Algorithm 1 samples in: centred on the UAV, horizontal radius V_i·T,
/// height 2·W_i·T, clipped to the altitude band.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cylinder {
    /// Centre of the base, x and y.
    pub centre: [f64; 2],
    /// Horizontal radius, m.
    pub radius_m: f64,
    /// Bottom altitude, m.
    pub z_lo_m: f64,
    /// Top altitude, m.
    pub z_hi_m: f64,
}

impl Cylinder {
    /// The sampling cylinder for a UAV at `root` over `slots` slots.
    pub fn around(root: &UavState, kin: &Kinematics, slots: usize) -> Self {
        let l = slots as f64;
        let z = root.position_m[2];
        Self {
            centre: [root.position_m[0], root.position_m[1]],
            radius_m: kin.step_m * l,
            z_lo_m: (z - kin.climb_m * l).max(kin.airspace.z_min_m),
            z_hi_m: (z + kin.climb_m * l).min(kin.airspace.z_max_m),
        }
    }

    /// A point drawn uniformly in the cylinder: (x, y) by rejection from the enclosing
    /// square (no square root or trigonometry), then the height.
    pub fn sample(&self, rng: &mut UmbraRng) -> Point {
        self.sample_with(rng, &mut NoOps)
    }

    /// [`Cylinder::sample`], counting its operations into `ops`.
    pub fn sample_with<O: Ops>(&self, rng: &mut UmbraRng, ops: &mut O) -> Point {
        let (u, v) = loop {
            let u = 2.0 * rng.random::<f64>() - 1.0;
            let v = 2.0 * rng.random::<f64>() - 1.0;
            ops.fpo(7);
            if u * u + v * v <= 1.0 {
                break (u, v);
            }
        };
        let z = self.z_lo_m + (self.z_hi_m - self.z_lo_m) * rng.random::<f64>();
        ops.fpo(7);
        [self.centre[0] + self.radius_m * u, self.centre[1] + self.radius_m * v, z]
    }

    /// The bounding box of everything a tree of `slots` slots can reach, with a cell of slack.
    pub fn reach_box(&self, kin: &Kinematics) -> (Point, Point) {
        let pad = kin.step_m.max(kin.climb_m);
        let r = self.radius_m + pad;
        (
            [self.centre[0] - r, self.centre[1] - r, self.z_lo_m - pad],
            [self.centre[0] + r, self.centre[1] + r, self.z_hi_m + pad],
        )
    }
}

/// The extension rule of Algorithm 1 under (13): from `from`, the control that brings the
/// new vertex closest to `target`.
///
/// The position one slot ahead depends only on the climb choice (the turn acts from the
/// next slot), so w is the climb that brings the new altitude closest to the target's.
/// The turn u is then the one whose new heading points closest to the target as seen from
/// the new position, i.e. whose heading vector has the largest dot product with the
/// direction to the target. Ties (of measure zero) go to level flight for w and to the
/// first of (−, 0, +) for u.
pub fn steer(kin: &Kinematics, from: &UavState, target: &Point) -> (Control, UavState) {
    let (s, c) = from.heading_rad.sin_cos();
    steer_with(kin, from, [c, s], &Turns::of(kin), target, &mut NoOps)
}

/// (cos, sin) of the turn per slot U_i·τ, for rotating heading vectors.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Turns {
    cos: f64,
    sin: f64,
}

impl Turns {
    /// The turn of `kin`.
    pub fn of(kin: &Kinematics) -> Self {
        let (sin, cos) = kin.turn_rad.sin_cos();
        Self { cos, sin }
    }
}

/// [`steer`] given `dir` = (cos θ, sin θ) of `from`'s heading (see [`Tree::dir`]), counting
/// its operations into `ops`.
pub(crate) fn steer_with<O: Ops>(
    kin: &Kinematics,
    from: &UavState,
    dir: [f64; 2],
    turns: &Turns,
    target: &Point,
    ops: &mut O,
) -> (Control, UavState) {
    // Climb: 2 candidates × (step, 2 band compares, 2 subtracts, 2 abs, compare) + 2;
    // advance: 2 multiply, 2 add; direction to the target: 2 subtract; turn: 2 rotations
    // (4 multiply, 2 add each) and 3 dot products (2 multiply, 1 add) with compares;
    // final heading: multiply, add, 2 compares.
    ops.fpo(18 + 4 + 2 + 12 + 12 + 4);
    let z = from.position_m[2];
    let (mut climb, mut new_z) = (Choice::Zero, z);
    for w in [Choice::Minus, Choice::Plus] {
        if let Some(nz) = kin.climb_to(z, w)
            && (target[2] - nz).abs() < (target[2] - new_z).abs()
        {
            (climb, new_z) = (w, nz);
        }
    }
    let [nx, ny, nz] = kin.advance_along(from, dir, new_z);
    let (dx, dy) = (target[0] - nx, target[1] - ny);
    let [c, s] = dir;
    // Heading vectors after −U·τ, 0, +U·τ: rotations of (c, s).
    let options = [
        (c * turns.cos + s * turns.sin, s * turns.cos - c * turns.sin),
        (c, s),
        (c * turns.cos - s * turns.sin, s * turns.cos + c * turns.sin),
    ];
    let mut turn = Choice::Minus;
    let mut best = f64::NEG_INFINITY;
    for (u, (ec, es)) in Choice::ALL.into_iter().zip(options) {
        let dot = ec * dx + es * dy;
        if dot > best {
            best = dot;
            turn = u;
        }
    }
    let control = Control { turn, climb };
    let next = UavState { position_m: [nx, ny, nz], heading_rad: kin.turned(from.heading_rad, turn) };
    (control, next)
}

/// Grows a tree as Algorithm 1 does: `samples` points drawn in the [`Cylinder`], each
/// extended from its nearest vertex by one slot of [`steer`].
///
/// Vertices `slots` deep are leaves: they are kept (they end the candidate paths) but are
/// never extended, so every sample grows a vertex that can still lie on a path of
/// exactly L slots. Nearest means 3-D Euclidean distance between positions.
pub fn grow_paper(
    kin: &Kinematics,
    root: UavState,
    nodes: &[Point],
    samples: usize,
    slots: usize,
    rng: &mut UmbraRng,
) -> Tree {
    grow_paper_with(kin, root, nodes, samples, slots, rng, &mut NoOps)
}

/// [`grow_paper`], counting its operations into `ops` (Table IV).
pub fn grow_paper_with<O: Ops>(
    kin: &Kinematics,
    root: UavState,
    nodes: &[Point],
    samples: usize,
    slots: usize,
    rng: &mut UmbraRng,
    ops: &mut O,
) -> Tree {
    grow_paper_in(kin, root, Env::fixed(nodes), samples, slots, rng, ops)
}

/// [`grow_paper_with`] among the nodes and obstacles of `env`, with the paper's extension to
/// obstacles (Section IV: "removing samples that encounter any obstacles"): a sample inside an
/// obstacle, at the time of the vertex it would grow, is dropped, and so is a new vertex inside
/// one. Nothing else changes; without obstacles the tree is [`grow_paper`]'s.
pub fn grow_paper_in<O: Ops>(
    kin: &Kinematics,
    root: UavState,
    env: Env<'_>,
    samples: usize,
    slots: usize,
    rng: &mut UmbraRng,
    ops: &mut O,
) -> Tree {
    let region = Cylinder::around(&root, kin, slots);
    let mut index = NearestIndex::new();
    let mut tree = Tree::with_capacity(root, env.nodes(0), samples + 1);
    index.insert(0, root.position_m);
    // A vertex at exactly the position of an indexed one can never be nearest (ties go to
    // the older vertex), so it is not indexed: this changes no result, only the work.
    // Such twins are common: a vertex's children share at most three positions, one per
    // climb, so a 3-bit mask per vertex finds them.
    let mut climbs_indexed: Vec<u8> = vec![0; samples + 1];
    let turns = Turns::of(kin);
    let leaf_depth = slots as u32;
    for _ in 0..samples {
        let target = region.sample_with(rng, ops);
        let Some((v, _)) = index.nearest_with(&target, ops) else { break };
        let depth = tree.depth(v) + 1;
        if env.inside(&target, depth) {
            continue;
        }
        let (control, next) = steer_with(kin, tree.state(v), tree.dir(v), &turns, &target, ops);
        if env.inside(&next.position_m, depth) {
            continue;
        }
        let id = tree.push_with(v, control, next, env.nodes(depth), ops);
        let bit = 1u8 << (control.climb as u8);
        if tree.depth(id) < leaf_depth && climbs_indexed[v as usize] & bit == 0 {
            climbs_indexed[v as usize] |= bit;
            index.insert(id, next.position_m);
            ops.insert();
        }
    }
    tree
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Airspace;
    use rand::SeedableRng;

    fn kin() -> Kinematics {
        Kinematics { step_m: 30.0, climb_m: 10.0, turn_rad: 1.0, airspace: Airspace { z_min_m: 200.0, z_max_m: 600.0 } }
    }

    #[test]
    fn steer_picks_climb_by_altitude_and_turn_by_bearing() {
        let from = UavState { position_m: [0.0, 0.0, 400.0], heading_rad: 0.0 };
        // Target above and to the left: climb, and turn left (+1 rad points closest to 90°).
        let (c, next) = steer(&kin(), &from, &[30.0, 300.0, 480.0]);
        assert_eq!(c, Control { turn: Choice::Plus, climb: Choice::Plus });
        assert_eq!(next.position_m, [30.0, 0.0, 410.0]);
        assert_eq!(next.heading_rad, 1.0);
        // Target straight ahead and slightly below (within half a climb step): level, straight.
        let (c, _) = steer(&kin(), &from, &[300.0, 0.0, 396.0]);
        assert_eq!(c, Control::STRAIGHT);
        // Target behind to the right: turn right.
        let (c, _) = steer(&kin(), &from, &[-100.0, -50.0, 100.0]);
        assert_eq!(c, Control { turn: Choice::Minus, climb: Choice::Minus });
    }

    #[test]
    fn grown_tree_obeys_dynamics_and_depth_limit() {
        let root = UavState { position_m: [0.0, -300.0, 595.0], heading_rad: 0.3 };
        let nodes = [[0.0, 0.0, 0.0], [500.0, 0.0, 0.0]];
        let mut rng = UmbraRng::seed_from_u64(1);
        let tree = grow_paper(&kin(), root, &nodes, 2000, 15, &mut rng);
        assert_eq!(tree.len(), 2001);
        let k = kin();
        for v in 1..tree.len() as u32 {
            let (states, controls) = tree.path(v);
            assert_eq!(states.len() as u32, tree.depth(v));
            assert!(tree.depth(v) <= 15);
            let mut s = root;
            for (st, c) in states.iter().zip(&controls) {
                s = k.step(&s, *c).expect("allowed control");
                assert_eq!(&s, st);
                assert!(k.airspace.contains(s.position_m[2]));
            }
            for (j, q) in nodes.iter().enumerate() {
                let mean: f64 = states.iter().map(|s| distance(&s.position_m, q)).sum::<f64>() / states.len() as f64;
                assert!((tree.mean_distance_m(v, j) - mean).abs() < 1e-9);
            }
        }
        assert!(tree.at_depth(15).count() > 0);
    }

    #[test]
    fn cylinder_samples_stay_inside_and_clip_to_the_band() {
        let root = UavState { position_m: [10.0, 20.0, 550.0], heading_rad: 0.0 };
        let cyl = Cylinder::around(&root, &kin(), 15);
        assert_eq!(cyl.radius_m, 450.0);
        assert_eq!((cyl.z_lo_m, cyl.z_hi_m), (400.0, 600.0));
        let mut rng = UmbraRng::seed_from_u64(2);
        for _ in 0..1000 {
            let p = cyl.sample(&mut rng);
            assert!(((p[0] - 10.0).powi(2) + (p[1] - 20.0).powi(2)).sqrt() <= 450.0 + 1e-9);
            assert!((400.0..=600.0).contains(&p[2]));
        }
    }
}
