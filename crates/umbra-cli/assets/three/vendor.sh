#!/usr/bin/env bash
# Regenerates three.umbra.min.js from the npm registry (run by hand; the build never runs it).
# Usage: crates/umbra-cli/assets/three/vendor.sh [THREE_VERSION]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
version="${1:-0.187.0}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
npm init -y >/dev/null
npm install --no-audit --no-fund "three@$version" esbuild@0.28.2 >/dev/null
cp "$here/entry.js" .
npx esbuild entry.js --bundle --minify --format=iife --global-name=THREE --legal-comments=eof --target=es2020 \
  --outfile="$here/three.umbra.min.js"
cp node_modules/three/LICENSE "$here/LICENSE"
echo "three $version" > "$here/VERSION"
sha256sum "$here/three.umbra.min.js"
