//! The team against a local adversary without privileges (loopback only, bounded in time): it
//! races for a UAV's address, sends boundary states claiming to be a teammate from its own
//! socket (unsigned, or signed with a key of its own), and replays every signed frame it
//! captures. Also: an agent that cannot start, and liveness with one announcement and no loss.

use super::{Guard, gone, metrics, repo, text, umbra};
use mavlink::dialects::common::{LOCAL_POSITION_NED_DATA, MavMessage};
use mavlink::{MAVLinkV2MessageRaw, MavHeader};
use std::net::{SocketAddr, UdpSocket};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};
use umbra::model::dynamics::{Choice, UavState};
use umbra::team::BoundaryState;
use umbra_team::TeamError;
use umbra_team::protocol::{AGENT_COMPONENT_ID, BoundaryMessage};
use umbra_team::signing::{self, Key, Signer};

/// A header claiming to be UAV `uav`'s agent.
fn as_agent(uav: usize, sequence: u8) -> MavHeader {
    MavHeader { system_id: (uav + 1) as u32, component_id: AGENT_COMPONENT_ID, sequence }
}

/// For each interval, a false boundary state claiming to be UAV `uav`'s (a valid-looking
/// state 1 km from anything the scenario flies), twice: unsigned, and signed with a key of
/// the adversary's own.
pub fn false_states(uav: usize, intervals: std::ops::RangeInclusive<u32>) -> Vec<Vec<u8>> {
    let own_key = Signer::new(&Key::random().unwrap(), umbra_team::protocol::BOUNDARY_LINK);
    intervals
        .flat_map(|k| {
            let m = BoundaryMessage {
                interval: k,
                entry: BoundaryState {
                    state: UavState { position_m: [1000.0 + f64::from(k), -1000.0, 400.0], heading_rad: 0.5 },
                    turn: Choice::Plus,
                    certified: true,
                },
                adopted: true,
                last_plan: 0,
            };
            let mut unsigned = Vec::new();
            mavlink::write_v2_msg(&mut unsigned, as_agent(uav, k as u8), &m.message()).unwrap();
            [unsigned, own_key.frame(as_agent(uav, k as u8), &m.message())]
        })
        .collect()
}

/// Three forged `LOCAL_POSITION_NED` of uav1 at step 0, far from its true position: unsigned,
/// signed with another key, and signed with the mission's `key` but with a timestamp ten
/// minutes old (a replay: older than the last frame of uav1's stream).
pub fn forged_positions(key: &Key) -> Vec<Vec<u8>> {
    let msg = MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA {
        time_boot_ms: 0,
        x: 12_345.0,
        y: -6_789.0,
        z: -400.0,
        vx: 0.0,
        vy: 0.0,
        vz: 0.0,
    });
    let mut unsigned = Vec::new();
    mavlink::write_v2_msg(&mut unsigned, as_agent(0, 0), &msg).unwrap();
    let other = Signer::new(&Key::random().unwrap(), 0).frame(as_agent(0, 1), &msg);
    let mut old = MAVLinkV2MessageRaw::new();
    old.serialize_message_for_signing(as_agent(0, 2), &msg);
    let ten_minutes_ago = signing::timestamp_now() - 600 * 100_000;
    old.signature_timestamp_bytes_mut().copy_from_slice(&ten_minutes_ago.to_le_bytes()[..6]);
    *old.signature_link_id_mut() = 0;
    let mut sig = [0u8; 6];
    old.calculate_signature(key.bytes(), &mut sig);
    old.signature_value_mut().copy_from_slice(&sig);
    vec![unsigned, other, old.raw_bytes().to_vec()]
}

/// The agents' addresses in the team file of a launcher's staging directory beside `out`, once
/// it is written.
fn team_file_addresses(out: &Path) -> Option<Vec<SocketAddr>> {
    let staging = super::staging_dir(out)?;
    let text = std::fs::read_to_string(staging.join("team.toml")).ok()?;
    let addresses: Vec<SocketAddr> = text
        .lines()
        .filter_map(|l| l.strip_prefix("address = \""))
        .filter_map(|a| a.trim_end_matches('"').parse().ok())
        .collect();
    (addresses.len() == 3).then_some(addresses)
}

