//! Overriding keys of a scenario by their dotted paths (`planner.samples`, `uav[1].speed_mps`),
//! through the scenario's TOML form, so the same schema and validation apply.

use super::{Scenario, ScenarioError};

/// Top-level tables a scenario may omit, which an override creates when needed.
const OPTIONAL_TABLES: [&str; 2] = ["execution", "origin"];

impl Scenario {
    /// This scenario with each `(key, value)` applied in order: `key` is a dotted path with
    /// 0-based array indices (`planner.samples`, `uav[1].speed_mps`), `value` is TOML text
    /// (`1000`, `[0.0, 1.0, 400.0]`, `"rrt"`; a bare word is taken as a string). An integer
    /// where the schema has a number means that number (`slot_s = 1` is 1.0). The result is
    /// validated.
    ///
    /// Errors name the override's key; a key the schema does not know is an error.
    pub fn with_overrides<'a>(
        &self,
        overrides: impl IntoIterator<Item = (&'a str, &'a str)>,
    ) -> Result<Scenario, ScenarioError> {
        let text = self.to_toml_string();
        let mut doc: toml::Table = toml::from_str(&text)
            .map_err(|e| ScenarioError::new("", format!("the scenario's own TOML does not parse: {e}")))?;
        for (key, value) in overrides {
            let key = key.trim();
            set_path(&mut doc, key, parse_value(value.trim())).map_err(|m| ScenarioError::new(key, m))?;
        }
        let text = toml::to_string(&doc).map_err(|e| ScenarioError::new("", format!("cannot write TOML: {e}")))?;
        Scenario::from_toml_str(&text).map_err(|mut e| {
            e.line = None; // the line of a generated document means nothing to the user
            e
        })
    }
}

/// A TOML value, or the text itself as a string.
fn parse_value(text: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {text}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(text.to_string()))
}

fn set_path(doc: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    if key.is_empty() {
        return Err("empty key".into());
    }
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
            if let (Some(toml::Value::Table(t)), false) = (table.get(name), value.is_table()) {
                let example = t.keys().next().map_or("KEY", String::as_str);
                return Err(format!("`{name}` is a table: set one of its keys, e.g. `{key}.{example}=VALUE`"));
            }
            // A position is given one way: setting one form replaces the other.
            match name {
                "position_geo" => drop(table.remove("position_m")),
                "position_m" => drop(table.remove("position_geo")),
                _ => {}
            }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_apply_and_name_their_key() {
        let s = Scenario::from_toml_str(crate::scenarios::CASE5).unwrap();
        let t = s
            .with_overrides([("planner.samples", "1000"), ("uav[1].speed_mps", "20"), ("execution.wind_mps", "3")])
            .unwrap();
        assert_eq!(t.planner.tree.samples, 1000);
        assert_eq!(t.uavs[1].speed_mps, 20.0);
        assert_eq!(t.execution.wind_mps, 3.0);
        let e = s.with_overrides([("uav[7].speed_mps", "20")]).unwrap_err();
        assert_eq!(e.key, "uav[7].speed_mps");
        assert!(e.message.contains("out of range"), "{e}");
        let e = s.with_overrides([("planner.samples", "0")]).unwrap_err();
        assert_eq!(e.key, "planner.samples");
        assert!(s.with_overrides([("planner.colour", "1")]).is_err());
    }

    #[test]
    fn a_table_replaced_by_a_value_is_refused_in_the_schema_words() {
        let s = Scenario::from_toml_str(crate::scenarios::CASE1).unwrap();
        let e = s.with_overrides([("mission", "5")]).unwrap_err();
        assert_eq!(e.key, "mission");
        assert!(e.message.starts_with("`mission` is a table: set one of its keys, e.g. `mission."), "{e}");
        assert!(!e.message.contains("Raw"), "{e}");
    }
}
