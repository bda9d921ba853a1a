//! Planners named in text: one name, or a comma-separated list of them, as `umbra compare
//! --planners` and the Python package take them.

use super::ExperimentError;
use crate::scenario::PlannerKind;

/// The built-in planner called `name` (surrounding spaces ignored).
pub fn planner_kind(name: &str) -> Result<PlannerKind, ExperimentError> {
    PlannerKind::from_name(name.trim()).ok_or_else(|| ExperimentError::UnknownPlanner { name: name.to_string() })
}

/// The planners of a comma-separated list, in its order: at least one, each at most once
/// (empty items, such as a trailing comma, are skipped).
pub fn planner_list(list: &str) -> Result<Vec<PlannerKind>, ExperimentError> {
    let kinds = list.split(',').filter(|s| !s.trim().is_empty()).map(planner_kind).collect::<Result<Vec<_>, _>>()?;
    if kinds.is_empty() {
        return Err(ExperimentError::NoPlanners);
    }
    if let Some(k) = first_repeat(&kinds) {
        return Err(ExperimentError::RepeatedPlanner { name: k.to_string() });
    }
    Ok(kinds)
}

/// The first item that also comes earlier in `items`.
pub(crate) fn first_repeat<T: PartialEq>(items: &[T]) -> Option<&T> {
    items.iter().enumerate().find_map(|(i, k)| items[..i].contains(k).then_some(k))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(e: ExperimentError) -> String {
        match e {
            ExperimentError::NoPlanners
            | ExperimentError::UnknownPlanner { .. }
            | ExperimentError::RepeatedPlanner { .. } => e.to_string(),
            other => panic!("not a planner error: {other}"),
        }
    }

    #[test]
    fn lists_parse_in_order_and_refuse_repeats_and_unknown_names() {
        assert_eq!(planner_list(" rrt, random ,").unwrap(), vec![PlannerKind::Rrt, PlannerKind::Random]);
        assert_eq!(planner_kind(" rrt-paper ").unwrap(), PlannerKind::RrtPaper);
        assert_eq!(message(planner_list(",").unwrap_err()), "name at least one planner");
        assert!(message(planner_list("random,rrt,random").unwrap_err()).starts_with("`random` is named twice"));
        let unknown = message(planner_list("rrt,astar").unwrap_err());
        assert!(unknown.starts_with("unknown planner `astar`; expected one of: rrt, rrt-paper"), "{unknown}");
        assert_eq!(first_repeat(&[1, 2, 3, 2, 1]), Some(&2));
        assert_eq!(first_repeat::<i32>(&[]), None);
    }
}
