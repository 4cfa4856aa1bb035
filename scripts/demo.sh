#!/usr/bin/env bash
# The main job: builds the project, then runs the appliance's closed loop
# (lippmannd --simulate: a synthetic hand moving in front of the display, seen
# by two simulated cameras, tracked, the boat of the built-in default scene
# following the fingertip, rendered headless) and writes what the panel shows
# plus a status summary to out/demo/; then the same loop in front of a
# cluttered wall, and with a fast finger (the boat's error at photon time,
# predicted and before); then the optics and the still pipeline.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
out=out/demo
mkdir -p "$out"
bin=build/bin/lippmann
rm -rf "$out/frames"
build/bin/lippmannd --simulate --output-dir "$out" --max-frames 90
last=$(ls "$out"/frames/frame_*.png | tail -1)
# The same loop in front of a cluttered, skin-coloured wall (a photo of fruit
# from opencv-doc): nobody there for 3 s, then the hand comes. The boat stays
# home until it does (frames.jsonl: layer_mm, and the tracker's status).
photo=/usr/share/doc/opencv-doc/examples/data/fruits.jpg
if [ -f "$photo" ]; then
  mkdir -p "$out/room"
  rm -rf "$out/room/frames"
  # Two cheap webcams (synth/webcam.h): auto-exposure, white balance, flicker,
  # vignetting, motion blur, YUYV or MJPEG.
  printf '[simulation]\nbackground = "%s"\narrive_s = 3\ncamera = "webcam"\n[cameras]\npower_line_hz = 50\n' \
    "$photo" > "$out/room/lippmann.toml"
  build/bin/lippmannd --simulate --config "$out/room/lippmann.toml" --output-dir "$out/room" --max-frames 150
  /usr/bin/python3 - "$out/room/frames.jsonl" <<'PY'
import json, math, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
home = rows[0]["layer_mm"]
before = [r for r in rows if r.get("truth_display_mm") is None]
after = [r for r in rows if r.get("truth_display_mm") is not None]
moved_before = sum(r["layer_mm"] != home for r in before)
err = sorted(math.dist(r["tip_display_mm"], r["truth_display_mm"]) for r in after if r.get("tip_display_mm"))
print(f"demo: cluttered wall through two webcams: {len(before)} frames with nobody there, the boat left home on"
      f" {moved_before}; {len(after)} frames with the hand, it followed on"
      f" {sum(r['layer_mm'] != home for r in after)}" +
      (f", the tip {err[len(err) // 2]:.1f} mm from the finger (median)" if err else ""))
controls = json.load(open(sys.argv[1].replace("frames.jsonl", "status.json"))).get("camera_controls") or {}
if controls:
    print(f"demo: the webcams' controls: {controls.get('phase')}, power line {controls.get('power_line_hz')} Hz,"
          f" exposure {controls.get('exposure_match') or 'each its own'}")
PY
fi
# A finger that moves as people's do: 313 mm/s on a 25 mm circle, the right
# camera exposing 15 ms after the left (two webcams are never in step). The
# boat is drawn where the finger will be when the frame's light leaves the
# panel (docs/latency.md); "before" is the filter alone with the pair taken
# as simultaneous, as the daemon did before issue 21.
for run in "predicted:gated:acceleration" "before:one_euro:off"; do
  IFS=: read -r name estimator skew <<<"$run"
  mkdir -p "$out/fast_$name"
  rm -rf "$out/fast_$name/frames"
  printf '[simulation]\nperiod_s = 0.5\nskew_ms = 15\n[filter]\nestimator = "%s"\nskew_model = "%s"\n' \
    "$estimator" "$skew" > "$out/fast_$name/lippmann.toml"
  build/bin/lippmannd --simulate --config "$out/fast_$name/lippmann.toml" --output-dir "$out/fast_$name" \
    --max-frames 150
  /usr/bin/python3 - "$out/fast_$name/frames.jsonl" "$name" <<'PY'
import json, math, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
err = sorted(math.dist(r["layer_mm"], r["truth_photon_mm"]) for r in rows
             if r["t_s"] > 2 and r["track"] == "ok" and r.get("layer_mm") and r.get("truth_photon_mm"))
if err:
    print(f"demo: finger at 313 mm/s, cameras 15 ms apart, {sys.argv[2]}: the boat is {err[len(err) // 2]:.1f} mm"
          f" (median), {err[int(0.9 * len(err))]:.1f} mm (p90) from the finger when the frame's light leaves the panel")
PY
done
$bin reconstruct --in "$last" --view-deg 0,0 --scale 4 --out "$out/loop_view_last.png"
$bin optics
$bin render --out "$out/eia.png"
for v in -8,0 0,0 8,0; do
  $bin reconstruct --in "$out/eia.png" --view-deg "$v" --scale 4 --out "$out/view_${v/,/_}.png"
done
$bin reconstruct --in "$out/eia.png" --depth 18 --out "$out/plane_z18.png"
$bin render --bench 50 --threads 1
echo "demo: the closed loop wrote every 10th panel frame to $out/frames/, per-frame fingertip and boat positions"
echo "      (with the simulated ground truth) to $out/frames.jsonl and the status summary (state, fps, latency"
echo "      percentiles) to $out/status.json; $out/loop_view_last.png is what a viewer sees on the last frame"
echo "demo: the still elemental image array is $out/eia.png; views from left, centre and right are $out/view_*.png"
