#!/usr/bin/env python3
"""JSBSim aircraft behind Umbra's MAVLink vehicle interface (docs/field.md).

    python jsbsim_vehicle.py [--port 0] [--uavs N] [--rate-hz 120] [--model J3Cub]
                             [--realtime --time-scale X [--report-ms 50]]

Flies one JSBSim aircraft (J3Cub by default) per MAVLink system id 1..N, and speaks the
interface of `umbra run --execution mavlink` in lockstep:

- it listens on udpin:HOST:PORT (port 0: any free port) and prints
  `listening on udpin:HOST:PORT` on stdout; Umbra connects with --mavlink udpout:HOST:PORT;
- it answers a ground station's HEARTBEAT with one HEARTBEAT per aircraft (fixed wing);
- a SET_POSITION_TARGET_GLOBAL_INT to system i means: the position (lat, lon, altitude above
  mean sea level) is where the aircraft should be at time_boot_ms, the velocity (NED) is the
  path's velocity there. The first target to a system starts its aircraft there, trimmed at
  that speed and course. Later targets are flown with the autopilot below, at --rate-hz,
  until the simulation time reaches time_boot_ms; then it sends GLOBAL_POSITION_INT and
  ATTITUDE stamped with that time.

The autopilot is a bank-to-turn one (docs/field.md has its gains and the measured limits).
The target is extrapolated along its velocity to the current time; its turn rate, low-passed,
defines the circle it is on, and the errors are taken against that circle (path_errors):
along-track sets the airspeed command (throttle PI), cross-track the course (towards a point
ahead on the path), and the course error plus the turn rate a coordinated bank
phi = atan(V*omega/g) within +-phi_max; altitude error plus the target's climb rate give a
climb command (pitch PI), lowered when slow and raised when fast (speed first).

`--realtime --time-scale X` paces the simulation by the wall clock instead (X simulated
seconds per wall second from the first target), as an autopilot runs: every aircraft reports
GLOBAL_POSITION_INT and ATTITUDE every --report-ms of simulated time, stamped with that time,
and each target steers from when it arrives (`umbra team --vehicles jsbsim` starts one such
vehicle per agent, docs/team.md).

With `--realtime`, an aircraft whose newest target is older than --lost-link-s of simulated
time (default 3; 0: never) holds, as an autopilot does when it loses its offboard link: it
loiters at its current altitude and the last target's speed, banked --hold-bank-deg (default
20, the planning bank of scenarios/jsbsim/) the way the reference last turned (left when it
went straight), which flies a circle of radius V²/(g·tan φ) through where the link was lost.
The next target ends the hold.

`--measure` flies the airframe alone (no MAVLink) and prints the limits the planner's U and
W are derived from. It exits after --idle-timeout-s seconds without a message.
"""

import argparse
import math
import os
import sys
import time

os.environ.setdefault("MAVLINK20", "1")  # before pymavlink: Umbra speaks MAVLink 2

import jsbsim  # noqa: E402
from pymavlink import mavutil  # noqa: E402

DEBUG = os.environ.get("JSBSIM_VEHICLE_DEBUG") == "1"
G = 9.80665
FT = 0.3048
A_WGS84 = 6378137.0
E2_WGS84 = 1 / 298.257223563 * (2 - 1 / 298.257223563)


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def clamp(x, lo, hi):
    return lo if x < lo else hi if x > hi else x


