//! `umbra`: plan, fly and evaluate covert eavesdropping missions from scenario files.
//!
//! The binary is thin: it parses arguments, reads and writes files, and calls the
//! `umbra` library. Exit codes: 0 success, 2 bad input (arguments, scenario, trajectory
//! files), 3 `umbra check` proved the scenario infeasible, 4 a `--strict` run or evaluation
//! broke a constraint (its outputs are written), 1 anything else (for example a disk that
//! cannot be written).

/// `outln!` that ends the process quietly (exit 0) when stdout is a closed pipe
/// (`umbra check … | head -1`), as a Unix filter should, instead of panicking.
macro_rules! outln {
    ($($arg:tt)*) => { $crate::output::print_out(format_args!("{}\n", format_args!($($arg)*))) };
}

/// `print!` with the same handling of a closed pipe as [`outln!`].
macro_rules! out {
    ($($arg:tt)*) => { $crate::output::print_out(format_args!($($arg)*)) };
}

mod commands;
mod input;
mod output;
mod progress;
mod report;
mod strict;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// Trajectory planning for covert, collaborative UAV eavesdropping (Huang, Savkin & Ni,
/// IEEE TVT 2021).
#[derive(Parser)]
#[command(name = "umbra", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Plan and fly a scenario; write trajectory.csv, metrics.json, intervals.csv, timing.json.
    Run {
        /// The scenario file (TOML).
        scenario: PathBuf,
        #[command(flatten)]
        run: commands::run::RunArgs,
    },
    /// Fly the built-in demo (the paper's Case 6) and write the same outputs as `run`.
    Demo {
        #[command(flatten)]
        run: commands::run::RunArgs,
    },
    /// Fly several planners many times on one scenario; Table II-like statistics.
    Compare {
        /// The scenario file (TOML).
        scenario: PathBuf,
        #[command(flatten)]
        compare: commands::compare::CompareArgs,
    },
    /// `compare` for each value of one parameter (Fig. 12-like curves).
    Sweep {
        /// The scenario file (TOML).
        scenario: PathBuf,
        #[command(flatten)]
        sweep: commands::compare::SweepArgs,
    },
    /// Combine the outputs of `compare` or `sweep` run with `--shard K/N` into one experiment's
    /// tables, byte for byte those of the unsharded run.
    Merge {
        #[command(flatten)]
        merge: commands::shard::MergeArgs,
    },
    /// Rerun the paper's experiments (Tables II–IV, Figs. 3 and 12) beside its published figures.
    Reproduce {
        #[command(flatten)]
        reproduce: commands::reproduce::ReproduceArgs,
    },
    /// Write a scenario derived from a base: another team size, node count or keys.
    Generate {
        #[command(flatten)]
        generate: commands::generate::GenerateArgs,
    },
    /// Time the planners on the paper's cases beside Table III, and tree growth against its floor.
    Bench {
        #[command(flatten)]
        bench: commands::bench::BenchArgs,
    },
    /// Validate a scenario and describe it; exit 3 when it is provably infeasible.
    Check {
        /// The scenario file (TOML).
        scenario: PathBuf,
    },
    /// Write a run's mission for field tools: QGroundControl plans, MAVLink waypoint files, KML,
    /// GeoJSON (the scenario needs an [origin]).
    Export {
        #[command(flatten)]
        export: commands::export::ExportArgs,
    },
    /// One UAV's onboard loop: plan for the whole team from the team's boundary states over
    /// MAVLink 2 (UDP), fly its own path (docs/team.md).
    Agent {
        /// The scenario file (TOML).
        #[arg(required_unless_present = "launched")]
        scenario: Option<PathBuf>,
        #[command(flatten)]
        agent: commands::team::AgentArgs,
    },
    /// Fly a scenario as a team: one `umbra agent` process per UAV on loopback, with seeded
    /// loss, delay and jitter; writes the run's outputs and team.csv.
    Team {
        /// The scenario file (TOML).
        scenario: PathBuf,
        #[command(flatten)]
        team: commands::team::TeamArgs,
    },
    /// Recompute every metric of a recorded trajectory.csv against a scenario, and name every
    /// broken constraint.
    Evaluate {
        /// The scenario file (TOML).
        scenario: PathBuf,
        /// A trajectory.csv, as `umbra run` writes it (or any tool writing that header).
        trajectory: PathBuf,
        /// Print metrics.json (with the listed violations) instead of the summary.
        #[arg(long)]
        json: bool,
        /// Exit with status 4 when any constraint is broken, at slots or between them
        /// (after printing the figures).
        #[arg(long)]
        strict: bool,
        /// How far each recorded position may be from the one flown, m: a step is a move of
        /// (13) within twice this, step 0 the start within it (0.01 covers coordinates rounded
        /// to centimetres).
        #[arg(long, value_name = "M", default_value_t = umbra::evaluate::DEFAULT_POSITION_TOLERANCE_M, allow_negative_numbers = true)]
        tolerance_m: f64,
    },
    /// List every `[planner]` and `[execution]` key: symbol, unit, range, default and meaning
    /// (the table of README.md, from the library's declaration).
    Keys,
    /// List every file Umbra writes: CSV columns with their kinds (number, integer, word,
    /// boolean; which may be empty), the JSON keys that may be null (the library's declarations).
    Formats {
        /// Print the declarations as JSON (what tools/check_outputs.py reads).
        #[arg(long)]
        json: bool,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if !matches!(cli.command, Command::Team { .. } | Command::Agent { .. }) {
        output::clean_up_on_interrupt();
    }
    let result = match cli.command {
        Command::Run { scenario, run } => commands::run::run(Some(&scenario), &run),
        Command::Demo { run } => commands::run::run(None, &run),
        Command::Compare { scenario, compare } => commands::compare::compare(&scenario, &compare),
        Command::Sweep { scenario, sweep } => commands::compare::sweep(&scenario, &sweep),
        Command::Merge { merge } => commands::shard::merge(&merge),
        Command::Reproduce { reproduce } => commands::reproduce::reproduce(&reproduce),
        Command::Generate { generate } => {
            // Shell-quoted, so the file's first line reruns the command that made it.
            let line: Vec<String> = std::env::args().skip(1).collect();
            let line = shlex::try_join(line.iter().map(String::as_str)).unwrap_or_else(|_| line.join(" "));
            commands::generate::generate(&generate, &format!("umbra {line}"))
        }
        Command::Bench { bench } => commands::bench::bench(&bench),
        Command::Export { export } => commands::export::export(&export),
        Command::Agent { scenario, agent } => commands::team::agent(scenario.as_deref(), &agent),
        Command::Team { scenario, team } => commands::team::team(&scenario, &team),
        Command::Check { scenario } => commands::check::check(&scenario),
        Command::Keys => {
            print!("{}", umbra::scenario::params::markdown_table());
            Ok(())
        }
        Command::Formats { json } => commands::formats::formats(json),
        Command::Evaluate { scenario, trajectory, json, strict, tolerance_m } => commands::check::evaluate(
            &scenario,
            &trajectory,
            &commands::check::EvaluateArgs { json, strict, tolerance_m },
        ),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) if err.downcast_ref::<commands::check::ProvenInfeasible>().is_some() => {
            eprintln!("{err}");
            ExitCode::from(3)
        }
        Err(err) if err.downcast_ref::<strict::ConstraintsViolated>().is_some() => {
            eprintln!("{err}");
            ExitCode::from(4)
        }
        Err(err) => {
            eprintln!("error: {err:#}");
            if err.downcast_ref::<input::BadInput>().is_some() { ExitCode::from(2) } else { ExitCode::from(1) }
        }
    }
}
