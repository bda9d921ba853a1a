//! `umbra agent` (one UAV's onboard loop) and `umbra team` (one agent per UAV on loopback,
//! merged into a run's outputs): arguments only; the work is `umbra_team`'s (docs/team.md).

use super::{ScenarioArgs, out_dir};
use crate::input::bad;
use crate::output::Staged;
use anyhow::Result;
use clap::Args;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use umbra::Scenario;
use umbra::scenario::{Acceptance, ExecutionKind, PlannerKind};
use umbra_team::TeamError;
use umbra_team::faults::FaultConfig;
use umbra_team::signing::Key;

/// A team error for `main`: bad input exits with 2.
fn team_error(e: TeamError) -> anyhow::Error {
    if e.is_bad_input() { bad(e.to_string()) } else { anyhow::Error::new(e) }
}

/// Options shared by `agent` and `team`.
#[derive(Args, Clone, Debug)]
pub struct NetArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Mission seconds per wall-clock second (1: real time) [default 1].
    #[arg(long, value_name = "X", allow_negative_numbers = true)]
    pub time_scale: Option<f64>,
    /// Probability that a datagram between agents is lost [default 0].
    #[arg(long, value_name = "P", allow_negative_numbers = true)]
    pub loss: Option<f64>,
    /// Delay of every datagram between agents, wall-clock ms [default 0].
    #[arg(long, value_name = "MS", allow_negative_numbers = true)]
    pub delay_ms: Option<f64>,
    /// Uniform jitter around the delay, ± ms [default 0].
    #[arg(long, value_name = "MS", allow_negative_numbers = true)]
    pub jitter_ms: Option<f64>,
    /// Seed of the injected faults [default: the mission seed].
    #[arg(long, value_name = "N")]
    pub fault_seed: Option<u64>,
    /// Planner worker threads per agent [agent: 1; team: cores / UAVs, at least 1].
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// How many times each boundary state is sent: when known, then once a slot [default:
    /// every slot until the next boundary, L].
    #[arg(long, value_name = "R")]
    pub repeats: Option<usize>,
    /// `robust` (plans hold whichever agents fly them, the others loitering) or `plain`
    /// (`rrt` as `umbra run` flies it) [default robust].
    #[arg(long, value_name = "robust|plain")]
    pub acceptance: Option<String>,
}

impl NetArgs {
    /// The scenario, time scale and faults; `mavlink` execution only when the agents fly
    /// vehicles behind MAVLink (`with_vehicles`).
    fn load_allowing_mavlink(&self, path: &Path, with_vehicles: bool) -> Result<(Scenario, f64, FaultConfig)> {
        let mut s = self.scenario.load(Some(path))?;
        if s.execution.kind == ExecutionKind::Mavlink && !with_vehicles {
            return Err(bad(
                "--execution mavlink: agents fly their own vehicle in-process (ideal or flight), or behind MAVLink with `umbra team --vehicles jsbsim` (or `umbra agent --vehicle URL`)",
            ));
        }
        match self.acceptance.as_deref().map(str::trim) {
            None | Some("robust") => {
                s.planner.rrt.acceptance = Acceptance::robust_if(s.planner.kind == PlannerKind::Rrt)
            }
            Some("plain") => s.planner.rrt.acceptance = Acceptance::Plain,
            Some(other) => return Err(bad(format!("--acceptance: `{other}`: expected robust or plain"))),
        }
        // A planner that refuses the scenario refuses it here, before any agent starts.
        umbra::plan::build(&s).map_err(|e| bad(e.to_string()))?;
        let scale = self.time_scale.unwrap_or(1.0);
        if !(scale.is_finite() && scale > 0.0 && scale <= 1e4) {
            return Err(bad(format!("--time-scale: a number in (0, 10000], got {scale}")));
        }
        let faults = FaultConfig {
            loss: self.loss.unwrap_or(0.0),
            delay_ms: self.delay_ms.unwrap_or(0.0),
            jitter_ms: self.jitter_ms.unwrap_or(0.0),
            seed: self.fault_seed.unwrap_or(s.mission.seed),
        };
        faults.validate().map_err(team_error)?;
        if self.repeats == Some(0) {
            return Err(bad("--repeats: must be at least 1"));
        }
        Ok((s, scale, faults))
    }
}

