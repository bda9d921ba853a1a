//! [`MavlinkVehicles`]: an execution that flies each interval on vehicles behind MAVLink.
//!
//! Per UAV i (MAVLink system id `first_system_id + i`) and per fine step h of the interval
//! (`[execution] fine_step_s`, τ/⌈τ/h⌉), Umbra sends one `SET_POSITION_TARGET_GLOBAL_INT`:
//! the flyable path s(t) of [`umbra::execution::controller::Reference::smoothed`] at the end
//! of the step, with its velocity as feed-forward, stamped with that instant's mission time
//! in `time_boot_ms`. It reads `GLOBAL_POSITION_INT` (position and velocity), `ATTITUDE` (yaw)
//! and `HEARTBEAT` back. The states read at the slot instants are the flown states, from
//! which the mission plans the next interval; every fine instant goes into the track.
//!
//! Two paces:
//!
//! - [`Pace::Lockstep`], for simulators: a target stamped t means "fly until t, then report".
//!   Umbra waits for each vehicle's `GLOBAL_POSITION_INT` stamped at least t before it sends
//!   the next target, so the simulation runs as fast as it can and gives the same result
//!   every time. A vehicle that has not flown yet starts at its first target (stamped 0:
//!   the scenario's start, with velocity V_i along its heading).
//! - [`Pace::Realtime`], for autopilots (PX4 offboard, ArduPilot guided): targets go out on
//!   the wall clock, and the state at a slot instant is the last one reported by then.

use crate::link::{self, Link, Reported, Target, VehicleState};
use std::time::{Duration, Instant};
use umbra::execution::controller::Reference;
use umbra::execution::{Execution, ExecutionError, FineSample, FineTrack};
use umbra::model::dynamics::UavState;
use umbra::model::geodetic::EnuFrame;
use umbra::plan::{IntervalPlan, IntervalProblem};
use umbra::rng::Streams;
use umbra::scenario::{ExecutionKind, Scenario};

/// How Umbra paces the targets it sends.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Pace {
    /// Simulators: each target waits for the state it asks for (faster than real time).
    #[default]
    Lockstep,
    /// Autopilots: targets on the wall clock.
    Realtime,
}

impl Pace {
    /// Parses `lockstep` or `realtime`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "lockstep" => Some(Pace::Lockstep),
            "realtime" => Some(Pace::Realtime),
            _ => None,
        }
    }
}

/// Where the vehicles are and how to talk to them.
#[derive(Clone, Debug, PartialEq)]
pub struct MavlinkConfig {
    /// One connection for the whole team, or one per UAV (`udpin:…` / `udpout:…`).
    pub urls: Vec<String>,
    /// The pace of the targets.
    pub pace: Pace,
    /// How long to wait for a vehicle's heartbeat or state before giving up (wall clock).
    pub timeout: Duration,
    /// UAV i is the vehicle with system id `first_system_id + i` (default 1).
    pub first_system_id: u8,
}

impl Default for MavlinkConfig {
    fn default() -> Self {
        Self { urls: Vec::new(), pace: Pace::Lockstep, timeout: Duration::from_secs(10), first_system_id: 1 }
    }
}

/// Why the vehicles cannot be flown.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum VehicleError {
    /// The scenario or the configuration cannot be flown over MAVLink.
    #[error("{0}")]
    Config(String),
    /// A connection failed or a vehicle stopped answering.
    #[error("{0}")]
    Link(String),
}

/// Vehicles behind MAVLink as an [`Execution`] (kind `mavlink`).
#[derive(Debug)]
pub struct MavlinkVehicles {
    links: Vec<Link>,
    system_ids: Vec<u8>,
    names: Vec<String>,
    speeds_mps: Vec<f64>,
    frame: EnuFrame,
    pace: Pace,
    timeout: Duration,
    slot_s: f64,
    per_slot: usize,
    step_s: f64,
    reported: Vec<Reported>,
    track: Option<FineTrack>,
    wall_start: Option<Instant>,
    /// The fingerprint of the scenario the vehicles were connected for.
    fingerprint: umbra::scenario::Fingerprint,
}

