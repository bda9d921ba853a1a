//! shard.json, which `umbra compare|sweep --shard K/N` writes beside its slice of the tables,
//! and [`merge`], which puts the slices of all N shards back together.
//!
//! A merged compare.csv (or sweep.csv) and continuous.csv are byte for byte the files of the
//! unsharded experiment: the rows are the same bytes ([`super::experiment`] wrote them), put
//! back in (point, planner, run) order. timing.csv is merged the same way (its wall-clock
//! figures are those measured in each shard). Merging refuses shards of different scenarios,
//! planners, run counts, sweeps or Umbra versions, and names missing and duplicated slices.

use crate::experiment::Shard;
use crate::experiment::shard::ShardError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::ops::Range;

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

/// Why shards could not be merged. Shards are named by their `source` ([`ShardInput::source`]).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum MergeError {
    /// No shard given.
    #[error("name at least one shard directory")]
    NoShards,
    /// shard.json that is not a manifest.
    #[error("shard.json: {detail}")]
    Manifest {
        /// The JSON reader's message.
        detail: String,
    },
    /// A file the manifest names is missing.
    #[error("{shard}: no {name}")]
    MissingFile {
        /// The shard.
        shard: String,
        /// The file.
        name: String,
    },
    /// Two shards of different experiments.
    #[error(
        "shards of different {what}: {first} has {first_value}, {second} has {second_value}; merge only the shards of one experiment"
    )]
    Different {
        /// What differs: `Umbra versions`, `commands`, `scenarios`, `planners`, `run counts`,
        /// `shard counts` or `sweeps`.
        what: &'static str,
        /// The first shard.
        first: String,
        /// Its value.
        first_value: String,
        /// The other shard.
        second: String,
        /// Its value.
        second_value: String,
    },
    /// A file every shard holds identically differs.
    #[error("shards of different scenarios: {name} differs between {first} and {second}")]
    DifferentFile {
        /// The file.
        name: String,
        /// The first shard.
        first: String,
        /// The other shard.
        second: String,
    },
    /// A manifest whose K/N is not a shard.
    #[error("{shard}: {error}")]
    Shard {
        /// The shard.
        shard: String,
        /// What is wrong with its K/N.
        error: ShardError,
    },
    /// A manifest whose runs are not its K/N's.
    #[error("{dir}: shard {shard} of {runs} runs holds runs {}..{}, its shard.json says {}..{}", expected.start, expected.end, recorded.start, recorded.end)]
    SliceRuns {
        /// The shard.
        dir: String,
        /// Its K/N.
        shard: Shard,
        /// The experiment's runs.
        runs: usize,
        /// The runs K/N holds.
        expected: Range<usize>,
        /// The runs its shard.json says.
        recorded: Range<usize>,
    },
    /// One K given twice.
    #[error("duplicated slice: shard {shard} is both {first} and {second}")]
    Duplicated {
        /// The K/N.
        shard: Shard,
        /// The first directory holding it.
        first: String,
        /// The second.
        second: String,
    },
    /// Some K of 1..=N not given.
    #[error("missing slices: shard {}", missing_list(.missing))]
    Missing {
        /// Each missing shard with its runs.
        missing: Vec<(Shard, Range<usize>)>,
    },
    /// A row of a shard's table that does not belong there.
    #[error("{shard}/{table} line {line}: {problem}")]
    Row {
        /// The shard.
        shard: String,
        /// The table.
        table: String,
        /// The 1-based line.
        line: u64,
        /// What is wrong with it.
        problem: RowProblem,
    },
    /// A key of the merged table (point, planner, run) with no row or more than one.
    #[error("{table}: {} for {}planner {planner}, run {run}", if *.rows == 0 { "no row" } else { "more than one row" }, point_prefix(.point))]
    RowCount {
        /// The table.
        table: String,
        /// Rows found (not 1).
        rows: usize,
        /// The sweep's (param, value), if a sweep.
        point: Option<(String, String)>,
        /// The planner.
        planner: String,
        /// The run index.
        run: usize,
    },
    /// The CSV writer failed.
    #[error("{0}")]
    Csv(String),
}

