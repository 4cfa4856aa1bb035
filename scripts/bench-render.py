#!/usr/bin/env python3
"""Runs the CPU renderer benchmark and writes docs/bench/render.md (the table)
and docs/bench/render_supersample.svg (PSNR against milliseconds).

Usage: python3 scripts/bench-render.py [BUILD_DIR]   (default: build)
Medians of 5 repetitions; CPU time is reported beside wall time because the
machines are shared (wall time includes waiting for the other core's jobs).
The plot's error bars span the fastest to the slowest of the 5 repetitions."""
import json, os, subprocess, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchplot  # before the run: a missing matplotlib fails at once

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
build = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "build")
exe = os.path.join(build, "tests", "bench", "render_bench")
# Every repetition as well as the aggregates: the plot's error bars need them.
out = subprocess.run([exe, "--benchmark_format=json", "--benchmark_repetitions=5",
                      "--benchmark_report_aggregates_only=false"],
                     check=True, capture_output=True, text=True).stdout
benchmarks = json.loads(out)["benchmarks"]
runs = {b["run_name"]: b for b in benchmarks if b.get("aggregate_name") == "median"}

def ms(name, key="real_time"):
    return runs[name][key]

base = ms("BM_ScalarBaseline/real_time")
base_cpu = ms("BM_ScalarBaseline/real_time", "cpu_time")
rows = []
def row(label, name, extra=""):
    r, c = ms(name), ms(name, "cpu_time")
    rows.append(f"| {label} | {r:.2f} | {c:.2f} | {base_cpu / c:.0f}x | {extra} |")

row("scalar per-pixel baseline, 1 thread", "BM_ScalarBaseline/real_time")
row("full frame, 1 thread", "BM_FullFrame/1/real_time")
row("full frame, 2 threads", "BM_FullFrame/2/real_time")
for t in (1, 2):
    n = f"BM_MoveInteractive/{t}/real_time"
    row(f"move the boat, {t} thread{'s' if t > 1 else ''}", n,
        f"{runs[n]['pixels_recomputed']:.0f} px recomputed of 786432")
names = {0: "no effects", 1: "occlusion", 2: "alpha", 3: "occlusion + alpha (needed)"}
for k in range(4):
    row(f"effects: {names[k]}", f"BM_Effects/{k}/real_time")
ss = []
for n in (1, 2, 3, 4):
    name = f"BM_Supersample/{n}/real_time"
    ss.append(benchplot.point(benchplot.repetitions(benchmarks, name), "cpu_time", "psnr_db",
                              f"{n}x{n} rays per pixel"))
    row(f"supersample {n}x{n}", name, f"PSNR {runs[name]['psnr_db']:.1f} dB vs 8x8")

table = "\n".join([
    "| case (default scene, 1024 x 768) | wall ms | CPU ms | speed-up vs baseline (CPU) | notes |",
    "| --- | --- | --- | --- | --- |", *rows])
with open(os.path.join(root, "docs", "bench", "render.md"), "w") as f:
    f.write("<!-- written by scripts/bench-render.py; medians of 5 runs -->\n" + table + "\n")

# The accuracy/time plot.
benchplot.speed_accuracy(os.path.join(root, "docs", "bench", "render_supersample.svg"), ss,
                         "CPU time per frame (ms, 1 thread)", "PSNR against 8x8 supersampling (dB)",
                         higher_is_better=True,
                         title="CPU renderer: supersampling N x N, default scene, 1024 x 768",
                         note="median of 5 repetitions,\nbars: fastest to slowest")
print(table)
