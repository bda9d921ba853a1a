//! [`OwnVehicle`]: an agent's own vehicle behind MAVLink, paced by the wall clock.
//!
//! An agent with a vehicle (`umbra team --vehicles …`) plans from its plans' end states
//! (`execution.replan_from = "plan"`), so planning never waits for the vehicle. The vehicle
//! only flies: every fine step h the agent sends the flyable path s(t) of
//! [`Reference::smoothed`] one step ahead (a `SET_POSITION_TARGET_GLOBAL_INT` stamped with the
//! mission time it is for, as [`crate::MavlinkVehicles`] sends them), and takes each
//! `GLOBAL_POSITION_INT` the vehicle reports (with `ATTITUDE`) as the sample of the fine instant
//! its time stamp names. The references of consecutive intervals join: each starts at the
//! previous plan's end state.

use crate::link::{self, Link, Reported, Target, VehicleState};
use crate::vehicle::VehicleError;
use std::time::{Duration, Instant};
use umbra::execution::FineSample;
use umbra::execution::controller::Reference;
use umbra::model::dynamics::UavState;
use umbra::model::geodetic::EnuFrame;
use umbra::scenario::Scenario;

/// The vehicle's system id: one vehicle per agent, so always the first.
pub const SYSTEM_ID: u8 = 1;

/// One interval's reference: its start (the previous plan's end) and its planned states.
#[derive(Clone, Debug)]
struct Leg {
    first_instant: usize,
    start: UavState,
    path: Vec<UavState>,
}

/// An agent's vehicle.
#[derive(Debug)]
pub struct OwnVehicle {
    link: Link,
    frame: EnuFrame,
    reported: Reported,
    speed_mps: f64,
    slot_s: f64,
    per_slot: usize,
    step_s: f64,
    legs: Vec<Leg>,
    /// The next fine instant to send a target for.
    next_target: usize,
    /// Fine samples by instant, as they arrive (index 0: the start).
    samples: Vec<Option<FineSample>>,
    /// The last position report taken (its time stamp, ms), so each is taken once.
    last_report_ms: Option<u32>,
}

impl OwnVehicle {
    /// Connects to the vehicle of UAV `uav` of `scenario` (which needs an `[origin]`) at `url`
    /// and waits up to `timeout` for its `HEARTBEAT`.
    pub fn connect(scenario: &Scenario, uav: usize, url: &str, timeout: Duration) -> Result<Self, VehicleError> {
        let origin = scenario.origin.ok_or_else(|| {
            VehicleError::Config("key `origin`: a vehicle behind MAVLink needs the scenario's [origin] table".into())
        })?;
        let slot_s = scenario.mission.slot_s;
        let per_slot = scenario.execution.samples_per_slot(slot_s);
        let instants = scenario.mission.intervals * scenario.mission.slots * per_slot + 1;
        let mut v = Self {
            link: Link::open(url, Duration::from_millis(1))?,
            frame: EnuFrame::new(origin),
            reported: Reported::default(),
            speed_mps: scenario.uavs[uav].speed_mps,
            slot_s,
            per_slot,
            step_s: slot_s / per_slot as f64,
            legs: Vec::new(),
            next_target: 0,
            samples: vec![None; instants],
            last_report_ms: None,
        };
        let deadline = Instant::now() + timeout;
        while v.reported.heartbeat.is_none() {
            if Instant::now() > deadline {
                return Err(VehicleError::Link(format!(
                    "no HEARTBEAT from the vehicle at {url} (MAVLink system {SYSTEM_ID}) within {:.1} s",
                    timeout.as_secs_f64()
                )));
            }
            v.link.send(&link::gcs_heartbeat())?;
            let until = Instant::now() + Duration::from_millis(200);
            while Instant::now() < until && v.reported.heartbeat.is_none() {
                v.receive();
            }
        }
        Ok(v)
    }

    /// h, the fine step, s.
    pub fn step_s(&self) -> f64 {
        self.step_s
    }

    /// Fine instants per slot.
    pub fn per_slot(&self) -> usize {
        self.per_slot
    }

