//! One UAV's onboard loop: broadcast its state, gather the team's boundary states, plan the
//! interval for the whole team with the scenario's planner, fly its own path (docs/team.md).
//!
//! Timing (mission time t runs at `time_scale` times the wall clock from the epoch):
//! - The path of interval k is fixed at its boundary, t = k·L·τ: the plan computed for
//!   interval k if there is one, else the fallback (loitering the last certified circle).
//!   That is the plan's deadline.
//! - The vehicle (ideal or flight, in-process) then flies the interval, so the UAV's state
//!   at the next boundary is known at once: the agent announces it (`TUNNEL`) then and again
//!   every slot until the next boundary.
//! - When every teammate's state for boundary k + 1 is in, the agent plans interval k + 1 in
//!   a worker thread; the plan is adopted at the next boundary if it is ready by then.
//! - Every slot instant it sends `LOCAL_POSITION_NED` and `ATTITUDE` of its state there; a
//!   `HEARTBEAT` every wall-clock second.
//! - Interval 0 starts from the scenario's start, which every agent holds; states for
//!   boundary 1 that arrive before this agent has fixed interval 0 are kept for it.
//! - Every datagram is signed with the mission's key and checked on arrival
//!   ([`protocol::Receiver`]): unsigned frames, frames with another key and replays are
//!   ignored and counted by kind.

use crate::counts::MessageCounts;
use crate::error::TeamError;
use crate::faults::{FaultConfig, Outbox};
use crate::onboard::OwnVehicle;
use crate::protocol::{self, BoundaryMessage, Ignored, Inbound, InboundKind, Receiver, Sender};
use crate::signing::Key;
use crate::teamfile::TeamFile;
use serde_json::json;
use std::io::Write as _;
use std::net::{SocketAddr, UdpSocket};
use std::path::PathBuf;
use std::sync::mpsc;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};
use umbra::execution::{Execution, Flight};
use umbra::model::dynamics::{Choice, UavState};
use umbra::plan::{IntervalPlan, IntervalProblem, Planner, Rrt, rrt::TeamMemory};
use umbra::rng::Streams;
use umbra::scenario::{ExecutionKind, PlannerKind, ReplanFrom, Scenario};
use umbra::team::{BoundaryState, Snapshot, fallback_path, plan_hash};

/// The most datagrams an agent reads from its socket in one turn of its loop.
const READS_PER_TURN: usize = 64;

/// Everything an agent needs.
#[derive(Clone, Debug)]
pub struct AgentConfig {
    /// The scenario (its seed is the pre-stored sample set).
    pub scenario: Scenario,
    /// This agent's UAV, by index.
    pub uav: usize,
    /// The team's addresses.
    pub team: TeamFile,
    /// Wall-clock time of mission time 0, ms since the Unix epoch.
    pub start_unix_ms: u64,
    /// Mission seconds per wall-clock second.
    pub time_scale: f64,
    /// Faults on the links to teammates.
    pub faults: FaultConfig,
    /// The log file (JSON lines).
    pub log: PathBuf,
    /// Planner worker threads.
    pub threads: usize,
    /// How many times a boundary state is sent: when it is known, then once a slot (at most
    /// until the next boundary).
    pub repeats: usize,
    /// The mission's signing key.
    pub key: Key,
    /// The oldest signing timestamp a teammate's first frame may carry (the mission's
    /// beginning: a recording from before it cannot open a stream).
    pub not_before: u64,
    /// This UAV's own vehicle behind MAVLink (`udpin:…`/`udpout:…`), if it flies one instead
    /// of the in-process execution; the scenario then plans from the plans' end states.
    pub vehicle: Option<String>,
}

/// What an agent hands to its planner thread and gets back.
struct Job {
    interval: usize,
    snapshot: Snapshot,
}

struct Done {
    interval: usize,
    snapshot_hash: u64,
    plan: IntervalPlan,
    memory: TeamMemory,
    plan_ms: f64,
}

/// The planner of an agent: `rrt` carries its memory in the snapshot; the others have none.
enum TeamPlanner {
    Rrt(Box<Rrt>),
    Other(Box<dyn Planner>),
}

