#!/usr/bin/env bash
# Flies a scenario with `umbra run --execution mavlink` on JSBSim aircraft: starts
# tools/vehicles/jsbsim_vehicle.py (one J3Cub per UAV, on a free loopback port), runs umbra
# against it in lockstep, and stops the simulator again (docs/field.md).
#
#   bash tools/vehicles/fly_jsbsim.sh SCENARIO [umbra run options, e.g. --out DIR --margin-db 1]
#
# The Python comes from tools/python/env.sh; the binary is target/release/umbra (or $UMBRA).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
[ $# -ge 1 ] || { sed -n 2,8p "$0" >&2; exit 2; }
scenario="$1"
shift
python="$(bash "$root/tools/python/env.sh")"
umbra="${UMBRA:-$root/target/release/umbra}"
read -r uavs geoid < <("$python" -c 'import sys, tomllib
s = tomllib.load(open(sys.argv[1], "rb"))
print(len(s["uav"]), s.get("origin", {}).get("geoid_height_m", 0.0))' "$scenario")
log="$(mktemp)"
"$python" "$root/tools/vehicles/jsbsim_vehicle.py" --uavs "$uavs" --geoid-height-m "$geoid" --idle-timeout-s 60 >"$log" 2>&1 &
sim=$!
trap 'kill "$sim" 2>/dev/null || true; wait "$sim" 2>/dev/null || true; rm -f "$log"' EXIT
port=""
for _ in $(seq 300); do
  port="$(sed -n 's/^listening on udpin:127\.0\.0\.1:\([0-9][0-9]*\)$/\1/p' "$log")"
  [ -n "$port" ] && break
  kill -0 "$sim" 2>/dev/null || { cat "$log" >&2; exit 1; }
  sleep 0.1
done
[ -n "$port" ] || { echo "the JSBSim vehicle did not start within 30 s" >&2; cat "$log" >&2; exit 1; }
"$umbra" run "$scenario" --execution mavlink --mavlink "udpout:127.0.0.1:$port" "$@"
