"""Speed/accuracy figures for the benchmark reports, drawn with matplotlib
(Debian's python3-matplotlib, in scripts/install-deps.sh) and written as SVG
that is the same for the same numbers: fixed hash salt for the ids, text kept
as text (no glyph paths), no date in the metadata.

A figure is a list of configurations, each with its repetitions (Google
Benchmark's per-repetition results): the point is the median, the error bars
span the smallest to the largest repetition, every point is labelled with its
configuration, and the Pareto front (the configurations no other one beats on
both time and accuracy) is drawn as a staircase and its points are filled."""
import io
import math
import statistics

try:
    import matplotlib
except ImportError:
    raise SystemExit("benchplot: needs matplotlib, Debian's python3-matplotlib (scripts/install-deps.sh); "
                     "if another python3 comes first in PATH, run the script with /usr/bin/python3")

matplotlib.use("Agg")  # no display; the figure is saved as SVG below
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib import ticker  # noqa: E402
from matplotlib.transforms import Bbox  # noqa: E402

matplotlib.rcParams.update({
    "svg.hashsalt": "lippmann-bench",
    "svg.fonttype": "none",
    "font.family": "DejaVu Sans",
    "font.size": 9,
    "axes.grid": True,
    "axes.grid.which": "both",
    "grid.color": "#dddddd",
    "grid.linewidth": 0.6,
})

FRONT = "#c0392b"
OTHER = "#1f6fb4"
BARS = "#333333"


def repetitions(benchmarks, run_name):
    """The per-repetition results of one benchmark (not the aggregates)."""
    reps = [b for b in benchmarks if b["run_name"] == run_name and b.get("run_type") == "iteration"]
    if not reps:
        raise KeyError(f"no repetitions of {run_name} in the benchmark output")
    return reps


def point(reps, x_key, y_key, label):
    """One configuration: median of x and y over its repetitions, and the
    range (min, max) of each for the error bars."""
    xs = [r[x_key] for r in reps]
    ys = [r[y_key] for r in reps]
    return {"x": statistics.median(xs), "xlo": min(xs), "xhi": max(xs),
            "y": statistics.median(ys), "ylo": min(ys), "yhi": max(ys), "label": label}


def pareto(points, higher_is_better):
    """Indices of the non-dominated points, sorted by x (time: lower is
    better). A point is dominated when another is no slower and no less
    accurate, and strictly better in one of the two."""
    def better_or_equal(a, b):
        return a["y"] >= b["y"] if higher_is_better else a["y"] <= b["y"]

    def strictly_better(a, b):
        return a["y"] > b["y"] if higher_is_better else a["y"] < b["y"]

    front = []
    for i, p in enumerate(points):
        dominated = any(q["x"] <= p["x"] and better_or_equal(q, p) and (q["x"] < p["x"] or strictly_better(q, p))
                        for j, q in enumerate(points) if j != i)
        if not dominated:
            front.append(i)
    return sorted(front, key=lambda i: points[i]["x"])


def _decade_formatter(v, _pos):
    return f"{v:g}"