impl TeamPlanner {
    fn new(s: &Scenario) -> Result<Self, TeamError> {
        Ok(match s.planner.kind {
            PlannerKind::Rrt => TeamPlanner::Rrt(Box::new(Rrt::new(s)?)),
            _ => TeamPlanner::Other(umbra::plan::build(s)?),
        })
    }

    fn initial_memory(&self, s: &Scenario) -> Result<TeamMemory, TeamError> {
        let start = s.start_states();
        Ok(match self {
            TeamPlanner::Rrt(r) => r.initial_memory(&IntervalProblem::new(s, &start, 0)?)?,
            TeamPlanner::Other(_) => TeamMemory { turns: vec![Choice::Minus; s.uavs.len()], certified: false },
        })
    }

    fn plan(&mut self, s: &Scenario, snap: &Snapshot) -> Result<(IntervalPlan, TeamMemory), TeamError> {
        let start = snap.starts();
        let problem = IntervalProblem::new(s, &start, snap.interval)?;
        let streams = Streams::new(s.mission.seed);
        Ok(match self {
            TeamPlanner::Rrt(r) => {
                r.set_team_memory(snap.memory())?;
                let plan = r.plan(&problem, &streams)?;
                (plan, r.team_memory().unwrap_or_else(|| snap.memory()))
            }
            TeamPlanner::Other(p) => {
                let plan = p.plan(&problem, &streams)?;
                (plan, TeamMemory { certified: false, ..snap.memory() })
            }
        })
    }
}

/// Per sender and link: the sequence number of its last fresh frame, for loss.
#[derive(Clone, Copy, Debug, Default)]
struct SeqTrack {
    last: Option<u8>,
}

impl SeqTrack {
    /// Takes the sequence number of a fresh frame (authenticated, and newer than every frame
    /// taken from its sender before, so its number follows theirs) and returns how many
    /// numbers it skipped: frames lost, dropped or overtaken on the way (modulo 256).
    fn see(&mut self, seq: u8) -> u64 {
        let gap = self.last.map_or(0, |last| seq.wrapping_sub(last).wrapping_sub(1));
        self.last = Some(seq);
        u64::from(gap)
    }
}

/// An agent's incoming side: the checks of every datagram and the loss count per sender.
struct Inbox {
    receiver: Receiver,
    seqs: Vec<[SeqTrack; 2]>,
}

impl Inbox {
    fn new(receiver: Receiver, team: usize) -> Self {
        Self { receiver, seqs: vec![[SeqTrack::default(); 2]; team] }
    }

    /// Checks one datagram and counts it: a fresh frame from a teammate comes back, anything
    /// else is counted by its kind. Only fresh frames move the loss count, so replays and
    /// duplicates can neither add to it nor hide a loss.
    fn take(&mut self, bytes: &[u8], from: SocketAddr, counts: &mut MessageCounts) -> Option<Inbound> {
        match self.receiver.classify(bytes, from) {
            Ok(m) => {
                counts.received += 1;
                counts.lost += self.seqs[m.uav][usize::from(m.link)].see(m.sequence);
                Some(m)
            }
            Err(why) => {
                *match why {
                    Ignored::Garbage(_) => &mut counts.garbage,
                    Ignored::Unsigned => &mut counts.unsigned,
                    Ignored::BadSignature => &mut counts.bad_signature,
                    Ignored::Replay(_) => &mut counts.replay,
                    Ignored::Foreign(_) => &mut counts.foreign,
                } += 1;
                None
            }
        }
    }
}

/// The boundary states gathered for one interval.
struct Gathering {
    interval: usize,
    entries: Vec<Option<BoundaryMessage>>,
    complete_at: Option<Instant>,
    /// States for the boundary after it, from teammates whose clocks are slightly ahead.
    early: Vec<Option<BoundaryMessage>>,
}

