//! The declaration of every `[planner]` and `[execution]` key: name, symbol, unit, range,
//! default and meaning, once.
//!
//! The scenario parser takes its defaults from here, the validator its ranges, the command
//! line its help and the Python package its parameter list; the README's key table is
//! [`markdown_table`] (a test compares them). A range is the set of values the validator
//! accepts; values inside it may still draw a plausibility warning ([`super::plausible`]).

mod model;
mod planner;
pub use model::*;
pub use planner::*;

use super::limits;
use super::{ExecutionKind, ReplanFrom, ScenarioError};

/// The values a key accepts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Range {
    /// An integer in `min..=max`.
    Count {
        /// Smallest value.
        min: u64,
        /// Largest value.
        max: u64,
    },
    /// A finite real number above `min` (strictly when `above_strictly`; no lower bound when
    /// `min` is −∞) whose magnitude is at most `max`.
    Real {
        /// Lower bound.
        min: f64,
        /// Whether `min` itself is refused.
        above_strictly: bool,
        /// Largest magnitude.
        max: f64,
    },
    /// One of these words.
    Word(&'static [&'static str]),
    /// `true` or `false`.
    Flag,
}

/// A key's value when the scenario leaves it out.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Default {
    /// The key must be given.
    Required,
    /// Absent means "none" (the feature is off).
    Absent,
    /// An integer.
    Count(u64),
    /// A real number.
    Real(f64),
    /// A word.
    Word(&'static str),
    /// A flag.
    Flag(bool),
}

/// One declared key.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Param {
    /// The dotted key, e.g. `planner.samples`.
    pub key: &'static str,
    /// The paper's (or the docs') symbol, e.g. `R`; empty when none.
    pub symbol: &'static str,
    /// What a figure's axis calls it, without the unit, e.g. `R, samples per tree`; empty
    /// when the key's own name serves ([`Param::axis_label`]).
    pub label: &'static str,
    /// The unit, e.g. `m`; empty for a pure number or a word.
    pub unit: &'static str,
    /// The values it accepts.
    pub range: Range,
    /// Its value when left out.
    pub default: Default,
    /// Which planners or executions read it (`all` when every one does).
    pub applies_to: &'static str,
    /// What it means, in one sentence.
    pub doc: &'static str,
}

impl Param {
    /// A figure's axis label: [`Param::label`], else the key's name with spaces for
    /// underscores and without its unit suffix; then the unit, e.g. `threshold C (dB)`.
    pub fn axis_label(&self) -> String {
        let name =
            if self.label.is_empty() { split_unit(self.name()).0.replace('_', " ") } else { self.label.to_string() };
        if self.unit.is_empty() { name } else { format!("{name} ({})", self.unit) }
    }

