//! One module per subcommand, and the options they share.

pub mod bench;
pub mod check;
pub mod compare;
pub mod export;
pub mod formats;
pub mod generate;
pub mod reproduce;
pub mod run;
pub mod scale;
pub mod shard;
pub mod team;

use crate::input::{bad, read_scenario, set_keys};
use anyhow::Result;
use clap::Args;
use std::path::{Path, PathBuf};
use umbra::Scenario;
use umbra::scenario::disturbances::{self, Disturbance};
use umbra::scenario::params::{self, flag_help};
use umbra::scenario::{ExecutionKind, PlannerKind};

/// How to get the scenario a command works on, and overrides of its keys.
#[derive(Args, Clone, Debug, Default)]
pub struct ScenarioArgs {
    /// Override a scenario key, e.g. `--set planner.samples=1000` or `--set uav[0].speed_mps=25`
    /// (repeatable; the value is TOML; `umbra keys` lists the planner and execution keys).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Seed (overrides `[mission] seed`).
    #[arg(long)]
    pub seed: Option<u64>,
    #[arg(long, help = flag_help(&params::BUDGET_NODES))]
    pub budget_nodes: Option<u64>,
    #[arg(long, help = flag_help(&params::BUDGET_S))]
    pub budget_s: Option<f64>,
    #[arg(long, help = flag_help(&params::MARGIN_DB))]
    pub margin_db: Option<f64>,
    #[arg(long, help = flag_help(&params::MARGIN_M))]
    pub margin_m: Option<f64>,
    #[arg(long, help = flag_help(&params::DEVIATION_M))]
    pub deviation_m: Option<f64>,
    #[command(flatten)]
    pub execution: ExecutionArgs,
}

/// How plans are flown: overrides of the scenario's `[execution]` table (docs/flight.md).
#[derive(Args, Clone, Debug, Default)]
pub struct ExecutionArgs {
    /// How plans are flown: `ideal` ((13) exactly), `flight` (model (1) at a fine step, with
    /// a tracking controller and the disturbances below) or `mavlink` (vehicles behind MAVLink,
    /// `umbra run` only: see --mavlink) (overrides `[execution] kind`).
    #[arg(long, value_name = "ideal|flight|mavlink")]
    pub execution: Option<String>,
    #[arg(long, value_name = "S", allow_negative_numbers = true, help = flag_help(&params::FINE_STEP_S))]
    pub fine_step_s: Option<f64>,
    #[arg(long, value_name = "S", allow_negative_numbers = true, help = flag_help(&params::WIND_MPS))]
    pub wind_mps: Option<f64>,
    #[arg(long, value_name = "D", allow_negative_numbers = true, help = flag_help(&params::WIND_DIR_DEG))]
    pub wind_dir_deg: Option<f64>,
    #[arg(long, value_name = "σ", allow_negative_numbers = true, help = flag_help(&params::GUST_MPS))]
    pub gust_mps: Option<f64>,
    #[arg(long, value_name = "T", allow_negative_numbers = true, help = flag_help(&params::GUST_TAU_S))]
    pub gust_tau_s: Option<f64>,
    #[arg(long, value_name = "σ", allow_negative_numbers = true, help = flag_help(&params::NOISE_M))]
    pub noise_m: Option<f64>,
}

impl ExecutionArgs {
    /// Applies the overrides to a scenario. A disturbance option with an execution other than
    /// `flight` is an error: it would be silently ignored ([`disturbances::check`]).
    pub fn apply(&self, s: &mut Scenario) -> Result<()> {
        let x = &mut s.execution;
        if let Some(name) = &self.execution {
            x.kind = ExecutionKind::from_name(name.trim()).ok_or_else(|| {
                bad(format!("--execution: unknown execution `{name}`; expected one of: {}", ExecutionKind::names()))
            })?;
        }
        let given = [
            (Disturbance::WindMps, self.wind_mps),
            (Disturbance::WindDirDeg, self.wind_dir_deg),
            (Disturbance::GustMps, self.gust_mps),
            (Disturbance::GustTauS, self.gust_tau_s),
            (Disturbance::NoiseM, self.noise_m),
        ];
        for (value, field) in [
            (self.fine_step_s, &mut x.fine_step_s),
            (self.wind_mps, &mut x.wind_mps),
            (self.wind_dir_deg, &mut x.wind_dir_deg),
            (self.gust_mps, &mut x.gust_mps),
            (self.gust_tau_s, &mut x.gust_tau_s),
            (self.noise_m, &mut x.noise_m),
        ] {
            if let Some(v) = value {
                *field = v;
            }
        }
        let given: Vec<Disturbance> = given.iter().filter(|(_, v)| v.is_some()).map(|(d, _)| *d).collect();
        if let disturbances::Check::Error(u) = disturbances::check(x, &given) {
            return Err(bad(format!(
                "--{}: has no effect with execution `{}`; add --execution flight (or set [execution] kind = \"flight\")",
                u.disturbance.key().replace('_', "-"),
                u.kind
            )));
        }
        Ok(())
    }
}

