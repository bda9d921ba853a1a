#!/usr/bin/env bash
# Umbra's Algorithm 1 tree growth beside OMPL's kinodynamic RRT (ompl::control::RRT) on the same
# problem, on this machine, in one run. See benches/peers/README.md.
#
#   bash benches/peers/run.sh [VERTICES] [UMBRA_REPS] [OMPL_REPS]     (defaults 5000 31 11)
#
# Installs libompl-dev (Debian bookworm: OMPL 1.5.2), g++ and pkg-config with apt-get when they
# are missing, which needs root (or sudo); otherwise install them first.
set -euo pipefail
cd "$(dirname "$0")/../.."

vertices=${1:-5000}
umbra_reps=${2:-31}
ompl_reps=${3:-11}

need=()
dpkg -s libompl-dev >/dev/null 2>&1 || need+=(libompl-dev)
command -v g++ >/dev/null 2>&1 || need+=(g++)
command -v pkg-config >/dev/null 2>&1 || need+=(pkg-config)
if [ ${#need[@]} -gt 0 ]; then
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null 2>&1 || { echo "run.sh: needs ${need[*]}; install them (as root: apt-get install -y ${need[*]})" >&2; exit 1; }
    sudo="sudo"
  fi
  echo "== installing ${need[*]}" >&2
  $sudo apt-get update -qq
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}" >/dev/null
fi

build=target/peers
mkdir -p "$build"
echo "== building the OMPL program (g++ -O2, OMPL $(pkg-config --modversion ompl))" >&2
# Debian's ompl.pc lists libraries that are not needed to link this program (and a broken -L),
# so only its compile flags are taken; libompl brings its own dependencies.
g++ -O2 -DNDEBUG $(pkg-config --cflags ompl) benches/peers/ompl_tree.cpp -o "$build/ompl_tree" -lompl
echo "== building umbra (cargo build --release)" >&2
cargo build --release --quiet -p umbra-cli

umbra_out=$(./target/release/umbra bench --tree "$vertices" --reps "$umbra_reps")
echo "$umbra_out" >&2
problem=$(sed -n 's/^problem //p' <<<"$umbra_out")
umbra_line=$(grep '^result ' <<<"$umbra_out")
ompl_k1=$("$build/ompl_tree" $problem vertices="$vertices" reps="$ompl_reps" control_samples=1 seed=1)
echo "$ompl_k1" >&2
ompl_k9=$("$build/ompl_tree" $problem vertices="$vertices" reps="$ompl_reps" control_samples=9 seed=1)
echo "$ompl_k9" >&2

field() { sed -n "s/.*\b$2=\([^ ]*\).*/\1/p" <<<"$1"; }
umbra_ms=$(field "$umbra_line" median_ms)
echo
echo "Tree growth to $vertices vertices (root included), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //'), $(nproc) logical cores"
echo
echo "| peer | vertices | median ms | vertices per second | ms / umbra's ms |"
echo "|---|---|---|---|---|"
for line in "$umbra_line" "$ompl_k1" "$ompl_k9"; do
  ms=$(field "$line" median_ms)
  printf '| %s | %s | %s | %s | %s |\n' "$(field "$line" peer)" "$(field "$line" vertices)" "$ms" \
    "$(field "$line" vertices_per_s)" "$(awk -v a="$ms" -v b="$umbra_ms" 'BEGIN { printf "%.1f", a / b }')"
done
