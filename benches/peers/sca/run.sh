#!/usr/bin/env bash
# The SCA peer (successive convex approximation with CVXPY and Clarabel) on the paper's cases,
# beside rrt, rrt-paper and complete-certified. See benches/peers/sca/README.md.
#
#   bash benches/peers/sca/run.sh            # Cases 1-6, K = 10, seeds 1-5 (with --seeds 3:
#                                            #   3-10 min per case on 2 loaded cores)
#   bash benches/peers/sca/run.sh --check    # the checks (test_model.py) alone (seconds)
#   bash benches/peers/sca/run.sh --quick    # checks, then Case 1, 2 intervals, seed 1 (seconds)
#   bash benches/peers/sca/run.sh --cases 5 --seeds 3 --out target/sca-case5    # any run.py options
#
# Makes (or reuses) target/sca-venv from benches/peers/sca/requirements.txt (pinned PyPI
# versions; rebuilt when that file changes). UMBRA names the umbra binary (default
# target/release/umbra, built with cargo when missing). Prints the table and writes it as CSV.
set -euo pipefail
cd "$(dirname "$0")/../../.."
here=benches/peers/sca

umbra=${UMBRA:-target/release/umbra}
if [ ! -x "$umbra" ]; then
  echo "== building umbra (cargo build --release -p umbra-cli)" >&2
  cargo build --release --quiet -p umbra-cli
fi
umbra="$(cd "$(dirname "$umbra")" && pwd)/$(basename "$umbra")"

venv=target/sca-venv
mkdir -p target
exec 9>"$venv.lock"
flock 9
want="$(sha256sum "$here/requirements.txt" | cut -d' ' -f1)"
if [ ! -x "$venv/bin/python" ] || [ "$(cat "$venv/.requirements.sha256" 2>/dev/null)" != "$want" ]; then
  echo "== making $venv from $here/requirements.txt" >&2
  rm -rf "$venv"
  python3 -m venv "$venv"
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$here/requirements.txt"
  echo "$want" > "$venv/.requirements.sha256"
fi
exec 9>&-
python="$(pwd)/$venv/bin/python"

if [ "${1:-}" = "--check" ]; then
  echo "== checks (test_model.py)" >&2
  cd "$here"
  exec env UMBRA="$umbra" "$python" -m unittest -q test_model
fi
if [ "${1:-}" = "--quick" ]; then
  shift
  echo "== checks (test_model.py)" >&2
  (cd "$here" && UMBRA="$umbra" "$python" -m unittest -q test_model)
  exec "$python" "$here/run.py" --umbra "$umbra" --cases 1 --intervals 2 --seeds 1 --out target/sca-peer-quick "$@"
fi
exec "$python" "$here/run.py" --umbra "$umbra" "$@"