impl ScenarioArgs {
    /// Loads `path` (or the built-in demo when `None`), applies the overrides, and prints the
    /// result's warnings ([`Scenario::warnings`]) on stderr, with the file's line where the key
    /// comes from the file.
    pub fn load(&self, path: Option<&Path>) -> Result<Scenario> {
        let (s, in_file) = match path {
            Some(p) => read_scenario(p)?,
            None => (
                Scenario::from_toml_str(umbra::scenarios::CASE6).map_err(|e| anyhow::anyhow!("built-in demo: {e}"))?,
                Vec::new(),
            ),
        };
        let s = self.apply(s)?;
        for mut w in s.warnings() {
            match (path, in_file.iter().find(|f| f.key == w.key)) {
                (Some(p), Some(f)) => {
                    w.line = f.line;
                    eprintln!("warning: {}: {w}", p.display());
                }
                _ => eprintln!("warning: {w}"),
            }
        }
        Ok(s)
    }

    /// [`ScenarioArgs::load`] for commands that fly many missions in-process (`compare`,
    /// `sweep`): an execution over MAVLink is refused, since only `umbra run` has vehicles.
    pub fn load_in_process(&self, path: Option<&Path>) -> Result<Scenario> {
        let s = self.load(path)?;
        if s.execution.kind == ExecutionKind::Mavlink {
            return Err(bad(
                "execution `mavlink`: only `umbra run` flies vehicles over MAVLink (--mavlink); compare and sweep fly ideal or flight",
            ));
        }
        Ok(s)
    }

    /// Applies the overrides to a scenario.
    pub fn apply(&self, mut s: Scenario) -> Result<Scenario> {
        if !self.set.is_empty() {
            s = set_keys(&s, &self.set)?;
        }
        if let Some(seed) = self.seed {
            s.mission.seed = seed;
        }
        if let Some(n) = self.budget_nodes {
            s.planner.search.budget_nodes = n;
        }
        if let Some(b) = self.budget_s {
            s.planner.search.budget_s = Some(b);
        }
        if let Some(m) = self.margin_db {
            s.planner.margin_db = m;
        }
        if let Some(m) = self.margin_m {
            s.planner.margin_m = m;
        }
        if let Some(d) = self.deviation_m {
            s.planner.rrt.deviation_m = d;
        }
        self.execution.apply(&mut s)?;
        s.validate().map_err(|e| bad(format!("after overrides: {e}")))?;
        Ok(s)
    }
}

/// Parses a planner name ([`umbra::experiment::planner_kind`]).
pub fn planner_kind(name: &str, flag: &str) -> Result<PlannerKind> {
    umbra::experiment::planner_kind(name).map_err(|e| bad(format!("{flag}: {e}")))
}

/// Parses a comma-separated list of planner names, each at most once
/// ([`umbra::experiment::planner_list`]).
pub fn planner_list(list: &str, flag: &str) -> Result<Vec<PlannerKind>> {
    umbra::experiment::planner_list(list).map_err(|e| bad(format!("{flag}: {e}")))
}

/// The help text of a planner option: every built-in planner with its summary.
pub fn planners_help() -> String {
    let list: Vec<String> = PlannerKind::ALL.iter().map(|k| format!("{} ({})", k.name(), k.summary())).collect();
    format!("Planners, comma-separated, each at most once: {}", list.join("; "))
}

/// The help text of `--planner`.
pub fn planner_help() -> String {
    format!("Planner to fly (overrides `[planner] kind`): {}", PlannerKind::names())
}

/// The CPU, core count and OS, for reports.
pub fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!("{cpu}, {cores} logical cores, {} {}", std::env::consts::OS, std::env::consts::ARCH)
}

/// Writes `bytes` to `path` whole or not at all: to a temporary file beside it, then renamed.
pub fn write_atomically(path: &std::path::Path, bytes: &[u8]) -> Result<()> {
    use anyhow::Context;
    let ext = path.extension().map_or(String::new(), |e| format!("{}.", e.to_string_lossy()));
    let tmp = path.with_extension(format!("{ext}umbra-tmp"));
    std::fs::write(&tmp, bytes).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))
}

/// Runs `f` on a rayon pool of `threads` workers (all cores when `None`).
pub fn with_threads<T: Send>(threads: Option<usize>, flag: &str, f: impl FnOnce() -> T + Send) -> Result<T> {
    match threads {
        None => Ok(f()),
        Some(0) => Err(bad(format!("{flag}: must be at least 1"))),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(n).build()?;
            Ok(pool.install(f))
        }
    }
}

/// The output directory: `--out`, or `out/<default>`.
pub fn out_dir(out: &Option<PathBuf>, default: &str) -> PathBuf {
    out.clone().unwrap_or_else(|| PathBuf::from("out").join(default))
}
