//! The rule for disturbances without `flight`, the one every front end applies.
//!
//! The disturbances of `[execution]` (`wind_mps`, `wind_dir_deg`, `gust_mps`, `gust_tau_s`,
//! `noise_m`) are flown by `kind = "flight"` only. Under any other kind (`ideal`, `mavlink`)
//! they have no effect, and [`check`] says what follows:
//!
//! - a disturbance the caller sets for this run (a command-line flag such as `--wind-mps`, a
//!   keyword argument of `umbra.run`) is an **error** ([`Check::Error`]): the run would ignore
//!   what was just asked for;
//! - a disturbance written in the scenario with a value other than its default is a
//!   **warning** ([`Check::Warning`]): the file stays valid, and `--execution flight` flies it;
//! - otherwise, and always under `flight`, nothing ([`Check::Ok`]).
//!
//! The command line and the Python package both call [`check`] and word the error in their own
//! syntax; [`crate::Scenario::warnings`] carries the warnings. docs/flight.md states the rule.

use super::{ExecutionKind, ExecutionParams, ScenarioError};

/// One disturbance key of `[execution]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Disturbance {
    /// `wind_mps`, the mean wind speed.
    WindMps,
    /// `wind_dir_deg`, the direction the mean wind blows towards.
    WindDirDeg,
    /// `gust_mps`, the gusts' standard deviation.
    GustMps,
    /// `gust_tau_s`, the gusts' correlation time.
    GustTauS,
    /// `noise_m`, the position measurement noise.
    NoiseM,
}

impl Disturbance {
    /// Every disturbance, in the order of the documentation's table.
    pub const ALL: [Disturbance; 5] = [
        Disturbance::WindMps,
        Disturbance::WindDirDeg,
        Disturbance::GustMps,
        Disturbance::GustTauS,
        Disturbance::NoiseM,
    ];

    /// The key in `[execution]`, e.g. `wind_mps`.
    pub fn key(self) -> &'static str {
        match self {
            Disturbance::WindMps => "wind_mps",
            Disturbance::WindDirDeg => "wind_dir_deg",
            Disturbance::GustMps => "gust_mps",
            Disturbance::GustTauS => "gust_tau_s",
            Disturbance::NoiseM => "noise_m",
        }
    }

    /// The disturbance of an `[execution]` key; `None` for any other key (`kind`,
    /// `fine_step_s`, an unknown one).
    pub fn from_key(key: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|d| d.key() == key)
    }

    /// Its value in `x`.
    pub fn value(self, x: &ExecutionParams) -> f64 {
        match self {
            Disturbance::WindMps => x.wind_mps,
            Disturbance::WindDirDeg => x.wind_dir_deg,
            Disturbance::GustMps => x.gust_mps,
            Disturbance::GustTauS => x.gust_tau_s,
            Disturbance::NoiseM => x.noise_m,
        }
    }
}

/// A disturbance that the execution kind does not fly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unflown {
    /// Which one.
    pub disturbance: Disturbance,
    /// Its value in the execution table checked.
    pub value: f64,
    /// The kind that does not fly it (never `flight`).
    pub kind: ExecutionKind,
}

impl Unflown {
    /// The scenario's warning for it: key `execution.KEY`, "VALUE has no effect with kind =
    /// "KIND" (…)".
    pub fn to_warning(&self) -> ScenarioError {
        ScenarioError::new(
            format!("execution.{}", self.disturbance.key()),
            format!(
                "{} has no effect with kind = \"{}\" (set kind = \"flight\" to fly disturbances)",
                self.value, self.kind
            ),
        )
    }
}

/// What [`check`] found.
#[derive(Clone, Debug, PartialEq)]
#[must_use]
pub enum Check {
    /// Every disturbance present is flown, or none is present.
    Ok,
    /// Disturbances in the scenario that its kind does not fly, in [`Disturbance::ALL`]'s
    /// order: valid, but probably not meant.
    Warning(Vec<Unflown>),
    /// The first disturbance the caller set for this run that the kind does not fly: refused.
    Error(Unflown),
}

/// Applies the rule to `x`, the execution table as it will be flown (the caller's overrides
/// already applied). `overrides` are the disturbances the caller set for this run, in the
/// order given; the error names the first of them.
pub fn check(x: &ExecutionParams, overrides: &[Disturbance]) -> Check {
    if x.kind == ExecutionKind::Flight {
        return Check::Ok;
    }
    let unflown = |disturbance: Disturbance| Unflown { disturbance, value: disturbance.value(x), kind: x.kind };
    if let Some(&first) = overrides.first() {
        return Check::Error(unflown(first));
    }
    let defaults = ExecutionParams::default();
    let list: Vec<Unflown> =
        Disturbance::ALL.into_iter().filter(|d| d.value(x) != d.value(&defaults)).map(unflown).collect();
    if list.is_empty() { Check::Ok } else { Check::Warning(list) }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(kind: ExecutionKind) -> ExecutionParams {
        ExecutionParams { kind, ..ExecutionParams::default() }
    }

    #[test]
    fn flight_flies_every_disturbance_given_either_way() {
        let mut x = table(ExecutionKind::Flight);
        x.wind_mps = 3.0;
        x.noise_m = 0.5;
        assert_eq!(check(&x, &[]), Check::Ok);
        assert_eq!(check(&x, &[Disturbance::WindMps, Disturbance::NoiseM]), Check::Ok);
    }

    #[test]
    fn an_override_without_flight_is_an_error_naming_the_first_given() {
        for kind in [ExecutionKind::Ideal, ExecutionKind::Mavlink] {
            let mut x = table(kind);
            x.gust_tau_s = 2.0;
            x.wind_mps = 4.0;
            // The order given, not the table's: gust_tau_s was given first.
            let want = Unflown { disturbance: Disturbance::GustTauS, value: 2.0, kind };
            assert_eq!(check(&x, &[Disturbance::GustTauS, Disturbance::WindMps]), Check::Error(want));
            // An override equal to the default is still an explicit request: refused.
            let want = Unflown { disturbance: Disturbance::NoiseM, value: 0.0, kind };
            assert_eq!(check(&table(kind), &[Disturbance::NoiseM]), Check::Error(want));
        }
    }

    #[test]
    fn scenario_values_without_flight_are_warnings_in_table_order_and_defaults_are_not() {
        assert_eq!(check(&table(ExecutionKind::Ideal), &[]), Check::Ok);
        let mut x = table(ExecutionKind::Mavlink);
        x.noise_m = 1.5;
        x.wind_dir_deg = 90.0;
        x.gust_tau_s = ExecutionParams::DEFAULT_GUST_TAU_S; // the default: no warning
        let Check::Warning(list) = check(&x, &[]) else { panic!("{:?}", check(&x, &[])) };
        let keys: Vec<&str> = list.iter().map(|u| u.disturbance.key()).collect();
        assert_eq!(keys, ["wind_dir_deg", "noise_m"]);
        assert_eq!(list[1].to_warning().key, "execution.noise_m");
        assert_eq!(
            list[1].to_warning().message,
            "1.5 has no effect with kind = \"mavlink\" (set kind = \"flight\" to fly disturbances)"
        );
    }

    #[test]
    fn keys_round_trip_and_other_keys_are_not_disturbances() {
        for d in Disturbance::ALL {
            assert_eq!(Disturbance::from_key(d.key()), Some(d));
        }
        assert_eq!(Disturbance::from_key("fine_step_s"), None);
        assert_eq!(Disturbance::from_key("kind"), None);
    }
}
