//! `umbra bench --scale`: the scale table. Each row is one `umbra run` in a process of its own,
//! so that its peak memory is its own; the reference is `rrt-paper`'s Case 5 interval, timed
//! in this process before the first row and after every row, and each row is divided by the
//! mean of the two timings around it.

use super::bench::BenchArgs;
use crate::input::bad;
use anyhow::{Context, Result};
use serde::Serialize;
use std::path::Path;
use std::process::{Command, Stdio};
use umbra::bench::scale::{Family, SIZES, ScaleRow, growth_exponent};
use umbra::experiment::{PlannerFactory, fly_one, percentile};
use umbra::scenario::PlannerKind;

/// The JSON file of `--scale --json`.
#[derive(Serialize)]
struct ScaleReport<'a> {
    machine: String,
    threads: usize,
    reference: &'static str,
    reference_ms: f64,
    rows: &'a [ScaleRow],
    exponents: Vec<(String, bool, Option<f64>)>,
}

/// Parses a comma-separated list with `parse`, naming `flag` in the error.
fn list<T>(text: &str, flag: &str, parse: impl Fn(&str) -> Option<T>) -> Result<Vec<T>> {
    text.split(',').map(|v| parse(v.trim()).ok_or_else(|| bad(format!("{flag}: `{v}` is not valid")))).collect()
}

/// `rrt-paper`'s median plan time per interval on Case 5 (10 intervals), ms.
fn reference_ms() -> Result<f64> {
    let mut s = umbra::bench::case(5);
    s.mission.intervals = 10;
    let r = fly_one(&s, &PlannerFactory::from(PlannerKind::RrtPaper), 0)?;
    Ok(percentile(&r.plan_ms().collect::<Vec<_>>(), 0.5))
}

/// Runs one row as `umbra run` in a child process and reads its outputs.
fn row(dir: &Path, family: Family, n: usize, local: bool, intervals: usize, threads: usize) -> Result<ScaleRow> {
    let s = family.scenario(n)?;
    let name = format!("{}-{}", s.name, if local { "parts" } else { "whole" });
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, s.to_toml_string()).with_context(|| format!("cannot write {}", file.display()))?;
    let out = dir.join(&name);
    let exe = std::env::current_exe().context("cannot find the umbra executable")?;
    let mut child = Command::new(exe)
        .arg("run")
        .arg(&file)
        .args(["--set", &format!("mission.intervals={intervals}"), "--set", &format!("planner.local={local}")])
        .args(["--threads", &threads.to_string(), "--out"])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .context("cannot start umbra run")?;
    let (status, peak_rss_mb) = wait_with_peak_rss(&mut child)?;
    if !status.success() {
        let mut err = String::new();
        if let Some(mut e) = child.stderr.take() {
            std::io::Read::read_to_string(&mut e, &mut err).ok();
        }
        anyhow::bail!("{name}: umbra run failed ({status}): {err}");
    }
    let read = |f: &str| -> Result<serde_json::Value> {
        let p = out.join(f);
        let text = std::fs::read_to_string(&p).with_context(|| format!("cannot read {}", p.display()))?;
        serde_json::from_str(&text).with_context(|| format!("{}: not JSON", p.display()))
    };
    let (timing, metrics) = (read("timing.json")?, read("metrics.json")?);
    let num = |v: &serde_json::Value| v.as_f64().unwrap_or(f64::NAN);
    let count = |v: &serde_json::Value| v.as_u64().unwrap_or(0) as usize;
    let between = &metrics["continuous"];
    Ok(ScaleRow {
        family,
        n,
        local,
        intervals,
        plan_ms_median: num(&timing["plan_ms"]["median"]),
        plan_ms_p95: num(&timing["plan_ms"]["p95"]),
        peak_rss_mb,
        mean_disguise: num(&metrics["mean_disguise"]),
        eavesdropping_ratio: num(&metrics["eavesdropping_ratio"]),
        min_separation_m: between["min_separation_m"].as_f64(),
        d_safe_m: s.safety.d_safe_m,
        violations: count(&metrics["violations"]["total"])
            + count(&between["violations"]["eavesdropping"])
            + count(&between["violations"]["safety"])
            + count(&between["violations"]["obstacle"]),
        reference_ms: f64::NAN, // set by the caller, from the timings around the row
    })
}

