//! What agents that plan for the whole team must agree on, as values: the snapshot of the
//! team's states at an interval boundary, its hash, and the hash of a joint plan.
//!
//! Agents exchange their boundary states exactly (the f64 bits), so that every agent with a
//! complete snapshot plans from identical inputs and computes a byte-identical joint plan;
//! [`Snapshot::hash`] and [`plan_hash`] let them (and the logs) check it. The network side is
//! the `umbra-team` crate (docs/team.md).

use crate::model::dynamics::{Choice, Control, UavState};
use crate::model::loiter::Loiter;
use crate::plan::IntervalPlan;
use crate::plan::rrt::TeamMemory;
use crate::scenario::Scenario;

/// One UAV's entry in a snapshot: its state at the boundary, exactly, and the circle it
/// loiters if it does not fly the next plan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundaryState {
    /// The state at the boundary (slot instant k·L).
    pub state: UavState,
    /// The turn of its fallback loiter.
    pub turn: Choice,
    /// Whether its last plan ended certified.
    pub certified: bool,
}

/// The team's boundary states for interval `interval`, in team order.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// k, the interval these states start.
    pub interval: usize,
    /// One entry per UAV.
    pub uavs: Vec<BoundaryState>,
}

/// 64-bit FNV-1a of `bytes`.
pub(crate) fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

fn choice_byte(c: Choice) -> u8 {
    match c {
        Choice::Minus => 0,
        Choice::Zero => 1,
        Choice::Plus => 2,
    }
}

fn state_bytes(out: &mut Vec<u8>, s: &UavState) {
    for x in s.position_m.iter().chain(std::iter::once(&s.heading_rad)) {
        out.extend_from_slice(&x.to_bits().to_le_bytes());
    }
}

impl Snapshot {
    /// The snapshot of interval 0: the scenario's start, with the fallback `memory` every UAV
    /// derives from it ([`crate::plan::Rrt::initial_memory`]).
    pub fn initial(scenario: &Scenario, memory: &TeamMemory) -> Self {
        let uavs = scenario
            .start_states()
            .into_iter()
            .zip(&memory.turns)
            .map(|(state, &turn)| BoundaryState { state, turn, certified: memory.certified })
            .collect();
        Self { interval: 0, uavs }
    }

    /// The start states of the interval.
    pub fn starts(&self) -> Vec<UavState> {
        self.uavs.iter().map(|u| u.state).collect()
    }

    /// The planner memory it carries: every UAV's turn, certified if every UAV's is.
    pub fn memory(&self) -> TeamMemory {
        TeamMemory {
            turns: self.uavs.iter().map(|u| u.turn).collect(),
            certified: self.uavs.iter().all(|u| u.certified),
        }
    }

    /// A hash of the interval, every state's bits, turn and flag, in team order.
    pub fn hash(&self) -> u64 {
        let mut b = Vec::with_capacity(8 + self.uavs.len() * 34);
        b.extend_from_slice(&(self.interval as u64).to_le_bytes());
        for u in &self.uavs {
            state_bytes(&mut b, &u.state);
            b.push(choice_byte(u.turn));
            b.push(u8::from(u.certified));
        }
        fnv1a64(&b)
    }
}

/// A hash of a joint plan: every UAV's controls and states, bit for bit, and its status word.
pub fn plan_hash(plan: &IntervalPlan) -> u64 {
    let mut b = Vec::new();
    for (controls, states) in plan.controls.iter().zip(&plan.states) {
        b.extend_from_slice(&(controls.len() as u64).to_le_bytes());
        for (c, s) in controls.iter().zip(states) {
            b.push(choice_byte(c.turn));
            b.push(choice_byte(c.climb));
            state_bytes(&mut b, s);
        }
    }
    b.extend_from_slice(plan.status.word().as_bytes());
    fnv1a64(&b)
}

/// Why [`fallback_path`] refused its inputs.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum FallbackError {
    /// A UAV index past the team's last.
    #[error("UAV index {uav} is not one of the {uavs} UAVs of `{scenario}`")]
    UavIndex {
        /// The index asked for.
        uav: usize,
        /// UAVs in the scenario.
        uavs: usize,
        /// The scenario's name.
        scenario: String,
    },
    /// A start state with a coordinate or heading that is NaN or infinite.
    #[error("`{name}` (uav[{uav}]) has a non-finite start state")]
    NonFiniteStart {
        /// The UAV's index.
        uav: usize,
        /// Its name.
        name: String,
    },
}

/// UAV `uav`'s fallback for one interval from `start`: loitering turning `turn` for L slots
/// under (13) (straight and level where U_i·τ makes no circle). An error for a UAV index the
/// scenario does not have, or a non-finite start.
pub fn fallback_path(
    scenario: &Scenario,
    uav: usize,
    start: &UavState,
    turn: Choice,
) -> Result<(Vec<UavState>, Vec<Control>), FallbackError> {
    let Some(u) = scenario.uavs.get(uav) else {
        return Err(FallbackError::UavIndex { uav, uavs: scenario.uavs.len(), scenario: scenario.name.clone() });
    };
    if !(start.position_m.iter().all(|x| x.is_finite()) && start.heading_rad.is_finite()) {
        return Err(FallbackError::NonFiniteStart { uav, name: u.name.clone() });
    }
    let kin = u.kinematics(scenario.mission.slot_s, scenario.airspace);
    let slots = scenario.mission.slots;
    Ok(match Loiter::from_state(&kin, start, turn) {
        Some(l) => l.fly(&kin, start, slots),
        None => {
            let c = Control::STRAIGHT;
            let states: Vec<UavState> =
                std::iter::successors(Some(*start), |s| kin.step(s, c)).skip(1).take(slots).collect();
            let n = states.len();
            (states, vec![c; n])
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_its_published_test_vectors() {
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn a_snapshot_hash_sees_the_last_bit_of_a_state() {
        let s = Scenario::from_toml_str(crate::scenarios::CASE5).unwrap();
        let m = TeamMemory { turns: vec![Choice::Minus; 3], certified: true };
        let a = Snapshot::initial(&s, &m);
        let mut b = a.clone();
        b.uavs[2].state.position_m[0] = f64::from_bits(b.uavs[2].state.position_m[0].to_bits() ^ 1);
        assert_ne!(a.hash(), b.hash());
        let mut c = a.clone();
        c.uavs[0].turn = Choice::Plus;
        assert_ne!(a.hash(), c.hash());
        assert_eq!(a.hash(), a.clone().hash());
        assert_eq!(a.memory(), m);
    }
}
