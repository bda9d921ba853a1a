//! `--strict`: exit status 4 when a run or an evaluation breaks a constraint, after its outputs
//! are written as usual.

use umbra::Scenario;
use umbra::evaluate::Evaluation;
use umbra::evaluate::continuous::ContinuousEvaluation;

/// The constraints a `--strict` command found broken: exit status 4.
#[derive(Debug)]
pub struct ConstraintsViolated {
    /// `umbra run`, `umbra evaluate`, …
    pub command: &'static str,
    /// Each broken constraint with its count, e.g. `12 steps break (10)`.
    pub broken: Vec<String>,
}

impl std::fmt::Display for ConstraintsViolated {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} --strict: constraints violated ({}); exit status 4", self.command, self.broken.join("; "))
    }
}

impl std::error::Error for ConstraintsViolated {}

/// Every broken constraint of an evaluation at slots and of its between-slot check, counted.
/// Under a continuous execution (`flight`, `mavlink`) the flown steps are not moves of (13) by
/// design; there the dynamics are the bounds of (1) checked on the flown track instead.
pub fn broken(s: &Scenario, e: &Evaluation, between: Option<&ContinuousEvaluation>) -> Vec<String> {
    let mut out = Vec::new();
    let mut add = |count: usize, what: &str| {
        if count > 0 {
            out.push(format!("{count} {what}"));
        }
    };
    let c = &e.violation_counts;
    add(c.eavesdropping, "steps break (10)");
    add(c.safety, "steps break (11)");
    add(c.mean_distance, "(interval, UAV, node) triples break (12)");
    add(c.obstacle, "steps have a UAV inside an obstacle");
    add(c.start, "UAVs do not start at the scenario's start");
    if !s.execution.kind.flies_continuously() {
        add(c.dynamics, "UAV-steps are not moves of (13)");
    }
    if let Some(b) = between {
        let v = &b.violations;
        add(v.eavesdropping, "instants between slots break (4)");
        add(v.safety, "instants between slots break (5)");
        add(v.mean_distance, "(interval, UAV, node) triples break (6) between slots");
        add(v.obstacle, "instants between slots have a UAV inside an obstacle");
        add(b.obstacle_segments.unwrap_or(0), "segments enter an obstacle");
        add(b.bounds.map_or(0, |k| k.violations), "fine steps break the bounds of (1)");
    }
    out
}

/// `Ok` when nothing is broken or `strict` is off; [`ConstraintsViolated`] otherwise.
pub fn check(
    strict: bool,
    command: &'static str,
    s: &Scenario,
    e: &Evaluation,
    between: Option<&ContinuousEvaluation>,
) -> anyhow::Result<()> {
    let broken = broken(s, e, between);
    if strict && !broken.is_empty() {
        return Err(anyhow::Error::new(ConstraintsViolated { command, broken }));
    }
    Ok(())
}
