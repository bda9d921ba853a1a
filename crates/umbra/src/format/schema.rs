//! Every file Umbra writes, declared once: its path in an output directory, the commands that
//! write it and its form. A CSV file declares its columns with their kind (number, integer,
//! word, boolean) and whether a cell may be empty; the writers take their headers from these
//! declarations (e.g. [`super::run::TRAJECTORY_HEADER`] is [`names`] of
//! [`super::run::TRAJECTORY_COLUMNS`]), so a header cannot differ from its declaration. A JSON
//! file declares the keys whose value may be `null`. `umbra formats --json` prints
//! [`json()`] of these declarations, and tools/check_outputs.py reads every output against it.

use serde_json::json;

/// What a CSV cell holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A finite number (`f64`, shortest round-trip text).
    Number,
    /// A non-negative whole number: a count, index or seed.
    Integer,
    /// Text: one of `Some(words)`, or any text for `None` (names, hashes, causes).
    Word(Option<&'static [&'static str]>),
    /// `true` or `false`.
    Boolean,
}

impl Kind {
    /// The kind's name in `umbra formats`: `number`, `integer`, `word` or `boolean`.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Number => "number",
            Kind::Integer => "integer",
            Kind::Word(_) => "word",
            Kind::Boolean => "boolean",
        }
    }
}

/// One column of a CSV file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Column {
    /// Its header.
    pub name: &'static str,
    /// What its cells hold.
    pub kind: Kind,
    /// Whether a cell may be empty (no value: e.g. the separation of a lone UAV).
    pub empty: bool,
}

impl Column {
    /// A column of finite numbers.
    pub const fn number(name: &'static str) -> Self {
        Self { name, kind: Kind::Number, empty: false }
    }

    /// A column of whole numbers.
    pub const fn integer(name: &'static str) -> Self {
        Self { name, kind: Kind::Integer, empty: false }
    }

    /// A column of any text.
    pub const fn text(name: &'static str) -> Self {
        Self { name, kind: Kind::Word(None), empty: false }
    }

    /// A column of one of `words`.
    pub const fn words(name: &'static str, words: &'static [&'static str]) -> Self {
        Self { name, kind: Kind::Word(Some(words)), empty: false }
    }

    /// A column of `true` and `false`.
    pub const fn boolean(name: &'static str) -> Self {
        Self { name, kind: Kind::Boolean, empty: false }
    }

    /// The same column, whose cells may be empty.
    pub const fn or_empty(self) -> Self {
        Self { empty: true, ..self }
    }

    /// Whether `cell` is a cell of this column; otherwise what is wrong with it.
    pub fn check(&self, cell: &str) -> Result<(), String> {
        if cell.is_empty() {
            return if self.empty { Ok(()) } else { Err("is empty".into()) };
        }
        let fine = match self.kind {
            Kind::Number => cell.parse::<f64>().is_ok_and(f64::is_finite),
            Kind::Integer => cell.parse::<u64>().is_ok(),
            Kind::Word(None) => true,
            Kind::Word(Some(words)) => words.contains(&cell),
            Kind::Boolean => cell == "true" || cell == "false",
        };
        if fine {
            Ok(())
        } else {
            Err(match self.kind {
                Kind::Number => format!("`{cell}` is not a finite number"),
                Kind::Integer => format!("`{cell}` is not a whole number"),
                Kind::Word(words) => format!("`{cell}` is not one of {}", words.unwrap_or_default().join(", ")),
                Kind::Boolean => format!("`{cell}` is not true or false"),
            })
        }
    }
}

/// The headers of `columns`, in order: a writer's header from its declaration.
pub const fn names<const N: usize>(columns: &[Column; N]) -> [&'static str; N] {
    let mut out = [""; N];
    let mut i = 0;
    while i < N {
        out[i] = columns[i].name;
        i += 1;
    }
    out
}

/// `a` then `b`: one list of JSON keys from two (`C` must be their total length; a wrong `C`
/// fails to compile).
pub const fn join<const A: usize, const B: usize, const C: usize>(
    a: [&'static str; A],
    b: [&'static str; B],
) -> [&'static str; C] {
    assert!(A + B == C, "join: C must be A + B");
    let mut out = [""; C];
    let mut i = 0;
    while i < C {
        out[i] = if i < A { a[i] } else { b[i - A] };
        i += 1;
    }
    out
}

/// The columns of a CSV file: `lead` (a sweep's `param,value`), then `columns`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Table {
    /// Columns before the file's own.
    pub lead: &'static [Column],
    /// The file's own columns.
    pub columns: &'static [Column],
}

impl Table {
    /// A table with no leading columns.
    pub const fn of(columns: &'static [Column]) -> Self {
        Self { lead: &[], columns }
    }

    /// Every column, in order.
    pub fn all(&self) -> impl Iterator<Item = &'static Column> + use<> {
        self.lead.iter().chain(self.columns)
    }

    /// The header, in order.
    pub fn header(&self) -> impl Iterator<Item = &'static str> + use<> {
        self.all().map(|c| c.name)
    }
}

