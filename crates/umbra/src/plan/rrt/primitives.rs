//! Candidates from a fixed family of paths (`planner.primitives`).
//!
//! A tree of a few dozen samples rarely holds a path that flies straight for long, yet the
//! distance term of (9) grows fastest along a straight line towards or away from the nodes, at
//! a steady climb. Each UAV therefore also gets, beside its tree's paths, the best paths of the
//! family "turn one way for the first a slots (0 ≤ a ≤ L), then fly straight, at one climb
//! choice throughout, level from the slot where the altitude band would stop it". The family
//! has at most 3·(2L + 1) paths, each with both turns of its terminal circle; the best
//! `primitives` that meet (12), whose circle meets (12), and that can meet (10) with the other
//! UAVs' bounds join the candidates. They are a function of the start alone: nothing is drawn,
//! so every agent that regrows a UAV's candidates gets the same ones.

use super::{Cand, CombinationSearch, Rrt};
use crate::model::dynamics::{Choice, Control, Kinematics, UavState};
use crate::plan::candidates::Candidate;

/// The family's paths from `start` (states and controls of slots 1..=L), in a fixed order;
/// paths that the band ends early are left out.
pub(super) fn turn_then_straight(
    kin: &Kinematics,
    start: &UavState,
    slots: usize,
) -> Vec<(Vec<UavState>, Vec<Control>)> {
    let mut out = Vec::new();
    for turn in [Choice::Minus, Choice::Plus] {
        // a = 0 is straight flight, the same both ways.
        let first = if turn == Choice::Minus { 0 } else { 1 };
        for turning in first..=slots {
            for climb in Choice::ALL {
                let (mut states, mut controls) = (Vec::with_capacity(slots), Vec::with_capacity(slots));
                let mut s = *start;
                for l in 0..slots {
                    let turn = if l < turning { turn } else { Choice::Zero };
                    let mut c = Control { turn, climb };
                    let next = kin.step(&s, c).or_else(|| {
                        c.climb = Choice::Zero;
                        kin.step(&s, c)
                    });
                    let Some(next) = next else { break };
                    s = next;
                    states.push(s);
                    controls.push(c);
                }
                // Where the band levels a climb from the first slot, two choices give one path.
                if states.len() == slots && !out.iter().any(|(_, c): &(_, Vec<Control>)| *c == controls) {
                    out.push((states, controls));
                }
            }
        }
    }
    out
}

impl Rrt {
    /// UAV `i`'s best `self.primitives` paths of the family, with their circles, among those that
    /// meet (12) on the path and the circle and pass `admissible`; in decreasing (9), ties in
    /// the family's order.
    pub(super) fn primitive_candidates(
        &self,
        i: usize,
        start: &UavState,
        admissible: impl Fn(&Cand) -> bool,
    ) -> Vec<Cand> {
        if self.primitives == 0 {
            return Vec::new();
        }
        let m = &self.model;
        let mut out: Vec<Cand> = Vec::new();
        for (states, controls) in turn_then_straight(&m.kinematics[i], start, m.slots) {
            let path = Candidate::new(m, i, start, states, controls);
            for turn in [Choice::Minus, Choice::Plus] {
                let c = self.cand(i, start, path.clone(), turn);
                // The search's own test, with the circle, as for the trees' leaves.
                if CombinationSearch::usable(&c, true) && admissible(&c) {
                    out.push(c);
                }
            }
        }
        // Stable: equal (9) keeps the family's order.
        out.sort_by(|a, b| b.path.objective.total_cmp(&a.path.objective));
        out.truncate(self.primitives);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Model;
    use crate::scenario::Scenario;
    use crate::scenarios;

    #[test]
    fn the_family_turns_then_flies_straight_at_one_climb() {
        // Case 5's uav1 (30 m per slot, 10 m per climb, 1 rad per turn) at 400 m in a band of
        // 200–600 m: 15 climbs of 10 m stay inside, so every path is flown in full.
        let s = Scenario::from_toml_str(scenarios::CASE5).unwrap();
        let kin = Model::planning(&s).kinematics[0];
        let start = UavState { position_m: [100.0, -50.0, 400.0], heading_rad: 0.3 };
        let paths = turn_then_straight(&kin, &start, 15);
        assert_eq!(paths.len(), 3 * (2 * 15 + 1));
        for (states, controls) in &paths {
            assert_eq!((states.len(), controls.len()), (15, 15));
            let turning = controls.iter().take_while(|c| c.turn != Choice::Zero).count();
            assert!(controls[turning..].iter().all(|c| c.turn == Choice::Zero));
            assert!(controls.iter().all(|c| c.turn == controls[0].turn || c.turn == Choice::Zero));
            assert!(controls.iter().all(|c| c.climb == controls[0].climb));
            // Straight after the turns: each slot moves 30 m along the last heading.
            let h = states[turning.max(1) - 1].heading_rad;
            for l in turning.max(1)..15 {
                let (a, b) = (states[l - 1].position_m, states[l].position_m);
                assert!((b[0] - a[0] - 30.0 * h.cos()).abs() < 1e-9 && (b[1] - a[1] - 30.0 * h.sin()).abs() < 1e-9);
            }
        }
        // Straight and level, by hand: 15 slots of 30 m at heading 0.3 rad.
        let level = paths.iter().find(|(_, c)| c.iter().all(|c| *c == Control::STRAIGHT)).unwrap();
        let end = level.0[14].position_m;
        assert!((end[0] - (100.0 + 450.0 * 0.3f64.cos())).abs() < 1e-9);
        assert!((end[1] - (-50.0 + 450.0 * 0.3f64.sin())).abs() < 1e-9);
        assert_eq!(end[2], 400.0);
    }

    #[test]
    fn at_the_band_a_climb_levels_off_and_equal_paths_are_kept_once() {
        let s = Scenario::from_toml_str(scenarios::CASE5).unwrap();
        let kin = Model::planning(&s).kinematics[0];
        // 5 m under the ceiling: no climb of 10 m fits, so climbing is level flight from the
        // first slot and only the level and descending paths remain.
        let top = UavState { position_m: [0.0, 0.0, 595.0], heading_rad: 0.0 };
        let paths = turn_then_straight(&kin, &top, 15);
        assert_eq!(paths.len(), 2 * (2 * 15 + 1));
        assert!(paths.iter().all(|(_, c)| c.iter().all(|c| c.climb != Choice::Plus)));
        // 35 m under it: three climbs, then level.
        let near = UavState { position_m: [0.0, 0.0, 565.0], heading_rad: 0.0 };
        let paths = turn_then_straight(&kin, &near, 15);
        assert_eq!(paths.len(), 3 * (2 * 15 + 1));
        let climbing = paths.iter().find(|(_, c)| c[0].climb == Choice::Plus && c[0].turn == Choice::Zero).unwrap();
        let z: Vec<f64> = climbing.0.iter().map(|s| s.position_m[2]).collect();
        assert_eq!(&z[..4], &[575.0, 585.0, 595.0, 595.0]);
        assert!(z.iter().all(|z| *z <= 600.0));
    }

    #[test]
    fn fixed_paths_raise_case_3s_d_and_keep_every_constraint() {
        // Whole missions of Case 3, seeds 1 and 2, with and without the family; the evaluator
        // recomputes (10)–(12) along the flown trajectory.
        let base = Scenario::from_toml_str(scenarios::CASE3).unwrap();
        let d = |primitives: usize| super::super::tests::mission_d(&base, |s| s.planner.rrt.primitives = primitives);
        let (without, with) = (d(0), d(10));
        assert!(with > without * 1.03, "D {without} from trees alone, {with} with the family");
    }
}
