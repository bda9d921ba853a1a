//! shard.json, which `umbra compare|sweep --shard K/N` writes beside its slice of the tables,
//! and [`merge`], which puts the slices of all N shards back together.
//!
//! A merged compare.csv (or sweep.csv) and continuous.csv are byte for byte the files of the
//! unsharded experiment: the rows are the same bytes ([`super::experiment`] wrote them), put
//! back in (point, planner, run) order. timing.csv is merged the same way (its wall-clock
//! figures are those measured in each shard). Merging refuses shards of different scenarios,
//! planners, run counts, sweeps or Umbra versions, and names missing and duplicated slices.

use crate::experiment::Shard;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// What one shard of an experiment holds, as shard.json records it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ShardManifest {
    /// The version of Umbra that wrote it.
    pub umbra_version: String,
    /// `compare` or `sweep`.
    pub command: String,
    /// The scenario's name (its full text is the shard's scenario.toml).
    pub scenario: String,
    /// The planners, in the order of `--planners`.
    pub planners: Vec<String>,
    /// Runs per planner (and per point) of the whole experiment.
    pub runs: usize,
    /// K of K/N, from 1.
    pub index: usize,
    /// N of K/N.
    pub count: usize,
    /// The first run index of the slice.
    pub first_run: usize,
    /// One past the last run index of the slice.
    pub end_run: usize,
    /// `sweep`: the parameter swept.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub param: Option<String>,
    /// `sweep`: its values, in the order swept.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub values: Vec<String>,
    /// Further files every shard holds identically and the merge keeps (a sweep's points/).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub files: Vec<String>,
}

/// Why shards could not be merged.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct MergeError(pub String);

/// One shard given to [`merge`]: where it came from (for messages), its shard.json, and the
/// files [`ShardManifest::inputs`] names.
#[derive(Clone, Debug)]
pub struct ShardInput {
    /// The shard's directory, as the user named it.
    pub source: String,
    /// Its manifest.
    pub manifest: ShardManifest,
    /// Its files by name.
    pub files: BTreeMap<String, Vec<u8>>,
}

impl ShardManifest {
    /// The manifest of `shard` of a `command` (`compare` or `sweep`) experiment.
    pub fn new(command: &str, scenario: &str, planners: &[&str], runs: usize, shard: Shard) -> Self {
        let slice = shard.runs(runs);
        Self {
            umbra_version: env!("CARGO_PKG_VERSION").to_string(),
            command: command.to_string(),
            scenario: scenario.to_string(),
            planners: planners.iter().map(|p| p.to_string()).collect(),
            runs,
            index: shard.index,
            count: shard.count,
            first_run: slice.start,
            end_run: slice.end,
            param: None,
            values: Vec::new(),
            files: Vec::new(),
        }
    }

    /// shard.json.
    pub fn to_json(&self) -> super::Result<String> {
        Ok(serde_json::to_string_pretty(self)? + "\n")
    }

    /// Reads shard.json.
    pub fn from_json(bytes: &[u8]) -> Result<Self, MergeError> {
        serde_json::from_slice(bytes).map_err(|e| MergeError(format!("shard.json: {e}")))
    }

    /// The runs table's file name: compare.csv or sweep.csv.
    fn runs_table(&self) -> &'static str {
        if self.command == "sweep" { "sweep.csv" } else { "compare.csv" }
    }

    /// The tables this shard's slice is in.
    fn tables(&self) -> [&'static str; 3] {
        [self.runs_table(), "continuous.csv", "timing.csv"]
    }

    /// Every file of a shard that [`merge`] reads.
    pub fn inputs(&self) -> Vec<String> {
        let mut v: Vec<String> = self.tables().iter().map(|t| t.to_string()).collect();
        v.push("scenario.toml".into());
        v.extend(self.files.iter().cloned());
        v
    }
}

/// Merges the shards of one experiment into its files (name, bytes): the tables, scenario.toml
/// and the manifest's further files. See the [module docs](self).
pub fn merge(shards: &[ShardInput]) -> Result<Vec<(String, Vec<u8>)>, MergeError> {
    let first = shards.first().ok_or_else(|| MergeError("name at least one shard directory".into()))?;
    check_same(shards)?;
    check_slices(shards)?;
    let m = &first.manifest;
    let mut out = Vec::new();
    for table in m.tables() {
        out.push((table.to_string(), merge_table(shards, table)?));
    }
    for name in std::iter::once("scenario.toml").chain(m.files.iter().map(String::as_str)) {
        out.push((name.to_string(), file(first, name)?.to_vec()));
    }
    Ok(out)
}

fn file<'a>(shard: &'a ShardInput, name: &str) -> Result<&'a [u8], MergeError> {
    shard.files.get(name).map(Vec::as_slice).ok_or_else(|| MergeError(format!("{}: no {name}", shard.source)))
}

