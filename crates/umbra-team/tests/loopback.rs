//! The vehicle interface against a stand-in vehicle on loopback UDP (a thread speaking
//! MAVLink with the `mavlink` crate): the handshake, the lockstep targets, the state read
//! back and the timeouts. No simulator: the stand-in reports exactly the position it is sent.

use mavlink::dialects::common::{
    ATTITUDE_DATA, GLOBAL_POSITION_INT_DATA, HEARTBEAT_DATA, MavAutopilot, MavFrame, MavMessage, MavModeFlag, MavState,
    MavType, SET_POSITION_TARGET_GLOBAL_INT_DATA,
};
use mavlink::{Connectable, MavConnection, MavHeader, UdpConfig, UdpMode};
use std::net::UdpSocket;
use std::sync::{Arc, Mutex};
use std::time::Duration;
use umbra::execution::ExecutionError;
use umbra::mission::{self, MissionError};
use umbra::{Scenario, plan};
use umbra_team::{MavlinkConfig, MavlinkVehicles};

const GEO_CASE5: &str = include_str!("../../../scenarios/geo/case5.toml");

/// A stand-in vehicle for systems 1..=n: answers a ground station's heartbeat, and (when
/// `answer_targets`) each target with a GLOBAL_POSITION_INT and ATTITUDE at exactly that
/// target. Returns the address to reach it and the targets it received.
fn stand_in(n: u8, answer_targets: bool) -> (String, Arc<Mutex<Vec<SET_POSITION_TARGET_GLOBAL_INT_DATA>>>) {
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let port = socket.local_addr().unwrap().port();
    let conn = UdpConfig::from_socket(socket, UdpMode::Udpin)
        .unwrap()
        .read_timeout(Duration::from_secs(5))
        .connect::<MavMessage>()
        .unwrap();
    let got = Arc::new(Mutex::new(Vec::new()));
    let seen = got.clone();
    std::thread::spawn(move || {
        // Ends when nothing arrives for 5 s (the test is over).
        while let Ok((_, msg)) = conn.recv() {
            match msg {
                MavMessage::HEARTBEAT(h) if h.mavtype == MavType::MAV_TYPE_GCS => {
                    for sys in 1..=n {
                        let hb = MavMessage::HEARTBEAT(HEARTBEAT_DATA {
                            custom_mode: 0,
                            mavtype: MavType::MAV_TYPE_FIXED_WING,
                            autopilot: MavAutopilot::MAV_AUTOPILOT_GENERIC,
                            base_mode: MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED,
                            system_status: MavState::MAV_STATE_ACTIVE,
                            mavlink_version: 3,
                        });
                        let _ = conn.send(&MavHeader { system_id: sys.into(), component_id: 1, sequence: 0 }, &hb);
                    }
                }
                MavMessage::SET_POSITION_TARGET_GLOBAL_INT(t) => {
                    seen.lock().unwrap().push(t.clone());
                    if !answer_targets {
                        continue;
                    }
                    let h = MavHeader { system_id: t.target_system.into(), component_id: 1, sequence: 0 };
                    let p = MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
                        time_boot_ms: t.time_boot_ms,
                        lat: t.lat_int,
                        lon: t.lon_int,
                        alt: (f64::from(t.alt) * 1000.0).round() as i32,
                        relative_alt: 0,
                        vx: (t.vx * 100.0).round() as i16,
                        vy: (t.vy * 100.0).round() as i16,
                        vz: (t.vz * 100.0).round() as i16,
                        hdg: 0,
                    });
                    let a = MavMessage::ATTITUDE(ATTITUDE_DATA {
                        time_boot_ms: t.time_boot_ms,
                        roll: 0.0,
                        pitch: 0.0,
                        yaw: t.yaw,
                        rollspeed: 0.0,
                        pitchspeed: 0.0,
                        yawspeed: 0.0,
                    });
                    let _ = conn.send(&h, &p);
                    let _ = conn.send(&h, &a);
                }
                _ => {}
            }
        }
    });
    (format!("udpout:127.0.0.1:{port}"), got)
}

fn scenario(intervals: usize) -> Scenario {
    let mut s = Scenario::from_toml_str(GEO_CASE5).unwrap();
    s.mission.intervals = intervals;
    s.planner.tree.samples = 500;
    s.execution.kind = umbra::scenario::ExecutionKind::Mavlink;
    s.execution.fine_step_s = 0.25;
    s
}

