#!/usr/bin/env bash
# The main job: builds the project, then runs the display pipeline on the
# built-in default scene (a boat at z = +18 mm over a beach at z = -15 mm)
# and writes what the panel shows and what viewers would see to out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
out=out/demo
mkdir -p "$out"
bin=build/service/lippmann
$bin optics
$bin render --out "$out/eia.png"
for v in -8,0 0,0 8,0; do
  $bin reconstruct --in "$out/eia.png" --view-deg "$v" --scale 4 --out "$out/view_${v/,/_}.png"
done
$bin reconstruct --in "$out/eia.png" --depth 18 --out "$out/plane_z18.png"
$bin render --bench 50 --threads 1
echo "demo: the elemental image array is $out/eia.png; views from left, centre and right are $out/view_*.png"
