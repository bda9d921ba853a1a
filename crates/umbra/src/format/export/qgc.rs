//! QGroundControl `.plan` files: one per UAV, in the Plan file format QGroundControl
//! documents (`fileType` "Plan", `version` 1, `mission.version` 2).
//!
//! The mission's items are `SimpleItem`s:
//!
//! 1. `MAV_CMD_DO_CHANGE_SPEED` (178) to the UAV's speed V_i (airspeed), so the autopilot flies
//!    the legs at the speed the plan assumes (`cruiseSpeed` only informs QGroundControl's
//!    estimates);
//! 2. one `MAV_CMD_NAV_WAYPOINT` (16) per slot instant, steps 0..=K·L of trajectory.csv, in
//!    `MAV_FRAME_GLOBAL` (0: altitude above mean sea level; `AltitudeMode` 2, absolute).
//!
//! **Turns and climbs.** (13) flies each slot as a straight leg of V_i·τ and turns at the slot
//! instant. A waypoint's acceptance radius (param 2) is V_i·τ/2: the autopilot switches to the
//! next leg half a slot before each waypoint, where the flyable path of docs/flight.md begins
//! the arc that replaces (13)'s corner (at most U_i·τ of turn over τ seconds). Pass radius
//! (param 3) is 0 and yaw (param 4) is left to the autopilot (`null`). A climb is the next
//! waypoint's altitude: the autopilot climbs along the leg, at most W_i·τ per leg.
//!
//! `plannedHomePosition` is the ground point (z = 0) below the start; `geoFence` and
//! `rallyPoints` are present and empty. An `umbra` member names the altitude datum.

use super::GeoRun;
use crate::model::geodetic::ALTITUDE_DATUM;
use serde_json::{Value, json};

/// `MAV_CMD_NAV_WAYPOINT`.
pub const MAV_CMD_NAV_WAYPOINT: u16 = 16;
/// `MAV_CMD_DO_CHANGE_SPEED`.
pub const MAV_CMD_DO_CHANGE_SPEED: u16 = 178;
/// `MAV_FRAME_GLOBAL`: latitude, longitude, altitude above mean sea level.
pub const MAV_FRAME_GLOBAL: u8 = 0;
/// `MAV_FRAME_MISSION`: a command that has no position.
pub const MAV_FRAME_MISSION: u8 = 2;
/// QGroundControl's `AltitudeMode` for `MAV_FRAME_GLOBAL` (absolute, AMSL).
pub const QGC_ALTITUDE_MODE_ABSOLUTE: u8 = 2;

/// The acceptance radius of UAV i's waypoints, m: V_i·τ/2.
pub fn acceptance_radius_m(run: &GeoRun<'_>, i: usize) -> f64 {
    0.5 * run.scenario.uavs[i].speed_mps * run.scenario.mission.slot_s
}

/// The `.plan` JSON of UAV `i` (keys sorted, as QGroundControl writes them).
pub fn plan_json(run: &GeoRun<'_>, i: usize) -> String {
    let s = run.scenario;
    let uav = &s.uavs[i];
    let accept = acceptance_radius_m(run, i);
    let mut items = vec![json!({
        "autoContinue": true,
        "command": MAV_CMD_DO_CHANGE_SPEED,
        "doJumpId": 1,
        "frame": MAV_FRAME_MISSION,
        "params": [0, uav.speed_mps, -1, 0, 0, 0, 0],
        "type": "SimpleItem",
    })];
    for (step, g) in run.states[i].iter().enumerate() {
        items.push(json!({
            "AMSLAltAboveTerrain": Value::Null,
            "Altitude": g.altitude_m,
            "AltitudeMode": QGC_ALTITUDE_MODE_ABSOLUTE,
            "autoContinue": true,
            "command": MAV_CMD_NAV_WAYPOINT,
            "doJumpId": step + 2,
            "frame": MAV_FRAME_GLOBAL,
            "params": [0, accept, 0, Value::Null, g.latitude_deg, g.longitude_deg, g.altitude_m],
            "type": "SimpleItem",
        }));
    }
    let start = run.trajectory.states[i][0].position_m;
    let home = run.frame.to_geodetic(&[start[0], start[1], 0.0]);
    let plan = json!({
        "fileType": "Plan",
        "version": 1,
        "groundStation": "Umbra",
        "mission": {
            "version": 2,
            "firmwareType": 0,
            "vehicleType": 1,
            "cruiseSpeed": uav.speed_mps,
            "hoverSpeed": uav.speed_mps,
            "globalPlanAltitudeMode": QGC_ALTITUDE_MODE_ABSOLUTE,
            "plannedHomePosition": [home.latitude_deg, home.longitude_deg, home.altitude_m],
            "items": items,
        },
        "geoFence": { "version": 2, "circles": [], "polygons": [] },
        "rallyPoints": { "version": 2, "points": [] },
        "umbra": {
            "scenario": s.name,
            "uav": uav.name,
            "altitude_datum": ALTITUDE_DATUM,
            "slot_s": s.mission.slot_s,
            "acceptance_radius_m": accept,
        },
    });
    serde_json::to_string_pretty(&plan).unwrap_or_default() + "\n"
}
