//! `--shard K/N|auto` of `compare` and `sweep`, and `umbra merge`, which puts the shards back
//! together (umbra::format::shard).

use crate::input::bad;
use crate::output::Staged;
use anyhow::Result;
use clap::Args;
use std::collections::BTreeMap;
use std::path::PathBuf;
use umbra::experiment::Shard;
use umbra::format::shard::{ShardInput, ShardManifest, merge as merge_shards};

/// The shard `--shard` names: `K/N`, or `auto` for a Slurm job-array task
/// (`SLURM_ARRAY_TASK_ID`, `SLURM_ARRAY_TASK_COUNT`); the whole experiment when `None`.
/// Every shard must hold at least one of `runs` runs.
pub fn resolve(arg: Option<&str>, runs: usize) -> Result<Shard> {
    let shard = match arg.map(str::trim) {
        None => return Ok(Shard::WHOLE),
        Some("auto") => Shard::from_slurm(|k| std::env::var(k).ok()),
        Some(text) => text.parse(),
    }
    .map_err(|e| bad(format!("--shard: {e}")))?;
    shard.fits(runs).map_err(|e| bad(format!("--shard: {e}")))?;
    Ok(shard)
}

/// Options of `merge`.
#[derive(Args, Clone, Debug)]
pub struct MergeArgs {
    /// The shards' output directories (of `compare` or `sweep` with `--shard`), in any order.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
}

/// `umbra merge`.
pub fn merge(args: &MergeArgs) -> Result<()> {
    let staged = Staged::new(&args.out)?;
    let mut shards = Vec::with_capacity(args.dirs.len());
    for dir in &args.dirs {
        let read = |name: &str| {
            let path = dir.join(name);
            std::fs::read(&path).map_err(|e| bad(format!("{}: cannot read: {e}", path.display())))
        };
        let manifest = ShardManifest::from_json(&read("shard.json")?)
            .map_err(|e| bad(format!("{}: {e} (is it the output of --shard?)", dir.display())))?;
        let files = manifest.inputs().iter().map(|n| Ok((n.clone(), read(n)?))).collect::<Result<BTreeMap<_, _>>>()?;
        shards.push(ShardInput { source: dir.display().to_string(), manifest, files });
    }
    let merged = merge_shards(&shards).map_err(|e| bad(format!("merge: {e}")))?;
    let m = &shards[0].manifest;
    for (name, bytes) in &merged {
        staged.write(name, bytes)?;
    }
    let sources: Vec<serde_json::Value> = shards
        .iter()
        .map(|s| serde_json::json!({ "dir": s.source, "shard": format!("{}/{}", s.manifest.index, s.manifest.count) }))
        .collect();
    let json = serde_json::json!({ "umbra_version": m.umbra_version, "command": m.command, "scenario": m.scenario,
        "planners": m.planners, "runs": m.runs, "shards": sources });
    staged.write("merged.json", serde_json::to_string_pretty(&json)? + "\n")?;
    let out = staged.commit()?;
    let names: Vec<&str> = merged.iter().map(|(n, _)| n.as_str()).filter(|n| !n.starts_with("points/")).collect();
    outln!(
        "merged {} shards of {} ({} runs of {}) into {}/{{{}, merged.json}}",
        shards.len(),
        m.scenario,
        m.runs,
        m.planners.join(", "),
        out.display(),
        names.join(", ")
    );
    Ok(())
}
