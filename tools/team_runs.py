#!/usr/bin/env python3
"""Runs `umbra team` over cases, seeds and fault settings and tabulates what docs/team.md
reports: (10)/(11) violations at slots and between slots, obstacle violations at slots and
segments entering one (exact), intervals breaking (12), fallbacks
(checked against team.csv), agreement, deadline misses, E and D.

    python3 tools/team_runs.py --cases 5,6 --seeds 1-20 --loss 0.3 --delay-ms 5 --jitter-ms 5 \
        --time-scale 50 --repeats 1 [--acceptance plain] [--umbra target/release/umbra]

Standard library only; every run's directory is kept under --out (default a temporary one).
"""
import argparse, csv, json, os, statistics, subprocess, sys, tempfile

def seeds(spec):
    out = []
    for part in spec.split(","):
        a, _, b = part.partition("-")
        out += list(range(int(a), int(b or a) + 1))
    return out

def main():
    p = argparse.ArgumentParser()
    p.add_argument("--cases", default="5,6")
    p.add_argument("--seeds", default="1-20")
    p.add_argument("--loss", default="0.3")
    p.add_argument("--delay-ms", default="0")
    p.add_argument("--jitter-ms", default="0")
    p.add_argument("--time-scale", default="50")
    p.add_argument("--repeats", default=None)
    p.add_argument("--acceptance", default="robust")
    p.add_argument("--umbra", default="target/release/umbra")
    p.add_argument("--out", default=None)
    p.add_argument("--scenario", default=None, help="a scenario file instead of --cases")
    p.add_argument("--extra", default="", help="more umbra team arguments, space-separated")
    a = p.parse_args()
    out = a.out or tempfile.mkdtemp(prefix="team-runs-")
    scenarios = [a.scenario] if a.scenario else [f"scenarios/paper/case{c}.toml" for c in a.cases.split(",")]
    print(f"| scenario | loss | runs | (10) slot/between | (11) slot/between | obstacle slot/segments | intervals breaking (12) | fallbacks (team.csv) | agreement | deadline misses | E | D |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for sc in scenarios:
        for loss in a.loss.split(","):
            rows = []
            for s in seeds(a.seeds):
                d = os.path.join(out, f"{os.path.basename(sc)}-{loss}-{s}")
                cmd = [a.umbra, "team", sc, "--seed", str(s), "--time-scale", a.time_scale, "--loss", loss,
                       "--delay-ms", a.delay_ms, "--jitter-ms", a.jitter_ms, "--acceptance", a.acceptance,
                       "--ground-station", "none", "--out", d] + (["--repeats", a.repeats] if a.repeats else []) + a.extra.split()
                r = subprocess.run(cmd, capture_output=True, text=True)
                if r.returncode != 0:
                    print(f"FAILED {' '.join(cmd)}\n{r.stderr}", file=sys.stderr)
                    sys.exit(1)
                m = json.load(open(os.path.join(d, "metrics.json")))
                with open(os.path.join(d, "team.csv")) as f:
                    team = list(csv.DictReader(f))
                not_adopted = sum(1 for t in team if t["adopted"] == "false")
                assert not_adopted == m["team"]["fallbacks"] + len([t for t in team if t["reason"] == "dead"]), d
                with open(os.path.join(d, "intervals.csv")) as f:
                    iv = list(csv.DictReader(f))
                named = sum(c["cause"].count("fallback:") + c["cause"].count("dead:") for c in iv)
                assert named == not_adopted, (d, named, not_adopted)
                rows.append((m, not_adopted))
            v = lambda key, sub: sum(m[sub][key] if sub != "top" else m["violations"][key] for m, _ in rows)
            e10 = (sum(m["violations"]["eavesdropping"] for m, _ in rows), sum(m["continuous"]["violations"]["eavesdropping"] for m, _ in rows))
            e11 = (sum(m["violations"]["safety"] for m, _ in rows), sum(m["continuous"]["violations"]["safety"] for m, _ in rows))
            e12 = sum(m["infeasible_intervals"] - 0 for m, _ in rows if False) + sum(m["violations"]["mean_distance"] for m, _ in rows)
            obst = (sum(m["violations"].get("obstacle", 0) for m, _ in rows),
                    sum(m["continuous"].get("obstacle_segments") or 0 for m, _ in rows))
            fb = sum(n for _, n in rows)
            agr = statistics.mean(m["team"]["agreement_ratio"] for m, _ in rows)
            miss = sum(m["team"]["deadline_misses"] for m, _ in rows)
            E = statistics.mean(m["eavesdropping_ratio"] for m, _ in rows)
            D = statistics.mean(m["mean_disguise"] for m, _ in rows)
            print(f"| {os.path.basename(sc)} | {loss} | {len(rows)} | {e10[0]} / {e10[1]} | {e11[0]} / {e11[1]} | {obst[0]} / {obst[1]} | {e12} | {fb} | {agr:.3f} | {miss} | {E:.4f} | {D:.4f} |", flush=True)
    print(f"(runs in {out})", file=sys.stderr)

if __name__ == "__main__":
    main()