    /// The key without its table, e.g. `samples`.
    pub fn name(&self) -> &'static str {
        self.key.rsplit('.').next().unwrap_or(self.key)
    }

    /// The default as an integer (0 when the default is not one).
    pub const fn default_count(&self) -> u64 {
        match self.default {
            Default::Count(v) => v,
            _ => 0,
        }
    }

    /// The default as a real number (0 when the default is not one).
    pub const fn default_real(&self) -> f64 {
        match self.default {
            Default::Real(v) => v,
            _ => 0.0,
        }
    }

    /// The default as a flag (`false` when the default is not one).
    pub const fn default_flag(&self) -> bool {
        matches!(self.default, Default::Flag(true))
    }

    /// The default as a word (empty when the default is not one).
    pub const fn default_word(&self) -> &'static str {
        match self.default {
            Default::Word(w) => w,
            _ => "",
        }
    }

    /// The default as TOML text, as the README's schema shows it; `None` when required or absent.
    pub fn default_toml(&self) -> Option<String> {
        match self.default {
            Default::Required | Default::Absent => None,
            Default::Count(v) => Some(v.to_string()),
            Default::Real(v) => Some(format!("{v:?}")),
            Default::Word(w) => Some(format!("\"{w}\"")),
            Default::Flag(b) => Some(b.to_string()),
        }
    }

    /// `Ok` when the integer `v` is in range; the error names the key.
    pub fn check_count(&self, v: u64) -> Result<(), ScenarioError> {
        let Range::Count { min, max } = self.range else { return Ok(()) };
        if v < min {
            Err(ScenarioError::new(self.key, format!("must be at least {min}")))
        } else if v > max {
            Err(ScenarioError::new(self.key, format!("must be at most {max}, got {v}")))
        } else {
            Ok(())
        }
    }

    /// `Ok` when the real `v` is in range; the error names the key.
    pub fn check_real(&self, v: f64) -> Result<(), ScenarioError> {
        let Range::Real { min, above_strictly, max } = self.range else { return Ok(()) };
        if !v.is_finite() {
            return Err(ScenarioError::new(self.key, format!("must be a finite number, got {v}")));
        }
        if above_strictly && v <= min {
            let what = if min == 0.0 { "positive".to_string() } else { format!("above {min}") };
            return Err(ScenarioError::new(self.key, format!("must be {what}, got {v}")));
        }
        if !above_strictly && v < min {
            let what = if min == 0.0 { "zero or more".to_string() } else { format!("at least {min}") };
            return Err(ScenarioError::new(self.key, format!("must be {what}, got {v}")));
        }
        if v.abs() > max {
            return Err(ScenarioError::new(
                self.key,
                format!(
                    "{} is beyond ±{max:e}, the range within which Umbra's distances and SNRs stay finite",
                    super::short(v)
                ),
            ));
        }
        Ok(())
    }

    /// [`Param::check_real`] for the key of the `index`-th table of an array of tables:
    /// `uav.speed_mps` is checked as `uav[index].speed_mps`.
    pub fn check_real_at(&self, index: usize, v: f64) -> Result<(), ScenarioError> {
        self.check_real(v).map_err(|e| e.at_key(self.key_at(index)))
    }

    /// The key of the `index`-th table of an array of tables: `uav[2].speed_mps` for
    /// `uav.speed_mps`; a key outside an array of tables is returned as it is.
    pub fn key_at(&self, index: usize) -> String {
        match self.key.split_once('.') {
            Some((table, name)) if ARRAY_TABLES.contains(&table) => format!("{table}[{index}].{name}"),
            _ => self.key.to_string(),
        }
    }

    /// The range as the README's table shows it.
    pub fn range_text(&self) -> String {
        match self.range {
            Range::Count { min, max } if max == u64::MAX => format!("integer ≥ {min}"),
            Range::Count { min, max } => format!("{min} to {max}"),
            Range::Real { min, max, .. } if min == f64::NEG_INFINITY => format!("\\|x\\| ≤ {max:e}"),
            Range::Real { min, above_strictly, max } => {
                format!("{}{min}, {max:e}]", if above_strictly { "(" } else { "[" })
            }
            Range::Word(words) => words.iter().map(|w| format!("`{w}`")).collect::<Vec<_>>().join(" \\| "),
            Range::Flag => "`true` \\| `false`".to_string(),
        }
    }

    /// The default as the README's table shows it.
    pub fn default_text(&self) -> String {
        match self.default {
            Default::Required => "required".to_string(),
            Default::Absent => "none".to_string(),
            _ => format!("`{}`", self.default_toml().unwrap_or_default()),
        }
    }
}

const fn count(min: u64, max: usize) -> Range {
    Range::Count { min, max: max as u64 }
}

const fn at_least(min: f64, max: f64) -> Range {
    Range::Real { min, above_strictly: false, max }
}

const fn above(min: f64, max: f64) -> Range {
    Range::Real { min, above_strictly: true, max }
}