/// `umbra team` on Case 5 with each boundary state sent once (so one lost or spoiled state
/// would show as a fallback), next to an adversary in another socket of the same host. It
/// watches for the team file and at once tries to bind every UAV's address; it listens as the
/// team's ground station and replays every signed frame it captures to every agent; and every
/// slot it sends each agent false boundary states claiming to be uav2's, unsigned and signed
/// with its own key (from uav2's address, had it taken it). No address can be taken, each kind
/// is rejected and counted, no loss is counted, and no agent adopts a plan computed from a
/// false state: every plan is agreed and the trajectory is `umbra run`'s, byte for byte.
#[test]
fn a_local_process_can_neither_take_a_uavs_address_nor_feed_the_team_a_false_state() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("team");
    let spy = UdpSocket::bind("127.0.0.1:0").unwrap();
    spy.set_read_timeout(Some(Duration::from_millis(1))).unwrap();
    let log = std::fs::File::create(dir.path().join("launcher.log")).unwrap();
    let mut launcher = Guard(
        Command::new(env!("CARGO_BIN_EXE_umbra"))
            .args(["team", &repo("scenarios/paper/case5.toml"), "--time-scale", "50", "--repeats", "1"])
            .args(["--ground-station", &spy.local_addr().unwrap().to_string(), "--out", out.to_str().unwrap()])
            .stdout(Stdio::null())
            .stderr(log)
            .spawn()
            .unwrap(),
    );
    // Race for the addresses the moment the team file appears.
    let t0 = Instant::now();
    let addresses = loop {
        if let Some(a) = team_file_addresses(&out) {
            break a;
        }
        assert!(t0.elapsed() < Duration::from_secs(30), "no team file");
        std::thread::sleep(Duration::from_micros(200));
    };
    let taken: Vec<Option<UdpSocket>> = addresses.iter().map(|a| UdpSocket::bind(a).ok()).collect();
    let attacker = taken[1].as_ref().unwrap_or(&spy);
    let false_states = false_states(1, 1..=10);
    let (mut captured, mut next_false) = (0u64, Instant::now());
    let mut buf = [0u8; 512];
    let status = loop {
        if let Ok((n, _)) = spy.recv_from(&mut buf) {
            captured += 1;
            for a in &addresses {
                let _ = spy.send_to(&buf[..n], a);
            }
        }
        if Instant::now() >= next_false {
            for frame in &false_states {
                for a in [addresses[0], addresses[2]] {
                    let _ = attacker.send_to(frame, a);
                }
            }
            next_false += Duration::from_millis(20);
        }
        if let Some(status) = launcher.0.try_wait().unwrap() {
            break status;
        }
        assert!(t0.elapsed() < Duration::from_secs(90), "the team did not finish");
    };
    let log = std::fs::read_to_string(dir.path().join("launcher.log")).unwrap();
    assert!(taken.iter().all(Option::is_none), "the adversary took an agent's address: {taken:?}\n{log}");
    assert!(status.success(), "{log}");
    assert!(captured > 100, "{captured}");
    let m = metrics(&out);
    let msgs = &m["team"]["messages"];
    eprintln!(
        "adversary: captured {captured}, took {} of 3 addresses; team messages {msgs}",
        taken.iter().flatten().count()
    );
    for kind in ["unsigned", "bad_signature", "replay"] {
        assert!(msgs[kind].as_u64().unwrap() > 0, "no {kind} counted: {msgs}");
    }
    assert_eq!((msgs["conflicting"].as_u64(), msgs["lost"].as_u64()), (Some(0), Some(0)), "{msgs}");
    for uav in ["uav1", "uav3"] {
        let log = std::fs::read_to_string(out.join(format!("agents/{uav}.jsonl"))).unwrap();
        let unsigned: u64 = log
            .lines()
            .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
            .filter_map(|v| v["unsigned"].as_u64())
            .sum();
        assert!(unsigned > 0, "{uav} saw no unsigned state");
    }
    assert_eq!(m["team"]["agreement_ratio"], 1.0, "{}", m["team"]);
    assert_eq!(m["team"]["fallbacks"], 0, "{}", m["team"]);
    let run = dir.path().join("run");
    let o = umbra(&["run", out.join("scenario.toml").to_str().unwrap(), "--out", run.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        std::fs::read(out.join("trajectory.csv")).unwrap() == std::fs::read(run.join("trajectory.csv")).unwrap(),
        "the team flew something else than umbra run"
    );
}