/// Each UAV gets a first target at its start (t = 0, velocity V_i along its heading), then one
/// every fine step stamped with mission time; the flown states are the positions read back;
/// with a vehicle that is always exactly at its target they lie on the flyable path, within
/// the corner offset (V·τ/2)·tan(U·τ/4) of (13)'s plan (3.83 m for V = 30 m/s, U·τ = 1 rad).
#[test]
fn lockstep_targets_and_states_read_back() {
    let s = scenario(2);
    let (url, got) = stand_in(3, true);
    let config = MavlinkConfig { urls: vec![url], timeout: Duration::from_secs(5), ..Default::default() };
    let mut vehicles = MavlinkVehicles::connect(&s, &config).unwrap();
    let mut planner = plan::build(&s).unwrap();
    let record = mission::fly_with(&s, planner.as_mut(), &mut vehicles, &mut ()).unwrap();
    assert_eq!(record.execution, umbra::scenario::ExecutionKind::Mavlink);

    let targets = got.lock().unwrap().clone();
    let n = 2 * 15 * 4; // K·L·⌈τ/h⌉
    assert_eq!(targets.len(), 3 * (n + 1));
    for (i, u) in s.uavs.iter().enumerate() {
        let mine: Vec<_> = targets.iter().filter(|t| t.target_system == i as u8 + 1).collect();
        assert_eq!(mine.len(), n + 1);
        assert!(mine.iter().all(|t| t.coordinate_frame == MavFrame::MAV_FRAME_GLOBAL && t.target_component == 1));
        let stamps: Vec<u32> = mine.iter().map(|t| t.time_boot_ms).collect();
        assert_eq!(stamps, (0..=n as u32).map(|k| k * 250).collect::<Vec<_>>());
        // The first target: the start, with V_i along the heading (NED: vx north, vy east).
        let (sn, cs) = u.start.heading_rad.sin_cos();
        let first = mine[0];
        assert!(
            (f64::from(first.vx) - u.speed_mps * sn).abs() < 1e-4
                && (f64::from(first.vy) - u.speed_mps * cs).abs() < 1e-4
        );
        assert!(first.vz == 0.0);
        // Every target's velocity is the flyable path's: at most V_i, and climbs of at most W_i.
        for t in &mine {
            assert!(f64::from(t.vx).hypot(f64::from(t.vy)) <= u.speed_mps * (1.0 + 1e-6), "{t:?}");
            assert!(f64::from(t.vz).abs() <= u.climb_rate_mps * (1.0 + 1e-6));
        }
    }
    // The flown states: within the corner offset of the plan, and (after the start) different
    // from it (the vehicle flies the rounded path, not (13)'s corners).
    let track = record.track.as_ref().unwrap();
    assert_eq!(track.instants(), n + 1);
    let eval = umbra::evaluate(&s, &record.trajectory).unwrap();
    assert_eq!(eval.steps, 30);
    for (i, u) in s.uavs.iter().enumerate() {
        let bound = 0.5 * u.speed_mps * s.mission.slot_s * (0.25 * u.turn_rate_rps * s.mission.slot_s).tan();
        for k in 0..track.instants() {
            let f = &track.samples[i][k];
            let d = umbra::model::distance(&f.position_m, &f.reference_m);
            assert!(d <= bound + 0.05, "{} at instant {k}: {d} m from the plan (bound {bound})", u.name);
        }
        let max = (0..track.instants())
            .map(|k| umbra::model::distance(&track.samples[i][k].position_m, &track.samples[i][k].reference_m))
            .fold(0.0, f64::max);
        assert!(max > 0.01, "{}: the flown path never left (13)'s corners", u.name);
    }
}

/// A vehicle that answers heartbeats but never reports a position ends the mission with an
/// error that names the UAV, its system id and what was awaited.
#[test]
fn a_vehicle_that_stops_answering_is_an_error() {
    let s = scenario(1);
    let (url, _) = stand_in(3, false);
    let config = MavlinkConfig { urls: vec![url], timeout: Duration::from_millis(300), ..Default::default() };
    let mut vehicles = MavlinkVehicles::connect(&s, &config).unwrap();
    let mut planner = plan::build(&s).unwrap();
    match mission::fly_with(&s, planner.as_mut(), &mut vehicles, &mut ()) {
        Err(MissionError::Execution { interval: 0, error: ExecutionError::Vehicle(detail), .. }) => {
            assert!(
                detail.contains("GLOBAL_POSITION_INT") && detail.contains("`uav1`") && detail.contains("system 1"),
                "{detail}"
            );
        }
        other => panic!("expected an execution error, got {other:?}"),
    }
    // Fewer vehicles than UAVs: the handshake names the missing one.
    let (url, _) = stand_in(2, true);
    let config = MavlinkConfig { urls: vec![url], timeout: Duration::from_millis(600), ..Default::default() };
    let e = MavlinkVehicles::connect(&s, &config).unwrap_err();
    assert!(
        e.to_string().contains("HEARTBEAT") && e.to_string().contains("`uav3`") && e.to_string().contains("system 3"),
        "{e}"
    );
}

/// The library cannot build a `mavlink` execution itself: `mission::fly` says where it lives.
#[test]
fn mission_fly_refuses_mavlink_in_process() {
    let s = scenario(1);
    let mut planner = plan::build(&s).unwrap();
    match mission::fly(&s, planner.as_mut()) {
        Err(MissionError::Scenario(e)) => assert_eq!(e.key, "execution.kind"),
        other => panic!("{other:?}"),
    }
}