/// What a file holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Content {
    /// CSV with a header row.
    Csv(Table),
    /// One JSON value; NaN and Infinity are never written, and `null` only under these keys.
    Json {
        /// The keys whose value may be `null` (anywhere in the document).
        nullable: &'static [&'static str],
    },
    /// JSON lines (a log), each a JSON value as [`Content::Json`]; the last line may be cut
    /// short by a kill.
    JsonLines {
        /// The keys whose value may be `null`.
        nullable: &'static [&'static str],
    },
    /// A file of another form, by its name (`toml`, `markdown`, `html`, `svg`, `png`, `kml`,
    /// `waypoints`, `text`), that tools/check_outputs.py does not read.
    Other(&'static str),
}

impl Content {
    /// The form's name in `umbra formats`: `csv`, `json`, `jsonl`, or [`Content::Other`]'s.
    pub fn name(&self) -> &'static str {
        match self {
            Content::Csv(_) => "csv",
            Content::Json { .. } => "json",
            Content::JsonLines { .. } => "jsonl",
            Content::Other(name) => name,
        }
    }
}

/// One file an Umbra command writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FileFormat {
    /// Its path in the output directory, `*` standing for any name (`qgc/*.plan`).
    pub path: &'static str,
    /// When set, this declaration is the file's when this file is beside it (continuous.csv
    /// beside sweep.csv has the sweep's leading columns); a declaration with `beside` comes
    /// before one without.
    pub beside: Option<&'static str>,
    /// The commands that write it.
    pub written_by: &'static [&'static str],
    /// What it holds.
    pub content: Content,
}