    /// The path the vehicle is to fly in interval `k`, from `start` (the previous plan's end,
    /// or the scenario's start).
    pub fn fly(&mut self, k: usize, start: UavState, path: Vec<UavState>) {
        let first_instant = k * path.len() * self.per_slot;
        self.legs.retain(|l| l.first_instant < first_instant);
        self.legs.push(Leg { first_instant, start, path });
        self.legs.sort_by_key(|l| l.first_instant);
    }

    /// The leg that holds fine instant `j` (the first instant of a leg belongs to the one
    /// before, whose end it is; instant 0 to the first).
    fn leg(&self, j: usize) -> Option<&Leg> {
        self.legs.iter().rev().find(|l| l.first_instant < j || (j == 0 && l.first_instant == 0))
    }

    /// The flyable path at fine instant `j`, with its velocity: `None` past the last leg given.
    fn target(&self, j: usize) -> Option<Target> {
        let leg = self.leg(j)?;
        let local = j - leg.first_instant;
        if local > leg.path.len() * self.per_slot {
            return None;
        }
        let r = Reference::new(leg.start, &leg.path, self.slot_s, self.speed_mps);
        let t = local as f64 * self.step_s;
        let p = r.smoothed(t);
        Some(Target::on_path(
            &self.frame,
            j as f64 * self.step_s,
            &p.position_m,
            p.heading_rad,
            p.speed_mps,
            p.climb_rate_mps,
        ))
    }

    /// (13)'s planned position at fine instant `j`, the reference of the tracking error.
    fn planned(&self, j: usize) -> Option<[f64; 3]> {
        let leg = self.leg(j)?;
        let local = j - leg.first_instant;
        let (l, r) = (local / self.per_slot, local % self.per_slot);
        Some(Reference::new(leg.start, &leg.path, self.slot_s, self.speed_mps).at(l, r as f64 / self.per_slot as f64))
    }

    /// Sends the targets due by mission time `now_s` (one fine step ahead), and takes in what
    /// the vehicle reported. Returns the fine instants sampled for the first time.
    pub fn tick(&mut self, now_s: f64) -> Result<Vec<usize>, VehicleError> {
        while (self.next_target as f64) * self.step_s <= now_s + self.step_s + 1e-9 {
            let Some(t) = self.target(self.next_target) else { break };
            self.link.send(&link::position_target(SYSTEM_ID, &t))?;
            self.next_target += 1;
        }
        Ok(self.receive())
    }

    /// Sends a ground-station heartbeat.
    pub fn heartbeat(&self) -> Result<(), VehicleError> {
        self.link.send(&link::gcs_heartbeat())
    }

    fn receive(&mut self) -> Vec<usize> {
        let mut new = Vec::new();
        while let Some((sys, msg)) = self.link.recv() {
            if sys != SYSTEM_ID {
                continue;
            }
            self.reported.update(&msg);
            let Some(st) = self.reported.state(&self.frame) else { continue };
            if self.last_report_ms == Some(st.time_ms) {
                continue;
            }
            self.last_report_ms = Some(st.time_ms);
            if let Some(j) = self.instant_of(&st)
                && self.samples[j].is_none()
                && let Some(reference_m) = self.planned(j)
            {
                self.samples[j] = Some(FineSample {
                    position_m: st.position_m,
                    heading_rad: st.heading_rad,
                    speed_mps: st.speed_mps,
                    reference_m,
                });
                new.push(j);
            }
        }
        new
    }

    /// The fine instant a report's time stamp names (within a quarter step), if any.
    fn instant_of(&self, st: &VehicleState) -> Option<usize> {
        let x = f64::from(st.time_ms) / 1e3 / self.step_s;
        let j = x.round();
        ((x - j).abs() < 0.25 && j >= 0.0 && (j as usize) < self.samples.len()).then_some(j as usize)
    }

    /// The sample of fine instant `j`, if it arrived.
    pub fn sample(&self, j: usize) -> Option<&FineSample> {
        self.samples.get(j)?.as_ref()
    }

    /// The latest sample at or before instant `j`.
    pub fn latest(&self, j: usize) -> Option<&FineSample> {
        self.samples[..=j.min(self.samples.len().saturating_sub(1))].iter().rev().find_map(Option::as_ref)
    }
}
