//! The README against the library's declarations: the key table is the declaration's own
//! rendering, and every default the schema shows is the declared one.

use umbra::scenario::params::{self, Default};

fn readme() -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md");
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

const BEGIN: &str = "<!-- scenario keys: begin (the table of umbra::scenario::params, checked by a test) -->\n";
const END: &str = "<!-- scenario keys: end -->";

#[test]
fn the_readme_key_table_is_the_declaration() {
    let text = readme();
    let start = text.find(BEGIN).expect("README.md has no scenario-key table") + BEGIN.len();
    let end = start + text[start..].find(END).expect("README.md: the key table has no end marker");
    let want = params::markdown_table();
    assert!(
        text[start..end] == want,
        "README.md's scenario-key table differs from umbra::scenario::params; replace it with:\n{want}"
    );
}

/// Each optional key the README's schema shows commented out (`# key = value  # optional…`)
/// under `[planner]` and `[execution]` shows the declared default, and every declared key with
/// a default appears there, as does every declared model key.
#[test]
fn the_readme_schema_shows_the_declared_defaults() {
    let text = readme();
    let mut table = "";
    let mut seen = Vec::new();
    let mut shown_model = Vec::new();
    for line in text.lines() {
        let bare = line.trim_start_matches("# ").trim();
        if bare.starts_with('[') && !bare.starts_with("[[") {
            table = bare.split(']').next().unwrap_or("").trim_start_matches('[');
            continue;
        }
        if bare.starts_with("[[") {
            table = bare.trim_start_matches("[[").split("]]").next().unwrap_or("");
            continue;
        }
        let Some((name, rest)) = bare.split_once('=') else { continue };
        let key = format!("{table}.{}", name.trim());
        if table != "planner" && table != "execution" {
            shown_model.push(key);
            continue;
        }
        let value = rest.split('#').next().unwrap_or("").trim();
        let p = params::param(&key).unwrap_or_else(|| panic!("README.md shows `{key}`, which is not declared"));
        if let Some(default) = p.default_toml() {
            let shown = if value.parse::<f64>().is_ok() && default.parse::<f64>().is_ok() {
                value.parse::<f64>().unwrap() == default.parse::<f64>().unwrap()
            } else {
                value == default
            };
            assert!(shown, "README.md shows `{key} = {value}`; the declared default is {default}");
        }
        seen.push(key);
    }
    for p in params::PARAMS {
        if !matches!(p.default, Default::Required) {
            assert!(seen.iter().any(|k| k == p.key), "README.md's schema does not show `{}`", p.key);
        }
        if p.applies_to == "model" {
            assert!(shown_model.iter().any(|k| k == p.key), "README.md's schema does not show `{}`", p.key);
        }
    }
}
