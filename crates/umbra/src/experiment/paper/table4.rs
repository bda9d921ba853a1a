//! Table IV: operation counts of evaluating one path combination (line 8 of Algorithm 1) and
//! of growing one tree (line 2), counted in the code that performs them, and the growth
//! exponent of the tree's count in R.

use super::{Settings, combination_ops, published, tree_ops_seeded};
use crate::experiment::{ExperimentError, ExperimentObserver};
use crate::plan::ops::OpCount;
use crate::scenarios::CASE5;

/// Evaluating one combination of N paths against M nodes (L = 15).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CombinationRow {
    /// N.
    pub n: usize,
    /// M.
    pub m: usize,
    /// The combination's own operations (per-path terms precomputed).
    pub ops: OpCount,
    /// The N paths' precomputation.
    pub paths: OpCount,
    /// The paper's FPO.
    pub paper_fpo: f64,
}

/// Growing one tree of R samples for Case 5's uav1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TreeRow {
    /// R.
    pub samples: usize,
    /// The operations.
    pub ops: OpCount,
    /// The paper's count, GFPO.
    pub paper_gfpo: f64,
}

/// How the tree's FPO count grows from the first R to the last: count ∝ R^exponent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GrowthExponent {
    /// The first R.
    pub r_first: f64,
    /// The last R.
    pub r_last: f64,
    /// FPO at the first R.
    pub fpo_first: f64,
    /// FPO at the last R.
    pub fpo_last: f64,
}

impl GrowthExponent {
    /// How many times the FPO count grows.
    pub fn fpo_ratio(&self) -> f64 {
        self.fpo_last / self.fpo_first
    }

    /// How many times R grows.
    pub fn r_ratio(&self) -> f64 {
        self.r_last / self.r_first
    }

    /// [`empirical_exponent`] of the two.
    pub fn exponent(&self) -> f64 {
        empirical_exponent(self.r_first, self.fpo_first, self.r_last, self.fpo_last)
    }
}

/// The exponent k of y ∝ x^k through (x0, y0) and (x1, y1): ln(y1/y0) / ln(x1/x0).
pub fn empirical_exponent(x0: f64, y0: f64, x1: f64, y1: f64) -> f64 {
    (y1 / y0).ln() / (x1 / x0).ln()
}

/// Table IV.
#[derive(Clone, Debug, PartialEq)]
pub struct Table4 {
    /// Combinations at M = 4 for the paper's N values, then at N = 3 for its M values.
    pub combinations: Vec<CombinationRow>,
    /// Trees at the paper's R values.
    pub trees: Vec<TreeRow>,
    /// The trees' growth from the first R to the last (`None` without trees).
    pub growth: Option<GrowthExponent>,
}

/// Table IV on shipped Case 5, the tree drawn from [`Settings::seed`]. Counts only: nothing
/// flies, and `observer` is not called.
pub fn table4(settings: &Settings, observer: &dyn ExperimentObserver) -> Result<Table4, ExperimentError> {
    let _ = observer;
    let c5 = settings.shipped("case5", CASE5)?;
    let t = published().table4;
    let combinations = t
        .combination_n
        .iter()
        .zip(&t.combination_n_fpo)
        .map(|(&n, &f)| (n, 4, f))
        .chain(t.combination_m.iter().zip(&t.combination_m_fpo).map(|(&m, &f)| (3, m, f)))
        .map(|(n, m, paper_fpo)| {
            let (ops, paths) = combination_ops(&c5, n, m)?;
            Ok(CombinationRow { n, m, ops, paths, paper_fpo })
        })
        .collect::<Result<Vec<_>, ExperimentError>>()?;
    let trees: Vec<TreeRow> = t
        .tree_r
        .iter()
        .zip(&t.tree_gfpo)
        .map(|(&r, &g)| TreeRow { samples: r, ops: tree_ops_seeded(&c5, r, settings.seed), paper_gfpo: g })
        .collect();
    let growth = match (trees.first(), trees.last()) {
        (Some(a), Some(b)) => Some(GrowthExponent {
            r_first: a.samples as f64,
            r_last: b.samples as f64,
            fpo_first: a.ops.fpo as f64,
            fpo_last: b.ops.fpo as f64,
        }),
        _ => None,
    };
    Ok(Table4 { combinations, trees, growth })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponent_of_exact_powers() {
        // y = x²: from (10, 100) to (1000, 10⁶), ln(10⁴)/ln(10²) = 2.
        assert!((empirical_exponent(10.0, 100.0, 1000.0, 1e6) - 2.0).abs() < 1e-12);
        // y = 3·x: linear, whatever the constant.
        assert!((empirical_exponent(1000.0, 3000.0, 6000.0, 18000.0) - 1.0).abs() < 1e-12);
        // y = x^1.5 from x = 4 to 16: 8 to 64, ln 8 / ln 4 = 1.5.
        let g = GrowthExponent { r_first: 4.0, r_last: 16.0, fpo_first: 8.0, fpo_last: 64.0 };
        assert_eq!((g.fpo_ratio(), g.r_ratio()), (8.0, 4.0));
        assert!((g.exponent() - 1.5).abs() < 1e-12);
    }

    #[test]
    fn rows_follow_the_paper_and_the_first_is_hand_counted() {
        let t = table4(&Settings::default(), &()).unwrap();
        assert_eq!(t.combinations.len(), 12);
        assert_eq!(t.trees.len(), 6);
        // N = 3, M = 4 is the first M row: L·(M·(N+2) + pairs·9) + 2N − 1 = 15·(20 + 27) + 5 = 710.
        let c = t.combinations.iter().find(|c| (c.n, c.m) == (3, 4)).unwrap();
        assert_eq!(c.ops.fpo, 710);
        assert_eq!(c.paper_fpo, 2630.0);
        let g = t.growth.unwrap();
        assert_eq!((g.r_first, g.r_last), (1000.0, 6000.0));
        assert_eq!(g.fpo_first, t.trees[0].ops.fpo as f64);
        // Umbra's tree growth is near-linear in R.
        assert!(g.exponent() > 0.9 && g.exponent() < 1.5, "{}", g.exponent());
    }
}
