//! Umbra's local frame on the Earth: East-North-Up at a geodetic origin, on WGS84.
//!
//! x points east, y north, z up (along the ellipsoid normal at the origin), and headings turn
//! anticlockwise from east, which is what the model's (13) and (1) already assume. The frame
//! is the tangent plane at the origin: a point at constant z drops below the ellipsoid's
//! curved surface by about d²/(2R) at a horizontal distance d (0.08 m at 1 km, 2 m at 5 km).
//!
//! **Altitude datum.** Every altitude a scenario or an export holds is metres above mean sea
//! level (orthometric height, what MAVLink's `MAV_FRAME_GLOBAL`, QGroundControl's absolute
//! mode and KML's `absolute` mean). The conversion to the ellipsoid adds the geoid height N
//! at the origin (`[origin] geoid_height_m`, default 0), taken as constant over the mission
//! area: h = H + N. GeoJSON, whose heights are ellipsoidal (RFC 7946), gets h.
//!
//! Conversions go geodetic ↔ ECEF ↔ ENU with `map_3d` (WGS84); tests compare them with PROJ.

use crate::model::Point;
use map_3d::Ellipsoid;

/// The altitude datum of every altitude in a scenario and in the exports (GeoJSON converts
/// to ellipsoidal heights, as RFC 7946 requires).
pub const ALTITUDE_DATUM: &str = "altitude above mean sea level (orthometric, m), as MAV_FRAME_GLOBAL and KML absolute";

/// A point on the Earth: WGS84 latitude and longitude, and altitude above mean sea level.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geodetic {
    /// Geodetic latitude, degrees north (WGS84).
    pub latitude_deg: f64,
    /// Longitude, degrees east (WGS84).
    pub longitude_deg: f64,
    /// Altitude above mean sea level, m (see the [module docs](self) for the datum).
    pub altitude_m: f64,
}

/// The scenario's `[origin]`: the geodetic point at x = y = z = 0 of the local frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Origin {
    /// `latitude_deg`: WGS84 geodetic latitude of the origin, degrees, |φ| < 90.
    pub latitude_deg: f64,
    /// `longitude_deg`: WGS84 longitude of the origin, degrees, in [−180, 180].
    pub longitude_deg: f64,
    /// `altitude_m`: the origin's altitude above mean sea level, m (z = 0 there).
    pub altitude_m: f64,
    /// `geoid_height_m` (optional, default 0): the geoid's height N above the WGS84 ellipsoid
    /// at the origin, m; ellipsoidal height h = altitude + N.
    pub geoid_height_m: f64,
}

impl Origin {
    /// The largest |geoid_height_m| accepted (the geoid departs from WGS84 by less than 110 m).
    pub const MAX_GEOID_HEIGHT_M: f64 = 200.0;

    /// The origin as a geodetic point.
    pub fn geodetic(&self) -> Geodetic {
        Geodetic { latitude_deg: self.latitude_deg, longitude_deg: self.longitude_deg, altitude_m: self.altitude_m }
    }

    /// The reason these numbers are not a usable origin, naming the key (`latitude_deg`, …).
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        let finite = |key: &'static str, v: f64| {
            if v.is_finite() { Ok(()) } else { Err((key, format!("must be a finite number, got {v}"))) }
        };
        finite("latitude_deg", self.latitude_deg)?;
        finite("longitude_deg", self.longitude_deg)?;
        finite("altitude_m", self.altitude_m)?;
        finite("geoid_height_m", self.geoid_height_m)?;
        if self.latitude_deg.abs() >= 90.0 {
            return Err((
                "latitude_deg",
                format!(
                    "must lie strictly between −90 and 90 degrees (east is undefined at a pole), got {}",
                    self.latitude_deg
                ),
            ));
        }
        if self.longitude_deg.abs() > 180.0 {
            return Err(("longitude_deg", format!("must lie in [−180, 180] degrees, got {}", self.longitude_deg)));
        }
        if self.geoid_height_m.abs() > Self::MAX_GEOID_HEIGHT_M {
            return Err((
                "geoid_height_m",
                format!(
                    "must lie within ±{} m (the geoid's height above WGS84), got {}",
                    Self::MAX_GEOID_HEIGHT_M,
                    self.geoid_height_m
                ),
            ));
        }
        Ok(())
    }
}