class Gains:
    """The autopilot's gains and limits (docs/field.md)."""

    along_per_s = 0.2  # along-track error -> airspeed correction, 1/s
    lookahead_s = 3.0  # cross-track guidance: aim one lookahead (V times this) ahead on the path, s
    course_per_s = 0.5  # course error -> turn rate, 1/s
    bank_max_rad = math.radians(35.0)  # the autopilot's bank limit (level turns hold up to about 37°)
    bank_min_rad = math.radians(10.0)  # the bank limit at the stall speed
    stall_mps = 17.0  # the J3Cub's stall speed, wings level (about 38 mph)
    stall_margin_mps = 4.0  # the bank limit rises from bank_min to bank_max over this much speed above the stall
    stall_dive_per_s = 1.0  # below stall + margin, descend at least this (m/s) per (m/s) of shortfall
    roll_per_s = 3.0  # bank error -> roll-rate command, 1/s
    roll_rate_max = 0.8  # roll-rate command limit, rad/s (full aileron rolls the J3Cub at about 0.87 rad/s)
    aileron_per_roll_rate = 1.15  # roll-rate command -> aileron feed-forward (norm per rad/s)
    roll_rate_p = 0.3  # roll-rate error -> aileron (norm per rad/s)
    yaw_damper = 0.6  # sideslip -> rudder (norm/rad)
    alt_per_s = 0.3  # altitude error -> climb command, 1/s
    climb_max_mps = 2.0  # climb command limit, m/s (the J3Cub sustains 2.0 m/s at 25 m/s, full throttle)
    fast_to_climb = 0.5  # airspeed above the command (beyond 1 m/s) -> more climb, (m/s) per (m/s)
    speed_to_climb = 2.0  # airspeed below the path's -> less climb, (m/s) per (m/s): speed first
    pitch_p = 2.0  # pitch error -> elevator (norm/rad)
    pitch_d = 0.6  # pitch rate -> elevator (norm per rad/s)
    climb_p = 0.1  # climb-rate error -> pitch (rad per m/s)
    climb_i = 0.05  # integral of climb-rate error -> pitch (rad per m)
    speed_p = 0.12  # airspeed error -> throttle (norm per m/s)
    speed_i = 0.03  # integral of airspeed error -> throttle (norm per m)
    arc_guidance = 1.0  # 1: errors against the target's circle (path_errors), 0: against its tangent
    turn_ff_tau_s = 2.0  # the target's turn rate is low-passed with this time constant, s (0: none)
    speed_min_mps = 19.0
    speed_max_mps = 32.0


for _kv in filter(None, os.environ.get("JSBSIM_VEHICLE_GAINS", "").split(",")):
    _k, _v = _kv.split("=")
    setattr(Gains, _k, float(_v))


def path_errors(dn, de, vn, ve, turn_rps):
    """(along-track, cross-track, path course) of an aircraft whose target is (dn, de) ahead of
    it (north, east, m) and moves at (vn, ve) m/s, turning at `turn_rps` (clockwise positive).

    The target's path is taken as the circle it is turning on, so that an aircraft behind it
    in a turn follows the arc instead of cutting towards the target (a straight line when the
    turn is slower than 0.02 rad/s): along-track is the arc length from the aircraft to the
    target, cross-track the radial offset (positive: the path is to the right), and the course
    is the circle's tangent abeam the aircraft."""
    speed = math.hypot(vn, ve)
    course_t = math.atan2(ve, vn)
    if abs(turn_rps) < 0.02 or speed < 1.0:
        tn, te = math.cos(course_t), math.sin(course_t)
        return dn * tn + de * te, -dn * te + de * tn, course_t
    radius = speed / turn_rps  # signed: the centre is this far along the target's right normal
    cn, ce = dn - radius * math.sin(course_t), de + radius * math.cos(course_t)  # centre, from the aircraft
    an, ae = -cn, -ce  # the aircraft, from the centre
    bn, be = an + dn, ae + de  # the target, from the centre
    sweep = wrap(math.atan2(be, bn) - math.atan2(ae, an))
    along = radius * sweep
    cross = math.copysign(1.0, turn_rps) * (math.hypot(an, ae) - abs(radius))
    return along, cross, math.atan2(ae, an) + math.copysign(math.pi / 2, turn_rps)