/// Options of `umbra agent`.
#[derive(Args, Clone, Debug)]
pub struct AgentArgs {
    /// Take the whole configuration from standard input, as `umbra team` gives it to its
    /// agents (docs/team.md), and end when standard input closes.
    #[arg(long, exclusive = true)]
    pub launched: bool,
    /// The UAV this agent flies (its name in the scenario).
    #[arg(long, required_unless_present = "launched")]
    pub uav: Option<String>,
    /// The team file: every agent's address and the ground station's (docs/team.md).
    #[arg(long, value_name = "FILE", required_unless_present = "launched")]
    pub team: Option<PathBuf>,
    /// Wall-clock time of mission time 0, ms since the Unix epoch (the same for every agent).
    #[arg(long, value_name = "MS", allow_negative_numbers = true, required_unless_present = "launched")]
    pub start_unix_ms: Option<u64>,
    /// The mission's signing key, the same file for every agent: 64 hex digits (or 32 bytes),
    /// readable by its owner only (mode 0600).
    #[arg(long, value_name = "FILE", required_unless_present = "launched")]
    pub key: Option<PathBuf>,
    /// The log file (JSON lines) [default: agent-<uav>.jsonl].
    #[arg(long, value_name = "FILE")]
    pub log: Option<PathBuf>,
    /// This UAV's vehicle behind MAVLink (`udpin:ADDR:PORT` or `udpout:ADDR:PORT`, system id 1),
    /// flown on the wall clock; the scenario must say `[execution] replan_from = "plan"`.
    #[arg(long, value_name = "URL")]
    pub vehicle: Option<String>,
    #[command(flatten)]
    pub net: NetArgs,
}

/// `umbra agent SCENARIO --uav NAME --team FILE --start-unix-ms MS --key FILE`, or
/// `umbra agent --launched` (configured over standard input by `umbra team`).
pub fn agent(path: Option<&Path>, args: &AgentArgs) -> Result<()> {
    if args.launched {
        let mut out = std::io::stdout();
        return umbra_team::setup::run_launched(std::io::BufReader::new(std::io::stdin()), &mut out)
            .map_err(team_error);
    }
    let (Some(path), Some(name), Some(team_path), Some(start_unix_ms), Some(key_path)) =
        (path, &args.uav, &args.team, args.start_unix_ms, &args.key)
    else {
        return Err(bad("umbra agent: SCENARIO, --uav, --team, --start-unix-ms and --key are required"));
    };
    let (scenario, time_scale, faults) = args.net.load_allowing_mavlink(path, args.vehicle.is_some())?;
    if args.vehicle.is_some() && scenario.execution.replan_from != umbra::scenario::ReplanFrom::Plan {
        return Err(bad("--vehicle: key `execution.replan_from` must be \"plan\" (docs/team.md)"));
    }
    let uav =
        scenario.uav_index(name).ok_or_else(|| bad(format!("--uav: `{name}` is not a UAV of {}", path.display())))?;
    let key = Key::read_file(key_path).map_err(team_error)?;
    let text = umbra_team::launcher::read(team_path).map_err(team_error)?;
    let team = umbra_team::teamfile::TeamFile::parse(&text, &scenario)
        .map_err(|e| bad(format!("{}: {e}", team_path.display())))?;
    let log = args.log.clone().unwrap_or_else(|| {
        PathBuf::from(format!("agent-{}.jsonl", umbra::format::names::uav_file_stems(&scenario)[uav]))
    });
    let socket = umbra_team::agent::bind(&team, uav, name).map_err(team_error)?;
    let cfg = umbra_team::agent::AgentConfig {
        scenario,
        uav,
        team,
        start_unix_ms,
        time_scale,
        faults,
        log,
        threads: args.net.threads.unwrap_or(1),
        repeats: args.net.repeats.unwrap_or(usize::MAX),
        key,
        // Teammates started by hand may have begun a little earlier: the signing
        // specification's minute (6·10⁶ units of 10 µs) for a stream's first frame.
        not_before: umbra_team::signing::timestamp_now().saturating_sub(6_000_000),
        vehicle: args.vehicle.clone(),
    };
    static STOP: AtomicBool = AtomicBool::new(false);
    umbra_team::agent::run(&cfg, &socket, &STOP).map_err(team_error)
}

