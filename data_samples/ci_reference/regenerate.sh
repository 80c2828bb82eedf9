#!/bin/sh
# Regenerates data_samples/ci_reference: the `ci` preset (sim/scene/presets/ci.toml) simulated
# with seed 2 (the chain's own run uses seed 1, so this is another repetition of the same case) and
# filmed while it runs with the lab camera's defaults (docs/rendering.md) at 0.1 mm/px, writing
# the clip and its ground truth here. Run from the repository root after building:
#   data_samples/ci_reference/regenerate.sh
set -e
here=$(dirname "$0")
bin=${GD_BIN:-build/bin}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin/sim" run sim/scene/presets/ci.toml --set run.seed=2 -o "$tmp/run.h5" --no-cache \
  --render "$tmp/clip.avi" --truth "$tmp/truth.h5" --scale 0.1
mv "$tmp/clip.avi" "$here/clip.avi"
mv "$tmp/truth.h5" "$here/truth.h5"