/// The ENU frame at an [`Origin`]: converts local positions to geodetic ones and back.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnuFrame {
    origin: Origin,
    lat0_rad: f64,
    lon0_rad: f64,
    h0_m: f64,
}

impl EnuFrame {
    /// The frame at `origin` (which should pass [`Origin::check`]).
    pub fn new(origin: Origin) -> Self {
        Self {
            origin,
            lat0_rad: origin.latitude_deg.to_radians(),
            lon0_rad: origin.longitude_deg.to_radians(),
            h0_m: origin.altitude_m + origin.geoid_height_m,
        }
    }

    /// The origin.
    pub fn origin(&self) -> &Origin {
        &self.origin
    }

    /// The geoid height N, m: ellipsoidal height = altitude + N.
    pub fn geoid_height_m(&self) -> f64 {
        self.origin.geoid_height_m
    }

    /// Geodetic → ECEF, m (WGS84; the altitude converted to ellipsoidal height).
    pub fn ecef(&self, g: &Geodetic) -> [f64; 3] {
        let h = g.altitude_m + self.origin.geoid_height_m;
        let (x, y, z) =
            map_3d::geodetic2ecef(g.latitude_deg.to_radians(), g.longitude_deg.to_radians(), h, Ellipsoid::WGS84);
        [x, y, z]
    }

    /// ECEF (m) → geodetic, with the altitude above mean sea level.
    pub fn from_ecef(&self, p: &[f64; 3]) -> Geodetic {
        let (lat, lon, h) = map_3d::ecef2geodetic(p[0], p[1], p[2], Ellipsoid::WGS84);
        Geodetic {
            latitude_deg: lat.to_degrees(),
            longitude_deg: lon.to_degrees(),
            altitude_m: h - self.origin.geoid_height_m,
        }
    }

    /// A local position [x east, y north, z up] (m) → geodetic.
    pub fn to_geodetic(&self, p: &Point) -> Geodetic {
        let (x, y, z) = map_3d::enu2ecef(p[0], p[1], p[2], self.lat0_rad, self.lon0_rad, self.h0_m, Ellipsoid::WGS84);
        self.from_ecef(&[x, y, z])
    }

    /// A geodetic point → the local position [x east, y north, z up], m.
    pub fn to_local(&self, g: &Geodetic) -> Point {
        let [x, y, z] = self.ecef(g);
        let (e, n, u) = map_3d::ecef2enu(x, y, z, self.lat0_rad, self.lon0_rad, self.h0_m, Ellipsoid::WGS84);
        [e, n, u]
    }

    /// A local velocity [east, north, up] (m/s) as MAVLink's [north, east, down].
    pub fn ned(v_enu: &[f64; 3]) -> [f64; 3] {
        [v_enu[1], v_enu[0], -v_enu[2]]
    }
}

/// The heading θ of the model (anticlockwise from east, rad) as a compass yaw (clockwise from
/// north, rad, in [0, 2π)).
pub fn yaw_from_heading(heading_rad: f64) -> f64 {
    (std::f64::consts::FRAC_PI_2 - heading_rad).rem_euclid(std::f64::consts::TAU)
}