/// Options of `umbra team`.
#[derive(Args, Clone, Debug)]
pub struct TeamArgs {
    /// Output directory [default: out/<scenario name>-team].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Where every agent also sends its stream, `IP:PORT`, or `none` [default 127.0.0.1:14550].
    #[arg(long, value_name = "ADDR")]
    pub ground_station: Option<String>,
    /// Kill (SIGKILL) one agent in the middle of an interval, `UAV@INTERVAL` (fault injection).
    #[arg(long, value_name = "UAV@K")]
    pub kill: Option<String>,
    /// Sign every datagram with the key in FILE (64 hex digits or 32 bytes, mode 0600), e.g.
    /// to give it to a ground station that checks signatures [default: a fresh random key per
    /// mission, never written anywhere].
    #[arg(long, value_name = "FILE")]
    pub key: Option<PathBuf>,
    #[command(flatten)]
    pub net: NetArgs,
    /// Exit with status 4 when the merged mission breaks any constraint, at slots or between
    /// them (after writing the outputs as usual).
    #[arg(long)]
    pub strict: bool,
    /// Give every agent its own vehicle behind MAVLink, paced by the wall clock: `jsbsim`
    /// starts tools/vehicles/jsbsim_vehicle.py once per UAV, run by `$UMBRA_PYTHON` (default
    /// python3) from `$UMBRA_JSBSIM_VEHICLE` or ./tools/vehicles. Needs `[origin]` and
    /// `[execution] replan_from = "plan"` (docs/team.md).
    #[arg(long, value_name = "jsbsim")]
    pub vehicles: Option<String>,
}

/// The JSBSim vehicle program for one agent of `scenario` at `time_scale`.
fn jsbsim_vehicle(scenario: &Scenario, time_scale: f64) -> Result<umbra_team::launcher::VehicleProgram> {
    let Some(origin) = scenario.origin else {
        return Err(bad(
            "--vehicles: the scenario needs an [origin] table: vehicles fly in latitude, longitude and altitude",
        ));
    };
    if scenario.execution.replan_from != umbra::scenario::ReplanFrom::Plan {
        return Err(bad(
            "--vehicles: key `execution.replan_from` must be \"plan\": an agent with its own vehicle plans from its plans' end states (docs/team.md)",
        ));
    }
    let script = match std::env::var_os("UMBRA_JSBSIM_VEHICLE") {
        Some(p) => PathBuf::from(p),
        None => PathBuf::from("tools/vehicles/jsbsim_vehicle.py"),
    };
    if !script.is_file() {
        return Err(bad(format!(
            "--vehicles jsbsim: no vehicle program at {} (run from the repository, or set UMBRA_JSBSIM_VEHICLE)",
            script.display()
        )));
    }
    let python = std::env::var_os("UMBRA_PYTHON").unwrap_or_else(|| "python3".into());
    let args: Vec<std::ffi::OsString> = vec![
        script.into_os_string(),
        "--uavs".into(),
        "1".into(),
        "--realtime".into(),
        "--time-scale".into(),
        time_scale.to_string().into(),
        "--geoid-height-m".into(),
        origin.geoid_height_m.to_string().into(),
        "--idle-timeout-s".into(),
        "30".into(),
    ];
    Ok(umbra_team::launcher::VehicleProgram { program: PathBuf::from(python), args })
}

