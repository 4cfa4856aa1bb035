#!/usr/bin/env python3
"""Runs the CPU renderer benchmark and writes docs/bench/render.md (the table)
and docs/bench/render_supersample.svg (PSNR against milliseconds).

Usage: python3 scripts/bench-render.py [BUILD_DIR]   (default: build)
Medians of 5 repetitions; CPU time is reported beside wall time because the
machines are shared (wall time includes waiting for the other core's jobs)."""
import json, os, subprocess, sys

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
build = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "build")
exe = os.path.join(build, "tests", "bench", "render_bench")
out = subprocess.run([exe, "--benchmark_format=json", "--benchmark_repetitions=5",
                      "--benchmark_report_aggregates_only=true"],
                     check=True, capture_output=True, text=True).stdout
runs = {b["run_name"]: b for b in json.loads(out)["benchmarks"] if b.get("aggregate_name") == "median"}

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
    ss.append((n, ms(name, "cpu_time"), runs[name]["psnr_db"]))
    row(f"supersample {n}x{n}", name, f"PSNR {runs[name]['psnr_db']:.1f} dB vs 8x8")

table = "\n".join([
    "| case (default scene, 1024 x 768) | wall ms | CPU ms | speed-up vs baseline (CPU) | notes |",
    "| --- | --- | --- | --- | --- |", *rows])
with open(os.path.join(root, "docs", "bench", "render.md"), "w") as f:
    f.write("<!-- written by scripts/bench-render.py; medians of 5 runs -->\n" + table + "\n")

# The accuracy/time plot, plain SVG.
W, H, L, B = 480, 300, 60, 40
xmax = max(t for _, t, _ in ss) * 1.1
ymin, ymax = 30.0, 60.0
def px(t): return L + (W - L - 20) * t / xmax
def py(p): return H - B - (H - B - 20) * (p - ymin) / (ymax - ymin)
svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
       f'<rect width="{W}" height="{H}" fill="white"/>',
       f'<line x1="{L}" y1="{H-B}" x2="{W-20}" y2="{H-B}" stroke="black"/>',
       f'<line x1="{L}" y1="20" x2="{L}" y2="{H-B}" stroke="black"/>',
       f'<text x="{W/2}" y="{H-8}" text-anchor="middle">CPU ms per frame (1 thread)</text>',
       f'<text x="14" y="{H/2}" transform="rotate(-90 14 {H/2})" text-anchor="middle">PSNR vs 8x8 (dB)</text>']
for p in range(30, 61, 5):
    svg.append(f'<text x="{L-6}" y="{py(p)+4}" text-anchor="end">{p}</text>')
    svg.append(f'<line x1="{L}" y1="{py(p)}" x2="{W-20}" y2="{py(p)}" stroke="#ddd"/>')
step = 10 if xmax > 40 else 5
for t in range(0, int(xmax) + 1, step):
    svg.append(f'<text x="{px(t)}" y="{H-B+16}" text-anchor="middle">{t}</text>')
pts = " ".join(f"{px(t):.1f},{py(p):.1f}" for _, t, p in ss)
svg.append(f'<polyline points="{pts}" fill="none" stroke="#1f6fb4" stroke-width="2"/>')
for n, t, p in ss:
    svg.append(f'<circle cx="{px(t):.1f}" cy="{py(p):.1f}" r="4" fill="#1f6fb4"/>')
    svg.append(f'<text x="{px(t)+7:.1f}" y="{py(p)-7:.1f}">N={n}</text>')
svg.append("</svg>")
with open(os.path.join(root, "docs", "bench", "render_supersample.svg"), "w") as f:
    f.write("\n".join(svg) + "\n")
print(table)