/// Waits for `child` and returns its exit status and peak resident memory (MB, from the
/// kernel's accounting of the child alone).
#[cfg(unix)]
fn wait_with_peak_rss(child: &mut std::process::Child) -> Result<(std::process::ExitStatus, Option<f64>)> {
    use std::os::unix::process::ExitStatusExt;
    let pid = child.id() as libc::pid_t;
    let mut status: libc::c_int = 0;
    // SAFETY: rusage is plain data that wait4 fills in; pid is our own child, not yet reaped.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let got = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    if got != pid {
        return Err(std::io::Error::last_os_error()).context("cannot wait for umbra run");
    }
    // ru_maxrss is in kilobytes on Linux.
    Ok((std::process::ExitStatus::from_raw(status), Some(usage.ru_maxrss as f64 / 1024.0)))
}

#[cfg(not(unix))]
fn wait_with_peak_rss(child: &mut std::process::Child) -> Result<(std::process::ExitStatus, Option<f64>)> {
    Ok((child.wait().context("cannot wait for umbra run")?, None))
}

/// `umbra bench --scale`.
pub fn scale(args: &BenchArgs) -> Result<()> {
    let sizes = match &args.sizes {
        Some(t) => list(t, "--sizes", |v| v.parse::<usize>().ok().filter(|n| (2..=5000).contains(n)))?,
        None => SIZES.to_vec(),
    };
    let families = match &args.families {
        Some(t) => list(t, "--families", Family::from_name)?,
        None => Family::ALL.to_vec(),
    };
    if args.intervals == 0 {
        return Err(bad("--intervals: must be at least 1"));
    }
    let threads = args.threads;
    let dir = tempfile_dir()?;
    let time_reference = || -> Result<f64> { super::with_threads(Some(threads), "--threads", reference_ms)? };
    // The reference is timed before the first row and after every row: each row is divided by
    // the mean of the two timings around it.
    let mut before = time_reference()?;
    let mut references = vec![before];
    let mut rows = Vec::new();
    for &family in &families {
        for &n in sizes.iter().filter(|&&n| family != Family::DenseRing || n <= args.ring_up_to) {
            // Beside the parts, the whole team where it stays affordable, for the comparison.
            let modes: &[bool] =
                if family != Family::DenseRing && n <= args.whole_up_to { &[true, false] } else { &[true] };
            for &local in modes {
                let mut r = row(dir.path(), family, n, local, args.intervals, threads)?;
                let after = time_reference()?;
                references.push(after);
                r.reference_ms = 0.5 * (before + after);
                before = after;
                eprintln!(
                    "  {} n={} {}: {:.1} ms, {:.0}× the reference",
                    family.name(),
                    n,
                    if local { "parts" } else { "whole" },
                    r.plan_ms_median,
                    r.times_reference()
                );
                rows.push(r);
            }
        }
    }
    let reference = percentile(&references, 0.5);
    print_table(&rows, &references, threads, args.intervals);
    if let Some(path) = &args.json {
        let exponents = families
            .iter()
            .flat_map(|&f| [true, false].map(|l| (f.name().to_string(), l, growth_exponent(&rows, f, l))))
            .collect();
        let report = ScaleReport {
            machine: super::machine(),
            threads,
            reference: "rrt-paper, scenarios/paper/case5.toml, median ms per interval; the median of its timings \
                        before the first row and after every row (each row's own is its reference_ms)",
            reference_ms: reference,
            rows: &rows,
            exponents,
        };
        super::write_atomically(path, (serde_json::to_string_pretty(&report)? + "\n").as_bytes())?;
        outln!("wrote {}", path.display());
    }
    if let Some(path) = &args.figure {
        let fig = figure(&rows)?;
        let png = path.with_extension("png");
        super::write_atomically(path, fig.svg.as_bytes())?;
        super::write_atomically(&png, &fig.png)?;
        outln!("wrote {} and {}", path.display(), png.display());
    }
    Ok(())
}

/// A temporary directory for the rows' scenarios and outputs, removed at the end.
fn tempfile_dir() -> Result<TempDir> {
    let base = std::env::temp_dir().join(format!("umbra-scale-{}", std::process::id()));
    std::fs::create_dir_all(&base).with_context(|| format!("cannot create {}", base.display()))?;
    Ok(TempDir(base))
}

