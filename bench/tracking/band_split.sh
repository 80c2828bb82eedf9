#!/bin/sh
# Split time against the true detachment on the band clips of tests/tracking/band_clip.hpp
# (bench/RESULTS.md, "Tracker"). Usage: band_split.sh TRACK CLIPS_DIR [TRACK_BEFORE]
# CLIPS_DIR is written by
#   GD_BAND_CLIPS=DIR build/bin/test_tracking --gtest_also_run_disabled_tests \
#     --gtest_filter=BandSplitBench.*
# Prints one line per clip and tracker: the split frame, the truth and the error in frames.
set -eu
track=$1
clips=$2
before=${3:-}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for txt in "$clips"/case*.txt; do
  name=$(basename "$txt" .txt)
  scale=$(awk '$1 == "mm_per_px" {print $2}' "$txt")
  fps=$(awk '$1 == "fps" {print $2}' "$txt")
  for which in after before; do
    bin=$track
    [ "$which" = before ] && bin=$before
    [ -n "$bin" ] || continue
    "$bin" "$clips/$name.avi" --scale "$scale" --fps "$fps" --fit-min-points 4 --quiet \
      -o "$out/$name-$which" >/dev/null 2>&1 || [ $? -eq 3 ]
    python3 - "$txt" "$out/$name-$which/summary.json" "$name" "$which" <<'PY'
import json, sys
truth = {l.split()[0]: float(l.split()[1]) for l in open(sys.argv[1])}
s = json.load(open(sys.argv[2]))
first = [e for e in s["splits"] if e["generation"] == 1]
det = int(truth["detachment_frame"])
fps = truth["fps"]
if first:
    f = first[0]["frame"]
    print(f"{sys.argv[3]} {sys.argv[4]}: split at frame {f}, detachment {det}: "
          f"{f - det:+d} frames ({(f - det) / fps:+.2f} s)")
else:
    print(f"{sys.argv[3]} {sys.argv[4]}: no split (detachment at {det})")
PY
  done
done