impl MavlinkVehicles {
    /// Connects to the vehicles of `scenario` (which needs an `[origin]`) and waits for a
    /// `HEARTBEAT` from each.
    pub fn connect(scenario: &Scenario, config: &MavlinkConfig) -> Result<Self, VehicleError> {
        let origin = scenario.origin.ok_or_else(|| {
            VehicleError::Config(
                "key `origin`: a scenario flown over MAVLink needs an [origin] table: the vehicles fly in latitude, longitude and altitude".into(),
            )
        })?;
        let n = scenario.uavs.len();
        if config.urls.is_empty() || (config.urls.len() != 1 && config.urls.len() != n) {
            return Err(VehicleError::Config(format!(
                "--mavlink: give one address for the team or one per UAV ({n}), got {}",
                config.urls.len()
            )));
        }
        if usize::from(config.first_system_id) + n > 256 || config.first_system_id == 0 {
            return Err(VehicleError::Config(format!("system ids {}.. do not fit {n} UAVs", config.first_system_id)));
        }
        let read_timeout = if config.urls.len() == 1 { Duration::from_millis(50) } else { Duration::from_millis(1) };
        let links = config.urls.iter().map(|u| Link::open(u, read_timeout)).collect::<Result<Vec<_>, _>>()?;
        let slot_s = scenario.mission.slot_s;
        let per_slot = scenario.execution.samples_per_slot(slot_s);
        let mut v = Self {
            links,
            system_ids: (0..n).map(|i| config.first_system_id + i as u8).collect(),
            names: scenario.uavs.iter().map(|u| u.name.clone()).collect(),
            speeds_mps: scenario.uavs.iter().map(|u| u.speed_mps).collect(),
            frame: EnuFrame::new(origin),
            pace: config.pace,
            timeout: config.timeout,
            slot_s,
            per_slot,
            step_s: slot_s / per_slot as f64,
            reported: vec![Reported::default(); n],
            track: None,
            wall_start: None,
            fingerprint: scenario.fingerprint(),
        };
        v.wait_for_heartbeats()?;
        Ok(v)
    }

    /// The link of UAV i.
    fn link(&self, i: usize) -> &Link {
        &self.links[if self.links.len() == 1 { 0 } else { i }]
    }

    fn send_heartbeats(&self) -> Result<(), VehicleError> {
        for l in &self.links {
            l.send(&link::gcs_heartbeat())?;
        }
        Ok(())
    }

    /// Takes in a message that arrived on link `k` from system `sys`: a team-wide link carries
    /// every UAV, a per-UAV link only its own.
    fn take(&mut self, k: usize, sys: u8, msg: &mavlink::dialects::common::MavMessage) {
        if let Some(i) = self.system_ids.iter().position(|&s| s == sys)
            && (self.links.len() == 1 || i == k)
        {
            self.reported[i].update(msg);
        }
    }

    /// Takes in every message waiting (each link at most until its read timeout).
    fn drain(&mut self) {
        for k in 0..self.links.len() {
            while let Some((sys, msg)) = self.links[k].recv() {
                self.take(k, sys, &msg);
                if self.links.len() > 1 {
                    break;
                }
            }
        }
    }

    /// Receives until `done` holds or the timeout passes; `what` describes what is awaited.
    fn wait_until(&mut self, what: &str, done: impl Fn(&Self) -> Option<usize>) -> Result<(), VehicleError> {
        let deadline = Instant::now() + self.timeout;
        loop {
            let Some(missing) = done(self) else { return Ok(()) };
            if Instant::now() > deadline {
                return Err(VehicleError::Link(format!(
                    "no {what} from `{}` (MAVLink system {}, {}) within {:.1} s",
                    self.names[missing],
                    self.system_ids[missing],
                    self.link(missing).url(),
                    self.timeout.as_secs_f64()
                )));
            }
            for k in 0..self.links.len() {
                if let Some((sys, msg)) = self.links[k].recv() {
                    self.take(k, sys, &msg);
                }
            }
        }
    }

    fn wait_for_heartbeats(&mut self) -> Result<(), VehicleError> {
        let deadline = Instant::now() + self.timeout;
        loop {
            // A vehicle that listens (udpout) learns where Umbra is from its heartbeat.
            self.send_heartbeats()?;
            let step = Instant::now() + Duration::from_millis(500);
            let r = {
                let saved = self.timeout;
                self.timeout = step.saturating_duration_since(Instant::now());
                let r = self.wait_until("HEARTBEAT", |v| v.reported.iter().position(|r| r.heartbeat.is_none()));
                self.timeout = saved;
                r
            };
            match r {
                Ok(()) => return Ok(()),
                Err(e) if Instant::now() > deadline => return Err(e),
                Err(_) => {}
            }
        }
    }

    /// Sends UAV i's target.
    fn send_target(&self, i: usize, t: &Target) -> Result<(), VehicleError> {
        self.link(i).send(&link::position_target(self.system_ids[i], t))
    }