/// A compass yaw (clockwise from north, rad) as the model's heading θ in (−π, π].
pub fn heading_from_yaw(yaw_rad: f64) -> f64 {
    crate::model::dynamics::wrap_angle(std::f64::consts::FRAC_PI_2 - yaw_rad)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn origin(lat: f64, lon: f64, alt: f64) -> Origin {
        Origin { latitude_deg: lat, longitude_deg: lon, altitude_m: alt, geoid_height_m: 0.0 }
    }

    #[test]
    fn origin_is_the_frame_origin_and_axes_point_east_north_up() {
        let f = EnuFrame::new(origin(50.0, 8.0, 120.0));
        let g = f.to_geodetic(&[0.0, 0.0, 0.0]);
        assert!((g.latitude_deg - 50.0).abs() < 1e-12 && (g.longitude_deg - 8.0).abs() < 1e-12);
        assert!((g.altitude_m - 120.0).abs() < 1e-6);
        // 1 km north at 50°, 120 m up: the meridian radius of curvature
        // M(φ) = a(1−e²)/(1−e² sin²φ)^1.5 is 6 372 960.8 m half-way (φ + Δφ/2), so
        // Δφ = 1000/(M + h) rad = 0.008990280°.
        let n = f.to_geodetic(&[0.0, 1000.0, 0.0]);
        assert!((n.latitude_deg - 50.0 - 0.008_990_280).abs() < 1e-9, "{n:?}");
        assert!((n.longitude_deg - 8.0).abs() < 1e-12);
        // Along the tangent plane the ellipsoid falls away: 1000²/(2·R) ≈ 0.08 m higher.
        assert!((n.altitude_m - 120.0 - 0.078).abs() < 0.002, "{n:?}");
        // 1 km east: the prime-vertical radius N = a/√(1−e² sin²φ) = 6 390 702.0 m, so
        // Δλ = 1000/((N + h) cos φ) rad = 0.01394757°.
        let e = f.to_geodetic(&[1000.0, 0.0, 0.0]);
        assert!((e.longitude_deg - 8.0 - 0.013_947_57).abs() < 1e-8, "{e:?}");
        let u = f.to_geodetic(&[0.0, 0.0, 400.0]);
        assert!((u.altitude_m - 520.0).abs() < 1e-6 && (u.latitude_deg - 50.0).abs() < 1e-12);
    }

    #[test]
    fn local_and_geodetic_round_trip() {
        for lat in [-80.0, -33.9, 0.0, 47.4, 80.0] {
            let f = EnuFrame::new(Origin { geoid_height_m: 47.0, ..origin(lat, -120.5, 300.0) });
            for p in [[0.0, 0.0, 0.0], [15_000.0, -12_000.0, 600.0], [-19_999.0, 250.0, -50.0]] {
                let q = f.to_local(&f.to_geodetic(&p));
                let err = (0..3).map(|k| (q[k] - p[k]).abs()).fold(0.0, f64::max);
                assert!(err < 1e-6, "lat {lat}: {p:?} → {q:?}");
            }
        }
    }

    #[test]
    fn geoid_height_shifts_the_ellipsoid_not_the_altitude() {
        let a = EnuFrame::new(origin(45.0, 10.0, 100.0));
        let b = EnuFrame::new(Origin { geoid_height_m: 50.0, ..origin(45.0, 10.0, 100.0) });
        let (ga, gb) = (a.to_geodetic(&[0.0, 0.0, 200.0]), b.to_geodetic(&[0.0, 0.0, 200.0]));
        assert!((ga.altitude_m - 300.0).abs() < 1e-6 && (gb.altitude_m - 300.0).abs() < 1e-6);
        // The ellipsoidal heights differ by N: |ECEF| differs by 50 m straight up.
        let (ea, eb) = (a.ecef(&ga), b.ecef(&gb));
        let d = ((eb[0] - ea[0]).powi(2) + (eb[1] - ea[1]).powi(2) + (eb[2] - ea[2]).powi(2)).sqrt();
        assert!((d - 50.0).abs() < 1e-6, "{d}");
    }

    #[test]
    fn origin_checks_name_the_key() {
        assert_eq!(origin(90.0, 0.0, 0.0).check().unwrap_err().0, "latitude_deg");
        assert_eq!(origin(10.0, 180.5, 0.0).check().unwrap_err().0, "longitude_deg");
        assert_eq!(origin(10.0, 0.0, f64::NAN).check().unwrap_err().0, "altitude_m");
        assert!(origin(-89.9, -180.0, -400.0).check().is_ok());
    }

    #[test]
    fn headings_and_yaws() {
        use std::f64::consts::{FRAC_PI_2, PI};
        assert!((yaw_from_heading(0.0) - FRAC_PI_2).abs() < 1e-15); // east
        assert!(yaw_from_heading(FRAC_PI_2).abs() < 1e-15); // north
        assert!((yaw_from_heading(PI) - 1.5 * PI).abs() < 1e-15); // west
        for h in [-3.0, -1.0, 0.0, 0.5, 3.1] {
            assert!((heading_from_yaw(yaw_from_heading(h)) - h).abs() < 1e-12);
        }
        assert_eq!(EnuFrame::ned(&[1.0, 2.0, 3.0]), [2.0, 1.0, -3.0]);
    }
}
