//! The mission files that field tools read, from a flown mission placed on the Earth.
//!
//! [`export`] gives every export of one flown mission, as bytes, from a [`GeoRun`] (the
//! mission in the geodetic frame of [`crate::model::geodetic`]): [`qgc`] (QGroundControl
//! `.plan`, one per UAV), [`wpl`] ("QGC WPL 110" text missions, one per UAV), [`kml`] (one
//! `gx:Track` per UAV, for Google Earth) and [`geojson`] (RFC 7946). Altitudes are above mean
//! sea level ([`ALTITUDE_DATUM`](crate::model::geodetic::ALTITUDE_DATUM)).
//!
//! **No-fly zones.** Every obstacle of the scenario is exported as a no-fly zone
//! ([`GeoZone`]): an exclusion fence in each `.plan` (its outline only: a QGroundControl
//! geofence has no altitude band), a solid between its floor and ceiling in the KML, and a
//! `Polygon` feature in the GeoJSON. A polygon's vertices are the footprint's; a disc's
//! outline is the regular [`CIRCLE_VERTICES`]-gon circumscribed about it (so the drawn zone
//! contains the disc), and the `.plan` keeps the circle itself. Outlines are listed
//! anticlockwise seen from above. A moving obstacle is exported where it is at mission time 0
//! (its offset then, vertical offset included) and marked as moving; [`GeoRun::notes`] says so,
//! for the binary to print.
//!
//! **The operating area.** The scenario's `[operating_area]` is exported the same way as a
//! keep-in zone ([`GeoRun::area`], a [`GeoZone`] with `keep_in` set): the `.plan`'s inclusion
//! fence, a KML solid in a style of its own, a GeoJSON `Polygon` of kind `operating_area`.
//!
//! Like the rest of the library this writes no file: the binary puts the bytes on disk.

pub mod geojson;
pub mod kml;
pub mod qgc;
pub mod wpl;

use crate::evaluate::Evaluation;
use crate::mission::Trajectory;
use crate::model::area::OperatingArea;
use crate::model::geodetic::{EnuFrame, Geodetic};
use crate::model::obstacle::{Obstacle, Shape};
use crate::scenario::Scenario;

/// The vertices of the polygon that draws a circular zone in the KML and the GeoJSON.
pub const CIRCLE_VERTICES: usize = 64;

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
    /// Every obstacle as a no-fly zone, in the scenario's order.
    pub zones: Vec<GeoZone>,
    /// The operating area as a keep-in zone.
    pub area: Option<GeoZone>,
}

/// A circular no-fly zone's circle on the Earth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GeoCircle {
    /// The centre at the zone's ceiling.
    pub centre: Geodetic,
    /// The radius, m.
    pub radius_m: f64,
}

/// One obstacle placed on the Earth as a no-fly zone, at mission time 0.
#[derive(Clone, Debug, PartialEq)]
pub struct GeoZone {
    /// The obstacle's name.
    pub name: String,
    /// Whether the obstacle moves (it is then shown where it is at mission time 0).
    pub moving: bool,
    /// Bottom of the zone at mission time 0, m in the local frame (z above the origin).
    pub z_min_m: f64,
    /// Top of the zone at mission time 0, m in the local frame.
    pub z_max_m: f64,
    /// The outline at the top, (x, y, `z_max_m`) through the frame, anticlockwise, not closed.
    pub ceiling: Vec<Geodetic>,
    /// The same outline at the bottom, (x, y, `z_min_m`) through the frame.
    pub floor: Vec<Geodetic>,
    /// For a cylinder, its circle; `None` for a prism.
    pub circle: Option<GeoCircle>,
    /// Whether this is the operating area (a UAV must stay inside) rather than a no-fly zone.
    pub keep_in: bool,
}