/// Every shard comes from the same experiment: version, command, scenario, planners, runs,
/// shard count, sweep, and identical scenario.toml and further files.
fn check_same(shards: &[ShardInput]) -> Result<(), MergeError> {
    let a = &shards[0];
    for b in &shards[1..] {
        let (x, y) = (&a.manifest, &b.manifest);
        let differ = |what: &str, u: String, v: String| {
            MergeError(format!(
                "shards of different {what}: {} has {u}, {} has {v}; merge only the shards of one experiment",
                a.source, b.source
            ))
        };
        let fields: [(&str, String, String); 7] = [
            ("Umbra versions", x.umbra_version.clone(), y.umbra_version.clone()),
            ("commands", x.command.clone(), y.command.clone()),
            ("scenarios", x.scenario.clone(), y.scenario.clone()),
            ("planners", x.planners.join(","), y.planners.join(",")),
            ("run counts", x.runs.to_string(), y.runs.to_string()),
            ("shard counts", format!("N = {}", x.count), format!("N = {}", y.count)),
            ("sweeps", format!("{:?} = {:?}", x.param, x.values), format!("{:?} = {:?}", y.param, y.values)),
        ];
        if let Some((what, u, v)) = fields.into_iter().find(|(_, u, v)| u != v) {
            return Err(differ(what, u, v));
        }
        for name in std::iter::once("scenario.toml").chain(x.files.iter().map(String::as_str)) {
            if file(a, name)? != file(b, name)? {
                return Err(MergeError(format!(
                    "shards of different scenarios: {name} differs between {} and {}",
                    a.source, b.source
                )));
            }
        }
    }
    Ok(())
}

/// Shards 1..=N each exactly once, each holding the runs its index says.
fn check_slices(shards: &[ShardInput]) -> Result<(), MergeError> {
    let m = &shards[0].manifest;
    let mut seen: BTreeMap<usize, &str> = BTreeMap::new();
    for s in shards {
        let sh =
            Shard::new(s.manifest.index, s.manifest.count).map_err(|e| MergeError(format!("{}: {e}", s.source)))?;
        let slice = sh.runs(m.runs);
        if (s.manifest.first_run, s.manifest.end_run) != (slice.start, slice.end) {
            return Err(MergeError(format!(
                "{}: shard {sh} of {} runs holds runs {}..{}, its shard.json says {}..{}",
                s.source, m.runs, slice.start, slice.end, s.manifest.first_run, s.manifest.end_run
            )));
        }
        if let Some(other) = seen.insert(sh.index, &s.source) {
            return Err(MergeError(format!("duplicated slice: shard {sh} is both {other} and {}", s.source)));
        }
    }
    let missing: Vec<String> = (1..=m.count)
        .filter(|k| !seen.contains_key(k))
        .map(|k| {
            let r = Shard { index: k, count: m.count }.runs(m.runs);
            format!("{k}/{} (runs {}..{})", m.count, r.start, r.end)
        })
        .collect();
    if !missing.is_empty() {
        return Err(MergeError(format!("missing slices: shard {}", missing.join(", shard "))));
    }
    Ok(())
}

