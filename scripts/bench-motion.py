#!/usr/bin/env python3
"""Time-correct tracking on the simulator (issue 21): runs lippmannd
--simulate on the paths people make, at several speeds, with each tip
estimator, and writes docs/bench/motion.md (the tables) and
docs/bench/motion_error_speed.svg (the boat's error at photon time against
the finger's speed, one line per estimator).

Usage: /usr/bin/python3 scripts/bench-motion.py [BUILD_DIR] [--frames N] [--quick]
Each run is the daemon itself (simulated cameras with their timing, headless
output), N presented frames (default 300, about 10 s); the figures are over
the frames with a tracked tip from one second after the simulated user
arrives. What is measured:
  error   |layer_mm - truth_photon_mm|: the boat against the simulated
          fingertip at the photon time of the frame it is drawn in;
  lag     on the circle, the error's component along the finger's motion,
          as time (ms): how late the boat is (negative: ahead);
  jitter  the boat's move from one frame to the next (still and tremor:
          the finger does not move, or trembles by 0.1-0.3 mm);
  reach   over the moves, the error; at a stop, the overshoot (how far the
          boat goes past the resting finger along the move, within 0.5 s)
          and the error 100 ms after the stop.
The cost per frame of each estimator is tests/bench/motion_bench's."""
import json, math, os, statistics, subprocess, sys, tempfile

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.dirname(here)
args = [a for a in sys.argv[1:] if not a.startswith("--")]
build = args[0] if args else os.path.join(root, "build")
frames = 300
if "--frames" in sys.argv:
    frames = int(sys.argv[sys.argv.index("--frames") + 1])
quick = "--quick" in sys.argv
daemon = os.path.join(build, "bin", "lippmannd")
ESTIMATORS = ["one_euro", "one_euro_predict", "kalman", "gated"]
ARRIVE_S = 1.0


def run(name, simulation, filt, cameras="", frames_=frames):
    with tempfile.TemporaryDirectory() as d:
        conf = os.path.join(d, "lippmann.toml")
        with open(conf, "w") as f:
            f.write(f'[scenes]\ndir = "{root}/scenes"\n[control]\ndir = "{d}/run"\n[state]\ndir = "{d}/state"\n')
            f.write(f"[simulation]\narrive_s = {ARRIVE_S}\n{simulation}\n[filter]\n{filt}\n")
            if cameras:
                f.write(f"[cameras]\n{cameras}\n")
        out = os.path.join(d, "out")
        subprocess.run([daemon, "--config", conf, "--simulate", "--output-dir", out, "--max-frames", str(frames_)],
                       check=True, capture_output=True, timeout=300)
        lines = [json.loads(l) for l in open(os.path.join(out, "frames.jsonl"))]
        status = json.load(open(os.path.join(out, "status.json")))
    return lines, status


def tracked(lines):
    return [f for f in lines if f["t_s"] >= ARRIVE_S + 1.0 and f.get("layer_mm") and f.get("truth_photon_mm")
            and f["track"] == "ok"]


def pct(values, q):
    if not values:
        return float("nan")
    v = sorted(values)
    return v[min(len(v) - 1, int(q * len(v)))]


def errors(lines):
    return [math.dist(f["layer_mm"], f["truth_photon_mm"]) for f in tracked(lines)]


def jitter(lines):
    t = tracked(lines)
    return [math.dist(a["layer_mm"], b["layer_mm"]) for a, b in zip(t, t[1:]) if b["frame"] == a["frame"] + 1]


def lag_ms(lines):
    t = tracked(lines)
    out = []
    for a, b in zip(t, t[1:]):
        dt = b["photon_t_s"] - a["photon_t_s"]
        if dt <= 0:
            continue
        v = [(q - p) / dt for p, q in zip(a["truth_photon_mm"], b["truth_photon_mm"])]
        speed = math.hypot(*v)
        if speed < 1:
            continue
        e = [l - p for l, p in zip(b["layer_mm"], b["truth_photon_mm"])]
        out.append(-sum(ei * vi for ei, vi in zip(e, v)) / speed / speed * 1000)
    return out