    /// Every UAV's state at mission time `t_s`: in lockstep the first report stamped at or after
    /// it, in real time the last report by then.
    fn states_at(&mut self, t_s: f64) -> Result<Vec<VehicleState>, VehicleError> {
        let t_ms = link::mission_ms(t_s);
        match self.pace {
            Pace::Lockstep => {
                let frame = self.frame;
                self.wait_until(&format!("GLOBAL_POSITION_INT for t = {t_s} s"), |v| {
                    v.reported.iter().position(|r| r.state(&frame).is_none_or(|s| s.time_ms < t_ms))
                })?;
            }
            Pace::Realtime => {
                let start = *self.wall_start.get_or_insert_with(Instant::now);
                let due = start + Duration::from_secs_f64(t_s);
                while Instant::now() < due {
                    self.drain();
                }
                let frame = self.frame;
                self.wait_until("GLOBAL_POSITION_INT", |v| v.reported.iter().position(|r| r.state(&frame).is_none()))?;
            }
        }
        Ok(self.reported.iter().map(|r| r.state(&self.frame).expect("checked above")).collect())
    }

    fn target(&self, t_s: f64, p: [f64; 3], heading_rad: f64, speed_mps: f64, climb_mps: f64) -> Target {
        Target::on_path(&self.frame, t_s, &p, heading_rad, speed_mps, climb_mps)
    }

    fn fly_interval(
        &mut self,
        problem: &IntervalProblem<'_>,
        plan: &IntervalPlan,
    ) -> Result<Vec<Vec<UavState>>, VehicleError> {
        let n = self.per_slot;
        let slots = problem.scenario().mission.slots;
        let t0 = problem.interval() as f64 * slots as f64 * self.slot_s;
        if self.track.is_none() {
            // The first target, at the interval's start: a simulator starts its aircraft there.
            for (i, s) in problem.start().iter().enumerate() {
                let t = self.target(t0, s.position_m, s.heading_rad, self.speeds_mps[i], 0.0);
                self.send_target(i, &t)?;
            }
            let states = self.states_at(t0)?;
            self.track = Some(FineTrack {
                step_s: self.step_s,
                per_slot: n,
                samples: states
                    .iter()
                    .zip(problem.start())
                    .map(|(s, start)| {
                        vec![FineSample {
                            position_m: s.position_m,
                            heading_rad: s.heading_rad,
                            speed_mps: s.speed_mps,
                            reference_m: start.position_m,
                        }]
                    })
                    .collect(),
            });
        }
        let references: Vec<Reference<'_>> = problem
            .start()
            .iter()
            .zip(&plan.states)
            .zip(&self.speeds_mps)
            .map(|((s, planned), &v)| Reference::new(*s, planned, self.slot_s, v))
            .collect();
        let mut flown = vec![Vec::with_capacity(slots); problem.start().len()];
        for j in 0..slots * n {
            let tl = (j + 1) as f64 * self.step_s;
            for (i, r) in references.iter().enumerate() {
                let p = r.smoothed(tl);
                let t = self.target(t0 + tl, p.position_m, p.heading_rad, p.speed_mps, p.climb_rate_mps);
                self.send_target(i, &t)?;
            }
            if (j + 1) % n == 0 {
                self.send_heartbeats()?;
            }
            let states = self.states_at(t0 + tl)?;
            let (slot, sub) = (j / n, j % n);
            let (l, s) = if sub + 1 == n { (slot + 1, 0.0) } else { (slot, (sub + 1) as f64 / n as f64) };
            let track = self.track.as_mut().expect("started above");
            for (i, st) in states.iter().enumerate() {
                track.samples[i].push(FineSample {
                    position_m: st.position_m,
                    heading_rad: st.heading_rad,
                    speed_mps: st.speed_mps,
                    reference_m: references[i].at(l, s),
                });
                if sub + 1 == n {
                    flown[i].push(UavState { position_m: st.position_m, heading_rad: st.heading_rad });
                }
            }
        }
        Ok(flown)
    }
}

impl Execution for MavlinkVehicles {
    fn kind(&self) -> ExecutionKind {
        ExecutionKind::Mavlink
    }

    fn fly(
        &mut self,
        problem: &IntervalProblem<'_>,
        plan: &IntervalPlan,
        _: &Streams,
    ) -> Result<Vec<Vec<UavState>>, ExecutionError> {
        if problem.fingerprint() != self.fingerprint {
            return Err(ExecutionError::ScenarioMismatch {
                execution: ExecutionKind::Mavlink,
                scenario: problem.scenario().name.clone(),
                expected: self.fingerprint,
                found: problem.fingerprint(),
            });
        }
        ExecutionError::check_plan(problem, plan)?;
        self.fly_interval(problem, plan).map_err(|e| ExecutionError::Vehicle(e.to_string()))
    }

    fn take_track(&mut self) -> Option<FineTrack> {
        self.track.take()
    }
}
