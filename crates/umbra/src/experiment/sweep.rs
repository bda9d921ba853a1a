//! Comparisons and sweeps: many runs of several planners on one scenario, summarised and
//! paired ([`comparison`], what `umbra compare` reports), and the same for each value of one
//! parameter ([`sweep`], what `umbra sweep` reports).

use super::{
    ExperimentError, ExperimentObserver, Metric, PairedDifference, PlannerFactory, PlannerSummary, RunResult, Shard,
    check_experiment, compare_runs, generate, paired,
};
use crate::scenario::{Scenario, ScenarioError, limits, params};
use std::fmt;

/// The runs of several planners on one scenario, with their statistics.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// Every run, in planner-major, run-minor order.
    pub results: Vec<RunResult>,
    /// One summary per planner, in the planners' order.
    pub summaries: Vec<PlannerSummary>,
    /// The first planner against each other one, paired by run: E, then D ([`Metric::COMPARED`]).
    pub paired: Vec<PairedDifference>,
}

impl Comparison {
    /// Summarises and pairs `results` of `planners` (in that order).
    pub fn of(planners: &[&str], results: Vec<RunResult>) -> Self {
        let summaries = PlannerSummary::all(planners, &results);
        let paired = planners.first().map_or_else(Vec::new, |base| paired(&results, base, &Metric::COMPARED));
        Self { results, summaries, paired }
    }
}

/// The runs of `shard` ([`Shard::runs`]) among `runs` per planner on `scenario`, as one stage
/// named `compare NAME` of `observer`, summarised and paired ([`Comparison::of`]).
pub fn comparison(
    scenario: &Scenario,
    planners: &[PlannerFactory],
    runs: usize,
    shard: Shard,
    observer: &dyn ExperimentObserver,
) -> Result<Comparison, ExperimentError> {
    stage(scenario, planners, runs, shard, &format!("compare {}", scenario.name), observer)
}

/// [`comparison`] as the stage `label` of `observer`.
fn stage(
    scenario: &Scenario,
    planners: &[PlannerFactory],
    runs: usize,
    shard: Shard,
    label: &str,
    observer: &dyn ExperimentObserver,
) -> Result<Comparison, ExperimentError> {
    check_experiment(planners, runs)?;
    observer.begin(label, planners.len() * shard.runs(runs).len());
    let results = compare_runs(scenario, planners, runs, shard, observer);
    observer.end();
    let names: Vec<&str> = planners.iter().map(PlannerFactory::name).collect();
    Ok(Comparison::of(&names, results?))
}

/// The parameter a sweep varies.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Param {
    /// N: the base's own UAVs first, then the generator's roster ([`generate::variant`]).
    Uavs,
    /// M: the base's own nodes first, then Case 5's layout, extended ([`generate::variant`]).
    Nodes,
    /// Any scenario key, e.g. `eavesdropping.threshold_db` or `planner.samples`, set as
    /// [`Scenario::with_overrides`] sets it (the value is TOML).
    Key(String),
}

impl Param {
    /// `uavs`, `nodes`, or any other text as a scenario key.
    pub fn parse(text: &str) -> Self {
        match text {
            "uavs" => Param::Uavs,
            "nodes" => Param::Nodes,
            key => Param::Key(key.to_string()),
        }
    }

    /// As written on the command line: `uavs`, `nodes` or the key.
    pub fn name(&self) -> &str {
        match self {
            Param::Uavs => "uavs",
            Param::Nodes => "nodes",
            Param::Key(k) => k,
        }
    }

    /// An axis label: a declared key's ([`params::Param::axis_label`]), else the key without
    /// its unit suffix and then the unit that suffix means ([`params::split_unit`]: `_mps`
    /// m/s, `_db` dB, `_m` m, …).
    pub fn label(&self) -> String {
        let key = match self {
            Param::Uavs => return "N, UAVs".into(),
            Param::Nodes => return "M, ground nodes".into(),
            Param::Key(k) => k.as_str(),
        };
        match (params::param_of(key), params::split_unit(key)) {
            (Some(p), _) => p.axis_label(),
            (None, (stem, Some(unit))) => format!("{} ({unit})", stem.replace('_', " ")),
            (None, (_, None)) => key.to_string(),
        }
    }

