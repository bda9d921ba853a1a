//! The paper's six cases as shipped scenario files, embedded for the demo and for tests.

/// Case 1: one UAV, one node.
pub const CASE1: &str = include_str!("../scenarios/paper/case1.toml");
/// Case 2: two UAVs, one node.
pub const CASE2: &str = include_str!("../scenarios/paper/case2.toml");
/// Case 3: two UAVs, two nodes.
pub const CASE3: &str = include_str!("../scenarios/paper/case3.toml");
/// Case 4: two UAVs, three nodes.
pub const CASE4: &str = include_str!("../scenarios/paper/case4.toml");
/// Case 5: three UAVs, three nodes.
pub const CASE5: &str = include_str!("../scenarios/paper/case5.toml");
/// Case 6: five UAVs, three nodes (the demo).
pub const CASE6: &str = include_str!("../scenarios/paper/case6.toml");

/// The paper's cases in order, as (file stem, TOML text).
pub const PAPER_CASES: [(&str, &str); 6] =
    [("case1", CASE1), ("case2", CASE2), ("case3", CASE3), ("case4", CASE4), ("case5", CASE5), ("case6", CASE6)];
