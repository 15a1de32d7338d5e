#!/usr/bin/env python3
"""The performance issue's scaling plot: frame time against primitive count, naive and
accelerated, both axes logarithmic, as an SVG file (standard library only).

  python3 bench/plot.py FILE.json... -o plot.svg [--title TEXT]
  python3 bench/plot.py bench-out/generated_*.bench.json -o bench-out/scaling.svg

Each FILE is written by `raymarch bench ... --json FILE` (bench/standard.sh writes
generated_N.bench.json for N = 10 to 100 000). Every scene of every file is one point per
mode; a scene whose naive median_ms is missing or zero gets an accelerated point only. One
line per point goes to stdout. On any error: one line `plot.py: ...` on stderr, exit status 1,
and no output file.

The SVG carries its own axis mapping so that a test (tests/bench/plot_test.py) can check the
drawing from the file alone: the rect with id "plot-area" has data-x-log10-min/max and
data-y-log10-min/max, and within it
  x = rect.x + (log10(primitives) - xmin) / (xmax - xmin) * rect.width
  y = rect.y + rect.height - (log10(ms) - ymin) / (ymax - ymin) * rect.height
Each marker (class "point", a circle for naive, a square for accelerated) carries
data-primitives and data-ms.
"""
import argparse
import json
import math
import os
import sys
import tempfile
from xml.sax.saxutils import escape, quoteattr

SERIES = (  # (key in the bench JSON, legend label, colour, marker shape)
    ("naive", "naive", "#d62728", "circle"),
    ("accelerated", "accelerated", "#1f77b4", "square"),
)
WIDTH, HEIGHT = 760, 500
PLOT_LEFT, PLOT_TOP, PLOT_RIGHT, PLOT_BOTTOM = 80, 78, 730, 440  # the plot area's corners


class PlotError(Exception):
    """A problem with the input or the output, already worded for the one-line message."""


def is_number(value):
    # json gives bool for true/false, and bool is an int subclass; a flag is never a time.
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def read_points(path):
    """(header, [(primitives, naive ms or None, accelerated ms)]) of one bench JSON file."""
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except FileNotFoundError:
        raise PlotError(f"{path}: no such file")
    except OSError as e:
        raise PlotError(f"{path}: cannot read: {e.strerror or e}")
    except UnicodeDecodeError:
        raise PlotError(f"{path}: not UTF-8 text")
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise PlotError(f"{path}: invalid JSON: {e.msg} at line {e.lineno} column {e.colno}")
    if not isinstance(data, dict) or not isinstance(data.get("scenes"), list):
        raise PlotError(f'{path}: not a bench file (no "scenes" list)')
    points = []
    for i, scene in enumerate(data["scenes"]):
        where = f"{path}: scene {i + 1}"
        if isinstance(scene, dict) and isinstance(scene.get("scene"), str):
            where += f" ({scene['scene']})"
        if not isinstance(scene, dict):
            raise PlotError(f"{where}: not an object")
        primitives = scene.get("primitives")
        if primitives is None:
            raise PlotError(f'{where}: no "primitives" (a bench file from before the count?)')
        # A log axis has no place for zero; a fractional count means the file is not ours.
        if (not is_number(primitives) or not math.isfinite(primitives)
                or primitives != int(primitives) or primitives < 1):
            raise PlotError(f'{where}: "primitives" is {json.dumps(primitives)}, '
                            "not a positive integer")
        accelerated = median_ms(scene, "accelerated", where)
        if accelerated is None:
            raise PlotError(f'{where}: no accelerated "median_ms"')
        if accelerated <= 0:
            raise PlotError(f"{where}: accelerated median_ms is {accelerated:g}, not positive")
        # The naive walk is the one that may be left out (it costs seconds a frame at the big
        # counts), so a missing or zero naive time drops that point only.
        naive = median_ms(scene, "naive", where)
        if naive is not None and naive < 0:
            raise PlotError(f"{where}: naive median_ms is {naive:g}, negative")
        points.append((int(primitives), naive or None, accelerated))
    return data, points


def median_ms(scene, mode, where):
    """The mode's median_ms, None where the mode or its time is missing or null."""
    result = scene.get(mode)
    if result is None:
        return None
    if not isinstance(result, dict):
        raise PlotError(f'{where}: "{mode}" is not an object')
    value = result.get("median_ms")
    if value is None:
        return None
    if not is_number(value) or not math.isfinite(value):
        raise PlotError(f'{where}: {mode} median_ms is {json.dumps(value)}, not a number')
    return float(value)


def default_title(headers):
    renderers = {h.get("renderer") for h in headers}
    sizes = {(h.get("width"), h.get("height")) for h in headers}
    renderer = "mixed renderers" if len(renderers) > 1 else (renderers.pop() or "unknown renderer")
    if len(sizes) > 1:
        size = "mixed sizes"
    else:
        w, h = sizes.pop()
        size = f"{w}x{h}" if is_number(w) and is_number(h) else "unknown size"
    return f"frame time vs primitives \u2014 {renderer}, {size}"


