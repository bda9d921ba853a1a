"""The JSBSim vehicle's hold after a lost link (jsbsim_vehicle.py): run with the pinned
environment, `"$(bash tools/python/env.sh)" -m pytest -q tools/vehicles/test_jsbsim_vehicle.py`."""

import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import jsbsim_vehicle as jv  # noqa: E402

LAT, LON, ALT = 47.629, 8.652, 400.0
SPEED, BANK = 24.0, math.radians(20.0)


def local(a):
    """(north, east, altitude) of aircraft `a`, m, from the start point."""
    s = a.state()
    phi = math.radians(LAT)
    w = 1 - jv.E2_WGS84 * math.sin(phi) ** 2
    m = jv.A_WGS84 * (1 - jv.E2_WGS84) / w**1.5
    n = jv.A_WGS84 / math.sqrt(w)
    return math.radians(s["lat"] - LAT) * m, math.radians(s["lon"] - LON) * n * math.cos(phi), s["alt"]


def fly_then_hold(turn_sign):
    """An aircraft that follows a reference turning `turn_sign` (+1 right) for 4 s, then holds
    for 150 s; its positions every second of the hold."""
    a = jv.Aircraft("J3Cub", 120.0, LAT, LON, ALT, 0.0, SPEED)
    omega = turn_sign * 0.05  # rad/s, clockwise positive
    for k in range(1, 5):
        course = omega * k
        # Where the reference is after k s on its circle, roughly: the autopilot only needs its
        # velocity's turn here, so the position is taken from the aircraft itself.
        s = a.state()
        a.set_target(float(k), s["lat"], s["lon"], ALT, (SPEED * math.cos(course), SPEED * math.sin(course), 0.0))
        a.advance_to(float(k))
    a.start_hold(BANK)
    track = []
    for t in range(5, 155):
        a.advance_to(float(t))
        track.append(local(a))
    return a, track


def test_a_lost_link_loiters_a_circle_the_way_the_reference_turned():
    radius = SPEED**2 / (jv.G * math.tan(BANK))  # 158 m at 24 m/s, 20 degrees
    for sign in (+1, -1):
        a, track = fly_then_hold(sign)
        assert a.hold is not None
        # The hold's circle: its centre is the mean over whole turns (about 41 s each).
        period = 2 * math.pi * radius / SPEED
        whole = track[: int(3 * period)]
        cn = sum(p[0] for p in whole) / len(whole)
        ce = sum(p[1] for p in whole) / len(whole)
        r = [math.hypot(p[0] - cn, p[1] - ce) for p in whole]
        assert 0.8 * radius < min(r) and max(r) < 1.25 * radius, (sign, min(r), max(r), radius)
        # Turning the way the reference did: the angle about the centre advances clockwise (as
        # seen from above, north up) for +1, anticlockwise for -1.
        turned = 0.0
        for p, q in zip(whole, whole[1:]):
            b0 = math.atan2(p[1] - ce, p[0] - cn)
            b1 = math.atan2(q[1] - ce, q[0] - cn)
            turned += jv.wrap(b1 - b0)
        assert turned * sign > 4 * math.pi, (sign, turned)
        assert all(abs(p[2] - ALT) < 15.0 for p in track), max(abs(p[2] - ALT) for p in track)


def test_a_new_target_ends_the_hold():
    a, _ = fly_then_hold(+1)
    s = a.state()
    a.set_target(a.t, s["lat"], s["lon"], ALT, (SPEED, 0.0, 0.0))
    assert a.hold is None
