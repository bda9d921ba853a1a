//! The between-slot figures of one run: the tracking error under `flight`, and the SNR and
//! separation at every fine instant.

use super::run::*;
use crate::{
    DrawResult, Entry, Glyph, Keep, Panel, decimate, draw_line, extent, node_pen, padded, plot_chart, series_entries,
    tick, uav_pen,
};

use plotters::coord::Shift;
use plotters::prelude::*;
use umbra::Scenario;
use umbra::evaluate::continuous::{TrackSource, segment_samples_per_slot, segments};
use umbra::execution::FineTrack;
use umbra::mission::MissionRecord;
use umbra::model::channel::{LinkBudget, linear_to_db};
use umbra::model::constraints::min_separation_m;
use umbra::model::{Point, distance};

/// The mission at every fine instant: the flown track (`flight`) or (13)'s straight segments
/// between slot states (`ideal`), with the figures the between-slot panels draw.
pub struct FineData<'a> {
    /// The scenario as run.
    pub scenario: &'a Scenario,
    /// Flown track or sampled segments.
    pub source: TrackSource,
    /// h, s.
    pub step_s: f64,
    /// t of every fine instant, s.
    pub time_s: Vec<f64>,
    /// F_j of (3), dB: `snr_db[j][k]` at node j and instant k.
    pub snr_db: Vec<Vec<f64>>,
    /// C at each instant (that of step ⌈k/n⌉).
    pub threshold_db: Vec<f64>,
    /// min over pairs of δ_ih at each instant; `None` for a lone UAV.
    pub min_separation_m: Option<Vec<f64>>,
    /// ‖p_i(t) − r_i(t)‖ per UAV and instant, m: flown against planned position (`flight` only).
    pub tracking_error_m: Option<Vec<Vec<f64>>>,
}

impl<'a> FineData<'a> {
    /// The fine-instant figures of `record`: its flown track, or, for an ideal run, (13)'s
    /// segments sampled at the between-slot step (coarser for huge missions, so that at most
    /// [`MAX_FIGURE_SAMPLES`] samples are computed).
    pub fn new(scenario: &'a Scenario, record: &MissionRecord) -> Self {
        match &record.track {
            Some(track) => Self::of_track(scenario, track, TrackSource::Flight),
            None => {
                let per_uav = scenario.uavs.len().max(1).saturating_mul(scenario.mission.total_steps().max(1));
                let n = segment_samples_per_slot(scenario).min(MAX_FIGURE_SAMPLES / per_uav).max(1);
                Self::of_track(scenario, &segments(scenario, &record.trajectory, n), TrackSource::Segments)
            }
        }
    }

    fn of_track(scenario: &'a Scenario, track: &FineTrack, source: TrackSource) -> Self {
        let instants = track.instants();
        let n = track.per_slot.max(1);
        let budget = LinkBudget::new(&scenario.channel);
        let mut positions: Vec<Point> = vec![[0.0; 3]; track.samples.len()];
        let mut snr_db = vec![Vec::with_capacity(instants); scenario.nodes.len()];
        let mut sep = Vec::with_capacity(instants);
        let mut threshold_db = Vec::with_capacity(instants);
        for k in 0..instants {
            for (p, s) in positions.iter_mut().zip(&track.samples) {
                *p = s[k].position_m;
            }
            for (j, q) in scenario.nodes.iter().enumerate() {
                snr_db[j].push(linear_to_db(budget.combined(&positions, &q.position_m)));
            }
            threshold_db.push(scenario.eavesdropping.threshold_db_at(k.div_ceil(n)));
            if let Some(d) = min_separation_m(&positions) {
                sep.push(d);
            }
        }
        let tracking_error_m = (source == TrackSource::Flight).then(|| {
            track.samples.iter().map(|s| s.iter().map(|f| distance(&f.position_m, &f.reference_m)).collect()).collect()
        });
        Self {
            scenario,
            source,
            step_s: track.step_s,
            time_s: (0..instants).map(|k| track.time_s(k)).collect(),
            snr_db,
            threshold_db,
            min_separation_m: (track.samples.len() > 1).then_some(sep),
            tracking_error_m,
        }
    }

    /// The minimum over nodes of F_j at each instant.
    pub fn min_snr_db(&self) -> Vec<f64> {
        (0..self.time_s.len()).map(|k| self.snr_db.iter().map(|s| s[k]).fold(f64::INFINITY, f64::min)).collect()
    }

    /// What the instants are, for captions.
    pub fn source_note(&self) -> String {
        match self.source {
            TrackSource::Flight => format!("the flown track of model (1), every h = {} s", self.step_s),
            _ => format!("(13)'s straight segments between slot states, sampled every h = {} s", self.step_s),
        }
    }
}

