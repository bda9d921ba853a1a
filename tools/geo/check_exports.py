#!/usr/bin/env python3
"""Checks Umbra's exports of a run with independent readers.

    python check_exports.py RUN_DIR EXPORT_DIR

RUN_DIR holds scenario.toml and trajectory.csv (as `umbra run` writes them); EXPORT_DIR the
files of `umbra export` (qgc/*.plan, wpl/*.waypoints, mission.kml, mission.geojson). Every
expected position is recomputed here from trajectory.csv and the scenario's [origin] with
PROJ (pyproj: ENU -> ECEF by the standard rotation, ECEF -> geodetic by PROJ), never with
Umbra's code. Then:

- pymavlink's mavwp.MAVWPLoader loads every WPL file; each waypoint is within 1e-7 degrees
  and 1 cm of trajectory.csv;
- each .plan is checked against the keys and types of QGroundControl's Plan file format,
  and its waypoints against trajectory.csv the same way;
- pyogrio (GDAL) reads the GeoJSON and the KML: feature counts and coordinates;
- fastkml parses the KML: one gx:Track per UAV, with one <when> per step;
- every [[obstacle]] of the scenario comes back as a no-fly zone: in each .plan's geoFence as
  an exclusion polygon (a prism: its vertex count, each vertex within 1e-7 degrees) or circle
  (centre within 1e-7 degrees, the radius exactly); in the GeoJSON (GDAL) as a Polygon
  feature of kind no_fly_zone with its band; in the KML (GDAL and fastkml) as a placemark of
  the "No-fly zones" folder whose ceiling and floor are the outline at the band's top and
  bottom (within 1e-7 degrees and 1 cm). The expected outlines are rebuilt here from the
  scenario's obstacles: a footprint listed anticlockwise, a cylinder as the regular 64-gon
  circumscribed about it, a moving obstacle where its track puts it at mission time 0;
- the [operating_area], when there is one, comes back the same way as a keep-in zone: the
  first polygon of each .plan's geoFence, an inclusion fence, with its band in the `umbra`
  member; a GeoJSON Polygon of kind operating_area; the placemark of the KML's "Operating
  area" folder (style #keepin), ceiling, floor and walls.

Prints the largest deviations and exits 1 on the first failed check.
"""

import csv
import json
import math
import struct
import sys
import tomllib
from pathlib import Path

import numpy as np
import pyogrio
from fastkml import kml as fkml
from pymavlink import mavwp
from pyproj import Transformer

DEG_TOL = 1e-7  # degrees
CIRCLE_VERTICES = 64  # the polygon that draws a cylinder
ALT_TOL = 0.01  # m

TO_ECEF = Transformer.from_crs("EPSG:4979", "EPSG:4978", always_xy=True)


def fail(msg):
    print(f"FAIL: {msg}")
    sys.exit(1)


def enu_to_geodetic(origin, e, n, u):
    """Local ENU (m) at the origin -> (lat, lon, altitude AMSL) with PROJ."""
    lat0, lon0 = math.radians(origin["latitude_deg"]), math.radians(origin["longitude_deg"])
    geoid = origin.get("geoid_height_m", 0.0)
    x0, y0, z0 = TO_ECEF.transform(origin["longitude_deg"], origin["latitude_deg"], origin["altitude_m"] + geoid)
    sl, cl, sp, cp = math.sin(lon0), math.cos(lon0), math.sin(lat0), math.cos(lat0)
    dx = -sl * e - sp * cl * n + cp * cl * u
    dy = cl * e - sp * sl * n + cp * sl * u
    dz = cp * n + sp * u
    lon, lat, h = TO_ECEF.transform(x0 + dx, y0 + dy, z0 + dz, direction="INVERSE")
    return lat, lon, h - geoid


def from_wkb(blobs):
    """Coordinates of WKB Point / LineString geometries with z (ISO or extended WKB)."""
    out = []
    for b in blobs:
        b = bytes(b)
        order = "<" if b[0] == 1 else ">"
        kind = int(np.frombuffer(b[1:5], dtype=order + "u4")[0])
        if kind & 0x80000000:
            base, has_z = kind & 0xFF, True
        else:
            base, has_z = kind % 1000, kind // 1000 in (1, 3)
        if not has_z:
            fail(f"geometry type {kind} has no z")
        if base == 1:
            out.append(np.frombuffer(b[5:29], dtype=order + "f8").reshape(1, 3))
        elif base == 2:
            n = int(np.frombuffer(b[5:9], dtype=order + "u4")[0])
            out.append(np.frombuffer(b[9 : 9 + 24 * n], dtype=order + "f8").reshape(n, 3))
        else:
            fail(f"unexpected geometry type {kind}")
    return out