impl FileFormat {
    /// A file of `content` at `path`, written by `written_by`.
    pub const fn new(path: &'static str, written_by: &'static [&'static str], content: Content) -> Self {
        Self { path, beside: None, written_by, content }
    }

    /// The same declaration, applying only beside `file`.
    pub const fn beside(self, file: &'static str) -> Self {
        Self { beside: Some(file), ..self }
    }

    /// The table of a CSV file.
    pub fn table(&self) -> Option<&Table> {
        match &self.content {
            Content::Csv(t) => Some(t),
            _ => None,
        }
    }
}

/// The commands that write the files of one run.
const RUN: &[&str] = &["run", "demo"];
/// ... and the team's run, which writes the same files.
const RUN_TEAM: &[&str] = &["run", "demo", "team"];
/// The commands of many runs.
const COMPARE: &[&str] = &["compare", "merge"];
/// A sweep, and its merge.
const SWEEP: &[&str] = &["sweep", "merge"];
/// `umbra reproduce`.
const REPRODUCE: &[&str] = &["reproduce"];
/// The exports.
const EXPORT: &[&str] = &["export", "run"];

/// The JSON keys of metrics.json that may be `null`.
pub const METRICS_NULLABLE: [&str; 11] = [
    "min_separation_m",                          // one UAV: no pair
    "planner_infeasible_intervals",              // a trajectory Umbra did not plan
    "bounds",                                    // ideal execution: (1) is not flown
    "acquisition_step",                          // (10) fails at the last step
    "time_to_first_eavesdrop_s",                 // (10) never holds
    "eavesdropping_ratio_after_acquisition",     // no acquisition
    "eavesdropping_ratio_after_first_eavesdrop", // (10) never holds
    "arrival_lower_bound_s",                     // no transit flown
    "ingress_intervals",                         // a trajectory Umbra did not plan
    "lapses",                                    // a trajectory Umbra did not plan
    "acquisition_s",                             // (4) fails at the last fine instant
];

/// The JSON keys of compare.json and sweep.json that may be `null`.
pub const EXPERIMENT_NULLABLE: &[&str] = &[
    "ci95",              // fewer than 2 runs
    "sd",                // fewer than 2 runs
    "max_gap",           // no exhaustive search
    "max_relative_gap",  // no exhaustive search
    "min_separation_m",  // one UAV
    "bounds_violations", // segments: (1) is not flown
    "jobs",              // `--jobs` not given: all cores
];

/// Every file of the library's outputs (`umbra team`'s own are in umbra-team), CSV files with
/// a `beside` before the same path without.
pub const FILES: &[FileFormat] = &[
    // umbra run (and demo; team writes trajectory.csv, metrics.json, intervals.csv, outage.csv).
    FileFormat::new("trajectory.csv", RUN_TEAM, Content::Csv(Table::of(&super::run::TRAJECTORY_COLUMNS))),
    FileFormat::new("track.csv", RUN, Content::Csv(Table::of(&super::run::TRACK_COLUMNS))),
    FileFormat::new("metrics.json", RUN_TEAM, Content::Json { nullable: &METRICS_NULLABLE }),
    FileFormat::new("intervals.csv", RUN_TEAM, Content::Csv(Table::of(&super::run::INTERVALS_COLUMNS))),
    FileFormat::new("outage.csv", RUN_TEAM, Content::Csv(Table::of(&super::run::OUTAGE_COLUMNS))),
    FileFormat::new("timing.json", RUN, Content::Json { nullable: &[] }),
    FileFormat::new("scenario.toml", &["run", "demo", "team", "compare", "sweep", "merge"], Content::Other("toml")),
    FileFormat::new("figures/*.svg", &["run", "demo", "compare", "sweep", "reproduce"], Content::Other("svg")),
    FileFormat::new("figures/*.png", &["run", "demo", "compare", "sweep", "reproduce"], Content::Other("png")),
    FileFormat::new("report.html", &["run", "demo", "compare", "sweep", "reproduce"], Content::Other("html")),
    FileFormat::new(super::OUTPUT_MARKER, &["every command that writes a directory"], Content::Other("text")),
    // umbra compare and sweep (and merge of their shards).
    FileFormat::new("compare.csv", COMPARE, Content::Csv(Table::of(&super::experiment::RUNS_COLUMNS))),
    FileFormat::new(
        "sweep.csv",
        SWEEP,
        Content::Csv(Table { lead: &super::experiment::SWEEP_LEAD, columns: &super::experiment::RUNS_COLUMNS }),
    ),
    FileFormat::new(
        "continuous.csv",
        SWEEP,
        Content::Csv(Table { lead: &super::experiment::SWEEP_LEAD, columns: &super::experiment::CONTINUOUS_COLUMNS }),
    )
    .beside("sweep.csv"),
    FileFormat::new("continuous.csv", COMPARE, Content::Csv(Table::of(&super::experiment::CONTINUOUS_COLUMNS))),
    FileFormat::new(
        "timing.csv",
        SWEEP,
        Content::Csv(Table { lead: &super::experiment::SWEEP_LEAD, columns: &super::experiment::TIMING_COLUMNS }),
    )
    .beside("sweep.csv"),
    FileFormat::new("timing.csv", COMPARE, Content::Csv(Table::of(&super::experiment::TIMING_COLUMNS))),
    FileFormat::new("compare.json", &["compare"], Content::Json { nullable: EXPERIMENT_NULLABLE }),
    FileFormat::new("sweep.json", &["sweep"], Content::Json { nullable: EXPERIMENT_NULLABLE }),
    FileFormat::new("compare.md", &["compare"], Content::Other("markdown")),
    FileFormat::new("sweep.md", &["sweep"], Content::Other("markdown")),
    FileFormat::new("points/*.toml", SWEEP, Content::Other("toml")),
    FileFormat::new("shard.json", &["compare", "sweep"], Content::Json { nullable: &[] }),
    FileFormat::new("merged.json", &["merge"], Content::Json { nullable: &[] }),
    // umbra reproduce.
    FileFormat::new("table2.csv", REPRODUCE, Content::Csv(Table::of(&super::experiment::paper::TABLE2_COLUMNS))),
    FileFormat::new("table3.csv", REPRODUCE, Content::Csv(Table::of(&super::experiment::paper::TABLE3_COLUMNS))),
    FileFormat::new("table4.csv", REPRODUCE, Content::Csv(Table::of(&super::experiment::paper::TABLE4_COLUMNS))),
    FileFormat::new("fig3.csv", REPRODUCE, Content::Csv(Table::of(&super::experiment::paper::FIG3_COLUMNS))),
    FileFormat::new("fig12.csv", REPRODUCE, Content::Csv(Table::of(&super::experiment::paper::FIG12_COLUMNS))),
    FileFormat::new("reproduce.md", REPRODUCE, Content::Other("markdown")),
    // umbra export (and run --export, under export/).
    // QGroundControl's own nulls: yaw left to the autopilot, no terrain altitude.
    FileFormat::new("qgc/*.plan", EXPORT, Content::Json { nullable: &["params", "AMSLAltAboveTerrain"] }),
    FileFormat::new("wpl/*.waypoints", EXPORT, Content::Other("waypoints")),
    FileFormat::new("mission.kml", EXPORT, Content::Other("kml")),
    FileFormat::new("mission.geojson", EXPORT, Content::Json { nullable: &[] }),
];

/// The declaration of the file at `path` (relative to an output directory, `/`-separated) in
/// a directory that also holds the files `siblings` holds (`beside`).
pub fn find<'a>(files: &'a [FileFormat], path: &str, beside: impl Fn(&str) -> bool) -> Option<&'a FileFormat> {
    files.iter().filter(|f| f.beside.is_none_or(&beside)).find(|f| matches(f.path, path))
}