/// Tracking error against time (`flight` only).
pub struct TrackingError<'a, 'b>(pub &'b FineData<'a>, pub &'static str);

impl TrackingError<'_, '_> {
    fn errors(&self) -> &[Vec<f64>] {
        self.0.tracking_error_m.as_deref().unwrap_or(&[])
    }
}

impl Panel for TrackingError<'_, '_> {
    fn title(&self) -> String {
        title(self.0.scenario, &format!("{} Tracking error", self.1))
    }

    fn entries(&self) -> Vec<Entry> {
        let names: Vec<String> = self.0.scenario.uavs.iter().map(|u| u.name.clone()).collect();
        let errors = self.errors();
        let max = |i: usize| errors.get(i).map_or(0.0, |e| e.iter().copied().fold(0.0, f64::max));
        let mut e = series_entries(&names, |i| format!("{} (max {:.1} m)", names[i], max(i)), uav_pen);
        if names.len() > LARGE_TEAM {
            e.push(Entry::new("max over UAVs", Glyph::Line(SOLID_BLACK, 3)));
        }
        e
    }

    fn plot<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let f = self.0;
        let t1 = *f.time_s.last().unwrap_or(&1.0);
        let (_, hi) = extent(self.errors().iter().flatten().copied().chain([1e-3]));
        let mut c = plot_chart(area).build_cartesian_2d(0.0..t1, 0.0..hi * 1.05)?;
        mesh(&mut c, "time t (s)", "‖p_i(t) − r_i(t)‖ (m)", &tick)?;
        let errors = self.errors();
        for (i, e) in errors.iter().enumerate() {
            draw_line(&mut c, decimate(&f.time_s, e, FINE_BUCKETS, Keep::Highest), uav_pen(i), 1.0, 2)?;
        }
        if errors.len() > LARGE_TEAM {
            let worst: Vec<f64> =
                (0..f.time_s.len()).map(|k| errors.iter().map(|e| e[k]).fold(0.0, f64::max)).collect();
            draw_line(&mut c, decimate(&f.time_s, &worst, FINE_BUCKETS, Keep::Highest), SOLID_BLACK, 1.0, 3)?;
        }
        Ok(())
    }
}

/// F_j at every fine instant.
pub struct SnrBetween<'a, 'b>(pub &'b FineData<'a>, pub &'static str);

impl Panel for SnrBetween<'_, '_> {
    fn title(&self) -> String {
        title(self.0.scenario, &format!("{} SNR F_j between slots (4)", self.1))
    }

    fn entries(&self) -> Vec<Entry> {
        snr_entries(self.0.scenario)
    }

    fn plot<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let f = self.0;
        let t1 = *f.time_s.last().unwrap_or(&1.0);
        let (lo, hi) = extent(f.snr_db.iter().flatten().copied().chain(f.threshold_db.iter().copied()));
        let mut c = plot_chart(area).build_cartesian_2d(0.0..t1, padded(lo, hi, 0.05))?;
        mesh(&mut c, "time t (s)", "F_j (dB)", &tick)?;
        for (j, snr) in f.snr_db.iter().enumerate() {
            draw_line(&mut c, decimate(&f.time_s, snr, FINE_BUCKETS, Keep::Lowest), node_pen(j), 0.8, 2)?;
        }
        draw_line(&mut c, decimate(&f.time_s, &f.min_snr_db(), FINE_BUCKETS, Keep::Lowest), SOLID_BLACK, 1.0, 3)?;
        let steps = threshold_steps(&f.time_s, &f.threshold_db, 0.0);
        draw_line(&mut c, steps, LIMIT_PEN, 1.0, 2)
    }
}

/// The smallest separation at every fine instant.
pub struct SeparationBetween<'a, 'b>(pub &'b FineData<'a>, pub &'static str);

impl Panel for SeparationBetween<'_, '_> {
    fn title(&self) -> String {
        title(self.0.scenario, &format!("{} Minimum separation between slots (5)", self.1))
    }

    fn entries(&self) -> Vec<Entry> {
        separation_entries(
            self.0.scenario.safety.d_safe_m,
            self.0.min_separation_m.is_none(),
            "min δ_ih over UAV pairs",
        )
    }

    fn plot<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let f = self.0;
        let sep = f.min_separation_m.as_deref().unwrap_or(&[]);
        plot_separation(area, &f.time_s, sep, f.scenario.safety.d_safe_m, "min over pairs δ_ih (m)")
    }
}
