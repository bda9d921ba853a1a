//! The geographic frame and the exports: `[origin]` and `position_geo`, conversions against
//! PROJ, `umbra export` / `umbra run --export` read back by independent tools (pymavlink,
//! pyogrio/GDAL, fastkml, a schema check of the .plan), and bad input.

use crate::common::{repo, text, umbra};
use crate::python_env;

use std::fmt::Write as _;
use std::path::Path;
use std::process::{Command, Output};
use umbra::Scenario;
use umbra::model::geodetic::{EnuFrame, Geodetic, Origin};

fn python_tool(python: &Path, script: &str, args: &[&Path]) -> Output {
    Command::new(python).arg(repo(script)).args(args).output().expect("python runs")
}

/// Umbra's ENU ↔ geodetic conversions agree with PROJ to 1 mm within 20 km of the origin, at
/// latitudes from −80° to 80°, with and without a geoid height, in both directions.
#[test]
fn conversions_agree_with_proj_to_a_millimetre_within_20_km() {
    let Some(python) = python_env::python("geo::conversions_agree_with_proj_to_a_millimetre_within_20_km") else {
        return;
    };
    let mut csv = String::from("kind,lat0,lon0,alt0,geoid,e,n,u,lat,lon,alt\n");
    let offsets = [-20_000.0, -14_142.0, -5_000.0, 0.0, 777.7, 9_000.0, 14_142.0, 20_000.0];
    for (lat0, lon0, alt0, geoid) in [
        (-80.0, 12.5, 40.0, -20.0),
        (-33.87, 151.21, 58.0, 22.0),
        (0.0, -78.5, 2_800.0, 27.0),
        (47.629, 8.652, 395.0, 48.0),
        (64.1, -21.9, 15.0, 65.0),
        (80.0, -179.9, 0.0, 30.0),
    ] {
        let frame =
            EnuFrame::new(Origin { latitude_deg: lat0, longitude_deg: lon0, altitude_m: alt0, geoid_height_m: geoid });
        for &e in &offsets {
            for &n in &offsets {
                if (e * e + n * n) > 20_000.0f64.powi(2) {
                    continue;
                }
                for u in [-50.0, 0.0, 400.0, 3_000.0] {
                    let g = frame.to_geodetic(&[e, n, u]);
                    writeln!(
                        csv,
                        "to_geodetic,{lat0},{lon0},{alt0},{geoid},{e},{n},{u},{},{},{}",
                        g.latitude_deg, g.longitude_deg, g.altitude_m
                    )
                    .unwrap();
                    // A point given geodetically: 0.1° and 0.15° away, at altitude alt0 + u.
                    let g = Geodetic {
                        latitude_deg: lat0 + 0.1 * e / 20_000.0,
                        longitude_deg: lon0 + 0.15 * n / 20_000.0,
                        altitude_m: alt0 + u,
                    };
                    let p = frame.to_local(&g);
                    writeln!(
                        csv,
                        "to_local,{lat0},{lon0},{alt0},{geoid},{},{},{},{},{},{}",
                        p[0], p[1], p[2], g.latitude_deg, g.longitude_deg, g.altitude_m
                    )
                    .unwrap();
                }
            }
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("conversions.csv");
    std::fs::write(&path, csv).unwrap();
    let o = python_tool(&python, "tools/geo/check_frame.py", &[&path]);
    eprintln!("{}", text(&o));
    assert!(o.status.success(), "PROJ disagrees: {}", text(&o));
}

/// The shipped example: `umbra run scenarios/geo/case5.toml --export all` writes a .plan and a
/// WPL per UAV, one KML and one GeoJSON, and every independent reader accepts them with the
/// waypoints within 1e-7° and 1 cm of trajectory.csv (recomputed with PROJ).
#[test]
fn exports_of_the_geo_example_pass_every_independent_reader() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = umbra(&[
        "run",
        repo("scenarios/geo/case5.toml").to_str().unwrap(),
        "--export",
        "all",
        "--set",
        "mission.intervals=4",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let export = out.join("export");
    for f in [
        "qgc/uav1.plan",
        "qgc/uav2.plan",
        "qgc/uav3.plan",
        "wpl/uav1.waypoints",
        "wpl/uav3.waypoints",
        "mission.kml",
        "mission.geojson",
    ] {
        assert!(export.join(f).is_file(), "{f} missing");
    }
    // The same files again from the run directory, byte for byte.
    let again = dir.path().join("again");
    let o = umbra(&["export", out.to_str().unwrap(), "--out", again.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    for f in ["qgc/uav2.plan", "wpl/uav2.waypoints", "mission.kml", "mission.geojson"] {
        assert_eq!(std::fs::read(export.join(f)).unwrap(), std::fs::read(again.join(f)).unwrap(), "{f} differs");
    }
    let wpl = std::fs::read_to_string(export.join("wpl/uav1.waypoints")).unwrap();
    assert!(wpl.starts_with("QGC WPL 110\n0\t1\t0\t16\t"), "{wpl:.80}");
    assert_eq!(wpl.lines().count(), 1 + 2 + 4 * 15 + 1);
    let Some(python) = python_env::python("geo::exports_of_the_geo_example_pass_every_independent_reader") else {
        return;
    };
    let o = python_tool(&python, "tools/geo/check_exports.py", &[&out, &export]);
    eprintln!("{}", text(&o));
    assert!(o.status.success(), "{}", text(&o));
}

/// `scenarios/geo/nofly.toml`: its three obstacles (a prism, a mast, a moving balloon) come
/// back as no-fly zones — exclusion fences in every .plan, placemarks of the KML's "No-fly
/// zones" folder, GeoJSON polygons — within 1e-7° of PROJ's conversion, the circles with their
/// radius; the moving one where it is at mission time 0, with a warning.
#[test]
fn no_fly_zones_are_exported_and_pass_every_independent_reader() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = umbra(&[
        "run",
        repo("scenarios/geo/nofly.toml").to_str().unwrap(),
        "--export",
        "all",
        "--set",
        "mission.intervals=2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let err = crate::common::stderr(&o);
    assert!(err.contains("warning: obstacle `balloon` moves") && err.contains("mission time 0"), "{err}");
    assert!(!err.contains("`mast` moves") && !err.contains("`nfz` moves"), "{err}");
    let export = out.join("export");
    let plan: serde_json::Value =
        serde_json::from_slice(&std::fs::read(export.join("qgc/uav1.plan")).unwrap()).unwrap();
    let fence = &plan["geoFence"];
    assert_eq!(fence["version"], 2);
    assert_eq!(fence["polygons"].as_array().unwrap().len(), 1);
    assert_eq!(fence["polygons"][0]["polygon"].as_array().unwrap().len(), 5);
    assert_eq!(fence["polygons"][0]["inclusion"], false);
    let circles = fence["circles"].as_array().unwrap();
    assert_eq!(circles.len(), 2);
    assert_eq!(
        (circles[0]["circle"]["radius"].as_f64(), circles[1]["circle"]["radius"].as_f64()),
        (Some(60.0), Some(40.0))
    );
    assert_eq!(plan["umbra"]["no_fly_zones"][2]["moving"], true);
    let kml = std::fs::read_to_string(export.join("mission.kml")).unwrap();
    assert!(kml.contains("<Folder><name>No-fly zones</name>") && kml.contains("<Placemark><name>mast</name>"));
    let g: serde_json::Value = serde_json::from_slice(&std::fs::read(export.join("mission.geojson")).unwrap()).unwrap();
    let zones: Vec<_> =
        g["features"].as_array().unwrap().iter().filter(|f| f["properties"]["kind"] == "no_fly_zone").collect();
    assert_eq!(zones.len(), 3);
    assert_eq!(
        (zones[0]["properties"]["name"].as_str(), zones[0]["properties"]["z_max_m"].as_f64()),
        (Some("nfz"), Some(1000.0))
    );
    let Some(python) = python_env::python("geo::no_fly_zones_are_exported_and_pass_every_independent_reader") else {
        return;
    };
    let o = python_tool(&python, "tools/geo/check_exports.py", &[&out, &export]);
    eprintln!("{}", text(&o));
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("3 no-fly zones"), "{}", text(&o));
}

/// `scenarios/geo/area.toml`: its operating area, given in degrees, is flown (no UAV outside it
/// at slots or between them) and comes back as the first, inclusion, polygon of every .plan's
/// geofence with its band, the KML's "Operating area" placemark and a GeoJSON polygon of kind
/// operating_area whose vertices are the given latitudes and longitudes; the independent readers
/// agree with PROJ's conversion; and a fence that excludes instead is refused by them.
#[test]
fn the_operating_area_is_flown_exported_and_read_back() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let scenario = repo("scenarios/geo/area.toml");
    let o = umbra(&[
        "run",
        scenario.to_str().unwrap(),
        "--export",
        "all",
        "--set",
        "mission.intervals=3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let metrics: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(metrics["violations"]["obstacle"], 0, "{metrics}");
    assert_eq!(metrics["continuous"]["obstacle_segments"], 0, "{metrics}");
    let export = out.join("export");
    let plan_path = export.join("qgc/uav1.plan");
    let mut plan: serde_json::Value = serde_json::from_slice(&std::fs::read(&plan_path).unwrap()).unwrap();
    let polygons = plan["geoFence"]["polygons"].as_array().unwrap();
    assert_eq!(polygons.len(), 2, "the area, then the prism");
    assert_eq!((polygons[0]["inclusion"].as_bool(), polygons[1]["inclusion"].as_bool()), (Some(true), Some(false)));
    assert_eq!(polygons[0]["polygon"].as_array().unwrap().len(), 6);
    let area = &plan["umbra"]["operating_area"];
    assert_eq!(
        (area["name"].as_str(), area["z_min_m"].as_f64(), area["z_max_m"].as_f64()),
        (Some("site"), Some(250.0), Some(550.0))
    );
    let g: serde_json::Value = serde_json::from_slice(&std::fs::read(export.join("mission.geojson")).unwrap()).unwrap();
    let areas: Vec<_> =
        g["features"].as_array().unwrap().iter().filter(|f| f["properties"]["kind"] == "operating_area").collect();
    assert_eq!(areas.len(), 1);
    // The footprint as given (anticlockwise already), its ring closed: each vertex within 2e-6°
    // (15 cm): the degrees were placed in the local frame at the origin's altitude, the ceiling
    // is 155 m above it, and the local frame's vertical is not the ellipsoid's normal 900 m
    // away (measured: 1.03e-6° of longitude, 8 cm).
    let given = [
        [47.6236, 8.6400],
        [47.6236, 8.6580],
        [47.6272, 8.6580],
        [47.6272, 8.6640],
        [47.6380, 8.6640],
        [47.6380, 8.6400],
    ];
    let ring = areas[0]["geometry"]["coordinates"][0].as_array().unwrap();
    assert_eq!(ring.len(), 7);
    for (v, [lat, lon]) in ring.iter().zip(given) {
        let (x, y) = (v[0].as_f64().unwrap(), v[1].as_f64().unwrap());
        assert!((x - lon).abs() < 2e-6 && (y - lat).abs() < 2e-6, "{v} vs [{lon}, {lat}]");
    }
    let kml = std::fs::read_to_string(export.join("mission.kml")).unwrap();
    assert!(kml.contains("<Folder><name>Operating area</name>") && kml.contains("<styleUrl>#keepin</styleUrl>"));
    let Some(python) = python_env::python("geo::the_operating_area_is_flown_exported_and_read_back") else {
        return;
    };
    let o = python_tool(&python, "tools/geo/check_exports.py", &[&out, &export]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("1 operating area"), "{}", text(&o));
    // The same fence as an exclusion: the readers refuse it.
    plan["geoFence"]["polygons"][0]["inclusion"] = serde_json::Value::Bool(false);
    std::fs::write(&plan_path, serde_json::to_string_pretty(&plan).unwrap()).unwrap();
    let o = python_tool(&python, "tools/geo/check_exports.py", &[&out, &export]);
    assert!(!o.status.success() && text(&o).contains("not an inclusion fence"), "{}", text(&o));
}

/// Only the formats asked for are written, into --out.
#[test]
fn export_writes_the_formats_named() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let o = umbra(&[
        "run",
        repo("scenarios/geo/case5.toml").to_str().unwrap(),
        "--set",
        "mission.intervals=1",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(!run.join("export").exists());
    let out = dir.path().join("maps");
    let o = umbra(&["export", run.to_str().unwrap(), "--format", "kml,geojson", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(out.join("mission.kml").is_file() && out.join("mission.geojson").is_file());
    assert!(!out.join("qgc").exists() && !out.join("wpl").exists());
    let g: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("mission.geojson")).unwrap()).unwrap();
    let f = &g["features"][0];
    assert_eq!(f["geometry"]["type"], "LineString");
    assert_eq!(f["geometry"]["coordinates"].as_array().unwrap().len(), 16);
    // RFC 7946: [lon, lat, h]; the site is at 8.6° E, 47.6° N; h = altitude + 48 m of geoid.
    let c = &f["geometry"]["coordinates"][0];
    assert!((c[0].as_f64().unwrap() - 8.645).abs() < 0.01 && (c[1].as_f64().unwrap() - 47.626).abs() < 0.01, "{c}");
    assert!((c[2].as_f64().unwrap() - (395.0 + 400.0 + 48.0)).abs() < 0.1, "{c}");
    assert_eq!(f["properties"]["speed_mps"], 30.0);
    assert_eq!(f["properties"]["mean_distance_min_m"], 400.0);
}

/// Bad input: exit 2, a message naming the file and the key, nothing written.
#[test]
fn geo_bad_input_names_the_file_and_key_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(repo("scenarios/paper/case5.toml")).unwrap();
    // position_geo without [origin].
    let no_origin = base.replacen("position_m = [-500.0, 0.0, 0.0]", "position_geo = [47.6, 8.6, 395.0]", 1);
    let path = dir.path().join("no-origin.toml");
    std::fs::write(&path, &no_origin).unwrap();
    let out = dir.path().join("out");
    let o = umbra(&["run", path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let line = no_origin.lines().position(|l| l.starts_with("position_geo")).unwrap() + 1;
    let msg = text(&o);
    assert!(
        msg.contains("no-origin.toml")
            && msg.contains("node[0].position_geo")
            && msg.contains(&format!("line {line}"))
            && msg.contains("[origin]"),
        "{msg}"
    );
    assert!(!out.exists());
    // --export on a scenario without an origin: refused before flying.
    let o = umbra(&[
        "run",
        repo("scenarios/paper/case5.toml").to_str().unwrap(),
        "--export",
        "kml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("case5.toml") && text(&o).contains("origin"), "{}", text(&o));
    assert!(!out.exists());
    // An unknown format.
    let o = umbra(&[
        "run",
        repo("scenarios/geo/case5.toml").to_str().unwrap(),
        "--export",
        "kml,shp",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("--export") && text(&o).contains("`shp`"), "{}", text(&o));
    assert!(!out.exists());
    // Both forms of a position; an origin at a pole.
    let geo = std::fs::read_to_string(repo("scenarios/geo/case5.toml")).unwrap();
    for (bad, key) in [
        (
            geo.replacen(
                "position_geo = [47.629000, 8.645348, 395.0]",
                "position_geo = [47.629, 8.645, 395.0]\nposition_m = [0.0, 0.0]",
                1,
            ),
            "node[0].position_geo",
        ),
        (geo.replacen("latitude_deg = 47.629", "latitude_deg = 90.0", 1), "origin.latitude_deg"),
        (
            geo.replacen("position_geo = [47.629000, 8.645348, 395.0]", "position_geo = [47.629, 8.645]", 1),
            "node[0].position_geo",
        ),
    ] {
        let path = dir.path().join("bad.toml");
        std::fs::write(&path, &bad).unwrap();
        let o = umbra(&["check", path.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
        assert!(text(&o).contains(key) && text(&o).contains("line "), "{key}: {}", text(&o));
    }
    // export of a directory without a run in it.
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let o = umbra(&["export", empty.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("scenario.toml"), "{}", text(&o));
    assert!(!empty.join("export").exists());
}

/// `position_geo` lands where `position_m` would: the example's nodes are Case 5's, to the
/// centimetre-level rounding of their surveyed positions plus their terrain height.
#[test]
fn position_geo_places_nodes_in_the_local_frame() {
    let s = Scenario::from_toml_str(&std::fs::read_to_string(repo("scenarios/geo/case5.toml")).unwrap()).unwrap();
    let want = [[-500.0, 0.0, 0.0], [500.0, 0.0, 3.0], [0.0, 650.0, 7.0]];
    for (n, w) in s.nodes.iter().zip(want) {
        for (got, want) in n.position_m.iter().zip(w) {
            assert!((got - want).abs() < 0.1, "{}: {:?}", n.name, n.position_m);
        }
    }
    // scenario.toml as run writes position_m and [origin], and parses back to the same scenario.
    let again = Scenario::from_toml_str(&s.to_toml_string()).unwrap();
    assert_eq!(again, s);
    // --set may give a position either way.
    let moved = s.with_overrides([("uav[0].position_geo", "[47.626302, 8.645349, 795.0]")]).unwrap();
    assert!((moved.uavs[0].start.position_m[0] + 500.0).abs() < 0.1, "{:?}", moved.uavs[0].start);
}

/// With an origin, the report's tracks figure has longitude and latitude axes and its 3-D view
/// carries every UAV's latitude, longitude and altitude per step.
#[test]
fn the_report_shows_latitude_and_longitude_with_an_origin() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = umbra(&[
        "run",
        repo("scenarios/geo/case5.toml").to_str().unwrap(),
        "--set",
        "mission.intervals=1",
        "--report",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let svg = std::fs::read_to_string(out.join("figures/tracks.svg")).unwrap();
    assert!(svg.contains("latitude (° N, WGS84)") && svg.contains("longitude (° E, WGS84)"), "no geographic axes");
    // The site lies at 8.64–8.66° E, 47.62–47.64° N: the tick labels are degrees there.
    assert!(svg.contains("\n8.64") && svg.contains("\n47.62"), "no longitude or latitude ticks");
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let start = html.find("\"geo\":{").expect("the 3-D view's geographic data");
    // uav1 starts at (−500, −300, 400) m: 47.6263019° N, 8.6453486° E, 795.03 m (PROJ).
    assert!(html[start..].contains("[47.6263019,8.6453486,795.03]"), "{}", &html[start..start + 300]);
    // Without an origin there is none.
    let plain = dir.path().join("plain");
    let o = umbra(&[
        "run",
        repo("scenarios/paper/case1.toml").to_str().unwrap(),
        "--set",
        "mission.intervals=1",
        "--report",
        "--out",
        plain.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(std::fs::read_to_string(plain.join("report.html")).unwrap().contains("\"geo\":null"));
    assert!(!std::fs::read_to_string(plain.join("figures/tracks.svg")).unwrap().contains("latitude"));
}
