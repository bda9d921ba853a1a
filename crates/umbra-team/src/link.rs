//! MAVLink connections and the messages of the vehicle interface.
//!
//! Umbra speaks as a ground station: system id [`GCS_SYSTEM_ID`], component
//! `MAV_COMP_ID_MISSIONPLANNER`, MAVLink 2, the common dialect. Connections are UDP:
//! `udpin:ADDR:PORT` listens and answers whoever sent last (as PX4 SITL's offboard port
//! expects), `udpout:ADDR:PORT` sends to a vehicle that listens.

use crate::vehicle::VehicleError;
use mavlink::dialects::common::{
    ATTITUDE_DATA, GLOBAL_POSITION_INT_DATA, HEARTBEAT_DATA, MavAutopilot, MavFrame, MavMessage, MavModeFlag, MavState,
    MavType, PositionTargetTypemask, SET_POSITION_TARGET_GLOBAL_INT_DATA,
};
use mavlink::{Connectable, MavConnection, MavHeader, UdpConfig, UdpMode};
use std::time::Duration;
use umbra::model::geodetic::{EnuFrame, Geodetic, heading_from_yaw, yaw_from_heading};

/// Umbra's MAVLink system id (the conventional ground-station id).
pub const GCS_SYSTEM_ID: u8 = 255;
/// Umbra's component id (`MAV_COMP_ID_MISSIONPLANNER`).
pub const GCS_COMPONENT_ID: u8 = 190;
/// The autopilot's component id that position targets are addressed to.
pub const AUTOPILOT_COMPONENT_ID: u8 = 1;

/// One MAVLink connection.
pub struct Link {
    url: String,
    conn: Box<dyn MavConnection<MavMessage> + Send + Sync>,
}

impl std::fmt::Debug for Link {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Link").field("url", &self.url).finish()
    }
}

impl Link {
    /// Opens `udpin:ADDR:PORT` or `udpout:ADDR:PORT`; a receive waits at most `read_timeout`.
    pub fn open(url: &str, read_timeout: Duration) -> Result<Self, VehicleError> {
        let (mode, addr) = match url.split_once(':') {
            Some(("udpin", a)) => (UdpMode::Udpin, a),
            Some(("udpout", a)) => (UdpMode::Udpout, a),
            _ => {
                return Err(VehicleError::Config(format!(
                    "`{url}`: expected udpin:ADDRESS:PORT or udpout:ADDRESS:PORT"
                )));
            }
        };
        let mut conn = UdpConfig::new(addr.to_string(), mode)
            .read_timeout(read_timeout)
            .connect::<MavMessage>()
            .map_err(|e| VehicleError::Config(format!("`{url}`: {e}")))?;
        conn.set_protocol_version(mavlink::MavlinkVersion::V2);
        conn.set_allow_recv_any_version(true);
        Ok(Self { url: url.to_string(), conn: Box::new(conn) })
    }

    /// The address it was opened with.
    pub fn url(&self) -> &str {
        &self.url
    }

    /// Sends a message as Umbra's ground station.
    pub fn send(&self, msg: &MavMessage) -> Result<(), VehicleError> {
        let header = MavHeader { system_id: GCS_SYSTEM_ID.into(), component_id: GCS_COMPONENT_ID, sequence: 0 };
        self.conn
            .send(&header, msg)
            .map(|_| ())
            .map_err(|e| VehicleError::Link(format!("{}: cannot send: {e}", self.url)))
    }

    /// The next message and its sender's system id, or `None` when none arrived within the
    /// read timeout (or a datagram was not MAVLink).
    pub fn recv(&self) -> Option<(u8, MavMessage)> {
        let (h, m) = self.conn.recv().ok()?;
        Some((u8::try_from(h.system_id).ok()?, m))
    }
}

/// Umbra's HEARTBEAT: a ground station (`MAV_TYPE_GCS`, `MAV_AUTOPILOT_INVALID`).
pub fn gcs_heartbeat() -> MavMessage {
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: 0,
        mavtype: MavType::MAV_TYPE_GCS,
        autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
        base_mode: MavModeFlag::empty(),
        system_status: MavState::MAV_STATE_ACTIVE,
        mavlink_version: 3,
    })
}

/// A position target of the interface: where to be at `time_ms` of mission time, and the
/// path's velocity there (feed-forward).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target {
    /// Mission time the target is for, ms (sent as `time_boot_ms`).
    pub time_ms: u32,
    /// The position, geodetic (altitude above mean sea level).
    pub position: Geodetic,
    /// The path's velocity [east, north, up], m/s.
    pub velocity_enu_mps: [f64; 3],
    /// The path's heading θ (anticlockwise from east), rad.
    pub heading_rad: f64,
}

