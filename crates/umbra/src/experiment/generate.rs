//! Deterministic scenario variants for sweeps over the team size N and the node count M.
//!
//! - **UAVs** ([`roster`], [`extend_team`]): the first five are the UAVs of the paper's Case 6
//!   (uav1–uav3 are the paper's, uav4–uav5 Umbra's); from the sixth on they are placed on a
//!   golden-angle spiral around the origin, with speeds 20/25/30 m/s and D_i 300/350/400 m in
//!   turn. Every generated UAV starts ≥ 60 m from every UAV before it (moving further along the
//!   spiral until it does). All have U = 1 rad/s and W = 10 m/s.
//! - **Nodes** ([`case_nodes`], [`extend_nodes`]): Cases 4–6's three nodes, then more; or
//!   ([`ring`]) M nodes evenly spaced on a circle.
//! - **Variants** ([`variant`]) keep a base scenario's own UAVs and nodes first and extend only
//!   beyond them (or keep the first N or M), so a sweep over team size on a user's scenario
//!   flies that user's team.
//!
//! The generator uses no randomness: the same arguments give the same scenario.

use crate::model::distance;
use crate::model::dynamics::{UavState, wrap_angle};
use crate::scenario::{Node, Scenario, ScenarioError, Uav, limits};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// The first `n` UAVs of the roster, named `uav1`…`uavN`.
pub fn roster(n: usize) -> Vec<Uav> {
    extend_team(&[], n)
}

/// Minimum start distance between a generated UAV and every UAV before it, m.
const GENERATED_SPACING_M: f64 = 60.0;

/// `existing`, extended to `n` UAVs with the roster's entries `existing.len()..n` (or cut to
/// its first `n`). A generated UAV that would start closer than 60 m to any UAV before it
/// moves along the spiral until it is clear; one whose name is taken gets a suffix.
pub fn extend_team(existing: &[Uav], n: usize) -> Vec<Uav> {
    let paper: [([f64; 3], f64, f64, f64); 5] = [
        ([-500.0, -300.0, 400.0], 0.0, 30.0, 400.0),
        ([500.0, 300.0, 400.0], PI, 25.0, 350.0),
        ([0.0, 250.0, 400.0], FRAC_PI_2, 20.0, 300.0),
        ([-300.0, 500.0, 450.0], -FRAC_PI_2, 25.0, 350.0),
        ([300.0, -250.0, 350.0], FRAC_PI_2, 20.0, 300.0),
    ];
    let mut uavs: Vec<Uav> = existing.iter().take(n).cloned().collect();
    let clear =
        |uavs: &[Uav], p: &[f64; 3]| uavs.iter().all(|u| distance(&u.start.position_m, p) >= GENERATED_SPACING_M);
    for i in uavs.len()..n {
        let spiral = |k: f64| {
            let angle = k * PI * (3.0 - 5f64.sqrt());
            let radius = 150.0 + 120.0 * (k + 1.0).sqrt();
            [radius * angle.cos(), radius * angle.sin(), 300.0 + 50.0 * ((i % 5) as f64)]
        };
        let (position_m, heading_rad, speed_mps, mean_distance_min_m) = match paper.get(i) {
            Some(&p) if clear(&uavs, &p.0) => p,
            _ => {
                // Golden-angle spiral, radius growing with √k; a start too close to an earlier
                // UAV moves further along the spiral until it is clear.
                let mut k = i.saturating_sub(paper.len()) as f64;
                let pos = loop {
                    let p = spiral(k);
                    if clear(&uavs, &p) {
                        break p;
                    }
                    k += 0.37;
                };
                let heading = wrap_angle(pos[1].atan2(pos[0]) + FRAC_PI_2);
                (pos, heading, [20.0, 25.0, 30.0][i % 3], [300.0, 350.0, 400.0][i % 3])
            }
        };
        let name = unique_name(format!("uav{}", i + 1), uavs.iter().map(|u| u.name.as_str()));
        uavs.push(Uav {
            name,
            start: UavState { position_m, heading_rad },
            speed_mps,
            turn_rate_rps: 1.0,
            climb_rate_mps: 10.0,
            mean_distance_min_m,
        });
    }
    uavs
}

/// `name`, or `name-2`, `name-3`, … if it is among `taken`.
fn unique_name<'a>(name: String, taken: impl Iterator<Item = &'a str> + Clone) -> String {
    let free = |c: &str| !taken.clone().any(|t| t == c);
    if free(&name) {
        return name;
    }
    (2..).map(|k| format!("{name}-{k}")).find(|c| free(c)).unwrap_or(name)
}

/// `m` nodes evenly spaced on a circle of `radius_m` around the origin, on the ground,
/// the first at angle π.
pub fn ring(m: usize, radius_m: f64) -> Vec<Node> {
    (0..m)
        .map(|j| {
            let a = PI + TAU * j as f64 / m as f64;
            Node {
                name: format!("node{}", j + 1),
                position_m: [radius_m * a.cos(), radius_m * a.sin(), 0.0],
                track: None,
            }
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
            Node { name: format!("node{}", j + 1), position_m: [x, y, 0.0], track: None }
        })
        .collect()
}