/// What is wrong with a row of a shard's table ([`MergeError::Row`]).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum RowProblem {
    /// The header is not the other shards'.
    #[error("the header differs from the other shards'")]
    Header,
    /// A sweep row of another parameter.
    #[error("param `{found}` is not the sweep's `{param}`")]
    Param {
        /// The row's parameter.
        found: String,
        /// The sweep's.
        param: String,
    },
    /// A sweep row of a value not swept.
    #[error("value `{value}` is not one of the sweep's")]
    Value {
        /// The row's value.
        value: String,
    },
    /// A row of a planner not in the experiment.
    #[error("planner `{planner}` is not one of the experiment's")]
    Planner {
        /// The row's planner.
        planner: String,
    },
    /// A row whose run is not one of the shard's.
    #[error("run `{run}` is not in shard {shard}'s runs {}..{}", runs.start, runs.end)]
    Run {
        /// The row's run field.
        run: String,
        /// The shard's K/N as its shard.json says.
        shard: String,
        /// The shard's runs.
        runs: Range<usize>,
    },
    /// CSV that cannot be read.
    #[error("{0}")]
    Csv(String),
}

fn missing_list(missing: &[(Shard, Range<usize>)]) -> String {
    let list: Vec<String> = missing.iter().map(|(s, r)| format!("{s} (runs {}..{})", r.start, r.end)).collect();
    list.join(", shard ")
}

fn point_prefix(point: &Option<(String, String)>) -> String {
    point.as_ref().map_or(String::new(), |(param, value)| format!("{param} = {value}, "))
}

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
            index: shard.index(),
            count: shard.count(),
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
        serde_json::from_slice(bytes).map_err(|e| MergeError::Manifest { detail: e.to_string() })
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
    let first = shards.first().ok_or(MergeError::NoShards)?;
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
    shard
        .files
        .get(name)
        .map(Vec::as_slice)
        .ok_or_else(|| MergeError::MissingFile { shard: shard.source.clone(), name: name.to_string() })
}