    /// `base` with this parameter at `value`.
    pub fn apply(&self, base: &Scenario, value: &str) -> Result<Scenario, SweepError> {
        let count = || -> Result<usize, SweepError> {
            value.parse::<usize>().ok().filter(|&v| (1..=limits::MAX_UAVS).contains(&v)).ok_or_else(|| {
                SweepError::Values(format!("`{value}` is not a count from 1 to {} for `{self}`", limits::MAX_UAVS))
            })
        };
        let variant = |n, m| {
            generate::variant(base, n, m).map_err(|error| SweepError::Variant {
                param: self.clone(),
                value: value.to_string(),
                error,
            })
        };
        match self {
            Param::Uavs => variant(Some(count()?), None),
            Param::Nodes => variant(None, Some(count()?)),
            Param::Key(key) => {
                let kv = format!("{key}={value}");
                let (k, v) = kv.split_once('=').unwrap_or((key, value));
                let (k, v) = (k.trim().to_string(), v.trim().to_string());
                base.with_overrides([(k.as_str(), v.as_str())]).map_err(|error| SweepError::Key { kv, key: k, error })
            }
        }
    }
}

impl fmt::Display for Param {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a sweep could not run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    /// The values: none, one given twice, or not a count of UAVs or nodes.
    #[error("{0}")]
    Values(String),
    /// The generator refused a count of UAVs or nodes.
    #[error("{param} = {value}: {error}")]
    Variant {
        /// The parameter.
        param: Param,
        /// The value.
        value: String,
        /// Why.
        error: ScenarioError,
    },
    /// The scenario refused a key at a value: `kv` is `key=value`, `key` the key set.
    #[error("{kv}: {}", error.message)]
    Key {
        /// `key=value`.
        kv: String,
        /// The key, trimmed.
        key: String,
        /// Why (its `key` is `key` when the override itself is wrong, another key when the
        /// scenario it makes is not valid).
        error: ScenarioError,
    },
    /// The runs could not be flown.
    #[error(transparent)]
    Experiment(#[from] ExperimentError),
}

/// The values of a comma-separated list (items trimmed, empty ones skipped), in increasing
/// order when they are all finite numbers and as given otherwise; a value given twice (also
/// as `1` and `1.0`) is an error.
pub fn sweep_values(list: &str) -> Result<Vec<String>, SweepError> {
    let mut v: Vec<String> = list.split(',').map(str::trim).filter(|v| !v.is_empty()).map(String::from).collect();
    if v.is_empty() {
        return Err(SweepError::Values("give at least one value".into()));
    }
    if let Some(nums) = v.iter().map(|x| x.parse::<f64>().ok().filter(|f| f.is_finite())).collect::<Option<Vec<f64>>>()
    {
        let mut keyed: Vec<(f64, String)> = nums.into_iter().zip(v).collect();
        keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
        if let Some(w) = keyed.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(SweepError::Values(format!("`{}` and `{}` are the same value", w[0].1, w[1].1)));
        }
        v = keyed.into_iter().map(|p| p.1).collect();
    } else if let Some(x) = super::planners::first_repeat(&v) {
        return Err(SweepError::Values(format!("`{x}` is given twice")));
    }
    Ok(v)
}

/// A sweep's scenarios: the base with the parameter at each value.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The parameter.
    pub param: Param,
    /// (value, scenario at that value), in the values' order.
    pub points: Vec<(String, Scenario)>,
}

/// One point of a sweep: its value, its scenario and its runs.
#[derive(Clone, Debug)]
pub struct SweepPoint {
    /// The value, as given.
    pub value: String,
    /// The scenario flown.
    pub scenario: Scenario,
    /// The runs and their statistics.
    pub comparison: Comparison,
}

impl Sweep {
    /// The scenarios of `param` at each of `values` on `base`; every value is checked before
    /// anything flies.
    pub fn new(base: &Scenario, param: Param, values: &[String]) -> Result<Self, SweepError> {
        let points =
            values.iter().map(|v| Ok((v.clone(), param.apply(base, v)?))).collect::<Result<_, SweepError>>()?;
        Ok(Self { param, points })
    }

    /// Flies the runs of `shard` among `runs` per planner at every point, point after point,
    /// each a stage `sweep PARAM = VALUE` of `observer`.
    pub fn run(
        &self,
        planners: &[PlannerFactory],
        runs: usize,
        shard: Shard,
        observer: &dyn ExperimentObserver,
    ) -> Result<Vec<SweepPoint>, ExperimentError> {
        self.points
            .iter()
            .map(|(value, scenario)| {
                let label = format!("sweep {} = {value}", self.param);
                Ok(SweepPoint {
                    value: value.clone(),
                    scenario: scenario.clone(),
                    comparison: stage(scenario, planners, runs, shard, &label, observer)?,
                })
            })
            .collect()
    }
}