/// Whether `path` ends with the components of `pattern`, `*` in a component standing for
/// any text.
fn matches(pattern: &str, path: &str) -> bool {
    let (pat, parts): (Vec<&str>, Vec<&str>) = (pattern.split('/').collect(), path.split('/').collect());
    parts.len() >= pat.len() && pat.iter().rev().zip(parts.iter().rev()).all(|(p, c)| component_matches(p, c))
}

fn component_matches(pattern: &str, name: &str) -> bool {
    match pattern.split_once('*') {
        None => pattern == name,
        Some((head, tail)) => name.len() >= head.len() + tail.len() && name.starts_with(head) && name.ends_with(tail),
    }
}

/// The declarations as one JSON document (`umbra formats --json`).
pub fn json(files: &[FileFormat]) -> String {
    let files: Vec<serde_json::Value> = files
        .iter()
        .map(|f| {
            let mut v =
                json!({ "path": f.path, "beside": f.beside, "written_by": f.written_by, "format": f.content.name() });
            match &f.content {
                Content::Csv(t) => {
                    v["columns"] = t
                        .all()
                        .map(|c| {
                            let mut col = json!({ "name": c.name, "kind": c.kind.name(), "empty": c.empty });
                            if let Kind::Word(Some(words)) = c.kind {
                                col["words"] = json!(words);
                            }
                            col
                        })
                        .collect();
                }
                Content::Json { nullable } | Content::JsonLines { nullable } => v["nullable"] = json!(nullable),
                _ => {}
            }
            v
        })
        .collect();
    let doc = json!({ "umbra_version": env!("CARGO_PKG_VERSION"), "files": files });
    serde_json::to_string_pretty(&doc).unwrap_or_default() + "\n"
}