/// An obstacle's outline at mission time 0 in the local frame, (x, y) m, anticlockwise: the
/// footprint translated by the offset, or the regular [`CIRCLE_VERTICES`]-gon circumscribed
/// about the disc, vertex k at angle 2πk/n from east and distance r / cos(π/n) from the centre.
pub fn zone_outline_m(obstacle: &Obstacle) -> Vec<[f64; 2]> {
    let o = obstacle.offset_at(0.0);
    match &obstacle.shape {
        Shape::Prism { footprint_m } => {
            let mut ring: Vec<[f64; 2]> = footprint_m.iter().map(|v| [v[0] + o[0], v[1] + o[1]]).collect();
            if signed_area_m2(&ring) < 0.0 {
                ring.reverse();
            }
            ring
        }
        Shape::Cylinder { centre_m, radius_m } => {
            let n = CIRCLE_VERTICES;
            let r = radius_m / (std::f64::consts::PI / n as f64).cos();
            (0..n)
                .map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / n as f64;
                    [centre_m[0] + o[0] + r * a.cos(), centre_m[1] + o[1] + r * a.sin()]
                })
                .collect()
        }
    }
}

/// The polygon's signed area by the shoelace formula, m² (positive anticlockwise).
fn signed_area_m2(ring: &[[f64; 2]]) -> f64 {
    let n = ring.len();
    0.5 * (0..n).map(|k| ring[k][0] * ring[(k + 1) % n][1] - ring[(k + 1) % n][0] * ring[k][1]).sum::<f64>()
}

impl GeoZone {
    /// `obstacle` as a no-fly zone at mission time 0, placed with `frame`.
    pub fn new(obstacle: &Obstacle, frame: &EnuFrame) -> Self {
        let o = obstacle.offset_at(0.0);
        let (z_min_m, z_max_m) = (obstacle.z_min_m + o[2], obstacle.z_max_m + o[2]);
        let outline = zone_outline_m(obstacle);
        let at = |z: f64| outline.iter().map(|v| frame.to_geodetic(&[v[0], v[1], z])).collect::<Vec<_>>();
        let circle = match &obstacle.shape {
            Shape::Cylinder { centre_m, radius_m } => Some(GeoCircle {
                centre: frame.to_geodetic(&[centre_m[0] + o[0], centre_m[1] + o[1], z_max_m]),
                radius_m: *radius_m,
            }),
            Shape::Prism { .. } => None,
        };
        Self {
            name: obstacle.name.clone(),
            moving: obstacle.is_moving(),
            z_min_m,
            z_max_m,
            ceiling: at(z_max_m),
            floor: at(z_min_m),
            circle,
            keep_in: false,
        }
    }

