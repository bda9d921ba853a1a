//! Each UAV's candidates for the combination search: the leaves of its tree, the fixed
//! paths ([`super::primitives`]) and loitering from the start.

use super::{Cand, Rrt};
use crate::model::channel::db_to_linear;
use crate::model::dynamics::{Choice, Kinematics, UavState};
use crate::model::loiter::{Loiter, LoiterTurns};
use crate::plan::NearestIndex;
use crate::plan::candidates::Candidate;
use crate::plan::certificate;
use crate::plan::ops::NoOps;
use crate::plan::tree::{Cylinder, Env, Tree, Turns, steer_with};
use crate::rng::{Purpose, Streams, UmbraRng};
use rand::RngExt;

impl Rrt {
    /// Tree growth and candidate selection for UAV `i`; `others` bounds the other UAVs' SNR
    /// (per slot and node, and per node on their circles) as [`Rrt::reach_bounds`] does.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn candidates_for(
        &self,
        i: usize,
        start: &UavState,
        others: &(Vec<f64>, Vec<f64>),
        thresholds: &[f64],
        cert_db: f64,
        interval: usize,
        streams: &Streams,
        samples: usize,
    ) -> Vec<Cand> {
        let m = &self.model;
        let kin = &m.kinematics[i];
        let d_min = m.mean_distance_min_m[i];
        // A UAV's trees come from its own streams, whichever part of the team it is planned in.
        let id = self.team_index.as_ref().map_or(i, |t| t[i]);
        let mut rng = streams.rng(Purpose::Tree, interval, id);
        let far = m.far_field(i).cloned();
        let tree = grow(kin, *start, Env::of(m), m.eta, samples, m.slots, &mut rng, m.deviation_m, far);

        // Leaves meeting (12), each with the turn directions whose circle meets (12) everywhere.
        let turns = LoiterTurns::of(kin);
        let mut ranked: Vec<Ranked> = Vec::new();
        for v in tree.at_depth(m.slots as u32) {
            if tree.mean_distance_margin_m(v, d_min) < 0.0 {
                continue;
            }
            let end = tree.state(v);
            for turn in [Choice::Minus, Choice::Plus] {
                if let Some(l) = Loiter::from_state_along(&turns, kin, end, tree.dir(v), turn)
                    && certificate::keeps_mean_distance(m, i, &l, self.cert_rho())
                {
                    ranked.push(Ranked { disguise: tree.disguise_sum(v).unwrap_or(0.0), v, turn });
                }
            }
        }

        // A candidate can join a feasible certified combination only if its own SNR plus the
        // others' bounds reaches C at every slot and node, and on the circles.
        let m_nodes = m.nodes.len();
        let slack = 1.0 - 1e-9;
        let plan_min: Vec<f64> =
            thresholds.iter().flat_map(|c| std::iter::repeat_n(db_to_linear(*c) * slack, m_nodes)).collect();
        let cert_min = db_to_linear(cert_db) * slack;
        let admissible = |c: &Cand| {
            c.path.snr_low.iter().zip(&others.0).zip(&plan_min).all(|((s, o), min)| s + o >= *min)
                && c.cert_snr.iter().zip(&others.1).all(|(s, o)| s + o >= cert_min)
        };
        let build = |v: u32, turn: Choice| {
            let (states, controls) = tree.path(v);
            let objective = tree.disguise_sum(v).unwrap_or(0.0) / d_min; // (9)
            self.cand(i, start, Candidate::with_objective(m, i, start, states, controls, objective), turn)
        };
        // The β best admissible leaves, in decreasing (9) (ties: smaller id, then turn). Only the
        // first few are usually needed: select the best 4β in linear time, sort only those, and
        // sort further only if they run out.
        let mut out: Vec<Cand> = Vec::new();
        let mut scanned = 0;
        while out.len() < self.paths && scanned < ranked.len() {
            let k = (scanned + 4 * self.paths.max(1)).min(ranked.len());
            let tail = &mut ranked[scanned..];
            if k - scanned < tail.len() {
                tail.select_nth_unstable_by(k - scanned, |a, b| b.cmp(a));
            }
            tail[..k - scanned].sort_unstable_by(|a, b| b.cmp(a));
            while out.len() < self.paths && scanned < k {
                let r = ranked[scanned];
                scanned += 1;
                let c = build(r.v, r.turn);
                if admissible(&c) {
                    out.push(c);
                }
            }
        }
        // Then β more drawn at random from the admissible rest, listed in id order so the
        // draws do not depend on how the selection left them.
        let mut rest: Vec<(u32, Choice)> = ranked[scanned..].iter().map(|r| (r.v, r.turn)).collect();
        rest.sort_unstable();
        let mut sel = streams.rng(Purpose::Selection, interval, id);
        let (mut drawn, mut kept) = (0, 0);
        while kept < self.paths && drawn < rest.len() && drawn < 8 * self.paths {
            let j = sel.random_range(drawn..rest.len());
            rest.swap(drawn, j);
            let c = build(rest[drawn].0, rest[drawn].1);
            drawn += 1;
            if admissible(&c) {
                out.push(c);
                kept += 1;
            }
        }
        out.extend(self.primitive_candidates(i, start, admissible));
        // Loitering from the start, both ways: the certified fallback when the start is certified.
        for turn in [Choice::Minus, Choice::Plus] {
            if let Some(l) = Loiter::from_state(kin, start, turn) {
                let (states, controls) = l.fly(kin, start, m.slots);
                if states.len() == m.slots {
                    let mut c = self.cand(i, start, Candidate::new(m, i, start, states, controls), turn);
                    c.is_loiter = true;
                    out.push(c);
                }
            }
        }
        if out.is_empty() {
            // Only when no circle exists (U_i·τ a whole number of turns) and no leaf meets (12):
            // straight and level flight keeps the set non-empty.
            let c = crate::model::dynamics::Control::STRAIGHT;
            let states: Vec<UavState> =
                std::iter::successors(Some(*start), |s| kin.step(s, c)).skip(1).take(m.slots).collect();
            out.push(self.cand(i, start, Candidate::new(m, i, start, states, vec![c; m.slots]), Choice::Plus));
        }
        out.sort_by(|a, b| b.path.objective.total_cmp(&a.path.objective));
        out
    }
}

