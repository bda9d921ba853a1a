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
use umbra::scenario::{ExecutionKind, PlannerKind};
use umbra_team::faults::FaultConfig;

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
    fn load(&self, path: &Path) -> Result<(Scenario, f64, FaultConfig)> {
        let mut s = self.scenario.load(Some(path))?;
        if s.execution.kind == ExecutionKind::Mavlink {
            return Err(bad("--execution mavlink: agents fly their own vehicle in-process (ideal or flight)"));
        }
        match self.acceptance.as_deref().map(str::trim) {
            None | Some("robust") => s.planner.robust = s.planner.kind == PlannerKind::Rrt,
            Some("plain") => s.planner.robust = false,
            Some(other) => return Err(bad(format!("--acceptance: `{other}`: expected robust or plain"))),
        }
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
        faults.validate().map_err(bad)?;
        if self.repeats == Some(0) {
            return Err(bad("--repeats: must be at least 1"));
        }
        Ok((s, scale, faults))
    }
}

/// Options of `umbra agent`.
#[derive(Args, Clone, Debug)]
pub struct AgentArgs {
    /// The UAV this agent flies (its name in the scenario).
    #[arg(long)]
    pub uav: String,
    /// The team file: every agent's address and the ground station's (docs/team.md).
    #[arg(long, value_name = "FILE")]
    pub team: PathBuf,
    /// Wall-clock time of mission time 0, ms since the Unix epoch (the same for every agent).
    #[arg(long, value_name = "MS", allow_negative_numbers = true)]
    pub start_unix_ms: u64,
    /// The log file (JSON lines) [default: agent-<uav>.jsonl].
    #[arg(long, value_name = "FILE")]
    pub log: Option<PathBuf>,
    /// End when standard input closes (the launcher is gone).
    #[arg(long)]
    pub watch_stdin: bool,
    #[command(flatten)]
    pub net: NetArgs,
}

/// `umbra agent SCENARIO --uav NAME --team FILE --start-unix-ms MS`.
pub fn agent(path: &Path, args: &AgentArgs) -> Result<()> {
    let (scenario, time_scale, faults) = args.net.load(path)?;
    let uav = scenario
        .uav_index(&args.uav)
        .ok_or_else(|| bad(format!("--uav: `{}` is not a UAV of {}", args.uav, path.display())))?;
    let text = umbra_team::launcher::read(&args.team).map_err(bad)?;
    let team = umbra_team::teamfile::TeamFile::parse(&text, &scenario)
        .map_err(|e| bad(format!("{}: {e}", args.team.display())))?;
    let log =
        args.log.clone().unwrap_or_else(|| PathBuf::from(format!("agent-{}.jsonl", umbra_team::file_name(&args.uav))));
    let cfg = umbra_team::agent::AgentConfig {
        scenario,
        uav,
        team,
        start_unix_ms: args.start_unix_ms,
        time_scale,
        faults,
        log,
        threads: args.net.threads.unwrap_or(1),
        repeats: args.net.repeats.unwrap_or(usize::MAX),
    };
    static STOP: AtomicBool = AtomicBool::new(false);
    if args.watch_stdin {
        std::thread::spawn(|| {
            let mut sink = Vec::new();
            let _ = std::io::Read::read_to_end(&mut std::io::stdin(), &mut sink);
            STOP.store(true, Ordering::Relaxed);
        });
    }
    umbra_team::agent::run(&cfg, &STOP).map_err(anyhow::Error::msg)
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
    #[command(flatten)]
    pub net: NetArgs,
}

/// `umbra team SCENARIO`.
pub fn team(path: &Path, args: &TeamArgs) -> Result<()> {
    let (scenario, time_scale, faults) = args.net.load(path)?;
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
    let out = out_dir(&args.out, &format!("{}-team", scenario.name));
    let staged = Staged::new(&out)?;
    static INTERRUPTED: AtomicBool = AtomicBool::new(false);
    let _ = ctrlc_handler(&INTERRUPTED);
    let cfg = umbra_team::launcher::LaunchConfig {
        scenario: scenario.clone(),
        exe: std::env::current_exe()?,
        dir: staged.path(""),
        time_scale,
        faults,
        ground_station,
        threads,
        kill,
        repeats: args.net.repeats,
        progress: true,
    };
    eprintln!(
        "{}: {n} agents, time scale {time_scale}, loss {}, delay {} ms ± {} ms, {} acceptance",
        scenario.name,
        faults.loss,
        faults.delay_ms,
        faults.jitter_ms,
        if scenario.planner.robust { "robust" } else { "plain" }
    );
    let launched = umbra_team::launcher::launch(&cfg, &INTERRUPTED).map_err(anyhow::Error::msg)?;
    let start = scenario.start_states();
    let turns = match umbra::plan::Rrt::new(&scenario) {
        Ok(r) => r.initial_memory(&umbra::IntervalProblem::new(&scenario, &start, 0)).turns,
        Err(_) => Vec::new(),
    };
    let merged = umbra_team::merge::merge(&scenario, &launched.logs, &turns).map_err(anyhow::Error::msg)?;
    let extra = serde_json::json!({
        "time_scale": time_scale, "loss": faults.loss, "delay_ms": faults.delay_ms, "jitter_ms": faults.jitter_ms,
        "fault_seed": faults.seed, "acceptance": if scenario.planner.robust { "robust" } else { "plain" },
        "threads_per_agent": threads, "repeats": args.net.repeats.unwrap_or(scenario.mission.slots), "wall_s": launched.wall_s,
        "exits": launched.exits.iter().zip(&scenario.uavs).map(|(e, u)| serde_json::json!({"uav": u.name, "code": e})).collect::<Vec<_>>(),
    });
    for (name, bytes) in umbra_team::merge::files(&scenario, &merged, extra).map_err(anyhow::Error::msg)? {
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
    outln!(
        "  wrote {}/{{trajectory.csv, metrics.json, intervals.csv, team.csv, resources.csv, scenario.toml, team.toml, agents/}}",
        out.display()
    );
    Ok(())
}

/// Sets `flag` on Ctrl-C (once per process).
fn ctrlc_handler(flag: &'static AtomicBool) -> Result<(), ctrlc::Error> {
    ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed))
}