    /// The operating area as a keep-in zone, placed with `frame`.
    pub fn of_area(area: &OperatingArea, frame: &EnuFrame) -> Self {
        let prism = Obstacle {
            name: area.name.clone(),
            shape: Shape::Prism { footprint_m: area.footprint_m.clone() },
            z_min_m: area.z_min_m,
            z_max_m: area.z_max_m,
            track: None,
        };
        Self { keep_in: true, ..Self::new(&prism, frame) }
    }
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
        let zones = scenario.obstacles.iter().map(|o| GeoZone::new(o, &frame)).collect();
        let area = scenario.operating_area.as_ref().map(|a| GeoZone::of_area(a, &frame));
        Ok(Self { scenario, trajectory, evaluation, frame, states, nodes, zones, area })
    }

    /// What a reader of the exports should know that the files cannot say in every format:
    /// one line per moving obstacle, exported where it is at mission time 0.
    pub fn notes(&self) -> Vec<String> {
        self.zones
            .iter()
            .filter(|z| z.moving)
            .map(|z| {
                format!(
                    "obstacle `{}` moves: the exports show it as a fixed no-fly zone where it is at mission time 0",
                    z.name
                )
            })
            .collect()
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::geodetic::Origin;
    use crate::model::track::{Track, Waypoint};

    /// WGS84's semi-major axis, m, and first eccentricity squared.
    const A: f64 = 6_378_137.0;
    const E2: f64 = 0.006_694_379_990_141_316;

    /// The frame at the equator on the prime meridian, at sea level: there ECEF is
    /// (a + z, x, y), so a point's longitude is atan(x / (a + z)) exactly and its latitude
    /// atan(y / ((a + z)(1 − e²))) to 1e-10° within a few hundred metres, at altitude
    /// z + x²/(2a) + y²/(2a(1 − e²)) (the tangent plane's drop below the curved surface).
    fn equator() -> EnuFrame {
        EnuFrame::new(Origin { latitude_deg: 0.0, longitude_deg: 0.0, altitude_m: 0.0, geoid_height_m: 0.0 })
    }

    fn by_hand(x: f64, y: f64, z: f64) -> (f64, f64, f64) {
        let lat = (y / ((A + z) * (1.0 - E2))).atan().to_degrees();
        let lon = (x / (A + z)).atan().to_degrees();
        (lat, lon, z + x * x / (2.0 * A) + y * y / (2.0 * A * (1.0 - E2)))
    }

    fn close(g: &Geodetic, want: (f64, f64, f64)) {
        assert!((g.latitude_deg - want.0).abs() < 1e-9, "latitude {} vs {}", g.latitude_deg, want.0);
        assert!((g.longitude_deg - want.1).abs() < 1e-9, "longitude {} vs {}", g.longitude_deg, want.1);
        assert!((g.altitude_m - want.2).abs() < 1e-6, "altitude {} vs {}", g.altitude_m, want.2);
    }

    fn square(listing: Vec<[f64; 2]>) -> Obstacle {
        Obstacle {
            name: "square".into(),
            shape: Shape::Prism { footprint_m: listing },
            z_min_m: 0.0,
            z_max_m: 50.0,
            track: None,
        }
    }

    fn mast() -> Obstacle {
        Obstacle {
            name: "mast".into(),
            shape: Shape::Cylinder { centre_m: [300.0, 0.0], radius_m: 50.0 },
            z_min_m: 100.0,
            z_max_m: 200.0,
            track: None,
        }
    }

    #[test]
    fn a_square_zone_has_its_four_corners_converted_through_the_frame() {
        let anticlockwise = vec![[-100.0, -100.0], [100.0, -100.0], [100.0, 100.0], [-100.0, 100.0]];
        let z = GeoZone::new(&square(anticlockwise.clone()), &equator());
        assert_eq!((z.name.as_str(), z.moving, z.z_min_m, z.z_max_m, z.circle), ("square", false, 0.0, 50.0, None));
        assert_eq!((z.ceiling.len(), z.floor.len()), (4, 4));
        for (k, c) in anticlockwise.iter().enumerate() {
            close(&z.ceiling[k], by_hand(c[0], c[1], 50.0));
            close(&z.floor[k], by_hand(c[0], c[1], 0.0));
        }
        // (100, 100) at 50 m: 9.043623874e-4° N, 8.983082420e-4° E, 50.0015731 m.
        close(&z.ceiling[2], (9.043_623_874e-4, 8.983_082_420e-4, 50.001_573_1));
        // Listed clockwise from another corner: the same outline, anticlockwise.
        let clockwise = vec![[100.0, 100.0], [100.0, -100.0], [-100.0, -100.0], [-100.0, 100.0]];
        assert_eq!(
            zone_outline_m(&square(clockwise)),
            vec![[-100.0, 100.0], [-100.0, -100.0], [100.0, -100.0], [100.0, 100.0]]
        );
        assert_eq!(signed_area_m2(&anticlockwise), 40_000.0);
        // The .plan: one exclusion polygon of [lat, lon] pairs, no circle.
        let fence = qgc::geofence(None, std::slice::from_ref(&z));
        assert_eq!(fence["version"], 2);
        assert_eq!(fence["circles"], serde_json::json!([]));
        let p = &fence["polygons"][0];
        assert_eq!((p["inclusion"].as_bool(), p["version"].as_u64()), (Some(false), Some(1)));
        let pts = p["polygon"].as_array().unwrap();
        assert_eq!(pts.len(), 4);
        for (k, g) in z.ceiling.iter().enumerate() {
            assert_eq!(pts[k], serde_json::json!([g.latitude_deg, g.longitude_deg]));
        }
        // GeoJSON: a closed ring of five positions, heights ellipsoidal.
        let f = geojson::zone_feature(&z, 48.0);
        assert_eq!(f["geometry"]["type"], "Polygon");
        let ring = f["geometry"]["coordinates"][0].as_array().unwrap();
        assert_eq!((ring.len(), &ring[0]), (5, &ring[4]));
        assert_eq!(
            ring[2],
            serde_json::json!([z.ceiling[2].longitude_deg, z.ceiling[2].latitude_deg, z.ceiling[2].altitude_m + 48.0])
        );
        let props = &f["properties"];
        assert_eq!(props["kind"], "no_fly_zone");
        assert_eq!(props["name"], "square");
        assert_eq!((props["z_min_m"].as_f64(), props["z_max_m"].as_f64()), (Some(0.0), Some(50.0)));
        // KML: ceiling, floor and four walls, each closed.
        let mut k = String::new();
        kml::zone_placemark(&mut k, &z);
        assert!(k.starts_with("<Placemark><name>square</name><styleUrl>#nofly</styleUrl>"), "{k}");
        assert_eq!(k.matches("<Polygon><extrude>0</extrude><altitudeMode>absolute</altitudeMode>").count(), 6);
        assert_eq!(k.matches("<coordinates>").count(), 6);
        let first = k.split("<coordinates>").nth(1).unwrap().split("</coordinates>").next().unwrap();
        let corners: Vec<&str> = first.split(' ').collect();
        assert_eq!((corners.len(), corners[0]), (5, corners[4]));
        let g = &z.ceiling[0];
        assert_eq!(corners[0], format!("{},{},{}", num(g.longitude_deg), num(g.latitude_deg), num(g.altitude_m)));
    }

    #[test]
    fn a_circular_zone_keeps_its_centre_and_radius() {
        let z = GeoZone::new(&mast(), &equator());
        let c = z.circle.expect("a cylinder has a circle");
        // The centre (300, 0) at the ceiling, 200 m: on the equator, 0.0026948613473° E.
        close(&c.centre, by_hand(300.0, 0.0, 200.0));
        assert_eq!(c.centre.latitude_deg, 0.0);
        assert!((c.centre.longitude_deg - 0.002_694_861_347_3).abs() < 1e-12);
        assert_eq!(c.radius_m, 50.0);
        // The drawn outline: 64 vertices at r / cos(π/64) = 50.060 300 m from the centre, the
        // first due east of it.
        assert_eq!((z.ceiling.len(), z.floor.len()), (CIRCLE_VERTICES, CIRCLE_VERTICES));
        let r = 50.0 / (std::f64::consts::PI / 64.0).cos();
        assert!((r - 50.060_299_8).abs() < 1e-6);
        close(&z.ceiling[0], by_hand(300.0 + r, 0.0, 200.0));
        close(&z.floor[16], by_hand(300.0, r, 100.0));
        let outline = zone_outline_m(&mast());
        for v in &outline {
            assert!(((v[0] - 300.0).hypot(v[1]) - r).abs() < 1e-9);
        }
        let fence = qgc::geofence(None, std::slice::from_ref(&z));
        assert_eq!(fence["polygons"], serde_json::json!([]));
        assert_eq!(
            fence["circles"][0],
            serde_json::json!({
                "circle": { "center": [c.centre.latitude_deg, c.centre.longitude_deg], "radius": 50.0 },
                "inclusion": false,
                "version": 1,
            })
        );
        let f = geojson::zone_feature(&z, 0.0);
        assert_eq!(f["geometry"]["coordinates"][0].as_array().unwrap().len(), CIRCLE_VERTICES + 1);
        assert_eq!(
            (f["properties"]["shape"].as_str(), f["properties"]["radius_m"].as_f64()),
            (Some("cylinder"), Some(50.0))
        );
        let mut k = String::new();
        kml::zone_placemark(&mut k, &z);
        assert_eq!(k.matches("<Polygon>").count(), 2 + CIRCLE_VERTICES);
    }

    #[test]
    fn a_moving_zone_is_exported_where_it_is_at_mission_time_0() {
        let moving = Obstacle {
            track: Some(Track::Waypoints(vec![
                Waypoint { t_s: 0.0, position_m: [10.0, 20.0, 5.0] },
                Waypoint { t_s: 100.0, position_m: [500.0, 20.0, 5.0] },
            ])),
            ..mast()
        };
        let z = GeoZone::new(&moving, &equator());
        assert!(z.moving);
        assert_eq!((z.z_min_m, z.z_max_m), (105.0, 205.0));
        close(&z.circle.unwrap().centre, by_hand(310.0, 20.0, 205.0));
        // A constant velocity starts at offset 0.
        let drifting =
            Obstacle { track: Some(Track::Velocity { start_m: [0.0; 3], velocity_mps: [3.0, 0.0, 0.0] }), ..mast() };
        let d = GeoZone::new(&drifting, &equator());
        assert!(d.moving);
        assert_eq!(d.circle, GeoZone::new(&mast(), &equator()).circle);
    }
}