/// Binds UAV `uav`'s address of a team file (an agent started by hand; the launcher's agents
/// bind a free port themselves and report it).
pub fn bind(team: &TeamFile, uav: usize, name: &str) -> Result<UdpSocket, TeamError> {
    let a = team.addresses[uav];
    UdpSocket::bind(a)
        .map_err(|e| TeamError::io(format!("cannot listen on {a} (the team file's address of `{name}`)"), e))
}

/// Runs the agent on `socket` (bound to its address in the team file) until the mission's
/// last step; `stop` ends it early (its launcher is gone).
pub fn run(cfg: &AgentConfig, socket: &UdpSocket, stop: &std::sync::atomic::AtomicBool) -> Result<(), TeamError> {
    let s = &cfg.scenario;
    let (n, me) = (s.uavs.len(), cfg.uav);
    let (k_total, l) = (s.mission.intervals, s.mission.slots);
    let tau = s.mission.slot_s;
    let io = |what: &str| {
        let what = what.to_string();
        move |e| TeamError::io(what, e)
    };
    socket.set_read_timeout(Some(Duration::from_millis(1))).map_err(io("the agent's socket"))?;
    let file = std::fs::File::create(&cfg.log).map_err(|e| TeamError::file(&cfg.log, "write", e))?;
    let mut log = std::io::BufWriter::new(file);
    let log_error = |e| TeamError::file(&cfg.log, "write", e);
    let peers: Vec<(usize, SocketAddr)> =
        cfg.team.addresses.iter().copied().enumerate().filter(|(i, _)| *i != me).collect();

    // The clock.
    let now_unix_ms = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_millis() as i64);
    let t0 = Instant::now();
    let offset_ms = cfg.start_unix_ms as i64 - now_unix_ms;
    let epoch = if offset_ms >= 0 {
        t0 + Duration::from_millis(offset_ms as u64)
    } else {
        t0.checked_sub(Duration::from_millis((-offset_ms) as u64)).unwrap_or(t0)
    };
    let wall = |t_s: f64| epoch + Duration::from_secs_f64((t_s / cfg.time_scale).max(0.0));
    let slot_wall_ms = tau / cfg.time_scale * 1e3;

    // The vehicle, if it flies one: connected before the mission starts.
    let mut vehicle = match &cfg.vehicle {
        Some(url) => {
            if s.execution.replan_from != ReplanFrom::Plan {
                return Err(TeamError::Input(
                    "key `execution.replan_from`: an agent with its own vehicle plans from its plans' end states; set it to \"plan\"".into(),
                ));
            }
            Some(OwnVehicle::connect(s, me, url, Duration::from_secs(10)).map_err(vehicle_error)?)
        }
        None => None,
    };
    let mission_time = |at: Instant| {
        if at >= epoch {
            at.duration_since(epoch).as_secs_f64() * cfg.time_scale
        } else {
            -epoch.duration_since(at).as_secs_f64() * cfg.time_scale
        }
    };
    // Slot instants reported from the vehicle so far (the next one to report).
    let mut next_vehicle_step = 0usize;
    let mut vehicle_prev: Option<[f64; 3]> = None;

    // The planner thread.
    let mut planner = TeamPlanner::new(s)?;
    let memory0 = planner.initial_memory(s)?;
    let (job_tx, job_rx) = mpsc::channel::<Job>();
    let (done_tx, done_rx) = mpsc::channel::<Result<Done, TeamError>>();
    let threads = cfg.threads.max(1);
    let scenario = s.clone();
    let worker = std::thread::spawn(move || {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().ok();
        while let Ok(job) = job_rx.recv() {
            let t = Instant::now();
            let planned = match &pool {
                Some(p) => p.install(|| planner.plan(&scenario, &job.snapshot)),
                None => planner.plan(&scenario, &job.snapshot),
            };
            let plan_ms = t.elapsed().as_secs_f64() * 1e3;
            // A refusal ends the agent (the main loop returns it); the planner stops here.
            let (d, stop) = match planned {
                Ok((plan, memory)) => (
                    Ok(Done { interval: job.interval, snapshot_hash: job.snapshot.hash(), plan, memory, plan_ms }),
                    false,
                ),
                Err(e) => (Err(e), true),
            };
            if done_tx.send(d).is_err() || stop {
                break;
            }
        }
    });

    let mut execution: Option<Flight> = (s.execution.kind == ExecutionKind::Flight).then(|| Flight::new(s));
    let streams = Streams::new(s.mission.seed);
    let mut outbox = Outbox::new(cfg.faults, me);
    let mut sender = Sender::new(&cfg.key, me);
    let mut inbox = Inbox::new(Receiver::for_agent(cfg.key.clone(), cfg.team.addresses.clone(), me, cfg.not_before), n);
    let mut counts = MessageCounts::default();
    let mut totals = MessageCounts::default();

    writeln!(
        log,
        "{}",
        json!({"kind": "agent", "uav": s.uavs[me].name, "index": me, "pid": std::process::id(),
               "start_unix_ms": cfg.start_unix_ms, "time_scale": cfg.time_scale, "slot_wall_ms": slot_wall_ms,
               "robust": s.planner.rrt.acceptance.is_robust(), "planner": s.planner.kind.name(), "signed": true})
    )
    .map_err(log_error)?;

    // Own state and fallback.
    let mut own = BoundaryState { state: s.uavs[me].start, turn: memory0.turns[me], certified: memory0.certified };
    let mut last_plan: u64 = 0;
    // Interval 0: the scenario's start, complete by construction.
    let snap0 = Snapshot::initial(s, &memory0);
    // The snapshot of the interval whose path is fixed next: complete, who is missing, itself.
    let mut snapshot_info: (bool, Vec<usize>, Option<Snapshot>) = (true, Vec::new(), Some(snap0.clone()));
    let _ = job_tx.send(Job { interval: 0, snapshot: snap0 });
    let mut submitted_at: Option<Instant> = Some(t0);
    // Interval 0 needs no gathering, but a teammate that fixes it first sends its state for
    // boundary 1 at once: keep it for when this agent gathers that boundary.
    let mut gathering =
        Some(Gathering { interval: 0, entries: vec![None; n], complete_at: Some(t0), early: vec![None; n] });
    let mut done: Option<Done> = None;
    // States to report: (step, state, velocity of the slot that ended there).
    let mut queue: std::collections::VecDeque<(usize, UavState, [f64; 3])> = std::collections::VecDeque::new();
    queue.push_back((0, own.state, {
        let (sn, cs) = own.state.heading_rad.sin_cos();
        [s.uavs[me].speed_mps * cs, s.uavs[me].speed_mps * sn, 0.0]
    }));
    let mut next_heartbeat = t0;
    let mut k = 0usize; // the next interval whose path is to be fixed
    let mut boundary_msg: Option<BoundaryMessage> = None;

    let send_all =
        |bytes: Vec<u8>, outbox: &mut Outbox, counts: &mut MessageCounts, socket: &UdpSocket, now: Instant| {
            for (_, p) in &peers {
                counts.sent += 1;
                counts.bytes_team += bytes.len() as u64;
                if !outbox.push(now, *p, bytes.clone()) {
                    counts.dropped += 1;
                }
            }
            if let Some(g) = cfg.team.ground_station {
                counts.bytes_gcs += bytes.len() as u64;
                let _ = socket.send_to(&bytes, g);
            }
        };

    let mut buf = [0u8; 2048];
    loop {
        if stop.load(std::sync::atomic::Ordering::Relaxed) {
            return Err(TeamError::Orphaned);
        }
        let now = Instant::now();
        // Heartbeat.
        if now >= next_heartbeat {
            let b = sender.frame(&protocol::heartbeat());
            send_all(b, &mut outbox, &mut counts, socket, now);
            if let Some(v) = &vehicle {
                v.heartbeat().map_err(vehicle_error)?;
            }
            next_heartbeat = now + Duration::from_millis(500);
        }
        // Results of the planner.
        while let Ok(d) = done_rx.try_recv() {
            let d = d?;
            if d.interval >= k {
                done = Some(d);
            }
        }
        // The next boundary: fix interval k's path.
        if k < k_total && now >= wall((k * l) as f64 * tau) {
            let planned = done.take().filter(|d| d.interval == k);
            let (complete, missing, snapshot) = snapshot_info.clone();
            let snap_hash = snapshot.as_ref().map(Snapshot::hash);
            let snapshot_json = snapshot.as_ref().map(|sn| {
                sn.uavs
                    .iter()
                    .map(|u| {
                        let p = u.state.position_m;
                        json!([
                            p[0],
                            p[1],
                            p[2],
                            u.state.heading_rad,
                            if u.turn == Choice::Plus { "plus" } else { "minus" },
                            u.certified
                        ])
                    })
                    .collect::<Vec<_>>()
            });
            let deadline_ms =
                submitted_at.map(|t| (wall((k * l) as f64 * tau).saturating_duration_since(t)).as_secs_f64() * 1e3);
            let (path, reason, record): (Vec<UavState>, &str, serde_json::Value) = match &planned {
                Some(d) => {
                    let h = plan_hash(&d.plan);
                    last_plan = h;
                    own.turn = d.memory.turns[me];
                    own.certified = d.memory.certified;
                    let cause = match d.plan.status {
                        umbra::PlanStatus::Infeasible(c) => c.code(s),
                        _ => String::new(),
                    };
                    let (eta, lb) =
                        d.plan.ingress.as_ref().map_or((None, None), |g| (Some(g.eta_s), Some(g.lower_bound_s)));
                    (
                        d.plan.states[me].clone(),
                        "adopted",
                        json!({"plan_hash": format!("{h:016x}"), "status": d.plan.status.word(), "cause": cause,
                               "certification": crate::merge::certification_json(&d.plan.certification),
                               "eta_s": eta, "lower_bound_s": lb, "plan_ms": d.plan_ms,
                               "snapshot_hash_planned": format!("{:016x}", d.snapshot_hash)}),
                    )
                }
                None => {
                    let why = if !complete { "incomplete-snapshot" } else { "late-plan" };
                    (fallback_path(s, me, &own.state, own.turn)?.0, why, json!({"plan_hash": null, "status": null}))
                }
            };
            let adopted_last = planned.is_some();
            // Fly it.
            let start = own.state;
            let flown: Vec<UavState> = match (&mut vehicle, &mut execution) {
                // Its own vehicle flies the path as the interval goes by; its states are
                // reported as they arrive (below), and the log's path is the plan.
                (Some(v), _) => {
                    v.fly(k, start, path.clone());
                    path.clone()
                }
                (None, None) => path.clone(),
                (None, Some(f)) => {
                    let starts = vec![start; n];
                    let plan =
                        IntervalPlan::new(vec![Vec::new(); n], vec![path.clone(); n], umbra::PlanStatus::Unchecked);
                    let problem = IntervalProblem::new(s, &starts, k)?;
                    f.fly(&problem, &plan, &streams)?.swap_remove(me)
                }
            };
            if vehicle.is_none() {
                let mut prev = start.position_m;
                for (j, st) in flown.iter().enumerate() {
                    let v = [0, 1, 2].map(|a| (st.position_m[a] - prev[a]) / tau);
                    prev = st.position_m;
                    queue.push_back((k * l + j + 1, *st, v));
                }
            }
            // The next interval is planned from the flown state, or from the plan's end when the
            // scenario says so (the execution then keeps the true state itself).
            let next = match s.execution.replan_from {
                ReplanFrom::Plan => path.last(),
                _ => flown.last(),
            };
            own.state = *next.unwrap_or(&start);
            // The interval's record.
            counts.dropped = outbox.dropped - totals.dropped;
            let mut rec = json!({
                "kind": "interval", "interval": k, "complete": complete,
                "missing": missing.iter().map(|&i| s.uavs[i].name.clone()).collect::<Vec<_>>(),
                "snapshot_hash": snap_hash.map(|h| format!("{h:016x}")), "snapshot": snapshot_json, "adopted": planned.is_some(), "reason": reason,
                "deadline_ms": deadline_ms, "turn": if own.turn == Choice::Plus { "plus" } else { "minus" },
                "certified": own.certified,
                "path": flown.iter().map(|x| [x.position_m[0], x.position_m[1], x.position_m[2], x.heading_rad]).collect::<Vec<_>>(),
            });
            if let Some(o) = rec.as_object_mut() {
                o.extend(counts.to_json());
                if let Some(r) = record.as_object() {
                    o.extend(r.iter().map(|(key, v)| (key.clone(), v.clone())));
                }
            }
            writeln!(log, "{rec}").and_then(|()| log.flush()).map_err(log_error)?;
            println!("{} interval {k} {reason}", s.uavs[me].name);
            totals += counts;
            counts = MessageCounts::default();
            k += 1;
            // Announce the state at the next boundary, and start gathering it.
            submitted_at = None;
            snapshot_info = (false, Vec::new(), None);
            if k < k_total {
                let m = BoundaryMessage { interval: k as u32, entry: own, adopted: adopted_last, last_plan };
                let mut entries = gathering.take().map_or_else(|| vec![None; n], |g| g.early);
                entries[me] = Some(m);
                gathering = Some(Gathering { interval: k, entries, complete_at: None, early: vec![None; n] });
                boundary_msg = Some(m);
                let b = sender.frame(&m.message());
                send_all(b, &mut outbox, &mut counts, socket, now);
            } else {
                gathering = None;
                boundary_msg = None;
            }
        }
        // The vehicle: targets out, states in; each slot instant's state is queued once it is
        // in (or, half a slot late, the last state the vehicle reported before it).
        if let Some(v) = &mut vehicle {
            let now_s = mission_time(now);
            for j in v.tick(now_s).map_err(vehicle_error)? {
                if let Some(f) = v.sample(j) {
                    let (p, r) = (f.position_m, f.reference_m);
                    writeln!(
                        log,
                        "{}",
                        json!({"kind": "fine", "instant": j, "x": p[0], "y": p[1], "z": p[2],
                               "heading": f.heading_rad, "speed": f.speed_mps, "rx": r[0], "ry": r[1], "rz": r[2]})
                    )
                    .map_err(log_error)?;
                }
            }
            let n_fine = v.per_slot();
            while next_vehicle_step <= k_total * l {
                let j = next_vehicle_step * n_fine;
                let late = now_s > (next_vehicle_step as f64 + 0.5) * tau;
                let Some(f) = v.sample(j).or_else(|| if late { v.latest(j) } else { None }) else { break };
                let st = UavState { position_m: f.position_m, heading_rad: f.heading_rad };
                let prev = vehicle_prev.unwrap_or(st.position_m);
                let vel = [0, 1, 2].map(|a| (st.position_m[a] - prev[a]) / tau);
                vehicle_prev = Some(st.position_m);
                if next_vehicle_step > 0 {
                    queue.push_back((next_vehicle_step, st, vel));
                }
                next_vehicle_step += 1;
            }
        }
        // Slot instants: report the state, and repeat the boundary state.
        while let Some(&(step, st, v)) = queue.front() {
            if now < wall(step as f64 * tau) {
                break;
            }
            queue.pop_front();
            let t_ms = protocol::slot_time_ms(step, tau);
            for m in protocol::state_messages(t_ms, &st, v) {
                let b = sender.frame(&m);
                send_all(b, &mut outbox, &mut counts, socket, now);
            }
            if let Some(m) = &boundary_msg
                && step % l != 0
                && step % l < cfg.repeats
            {
                let b = sender.frame(&m.message());
                send_all(b, &mut outbox, &mut counts, socket, now);
            }
            writeln!(
                log,
                "{}",
                json!({"kind": "step", "step": step, "x": st.position_m[0], "y": st.position_m[1],
                                         "z": st.position_m[2], "heading": st.heading_rad})
            )
            .and_then(|()| log.flush())
            .map_err(log_error)?;
            if step == k_total * l {
                // What was counted after the last interval's record: the mission's last states.
                counts.dropped = outbox.dropped - totals.dropped;
                let mut end = counts.to_json();
                end.insert("kind".into(), "end".into());
                writeln!(log, "{}", serde_json::Value::Object(end)).and_then(|()| log.flush()).map_err(log_error)?;
                drop(job_tx);
                let _ = worker.join();
                // Let the last datagrams leave.
                let until = Instant::now() + Duration::from_millis(200);
                while !outbox.is_empty() && Instant::now() < until {
                    for (to, b) in outbox.due(Instant::now()) {
                        let _ = socket.send_to(&b, to);
                    }
                    std::thread::sleep(Duration::from_millis(1));
                }
                return Ok(());
            }
        }
        // Faulted datagrams due.
        for (to, b) in outbox.due(now) {
            let _ = socket.send_to(&b, to);
        }
        // Receive what is waiting, up to a bound (the first read waits up to the socket's
        // timeout): one datagram a turn would let a busy turn, such as one that also serves a
        // vehicle, fall behind the team's traffic until the kernel drops it.
        for _ in 0..READS_PER_TURN {
            match socket.recv_from(&mut buf) {
                Ok((len, from)) => {
                    if let Some(m) = inbox.take(&buf[..len], from, &mut counts) {
                        gather(m, &mut counts, &mut gathering, k);
                    }
                }
                Err(_) => break,
            }
        }
        // A complete snapshot goes to the planner.
        if let Some(g) = &mut gathering
            && g.complete_at.is_none()
            && g.entries.iter().all(Option::is_some)
        {
            let snap =
                Snapshot { interval: g.interval, uavs: g.entries.iter().map(|e| e.map_or(own, |m| m.entry)).collect() };
            g.complete_at = Some(Instant::now());
            snapshot_info = (true, Vec::new(), Some(snap.clone()));
            submitted_at = g.complete_at;
            let _ = job_tx.send(Job { interval: g.interval, snapshot: snap });
        } else if let Some(g) = &gathering
            && g.complete_at.is_none()
        {
            let missing: Vec<usize> = (0..n).filter(|&i| g.entries[i].is_none()).collect();
            snapshot_info = (false, missing, None);
        }
    }
}

