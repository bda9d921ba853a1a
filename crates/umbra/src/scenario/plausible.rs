//! Plausible physical ranges: a value outside is valid but probably a unit mistake, and
//! [`super::Scenario::warnings`] says so, naming the key and the likely mistake.
//!
//! The ranges are declared once, in [`PLAUSIBLE`]. They are wide: every shipped scenario and
//! the paper's settings lie well inside them, and a value outside is either a vehicle no UAV
//! is, or a number written in another unit (degrees for radians, milliseconds for seconds,
//! km/h for m/s).

use super::{ExecutionKind, Scenario, ScenarioError, Track};

/// What a value outside a range most likely is: another unit, and the factor that converts a
/// number written in it to the range's unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mistake {
    /// The question the warning asks, e.g. `degrees mistaken for radians?`.
    pub hint: &'static str,
    /// The unit the number was probably written in, e.g. `°/s`.
    pub written_in: &'static str,
    /// The number in the range's unit per unit written, e.g. π/180.
    pub factor: f64,
}

/// A plausible range `[min, max]` of a quantity, in `unit`, and the mistake a value above
/// `max` most likely is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// What the quantity is, for the warning.
    pub what: &'static str,
    /// The unit of `min` and `max`.
    pub unit: &'static str,
    /// Smallest plausible value.
    pub min: f64,
    /// Largest plausible value.
    pub max: f64,
    /// The likely mistake behind a value above `max`, if there is one.
    pub above: Option<Mistake>,
}

/// Every plausible range that [`super::Scenario::warnings`] checks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plausible {
    /// A UAV's speed V_i (`uav[i].speed_mps`).
    pub uav_speed_mps: Range,
    /// A UAV's turn rate U_i (`uav[i].turn_rate_rps`).
    pub turn_rate_rps: Range,
    /// A UAV's climb rate W_i (`uav[i].climb_rate_mps`).
    pub climb_rate_mps: Range,
    /// The slot length τ (`mission.slot_s`).
    pub slot_s: Range,
    /// A moving node's speed (`node[j].velocity_mps`, or between two waypoints of
    /// `node[j].track`).
    pub node_speed_mps: Range,
    /// The mean wind under `flight` (`execution.wind_mps`).
    pub wind_mps: Range,
    /// The mean wind under `flight` as a share of the slowest UAV's airspeed. A share of 1 or
    /// more cannot be flown: [`super::Scenario::validate`] refuses it.
    pub wind_to_airspeed: Range,
}

/// The plausible ranges. A fixed-wing UAV at 30 m/s banked 60° turns at
/// g·tan 60°/V = 9.81·1.732/30 = 0.57 rad/s, the paper's U_i is 1 rad/s, and π rad/s (half a
/// turn per second) is beyond any airframe; the paper's τ is 1 s; ground nodes are vehicles
/// or people, at most 70 m/s (252 km/h).
pub const PLAUSIBLE: Plausible = Plausible {
    uav_speed_mps: Range {
        what: "a UAV's speed",
        unit: "m/s",
        min: 1.0,
        max: 120.0,
        above: Some(Mistake { hint: "km/h mistaken for m/s?", written_in: "km/h", factor: 1.0 / 3.6 }),
    },
    turn_rate_rps: Range {
        what: "a UAV's turn rate",
        unit: "rad/s",
        min: 0.01,
        max: std::f64::consts::PI,
        above: Some(Mistake {
            hint: "degrees mistaken for radians?",
            written_in: "°/s",
            factor: std::f64::consts::PI / 180.0,
        }),
    },
    climb_rate_mps: Range {
        what: "a UAV's climb rate",
        unit: "m/s",
        min: 0.1,
        max: 50.0,
        above: Some(Mistake { hint: "feet per minute mistaken for m/s?", written_in: "ft/min", factor: 0.00508 }),
    },
    slot_s: Range {
        what: "a slot's length",
        unit: "s",
        min: 0.01,
        max: 60.0,
        above: Some(Mistake { hint: "milliseconds mistaken for seconds?", written_in: "ms", factor: 1e-3 }),
    },
    node_speed_mps: Range {
        what: "a ground node's speed",
        unit: "m/s",
        min: 0.0,
        max: 70.0,
        above: Some(Mistake { hint: "km/h mistaken for m/s?", written_in: "km/h", factor: 1.0 / 3.6 }),
    },
    wind_mps: Range {
        what: "the mean wind",
        unit: "m/s",
        min: 0.0,
        max: 40.0,
        above: Some(Mistake { hint: "km/h mistaken for m/s?", written_in: "km/h", factor: 1.0 / 3.6 }),
    },
    wind_to_airspeed: Range { what: "the wind's share of airspeed", unit: "", min: 0.0, max: 0.5, above: None },
};