def _log_axis(axis):
    axis.set_major_locator(ticker.LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    axis.set_major_formatter(ticker.FuncFormatter(_decade_formatter))
    axis.set_minor_locator(ticker.LogLocator(base=10, subs=(3.0, 4.0, 6.0, 7.0, 8.0, 9.0)))
    axis.set_minor_formatter(ticker.NullFormatter())


def _spans_decades(lo, hi):
    return lo > 0 and hi / lo >= 8


def _overlap(a, b):
    w = min(a.x1, b.x1) - max(a.x0, b.x0)
    h = min(a.y1, b.y1) - max(a.y0, b.y0)
    return w * h if w > 0 and h > 0 else 0.0


# Where a label may go, in points from its marker: near first, then farther
# out with a leader line. Deterministic, so the same data gives the same SVG.
_NEAR = [(6, 5), (6, -5), (-6, 5), (-6, -5), (0, 9), (0, -9)]
_FAR = [(dx * k, dy * k) for k in (2.5, 4.0, 5.5) for dx, dy in
        ((6, 5), (6, -5), (-6, 5), (-6, -5), (0, 7), (0, -7), (8, 0), (-8, 0))]


def _place_labels(fig, ax, points, polyline):
    """Greedy placement: each label (left to right) takes the candidate
    position that least covers the legend, the labels already placed, the
    other markers, the error bars and the front, and stays inside the axes;
    a label beside its marker (no leader line) must also start nearer to it
    than to any other marker, or it would read as that one's."""
    renderer = fig.canvas.get_renderer()
    to_px = ax.transData
    marker_boxes, centres = [], []
    for p in points:
        cx, cy = to_px.transform((p["x"], p["y"]))
        centres.append((cx, cy))
        r = 11 * fig.dpi / 72  # a marker and some room: a label that close reads as its own
        marker_boxes.append(Bbox([[cx - r, cy - r], [cx + r, cy + r]]))
    frame = ax.get_window_extent(renderer)
    # The error bars and the front's staircase, as thin boxes a label should not cover.
    lines = []
    def segment(a, b):
        (x0, y0), (x1, y1) = to_px.transform(a), to_px.transform(b)
        lines.append(Bbox([[min(x0, x1) - 2, min(y0, y1) - 2], [max(x0, x1) + 2, max(y0, y1) + 2]]))
    for p in points:
        segment((p["xlo"], p["y"]), (p["xhi"], p["y"]))
        segment((p["x"], p["ylo"]), (p["x"], p["yhi"]))
    for a, b in zip(polyline, polyline[1:]):
        segment(a, b)
    legend = ax.get_legend()
    placed = [legend.get_window_extent(renderer)] if legend else []
    for i in sorted(range(len(points)), key=lambda i: (points[i]["x"], points[i]["y"])):
        p = points[i]
        best = None
        for rank, (dx, dy) in enumerate(_NEAR + _FAR):
            ha = "left" if dx > 0 else "right" if dx < 0 else "center"
            va = "bottom" if dy > 0 else "top" if dy < 0 else "center"
            far = rank >= len(_NEAR)
            t = ax.annotate(p["label"], (p["x"], p["y"]), xytext=(dx, dy), textcoords="offset points",
                            ha=ha, va=va, fontsize=8,
                            arrowprops={"arrowstyle": "-", "color": "#888888", "lw": 0.6,
                                        "shrinkA": 1, "shrinkB": 4} if far else None)
            box = t.get_window_extent(renderer).expanded(1.08, 1.15)
            cost = sum(_overlap(box, b) for b in placed) * 4
            cost += sum(_overlap(box, b) for k, b in enumerate(marker_boxes) if k != i) * 2
            inside = _overlap(box, frame)
            cost += (box.width * box.height - inside) * 8
            if not far:  # a label beside its marker must not read as another's
                sx, sy = centres[i][0] + dx * fig.dpi / 72, centres[i][1] + dy * fig.dpi / 72
                own = math.hypot(dx, dy) * fig.dpi / 72
                cost += 150 * sum(1 for k, (cx, cy) in enumerate(centres)
                                  if k != i and math.hypot(sx - cx, sy - cy) < 2.5 * own)
            cost += sum(_overlap(box, b) for b in lines) * 2
            cost += rank * 0.5 + (40 if far else 0)  # prefer near, then in list order
            if best is None or cost < best[0] - 1e-9:
                if best is not None:
                    best[1].remove()
                best = (cost, t, box)
            else:
                t.remove()
            if cost < 1e-9:
                break
        placed.append(best[2])


def speed_accuracy(path, points, xlabel, ylabel, higher_is_better, title, note, ylim=None):
    """A scatter of accuracy (y) against time (x), see the module's text.
    Log axes where the values span about a decade or more."""
    fig, ax = plt.subplots(figsize=(7.0, 4.4), dpi=100, layout="constrained")
    xs_all = [v for p in points for v in (p["xlo"], p["xhi"])]
    ys_all = [v for p in points for v in (p["ylo"], p["yhi"])]
    if _spans_decades(min(xs_all), max(xs_all)):
        ax.set_xscale("log")
        _log_axis(ax.xaxis)
        xlabel += ", log scale"
    if _spans_decades(min(ys_all), max(ys_all)):
        ax.set_yscale("log")
        _log_axis(ax.yaxis)
        ylabel += ", log scale"
    front = pareto(points, higher_is_better)

    # The front as the boundary of what it dominates: from each front point
    # at its accuracy to the next one's time, then to the next one's accuracy.
    fx = [points[i]["x"] for i in front]
    fy = [points[i]["y"] for i in front]
    stairs = [(fx[0], fy[0])]
    for x, y in zip(fx[1:], fy[1:]):
        stairs += [(x, stairs[-1][1]), (x, y)]
    ax.plot(*zip(*stairs), color=FRONT, alpha=0.5, lw=1.6, ls="--", zorder=2,
            label="Pareto front: no other configuration is both faster and more accurate")
    for k, p in enumerate(points):
        on_front = k in front
        ax.errorbar([p["x"]], [p["y"]],
                    xerr=[[p["x"] - p["xlo"]], [p["xhi"] - p["x"]]],
                    yerr=[[p["y"] - p["ylo"]], [p["yhi"] - p["y"]]] if p["yhi"] > p["ylo"] else None,
                    fmt="o", ms=6, capsize=3, elinewidth=1, zorder=3, ecolor=BARS,
                    color=FRONT if on_front else OTHER,
                    mfc=FRONT if on_front else "white", mew=1.4)
    # Legend entries for the two kinds of marker (drawn once, off the data).
    ax.plot([], [], "o", ms=6, color=FRONT, label="on the front")
    if len(front) < len(points):
        ax.plot([], [], "o", ms=6, color=OTHER, mfc="white", mew=1.4, label="dominated")

    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    if ylim:
        ax.set_ylim(*ylim)
    if ax.get_xscale() == "log":
        lo, hi = min(xs_all), max(xs_all)
        pad = (hi / lo) ** 0.12
        ax.set_xlim(lo / pad, hi * pad)
    else:
        ax.margins(x=0.12)
    ax.legend(loc="best", fontsize=8, framealpha=0.9, title=note, title_fontsize=8, alignment="left")
    fig.canvas.draw()  # lay out the axes before measuring the labels
    _place_labels(fig, ax, points, stairs)
    out = io.StringIO()
    fig.savefig(out, format="svg", metadata={"Date": None})
    plt.close(fig)
    # Text stays text: name a generic family behind the one it was measured in.
    with open(path, "w") as f:
        f.write(out.getvalue().replace("'DejaVu Sans'", "'DejaVu Sans', sans-serif"))