/// `execution.kind`.
pub const EXECUTION_KIND: Param = Param {
    key: "execution.kind",
    symbol: "",
    label: "",
    unit: "",
    range: Range::Word(ExecutionKind::NAMES),
    default: Default::Word("ideal"),
    applies_to: "all",
    doc: "How plans are flown: ideal ((13) exactly), flight (model (1) with a tracking controller) or mavlink (vehicles behind MAVLink).",
};
/// `execution.fine_step_s`.
pub const FINE_STEP_S: Param = Param {
    key: "execution.fine_step_s",
    symbol: "h",
    label: "",
    unit: "s",
    range: above(0.0, limits::MAX_SLOT_S),
    default: Default::Real(0.05),
    applies_to: "all",
    doc: "Fine step of flight's integration and of the between-slot check.",
};
/// `execution.wind_mps`.
pub const WIND_MPS: Param = Param {
    key: "execution.wind_mps",
    symbol: "",
    label: "wind speed",
    unit: "m/s",
    range: at_least(0.0, limits::MAX_RATE),
    default: Default::Real(0.0),
    applies_to: "flight",
    doc: "Mean horizontal wind speed.",
};
/// `execution.wind_dir_deg`.
pub const WIND_DIR_DEG: Param = Param {
    key: "execution.wind_dir_deg",
    symbol: "",
    label: "",
    unit: "°",
    range: at_least(f64::NEG_INFINITY, 1e9),
    default: Default::Real(0.0),
    applies_to: "flight",
    doc: "Direction the mean wind blows towards, anticlockwise from the x-axis.",
};
/// `execution.gust_mps`.
pub const GUST_MPS: Param = Param {
    key: "execution.gust_mps",
    symbol: "",
    label: "gust σ",
    unit: "m/s",
    range: at_least(0.0, limits::MAX_RATE),
    default: Default::Real(0.0),
    applies_to: "flight",
    doc: "Gust standard deviation per horizontal axis (first-order Gauss–Markov).",
};
/// `execution.gust_tau_s`.
pub const GUST_TAU_S: Param = Param {
    key: "execution.gust_tau_s",
    symbol: "",
    label: "",
    unit: "s",
    range: above(0.0, 1e12),
    default: Default::Real(5.0),
    applies_to: "flight",
    doc: "Gust correlation time.",
};
/// `execution.noise_m`.
pub const NOISE_M: Param = Param {
    key: "execution.noise_m",
    symbol: "",
    label: "position noise σ",
    unit: "m",
    range: at_least(0.0, limits::MAX_EXTENT_M),
    default: Default::Real(0.0),
    applies_to: "flight",
    doc: "Position measurement noise per axis (standard deviation).",
};
/// `execution.replan_from`.
pub const REPLAN_FROM: Param = Param {
    key: "execution.replan_from",
    symbol: "",
    label: "",
    unit: "",
    range: Range::Word(ReplanFrom::NAMES),
    default: Default::Word("flown"),
    applies_to: "flight, mavlink",
    doc: "Plan each interval from the states flown (the paper's loop) or from the previous plan's end, so that vehicles track one continuous reference (docs/flight.md).",
};

/// The arrays of tables whose keys are declared once for every table (`[[uav]]`).
pub const ARRAY_TABLES: &[&str] = &["uav"];

/// Every declared key, in the order the README's schema lists them.
pub const PARAMS: &[Param] = &[
    INTERVALS,
    SLOTS,
    SLOT_S,
    SEED,
    Z_MIN_M,
    Z_MAX_M,
    TX_POWER_DBM,
    NOISE_DBM,
    REFERENCE_GAIN_DB,
    PATH_LOSS_EXPONENT,
    RICIAN_K,
    OMEGA,
    THRESHOLD_DB,
    ETA,
    D_SAFE_M,
    SPEED_MPS,
    TURN_RATE_RPS,
    CLIMB_RATE_MPS,
    MEAN_DISTANCE_MIN_M,
    KIND,
    SAMPLES,
    PATHS,
    COMBINATIONS,
    BUDGET_NODES,
    BUDGET_S,
    WARM_START,
    RELAXATION_SHARE,
    DUAL_ROUNDS,
    DUAL_STEP,
    SEARCH_NODES,
    RRT_SAMPLES,
    POLISH,
    POLISH_WINDOW,
    PRIMITIVES,
    MARGIN_DB,
    MARGIN_M,
    DEVIATION_M,
    NODE_TRACKS,
    ROBUST,
    LOCAL,
    CERTIFY_INTERVALS,
    EXECUTION_KIND,
    FINE_STEP_S,
    WIND_MPS,
    WIND_DIR_DEG,
    GUST_MPS,
    GUST_TAU_S,
    NOISE_M,
    REPLAN_FROM,
];