def decade_range(values):
    """Whole decades around the values; never empty, so the mapping never divides by zero."""
    # Values within 1% of a decade's log (101 or 100 001 primitives: a generated scene and its
    # floor) stay on it, rather than opening an empty decade past the data.
    low = math.floor(math.log10(min(values)) + 0.01)
    high = math.ceil(math.log10(max(values)) - 0.01)
    return low, max(high, low + 1)


def primitives_label(exponent):
    value = 10 ** exponent
    for suffix, scale in (("G", 10 ** 9), ("M", 10 ** 6), ("k", 10 ** 3)):
        if value >= scale:
            return f"{value // scale}{suffix}"
    return str(value)


def ms_label(exponent):
    # Plain decimals rather than 1e-2: the plots read 0.01, 0.1, 1, 10, 100.
    return str(10 ** exponent) if exponent >= 0 else "0." + "0" * (-exponent - 1) + "1"


def fmt(value):
    return f"{value:.2f}"


def render_svg(points, title):
    x_values = [p for p, _, _ in points]
    y_values = [ms for _, naive, fast in points for ms in (naive, fast) if ms]
    xmin, xmax = decade_range(x_values)
    ymin, ymax = decade_range(y_values)
    plot_w, plot_h = PLOT_RIGHT - PLOT_LEFT, PLOT_BOTTOM - PLOT_TOP

    def to_x(primitives):
        return PLOT_LEFT + (math.log10(primitives) - xmin) / (xmax - xmin) * plot_w

    def to_y(ms):
        return PLOT_BOTTOM - (math.log10(ms) - ymin) / (ymax - ymin) * plot_h

    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{HEIGHT}" '
        f'viewBox="0 0 {WIDTH} {HEIGHT}" font-family="sans-serif" font-size="13">',
        f"<title>{escape(title)}</title>",
        "<desc>Both axes log10. Inside rect#plot-area: x = x0 + (log10(primitives) - "
        "xmin) / (xmax - xmin) * width, y = y0 + height - (log10(ms) - ymin) / (ymax - ymin) "
        "* height, with xmin/xmax/ymin/ymax in its data-*-log10-* attributes.</desc>",
        f'<rect width="{WIDTH}" height="{HEIGHT}" fill="white"/>',
        f'<rect id="plot-area" x="{PLOT_LEFT}" y="{PLOT_TOP}" width="{plot_w}" height="{plot_h}" '
        f'fill="none" stroke="#444" data-x-log10-min="{xmin}" data-x-log10-max="{xmax}" '
        f'data-y-log10-min="{ymin}" data-y-log10-max="{ymax}"/>',
    ]

    # Decade grid lines and labels; unlabelled ticks at 2..9 so the log scale reads as one.
    out.append('<g id="grid" stroke="#ddd" stroke-width="1">')
    for e in range(xmin + 1, xmax):
        x = fmt(to_x(10 ** e))
        out.append(f'<line x1="{x}" y1="{PLOT_TOP}" x2="{x}" y2="{PLOT_BOTTOM}"/>')
    for e in range(ymin + 1, ymax):
        y = fmt(to_y(10 ** e))
        out.append(f'<line x1="{PLOT_LEFT}" y1="{y}" x2="{PLOT_RIGHT}" y2="{y}"/>')
    out.append("</g>")
    out.append('<g id="ticks" stroke="#444" stroke-width="1">')
    for e in range(xmin, xmax):
        for m in range(2, 10):
            x = fmt(to_x(m * 10 ** e))
            out.append(f'<line x1="{x}" y1="{PLOT_BOTTOM}" x2="{x}" y2="{PLOT_BOTTOM - 4}"/>')
    for e in range(ymin, ymax):
        for m in range(2, 10):
            y = fmt(to_y(m * 10.0 ** e))
            out.append(f'<line x1="{PLOT_LEFT}" y1="{y}" x2="{PLOT_LEFT + 4}" y2="{y}"/>')
    for e in range(xmin, xmax + 1):
        x = fmt(to_x(10 ** e))
        out.append(f'<line x1="{x}" y1="{PLOT_BOTTOM}" x2="{x}" y2="{PLOT_BOTTOM + 6}"/>')
    for e in range(ymin, ymax + 1):
        y = fmt(to_y(10.0 ** e))
        out.append(f'<line x1="{PLOT_LEFT - 6}" y1="{y}" x2="{PLOT_LEFT}" y2="{y}"/>')
    out.append("</g>")
    out.append('<g id="x-labels" text-anchor="middle">')
    for e in range(xmin, xmax + 1):
        out.append(f'<text x="{fmt(to_x(10 ** e))}" y="{PLOT_BOTTOM + 22}">'
                   f"{primitives_label(e)}</text>")
    out.append("</g>")
    out.append('<g id="y-labels" text-anchor="end">')
    for e in range(ymin, ymax + 1):
        out.append(f'<text x="{PLOT_LEFT - 10}" y="{fmt(to_y(10.0 ** e) + 4)}">'
                   f"{ms_label(e)}</text>")
    out.append("</g>")
    out.append(f'<text id="x-title" x="{(PLOT_LEFT + PLOT_RIGHT) / 2}" y="{HEIGHT - 18}" '
               'text-anchor="middle" font-size="14">primitives</text>')
    y_mid = (PLOT_TOP + PLOT_BOTTOM) / 2
    out.append(f'<text id="y-title" x="22" y="{y_mid}" text-anchor="middle" font-size="14" '
               f'transform="rotate(-90 22 {y_mid})">frame time (ms)</text>')
    out.append(f'<text id="title" x="{WIDTH / 2}" y="28" text-anchor="middle" font-size="16" '
               f'font-weight="bold">{escape(title)}</text>')

    for index, (key, label, colour, shape) in enumerate(SERIES):
        series = [(p, (naive, fast)[index]) for p, naive, fast in points]
        series = [(p, ms) for p, ms in series if ms]
        coords = [(to_x(p), to_y(ms)) for p, ms in series]
        out.append(f'<g id="series-{key}" class="series" data-series="{key}" fill="{colour}" '
                   f'stroke="{colour}">')
        # NOTE: a skipped naive point is bridged, not broken: the line still shows the trend.
        if len(coords) > 1:
            out.append('<polyline class="line" fill="none" stroke-width="2" points="'
                       + " ".join(f"{fmt(x)},{fmt(y)}" for x, y in coords) + '"/>')
        for (p, ms), (x, y) in zip(series, coords):
            data = f'class="point" data-primitives="{p}" data-ms="{ms!r}"'
            tip = f"<title>{label}, {p} primitives: {ms:g} ms</title>"
            if shape == "circle":
                out.append(f'<circle {data} cx="{fmt(x)}" cy="{fmt(y)}" r="4">{tip}</circle>')
            else:
                out.append(f'<rect {data} x="{fmt(x - 4)}" y="{fmt(y - 4)}" width="8" '
                           f'height="8">{tip}</rect>')
        out.append("</g>")

    # The legend sits above the plot area rather than in it, so no data can ever hide it.
    out.append('<g id="legend">')
    legend_x = PLOT_LEFT
    for key, label, colour, shape in SERIES:
        y = 54
        out.append(f'<g class="legend-entry" data-series="{key}" fill="{colour}" '
                   f'stroke="{colour}">')
        out.append(f'<line x1="{legend_x}" y1="{y}" x2="{legend_x + 28}" y2="{y}" '
                   'stroke-width="2"/>')
        if shape == "circle":
            out.append(f'<circle cx="{legend_x + 14}" cy="{y}" r="4"/>')
        else:
            out.append(f'<rect x="{legend_x + 10}" y="{y - 4}" width="8" height="8"/>')
        out.append(f'<text x="{legend_x + 36}" y="{y + 4}" fill="#222" stroke="none">'
                   f"{escape(label)}</text>")
        out.append("</g>")
        legend_x += 36 + 9 * len(label) + 30
    out.append("</g>")
    out.append("</svg>")
    return "\n".join(out) + "\n"


