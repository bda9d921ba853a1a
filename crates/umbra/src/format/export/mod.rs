//! The mission files that field tools read, from a flown mission placed on the Earth.
//!
//! [`export`] gives every export of one flown mission, as bytes, from a [`GeoRun`] (the
//! mission in the geodetic frame of [`crate::model::geodetic`]): [`qgc`] (QGroundControl
//! `.plan`, one per UAV), [`wpl`] ("QGC WPL 110" text missions, one per UAV), [`kml`] (one
//! `gx:Track` per UAV, for Google Earth) and [`geojson`] (RFC 7946). Altitudes are above mean
//! sea level ([`ALTITUDE_DATUM`](crate::model::geodetic::ALTITUDE_DATUM)).
//!
//! Like the rest of the library this writes no file: the binary puts the bytes on disk.

pub mod geojson;
pub mod kml;
pub mod qgc;
pub mod wpl;

use crate::evaluate::Evaluation;
use crate::mission::Trajectory;
use crate::model::geodetic::{EnuFrame, Geodetic};
use crate::scenario::Scenario;

/// Why a mission cannot be exported.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ExportError {
    /// The scenario has no `[origin]`, so its local frame is nowhere on the Earth.
    #[error(
        "the scenario has no [origin] table (latitude_deg, longitude_deg, altitude_m): its local frame is nowhere on the Earth, so there is nothing to export"
    )]
    NoOrigin,
    /// A format name that is not one of [`ExportFormat::names`].
    #[error("unknown export format `{0}`; expected all or a comma-separated list of: {names}", names = ExportFormat::names())]
    UnknownFormat(String),
    /// The trajectory does not belong to the scenario.
    #[error("the trajectory has {got} UAVs, the scenario {want}")]
    Shape {
        /// UAVs in the trajectory.
        got: usize,
        /// UAVs in the scenario.
        want: usize,
    },
}

/// One export format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[non_exhaustive]
pub enum ExportFormat {
    /// QGroundControl `.plan` files, one per UAV ([`qgc`]).
    Qgc,
    /// "QGC WPL 110" text missions, one per UAV ([`wpl`]).
    Wpl,
    /// One KML document with a `gx:Track` per UAV ([`kml`]).
    Kml,
    /// One GeoJSON FeatureCollection ([`geojson`]).
    GeoJson,
}

impl ExportFormat {
    /// Every format, in the order they are written.
    pub const ALL: &'static [ExportFormat] =
        &[ExportFormat::Qgc, ExportFormat::Wpl, ExportFormat::Kml, ExportFormat::GeoJson];

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ExportFormat::Qgc => "qgc",
            ExportFormat::Wpl => "wpl",
            ExportFormat::Kml => "kml",
            ExportFormat::GeoJson => "geojson",
        }
    }

    /// The valid names, comma-separated.
    pub fn names() -> String {
        Self::ALL.iter().map(|f| f.name()).collect::<Vec<_>>().join(", ")
    }

    /// Parses `all` or a comma-separated list of names (each once, in [`Self::ALL`] order).
    pub fn parse_list(list: &str) -> Result<Vec<ExportFormat>, ExportError> {
        let mut out = Vec::new();
        for word in list.split(',').map(str::trim).filter(|w| !w.is_empty()) {
            if word == "all" {
                out.extend_from_slice(Self::ALL);
                continue;
            }
            let f = Self::ALL
                .iter()
                .copied()
                .find(|f| f.name() == word)
                .ok_or_else(|| ExportError::UnknownFormat(word.to_string()))?;
            out.push(f);
        }
        if out.is_empty() {
            return Err(ExportError::UnknownFormat(list.to_string()));
        }
        out.sort();
        out.dedup();
        Ok(out)
    }
}

impl Style {
    /// UAV i's colour.
    pub fn uav(&self, i: usize) -> [u8; 3] {
        cycle(&self.uav_rgb, i)
    }

    /// Node j's colour.
    pub fn node(&self, j: usize) -> [u8; 3] {
        cycle(&self.node_rgb, j)
    }
}

fn cycle(colours: &[[u8; 3]], i: usize) -> [u8; 3] {
    if colours.is_empty() { [0, 0, 0] } else { colours[i % colours.len()] }
}