/// [`Sweep::new`] then [`Sweep::run`]: `param` at each of `values` on `base`.
pub fn sweep(
    base: &Scenario,
    param: Param,
    values: &[String],
    planners: &[PlannerFactory],
    runs: usize,
    shard: Shard,
    observer: &dyn ExperimentObserver,
) -> Result<Vec<SweepPoint>, SweepError> {
    Ok(Sweep::new(base, param, values)?.run(planners, runs, shard, observer)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::PlannerKind;

    fn values(list: &str) -> Result<Vec<String>, String> {
        sweep_values(list).map_err(|e| e.to_string())
    }

    #[test]
    fn values_sort_as_numbers_and_refuse_repeats() {
        assert_eq!(values(" 3, 1 ,2.5,").unwrap(), ["1", "2.5", "3"]);
        assert_eq!(values("b,a").unwrap(), ["b", "a"]);
        assert_eq!(values(", ,").unwrap_err(), "give at least one value");
        assert_eq!(values("1,2,1.0").unwrap_err(), "`1` and `1.0` are the same value");
        assert_eq!(values("a,b,a").unwrap_err(), "`a` is given twice");
    }

    #[test]
    fn params_apply_and_label() {
        let base = Scenario::from_toml_str(crate::scenarios::CASE5).unwrap();
        assert_eq!(Param::parse("uavs").apply(&base, "2").unwrap().uavs.len(), 2);
        assert_eq!(Param::parse("nodes").apply(&base, "4").unwrap().nodes.len(), 4);
        let c = Param::parse("eavesdropping.threshold_db").apply(&base, "4.5").unwrap();
        assert_eq!(c.eavesdropping.threshold_db, 4.5);
        let e = Param::Uavs.apply(&base, "0").unwrap_err().to_string();
        assert_eq!(e, "`0` is not a count from 1 to 10000 for `uavs`");
        match Param::parse("nosuch.key").apply(&base, "1") {
            Err(SweepError::Key { kv, key, .. }) => {
                assert_eq!((kv.as_str(), key.as_str()), ("nosuch.key=1", "nosuch.key"))
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(Param::Uavs.label(), "N, UAVs");
        // Declared keys are labelled by their declaration, in every table of an array.
        assert_eq!(Param::parse("uav[0].speed_mps").label(), "speed V (m/s)");
        assert_eq!(Param::parse("uav[3].turn_rate_rps").label(), "turn rate U (rad/s)");
        assert_eq!(Param::parse("planner.budget_nodes").label(), "budget nodes");
        assert_eq!(Param::parse("uav[x].speed_mps").label(), "uav[x].speed (m/s)");
        assert_eq!(Param::parse("mission.fine_step_s").label(), "mission.fine step (s)");
        // Named parameters take their unit from the same place: declared, or by suffix.
        assert_eq!(Param::parse("planner.margin_db").label(), "planning SNR margin (dB)");
        assert_eq!(Param::parse("eavesdropping.threshold_db").label(), "threshold C (dB)");
        assert_eq!(Param::parse("mission.slots").label(), "L, slots per interval");
        assert_eq!(Param::parse("execution.wind_dir_deg").label(), "wind dir (°)");
        assert_eq!(Param::parse("execution.gust_tau_s").label(), "gust tau (s)");
    }

    #[test]
    fn a_sweep_point_is_the_comparison_at_that_value() {
        let mut base = Scenario::from_toml_str(crate::scenarios::CASE1).unwrap();
        base.mission.intervals = 1;
        let planners: Vec<PlannerFactory> = [PlannerKind::Random, PlannerKind::RandomWalk].map(Into::into).to_vec();
        let values = sweep_values("3,2").unwrap();
        let points =
            sweep(&base, Param::parse("eavesdropping.threshold_db"), &values, &planners, 2, Shard::WHOLE, &()).unwrap();
        assert_eq!(points.iter().map(|p| p.value.as_str()).collect::<Vec<_>>(), ["2", "3"]);
        let mut at3 = base.clone();
        at3.eavesdropping.threshold_db = 3.0;
        let direct = comparison(&at3, &planners, 2, Shard::WHOLE, &()).unwrap();
        // Everything but the plan times, which are measured afresh.
        let timeless = |c: &Comparison| -> Vec<PlannerSummary> {
            let zero = crate::experiment::PlanMs { median: 0.0, p95: 0.0, max: 0.0 };
            c.summaries.iter().cloned().map(|s| PlannerSummary { plan_ms: zero, ..s }).collect()
        };
        assert_eq!(timeless(&points[1].comparison), timeless(&direct));
        assert_ne!(timeless(&points[0].comparison), timeless(&direct));
        assert_eq!(points[1].comparison.paired, direct.paired);
        // random-walk against random: E then D.
        let metrics: Vec<Metric> = direct.paired.iter().map(|d| d.metric).collect();
        assert_eq!(metrics, Metric::COMPARED);
        assert!(direct.paired.iter().all(|d| d.a == "random" && d.b == "random-walk" && d.difference.n == 2));
    }
}
