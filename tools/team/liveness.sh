#!/usr/bin/env bash
# Liveness with one announcement: `umbra team` on Cases 5 and 6 with every boundary state sent
# once (--repeats 1), no loss and no delay, over seeds FIRST..LAST (default 1..20); one line per
# run (fallbacks, deadline misses, incomplete snapshots, stale, late and lost datagrams,
# agreement), then the totals. Exit 1 if any state was lost (incomplete snapshot, stale, late
# or lost) or any run failed.
#
#   bash tools/team/liveness.sh [FIRST LAST] [OUT_DIR]
set -euo pipefail
first=${1:-1}
last=${2:-20}
out=${3:-out/liveness}
umbra=${UMBRA:-./target/release/umbra}
mkdir -p "$out"
for case in case5 case6; do
  for seed in $(seq "$first" "$last"); do
    dir="$out/$case-$seed"
    rm -rf "$dir"
    "$umbra" team "scenarios/paper/$case.toml" --seed "$seed" --time-scale 50 --repeats 1 \
      --ground-station none --out "$dir" >/dev/null 2>"$out/$case-$seed.log" || echo "$case seed $seed: umbra team failed" >&2
  done
done
python3 - "$out" "$first" "$last" <<'PY'
import json, sys
out, first, last = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
keys = ["fallbacks", "deadline_misses", "incomplete_snapshots"]
msgs = ["stale", "late", "lost"]
total = {k: 0 for k in keys + msgs}
runs = bad = 0
print("case seed " + " ".join(keys + msgs) + " agreement_ratio")
for case in ["case5", "case6"]:
    for seed in range(first, last + 1):
        try:
            t = json.load(open(f"{out}/{case}-{seed}/metrics.json"))["team"]
        except OSError:
            print(f"{case} {seed} no output")
            bad += 1
            continue
        row = [t[k] for k in keys] + [t["messages"][k] for k in msgs]
        for k, v in zip(keys + msgs, row):
            total[k] += v
        runs += 1
        bad += int(any(v for k, v in zip(keys + msgs, row) if k not in ("fallbacks", "deadline_misses")))
        print(case, seed, *row, t["agreement_ratio"])
print(json.dumps({"runs": runs, **total}))
sys.exit(1 if bad else 0)
PY