/// The declarations as a table for people (`umbra formats`): one line per file, then one per
/// column of a CSV file, `?` marking a column whose cells may be empty.
pub fn text(files: &[FileFormat]) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    for f in files {
        let beside = f.beside.map_or(String::new(), |b| format!(" beside {b}"));
        let _ = writeln!(out, "{}{beside}: {} (written by {})", f.path, f.content.name(), f.written_by.join(", "));
        match &f.content {
            Content::Csv(t) => {
                for c in t.all() {
                    let words = match c.kind {
                        Kind::Word(Some(w)) => format!(": {}", w.join(" | ")),
                        _ => String::new(),
                    };
                    let empty = if c.empty { ", or empty" } else { "" };
                    let _ = writeln!(out, "  {:<32} {}{words}{empty}", c.name, c.kind.name());
                }
            }
            Content::Json { nullable } | Content::JsonLines { nullable } if !nullable.is_empty() => {
                let _ = writeln!(out, "  null only under: {}", nullable.join(", "));
            }
            _ => {}
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_path_finds_its_declaration_and_beside_selects_the_sweeps() {
        let none = |_: &str| false;
        assert_eq!(find(FILES, "trajectory.csv", none).map(|f| f.path), Some("trajectory.csv"));
        assert_eq!(find(FILES, "export/qgc/uav1.plan", none).map(|f| f.path), Some("qgc/*.plan"));
        assert_eq!(find(FILES, "uav1.plan", none), None);
        assert_eq!(find(FILES, "notes.csv", none), None);
        let plain = find(FILES, "continuous.csv", none).and_then(FileFormat::table).unwrap();
        assert!(plain.lead.is_empty());
        let sweep = find(FILES, "continuous.csv", |f| f == "sweep.csv").and_then(FileFormat::table).unwrap();
        assert_eq!(sweep.header().take(3).collect::<Vec<_>>(), ["param", "value", "planner"]);
    }

    #[test]
    fn cells_are_checked_against_their_kind() {
        let n = Column::number("x");
        assert_eq!(n.check("1.5e-3"), Ok(()));
        assert_eq!(n.check("NaN"), Err("`NaN` is not a finite number".into()));
        assert_eq!(n.check("inf"), Err("`inf` is not a finite number".into()));
        assert_eq!(n.check(""), Err("is empty".into()));
        assert_eq!(n.or_empty().check(""), Ok(()));
        assert_eq!(Column::integer("k").check("3"), Ok(()));
        assert!(Column::integer("k").check("3.5").is_err());
        assert!(Column::integer("k").check("-1").is_err());
        let w = Column::words("status", &["feasible", "optimal"]);
        assert_eq!(w.check("optimal"), Ok(()));
        assert_eq!(w.check("fine"), Err("`fine` is not one of feasible, optimal".into()));
        assert!(Column::boolean("b").check("True").is_err());
        assert_eq!(Column::text("uav").check("uav 1"), Ok(()));
    }

    #[test]
    fn every_csv_path_is_declared_once_for_each_beside() {
        let mut seen = std::collections::HashSet::new();
        for f in FILES {
            assert!(seen.insert((f.path, f.beside)), "{} declared twice", f.path);
            if f.beside.is_some() {
                let later = FILES.iter().skip_while(|g| *g != f).any(|g| g.path == f.path && g.beside.is_none());
                assert!(later, "{}: a declaration with `beside` must come before the plain one", f.path);
            }
        }
        let doc: serde_json::Value = serde_json::from_str(&json(FILES)).unwrap();
        assert_eq!(doc["files"].as_array().map(Vec::len), Some(FILES.len()));
        assert!(text(FILES).contains("  cause                            word, or empty\n"));
    }
}