/// A directory removed when dropped.
struct TempDir(std::path::PathBuf);

impl TempDir {
    fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        std::fs::remove_dir_all(&self.0).ok();
    }
}

fn print_table(rows: &[ScaleRow], references: &[f64], threads: usize, intervals: usize) {
    let (low, high) = references.iter().fold((f64::INFINITY, 0.0f64), |(l, h), &x| (l.min(x), h.max(x)));
    outln!(
        "umbra bench --scale — {threads} thread(s), {}; {intervals} intervals per row; reference: rrt-paper's Case 5 \
         interval (median ms per interval), timed before the first row and after every row: {low:.2}–{high:.2} ms, \
         median {:.2}; × ref divides each row by the mean of the two timings around it\n",
        super::machine(),
        percentile(references, 0.5)
    );
    outln!(
        "| family | N | planner.local | median ms | × ref | p95 ms | peak RSS MB | E | D | min separation m (d_safe) | violations |"
    );
    outln!("|---|---|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        outln!(
            "| {} | {} | {} | {:.1} | {:.0} | {:.1} | {} | {:.3} | {:.4} | {} ({}) | {} |",
            r.family.name(),
            r.n,
            r.local,
            r.plan_ms_median,
            r.times_reference(),
            r.plan_ms_p95,
            r.peak_rss_mb.map_or("–".into(), |m| format!("{m:.0}")),
            r.eavesdropping_ratio,
            r.mean_disguise,
            r.min_separation_m.map_or("–".into(), |d| format!("{d:.1}")),
            r.d_safe_m,
            r.violations
        );
    }
    outln!("");
    for family in Family::ALL {
        if let Some(b) = growth_exponent(rows, family, true) {
            outln!(
                "growth exponent, {} with planner.local: {b:.2} (plan time ∝ N^b, least squares on log–log axes)",
                family.name()
            );
        }
    }
    // D by parts against the whole team on the same scenario and seed.
    for r in rows.iter().filter(|r| !r.local) {
        if let Some(p) = rows.iter().find(|p| p.local && p.family == r.family && p.n == r.n) {
            outln!(
                "{} n={}: D with planner.local ÷ D without = {:.4}, plan time {:.2}×",
                r.family.name(),
                r.n,
                p.mean_disguise / r.mean_disguise,
                p.plan_ms_median / r.plan_ms_median
            );
        }
    }
}

/// Plan time (as a multiple of the reference) and peak memory against N, per family.
fn figure(rows: &[ScaleRow]) -> Result<umbra_plot::Rendered> {
    use umbra_plot::figures::stats::{Curve, CurvePanel, Panels};
    let curves = |value: &dyn Fn(&ScaleRow) -> Option<f64>| -> Vec<Curve> {
        Family::ALL
            .iter()
            .enumerate()
            .filter_map(|(k, &f)| {
                let points: Vec<(f64, f64, f64)> = rows
                    .iter()
                    .filter(|r| r.family == f && r.local)
                    .filter_map(|r| value(r).map(|v| (r.n as f64, v, 0.0)))
                    .collect();
                (!points.is_empty()).then(|| Curve {
                    name: f.name().to_string(),
                    color: umbra_plot::palette(k),
                    points,
                    dashed: f == Family::DenseRing,
                })
            })
            .collect()
    };
    let panel = |title: &str, y: &str, curves: Vec<Curve>| CurvePanel {
        title: title.into(),
        x_desc: "N (UAVs = nodes)".into(),
        y_desc: y.into(),
        log_y: true,
        categories: None,
        bars: false,
        integer_x: true,
        clip: None,
        fixed_y: false,
        curves,
    };
    let fig = Panels {
        panels: vec![
            panel(
                "rrt plan time per interval (median)",
                "× rrt-paper's Case 5 interval",
                curves(&|r| Some(r.times_reference())),
            ),
            panel("peak memory of the run", "MB", curves(&|r| r.peak_rss_mb)),
        ],
        height: 520,
        legend_beside: true,
    };
    umbra_plot::render("scale", "rrt at scale", &fig).map_err(anyhow::Error::new)
}