/// The declaration of `key` (`planner.samples`), if it is declared.
pub fn param(key: &str) -> Option<&'static Param> {
    PARAMS.iter().find(|p| p.key == key)
}

/// The declaration that a scenario key is an instance of: `uav[2].speed_mps` is one of
/// `uav.speed_mps`; other keys as [`param`].
pub fn param_of(key: &str) -> Option<&'static Param> {
    if let Some((table, rest)) = key.split_once('[')
        && let Some((index, name)) = rest.split_once("].")
        && index.parse::<usize>().is_ok()
    {
        return param(&format!("{table}.{name}")).filter(|_| ARRAY_TABLES.contains(&table));
    }
    param(key)
}

/// The name suffixes of scenario keys that have a unit, and the unit each means
/// (`wind_mps` is in m/s), longer suffixes before the shorter ones they end with.
pub const UNIT_SUFFIXES: &[(&str, &str)] = &[
    ("_mps", "m/s"),
    ("_rps", "rad/s"),
    ("_dbm", "dBm"),
    ("_db", "dB"),
    ("_deg", "°"),
    ("_m", "m"),
    ("_s", "s"),
    ("_rad", "rad"),
];

/// `key` split into its name without the unit suffix and its unit: the declared unit of a
/// declared key, else the one its suffix means ([`UNIT_SUFFIXES`]); `(key, None)` for a pure
/// number or a word. `uav[0].speed_mps` → (`uav[0].speed`, m/s).
pub fn split_unit(key: &str) -> (&str, Option<&'static str>) {
    let suffixed = UNIT_SUFFIXES.iter().find_map(|&(suffix, unit)| Some((key.strip_suffix(suffix)?, unit)));
    match param(key) {
        Some(p) if p.unit.is_empty() => (key, None),
        Some(p) => (suffixed.map_or(key, |(stem, _)| stem), Some(p.unit)),
        None => suffixed.map_or((key, None), |(stem, unit)| (stem, Some(unit))),
    }
}

/// The unit of `key` for an axis label ([`split_unit`]): `" (m)"`, or empty when it has none.
pub fn unit_suffix(key: &str) -> String {
    split_unit(key).1.map_or_else(String::new, |unit| format!(" ({unit})"))
}

/// A command-line flag's help: the key's meaning, the key it overrides, and its default.
pub fn flag_help(p: &Param) -> String {
    let (table, name) = p.key.split_once('.').unwrap_or(("", p.key));
    let default = match p.default {
        Default::Required | Default::Absent => String::new(),
        _ => format!(" [default {}]", p.default_toml().unwrap_or_default().trim_matches('"')),
    };
    let unit = if p.unit.is_empty() { String::new() } else { format!(", {}", p.unit) };
    let who = if p.applies_to.starts_with("all") { String::new() } else { format!("{}: ", p.applies_to) };
    format!("{who}{}{unit} (overrides `[{table}] {name}`){default}", p.doc.trim_end_matches('.'))
}

