#!/usr/bin/env python3
"""Checks Umbra's geodetic <-> local ENU conversions against PROJ.

    python check_frame.py CONVERSIONS.csv [TOLERANCE_M]

Each row of the CSV (header `kind,lat0,lon0,alt0,geoid,e,n,u,lat,lon,alt`) is one conversion
Umbra made in the ENU frame at the origin (lat0, lon0, alt0 above mean sea level, geoid
height `geoid`): `to_geodetic` maps (e, n, u) to (lat, lon, alt), `to_local` maps (lat, lon,
alt) to (e, n, u). PROJ (pyproj: EPSG:4979 <-> EPSG:4978) recomputes each through ECEF with
the standard ENU rotation; the error is the distance in metres between Umbra's result and
PROJ's (through ECEF for geodetic results). Prints the largest error per origin latitude and
exits 1 if any exceeds the tolerance (default 0.001 m).
"""

import csv
import math
import sys

from pyproj import Transformer

TO_ECEF = Transformer.from_crs("EPSG:4979", "EPSG:4978", always_xy=True)


def rotation(lat0, lon0):
    p, l = math.radians(lat0), math.radians(lon0)
    sp, cp, sl, cl = math.sin(p), math.cos(p), math.sin(l), math.cos(l)
    # rows: east, north, up, in ECEF components
    return ((-sl, cl, 0.0), (-sp * cl, -sp * sl, cp), (cp * cl, cp * sl, sp))


def main(path, tol):
    worst = {}
    rows = 0
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            rows += 1
            v = {k: float(r[k]) for k in r if k != "kind"}
            lat0, lon0, h0 = v["lat0"], v["lon0"], v["alt0"] + v["geoid"]
            o = TO_ECEF.transform(lon0, lat0, h0)
            rot = rotation(lat0, lon0)
            if r["kind"] == "to_geodetic":
                enu = (v["e"], v["n"], v["u"])
                want = tuple(o[k] + sum(rot[j][k] * enu[j] for j in range(3)) for k in range(3))
                got = TO_ECEF.transform(v["lon"], v["lat"], v["alt"] + v["geoid"])
                err = math.dist(got, want)
            elif r["kind"] == "to_local":
                p = TO_ECEF.transform(v["lon"], v["lat"], v["alt"] + v["geoid"])
                d = [p[k] - o[k] for k in range(3)]
                want = tuple(sum(rot[j][k] * d[k] for k in range(3)) for j in range(3))
                err = math.dist((v["e"], v["n"], v["u"]), want)
            else:
                sys.exit(f"unknown kind {r['kind']}")
            key = (r["kind"], lat0)
            worst[key] = max(worst.get(key, 0.0), err)
    for (kind, lat0), err in sorted(worst.items()):
        print(f"{kind:12s} origin latitude {lat0:7.2f}: max error {err * 1000:.6f} mm")
    bad = max(worst.values())
    print(f"{rows} conversions, largest error {bad * 1000:.6f} mm (tolerance {tol * 1000} mm)")
    if bad > tol:
        sys.exit(1)


if __name__ == "__main__":
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    main(sys.argv[1], float(sys.argv[2]) if len(sys.argv) == 3 else 0.001)
