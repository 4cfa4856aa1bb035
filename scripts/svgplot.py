"""A plain-SVG scatter/line plot for the benchmark reports (no plotting
library on the appliance's build machines): points (x, y, label), axes with
ticks and grid, optional connecting line."""


def _ticks(lo, hi, n=6):
    span = hi - lo
    raw = span / n
    mag = 10 ** len(str(int(raw))) / 10 if raw >= 1 else 10 ** -(len(str(int(1 / raw))))
    step = min((m * mag for m in (1, 2, 5, 10) if m * mag >= raw), default=raw)
    t = (lo // step) * step
    out = []
    while t <= hi + 1e-9:
        if t >= lo - 1e-9:
            out.append(t)
        t += step
    return out


def plot(path, series, xlabel, ylabel, xlim=None, ylim=None, connect=True):
    """series: list of (colour, [(x, y, label), ...])."""
    W, H, L, B = 520, 320, 64, 42
    xs = [p[0] for _, pts in series for p in pts]
    ys = [p[1] for _, pts in series for p in pts]
    x0, x1 = xlim or (0.0, max(xs) * 1.12)
    y0, y1 = ylim or (min(ys) - 0.1 * (max(ys) - min(ys) or 1), max(ys) + 0.1 * (max(ys) - min(ys) or 1))

    def px(x):
        return L + (W - L - 24) * (x - x0) / (x1 - x0)

    def py(y):
        return H - B - (H - B - 20) * (y - y0) / (y1 - y0)

    svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
           f'<rect width="{W}" height="{H}" fill="white"/>',
           f'<line x1="{L}" y1="{H-B}" x2="{W-24}" y2="{H-B}" stroke="black"/>',
           f'<line x1="{L}" y1="20" x2="{L}" y2="{H-B}" stroke="black"/>',
           f'<text x="{(W+L)/2}" y="{H-8}" text-anchor="middle">{xlabel}</text>',
           f'<text x="14" y="{H/2}" transform="rotate(-90 14 {H/2})" text-anchor="middle">{ylabel}</text>']
    for t in _ticks(y0, y1):
        svg.append(f'<line x1="{L}" y1="{py(t):.1f}" x2="{W-24}" y2="{py(t):.1f}" stroke="#ddd"/>')
        svg.append(f'<text x="{L-6}" y="{py(t)+4:.1f}" text-anchor="end">{t:g}</text>')
    for t in _ticks(x0, x1):
        svg.append(f'<text x="{px(t):.1f}" y="{H-B+16}" text-anchor="middle">{t:g}</text>')
    for colour, pts in series:
        if connect and len(pts) > 1:
            line = " ".join(f"{px(x):.1f},{py(y):.1f}" for x, y, _ in pts)
            svg.append(f'<polyline points="{line}" fill="none" stroke="{colour}" stroke-width="2"/>')
        for x, y, label in pts:
            svg.append(f'<circle cx="{px(x):.1f}" cy="{py(y):.1f}" r="4" fill="{colour}"/>')
            svg.append(f'<text x="{px(x)+7:.1f}" y="{py(y)-7:.1f}">{label}</text>')
    svg.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(svg) + "\n")
