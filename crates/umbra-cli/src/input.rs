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

/// Reads and validates a scenario file.
pub fn load_scenario(path: &Path) -> anyhow::Result<Scenario> {
    let text = read_text(path)?;
    Scenario::from_toml_str(&text).map_err(|e| bad(format!("{}: {e}", path.display())))
}

/// Applies `KEY=VALUE` overrides (`--set`) to a scenario by editing its TOML form, so the
/// same schema and validation apply. Keys are dotted paths with 0-based array indices,
/// e.g. `planner.samples` or `uav[1].speed_mps`; values are TOML (bare words are strings).
pub fn set_keys(scenario: &Scenario, sets: &[String]) -> anyhow::Result<Scenario> {
    let mut doc: toml::Table = toml::from_str(&scenario.to_toml_string())?;
    for kv in sets {
        let (key, value) = kv.split_once('=').ok_or_else(|| bad(format!("--set {kv}: expected KEY=VALUE")))?;
        set_path(&mut doc, key.trim(), parse_value(value.trim())).map_err(|e| bad(format!("--set {kv}: {e}")))?;
    }
    let text = toml::to_string(&doc)?;
    Scenario::from_toml_str(&text).map_err(|e| bad(format!("after --set: key `{}`: {}", e.key, e.message)))
}

/// A TOML value, or the text itself as a string.
fn parse_value(text: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {text}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(text.to_string()))
}

/// Top-level tables a scenario may omit, which `--set` creates when needed.
const OPTIONAL_TABLES: [&str; 1] = ["execution"];

fn set_path(doc: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    let mut table = doc;
    for (k, part) in parts.iter().enumerate() {
        let (name, index) = match part.split_once('[') {
            Some((n, rest)) => {
                let i = rest.strip_suffix(']').and_then(|i| i.parse::<usize>().ok());
                (n, Some(i.ok_or_else(|| format!("`{part}`: expected name[index]"))?))
            }
            None => (*part, None),
        };
        let last = k + 1 == parts.len();
        if last && index.is_none() {
            // An integer where the schema has a float is a float: `slot_s=1` means 1.0.
            let value = match (table.get(name), value) {
                (Some(toml::Value::Float(_)), toml::Value::Integer(i)) => toml::Value::Float(i as f64),
                (_, v) => v,
            };
            table.insert(name.to_string(), value);
            return Ok(());
        }
        // Optional tables (`[execution]`) may be absent from the written scenario: create them,
        // and let the schema reject names it does not know.
        if index.is_none() && !table.contains_key(name) && OPTIONAL_TABLES.contains(&name) {
            table.insert(name.to_string(), toml::Value::Table(toml::Table::new()));
        }
        let entry = table.get_mut(name).ok_or_else(|| format!("no key `{name}` in the scenario"))?;
        let next = match (entry, index) {
            (toml::Value::Array(items), Some(i)) => {
                let len = items.len();
                items.get_mut(i).ok_or_else(|| format!("`{name}` has {len} entries; index {i} is out of range"))?
            }
            (e, None) => e,
            (_, Some(_)) => return Err(format!("`{name}` is not an array")),
        };
        if last {
            *next = value;
            return Ok(());
        }
        table = next.as_table_mut().ok_or_else(|| format!("`{name}` is not a table"))?;
    }
    Ok(())
}
