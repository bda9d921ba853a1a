//! MAVLink "QGC WPL 110" text missions, one per UAV: the plain-text mission format that
//! QGroundControl, MAVProxy, Mission Planner and pymavlink read.
//!
//! One tab-separated line per item: `seq current frame command p1 p2 p3 p4 lat lon alt
//! autocontinue`. Line 0 is the home position (the ground point below the start, as in the
//! `.plan`), then `MAV_CMD_DO_CHANGE_SPEED` to V_i, then one `MAV_CMD_NAV_WAYPOINT` per step
//! 0..=K·L with the acceptance radius V_i·τ/2 ([`super::qgc`] explains it). Positions are in
//! frame 0, `MAV_FRAME_GLOBAL`, whose altitude is above mean sea level: the frame names the
//! datum (the format has no comments that every reader accepts). Yaw (p4) is 0, which
//! fixed-wing autopilots ignore. Numbers are written in full (shortest round-trip) precision.

use super::qgc::{MAV_CMD_DO_CHANGE_SPEED, MAV_CMD_NAV_WAYPOINT, MAV_FRAME_GLOBAL, MAV_FRAME_MISSION};
use super::{GeoRun, num};
use std::fmt::Write as _;

/// The first line of the file.
pub const HEADER: &str = "QGC WPL 110";

/// The "QGC WPL 110" text of UAV `i`.
pub fn wpl_text(run: &GeoRun<'_>, i: usize) -> String {
    let uav = &run.scenario.uavs[i];
    let accept = super::qgc::acceptance_radius_m(run, i);
    let start = run.trajectory.states[i][0].position_m;
    let home = run.frame.to_geodetic(&[start[0], start[1], 0.0]);
    let mut out = format!("{HEADER}\n");
    let mut line = |seq: usize, current: u8, frame: u8, command: u16, p: [f64; 7]| {
        let _ = write!(out, "{seq}\t{current}\t{frame}\t{command}");
        for x in p {
            let _ = write!(out, "\t{}", num(x));
        }
        out.push_str("\t1\n");
    };
    line(
        0,
        1,
        MAV_FRAME_GLOBAL,
        MAV_CMD_NAV_WAYPOINT,
        [0.0, 0.0, 0.0, 0.0, home.latitude_deg, home.longitude_deg, home.altitude_m],
    );
    line(1, 0, MAV_FRAME_MISSION, MAV_CMD_DO_CHANGE_SPEED, [0.0, uav.speed_mps, -1.0, 0.0, 0.0, 0.0, 0.0]);
    for (step, g) in run.states[i].iter().enumerate() {
        line(
            step + 2,
            0,
            MAV_FRAME_GLOBAL,
            MAV_CMD_NAV_WAYPOINT,
            [0.0, accept, 0.0, 0.0, g.latitude_deg, g.longitude_deg, g.altitude_m],
        );
    }
    out
}