class Aircraft:
    """One JSBSim aircraft with its autopilot."""

    def __init__(self, model, rate_hz, lat, lon, alt_m, course_rad, speed_mps, geoid_m=0.0):
        self.fdm = fdm = jsbsim.FGFDMExec(None)
        fdm.set_debug_level(0)
        if not fdm.load_model(model):
            raise SystemExit(f"jsbsim cannot load model {model}")
        self.rate_hz = rate_hz
        fdm.set_dt(1.0 / rate_hz)
        self.geoid_m = geoid_m
        fdm["ic/h-sl-ft"] = (alt_m + geoid_m) / FT
        fdm["ic/vt-fps"] = speed_mps / FT
        fdm["ic/psi-true-deg"] = math.degrees(course_rad)
        fdm["ic/lat-geod-deg"] = lat
        fdm["ic/long-gc-deg"] = lon
        fdm.run_ic()
        fdm["propulsion/set-running"] = -1
        fdm["simulation/do_simple_trim"] = 1
        self.throttle_trim = fdm["fcs/throttle-cmd-norm"]
        self.theta_trim = fdm["attitude/theta-rad"]
        self.steps = 0
        self.t0 = 0.0
        self.speed_int = 0.0
        self.climb_int = 0.0
        self.target = None
        self.turn_ff = 0.0
        self.turn_ff_filtered = 0.0
        self.hold = None  # (bank, altitude, speed) while holding after a lost link
        self.set_target(0.0, lat, lon, alt_m, (speed_mps * math.cos(course_rad), speed_mps * math.sin(course_rad), 0.0))

    @property
    def t(self):
        return self.t0 + self.steps / self.rate_hz

    def set_target(self, t, lat, lon, alt, v_ned):
        self.hold = None
        if self.target is not None and t > self.target[0] + 1e-9:
            c0 = math.atan2(self.target[4][1], self.target[4][0])
            c1 = math.atan2(v_ned[1], v_ned[0])
            moving = math.hypot(v_ned[0], v_ned[1]) > 1.0 and math.hypot(self.target[4][0], self.target[4][1]) > 1.0
            self.turn_ff = wrap(c1 - c0) / (t - self.target[0]) if moving else 0.0
        self.target = (t, lat, lon, alt, v_ned)

    def state(self):
        f = self.fdm
        return {
            "lat": f["position/lat-geod-deg"],
            "lon": f["position/long-gc-deg"],
            "alt": f["position/h-sl-meters"] - self.geoid_m,
            "vn": f["velocities/v-north-fps"] * FT,
            "ve": f["velocities/v-east-fps"] * FT,
            "vd": f["velocities/v-down-fps"] * FT,
            "phi": f["attitude/phi-rad"],
            "theta": f["attitude/theta-rad"],
            "psi": f["attitude/psi-rad"],
            "p": f["velocities/p-rad_sec"],
            "q": f["velocities/q-rad_sec"],
            "r": f["velocities/r-rad_sec"],
            "vt": f["velocities/vt-fps"] * FT,
            "beta": f["aero/beta-rad"],
        }

    def reference_error(self):
        """(north, east, up) from the aircraft to the target extrapolated to now, m."""
        s = self.state()
        t_sp, lat, lon, alt, (vn, ve, vd) = self.target
        dt = self.t - t_sp
        phi = math.radians(s["lat"])
        w = 1 - E2_WGS84 * math.sin(phi) ** 2
        m = A_WGS84 * (1 - E2_WGS84) / w**1.5 + s["alt"]
        n = A_WGS84 / math.sqrt(w) + s["alt"]
        dn = math.radians(lat - s["lat"]) * m + vn * dt
        de = math.radians(lon - s["lon"]) * n * math.cos(phi) + ve * dt
        du = alt - s["alt"] - vd * dt
        return dn, de, du, s

    def start_hold(self, bank_rad):
        """Loiter from here at the current altitude and the last target's speed, banked
        `bank_rad` the way the reference last turned (left when it went straight)."""
        _, _, _, _, (vn, ve, _) = self.target
        left = self.turn_ff_filtered <= 0.0  # a negative turn rate turns left (anticlockwise seen from above)
        self.hold = (-bank_rad if left else bank_rad, self.state()["alt"], max(math.hypot(vn, ve), Gains.speed_min_mps))

    def step(self):
        g = Gains
        dt = 1.0 / self.rate_hz
        if self.hold is not None:
            bank_c, alt, speed_c = self.hold
            s = self.state()
            climb_c = clamp(g.alt_per_s * (alt - s["alt"]), -g.climb_max_mps, g.climb_max_mps)
            self.fly(bank_c, climb_c, speed_c, s)
            return
        dn, de, du, s = self.reference_error()
        _, _, _, _, (vn_sp, ve_sp, vd_sp) = self.target
        # Horizontal guidance along the target's path: the along-track error sets the airspeed,
        # the cross-track error the course (towards a point one lookahead ahead on the path).
        if g.turn_ff_tau_s > 0.0:
            self.turn_ff_filtered += (self.turn_ff - self.turn_ff_filtered) * min(1.0, dt / g.turn_ff_tau_s)
        else:
            self.turn_ff_filtered = self.turn_ff
        along, cross, course_p = path_errors(dn, de, vn_sp, ve_sp, self.turn_ff_filtered if g.arc_guidance else 0.0)
        v = max(s["vt"], 1.0)
        course_c = course_p + math.atan2(cross, g.lookahead_s * max(v, 10.0))
        course = math.atan2(s["ve"], s["vn"])
        omega = clamp(self.turn_ff_filtered, -0.5, 0.5) + g.course_per_s * wrap(course_c - course)
        # Stall protection: near the stall, less bank (its stall speed rises as 1/sqrt(cos(bank))).
        bank_max = g.bank_min_rad + (g.bank_max_rad - g.bank_min_rad) * clamp(
            (v - g.stall_mps) / g.stall_margin_mps, 0.0, 1.0
        )
        bank_c = clamp(math.atan(v * omega / G), -bank_max, bank_max)
        speed_c = clamp(math.hypot(vn_sp, ve_sp) + g.along_per_s * along, g.speed_min_mps, g.speed_max_mps)
        # Vertical: climb command from the altitude error and the target's climb rate.
        climb_c = clamp(-vd_sp + g.alt_per_s * du, -g.climb_max_mps, g.climb_max_mps)
        # Energy first: below the path's speed, trade climb for airspeed.
        climb_c -= g.speed_to_climb * max(0.0, math.hypot(vn_sp, ve_sp) - s["vt"])
        # Above the commanded speed with the throttle closed, only climbing slows the aircraft.
        climb_c += g.fast_to_climb * max(0.0, s["vt"] - speed_c - 1.0)
        climb_c = min(climb_c, g.climb_max_mps)
        climb_c = min(climb_c, -g.stall_dive_per_s * (g.stall_mps + g.stall_margin_mps - s["vt"]))
        if DEBUG and self.steps % int(self.rate_hz) == 0:
            print(
                f"t {self.t:6.1f} err h {math.hypot(dn, de):6.1f} u {du:+6.1f} bank_c {math.degrees(bank_c):+5.1f} "
                f"bank {math.degrees(s['phi']):+5.1f} ff {self.turn_ff:+.3f} V_c {speed_c:5.1f} V {s['vt']:5.1f} climb_c {climb_c:+.2f}",
                file=sys.stderr,
            )
        self.fly(bank_c, climb_c, speed_c, s)

    def fly(self, bank_c, climb_c, speed_c, s):
        """The inner loops: bank, climb rate and airspeed commands to the control surfaces and
        throttle, for one step."""
        g = Gains
        dt = 1.0 / self.rate_hz
        v = max(s["vt"], 1.0)
        climb = -s["vd"]
        self.climb_int = clamp(self.climb_int + (climb_c - climb) * dt, -6.0, 6.0)
        turn_pitch = 0.08 * (1.0 / max(math.cos(s["phi"]), 0.5) - 1.0)
        theta_c = (
            self.theta_trim
            + math.asin(clamp(climb_c / v, -0.3, 0.3))
            + g.climb_p * (climb_c - climb)
            + g.climb_i * self.climb_int
            + turn_pitch
        )
        f = self.fdm
        p_c = clamp(g.roll_per_s * (bank_c - s["phi"]), -g.roll_rate_max, g.roll_rate_max)
        f["fcs/aileron-cmd-norm"] = clamp(g.aileron_per_roll_rate * p_c + g.roll_rate_p * (p_c - s["p"]), -1, 1)
        f["fcs/elevator-cmd-norm"] = clamp(-g.pitch_p * (theta_c - s["theta"]) + g.pitch_d * s["q"], -1, 1)
        f["fcs/rudder-cmd-norm"] = clamp(g.yaw_damper * s["beta"], -1, 1)
        self.speed_int = clamp(self.speed_int + (speed_c - s["vt"]) * dt, -20.0, 20.0)
        f["fcs/throttle-cmd-norm"] = clamp(
            self.throttle_trim + g.speed_p * (speed_c - s["vt"]) + g.speed_i * self.speed_int, 0.0, 1.0
        )
        f.run()
        self.steps += 1

    def advance_to(self, t):
        want = math.ceil((t - self.t0) * self.rate_hz - 1e-6)
        while self.steps < want:
            self.step()

    def report(self, mav, sysid, log=None):
        s = self.state()
        ms = int(round(self.t * 1000))
        if log is not None:
            log.write(
                f"{ms},{sysid},{int(round(s['lat'] * 1e7))},{int(round(s['lon'] * 1e7))},{int(round(s['alt'] * 1000))}\n"
            )
        mav.srcSystem, mav.srcComponent = sysid, 1
        hdg = int(round(math.degrees(s["psi"]) % 360 * 100)) % 36000
        mav.global_position_int_send(
            ms,
            int(round(s["lat"] * 1e7)),
            int(round(s["lon"] * 1e7)),
            int(round(s["alt"] * 1000)),
            int(round(s["alt"] * 1000)),
            int(round(s["vn"] * 100)),
            int(round(s["ve"] * 100)),
            int(round(s["vd"] * 100)),
            hdg,
        )
        mav.attitude_send(ms, s["phi"], s["theta"], s["psi"], s["p"], s["q"], s["r"])