/// Colours of the exports that have styles (KML), as RGB: the report's, passed in by the
/// binary so that a map and the report agree.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Style {
    /// UAV i's colour (cycled when shorter than the team).
    pub uav_rgb: Vec<[u8; 3]>,
    /// Node j's colour (cycled when shorter than the node list).
    pub node_rgb: Vec<[u8; 3]>,
}

/// A flown mission placed on the Earth: the scenario, what was flown, the evaluator's figures,
/// and every state and node as a [`Geodetic`] point.
#[derive(Clone, Debug)]
pub struct GeoRun<'a> {
    /// The scenario (with an origin).
    pub scenario: &'a Scenario,
    /// What was flown (trajectory.csv).
    pub trajectory: &'a Trajectory,
    /// The evaluator's figures of that trajectory (E, D, per UAV and node).
    pub evaluation: &'a Evaluation,
    /// The frame at the scenario's origin.
    pub frame: EnuFrame,
    /// `states[i][step]`: UAV i at each step, geodetic.
    pub states: Vec<Vec<Geodetic>>,
    /// Node j, geodetic.
    pub nodes: Vec<Geodetic>,
}

impl<'a> GeoRun<'a> {
    /// Places a flown mission on the Earth; an error when the scenario has no origin.
    pub fn new(
        scenario: &'a Scenario,
        trajectory: &'a Trajectory,
        evaluation: &'a Evaluation,
    ) -> Result<Self, ExportError> {
        let origin = scenario.origin.ok_or(ExportError::NoOrigin)?;
        if trajectory.states.len() != scenario.uavs.len() {
            return Err(ExportError::Shape { got: trajectory.states.len(), want: scenario.uavs.len() });
        }
        let frame = EnuFrame::new(origin);
        let states = trajectory
            .states
            .iter()
            .map(|row| row.iter().map(|s| frame.to_geodetic(&s.position_m)).collect())
            .collect();
        let nodes = scenario.nodes.iter().map(|n| frame.to_geodetic(&n.position_m)).collect();
        Ok(Self { scenario, trajectory, evaluation, frame, states, nodes })
    }

    /// The time of a step, s.
    pub fn time_s(&self, step: usize) -> f64 {
        step as f64 * self.scenario.mission.slot_s
    }
}

/// One exported file: a relative path (`qgc/uav1.plan`) and its bytes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExportFile {
    /// Path relative to the export directory, `/`-separated.
    pub path: String,
    /// The file's content.
    pub bytes: Vec<u8>,
}

/// Every file of `formats` for a mission placed on the Earth, in a fixed order: the same run
/// gives the same bytes.
pub fn export(run: &GeoRun<'_>, formats: &[ExportFormat], style: &Style) -> Vec<ExportFile> {
    let names = file_stems(run.scenario);
    let mut out = Vec::new();
    for &f in formats {
        match f {
            ExportFormat::Qgc => {
                for (i, stem) in names.iter().enumerate() {
                    out.push(ExportFile {
                        path: format!("qgc/{stem}.plan"),
                        bytes: qgc::plan_json(run, i).into_bytes(),
                    });
                }
            }
            ExportFormat::Wpl => {
                for (i, stem) in names.iter().enumerate() {
                    out.push(ExportFile {
                        path: format!("wpl/{stem}.waypoints"),
                        bytes: wpl::wpl_text(run, i).into_bytes(),
                    });
                }
            }
            ExportFormat::Kml => {
                out.push(ExportFile { path: "mission.kml".into(), bytes: kml::kml(run, style).into_bytes() })
            }
            ExportFormat::GeoJson => {
                out.push(ExportFile { path: "mission.geojson".into(), bytes: geojson::geojson(run).into_bytes() })
            }
        }
    }
    out
}

/// A file name for each UAV, all different ([`crate::format::names`]).
pub fn file_stems(scenario: &Scenario) -> Vec<String> {
    crate::format::names::uav_file_stems(scenario)
}

/// Shortest text that parses back to the same f64 (NaN never occurs: states are finite).
pub(crate) fn num(x: f64) -> String {
    crate::format::num(x)
}
