#!/usr/bin/env python3
"""Runs the fingertip-tracking benchmark and writes docs/bench/vision.md (the
tables: every speed/accuracy knob of vision/ with its time and its error) and
docs/bench/vision_speed_accuracy.svg (3D median error against CPU time per
stereo pair).

Usage: python3 scripts/bench-vision.py [BUILD_DIR]   (default: build)
One core (taskset -c 1, OpenCV limited to one thread), medians of 3
repetitions of CPU time: on a shared machine the wall clock counts the other
jobs too. The plot's error bars span the fastest to the slowest of the 3
repetitions (the accuracy is the same in every repetition: same frames)."""
import json, os, subprocess, sys, tempfile

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.dirname(here)
sys.path.insert(0, here)
import benchplot  # before the run: a missing matplotlib fails at once
build = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "build")
exe = os.path.join(build, "tests", "bench", "vision_bench")
with tempfile.NamedTemporaryFile(suffix=".json") as tmp:
    # Every repetition as well as the aggregates: the plot's error bars need them.
    cmd = [exe, "--benchmark_repetitions=3", "--benchmark_report_aggregates_only=false",
           f"--benchmark_out={tmp.name}", "--benchmark_out_format=json"]
    try:
        subprocess.run(["taskset", "-c", "1"] + cmd, check=True, capture_output=True)
    except (FileNotFoundError, subprocess.CalledProcessError):
        subprocess.run(cmd, check=True, capture_output=True)
    data = json.load(open(tmp.name))
runs = {b["run_name"]: b for b in data["benchmarks"] if b.get("aggregate_name") == "median"}

base = runs["BM_OpenCvBaseline"]["cpu_time"]
variants = [  # (table, plot label, benchmark)
    ("OpenCV baseline (median 5, farthest point)", "OpenCV baseline", "BM_OpenCvBaseline"),
    ("full frame (defaults: median 5, sub-pixel, background model, volume gate)", "full frame (defaults)",
     "BM_FullFrame"),
    ("full frame, background model off (colour alone)", "background off", "BM_FullFrameNoBackground"),
    ("full frame, volume gate off", "volume gate off", "BM_FullFrameNoVolumeGate"),
    ("full frame, no sub-pixel", "no sub-pixel", "BM_FullFrameNoSubpixel"),
    ("full frame, median off (1)", "median off", "BM_FullFrameMedian/1"),
    ("full frame, median 3", "median 3", "BM_FullFrameMedian/3"),
    ("full frame, median 7", "median 7", "BM_FullFrameMedian/7"),
    ("full frame, half resolution", "half resolution", "BM_FullFrameHalfRes"),
    ("ROI (defaults)", "ROI (defaults)", "BM_Roi"),
    ("ROI, half resolution", "ROI, half resolution", "BM_RoiHalfRes"),
    ("ROI, background model off", "ROI, background off", "BM_RoiNoBackground"),
    ("ROI, the room model's photometric estimate off", "ROI, photometry off", "BM_RoiNoPhotometry"),
    ("ROI, no sub-pixel", "ROI, no sub-pixel", "BM_RoiNoSubpixel"),
    ("ROI, centred on the contour (edge_chords 0)", "ROI, edge_chords 0", "BM_RoiEdgeChords/0"),
    ("ROI, 3 edge chords", "ROI, 3 chords", "BM_RoiEdgeChords/3"),
    ("ROI, 16 edge chords", "ROI, 16 chords", "BM_RoiEdgeChords/16"),
    ("ROI, edges on luma (edge_signal luma, for MJPEG cameras)", "ROI, luma edges", "BM_RoiLumaEdges"),
]
rows = ["| in the plot | variant | CPU us per pair | vs OpenCV | detected | 2D median px | 2D p90 px | 3D median mm | 3D p90 mm "
        "| creeping finger: depth spread mm |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
points = []


def spread(r):
    """The creep's depth spread; the OpenCV baseline has no stereo tracker to creep."""
    v = r.get("creep_depth_spread_mm")
    return "-" if v is None else "lost" if v < 0 else f"{v:.2f}"


for k, (label, short, name) in enumerate(variants, 1):
    r = runs[name]
    t = r["cpu_time"]
    rows.append(f"| {k} | {label} | {t:.0f} | {base / t:.1f}x | {100 * r['detect']:.0f} % | {r['err2d_med_px']:.2f} | "
                f"{r['err2d_p90_px']:.2f} | {r['err3d_med_mm']:.2f} | {r['err3d_p90_mm']:.2f} | {spread(r)} |")
    points.append(benchplot.point(benchplot.repetitions(data["benchmarks"], name), "cpu_time", "err3d_med_mm",
                                  f"{k} {short}"))  # numbered as in the table

nohand = ["| background looks at every | CPU us per pair | tips reported |", "| --- | --- | --- |"]
for k in (1, 4, 16):
    r = runs[f"BM_NoHand/{k}"]
    nohand.append(f"| {k}{' (default)' if k == 4 else ''} frames | {r['cpu_time']:.0f} | {100 * r['tip_rate']:.1f} % |")

photometry = ["| photometric estimate | CPU us per pair (both cameras' room models, a pair with the hand) |",
              "| --- | --- |"]
for k, what in ((0, "off"), (1, "on (default)")):
    photometry.append(f"| {what} | {runs[f'BM_BackgroundPhotometry/{k}']['cpu_time']:.0f} |")
photometry.append(f"| the estimate's cost | {runs['BM_BackgroundPhotometry/1']['cpu_time'] - runs['BM_BackgroundPhotometry/0']['cpu_time']:.0f} |")

skin = ["| radius_px | CPU us per pair | samples per pair | hand pixels in the fitted box | wall pixels in it |",
        "| --- | --- | --- | --- | --- |"]
for r_px in (10, 20, 40, 80):
    r = runs[f"BM_SkinSample/{r_px}"]
    skin.append(f"| {r_px}{' (default)' if r_px == 40 else ''} | {r['cpu_time']:.1f} | {r['samples_per_pair']:.0f} | "
                f"{100 * r['hand']:.1f} % | {100 * r['wall']:.3f} % |")

text = "\n".join(["<!-- written by scripts/bench-vision.py; medians of 3 runs, one core -->",
                  "Fingertip tracking, 24 pairs of the hard set, 640 x 480 (docs/vision.md, Speed);",
                  "the plot is vision_speed_accuracy.svg, points numbered as in the first column. The",
                  "last column is the shiver of a still finger: the spread of the depth error about its",
                  "mean while the finger creeps by 0.1 mm a frame (docs/vision.md, Sub-pixel refinement):", "",
                  *rows, "", "Nobody there: the hard set's room alone, frame after frame (docs/vision.md,",
                  "Telling the hand from the room):", "", *nohand, "",
                  "The room model's photometric estimate (a camera's own gain, white balance and flicker;",
                  "docs/vision.md, Webcams): both room models applied to a pair, the estimate off and on:", "",
                  *photometry, "", "Skin-model renewal, sampling both views of a pair (docs/vision.md):", "", *skin, ""])
with open(os.path.join(root, "docs", "bench", "vision.md"), "w") as f:
    f.write(text)

benchplot.speed_accuracy(os.path.join(root, "docs", "bench", "vision_speed_accuracy.svg"), points,
                         "CPU time per stereo pair (\u00b5s, one core)", "3D median error of the fingertip (mm)",
                         higher_is_better=False,
                         title="Fingertip tracking: 24 pairs of the hard set, 640 x 480",
                         note="median of 3 repetitions,\nbars: fastest to slowest",
                         ylim=(0.0, max(p["yhi"] for p in points) * 1.15))
print(text)