def reach_metrics(lines):
    """Moves and holds found in the truth itself (a hold: the truth still)."""
    t = [f for f in lines if f.get("truth_photon_mm") and f["t_s"] >= ARRIVE_S + 0.5]
    moving = [math.dist(a["truth_photon_mm"], b["truth_photon_mm"]) > 0.05 for a, b in zip(t, t[1:])]
    during, overshoot, settle = [], [], []
    i = 0
    while i < len(moving):
        if not moving[i]:
            i += 1
            continue
        start = i
        while i < len(moving) and moving[i]:
            i += 1
        stop = i  # t[stop] is the first frame of the hold
        if stop >= len(t):
            break
        a, b = t[start]["truth_photon_mm"], t[stop]["truth_photon_mm"]
        span = math.dist(a, b)
        if span < 20:
            continue
        u = [(q - p) / span for p, q in zip(a, b)]
        for f in t[start:stop]:
            if f.get("layer_mm") and f["track"] == "ok":
                during.append(math.dist(f["layer_mm"], f["truth_photon_mm"]))
        t_stop = t[stop]["photon_t_s"]
        hold = [f for f in t[stop:] if f["photon_t_s"] - t_stop <= 0.5 and f.get("layer_mm")]
        if hold:
            overshoot.append(max(0.0, max(sum((l - q) * ui for l, q, ui in zip(f["layer_mm"], b, u)) for f in hold)))
        after = [f for f in t[stop:] if f["photon_t_s"] - t_stop >= 0.1 and f.get("layer_mm")]
        if after:
            settle.append(math.dist(after[0]["layer_mm"], b))
    return during, overshoot, settle


def fmt(x, digits=2):
    return "n/a" if x != x else f"{x:.{digits}f}"


def cost_ns():
    exe = os.path.join(build, "tests", "bench", "motion_bench")
    try:
        with tempfile.NamedTemporaryFile(suffix=".json") as tmp:
            subprocess.run([exe, "--benchmark_filter=TipEstimator", "--benchmark_repetitions=3",
                            f"--benchmark_out={tmp.name}", "--benchmark_out_format=json"], check=True,
                           capture_output=True)
            data = json.load(open(tmp.name))
        return {b["label"]: b["cpu_time"] for b in data["benchmarks"] if b.get("aggregate_name") == "median"}
    except (FileNotFoundError, subprocess.CalledProcessError):
        return {}


