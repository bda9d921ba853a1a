//! Deterministic scenario variants for sweeps over the team size N and the node count M.
//!
//! - **UAVs** ([`roster`]): the first five are the UAVs of the paper's Case 6 (uav1–uav3 are
//!   the paper's, uav4–uav5 Umbra's); from the sixth on they are placed on a golden-angle
//!   spiral around the origin, ≥ 60 m from every earlier UAV, with speeds 20/25/30 m/s and D_i 300/350/400 m
//!   in turn. All have U = 1 rad/s and W = 10 m/s.
//! - **Nodes** ([`ring`]): M nodes evenly spaced on a circle of radius `radius_m` around
//!   the origin, the first at (−radius, 0). With radius 500 m and M = 1 or 2 this is the
//!   paper's Case 1/3 layout; [`case_nodes`] extends Cases 4–6's three nodes instead.
//!
//! The generator uses no randomness: the same arguments give the same scenario.

use crate::model::distance;
use crate::model::dynamics::{UavState, wrap_angle};
use crate::scenario::{Node, Scenario, ScenarioError, Uav};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// The first `n` UAVs of the roster, named `uav1`…`uavN`.
pub fn roster(n: usize) -> Vec<Uav> {
    let paper: [([f64; 3], f64, f64, f64); 5] = [
        ([-500.0, -300.0, 400.0], 0.0, 30.0, 400.0),
        ([500.0, 300.0, 400.0], PI, 25.0, 350.0),
        ([0.0, 250.0, 400.0], FRAC_PI_2, 20.0, 300.0),
        ([-300.0, 500.0, 450.0], -FRAC_PI_2, 25.0, 350.0),
        ([300.0, -250.0, 350.0], FRAC_PI_2, 20.0, 300.0),
    ];
    let mut uavs: Vec<Uav> = Vec::with_capacity(n);
    for i in 0..n {
        let (position_m, heading_rad, speed_mps, mean_distance_min_m) = if i < paper.len() {
            paper[i]
        } else {
            // Golden-angle spiral, radius growing with √k; a start closer than 60 m to an
            // earlier UAV moves further along the spiral until it is clear.
            let mut k = (i - paper.len()) as f64;
            let pos = loop {
                let angle = k * PI * (3.0 - 5f64.sqrt());
                let radius = 150.0 + 120.0 * (k + 1.0).sqrt();
                let p = [radius * angle.cos(), radius * angle.sin(), 300.0 + 50.0 * ((i % 5) as f64)];
                if uavs.iter().all(|u| distance(&u.start.position_m, &p) >= 60.0) {
                    break p;
                }
                k += 0.37;
            };
            let heading = wrap_angle(pos[1].atan2(pos[0]) + FRAC_PI_2);
            (pos, heading, [20.0, 25.0, 30.0][i % 3], [300.0, 350.0, 400.0][i % 3])
        };
        uavs.push(Uav {
            name: format!("uav{}", i + 1),
            start: UavState { position_m, heading_rad },
            speed_mps,
            turn_rate_rps: 1.0,
            climb_rate_mps: 10.0,
            mean_distance_min_m,
        });
    }
    uavs
}

/// `m` nodes evenly spaced on a circle of `radius_m` around the origin, on the ground,
/// the first at angle π.
pub fn ring(m: usize, radius_m: f64) -> Vec<Node> {
    (0..m)
        .map(|j| {
            let a = PI + TAU * j as f64 / m as f64;
            Node { name: format!("node{}", j + 1), position_m: [radius_m * a.cos(), radius_m * a.sin(), 0.0] }
        })
        .collect()
}

/// `m` nodes extending the paper's layout: the first three are Cases 4–6's (−500, 0),
/// (500, 0), (0, 650); then (0, −650), (−500, 650), (500, −650); from the seventh on, a
/// golden-angle ring of radius 1000 m.
pub fn case_nodes(m: usize) -> Vec<Node> {
    const FIRST: [[f64; 2]; 6] =
        [[-500.0, 0.0], [500.0, 0.0], [0.0, 650.0], [0.0, -650.0], [-500.0, 650.0], [500.0, -650.0]];
    (0..m)
        .map(|j| {
            let [x, y] = FIRST.get(j).copied().unwrap_or_else(|| {
                let a = j as f64 * PI * (3.0 - 5f64.sqrt());
                [1000.0 * a.cos(), 1000.0 * a.sin()]
            });
            Node { name: format!("node{}", j + 1), position_m: [x, y, 0.0] }
        })
        .collect()
}

/// `base` with, if given, its UAVs replaced by the first `n` of the roster and its nodes
/// replaced; named `<base>-n<N>-m<M>`. Validated.
pub fn variant(base: &Scenario, n: Option<usize>, nodes: Option<Vec<Node>>) -> Result<Scenario, ScenarioError> {
    let mut s = base.clone();
    if let Some(n) = n {
        s.uavs = roster(n);
    }
    if let Some(nodes) = nodes {
        s.nodes = nodes;
    }
    s.name = format!("{}-n{}-m{}", base.name, s.uavs.len(), s.nodes.len());
    s.validate()?;
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roster_starts_with_case6_and_stays_valid_for_large_teams() {
        let case6 = Scenario::from_toml_str(crate::scenarios::CASE6).unwrap();
        assert_eq!(roster(5), case6.uavs);
        let s = variant(&case6, Some(40), Some(ring(20, 900.0))).expect("valid");
        assert_eq!((s.uavs.len(), s.nodes.len()), (40, 20));
        assert_eq!(s.name, "case6-n40-m20");
        let n = ring(4, 500.0);
        assert!((n[0].position_m[0] + 500.0).abs() < 1e-12 && n[0].position_m[1].abs() < 1e-9);
        assert!((n[1].position_m[1] + 500.0).abs() < 1e-9, "counter-clockwise from π: next at 3π/2");
        assert_eq!(case_nodes(3), case6.nodes);
        let many = variant(&case6, None, Some(case_nodes(12))).expect("valid");
        assert_eq!(many.uavs, case6.uavs);
    }
}
