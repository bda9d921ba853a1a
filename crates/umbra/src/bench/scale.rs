//! What `umbra bench --scale` measures: `rrt` on teams of growing size in three families, at
//! constant density, with the growth exponent fitted from its rows.
//!
//! - `wide-uniform` and `wide-city`: [`wide_area`] over a square of side √(N / 2.5) km (2.5
//!   nodes per km², N UAVs and N nodes, seed 1, the team in place), as
//!   `scenarios/scale/wide-*-n*.toml` ship them;
//! - `dense-ring`: Case 5 extended to N UAVs and N nodes by [`variant`] (`umbra generate
//!   --uavs N --nodes N`), where every UAV hears every node.
//!
//! The rows' flying, timing and memory are the caller's (the command runs each row as its own
//! process, so that each row's peak memory is its own).

use crate::experiment::ExperimentError;
use crate::experiment::generate::variant;
use crate::experiment::wide_area::{Layout, Start, WideArea, wide_area};
use crate::scenario::Scenario;

/// Nodes per km² of the wide-area families.
pub const DENSITY_PER_KM2: f64 = 2.5;

/// The team sizes of the table by default.
pub const SIZES: [usize; 4] = [100, 200, 500, 1000];

/// A family of scenarios at growing N.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Family {
    /// Nodes from a Poisson process over the area.
    WideUniform,
    /// Nodes from the city cluster process over the area.
    WideCity,
    /// Case 5 extended: every UAV hears every node.
    DenseRing,
}

impl Family {
    /// Every family, in the table's order.
    pub const ALL: [Family; 3] = [Family::WideUniform, Family::WideCity, Family::DenseRing];

    /// The family's name in the table and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Family::WideUniform => "wide-uniform",
            Family::WideCity => "wide-city",
            Family::DenseRing => "dense-ring",
        }
    }

    /// The family named `s`.
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.name() == s)
    }

    /// The side of the family's square for N UAVs, km (to the hundredth, as the shipped files
    /// give it); `None` for the dense ring.
    pub fn side_km(self, n: usize) -> Option<f64> {
        (self != Family::DenseRing).then(|| ((n as f64 / DENSITY_PER_KM2).sqrt() * 100.0).round() / 100.0)
    }

    /// The family's scenario with N UAVs and N nodes, named `FAMILY-nN`.
    pub fn scenario(self, n: usize) -> Result<Scenario, ExperimentError> {
        let base = super::case(5);
        let mut s = match (self, self.side_km(n)) {
            (Family::DenseRing, _) | (_, None) => variant(&base, Some(n), Some(n))?,
            (family, Some(side)) => {
                let layout = if family == Family::WideCity { Layout::City } else { Layout::Uniform };
                let w = WideArea {
                    width_m: side * 1e3,
                    height_m: side * 1e3,
                    layout,
                    uavs: n,
                    nodes: n,
                    seed: 1,
                    start: Start::InPlace,
                };
                wide_area(&base, &w)?
            }
        };
        s.name = format!("{}-n{n}", self.name());
        Ok(s)
    }
}

/// One row of the scale table: one family at one N, planned by parts or as one team.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ScaleRow {
    /// The family.
    pub family: Family,
    /// N (UAVs, and nodes).
    pub n: usize,
    /// `planner.local`.
    pub local: bool,
    /// Intervals flown.
    pub intervals: usize,
    /// Median plan time per interval, ms.
    pub plan_ms_median: f64,
    /// 95th percentile, ms.
    pub plan_ms_p95: f64,
    /// The run's peak resident memory, MB, where the system reports it.
    pub peak_rss_mb: Option<f64>,
    /// D.
    pub mean_disguise: f64,
    /// E.
    pub eavesdropping_ratio: f64,
    /// The smallest separation between slots, m ((5) on (13)'s segments).
    pub min_separation_m: Option<f64>,
    /// d_safe, m.
    pub d_safe_m: f64,
    /// Violations at slots and between them.
    pub violations: usize,
    /// The reference beside this row: `rrt-paper`'s median plan time per interval on Case 5,
    /// ms, the mean of its timings just before and just after the row, so that the row's ratio
    /// to it holds when the machine's speed drifts.
    pub reference_ms: f64,
}

impl ScaleRow {
    /// The median plan time as a multiple of the reference beside it.
    pub fn times_reference(&self) -> f64 {
        self.plan_ms_median / self.reference_ms
    }
}

/// The exponent b of plan time ∝ N^b fitted by least squares on log–log axes to the rows of
/// `family` planned by parts (`local`) or as one team; `None` with fewer than two sizes.
pub fn growth_exponent(rows: &[ScaleRow], family: Family, local: bool) -> Option<f64> {
    let points: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.family == family && r.local == local && r.plan_ms_median > 0.0)
        .map(|r| ((r.n as f64).ln(), r.plan_ms_median.ln()))
        .collect();
    let k = points.len() as f64;
    if points.len() < 2 {
        return None;
    }
    let (mx, my) = (points.iter().map(|p| p.0).sum::<f64>() / k, points.iter().map(|p| p.1).sum::<f64>() / k);
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(n: usize, ms: f64) -> ScaleRow {
        ScaleRow {
            family: Family::WideUniform,
            n,
            local: true,
            intervals: 3,
            plan_ms_median: ms,
            plan_ms_p95: ms,
            peak_rss_mb: None,
            mean_disguise: 0.0,
            eavesdropping_ratio: 1.0,
            min_separation_m: None,
            d_safe_m: 20.0,
            violations: 0,
            reference_ms: 4.0,
        }
    }

    #[test]
    fn the_exponent_is_the_log_log_slope() {
        // t = 3·N^1.5 exactly, and a line through two points.
        let rows: Vec<ScaleRow> = [100, 200, 500, 1000].map(|n| row(n, 3.0 * (n as f64).powf(1.5))).into();
        assert!((growth_exponent(&rows, Family::WideUniform, true).unwrap() - 1.5).abs() < 1e-12);
        let two = [row(100, 10.0), row(1000, 100.0)];
        assert!((growth_exponent(&two, Family::WideUniform, true).unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(growth_exponent(&two, Family::WideCity, true), None);
        assert_eq!(growth_exponent(&two[..1], Family::WideUniform, true), None);
    }

    #[test]
    fn the_families_are_the_shipped_scenarios() {
        assert_eq!(Family::WideCity.side_km(100), Some(6.32));
        assert_eq!(Family::WideUniform.side_km(1000), Some(20.0));
        let s = Family::WideCity.scenario(100).unwrap();
        let shipped = Scenario::from_toml_str(include_str!("../../../../scenarios/scale/wide-city-n100.toml")).unwrap();
        assert_eq!((s.uavs.len(), s.nodes.len()), (100, 100));
        assert_eq!(s.uavs, shipped.uavs);
        assert_eq!(
            s.nodes.iter().map(|n| n.position_m).collect::<Vec<_>>(),
            shipped.nodes.iter().map(|n| n.position_m).collect::<Vec<_>>()
        );
        let ring = Family::DenseRing.scenario(50).unwrap();
        let shipped = Scenario::from_toml_str(include_str!("../../../../scenarios/scale/n50-m50.toml")).unwrap();
        assert_eq!(ring.uavs, shipped.uavs);
        for f in Family::ALL {
            assert_eq!(Family::from_name(f.name()), Some(f));
        }
    }
}