/// `umbra team SCENARIO`.
pub fn team(path: &Path, args: &TeamArgs) -> Result<()> {
    let (mut scenario, time_scale, faults) = args.net.load_allowing_mavlink(path, args.vehicles.is_some())?;
    let vehicles = match args.vehicles.as_deref().map(str::trim) {
        None => None,
        Some("jsbsim") => {
            scenario.execution.kind = ExecutionKind::Mavlink;
            Some(jsbsim_vehicle(&scenario, time_scale)?)
        }
        Some(other) => return Err(bad(format!("--vehicles: `{other}`: expected jsbsim"))),
    };
    let n = scenario.uavs.len();
    let ground_station = match args.ground_station.as_deref().map(str::trim) {
        None => Some("127.0.0.1:14550".parse()?),
        Some("none") => None,
        Some(a) => Some(a.parse().map_err(|_| bad(format!("--ground-station: `{a}` is not IP:PORT or none")))?),
    };
    let kill = match &args.kill {
        None => None,
        Some(spec) => {
            let (name, k) =
                spec.split_once('@').ok_or_else(|| bad(format!("--kill: `{spec}`: expected UAV@INTERVAL")))?;
            let i = scenario.uav_index(name).ok_or_else(|| bad(format!("--kill: `{name}` is not a UAV")))?;
            let k: usize = k
                .parse()
                .ok()
                .filter(|k| *k < scenario.mission.intervals)
                .ok_or_else(|| bad(format!("--kill: `{k}`: an interval in 0..{}", scenario.mission.intervals)))?;
            Some((i, k))
        }
    };
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let threads = args.net.threads.unwrap_or((cores / n).max(1));
    if threads == 0 {
        return Err(bad("--threads: must be at least 1"));
    }
    let key = match &args.key {
        Some(path) => Key::read_file(path).map_err(team_error)?,
        None => Key::random().map_err(team_error)?,
    };
    let out = out_dir(&args.out, &format!("{}-team", scenario.name));
    crate::output::remove_stale_staging(&out);
    let staged = Staged::new(&out)?;
    static INTERRUPTED: AtomicBool = AtomicBool::new(false);
    let _ = ctrlc_handler(&INTERRUPTED);
    let cfg = umbra_team::launcher::LaunchConfig {
        scenario: scenario.clone(),
        // `umbra agent --launched` reads its whole configuration from standard input.
        agent: umbra_team::setup::AgentProgram {
            program: std::env::current_exe()?,
            args: vec!["agent".into(), "--launched".into()],
        },
        dir: staged.path(""),
        time_scale,
        faults,
        ground_station,
        threads,
        kill,
        repeats: args.net.repeats,
        progress: true,
        key,
        remove_if_orphaned: true,
        vehicles,
    };
    eprintln!(
        "{}: {n} agents, time scale {time_scale}, loss {}, delay {} ms ± {} ms, {} acceptance",
        scenario.name,
        faults.loss,
        faults.delay_ms,
        faults.jitter_ms,
        scenario.planner.rrt.acceptance.name()
    );
    let launched = umbra_team::launcher::launch(&cfg, &INTERRUPTED).map_err(team_error)?;
    let start = scenario.start_states();
    let turns = match umbra::plan::Rrt::new(&scenario) {
        Ok(r) => r.initial_memory(&umbra::IntervalProblem::new(&scenario, &start, 0)?)?.turns,
        Err(_) => Vec::new(),
    };
    let merged = umbra_team::merge::merge(&scenario, &launched.logs, &turns).map_err(team_error)?;
    let extra = serde_json::json!({
        "time_scale": time_scale, "loss": faults.loss, "delay_ms": faults.delay_ms, "jitter_ms": faults.jitter_ms,
        "fault_seed": faults.seed, "acceptance": scenario.planner.rrt.acceptance.name(),
        "signing_key": if args.key.is_some() { "from --key" } else { "random, this mission only" },
        "threads_per_agent": threads, "repeats": args.net.repeats.unwrap_or(scenario.mission.slots), "wall_s": launched.wall_s,
        "exits": launched.exits.iter().zip(&scenario.uavs).map(|(e, u)| serde_json::json!({"uav": u.name, "code": e})).collect::<Vec<_>>(),
    });
    for (name, bytes) in umbra_team::merge::files(&scenario, &merged, extra).map_err(team_error)? {
        staged.write(name, bytes)?;
    }
    staged.write("resources.csv", umbra_team::launcher::resources_csv(&scenario, &launched.resources))?;
    let eval = umbra::evaluate(&scenario, &merged.record.trajectory)?;
    let out = staged.commit()?;
    super::run::print_figures(&scenario, &eval, None);
    let summary = umbra_team::merge::team_summary(&scenario, &merged, serde_json::json!({}));
    outln!(
        "  team: agreement {:.3}, {} fallbacks in {} intervals, {} deadline misses, {:.0} bytes per UAV per slot",
        summary["agreement_ratio"].as_f64().unwrap_or(0.0),
        summary["fallbacks"],
        summary["fallback_intervals"],
        summary["deadline_misses"],
        summary["bytes_per_uav_per_slot"].as_f64().unwrap_or(0.0)
    );
    for d in summary["dead"].as_array().into_iter().flatten() {
        outln!("  {} stopped at step {}: assumed to loiter its last certified circle", d["uav"], d["from_step"]);
    }
    let outage = if scenario.eavesdropping.criterion.outage_max().is_some() { "outage.csv, " } else { "" };
    let track = if merged.record.track.is_some() { "track.csv, " } else { "" };
    outln!(
        "  wrote {}/{{trajectory.csv, {track}metrics.json, intervals.csv, {outage}team.csv, resources.csv, scenario.toml, team.toml, agents/}}",
        out.display()
    );
    let between = umbra::evaluate::continuous::evaluate_record(&scenario, &merged.record)?;
    crate::strict::check(args.strict, "umbra team", &scenario, &eval, Some(&between))
}

/// Sets `flag` on Ctrl-C, SIGTERM or SIGHUP (once per process).
fn ctrlc_handler(flag: &'static AtomicBool) -> Result<(), ctrlc::Error> {
    ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed))
}