impl Range {
    /// The warning for `value` at `key`, if it lies outside the range.
    pub fn check(&self, key: impl Into<String>, value: f64) -> Option<ScenarioError> {
        if (self.min..=self.max).contains(&value) {
            return None;
        }
        let unit = if self.unit.is_empty() { String::new() } else { format!(" {}", self.unit) };
        let mut message = format!(
            "{}{unit} is {} the plausible {}–{}{unit} for {}",
            number(value),
            if value > self.max { "above" } else { "below" },
            number(self.min),
            number(self.max),
            self.what
        );
        if let (Some(m), true) = (self.above, value > self.max) {
            message +=
                &format!(": {} ({} {} is {}{unit})", m.hint, number(value), m.written_in, number(value * m.factor));
        }
        Some(ScenarioError::new(key, message))
    }
}

/// A number with at most 4 decimals, and no trailing zeros.
fn number(v: f64) -> String {
    let s = format!("{v:.4}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.') } else { &s };
    s.to_string()
}

/// The warnings of [`PLAUSIBLE`] for a scenario, in key order.
pub(super) fn warnings(s: &Scenario) -> Vec<ScenarioError> {
    let p = &PLAUSIBLE;
    let mut out = Vec::new();
    out.extend(p.slot_s.check("mission.slot_s", s.mission.slot_s));
    for (i, u) in s.uavs.iter().enumerate() {
        out.extend(p.uav_speed_mps.check(format!("uav[{i}].speed_mps"), u.speed_mps));
        out.extend(p.turn_rate_rps.check(format!("uav[{i}].turn_rate_rps"), u.turn_rate_rps));
        out.extend(p.climb_rate_mps.check(format!("uav[{i}].climb_rate_mps"), u.climb_rate_mps));
    }
    for (j, n) in s.nodes.iter().enumerate() {
        match &n.track {
            None => {}
            Some(Track::Velocity { velocity_mps: v, .. }) => {
                let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                out.extend(p.node_speed_mps.check(format!("node[{j}].velocity_mps"), speed));
            }
            Some(Track::Waypoints(w)) => {
                // The fastest leg, named by the waypoint that ends it.
                let fastest = w
                    .windows(2)
                    .enumerate()
                    .map(|(k, l)| {
                        (k + 1, crate::model::distance(&l[0].position_m, &l[1].position_m) / (l[1].t_s - l[0].t_s))
                    })
                    .fold(None, |best: Option<(usize, f64)>, (k, v)| match best {
                        Some((_, b)) if b >= v => best,
                        _ => Some((k, v)),
                    });
                if let Some((k, v)) = fastest {
                    out.extend(p.node_speed_mps.check(format!("node[{j}].track[{k}]"), v));
                }
            }
        }
    }
    let x = &s.execution;
    if x.kind == ExecutionKind::Flight {
        out.extend(p.wind_mps.check("execution.wind_mps", x.wind_mps));
        let slowest = s.uavs.iter().map(|u| u.speed_mps).fold(f64::INFINITY, f64::min);
        if let Some(mut w) = p.wind_to_airspeed.check("execution.wind_mps", x.wind_mps / slowest) {
            w.message = format!(
                "{} m/s is {} of the slowest UAV's airspeed ({} m/s), above the plausible {}: into the wind its \
                 ground speed is at most V − w = {} m/s, and it falls behind (13)'s plan by w metres every second \
                 (docs/flight.md)",
                number(x.wind_mps),
                number(x.wind_mps / slowest),
                number(slowest),
                number(p.wind_to_airspeed.max),
                number(slowest - x.wind_mps)
            );
            out.push(w);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenarios::CASE1;

    /// Case 1 with `from` replaced by `to` (which must occur), and its warnings with lines.
    fn warnings_of(from: &str, to: &str) -> Vec<ScenarioError> {
        assert!(CASE1.contains(from), "{from}");
        Scenario::from_toml_str_with_warnings(&CASE1.replacen(from, to, 1)).unwrap().1
    }

    #[test]
    fn warnings_name_the_key_the_line_and_the_unit_mistake() {
        // 57.3°/s · π/180 = 1.000073 rad/s. Line 44 of Case 1 holds turn_rate_rps.
        let w = warnings_of("turn_rate_rps = 1.0", "turn_rate_rps = 57.3");
        assert_eq!(w.len(), 1, "{w:?}");
        assert_eq!((w[0].key.as_str(), w[0].line), ("uav[0].turn_rate_rps", Some(44)));
        assert_eq!(
            w[0].message,
            "57.3 rad/s is above the plausible 0.01–3.1416 rad/s for a UAV's turn rate: degrees mistaken for radians? \
             (57.3 °/s is 1.0001 rad/s)"
        );
        // 1000 ms = 1 s; line 9.
        let w = warnings_of("slot_s = 1.0", "slot_s = 1000.0");
        assert_eq!((w.len(), w[0].key.as_str(), w[0].line), (1, "mission.slot_s", Some(9)));
        assert!(w[0].message.ends_with("milliseconds mistaken for seconds? (1000 ms is 1 s)"), "{}", w[0].message);
        // 108 km/h = 30 m/s.
        let w = warnings_of("speed_mps = 30.0", "speed_mps = 108.0");
        assert!(w.is_empty(), "108 m/s is within 1–120 m/s: {w:?}");
        let w = warnings_of("speed_mps = 30.0", "speed_mps = 360.0");
        assert_eq!(w[0].key, "uav[0].speed_mps");
        assert!(w[0].message.ends_with("km/h mistaken for m/s? (360 km/h is 100 m/s)"), "{}", w[0].message);
        // 500 ft/min · 0.00508 = 2.54 m/s.
        let w = warnings_of("climb_rate_mps = 10.0", "climb_rate_mps = 500.0");
        assert!(
            w[0].message.ends_with("feet per minute mistaken for m/s? (500 ft/min is 2.54 m/s)"),
            "{}",
            w[0].message
        );
        // Below a range there is no likely unit, only the range.
        let w = warnings_of("speed_mps = 30.0", "speed_mps = 0.5");
        assert_eq!(w[0].message, "0.5 m/s is below the plausible 1–120 m/s for a UAV's speed");
    }

    #[test]
    fn warnings_for_node_speeds_by_velocity_and_by_waypoints() {
        // |(600, 800)| = 1000 m/s; 1000 km/h = 277.7778 m/s. The node's table starts at line 48.
        let node = "[[node]]\nname = \"node1\"\nposition_m = [0.0, 0.0, 0.0]\n";
        let w = warnings_of(node, &format!("{node}velocity_mps = [600.0, 800.0]\n"));
        assert_eq!((w.len(), w[0].key.as_str(), w[0].line), (1, "node[0].velocity_mps", Some(51)));
        assert!(w[0].message.starts_with("1000 m/s is above the plausible 0–70 m/s for a ground node's speed"));
        assert!(w[0].message.ends_with("(1000 km/h is 277.7778 m/s)"), "{}", w[0].message);
        // Legs of 100 m in 10 s (10 m/s) and 3000 m in 10 s (300 m/s): the second, ending at
        // waypoint 2, is named.
        let track = "[[node]]\nname = \"node1\"\n[[node.track]]\nt_s = 0.0\nposition_m = [0.0, 0.0]\n[[node.track]]\nt_s = 10.0\nposition_m = [100.0, 0.0]\n[[node.track]]\nt_s = 20.0\nposition_m = [100.0, 3000.0]\n";
        let w = warnings_of(node, track);
        assert_eq!(w.len(), 1, "{w:?}");
        assert_eq!(w[0].key, "node[0].track[2]");
        assert!(w[0].message.starts_with("300 m/s is above"), "{}", w[0].message);
        // 50 m/s is plausible for a car on a motorway.
        assert!(warnings_of(node, &format!("{node}velocity_mps = [30.0, 40.0]\n")).is_empty());
    }

    #[test]
    fn wind_warnings_and_the_refusal_of_wind_at_airspeed() {
        let flight = |wind: f64| format!("{CASE1}\n[execution]\nkind = \"flight\"\nwind_mps = {wind:?}\n");
        // 12 m/s against Case 1's 30 m/s: 0.4 of airspeed, plausible.
        assert!(Scenario::from_toml_str_with_warnings(&flight(12.0)).unwrap().1.is_empty());
        // 18/30 = 0.6 > 0.5; into the wind 30 − 18 = 12 m/s.
        let (_, w) = Scenario::from_toml_str_with_warnings(&flight(18.0)).unwrap();
        assert_eq!(w.len(), 1, "{w:?}");
        assert_eq!(w[0].key, "execution.wind_mps");
        assert!(w[0].message.starts_with("18 m/s is 0.6 of the slowest UAV's airspeed (30 m/s)"), "{}", w[0].message);
        assert!(w[0].message.contains("V − w = 12 m/s"), "{}", w[0].message);
        // At and above airspeed: refused, naming the key and the UAV.
        for wind in [30.0, 1000.0] {
            let e = Scenario::from_toml_str(&flight(wind)).unwrap_err();
            assert_eq!(e.key, "execution.wind_mps", "{e}");
            assert!(
                e.message.contains("at or above the slowest UAV's airspeed (`uav1`, uav[0].speed_mps = 30 m/s)"),
                "{e}"
            );
            assert!(e.line.is_some(), "{e}");
        }
        // Under `ideal` a wind is not flown: the existing warning, not a refusal.
        let ideal = format!("{CASE1}\n[execution]\nkind = \"ideal\"\nwind_mps = 1000.0\n");
        let (_, w) = Scenario::from_toml_str_with_warnings(&ideal).unwrap();
        assert!(w.len() == 1 && w[0].message.contains("has no effect"), "{w:?}");
        // A wind over 40 m/s is a storm no UAV flies: km/h? (The UAV is made fast enough for it.)
        let fast = flight(90.0).replacen("speed_mps = 30.0", "speed_mps = 100.0", 1);
        let (_, w) = Scenario::from_toml_str_with_warnings(&fast).unwrap();
        assert_eq!(w.len(), 2, "{w:?}");
        assert!(w[0].message.ends_with("km/h mistaken for m/s? (90 km/h is 25 m/s)"), "{}", w[0].message);
        assert!(w[1].message.starts_with("90 m/s is 0.9 of"), "{}", w[1].message);
    }

    /// Every scenario the project ships is free of warnings: the ranges are wide enough.
    #[test]
    fn shipped_scenarios_have_no_warnings() {
        fn tomls(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
            for e in std::fs::read_dir(dir).unwrap() {
                let p = e.unwrap().path();
                if p.is_dir() {
                    tomls(&p, out);
                } else if p.extension().is_some_and(|x| x == "toml") {
                    out.push(p);
                }
            }
        }
        let mut files = Vec::new();
        tomls(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios"), &mut files);
        assert!(files.len() >= 25, "{files:?}");
        for f in files {
            let text = std::fs::read_to_string(&f).unwrap();
            let (_, w) =
                Scenario::from_toml_str_with_warnings(&text).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
            assert!(w.is_empty(), "{}: {w:?}", f.display());
        }
    }
}