/// One table of every shard, its rows in (point, planner, run) order. compare.csv and
/// continuous.csv hold exactly one row per key; timing.csv one per interval.
fn merge_table(shards: &[ShardInput], table: &str) -> Result<Vec<u8>, MergeError> {
    let m = &shards[0].manifest;
    let lead = if m.param.is_some() { 2 } else { 0 };
    let groups = m.values.len().max(1);
    let (p, r) = (m.planners.len(), m.runs);
    let mut slots: Vec<Vec<csv::StringRecord>> = vec![Vec::new(); groups * p * r];
    let mut header: Option<csv::StringRecord> = None;
    for s in shards {
        let at = |line: u64, msg: String| MergeError(format!("{}/{table} line {line}: {msg}", s.source));
        let mut rd = csv::ReaderBuilder::new().from_reader(file(s, table)?);
        let h = rd.headers().map_err(|e| at(1, e.to_string()))?.clone();
        match &header {
            Some(h0) if *h0 != h => return Err(at(1, "the header differs from the other shards'".into())),
            _ => header = Some(h),
        }
        for rec in rd.records() {
            let rec = rec.map_err(|e| at(e.position().map_or(0, |p| p.line()), e.to_string()))?;
            let line = rec.position().map_or(0, |p| p.line());
            let field = |k: usize| rec.get(k).unwrap_or("");
            let g = match &m.param {
                Some(param) if field(0) != param => {
                    return Err(at(line, format!("param `{}` is not the sweep's `{param}`", field(0))));
                }
                Some(_) => m.values.iter().position(|v| v == field(1)),
                None => Some(0),
            }
            .ok_or_else(|| at(line, format!("value `{}` is not one of the sweep's", field(1))))?;
            let pi = m
                .planners
                .iter()
                .position(|x| x == field(lead))
                .ok_or_else(|| at(line, format!("planner `{}` is not one of the experiment's", field(lead))))?;
            let run = field(lead + 1)
                .parse::<usize>()
                .ok()
                .filter(|run| (s.manifest.first_run..s.manifest.end_run).contains(run))
                .ok_or_else(|| {
                    at(
                        line,
                        format!(
                            "run `{}` is not in shard {}/{}'s runs {}..{}",
                            field(lead + 1),
                            s.manifest.index,
                            s.manifest.count,
                            s.manifest.first_run,
                            s.manifest.end_run
                        ),
                    )
                })?;
            slots[(g * p + pi) * r + run].push(rec);
        }
    }
    let once = table != "timing.csv";
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header.iter().flat_map(|h| h.iter()))?;
    for (k, rows) in slots.iter().enumerate() {
        if once && rows.len() != 1 {
            let (g, pi, run) = (k / (p * r), k / r % p, k % r);
            let point =
                m.values.get(g).map_or(String::new(), |v| format!("{} = {v}, ", m.param.as_deref().unwrap_or("")));
            let what = if rows.is_empty() { "no row" } else { "more than one row" };
            return Err(MergeError(format!("{table}: {what} for {point}planner {}, run {run}", m.planners[pi])));
        }
        for rec in rows {
            w.write_record(rec)?;
        }
    }
    w.into_inner().map_err(|e| MergeError(e.to_string()))
}

impl From<csv::Error> for MergeError {
    fn from(e: csv::Error) -> Self {
        MergeError(e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A compare of planners a, b with `runs` runs, rows `planner,run,x` with x = 10·run.
    fn shard(k: usize, n: usize, runs: usize) -> ShardInput {
        let manifest = ShardManifest::new("compare", "toy", &["a", "b"], runs, Shard::new(k, n).unwrap());
        let mut t = String::from("planner,run,x\n");
        for p in ["a", "b"] {
            for r in manifest.first_run..manifest.end_run {
                t += &format!("{p},{r},{}\n", 10 * r);
            }
        }
        let files = [
            ("compare.csv", t.clone()),
            ("continuous.csv", t.clone()),
            ("timing.csv", t),
            ("scenario.toml", "x".into()),
        ]
        .into_iter()
        .map(|(n, b)| (n.to_string(), b.into_bytes()))
        .collect();
        ShardInput { source: format!("s{k}"), manifest, files }
    }

    #[test]
    fn merged_rows_are_in_planner_run_order() {
        let whole = shard(1, 1, 5);
        let parts: Vec<_> = [3, 1, 2].iter().map(|&k| shard(k, 3, 5)).collect();
        let merged = merge(&parts).unwrap();
        assert_eq!(merged[0].0, "compare.csv");
        assert_eq!(merged[0].1, whole.files["compare.csv"]);
        assert_eq!(String::from_utf8_lossy(&merged[0].1).lines().nth(6), Some("b,0,0"));
    }

    #[test]
    fn refuses_missing_duplicated_and_foreign_shards() {
        let e = merge(&[shard(1, 3, 5), shard(3, 3, 5)]).unwrap_err();
        assert_eq!(e.0, "missing slices: shard 2/3 (runs 1..3)");
        let e = merge(&[shard(1, 2, 5), shard(1, 2, 5), shard(2, 2, 5)]).unwrap_err();
        assert!(e.0.contains("duplicated slice: shard 1/2"), "{e}");
        let mut other = shard(2, 2, 5);
        other.manifest.umbra_version = "0.0.1".into();
        let e = merge(&[shard(1, 2, 5), other]).unwrap_err();
        assert!(e.0.contains("different Umbra versions"), "{e}");
        let mut other = shard(2, 2, 5);
        other.files.insert("scenario.toml".into(), b"y".to_vec());
        assert!(merge(&[shard(1, 2, 5), other]).unwrap_err().0.contains("different scenarios"));
        let mut other = shard(2, 2, 5);
        other.manifest.planners = vec!["a".into(), "c".into()];
        assert!(merge(&[shard(1, 2, 5), other]).unwrap_err().0.contains("different planners"));
        let mut other = shard(2, 2, 5);
        other.files.insert("compare.csv".into(), b"planner,run,x\na,0,0\n".to_vec());
        let e = merge(&[shard(1, 2, 5), other]).unwrap_err();
        assert!(e.0.contains("s2/compare.csv line 2: run `0` is not in shard 2/2's runs 2..5"), "{e}");
    }
}
