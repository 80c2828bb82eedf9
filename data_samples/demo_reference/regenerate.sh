#!/bin/sh
# Regenerates data_samples/demo_reference: the `demo` preset (sim/scene/presets/demo.toml) simulated
# with seed 2 (the chain's own run uses seed 1, so this is another repetition of the same case) and
# filmed while it runs with the lab camera's defaults (docs/rendering.md) at 0.13 mm/px, writing
# the clip and its ground truth here. The clip is stored as H.264 (0.2 MB instead of 7.5 MB of
# lossless FFV1), as lab footage often is: the demo compares lossless footage with compressed. Run from the repository root after building:
#   data_samples/demo_reference/regenerate.sh
set -e
here=$(dirname "$0")
bin=${GD_BIN:-build/bin}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin/sim" run sim/scene/presets/demo.toml --set run.seed=2 -o "$tmp/run.h5" --no-cache \
  --render "$tmp/clip.avi" --truth "$tmp/truth.h5" --scale 0.13
"$bin/frames" -q "$tmp/clip.avi" --codec h264 --convert "$tmp/clip.mp4" >/dev/null
mv "$tmp/clip.mp4" "$here/clip.mp4"
mv "$tmp/truth.h5" "$here/truth.h5"