fn vehicle_error(e: crate::VehicleError) -> TeamError {
    TeamError::Input(format!("the agent's vehicle: {e}"))
}

/// Takes in a teammate's fresh frame: a boundary state is kept if it is the first for the
/// interval being gathered or the one after it.
fn gather(inbound: Inbound, counts: &mut MessageCounts, gathering: &mut Option<Gathering>, next_interval: usize) {
    let InboundKind::Boundary(m) = inbound.kind else { return };
    let interval = m.interval as usize;
    match gathering {
        Some(g) if g.interval == interval || g.interval + 1 == interval => {
            let slot = if g.interval == interval { &mut g.entries[inbound.uav] } else { &mut g.early[inbound.uav] };
            match slot {
                None => *slot = Some(m),
                Some(old) if *old == m => counts.duplicate += 1,
                Some(_) => counts.conflicting += 1,
            }
        }
        _ if interval + 1 == next_interval => counts.late += 1,
        _ => counts.stale += 1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sequence_gaps_count_across_wraparound() {
        let mut t = SeqTrack::default();
        let gaps: Vec<u64> = [250u8, 251, 253, 255, 0, 3].iter().map(|&s| t.see(s)).collect();
        assert_eq!(gaps, [0, 0, 1, 1, 0, 2]);
    }

    /// 300 frames from teammate uav2 (index 1) to uav1's agent: 0–99 arrive, then all of
    /// 0–99 again (a replay from the right address) and copies of them from another address,
    /// then 100–299 with 150 and 151 lost and every tenth frame that arrives twice. Loss counts only the two
    /// gaps; every replay and duplicate is counted as a replay, none as received.
    #[test]
    fn loss_counts_only_gaps_of_fresh_frames_not_replays_or_duplicates() {
        let key = Key::from_bytes([3; 32]);
        let addresses: Vec<SocketAddr> = (0..3).map(|i| format!("127.0.0.1:{}", 25000 + i).parse().unwrap()).collect();
        let mut inbox = Inbox::new(Receiver::for_agent(key.clone(), addresses.clone(), 0, 0), 3);
        let mut sender = Sender::new(&key, 1);
        let frames: Vec<Vec<u8>> = (0..300).map(|_| sender.frame(&protocol::heartbeat())).collect();
        let mut counts = MessageCounts::default();
        let mut fresh = 0;
        for f in &frames[..100] {
            fresh += usize::from(inbox.take(f, addresses[1], &mut counts).is_some());
        }
        for f in &frames[..100] {
            assert!(inbox.take(f, addresses[1], &mut counts).is_none());
            assert!(inbox.take(f, addresses[2], &mut counts).is_none());
        }
        for (i, f) in frames.iter().enumerate().skip(100) {
            if i == 150 || i == 151 {
                continue;
            }
            fresh += usize::from(inbox.take(f, addresses[1], &mut counts).is_some());
            if i % 10 == 0 {
                assert!(inbox.take(f, addresses[1], &mut counts).is_none());
            }
        }
        assert_eq!(fresh, 298);
        assert_eq!(counts.received, 298);
        assert_eq!(counts.lost, 2);
        // 100 replays, 100 copies, 19 duplicates (150 is lost).
        assert_eq!(counts.replay, 200 + 19);
        assert_eq!(counts.garbage + counts.unsigned + counts.bad_signature + counts.foreign, 0);
    }

    /// Teammate uav2 (index 1) sends 60 slots of position and attitude on the monitor link and
    /// a boundary state every 6th slot on the boundary link; each boundary state arrives after
    /// the next slot's frames (overtaken across links), the boundary state of slot 30 is lost,
    /// and then every frame is sent again from uav2's own address. Loss is exactly the one
    /// boundary state: per-link sequences do not count each other's numbers as gaps, and the
    /// 130 replays from the right address (the lost frame's late copy among them) add nothing.
    #[test]
    fn replays_from_the_right_address_and_reordering_across_links_are_not_loss() {
        let key = Key::from_bytes([4; 32]);
        let addresses: Vec<SocketAddr> = (0..3).map(|i| format!("127.0.0.1:{}", 26000 + i).parse().unwrap()).collect();
        let mut inbox = Inbox::new(Receiver::for_agent(key.clone(), addresses.clone(), 0, 0), 3);
        let mut sender = Sender::new(&key, 1);
        let state = UavState { position_m: [10.0, 20.0, 300.0], heading_rad: 0.25 };
        let mut sent: Vec<Vec<u8>> = Vec::new();
        let mut arriving: Vec<Vec<u8>> = Vec::new();
        let mut held: Option<Vec<u8>> = None;
        for slot in 0..60u32 {
            let monitor: Vec<Vec<u8>> = protocol::state_messages(slot * 1000, &state, [20.0, 0.0, 0.0])
                .iter()
                .map(|m| sender.frame(m))
                .collect();
            sent.extend(monitor.iter().cloned());
            arriving.extend(monitor);
            arriving.extend(held.take());
            if slot % 6 == 0 {
                let m = BoundaryMessage {
                    interval: slot / 6,
                    entry: BoundaryState { state, turn: Choice::Plus, certified: true },
                    adopted: true,
                    last_plan: 7,
                };
                let frame = sender.frame(&m.message());
                sent.push(frame.clone());
                if slot != 30 {
                    held = Some(frame);
                }
            }
        }
        arriving.extend(held.take());
        let mut counts = MessageCounts::default();
        let fresh = arriving.iter().filter(|f| inbox.take(f, addresses[1], &mut counts).is_some()).count();
        for f in &sent {
            assert!(inbox.take(f, addresses[1], &mut counts).is_none());
        }
        // 120 monitor frames and 10 boundary states sent, 9 of those delivered.
        assert_eq!((sent.len(), fresh), (130, 129));
        assert_eq!(counts.received, 129);
        assert_eq!(counts.lost, 1);
        assert_eq!(counts.replay, 130);
    }
}
