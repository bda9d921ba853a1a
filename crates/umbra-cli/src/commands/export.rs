//! `umbra export` (and `umbra run --export`): a run's mission files for field tools —
//! QGroundControl plans, MAVLink waypoint files, KML, GeoJSON (docs/field.md).

use crate::input::{bad, read_text};
use crate::output::Staged;
use anyhow::Result;
use clap::Args;
use std::path::{Path, PathBuf};
use umbra::format::export::{self, ExportFormat, GeoRun, Style};
use umbra::mission::Trajectory;
use umbra::{Evaluation, Scenario};

/// Options of `umbra export`.
#[derive(Args, Clone, Debug)]
pub struct ExportArgs {
    /// A directory written by `umbra run` (its scenario.toml and trajectory.csv are read).
    pub run_dir: PathBuf,
    /// `all`, or a comma-separated list of: qgc (QGroundControl .plan per UAV), wpl ("QGC WPL
    /// 110" per UAV), kml (Google Earth), geojson (RFC 7946).
    #[arg(long, default_value = "all", value_name = "all|qgc,wpl,kml,geojson")]
    pub format: String,
    /// Output directory [default: RUN_DIR/export]; replaced whole.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Parses `--format` / `--export`.
pub fn formats(list: &str, flag: &str) -> Result<Vec<ExportFormat>> {
    ExportFormat::parse_list(list).map_err(|e| bad(format!("{flag}: {e}")))
}

/// The report's colours, so that a map and the report's figures agree.
pub fn style(scenario: &Scenario) -> Style {
    use umbra_plot::{node_color, uav_color};
    Style {
        uav_rgb: (0..scenario.uavs.len()).map(uav_color).map(|c| [c.0, c.1, c.2]).collect(),
        node_rgb: (0..scenario.nodes.len()).map(node_color).map(|c| [c.0, c.1, c.2]).collect(),
    }
}

/// An error unless the scenario can be exported (it has an `[origin]`); `what` names where
/// the scenario came from.
pub fn require_origin(scenario: &Scenario, what: &str) -> Result<()> {
    if scenario.origin.is_none() {
        return Err(bad(format!("{what}: key `origin`: {}", export::ExportError::NoOrigin)));
    }
    Ok(())
}

/// Writes the exports of a flown mission into `staged` under `prefix` (e.g. `export/`);
/// returns the files' paths. A moving obstacle is exported where it is at mission time 0,
/// with a warning on stderr.
pub fn write(
    staged: &Staged,
    prefix: &str,
    scenario: &Scenario,
    trajectory: &Trajectory,
    eval: &Evaluation,
    formats: &[ExportFormat],
) -> Result<Vec<String>> {
    let run = GeoRun::new(scenario, trajectory, eval).map_err(|e| bad(e.to_string()))?;
    for note in run.notes() {
        eprintln!("warning: {note}");
    }
    let files = export::export(&run, formats, &style(scenario));
    let mut names = Vec::with_capacity(files.len());
    for f in files {
        let path = format!("{prefix}{}", f.path);
        staged.write(&path, &f.bytes)?;
        names.push(path);
    }
    Ok(names)
}

/// `umbra export RUN_DIR`.
pub fn export(args: &ExportArgs) -> Result<()> {
    let formats = formats(&args.format, "--format")?;
    let dir = &args.run_dir;
    let scenario_path = dir.join("scenario.toml");
    let text = read_text(&scenario_path)?;
    let scenario = Scenario::from_toml_str(&text).map_err(|e| bad(format!("{}: {e}", scenario_path.display())))?;
    require_origin(&scenario, &scenario_path.display().to_string())?;
    let trajectory = read_trajectory(&dir.join("trajectory.csv"), &scenario)?;
    let eval = umbra::evaluate(&scenario, &trajectory).map_err(|e| bad(format!("{}: {e}", dir.display())))?;
    let out = args.out.clone().unwrap_or_else(|| dir.join("export"));
    let staged = Staged::new(&out)?;
    let names = write(&staged, "", &scenario, &trajectory, &eval, &formats)?;
    let out = staged.commit()?;
    outln!(
        "{} · {} UAVs, {} steps, origin {}",
        scenario.name,
        scenario.uavs.len(),
        trajectory.steps(),
        origin_text(&scenario)
    );
    outln!("  wrote {}/{{{}}}", out.display(), names.join(", "));
    Ok(())
}

/// The origin as text, with its datum.
pub fn origin_text(s: &Scenario) -> String {
    s.origin.map_or("none".into(), |o| {
        format!("{}° N, {}° E, {} m above mean sea level", o.latitude_deg, o.longitude_deg, o.altitude_m)
    })
}

fn read_trajectory(path: &Path, scenario: &Scenario) -> Result<Trajectory> {
    let bytes = std::fs::read(path).map_err(|e| bad(format!("{}: cannot read: {e}", path.display())))?;
    umbra::format::run::read_trajectory_csv(&bytes, scenario).map_err(|e| bad(format!("{}: {e}", path.display())))
}