/// `existing`, extended to `m` nodes with [`case_nodes`]'s entries `existing.len()..m` (or
/// cut to its first `m`); a generated node whose name is taken gets a suffix.
pub fn extend_nodes(existing: &[Node], m: usize) -> Vec<Node> {
    let mut nodes: Vec<Node> = existing.iter().take(m).cloned().collect();
    let layout = case_nodes(m);
    for node in layout.into_iter().skip(nodes.len()) {
        let name = unique_name(node.name, nodes.iter().map(|n| n.name.as_str()));
        nodes.push(Node { name, ..node });
    }
    nodes
}

/// A warning for a team beyond the sizes Umbra is measured at ([`limits::MEASURED_UAVS`] UAVs,
/// [`limits::MEASURED_NODES`] nodes), or `None`. The formation search of `umbra check` and of
/// `rrt`'s ingress judges each UAV at some 9000 grid points against every node and its close
/// neighbours, so it grows about as N·M·(9000 + N) per sweep; a plan grows faster than N.
pub fn size_warning(s: &Scenario) -> Option<String> {
    let (n, m) = (s.uavs.len(), s.nodes.len());
    (n > limits::MEASURED_UAVS || m > limits::MEASURED_NODES).then(|| {
        format!(
            "{n} UAVs and {m} nodes is beyond the sizes Umbra is measured at ({} UAVs, {} nodes): `umbra check` and each planned interval grow faster than N·M, so time one interval first (`umbra run FILE --set mission.intervals=1`)",
            limits::MEASURED_UAVS,
            limits::MEASURED_NODES
        )
    })
}

/// `base` with `n` UAVs and `m` nodes where given: its own UAVs and nodes first, extended by
/// [`extend_team`] and [`extend_nodes`] (or cut). Named `<base>-n<N>-m<M>`. Validated.
pub fn variant(base: &Scenario, n: Option<usize>, m: Option<usize>) -> Result<Scenario, ScenarioError> {
    let mut s = base.clone();
    if let Some(n) = n {
        s.uavs = extend_team(&base.uavs, n);
    }
    if let Some(m) = m {
        s.nodes = extend_nodes(&base.nodes, m);
        // UAVs and nodes share one namespace.
        for k in 0..s.nodes.len() {
            if s.uavs.iter().any(|u| u.name == s.nodes[k].name) {
                let taken: Vec<String> =
                    s.uavs.iter().map(|u| u.name.clone()).chain(s.nodes.iter().map(|n| n.name.clone())).collect();
                s.nodes[k].name = unique_name(s.nodes[k].name.clone(), taken.iter().map(String::as_str));
            }
        }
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
        let s = variant(&case6, Some(40), Some(20)).expect("valid");
        assert_eq!((s.uavs.len(), s.nodes.len()), (40, 20));
        assert_eq!(s.name, "case6-n40-m20");
        let n = ring(4, 500.0);
        assert!((n[0].position_m[0] + 500.0).abs() < 1e-12 && n[0].position_m[1].abs() < 1e-9);
        assert!((n[1].position_m[1] + 500.0).abs() < 1e-9, "counter-clockwise from π: next at 3π/2");
        assert_eq!(case_nodes(3), case6.nodes);
        let many = variant(&case6, None, Some(12)).expect("valid");
        assert_eq!(many.uavs, case6.uavs);
    }

    #[test]
    fn generate_keeps_the_base_team() {
        // A user's team of two, far from the roster's places: kept first, then extended.
        let mut base = Scenario::from_toml_str(crate::scenarios::CASE1).unwrap();
        base.uavs[0].name = "scout".into();
        base.uavs[0].start.position_m = [-500.0, -300.0, 400.0]; // where the roster's uav1 would be
        base.uavs[0].speed_mps = 22.0;
        let s = variant(&base, Some(4), Some(3)).unwrap();
        assert_eq!(s.uavs[0], base.uavs[0]);
        assert_eq!(s.nodes[0], base.nodes[0]);
        assert_eq!(s.uavs.iter().map(|u| u.name.as_str()).collect::<Vec<_>>(), ["scout", "uav2", "uav3", "uav4"]);
        for i in 1..4 {
            for h in 0..i {
                assert!(distance(&s.uavs[i].start.position_m, &s.uavs[h].start.position_m) >= 60.0);
            }
        }
        // Case 1's node is at the origin; the extension adds Cases 4–6's second and third.
        assert_eq!(s.nodes[1].position_m, [500.0, 0.0, 0.0]);
        assert_eq!(s.nodes[2].position_m, [0.0, 650.0, 0.0]);
        // Fewer than the base: its first ones.
        let c6 = Scenario::from_toml_str(crate::scenarios::CASE6).unwrap();
        let two = variant(&c6, Some(2), Some(1)).unwrap();
        assert_eq!(two.uavs[..], c6.uavs[..2]);
        assert_eq!(two.nodes[..], c6.nodes[..1]);
    }
}