/// The README's table of every declared key.
pub fn markdown_table() -> String {
    let mut out =
        String::from("| key | symbol | unit | range | default | read by | meaning |\n|---|---|---|---|---|---|---|\n");
    for p in PARAMS {
        let dash = |s: &str| if s.is_empty() { "–".to_string() } else { s.to_string() };
        out.push_str(&format!(
            "| `{}` | {} | {} | {} | {} | {} | {} |\n",
            p.key,
            dash(p.symbol),
            dash(p.unit),
            p.range_text(),
            p.default_text(),
            p.applies_to,
            p.doc.replace('|', "\\|")
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scenario;
    use crate::scenario::{PlannerParams, RrtSettings, SearchSettings, TreeSettings};

    fn case5() -> Scenario {
        Scenario::from_toml_str(crate::scenarios::CASE5).unwrap()
    }

    /// A value just beyond each declared bound is refused by the scenario's validator, naming
    /// the key, and the bound itself is accepted: the declaration and the validator agree.
    #[test]
    fn the_validator_enforces_every_declared_range() {
        let s = case5();
        for p in PARAMS {
            let (inside, outside): (Vec<String>, Vec<String>) = match p.range {
                Range::Count { min, max } => {
                    let mut inside = vec![min.to_string()];
                    let mut outside = vec![];
                    if min > 0 {
                        outside.push((min - 1).to_string());
                    }
                    if max < u64::MAX {
                        outside.push((max + 1).to_string());
                    }
                    // The largest sample and polish counts are valid but slow to build; the
                    // smallest are enough to show acceptance.
                    if max <= 1000 {
                        inside.push(max.to_string());
                    }
                    (inside, outside)
                }
                Range::Real { min, above_strictly, max } => {
                    let mut outside = vec![format!("{:?}", max * 1.5), "nan".to_string()];
                    if min.is_finite() {
                        outside.push(format!("{:?}", if above_strictly { min } else { min - 1.0 }));
                    } else {
                        outside.push(format!("{:?}", -max * 1.5));
                    }
                    let lo = if above_strictly {
                        min + 1e-3
                    } else if min.is_finite() {
                        min
                    } else {
                        -max
                    };
                    (vec![format!("{lo:?}")], outside)
                }
                Range::Word(words) => (words.iter().map(|w| format!("\"{w}\"")).collect(), vec!["\"nonsense\"".into()]),
                Range::Flag => (vec!["true".into(), "false".into()], vec!["3".into()]),
            };
            // A key of every `[[uav]]` table is tried in the first.
            let key = p.key_at(0);
            for v in &inside {
                // z_max_m must also exceed z_min_m, a rule apart from its range.
                if p.key == Z_MAX_M.key && v.starts_with('-') {
                    continue;
                }
                // mavlink cannot be built by the library, but the scenario is valid. A rule
                // between keys (nodes below the airspace) may refuse it, naming another key.
                if let Err(e) = s.with_overrides([(key.as_str(), v.as_str())]) {
                    assert_ne!(e.key, key, "{key} = {v} should be accepted: {e}");
                }
            }
            for v in &outside {
                let e = s
                    .with_overrides([(key.as_str(), v.as_str())])
                    .expect_err(&format!("{key} = {v} should be refused"));
                assert_eq!(e.key, key, "{key} = {v}: {e}");
            }
        }
    }

    /// A scenario that leaves every optional key out gets the declared defaults.
    #[test]
    fn omitted_keys_take_the_declared_defaults() {
        let text = crate::scenarios::CASE1;
        let s = Scenario::from_toml_str(text).unwrap();
        assert!(!text.contains("budget_nodes") && !text.contains("[execution]"));
        let p = &s.planner;
        assert_eq!(p.search.budget_nodes, BUDGET_NODES.default_count());
        assert_eq!(p.search.budget_s, None);
        assert_eq!(p.search.warm_start.is_heuristic(), WARM_START.default_flag());
        assert_eq!(p.rrt.search_nodes, SEARCH_NODES.default_count());
        assert_eq!(p.rrt.samples as u64, RRT_SAMPLES.default_count());
        assert_eq!(p.rrt.polish as u64, POLISH.default_count());
        assert_eq!(p.rrt.polish_window as u64, POLISH_WINDOW.default_count());
        assert_eq!(p.rrt.primitives as u64, PRIMITIVES.default_count());
        assert_eq!(p.margin_db, MARGIN_DB.default_real());
        assert_eq!(p.margin_m, MARGIN_M.default_real());
        assert_eq!(p.rrt.deviation_m, DEVIATION_M.default_real());
        assert_eq!(p.node_tracks.name(), NODE_TRACKS.default_word());
        assert_eq!(p.rrt.acceptance.is_robust(), ROBUST.default_flag());
        assert_eq!(p.certify_intervals as u64, CERTIFY_INTERVALS.default_count());
        // The groups' own defaults are the same declarations.
        assert_eq!(p.rrt, RrtSettings::default());
        assert_eq!(p.search, SearchSettings::default());
        let defaults = PlannerParams::with_defaults(p.kind);
        assert_eq!(PlannerParams { tree: p.tree, ..defaults.clone() }, *p);
        assert_eq!(defaults.tree.samples as u64, SAMPLES.default_count());
        assert_eq!(defaults.tree.paths as u64, PATHS.default_count());
        assert_eq!(defaults.tree.combinations as u64, COMBINATIONS.default_count());
        let x = &s.execution;
        assert_eq!(x.kind.name(), EXECUTION_KIND.default_word());
        assert_eq!(x.fine_step_s, FINE_STEP_S.default_real());
        assert_eq!(x.wind_mps, WIND_MPS.default_real());
        assert_eq!(x.wind_dir_deg, WIND_DIR_DEG.default_real());
        assert_eq!(x.gust_mps, GUST_MPS.default_real());
        assert_eq!(x.gust_tau_s, GUST_TAU_S.default_real());
        assert_eq!(x.noise_m, NOISE_M.default_real());
        assert_eq!(x.replan_from.name(), REPLAN_FROM.default_word());
    }

    /// A declared unit is the one its key's suffix means, and a key without a unit has no
    /// unit suffix: names and declarations tell one story.
    #[test]
    fn declared_units_agree_with_key_suffixes() {
        for p in PARAMS {
            let by_name = UNIT_SUFFIXES.iter().find(|(suffix, _)| p.key.ends_with(suffix)).map(|&(_, unit)| unit);
            assert_eq!(by_name.unwrap_or(""), p.unit, "{}", p.key);
        }
    }

    /// Every `[planner]` key but `kind` belongs to exactly one settings group.
    #[test]
    fn every_planner_key_has_one_group() {
        let groups: Vec<&Param> =
            [TreeSettings::KEYS, RrtSettings::KEYS, SearchSettings::KEYS, PlannerParams::SHARED_KEYS].concat();
        for p in PARAMS.iter().filter(|p| p.key.starts_with("planner.") && p.key != KIND.key) {
            let n = groups.iter().filter(|q| q.key == p.key).count();
            assert_eq!(n, 1, "{} is in {n} settings groups", p.key);
        }
        assert!(groups.iter().all(|q| param(q.key) == Some(*q)));
    }

    #[test]
    fn every_key_is_declared_once_and_reads_back() {
        for (i, p) in PARAMS.iter().enumerate() {
            assert!(PARAMS[..i].iter().all(|q| q.key != p.key), "{} declared twice", p.key);
            assert_eq!(param(p.key), Some(p));
            assert!(p.doc.ends_with('.'), "{}: doc is a sentence", p.key);
        }
        assert_eq!(unit_suffix("planner.margin_m"), " (m)");
        assert_eq!(unit_suffix("planner.samples"), "");
        assert_eq!(unit_suffix("no.such"), "");
        assert_eq!(unit_suffix("uav[0].speed_mps"), " (m/s)");
        assert_eq!(unit_suffix("channel.noise_dbm"), " (dBm)");
        assert_eq!(split_unit("execution.wind_dir_deg"), ("execution.wind_dir", Some("°")));
        assert_eq!(split_unit("planner.budget_nodes"), ("planner.budget_nodes", None));
        assert_eq!(
            flag_help(&BUDGET_NODES),
            "complete, complete-certified: Search nodes per interval of the exhaustive search; deterministic \
             (overrides `[planner] budget_nodes`) [default 2000000]"
        );
        assert_eq!(FINE_STEP_S.range_text(), "(0, 1e6]");
        assert_eq!(POLISH.range_text(), "0 to 1000");
    }
}