def heartbeat(mav, sysid):
    mav.srcSystem, mav.srcComponent = sysid, 1
    mav.heartbeat_send(
        mavutil.mavlink.MAV_TYPE_FIXED_WING,
        mavutil.mavlink.MAV_AUTOPILOT_GENERIC,
        mavutil.mavlink.MAV_MODE_FLAG_SAFETY_ARMED | mavutil.mavlink.MAV_MODE_FLAG_GUIDED_ENABLED,
        0,
        mavutil.mavlink.MAV_STATE_ACTIVE,
    )


def aircraft_at(args, msg, t):
    """A new aircraft where a system's first target (a SET_POSITION_TARGET_GLOBAL_INT stamped
    `t` s) puts it, trimmed at the target's speed and course."""
    a = Aircraft(args.model, args.rate_hz, msg.lat_int * 1e-7, msg.lon_int * 1e-7, float(msg.alt),
                 math.atan2(msg.vy, msg.vx), math.hypot(msg.vx, msg.vy), args.geoid_height_m)
    a.t0 = t
    return a


def serve(args):
    conn = mavutil.mavlink_connection(f"udpin:{args.host}:{args.port}", dialect="common", source_system=1)
    port = conn.port.getsockname()[1]
    print(f"listening on udpin:{args.host}:{port}", flush=True)
    aircraft = {}
    log = open(args.log, "w", buffering=1) if args.log else None  # line-buffered: complete when killed
    if log is not None:
        log.write("time_boot_ms,system,lat_e7,lon_e7,alt_mm\n")
    last = time.monotonic()
    served = 0
    while True:
        msg = conn.recv_match(blocking=True, timeout=0.5)
        now = time.monotonic()
        if msg is None:
            if now - last > args.idle_timeout_s:
                print(f"idle for {args.idle_timeout_s} s: {served} targets flown; exiting", flush=True)
                if log is not None:
                    log.close()
                return
            continue
        last = now
        kind = msg.get_type()
        if kind == "HEARTBEAT" and msg.type == mavutil.mavlink.MAV_TYPE_GCS:
            for sysid in range(1, args.uavs + 1):
                heartbeat(conn.mav, sysid)
        elif kind == "SET_POSITION_TARGET_GLOBAL_INT":
            sysid = msg.target_system
            if not 1 <= sysid <= args.uavs:
                continue
            t = msg.time_boot_ms / 1000.0
            lat, lon, alt = msg.lat_int * 1e-7, msg.lon_int * 1e-7, float(msg.alt)
            v_ned = (msg.vx, msg.vy, msg.vz)
            a = aircraft.get(sysid)
            if a is None:
                a = aircraft[sysid] = aircraft_at(args, msg, t)
            else:
                a.set_target(t, lat, lon, alt, v_ned)
                a.advance_to(t)
            a.report(conn.mav, sysid, log)
            served += 1


