//! The one rule by which a UAV's name becomes a file name (`agents/NAME.jsonl` of a team,
//! `qgc/NAME.plan` and `wpl/NAME.waypoints` of the exports, an agent's default log).
//!
//! 1. Letters, digits, `-`, `_` and `.` are kept; every other character becomes `_`
//!    ([`file_stem`]). A name that leaves only dots (or nothing) becomes `uav<i+1>`, i its
//!    0-based place in the team, so no stem is `.` or `..`.
//! 2. Names that map to the same stem are told apart in team order ([`file_stems`]): the first
//!    keeps it, the next gets `-2`, then `-3`, …, skipping any stem already taken. Stems that
//!    differ only in letter case count as the same, since some file systems do not tell them
//!    apart. So `uav 1` and `uav_1` write `uav_1` and `uav_1-2`, whatever else is in the team.

use crate::Scenario;
use std::collections::HashSet;

/// The stem of the `index`-th name, before it is told apart from the others: rule 1.
pub fn file_stem(name: &str, index: usize) -> String {
    let stem: String =
        name.chars().map(|c| if c.is_ascii_alphanumeric() || "-_.".contains(c) { c } else { '_' }).collect();
    if stem.trim_matches('.').is_empty() { format!("uav{}", index + 1) } else { stem }
}

/// One stem per name, in order, no two the same (ignoring case): rules 1 and 2.
pub fn file_stems<'a>(names: impl IntoIterator<Item = &'a str>) -> Vec<String> {
    let mut taken = HashSet::new();
    let mut out = Vec::new();
    for (i, name) in names.into_iter().enumerate() {
        let base = file_stem(name, i);
        let mut stem = base.clone();
        let mut n = 2;
        while !taken.insert(stem.to_ascii_lowercase()) {
            stem = format!("{base}-{n}");
            n += 1;
        }
        out.push(stem);
    }
    out
}

/// [`file_stems`] of a scenario's UAVs, in `[[uav]]` order.
pub fn uav_file_stems(scenario: &Scenario) -> Vec<String> {
    file_stems(scenario.uavs.iter().map(|u| u.name.as_str()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_that_map_to_one_file_are_told_apart_in_team_order() {
        assert_eq!(file_stems(["uav 1", "uav_1", "uav2"]), ["uav_1", "uav_1-2", "uav2"]);
        // Team order decides who keeps the plain stem.
        assert_eq!(file_stems(["uav_1", "uav 1"]), ["uav_1", "uav_1-2"]);
        // A third, and a name that is itself a suffixed stem.
        assert_eq!(file_stems(["a/b", "a b", "a_b-2", "a:b"]), ["a_b", "a_b-2", "a_b-2-2", "a_b-3"]);
        // Case only: one file on a case-insensitive file system.
        assert_eq!(file_stems(["UAV", "uav"]), ["UAV", "uav-2"]);
    }

    #[test]
    fn characters_outside_the_safe_set_become_underscores_and_dots_only_names_a_place() {
        assert_eq!(file_stem("uav-1_b.c", 0), "uav-1_b.c");
        assert_eq!(file_stem("ü/..\\x", 0), "__.._x");
        assert_eq!(file_stem("..", 4), "uav5");
        assert_eq!(file_stem("", 0), "uav1");
        // A fallback that clashes with a real name is told apart too.
        assert_eq!(file_stems(["uav2", "."]), ["uav2", "uav2-2"]);
        assert_eq!(file_stems(["uav1", "uav2", "uav3"]), ["uav1", "uav2", "uav3"]);
    }
}
