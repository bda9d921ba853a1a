//! KML for Google Earth: one `gx:Track` per UAV, time-stamped so that Google Earth animates
//! the mission with its time slider, and one placemark per node.
//!
//! Tracks have one `<when>`/`<gx:coord>` pair per step 0..=K·L; mission time 0 is
//! [`EPOCH`] (the mission has no date of its own). Altitudes are `absolute`: above mean sea
//! level, KML's datum and Umbra's. Each UAV's and each node's style has its colour in the
//! report's figures. `ExtendedData` carries the evaluator's figures.
//!
//! **No-fly zones.** When the scenario has obstacles, a folder "No-fly zones" follows the nodes,
//! with one placemark per zone ([`GeoZone`]) named after its obstacle, in the style `nofly`
//! (red edges, translucent red faces). Its geometry is a `MultiGeometry` of polygons, all
//! `absolute` and not extruded (`extrude` would draw walls down to the terrain, not to the
//! zone's floor): first the ceiling (the outline at the band's top, its outer boundary), then
//! the floor (the same outline at the band's bottom), then one wall per edge between them, so
//! that the zone is drawn as the solid over its altitude band. A cylinder's outline is its
//! circumscribed [`CIRCLE_VERTICES`](super::CIRCLE_VERTICES)-gon. `ExtendedData` gives the band
//! (`z_min_m`, `z_max_m`, local z) and `moving`; a moving zone is drawn where it is at mission
//! time 0. The operating area is drawn the same way in a folder "Operating area" before the
//! zones, in the style `keepin` (green edges, faint green faces).

use super::{GeoRun, GeoZone, Style, num};
use crate::model::geodetic::{ALTITUDE_DATUM, Geodetic};
use std::fmt::Write as _;

/// The instant of mission time 0 in the `<when>` stamps.
pub const EPOCH: &str = "2000-01-01T00:00:00Z";

/// The KML document of a mission.
pub fn kml(run: &GeoRun<'_>, style: &Style) -> String {
    let s = run.scenario;
    let e = run.evaluation;
    let mut k = String::new();
    k.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    k.push_str("<kml xmlns=\"http://www.opengis.net/kml/2.2\" xmlns:gx=\"http://www.google.com/kml/ext/2.2\">\n");
    k.push_str("<Document>\n");
    let _ = writeln!(k, "<name>{}</name>", esc(&s.name));
    let _ = writeln!(
        k,
        "<description>Umbra mission `{}`: {} UAVs, {} nodes, {} slots of {} s. E = {}, D = {}. Altitudes: {}. Mission time 0 is {EPOCH}.</description>",
        esc(&s.name),
        s.uavs.len(),
        s.nodes.len(),
        s.mission.total_steps(),
        num(s.mission.slot_s),
        num(e.eavesdropping_ratio),
        num(e.mean_disguise),
        ALTITUDE_DATUM
    );
    for i in 0..s.uavs.len() {
        let c = kml_colour(style.uav(i));
        let _ = writeln!(
            k,
            "<Style id=\"uav{i}\"><IconStyle><color>{c}</color></IconStyle><LineStyle><color>{c}</color><width>3</width></LineStyle></Style>"
        );
    }
    for j in 0..s.nodes.len() {
        let c = kml_colour(style.node(j));
        let _ =
            writeln!(k, "<Style id=\"node{j}\"><IconStyle><color>{c}</color><scale>1.2</scale></IconStyle></Style>");
    }
    if run.area.is_some() {
        let _ = writeln!(
            k,
            "<Style id=\"keepin\"><LineStyle><color>{AREA_LINE}</color><width>2</width></LineStyle><PolyStyle><color>{AREA_FILL}</color></PolyStyle></Style>"
        );
    }
    if !run.zones.is_empty() {
        let _ = writeln!(
            k,
            "<Style id=\"nofly\"><LineStyle><color>{NOFLY_LINE}</color><width>2</width></LineStyle><PolyStyle><color>{NOFLY_FILL}</color></PolyStyle></Style>"
        );
    }
    k.push_str("<Folder><name>UAVs</name>\n");
    for (i, uav) in s.uavs.iter().enumerate() {
        let _ = writeln!(k, "<Placemark><name>{}</name><styleUrl>#uav{i}</styleUrl>", esc(&uav.name));
        k.push_str("<ExtendedData>");
        for (name, value) in [
            ("speed_mps", uav.speed_mps),
            ("mean_distance_min_m", uav.mean_distance_min_m),
            ("mean_disguise", e.uavs.get(i).map_or(f64::NAN, |u| u.mean_disguise)),
            ("eavesdropping_ratio", e.eavesdropping_ratio),
        ] {
            let _ = write!(k, "<Data name=\"{name}\"><value>{}</value></Data>", num(value));
        }
        k.push_str("</ExtendedData>\n<gx:Track><altitudeMode>absolute</altitudeMode>\n");
        for step in 0..run.states[i].len() {
            let _ = writeln!(k, "<when>{}</when>", timestamp(run.time_s(step)));
        }
        for g in &run.states[i] {
            let _ = writeln!(
                k,
                "<gx:coord>{} {} {}</gx:coord>",
                num(g.longitude_deg),
                num(g.latitude_deg),
                num(g.altitude_m)
            );
        }
        k.push_str("</gx:Track></Placemark>\n");
    }
    k.push_str("</Folder>\n<Folder><name>Nodes</name>\n");
    for (j, (node, g)) in s.nodes.iter().zip(&run.nodes).enumerate() {
        let _ = write!(k, "<Placemark><name>{}</name><styleUrl>#node{j}</styleUrl><ExtendedData>", esc(&node.name));
        if let Some(n) = e.nodes.get(j) {
            let _ = write!(
                k,
                "<Data name=\"eavesdropping_ratio\"><value>{}</value></Data><Data name=\"min_snr_margin_db\"><value>{}</value></Data>",
                num(n.eavesdropping_ratio),
                num(n.min_snr_margin_db)
            );
        }
        let _ = writeln!(
            k,
            "</ExtendedData><Point><altitudeMode>absolute</altitudeMode><coordinates>{},{},{}</coordinates></Point></Placemark>",
            num(g.longitude_deg),
            num(g.latitude_deg),
            num(g.altitude_m)
        );
    }
    k.push_str("</Folder>\n");
    if let Some(a) = &run.area {
        k.push_str("<Folder><name>Operating area</name>\n");
        zone_placemark(&mut k, a);
        k.push_str("</Folder>\n");
    }
    if !run.zones.is_empty() {
        k.push_str("<Folder><name>No-fly zones</name>\n");
        for z in &run.zones {
            zone_placemark(&mut k, z);
        }
        k.push_str("</Folder>\n");
    }
    k.push_str("</Document>\n</kml>\n");
    k
}