def write_atomically(path, text):
    # A temporary file in the same folder, then os.replace: a reader (or a failed run) never
    # sees half a plot, and an error leaves no file behind.
    folder = os.path.dirname(os.path.abspath(path))
    try:
        fd, temp = tempfile.mkstemp(prefix=".plot-", suffix=".svg.tmp", dir=folder)
    except OSError as e:
        raise PlotError(f"{path}: cannot write: {e.strerror or e}")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        # mkstemp makes the file owner-only; a plot should get the usual umask mode.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temp, 0o666 & ~umask)
        os.replace(temp, path)
    except OSError as e:
        try:
            os.remove(temp)
        except OSError:
            pass
        raise PlotError(f"{path}: cannot write: {e.strerror or e}")


def main(argv):
    parser = argparse.ArgumentParser(
        prog="plot.py", description="Log-log plot of frame time against primitives, as SVG.")
    parser.add_argument("files", nargs="+", metavar="FILE.json",
                        help="written by `raymarch bench ... --json FILE`")
    parser.add_argument("-o", "--output", required=True, metavar="PLOT.svg")
    parser.add_argument("--title", help="instead of the renderer and image size")
    args = parser.parse_args(argv)
    try:
        headers, points = [], []
        for path in args.files:
            header, file_points = read_points(path)
            headers.append(header)
            points.extend(file_points)
        if not points:
            raise PlotError(f"no scenes to plot in {', '.join(args.files)}")
        points.sort(key=lambda point: point[0])  # stable: equal counts keep the files' order
        title = args.title if args.title is not None else default_title(headers)
        svg = render_svg(points, title)
        write_atomically(args.output, svg)
    except PlotError as e:
        print(f"plot.py: {e}", file=sys.stderr)
        return 1
    for primitives, naive, fast in points:
        naive_text = f"{naive:g} ms" if naive else "-"
        ratio = f"{naive / fast:.3g}x" if naive else "-"
        fast_text = f"{fast:g} ms"
        print(f"{primitives:>9} primitives  naive {naive_text:>12}  accelerated {fast_text:>12}"
              f"  naive/accelerated {ratio}")
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
