#!/bin/sh
# Regenerates data_samples/sim_clip from its scenario: simulates the bed (DEM only) and films it
# while it runs with the lab camera's defaults at 0.13 mm/px (docs/rendering.md), writing the clip
# and its ground truth here. Run from the repository root after building: data_samples/sim_clip/regenerate.sh
set -e
here=$(dirname "$0")
bin=${GD_BIN:-build/bin}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin/sim" run "$here/scenario.toml" -o "$tmp/run.h5" --no-cache --threads 2 \
  --render "$tmp/clip.avi" --truth "$tmp/truth.h5" --scale 0.13
mv "$tmp/clip.avi" "$here/clip.avi"
mv "$tmp/truth.h5" "$here/truth.h5"