/// A leaf and turn, ordered by (9), then smaller id, then turn.
#[derive(Clone, Copy, Debug)]
struct Ranked {
    disguise: f64,
    v: u32,
    turn: Choice,
}

impl PartialEq for Ranked {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o).is_eq()
    }
}

impl Eq for Ranked {}

impl PartialOrd for Ranked {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}

impl Ord for Ranked {
    /// Greater is better: larger (9), then smaller id, then Minus before Plus.
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.disguise.total_cmp(&o.disguise).then(o.v.cmp(&self.v)).then(o.turn.cmp(&self.turn))
    }
}

/// Grows a tree like Algorithm 1 but indexes each vertex by the point one step ahead along
/// its heading, so that vertices sharing a position but not a heading all stay extendable.
/// Vertices `slots` deep are leaves; each vertex tracks its (9) sum. A vertex whose segment from
/// its parent comes within `margin_m` of an obstacle of `env` is not added (O2): paths are pruned
/// as they grow.
#[allow(clippy::too_many_arguments)]
pub(super) fn grow(
    kin: &Kinematics,
    root: UavState,
    env: Env<'_>,
    eta: f64,
    samples: usize,
    slots: usize,
    rng: &mut UmbraRng,
    margin_m: f64,
    far: Option<crate::model::disguise::FarField>,
) -> Tree {
    let region = Cylinder::around(&root, kin, slots);
    let mut index = NearestIndex::new();
    let key = |s: &UavState, [c, sn]: [f64; 2]| {
        [s.position_m[0] + kin.step_m * c, s.position_m[1] + kin.step_m * sn, s.position_m[2]]
    };
    let mut tree = Tree::tracking_disguise(root, env.nodes(0), eta, samples + 1).with_far_field(far);
    index.insert(0, key(&root, tree.dir(0)));
    // Equal keys can never both be nearest (ties go to the older vertex). A key is the
    // position and heading, so twins share their parent, climb and turn: a 9-bit mask per
    // vertex finds them.
    let mut indexed: Vec<u16> = vec![0; samples + 1];
    let turns = Turns::of(kin);
    for _ in 0..samples {
        let target = region.sample(rng);
        let Some((v, _)) = index.nearest(&target) else { break };
        let (control, next) = steer_with(kin, tree.state(v), tree.dir(v), &turns, &target, &mut NoOps);
        let depth = tree.depth(v) + 1;
        if !env.segment_clear(&tree.state(v).position_m, &next.position_m, depth, margin_m) {
            continue;
        }
        let id = tree.push(v, control, next, env.nodes(depth));
        let bit = 1u16 << (3 * control.turn as u16 + control.climb as u16);
        if tree.depth(id) < slots as u32 && indexed[v as usize] & bit == 0 {
            indexed[v as usize] |= bit;
            index.insert(id, key(&next, tree.dir(id)));
        }
    }
    tree
}