/// The no-fly zones' edge colour (opaque red), KML order.
pub const NOFLY_LINE: &str = "ff0000ff";
/// The no-fly zones' face colour (red, alpha 0x4d: 30 % opaque), KML order.
pub const NOFLY_FILL: &str = "4d0000ff";

/// The operating area's edge colour (opaque green), KML order.
pub const AREA_LINE: &str = "ff00aa00";
/// The operating area's face colour (green, alpha 0x1a: 10 % opaque), KML order.
pub const AREA_FILL: &str = "1a00aa00";

/// Appends one zone's placemark to `k`: ceiling, floor and walls, in style `keepin` for the
/// operating area and `nofly` otherwise.
pub fn zone_placemark(k: &mut String, z: &GeoZone) {
    let style = if z.keep_in { "keepin" } else { "nofly" };
    let _ = write!(k, "<Placemark><name>{}</name><styleUrl>#{style}</styleUrl><ExtendedData>", esc(&z.name));
    let _ = write!(
        k,
        "<Data name=\"z_min_m\"><value>{}</value></Data><Data name=\"z_max_m\"><value>{}</value></Data><Data name=\"moving\"><value>{}</value></Data>",
        num(z.z_min_m),
        num(z.z_max_m),
        z.moving
    );
    k.push_str("</ExtendedData>\n<MultiGeometry>\n");
    polygon(k, &z.ceiling);
    polygon(k, &z.floor);
    let n = z.ceiling.len().min(z.floor.len());
    for i in 0..n {
        let j = (i + 1) % n;
        polygon(k, &[z.floor[i], z.floor[j], z.ceiling[j], z.ceiling[i]]);
    }
    k.push_str("</MultiGeometry></Placemark>\n");
}

/// A polygon with `ring` (not closed) as its outer boundary, closed here.
fn polygon(k: &mut String, ring: &[Geodetic]) {
    k.push_str(
        "<Polygon><extrude>0</extrude><altitudeMode>absolute</altitudeMode><outerBoundaryIs><LinearRing><coordinates>",
    );
    for (n, g) in ring.iter().chain(ring.first()).enumerate() {
        let sep = if n == 0 { "" } else { " " };
        let _ = write!(k, "{sep}{},{},{}", num(g.longitude_deg), num(g.latitude_deg), num(g.altitude_m));
    }
    k.push_str("</coordinates></LinearRing></outerBoundaryIs></Polygon>\n");
}

/// KML's colour order: alpha, blue, green, red, in hex.
pub fn kml_colour([r, g, b]: [u8; 3]) -> String {
    format!("ff{b:02x}{g:02x}{r:02x}")
}

/// `t_s` seconds after [`EPOCH`] as an xsd:dateTime, to the millisecond.
pub fn timestamp(t_s: f64) -> String {
    let ms = (t_s * 1000.0).round().max(0.0) as u64;
    let (days, rem) = (ms / 86_400_000, ms % 86_400_000);
    let (h, m, sec, milli) = (rem / 3_600_000, rem / 60_000 % 60, rem / 1000 % 60, rem % 1000);
    let (y, mo, d) = civil_from_days(days as i64 + 10_957); // 2000-01-01 is day 10 957 of 1970
    let frac = if milli == 0 { String::new() } else { format!(".{milli:03}") };
    format!("{y:04}-{mo:02}-{d:02}T{h:02}:{m:02}:{sec:02}{frac}Z")
}

/// The proleptic Gregorian date of a day count from 1970-01-01 (H. Hinnant's algorithm).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

/// Escapes text for XML.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timestamps_count_from_the_epoch() {
        assert_eq!(timestamp(0.0), "2000-01-01T00:00:00Z");
        assert_eq!(timestamp(7.5), "2000-01-01T00:00:07.500Z");
        assert_eq!(timestamp(3_661.0), "2000-01-01T01:01:01Z");
        // 60 days: 31 of January and 29 of February 2000 (a leap year) → 1 March.
        assert_eq!(timestamp(60.0 * 86_400.0), "2000-03-01T00:00:00Z");
        assert_eq!(timestamp(366.0 * 86_400.0), "2001-01-01T00:00:00Z");
    }

    #[test]
    fn colours_are_alpha_blue_green_red() {
        assert_eq!(kml_colour([0x1f, 0x77, 0xb4]), "ffb4771f");
        assert_eq!(esc("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }
}
