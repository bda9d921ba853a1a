//! Reading user input, with errors that name the file, the key and the line.

use std::fmt;
use std::path::Path;
use umbra::Scenario;

/// An error caused by the user's input; the process exits with code 2.
#[derive(Debug)]
pub struct BadInput(pub String);

impl fmt::Display for BadInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

/// Shorthand for a bad-input error.
pub fn bad(msg: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(BadInput(msg.into()))
}

/// Reads a text file, or fails with a bad-input error naming it.
pub fn read_text(path: &Path) -> anyhow::Result<String> {
    std::fs::read_to_string(path).map_err(|e| bad(format!("{}: cannot read: {e}", path.display())))
}

/// Reads and validates a scenario file, printing its warnings ([`Scenario::warnings`]) on
/// stderr.
pub fn load_scenario(path: &Path) -> anyhow::Result<Scenario> {
    let (s, warnings) = read_scenario(path)?;
    for w in warnings {
        eprintln!("warning: {}: {w}", path.display());
    }
    Ok(s)
}

/// Reads and validates a scenario file; returns it with its warnings (with lines).
pub fn read_scenario(path: &Path) -> anyhow::Result<(Scenario, Vec<umbra::ScenarioError>)> {
    let text = read_text(path)?;
    Scenario::from_toml_str_with_warnings(&text).map_err(|e| bad(format!("{}: {e}", path.display())))
}

/// Applies `KEY=VALUE` overrides (`--set`) to a scenario ([`Scenario::with_overrides`]): keys
/// are dotted paths with 0-based array indices, e.g. `planner.samples` or `uav[1].speed_mps`;
/// values are TOML (bare words are strings).
pub fn set_keys(scenario: &Scenario, sets: &[String]) -> anyhow::Result<Scenario> {
    let mut pairs = Vec::with_capacity(sets.len());
    for kv in sets {
        let (key, value) = kv.split_once('=').ok_or_else(|| bad(format!("--set {kv}: expected KEY=VALUE")))?;
        pairs.push((key.trim(), value.trim()));
    }
    scenario.with_overrides(pairs.iter().copied()).map_err(|e| {
        let given = pairs.iter().zip(sets).find(|((k, _), _)| *k == e.key).map(|(_, kv)| kv.as_str());
        match given {
            Some(kv) => bad(format!("--set {kv}: {}", e.message)),
            None => bad(format!("after --set: key `{}`: {}", e.key, e.message)),
        }
    })
}
