#!/usr/bin/env python3
"""An independent ground station for `umbra team` (pymavlink): listens on udpin:127.0.0.1:PORT,
records every HEARTBEAT and LOCAL_POSITION_NED/ATTITUDE by system id, and once the stream has
been quiet for --idle-s seconds checks it against the run's trajectory.csv.

With --key-file (the file given to `umbra team --key`: 64 hex digits or 32 bytes) it checks every
frame's MAVLink 2 signature with pymavlink's own signing code and rejects unsigned frames, frames
signed with another key and replays; it then also requires that every message it took had a
good signature. The checks against trajectory.csv:

- a HEARTBEAT from every UAV (system id = index + 1);
- every UAV's LOCAL_POSITION_NED at every step, tagged time_boot_ms = step·τ, equal to
  trajectory.csv's state converted to NED (north = y, east = x, down = −z) and rounded to
  float32, exactly; the yaw of ATTITUDE likewise (π/2 − θ wrapped into [0, 2π)).

Prints one JSON object; exit status 0 when every check passes.

    MAVLINK20=1 python tools/team/ground_station.py --port 14550 --run OUT --uavs 3 --slot-s 1 \
        [--key-file team.key]
"""
import argparse, csv, json, math, os, struct, sys, time

os.environ.setdefault("MAVLINK20", "1")
from pymavlink import mavutil  # noqa: E402


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--port", type=int, required=True)
    p.add_argument("--run", required=True, help="the run directory, read once the stream ends")
    p.add_argument("--uavs", type=int, required=True)
    p.add_argument("--slot-s", type=float, required=True)
    p.add_argument("--idle-s", type=float, default=3.0)
    p.add_argument("--timeout-s", type=float, default=120.0)
    p.add_argument("--key-file", help="check every frame's signature with this key")
    a = p.parse_args()
    conn = mavutil.mavlink_connection(f"udpin:127.0.0.1:{a.port}", dialect="common")
    if a.key_file:
        raw = open(a.key_file, "rb").read()
        key = raw if len(raw) == 32 else bytes.fromhex(raw.decode().strip())
        # No allow_unsigned_callback: pymavlink then rejects every unsigned frame.
        conn.setup_signing(key, sign_outgoing=True)
    print("listening", flush=True)
    heartbeats, positions, yaws = {}, {}, {}
    accepted, rejected = 0, {}
    started, last = time.time(), None
    while time.time() - started < a.timeout_s:
        m = conn.recv_match(blocking=True, timeout=0.2)
        if m is None:
            if last is not None and time.time() - last > a.idle_s:
                break
            continue
        last = time.time()
        sysid, t = m.get_srcSystem(), m.get_type()
        if t == "BAD_DATA":
            reason = str(getattr(m, "reason", "bad data"))
            rejected[reason] = rejected.get(reason, 0) + 1
            continue
        accepted += 1
        if t == "HEARTBEAT":
            heartbeats[sysid] = heartbeats.get(sysid, 0) + 1
        elif t == "LOCAL_POSITION_NED":
            positions[(sysid, m.time_boot_ms)] = (m.x, m.y, m.z)
        elif t == "ATTITUDE":
            yaws[(sysid, m.time_boot_ms)] = m.yaw
    names, worst, missing, compared = [], 0.0, [], 0
    with open(os.path.join(a.run, "trajectory.csv")) as f:
        for row in csv.DictReader(f):
            if row["uav"] not in names:
                names.append(row["uav"])
            sysid = names.index(row["uav"]) + 1
            ms = round(int(row["step"]) * a.slot_s * 1000)
            x, y, z, h = (float(row[k]) for k in ("x_m", "y_m", "z_m", "heading_rad"))
            want = (f32(y), f32(x), f32(-z))
            got = positions.get((sysid, ms))
            yaw = yaws.get((sysid, ms))
            if got is None or yaw is None:
                missing.append((row["uav"], int(row["step"])))
                continue
            compared += 1
            worst = max(worst, max(abs(g - w) for g, w in zip(got, want)))
            want_yaw = f32((math.pi / 2 - h) % (2 * math.pi))
            worst = max(worst, abs(yaw - want_yaw) if abs(yaw - want_yaw) < math.pi else 0.0)
    result = {
        "heartbeats": {str(k): v for k, v in sorted(heartbeats.items())},
        "every_uav_heartbeat": all(heartbeats.get(i + 1, 0) > 0 for i in range(a.uavs)),
        "positions_compared": compared,
        "missing": missing[:10],
        "missing_count": len(missing),
        "max_difference": worst,
        "accepted": accepted,
        "rejected": rejected,
    }
    if a.key_file:
        s = conn.mav.signing
        result["signing"] = {"good_signatures": s.goodsig_count, "bad_signatures": s.badsig_count,
                             "signed_frames": s.sig_count}
        result["every_accepted_frame_signed"] = accepted == s.goodsig_count
    print(json.dumps(result), flush=True)
    ok = result["every_uav_heartbeat"] and not missing and worst == 0.0 and compared > 0
    ok = ok and result.get("every_accepted_frame_signed", True)
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