def main():
    periods = [8, 1, 0.5] if quick else [8, 2, 1, 0.5, 0.35]
    radius = 25
    speed = {p: 2 * math.pi * radius / p for p in periods}
    costs = cost_ns()
    md = ["# Time-correct tracking on the simulator", "",
          f"`/usr/bin/python3 scripts/bench-motion.py` ({frames} presented frames a run, the daemon itself with "
          "simulated cameras and headless output; docs/latency.md says what each figure is). The boat "
          "(`layer_mm`) against the simulated fingertip at the photon time of the frame (`truth_photon_mm`), "
          "over the tracked frames from a second after the user arrives.", ""]

    md += ["## The circle: error at photon time against speed (skew 0)", "",
           "| estimator | " + " | ".join(f"{speed[p]:.0f} mm/s" for p in periods) + " | lag at "
           f"{speed[0.5]:.0f} mm/s (ms) |", "| --- |" + " --- |" * (len(periods) + 1)]
    curve = {}
    for est in ESTIMATORS:
        cells, lag = [], float("nan")
        curve[est] = []
        for p in periods:
            lines, _ = run(f"circle {p}", f"period_s = {p}\nradius_mm = {radius}", f'estimator = "{est}"')
            e = errors(lines)
            curve[est].append((speed[p], pct(e, 0.5), pct(e, 0.9)))
            cells.append(f"{fmt(pct(e, .5))} / {fmt(pct(e, .9))}")
            if p == 0.5:
                lag = statistics.median(lag_ms(lines) or [float("nan")])
        md.append(f"| {est} | " + " | ".join(cells) + f" | {fmt(lag, 1)} |")
    md += ["", "Median / p90 mm. The figure:", "", "![error at photon time against speed](motion_error_speed.svg)",
           ""]

    md += ["## Skew: the right camera 15 ms after the left, at 314 mm/s", "",
           "| estimator | skew compensation | error median / p90 mm |", "| --- | --- | --- |"]
    for est in ["one_euro", "gated"]:
        for model in ["off", "velocity", "acceleration"]:
            lines, _ = run("skew", "period_s = 0.5\nskew_ms = 15", f'estimator = "{est}"\nskew_model = "{model}"')
            e = errors(lines)
            md.append(f"| {est} | {model} | {fmt(pct(e, .5))} / {fmt(pct(e, .9))} |")
    md.append("")

    md += ["## Still, tremor and reach", "",
           "| estimator | still: jitter p50 / p90 mm | tremor: jitter p50 / p90 mm | reach: error over the moves, "
           "median mm | overshoot at a stop, max mm | 100 ms after a stop, p90 mm | cost per frame (CPU ns) |",
           "| --- | --- | --- | --- | --- | --- | --- |"]
    for est in ESTIMATORS:
        still, _ = run("still", 'path = "still"', f'estimator = "{est}"')
        tremor, _ = run("tremor", 'path = "tremor"', f'estimator = "{est}"')
        reach, _ = run("reach", 'path = "reach"', f'estimator = "{est}"', frames_=max(frames, 600))
        js, jt = jitter(still), jitter(tremor)
        during, over, settle = reach_metrics(reach)
        md.append(f"| {est} | {fmt(pct(js, .5), 3)} / {fmt(pct(js, .9), 3)} | {fmt(pct(jt, .5), 3)} / "
                  f"{fmt(pct(jt, .9), 3)} | {fmt(pct(during, .5))} | {fmt(max(over) if over else float('nan'))} | "
                  f"{fmt(pct(settle, .9))} | {fmt(costs.get(est, float('nan')), 0)} |")
    md.append("")

    _, status = run("budget", "period_s = 0.5", 'estimator = "gated"')
    lat = status["latency_ms"]
    md += ["## The latency budget (simulator, headless)", "",
           f"capture to photon p50 {fmt(lat['capture_to_photon']['p50'], 1)} ms, p99 "
           f"{fmt(lat['capture_to_photon']['p99'], 1)} ms; by stage (medians, ms): " +
           ", ".join(f"{k} {fmt(v, 1)}" for k, v in lat["budget"].items()) + ".", ""]

    os.makedirs(os.path.join(root, "docs", "bench"), exist_ok=True)
    path = os.path.join(root, "docs", "bench", "motion.md")
    # The reading of the tables ("## What this says", written by hand) stays:
    # the new numbers are for it to be checked against.
    kept = ""
    if os.path.exists(path):
        old = open(path).read()
        at = old.find("\n## What this says")
        if at >= 0:
            kept = old[at:]
    with open(path, "w") as f:
        f.write("\n".join(md).rstrip("\n") + "\n" + kept)
    plot(curve)
    print("\n".join(md))


def plot(curve):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    matplotlib.rcParams.update({"svg.hashsalt": "lippmann-bench", "svg.fonttype": "none",
                                "font.family": "DejaVu Sans", "font.size": 9})
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for est, pts in curve.items():
        xs = [p[0] for p in pts]
        ax.plot(xs, [p[1] for p in pts], marker="o", label=f"{est} (median)")
        ax.plot(xs, [p[2] for p in pts], linestyle=":", color=ax.lines[-1].get_color(), label=f"{est} (p90)")
    ax.axhline(3, color="grey", linewidth=0.8, linestyle="--")
    ax.set_xlabel("fingertip speed (mm/s, circle of 25 mm)")
    ax.set_ylabel("boat vs fingertip at photon time (mm)")
    ax.legend(fontsize=7, ncol=2)
    ax.grid(True, linewidth=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(root, "docs", "bench", "motion_error_speed.svg"), metadata={"Date": None})


if __name__ == "__main__":
    main()