impl Target {
    /// The target at mission time `t_s` for a path point `p` (local frame) moving along
    /// `heading_rad` at `speed_mps` horizontally and `climb_mps` vertically.
    pub fn on_path(frame: &EnuFrame, t_s: f64, p: &[f64; 3], heading_rad: f64, speed_mps: f64, climb_mps: f64) -> Self {
        let (s, c) = heading_rad.sin_cos();
        Target {
            time_ms: mission_ms(t_s),
            position: frame.to_geodetic(p),
            velocity_enu_mps: [speed_mps * c, speed_mps * s, climb_mps],
            heading_rad,
        }
    }
}

/// Mission time in ms, as sent in `time_boot_ms`.
pub fn mission_ms(t_s: f64) -> u32 {
    (t_s * 1000.0).round().clamp(0.0, f64::from(u32::MAX)) as u32
}

/// `SET_POSITION_TARGET_GLOBAL_INT` in `MAV_FRAME_GLOBAL` (altitude above mean sea level) with
/// position and velocity used, acceleration, yaw and yaw rate ignored (`type_mask` 0x0DC0).
pub fn position_target(system_id: u8, t: &Target) -> MavMessage {
    let v = EnuFrame::ned(&t.velocity_enu_mps);
    let ignore = PositionTargetTypemask::POSITION_TARGET_TYPEMASK_AX_IGNORE
        | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_AY_IGNORE
        | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_AZ_IGNORE
        | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_YAW_IGNORE
        | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE;
    MavMessage::SET_POSITION_TARGET_GLOBAL_INT(SET_POSITION_TARGET_GLOBAL_INT_DATA {
        time_boot_ms: t.time_ms,
        lat_int: degrees_e7(t.position.latitude_deg),
        lon_int: degrees_e7(t.position.longitude_deg),
        alt: t.position.altitude_m as f32,
        vx: v[0] as f32,
        vy: v[1] as f32,
        vz: v[2] as f32,
        afx: 0.0,
        afy: 0.0,
        afz: 0.0,
        yaw: yaw_from_heading(t.heading_rad) as f32,
        yaw_rate: 0.0,
        type_mask: ignore,
        target_system: system_id,
        target_component: AUTOPILOT_COMPONENT_ID,
        coordinate_frame: MavFrame::MAV_FRAME_GLOBAL,
    })
}

/// Degrees as MAVLink's 1e-7° integers (rounded).
pub fn degrees_e7(deg: f64) -> i32 {
    (deg * 1e7).round() as i32
}

/// What a vehicle last reported.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Reported {
    /// The last `GLOBAL_POSITION_INT`.
    pub position: Option<GLOBAL_POSITION_INT_DATA>,
    /// The last `ATTITUDE`.
    pub attitude: Option<ATTITUDE_DATA>,
    /// The last `HEARTBEAT`.
    pub heartbeat: Option<HEARTBEAT_DATA>,
}

/// A vehicle's state in Umbra's frame, from what it reported.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleState {
    /// The vehicle's time of the position, ms (`GLOBAL_POSITION_INT.time_boot_ms`).
    pub time_ms: u32,
    /// Position [x east, y north, z up], m.
    pub position_m: [f64; 3],
    /// Heading θ (anticlockwise from east), rad: from `ATTITUDE.yaw` when reported, else from
    /// `GLOBAL_POSITION_INT.hdg`.
    pub heading_rad: f64,
    /// Horizontal ground speed, m/s (`GLOBAL_POSITION_INT.vx`, `vy`).
    pub speed_mps: f64,
}

impl Reported {
    /// Takes in a message the vehicle sent.
    pub fn update(&mut self, msg: &MavMessage) {
        match msg {
            MavMessage::GLOBAL_POSITION_INT(p) => self.position = Some(p.clone()),
            MavMessage::ATTITUDE(a) => self.attitude = Some(a.clone()),
            MavMessage::HEARTBEAT(h) => self.heartbeat = Some(h.clone()),
            _ => {}
        }
    }

    /// The state in `frame`, if a position has been reported.
    pub fn state(&self, frame: &EnuFrame) -> Option<VehicleState> {
        let p = self.position.as_ref()?;
        let g = Geodetic {
            latitude_deg: f64::from(p.lat) * 1e-7,
            longitude_deg: f64::from(p.lon) * 1e-7,
            altitude_m: f64::from(p.alt) * 1e-3,
        };
        let yaw = match &self.attitude {
            Some(a) => f64::from(a.yaw),
            None => f64::from(p.hdg) * 0.01_f64.to_radians(),
        };
        let (vn, ve) = (f64::from(p.vx) * 0.01, f64::from(p.vy) * 0.01);
        Some(VehicleState {
            time_ms: p.time_boot_ms,
            position_m: frame.to_local(&g),
            heading_rad: heading_from_yaw(yaw),
            speed_mps: vn.hypot(ve),
        })
    }
}