def parse_wkb(b, off=0):
    """One WKB geometry with z from offset `off`: ((kind, parts), next offset), where a point or
    line string is ("line", [coords]), a polygon ("polygon", [ring coords, ...]) and a multi
    geometry or collection ("multi", [geometries])."""
    order = "<" if b[off] == 1 else ">"
    kind = struct.unpack_from(order + "I", b, off + 1)[0]
    off += 5
    if kind & 0x80000000:
        base, has_z = kind & 0xFF, True
        if kind & 0x20000000:
            off += 4
    else:
        base, has_z = kind % 1000, kind // 1000 in (1, 3)
    if not has_z:
        fail(f"geometry type {kind} has no z")

    def points(off, n):
        return np.frombuffer(b[off : off + 24 * n], dtype=order + "f8").reshape(n, 3), off + 24 * n

    def count(off):
        return struct.unpack_from(order + "I", b, off)[0], off + 4

    if base == 1:
        p, off = points(off, 1)
        return ("line", [p]), off
    if base == 2:
        n, off = count(off)
        p, off = points(off, n)
        return ("line", [p]), off
    if base == 3:
        rings, off = [], off
        nr, off = count(off)
        for _ in range(nr):
            n, off = count(off)
            p, off = points(off, n)
            rings.append(p)
        return ("polygon", rings), off
    if base in (4, 5, 6, 7):
        parts = []
        n, off = count(off)
        for _ in range(n):
            g, off = parse_wkb(b, off)
            parts.append(g)
        return ("multi", parts), off
    fail(f"unexpected geometry type {kind}")


def polygons_of(blob):
    """The polygons (lists of rings) of a WKB Polygon, MultiPolygon or collection, in order."""
    def walk(g):
        kind, parts = g
        if kind == "polygon":
            return [parts]
        if kind == "multi":
            return [p for part in parts for p in walk(part)]
        fail(f"expected polygons, got a {kind}")

    return walk(parse_wkb(bytes(blob))[0])


def offset_at_0(obstacle):
    """The offset of a moving obstacle at mission time 0 (0 when stationary or velocity-driven)."""
    track = obstacle.get("track") or []
    if not track:
        return [0.0, 0.0, 0.0]
    pts = [(w["t_s"], (list(w["offset_m"]) + [0.0])[:3]) for w in track]
    if 0.0 <= pts[0][0]:
        return pts[0][1]
    for (t0, a), (t1, b) in zip(pts, pts[1:]):
        if t0 <= 0.0 < t1:
            s = (0.0 - t0) / (t1 - t0)
            return [a[k] + s * (b[k] - a[k]) for k in range(3)]
    return pts[-1][1]


def zones_of(scenario, origin):
    """Every obstacle as the zone the exports should hold, recomputed with PROJ; then the
    operating area, as a prism, in a list of its own."""
    area = scenario.get("operating_area")
    keep_in = [dict(area, kind="prism", name=area.get("name", "operating area"))] if area else []
    return solids(scenario.get("obstacle", []), origin), solids(keep_in, origin)


def solids(obstacles, origin):
    out = []
    for o in obstacles:
        dx, dy, dz = offset_at_0(o)
        z_min, z_max = o["z_min_m"] + dz, o["z_max_m"] + dz
        circle = None
        if o["kind"] == "prism":
            ring = [(x + dx, y + dy) for x, y in o["footprint_m"]]
            area = sum(ring[k][0] * ring[(k + 1) % len(ring)][1] - ring[(k + 1) % len(ring)][0] * ring[k][1]
                       for k in range(len(ring)))
            if area < 0:
                ring.reverse()
        else:
            cx, cy = o["centre_m"][0] + dx, o["centre_m"][1] + dy
            r = o["radius_m"] / math.cos(math.pi / CIRCLE_VERTICES)
            ring = [(cx + r * math.cos(2 * math.pi * k / CIRCLE_VERTICES),
                     cy + r * math.sin(2 * math.pi * k / CIRCLE_VERTICES)) for k in range(CIRCLE_VERTICES)]
            circle = (enu_to_geodetic(origin, cx, cy, z_max), o["radius_m"])
        out.append({
            "name": o["name"],
            "z_min_m": z_min,
            "z_max_m": z_max,
            "ceiling": [enu_to_geodetic(origin, x, y, z_max) for x, y in ring],
            "floor": [enu_to_geodetic(origin, x, y, z_min) for x, y in ring],
            "circle": circle,
        })
    return out