def serve_realtime(args):
    """The interface paced by the wall clock, as an autopilot is: after the first target, the
    simulation runs at --time-scale times real time whatever arrives, and every aircraft
    reports its state (GLOBAL_POSITION_INT and ATTITUDE) every --report-ms of simulated time,
    stamped with that time. Targets steer the aircraft from when they arrive."""
    conn = mavutil.mavlink_connection(f"udpin:{args.host}:{args.port}", dialect="common", source_system=1)
    port = conn.port.getsockname()[1]
    print(f"listening on udpin:{args.host}:{port} (real time x {args.time_scale:g})", flush=True)
    aircraft = {}
    log = open(args.log, "w", buffering=1) if args.log else None
    if log is not None:
        log.write("time_boot_ms,system,lat_e7,lon_e7,alt_mm\n")
    period = args.report_ms / 1000.0
    clock = None  # (wall time, mission time) at the first target
    next_report = None
    last = time.monotonic()
    while True:
        msg = conn.recv_match(blocking=True, timeout=0.001)
        now = time.monotonic()
        if msg is not None:
            last = now
            kind = msg.get_type()
            if kind == "HEARTBEAT" and msg.type == mavutil.mavlink.MAV_TYPE_GCS:
                for sysid in range(1, args.uavs + 1):
                    heartbeat(conn.mav, sysid)
            elif kind == "SET_POSITION_TARGET_GLOBAL_INT" and 1 <= msg.target_system <= args.uavs:
                sysid = msg.target_system
                t = msg.time_boot_ms / 1000.0
                lat, lon, alt = msg.lat_int * 1e-7, msg.lon_int * 1e-7, float(msg.alt)
                a = aircraft.get(sysid)
                if a is None:
                    a = aircraft[sysid] = aircraft_at(args, msg, t)
                    if clock is None:
                        clock = (now, t)
                        next_report = t
                else:
                    a.set_target(t, lat, lon, alt, (msg.vx, msg.vy, msg.vz))
        elif now - last > args.idle_timeout_s:
            print(f"idle for {args.idle_timeout_s} s; exiting", flush=True)
            if log is not None:
                log.close()
            return
        if clock is None:
            continue
        mission_now = clock[1] + (now - clock[0]) * args.time_scale
        while next_report <= mission_now + 1e-9:
            for sysid, a in sorted(aircraft.items()):
                if a.hold is None and args.lost_link_s > 0 and next_report - a.target[0] > args.lost_link_s:
                    a.start_hold(math.radians(args.hold_bank_deg))
                    print(f"system {sysid}: no target for {args.lost_link_s:g} s; holding", flush=True)
                a.advance_to(next_report)
                a.report(conn.mav, sysid, log)
            next_report = round(next_report + period, 6)


