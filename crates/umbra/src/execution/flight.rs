//! The `flight` execution: the continuous model (1), integrated exactly at a fine step, with
//! the tracking controller and the disturbances.

use super::controller::{self, Gains, Limits, Reference};
use super::disturbance::Disturbances;
use super::{Execution, ExecutionError, FineSample, FineTrack};
use crate::model::dynamics::UavState;
use crate::model::fingerprint::Fingerprint;
use crate::plan::{IntervalPlan, IntervalProblem};
use crate::rng::{Purpose, Streams};
use crate::scenario::{ExecutionKind, Scenario};

/// Flies each plan with model (1): per fine step h, the controller reads the measured
/// position (true + noise) and the true heading, commands (v, u, w) within the bounds of (1),
/// and the state advances by [`controller::step`] under the wind felt over that step.
///
/// Randomness: UAV i in interval k draws from the stream (`Execution`, k, i), a fixed
/// number of normals per fine step ([`super::disturbance::DRAWS_PER_STEP`]), so the same seed
/// gives the same track whatever the thread count and whichever disturbances are enabled.
/// The gust state carries over from one interval to the next.
#[derive(Clone, Debug)]
pub struct Flight {
    gains: Gains,
    limits: Vec<Limits>,
    disturbances: Disturbances,
    slot_s: f64,
    per_slot: usize,
    step_s: f64,
    gusts: Vec<[f64; 2]>,
    track: Option<FineTrack>,
    /// Each UAV's true state at the end of the last interval flown.
    last: Vec<UavState>,
    /// The fingerprint of the scenario it was built for.
    fingerprint: Fingerprint,
}

impl Flight {
    /// The flight execution of a (valid) scenario's `[execution]` table, with [`Gains::DEFAULT`].
    /// It flies problems of that scenario only ([`ExecutionError::ScenarioMismatch`] otherwise).
    pub fn new(scenario: &Scenario) -> Self {
        Self::with_gains(scenario, Gains::DEFAULT)
    }

    /// The same with other controller gains.
    pub fn with_gains(scenario: &Scenario, gains: Gains) -> Self {
        let x = &scenario.execution;
        let slot_s = scenario.mission.slot_s;
        let per_slot = x.samples_per_slot(slot_s);
        let step_s = slot_s / per_slot as f64;
        Self {
            gains,
            limits: scenario
                .uavs
                .iter()
                .map(|u| Limits {
                    speed_mps: u.speed_mps,
                    turn_rate_rps: u.turn_rate_rps,
                    climb_rate_mps: u.climb_rate_mps,
                    z_min_m: scenario.airspace.z_min_m,
                    z_max_m: scenario.airspace.z_max_m,
                })
                .collect(),
            disturbances: Disturbances::new(x.wind_vector_mps(), x.gust_mps, x.gust_tau_s, x.noise_m, step_s),
            slot_s,
            per_slot,
            step_s,
            gusts: Vec::new(),
            track: None,
            last: Vec::new(),
            fingerprint: scenario.fingerprint(),
        }
    }

    /// h, the fine step actually used, s.
    pub fn step_s(&self) -> f64 {
        self.step_s
    }
}

impl Execution for Flight {
    fn kind(&self) -> ExecutionKind {
        ExecutionKind::Flight
    }

    fn fly(
        &mut self,
        problem: &IntervalProblem<'_>,
        plan: &IntervalPlan,
        streams: &Streams,
    ) -> Result<Vec<Vec<UavState>>, ExecutionError> {
        if problem.fingerprint() != self.fingerprint {
            return Err(ExecutionError::ScenarioMismatch {
                execution: ExecutionKind::Flight,
                scenario: problem.scenario().name.clone(),
                expected: self.fingerprint,
                found: problem.fingerprint(),
            });
        }
        ExecutionError::check_plan(problem, plan)?;
        let n = self.per_slot;
        let k = problem.interval();
        let first = self.track.is_none();
        if first {
            // A new mission (or the first since the track was taken): fresh gusts.
            self.gusts.clear();
            self.last.clear();
        }
        let track = self.track.get_or_insert_with(|| FineTrack {
            step_s: self.step_s,
            per_slot: n,
            samples: problem
                .start()
                .iter()
                .zip(&self.limits)
                .map(|(s, lim)| {
                    vec![FineSample {
                        position_m: s.position_m,
                        heading_rad: s.heading_rad,
                        speed_mps: lim.speed_mps,
                        reference_m: s.position_m,
                    }]
                })
                .collect(),
        });
        // The true states: where the previous interval's flight ended, which is the problem's
        // start unless the mission plans from the plans' end states (`execution.replan_from`).
        let trues: Vec<UavState> = if first || self.last.len() != problem.start().len() {
            problem.start().to_vec()
        } else {
            std::mem::take(&mut self.last)
        };
        let mut out = Vec::with_capacity(problem.start().len());
        for (i, (start, planned)) in problem.start().iter().zip(&plan.states).enumerate() {
            let lim = &self.limits[i];
            let mut rng = streams.rng(Purpose::Execution, k, i);
            if first {
                self.gusts.push(self.disturbances.initial_gust(&mut rng));
            }
            let reference = Reference::new(*start, planned, self.slot_s, lim.speed_mps);
            let slots = planned.len();
            let mut state = trues[i];
            let mut flown = Vec::with_capacity(slots);
            let samples = &mut track.samples[i];
            samples.reserve(slots * n);
            for j in 0..slots * n {
                let (slot, sub) = (j / n, j % n);
                let t = j as f64 * self.step_s;
                let (noise, xi) = self.disturbances.draw(&mut rng);
                let p = state.position_m;
                let measured = [p[0] + noise[0], p[1] + noise[1], p[2] + noise[2]];
                let cmd = controller::command(
                    &self.gains,
                    lim,
                    &reference,
                    t,
                    self.step_s,
                    &measured,
                    state.heading_rad,
                    self.disturbances.mean_wind_mps,
                );
                let wind = self.disturbances.wind(self.gusts[i]);
                state = controller::step(&state, &cmd, wind, lim, self.step_s);
                self.gusts[i] = self.disturbances.next_gust(self.gusts[i], xi);
                let (l, s) = if sub + 1 == n { (slot + 1, 0.0) } else { (slot, (sub + 1) as f64 / n as f64) };
                samples.push(FineSample {
                    position_m: state.position_m,
                    heading_rad: state.heading_rad,
                    speed_mps: cmd.speed_mps,
                    reference_m: reference.at(l, s),
                });
                if sub + 1 == n {
                    flown.push(state);
                }
            }
            out.push(flown);
        }
        self.last = out.iter().filter_map(|row| row.last().copied()).collect();
        Ok(out)
    }

    fn take_track(&mut self) -> Option<FineTrack> {
        self.track.take()
    }
}