def check_ring(worst, what, coords, want, closed=True, height_offset=0.0):
    """A ring read back (lon, lat, z rows; closed when `closed`) against the expected points."""
    coords = [tuple(c) for c in coords]
    if closed:
        if len(coords) < 2 or coords[0] != coords[-1]:
            fail(f"{what}: the ring is not closed")
        coords = coords[:-1]
    if len(coords) != len(want):
        fail(f"{what}: {len(coords)} vertices, expected {len(want)}")
    for c, w in zip(coords, want):
        worst.check(what, (c[1], c[0], c[2] - height_offset), w)


class Worst:
    """The largest deviations seen, per check."""

    def __init__(self):
        self.deg = {}
        self.alt = {}

    def check(self, what, got, want):
        """got, want: (lat, lon, alt)."""
        d = max(abs(got[0] - want[0]), abs(got[1] - want[1]))
        a = abs(got[2] - want[2])
        self.deg[what] = max(self.deg.get(what, 0.0), d)
        self.alt[what] = max(self.alt.get(what, 0.0), a)
        if d > DEG_TOL or a > ALT_TOL:
            fail(f"{what}: {got} differs from the recomputed {want} by {d:.3g} deg, {a:.3g} m")


def main(run_dir, export_dir):
    run_dir, export_dir = Path(run_dir), Path(export_dir)
    scenario = tomllib.loads((run_dir / "scenario.toml").read_text())
    origin = scenario.get("origin") or fail("scenario.toml has no [origin]")
    geoid = origin.get("geoid_height_m", 0.0)
    uavs = [u["name"] for u in scenario["uav"]]
    steps = scenario["mission"]["intervals"] * scenario["mission"]["slots"]
    slot_s = scenario["mission"]["slot_s"]
    track = {u: [None] * (steps + 1) for u in uavs}
    with open(run_dir / "trajectory.csv", newline="") as f:
        for row in csv.DictReader(f):
            track[row["uav"]][int(row["step"])] = enu_to_geodetic(
                origin, float(row["x_m"]), float(row["y_m"]), float(row["z_m"])
            )
    nodes = {n["name"]: enu_to_geodetic(origin, *(n["position_m"] + [0.0])[:3]) for n in scenario["node"]}
    speeds = {u["name"]: u["speed_mps"] for u in scenario["uav"]}
    zones, area = zones_of(scenario, origin)
    worst = Worst()
    stems = {p.stem for p in (export_dir / "wpl").glob("*.waypoints")}
    if stems != set(uavs):
        fail(f"WPL files {sorted(stems)} are not one per UAV {uavs}")

    # pymavlink: QGC WPL 110
    for u in uavs:
        loader = mavwp.MAVWPLoader()
        count = loader.load(str(export_dir / "wpl" / f"{u}.waypoints"))
        if count != steps + 3:
            fail(f"{u}.waypoints: pymavlink loaded {count} items, expected home + speed + {steps + 1} waypoints")
        items = [loader.wp(i) for i in range(count)]
        if items[1].command != 178 or abs(items[1].param2 - speeds[u]) > 1e-12:
            fail(f"{u}.waypoints: item 1 is not DO_CHANGE_SPEED to {speeds[u]} m/s")
        wps = [w for w in items[2:] if w.command == 16]
        if len(wps) != steps + 1 or any(w.frame != 0 for w in wps):
            fail(f"{u}.waypoints: expected {steps + 1} NAV_WAYPOINTs in MAV_FRAME_GLOBAL")
        for step, w in enumerate(wps):
            worst.check(f"WPL {u}", (w.x, w.y, w.z), track[u][step])

    # QGroundControl .plan: the documented keys and types
    for u in uavs:
        plan = json.loads((export_dir / "qgc" / f"{u}.plan").read_text())
        expect = {"fileType": str, "version": int, "groundStation": str, "mission": dict, "geoFence": dict, "rallyPoints": dict}
        for key, ty in expect.items():
            if not isinstance(plan.get(key), ty):
                fail(f"{u}.plan: `{key}` missing or not {ty.__name__}")
        if plan["fileType"] != "Plan" or plan["version"] != 1:
            fail(f"{u}.plan: fileType/version are {plan['fileType']}/{plan['version']}")
        m = plan["mission"]
        for key, ty in {"version": int, "items": list, "plannedHomePosition": list, "cruiseSpeed": (int, float),
                        "hoverSpeed": (int, float), "firmwareType": int, "vehicleType": int,
                        "globalPlanAltitudeMode": int}.items():
            if not isinstance(m.get(key), ty):
                fail(f"{u}.plan: mission.{key} missing or of the wrong type")
        if m["version"] != 2 or len(m["plannedHomePosition"]) != 3 or m["cruiseSpeed"] != speeds[u]:
            fail(f"{u}.plan: mission.version, plannedHomePosition or cruiseSpeed is wrong")
        fence = plan["geoFence"]
        if fence.get("version") != 2 or not isinstance(fence.get("circles"), list) or \
                not isinstance(fence.get("polygons"), list) or set(fence) != {"version", "circles", "polygons"}:
            fail(f"{u}.plan: geoFence is not version 2 with circles and polygons")
        want_polygons = area + [z for z in zones if z["circle"] is None]
        want_circles = [z for z in zones if z["circle"] is not None]
        if len(fence["polygons"]) != len(want_polygons) or len(fence["circles"]) != len(want_circles):
            fail(f"{u}.plan: geoFence has {len(fence['polygons'])} polygons and {len(fence['circles'])} circles, "
                 f"expected {len(want_polygons)} and {len(want_circles)}")
        for k, (got, z) in enumerate(zip(fence["polygons"], want_polygons)):
            inclusion = k < len(area)
            if got.get("inclusion") is not inclusion or got.get("version") != 1:
                fail(f"{u}.plan: fence polygon {z['name']} is not an {'inclusion' if inclusion else 'exclusion'} "
                     "fence of version 1")
            if len(got["polygon"]) != len(z["ceiling"]):
                fail(f"{u}.plan: fence polygon {z['name']} has {len(got['polygon'])} vertices, "
                     f"expected {len(z['ceiling'])}")
            for v, w in zip(got["polygon"], z["ceiling"]):
                if len(v) != 2:
                    fail(f"{u}.plan: fence polygon {z['name']} has a vertex {v} that is not [lat, lon]")
                worst.check("plan geofence polygon", (v[0], v[1], w[2]), w)
        for got, z in zip(fence["circles"], want_circles):
            if got.get("inclusion") is not False or got.get("version") != 1:
                fail(f"{u}.plan: fence circle {z['name']} is not an exclusion fence of version 1")
            c, r = got["circle"]["center"], got["circle"]["radius"]
            centre, radius = z["circle"]
            worst.check("plan geofence circle", (c[0], c[1], centre[2]), centre)
            if abs(r - radius) > 1e-9:
                fail(f"{u}.plan: fence circle {z['name']} has radius {r}, expected {radius}")
        for z in area:
            member = plan.get("umbra", {}).get("operating_area") or fail(f"{u}.plan: no umbra.operating_area")
            if member.get("name") != z["name"] or any(abs(member.get(k, math.inf) - z[k]) > 1e-9
                                                      for k in ("z_min_m", "z_max_m")):
                fail(f"{u}.plan: umbra.operating_area is {member}, expected {z['name']} over "
                     f"[{z['z_min_m']}, {z['z_max_m']}] m")
        if plan["rallyPoints"] != {"points": [], "version": 2}:
            fail(f"{u}.plan: rallyPoints is not empty version 2")
        wps = []
        for k, item in enumerate(m["items"]):
            for key, ty in {"type": str, "command": int, "doJumpId": int, "frame": int, "params": list,
                            "autoContinue": bool}.items():
                if not isinstance(item.get(key), ty):
                    fail(f"{u}.plan: items[{k}].{key} missing or of the wrong type")
            if item["type"] != "SimpleItem" or len(item["params"]) != 7 or item["doJumpId"] != k + 1:
                fail(f"{u}.plan: items[{k}] is not a SimpleItem with 7 params and doJumpId {k + 1}")
            if item["command"] == 16:
                if item["frame"] != 0 or item.get("AltitudeMode") != 2 or "AMSLAltAboveTerrain" not in item:
                    fail(f"{u}.plan: items[{k}] is not MAV_FRAME_GLOBAL, AltitudeMode 2 (absolute)")
                p = item["params"]
                if p[6] != item["Altitude"]:
                    fail(f"{u}.plan: items[{k}] Altitude differs from param 7")
                wps.append((p[4], p[5], p[6]))
            elif item["command"] != 178:
                fail(f"{u}.plan: items[{k}] has command {item['command']}, expected 16 or 178")
        if len(wps) != steps + 1:
            fail(f"{u}.plan: {len(wps)} waypoints, expected {steps + 1}")
        for step, w in enumerate(wps):
            worst.check(f"plan {u}", w, track[u][step])

    # pyogrio (GDAL): GeoJSON, heights ellipsoidal (altitude + geoid height)
    gj = export_dir / "mission.geojson"
    info = pyogrio.read_info(gj)
    features = len(uavs) + len(nodes) + len(zones) + len(area)
    if info["features"] != features:
        fail(f"GeoJSON: GDAL reads {info['features']} features, expected {features}")
    if "4326" not in (info["crs"] or ""):
        fail(f"GeoJSON: GDAL's CRS is {info['crs']}, expected WGS84 (EPSG:4326)")
    meta, fids, geoms, fields = pyogrio.raw.read(gj, return_fids=True)
    columns = meta["fields"].tolist()
    names = list(fields[columns.index("name")])
    kinds = list(fields[columns.index("kind")])
    got_zones, got_area = [], []
    for k, (name, kind, blob) in enumerate(zip(names, kinds, geoms)):
        if kind in ("no_fly_zone", "operating_area"):
            (got_zones if kind == "no_fly_zone" else got_area).append((name, k, blob))
            continue
        (_, [coords]), _ = parse_wkb(bytes(blob))
        want = track[name] if name in track else [nodes[name]]
        if len(coords) != len(want) or coords.shape[1] != 3:
            fail(f"GeoJSON {name}: {coords.shape} coordinates, expected {len(want)} with z")
        for c, w in zip(coords, want):
            worst.check(f"GeoJSON {'uav' if name in track else 'node'}", (c[1], c[0], c[2] - geoid), w)
    if [g[0] for g in got_zones] != [z["name"] for z in zones]:
        fail(f"GeoJSON: no-fly zones {[g[0] for g in got_zones]}, expected {[z['name'] for z in zones]}")
    if [g[0] for g in got_area] != [z["name"] for z in area]:
        fail(f"GeoJSON: operating area {[g[0] for g in got_area]}, expected {[z['name'] for z in area]}")
    for (name, k, blob), z in zip(got_zones + got_area, zones + area):
        polys = polygons_of(blob)
        if len(polys) != 1 or len(polys[0]) != 1:
            fail(f"GeoJSON zone {name}: not a Polygon of one ring")
        check_ring(worst, "GeoJSON no-fly zone", polys[0][0], z["ceiling"], height_offset=geoid)
        for key in ("z_min_m", "z_max_m"):
            if abs(float(fields[columns.index(key)][k]) - z[key]) > 1e-9:
                fail(f"GeoJSON zone {name}: {key} is {fields[columns.index(key)][k]}, expected {z[key]}")

    # pyogrio (GDAL): KML, one layer per folder
    kml_path = export_dir / "mission.kml"
    layers = [row[0] for row in pyogrio.list_layers(kml_path)]
    want_layers = ["UAVs", "Nodes"] + (["Operating area"] if area else []) + (["No-fly zones"] if zones else [])
    if layers != want_layers:
        fail(f"KML: GDAL sees layers {layers}, expected {', '.join(want_layers)}")
    for layer, solids_here in (("Operating area", area), ("No-fly zones", zones)):
        if not solids_here:
            continue
        meta, _, geoms, fields = pyogrio.raw.read(kml_path, layer=layer)
        got = list(fields[meta["fields"].tolist().index("Name")])
        if got != [z["name"] for z in solids_here]:
            fail(f"KML layer {layer}: GDAL reads {got}")
        for z, blob in zip(solids_here, geoms):
            polys = polygons_of(blob)
            n = len(z["ceiling"])
            if len(polys) != 2 + n:
                fail(f"KML zone {z['name']}: GDAL reads {len(polys)} polygons, expected ceiling, floor and {n} walls")
            check_ring(worst, "KML/GDAL no-fly zone", polys[0][0], z["ceiling"])
            check_ring(worst, "KML/GDAL no-fly zone", polys[1][0], z["floor"])
            for k in range(n):
                j = (k + 1) % n
                wall = [z["floor"][k], z["floor"][j], z["ceiling"][j], z["ceiling"][k]]
                check_ring(worst, "KML/GDAL no-fly wall", polys[2 + k][0], wall)
    for layer, expected in (("UAVs", track), ("Nodes", {k: [v] for k, v in nodes.items()})):
        meta, _, geoms, fields = pyogrio.raw.read(kml_path, layer=layer)
        got = list(fields[meta["fields"].tolist().index("Name")])
        if sorted(got) != sorted(expected):
            fail(f"KML layer {layer}: GDAL reads {got}")
        for name, g in zip(got, from_wkb(geoms)):
            coords = g
            if len(coords) != len(expected[name]):
                fail(f"KML {name}: GDAL reads {len(coords)} points, expected {len(expected[name])}")
            for c, w in zip(coords, expected[name]):
                worst.check(f"KML/GDAL {layer}", (c[1], c[0], c[2]), w)

    # fastkml: the gx:Track elements, their time stamps and coordinates
    doc = fkml.KML.parse(kml_path, strict=True)
    placemarks = []

    def walk(feature):
        for f in getattr(feature, "features", []) or []:
            if type(f).__name__ == "Placemark":
                placemarks.append(f)
            walk(f)

    walk(doc)
    if len(placemarks) != features:
        fail(f"fastkml: {len(placemarks)} placemarks, expected {features}")
    tracks = 0

    def styled(url):
        return [p for p in placemarks if p.style_url is not None and p.style_url.url == url]

    zone_placemarks, area_placemarks = styled("#nofly"), styled("#keepin")
    if [p.name for p in zone_placemarks] != [z["name"] for z in zones]:
        fail(f"fastkml: no-fly placemarks {[p.name for p in zone_placemarks]}, expected {[z['name'] for z in zones]}")
    if [p.name for p in area_placemarks] != [z["name"] for z in area]:
        fail(f"fastkml: keep-in placemarks {[p.name for p in area_placemarks]}, expected {[z['name'] for z in area]}")
    zone_placemarks += area_placemarks
    for p, z in zip(zone_placemarks, zones + area):
        polys = p.kml_geometry.kml_geometries
        if len(polys) != 2 + len(z["ceiling"]):
            fail(f"fastkml: zone {z['name']} has {len(polys)} polygons, expected {2 + len(z['ceiling'])}")
        for poly in polys:
            if str(poly.altitude_mode) != "AltitudeMode.absolute" or poly.extrude:
                fail(f"fastkml: zone {z['name']} has a polygon that is not absolute and unextruded")
        check_ring(worst, "KML/fastkml no-fly zone", polys[0].geometry.exterior.coords, z["ceiling"])
        check_ring(worst, "KML/fastkml no-fly zone", polys[1].geometry.exterior.coords, z["floor"])
    zone_ids = {id(p) for p in zone_placemarks}
    for p in placemarks:
        if p.name in track and id(p) not in zone_ids:
            t = p.kml_geometry
            whens = [w.when.dt for w in t.track_items] if hasattr(t, "track_items") else None
            if str(getattr(t, "altitude_mode", "")) != "AltitudeMode.absolute":
                fail(f"fastkml: {p.name}'s track has altitude mode {getattr(t, 'altitude_mode', None)}, not absolute")
            if whens is None or len(whens) != steps + 1:
                fail(f"fastkml: {p.name} has no gx:Track of {steps + 1} time-stamped points")
            dt = (whens[-1] - whens[0]).total_seconds()
            if abs(dt - steps * slot_s) > 1e-3:
                fail(f"fastkml: {p.name}'s track spans {dt} s, the mission {steps * slot_s} s")
            for step, item in enumerate(t.track_items):
                c = item.coord.coords[0]
                worst.check("KML/fastkml track", (c[1], c[0], c[2]), track[p.name][step])
            tracks += 1
    if tracks != len(uavs):
        fail(f"fastkml: {tracks} tracks, expected {len(uavs)}")

    for what in worst.deg:
        print(f"ok {what:22s} max |Δlat|,|Δlon| {worst.deg[what]:.2e} deg, max |Δalt| {worst.alt[what]:.2e} m")
    print(f"ok: {len(uavs)} UAVs, {len(nodes)} nodes, {len(zones)} no-fly zones, {len(area)} operating area, "
          f"{steps} steps; "
          "every reader accepted every file")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