def measure(args):
    """The airframe's limits at 25 m/s: steady level turns at several banks (the inner loops of
    the autopilot, commanding bank, level flight and 25 m/s), and the climb at full throttle."""
    v0, rate = 25.0, args.rate_hz
    print(f"{args.model} at {rate:g} Hz, trimmed at {v0} m/s, 800 m; each turn held 60 s, measured over the last 30 s")
    for bank_deg in (20, 30, 35, 40, 44, 46, 50):
        a = Aircraft(args.model, rate, 47.6, 8.6, 800.0, 0.0, v0)
        course, alt, elev = [], [], []
        for k in range(int(60 * rate)):
            s = a.state()
            a.fly(math.radians(bank_deg), 0.0, v0, s)
            if k >= int(30 * rate):
                course.append(math.atan2(s["ve"], s["vn"]))
                alt.append(s["alt"])
                elev.append(a.fdm["fcs/elevator-cmd-norm"])
        turned = sum(wrap(b - c) for c, b in zip(course, course[1:]))
        s = a.state()
        print(
            f"bank {bank_deg:2d} deg: held {math.degrees(s['phi']):5.1f} deg at {s['vt']:5.2f} m/s, "
            f"altitude change {alt[-1] - alt[0]:+7.1f} m, elevator up to {min(elev):+.2f}, "
            f"turn rate {turned / 30:.3f} rad/s (g tan(phi)/V = {G * math.tan(math.radians(bank_deg)) / v0:.3f})"
        )
    for climb_c in (1.0, 1.5, 2.0, 2.5, 3.0):
        a = Aircraft(args.model, rate, 47.6, 8.6, 800.0, 0.0, v0)
        thr = []
        for k in range(int(40 * rate)):
            s = a.state()
            a.fly(0.0, climb_c, v0, s)
            if k == int(20 * rate):
                h0 = s["alt"]
            if k >= int(20 * rate):
                thr.append(a.fdm["fcs/throttle-cmd-norm"])
        s = a.state()
        print(
            f"climb command {climb_c:.1f} m/s: climbed {(s['alt'] - h0) / 20:.2f} m/s at {s['vt']:5.2f} m/s, "
            f"throttle up to {max(thr):.2f} (mean over the last 20 of 40 s)"
        )


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--host", default="127.0.0.1")
    p.add_argument("--port", type=int, default=0)
    p.add_argument("--uavs", type=int, default=3, help="aircraft: MAVLink system ids 1..N")
    p.add_argument("--model", default="J3Cub")
    p.add_argument("--rate-hz", type=float, default=120.0)
    p.add_argument("--geoid-height-m", type=float, default=0.0, help="JSBSim's height = altitude + this")
    p.add_argument("--idle-timeout-s", type=float, default=30.0, help="exit after this long without a message")
    p.add_argument("--log", help="write every reported position (as sent: 1e-7 deg, mm) to this CSV file")
    p.add_argument("--measure", action="store_true", help="print the airframe's turn and climb limits and exit")
    p.add_argument("--realtime", action="store_true",
                   help="pace the simulation by the wall clock (times --time-scale) instead of lockstep")
    p.add_argument("--time-scale", type=float, default=1.0, help="with --realtime: simulated seconds per wall second")
    p.add_argument("--report-ms", type=float, default=50.0, help="with --realtime: report every this much simulated time")
    p.add_argument("--lost-link-s", type=float, default=3.0,
                   help="with --realtime: hold (loiter) after this long without a target, simulated s (0: never)")
    p.add_argument("--hold-bank-deg", type=float, default=20.0, help="the bank of the hold's loiter, degrees")
    args = p.parse_args()
    if args.measure:
        measure(args)
    elif args.realtime:
        serve_realtime(args)
    else:
        serve(args)


if __name__ == "__main__":
    sys.exit(main())
