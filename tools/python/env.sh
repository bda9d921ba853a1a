#!/usr/bin/env bash
# Makes (or reuses) the virtual environment of tools/python/requirements.txt and prints its
# python's path. The environment lives in target/python-venv and is rebuilt when the
# requirements change; concurrent callers wait for each other. Exit status 1 (and a reason on
# stderr) when Python 3 cannot make a virtual environment or pip cannot install.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
req="$root/tools/python/requirements.txt"
venv="${UMBRA_VENV:-$root/target/python-venv}"
mkdir -p "$(dirname "$venv")"
exec 9>"$venv.lock"
flock 9
stamp="$venv/.requirements.sha256"
want="$(sha256sum "$req" | cut -d' ' -f1)"
if [ ! -x "$venv/bin/python" ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  rm -rf "$venv"
  python3 -m venv "$venv" >&2
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --upgrade pip >&2
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$req" >&2
  echo "$want" > "$stamp"
fi
echo "$venv/bin/python"