/// The launcher with an agent executable that runs the real `umbra agent` for uav1 and uav3
/// but refuses to start for uav2 (exit 3, after a line on its standard error): the launch fails
/// with `AgentStart` naming uav2 and its last words, and the two agents that did start are
/// stopped. (`umbra team` turns that error into exit 1, and its staging directory is dropped
/// unwritten, as for any failed run.)
#[test]
fn an_agent_that_cannot_start_stops_the_team_naming_its_uav() {
    let dir = tempfile::tempdir().unwrap();
    let pids = dir.path().join("pids");
    let wrapper = dir.path().join("agent.sh");
    std::fs::write(
        &wrapper,
        format!(
            "#!/bin/sh\nIFS= read -r setup\ncase \"$setup\" in\n  *'\"uav\":\"uav2\"'*) echo 'no vehicle here' >&2; exit 3 ;;\nesac\n\
             {{ printf '%s\\n' \"$setup\"; exec cat; }} | sh -c 'echo $$ >> \"$0\"; exec \"$1\" agent --launched' '{}' '{}'\n",
            pids.display(),
            env!("CARGO_BIN_EXE_umbra"),
        ),
    )
    .unwrap();
    {
        use std::os::unix::fs::PermissionsExt as _;
        std::fs::set_permissions(&wrapper, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    let mut scenario = umbra::Scenario::from_toml_str(umbra::scenarios::CASE5).unwrap();
    scenario.planner.rrt.acceptance = umbra::scenario::Acceptance::Robust;
    let run_dir = dir.path().join("run");
    std::fs::create_dir(&run_dir).unwrap();
    let cfg = umbra_team::launcher::LaunchConfig {
        scenario,
        agent: umbra_team::setup::AgentProgram { program: wrapper, args: vec!["agent".into(), "--launched".into()] },
        dir: run_dir,
        time_scale: 50.0,
        faults: Default::default(),
        ground_station: None,
        threads: 1,
        kill: None,
        repeats: None,
        progress: false,
        key: Key::random().unwrap(),
        remove_if_orphaned: false,
        vehicles: None,
    };
    match umbra_team::launcher::launch(&cfg, &AtomicBool::new(false)) {
        Err(e @ TeamError::AgentStart { .. }) => {
            let TeamError::AgentStart { uav, reason } = &e else { unreachable!() };
            assert_eq!(uav, "uav2");
            assert!(reason.contains("exited with status 3") && reason.contains("no vehicle here"), "{reason}");
            assert!(e.to_string().contains("the agent of uav2 could not start"), "{e}");
        }
        other => panic!("expected uav2's agent not to start, got {:?}", other.map(|l| l.exits)),
    }
    // The real agents of uav1 and uav3 end too (their standard input closed).
    let t0 = Instant::now();
    let started = || -> Vec<u32> {
        std::fs::read_to_string(&pids).unwrap_or_default().lines().filter_map(|l| l.parse().ok()).collect()
    };
    while !(started().len() == 2 && started().iter().all(|&p| gone(p))) && t0.elapsed() < Duration::from_secs(10) {
        std::thread::sleep(Duration::from_millis(50));
    }
    assert_eq!(started().len(), 2, "uav1's and uav3's agents did not start");
    assert!(started().iter().all(|&p| gone(p)), "agents {:?} still running", started());
}

/// Each boundary state sent once, no loss and no delay, on Cases 5 and 6 over three seeds:
/// no state is lost, including in the first intervals, where a teammate's state for boundary 1
/// can arrive before an agent has fixed interval 0: every snapshot is complete and no state is
/// stale or late. A fallback can then only be a plan that missed its deadline on a loaded
/// machine, counted as such; without one, every plan is agreed.
#[test]
fn one_announcement_without_loss_loses_no_state() {
    let dir = tempfile::tempdir().unwrap();
    for seed in ["1", "2", "3"] {
        // The two cases side by side: each team is paced by the clock, and mostly waits.
        let runs: Vec<(&str, PathBuf, std::process::Output)> = std::thread::scope(|scope| {
            let handles: Vec<_> = ["case5", "case6"]
                .map(|case| {
                    let out: PathBuf = dir.path().join(format!("{case}-{seed}"));
                    scope.spawn(move || {
                        let o = umbra(&[
                            "team",
                            &repo(&format!("scenarios/paper/{case}.toml")),
                            "--seed",
                            seed,
                            "--set",
                            "mission.intervals=4",
                            "--time-scale",
                            "50",
                            "--repeats",
                            "1",
                            "--ground-station",
                            "none",
                            "--out",
                            out.to_str().unwrap(),
                        ]);
                        (case, out, o)
                    })
                })
                .into_iter()
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        for (case, out, o) in runs {
            assert!(o.status.success(), "{}", text(&o));
            let t = &metrics(&out)["team"];
            assert_eq!(t["incomplete_snapshots"], 0, "{case} seed {seed}: {t}");
            for kind in ["stale", "late", "lost"] {
                assert_eq!(t["messages"][kind], 0, "{case} seed {seed}: {kind}: {t}");
            }
            assert_eq!(t["fallbacks"], t["deadline_misses"], "{case} seed {seed}: {t}");
            if t["deadline_misses"] == 0 {
                assert_eq!(t["agreement_ratio"], 1.0, "{case} seed {seed}: {t}");
            }
            eprintln!("{case} seed {seed}: {} fallbacks, {} deadline misses", t["fallbacks"], t["deadline_misses"]);
        }
    }
}