/// Every shard comes from the same experiment: version, command, scenario, planners, runs,
/// shard count, sweep, and identical scenario.toml and further files.
fn check_same(shards: &[ShardInput]) -> Result<(), MergeError> {
    let a = &shards[0];
    for b in &shards[1..] {
        let (x, y) = (&a.manifest, &b.manifest);
        let differ = |what: &'static str, u: String, v: String| MergeError::Different {
            what,
            first: a.source.clone(),
            first_value: u,
            second: b.source.clone(),
            second_value: v,
        };
        let fields: [(&'static str, String, String); 7] = [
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
                return Err(MergeError::DifferentFile {
                    name: name.to_string(),
                    first: a.source.clone(),
                    second: b.source.clone(),
                });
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
        let sh = Shard::new(s.manifest.index, s.manifest.count)
            .map_err(|error| MergeError::Shard { shard: s.source.clone(), error })?;
        let slice = sh.runs(m.runs);
        if (s.manifest.first_run, s.manifest.end_run) != (slice.start, slice.end) {
            return Err(MergeError::SliceRuns {
                dir: s.source.clone(),
                shard: sh,
                runs: m.runs,
                expected: slice,
                recorded: s.manifest.first_run..s.manifest.end_run,
            });
        }
        if let Some(other) = seen.insert(sh.index(), &s.source) {
            return Err(MergeError::Duplicated { shard: sh, first: other.to_string(), second: s.source.clone() });
        }
    }
    // Every manifest's count is the first's (check_same) and valid (above).
    let missing: Vec<(Shard, Range<usize>)> = (1..=m.count)
        .filter(|k| !seen.contains_key(k))
        .filter_map(|k| Shard::new(k, m.count).ok())
        .map(|sh| (sh, sh.runs(m.runs)))
        .collect();
    if !missing.is_empty() {
        return Err(MergeError::Missing { missing });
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
        let at = |line: u64, problem: RowProblem| MergeError::Row {
            shard: s.source.clone(),
            table: table.to_string(),
            line,
            problem,
        };
        let mut rd = csv::ReaderBuilder::new().from_reader(file(s, table)?);
        let h = rd.headers().map_err(|e| at(1, RowProblem::Csv(e.to_string())))?.clone();
        match &header {
            Some(h0) if *h0 != h => return Err(at(1, RowProblem::Header)),
            _ => header = Some(h),
        }
        for rec in rd.records() {
            let rec = rec.map_err(|e| at(e.position().map_or(0, |p| p.line()), RowProblem::Csv(e.to_string())))?;
            let line = rec.position().map_or(0, |p| p.line());
            let field = |k: usize| rec.get(k).unwrap_or("");
            let g = match &m.param {
                Some(param) if field(0) != param => {
                    return Err(at(line, RowProblem::Param { found: field(0).to_string(), param: param.clone() }));
                }
                Some(_) => m.values.iter().position(|v| v == field(1)),
                None => Some(0),
            }
            .ok_or_else(|| at(line, RowProblem::Value { value: field(1).to_string() }))?;
            let pi = m
                .planners
                .iter()
                .position(|x| x == field(lead))
                .ok_or_else(|| at(line, RowProblem::Planner { planner: field(lead).to_string() }))?;
            let run = field(lead + 1)
                .parse::<usize>()
                .ok()
                .filter(|run| (s.manifest.first_run..s.manifest.end_run).contains(run))
                .ok_or_else(|| {
                    at(
                        line,
                        RowProblem::Run {
                            run: field(lead + 1).to_string(),
                            shard: format!("{}/{}", s.manifest.index, s.manifest.count),
                            runs: s.manifest.first_run..s.manifest.end_run,
                        },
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
            let point = m.values.get(g).map(|v| (m.param.clone().unwrap_or_default(), v.clone()));
            return Err(MergeError::RowCount {
                table: table.to_string(),
                rows: rows.len(),
                point,
                planner: m.planners[pi].clone(),
                run,
            });
        }
        for rec in rows {
            w.write_record(rec)?;
        }
    }
    w.into_inner().map_err(|e| MergeError::Csv(e.to_string()))
}

impl From<csv::Error> for MergeError {
    fn from(e: csv::Error) -> Self {
        MergeError::Csv(e.to_string())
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
        let two = Shard::new(2, 3).unwrap();
        assert_eq!(e, MergeError::Missing { missing: vec![(two, 1..3)] });
        assert_eq!(e.to_string(), "missing slices: shard 2/3 (runs 1..3)");
        let e = merge(&[shard(1, 2, 5), shard(1, 2, 5), shard(2, 2, 5)]).unwrap_err();
        assert!(matches!(e, MergeError::Duplicated { .. }), "{e:?}");
        assert_eq!(e.to_string(), "duplicated slice: shard 1/2 is both s1 and s1");
        let mut other = shard(2, 2, 5);
        other.manifest.umbra_version = "0.0.1".into();
        let e = merge(&[shard(1, 2, 5), other]).unwrap_err();
        assert!(matches!(e, MergeError::Different { what: "Umbra versions", .. }), "{e:?}");
        assert!(e.to_string().contains("different Umbra versions"), "{e}");
        let mut other = shard(2, 2, 5);
        other.files.insert("scenario.toml".into(), b"y".to_vec());
        let e = merge(&[shard(1, 2, 5), other]).unwrap_err();
        assert_eq!(e.to_string(), "shards of different scenarios: scenario.toml differs between s1 and s2");
        let mut other = shard(2, 2, 5);
        other.manifest.planners = vec!["a".into(), "c".into()];
        let e = merge(&[shard(1, 2, 5), other]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "shards of different planners: s1 has a,b, s2 has a,c; merge only the shards of one experiment"
        );
        let mut other = shard(2, 2, 5);
        other.files.insert("compare.csv".into(), b"planner,run,x\na,0,0\n".to_vec());
        let e = merge(&[shard(1, 2, 5), other]).unwrap_err();
        assert!(matches!(e, MergeError::Row { line: 2, problem: RowProblem::Run { .. }, .. }), "{e:?}");
        assert_eq!(e.to_string(), "s2/compare.csv line 2: run `0` is not in shard 2/2's runs 2..5");
        assert_eq!(merge(&[]), Err(MergeError::NoShards));
        // A manifest whose K/N is not a shard (0/0), and one whose runs are not its K/N's.
        let mut zero = shard(1, 1, 5);
        (zero.manifest.index, zero.manifest.count) = (0, 0);
        let e = merge(&[zero]).unwrap_err();
        assert_eq!(e, MergeError::Shard { shard: "s1".into(), error: ShardError::OutOfRange { index: 0, count: 0 } });
        assert_eq!(e.to_string(), "s1: shard 0/0: expected K/N with 1 ≤ K ≤ N");
        let mut past = shard(2, 2, 5);
        past.manifest.end_run = 7;
        let e = merge(&[shard(1, 2, 5), past]).unwrap_err();
        assert_eq!(e.to_string(), "s2: shard 2/2 of 5 runs holds runs 2..5, its shard.json says 2..7");
        // A key with no row.
        let mut short = shard(2, 2, 5);
        short.files.insert("compare.csv".into(), b"planner,run,x\na,2,20\n".to_vec());
        let e = merge(&[shard(1, 2, 5), short]).unwrap_err();
        assert_eq!(e.to_string(), "compare.csv: no row for planner a, run 3");
    }
}
