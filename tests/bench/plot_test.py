#!/usr/bin/env python3
"""Proves bench/plot.py draws what the bench files say, and fails cleanly when they are bad.

  python3 tests/bench/plot_test.py [-v]

The expected marker positions come from the closed-form log mapping of the inputs and the
plot-area geometry the SVG documents (rect#plot-area and its data-*-log10-* attributes, see
the usage block of bench/plot.py), so a wrong mapping, range or order shows up here without
rendering the SVG. Standard library only.
"""
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ET

PLOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "bench", "plot.py")
SVG = "{http://www.w3.org/2000/svg}"
TOLERANCE = 0.011  # the SVG writes coordinates to two decimals


def bench_file(folder, name, scenes, renderer="Test GPU", width=1920, height=1080):
    path = os.path.join(folder, name)
    with open(path, "w") as f:
        json.dump({"renderer": renderer, "width": width, "height": height, "frames": 3,
                   "scenes": scenes}, f)
    return path


def scene(primitives, naive_ms, accelerated_ms):
    out = {"scene": f"generated_{primitives}.json", "primitives": primitives,
           "accelerated": {"median_ms": accelerated_ms, "timing": "timer query"}}
    if naive_ms is not None:
        out["naive"] = {"median_ms": naive_ms, "timing": "timer query"}
    return out


def run_plot(*args):
    return subprocess.run([sys.executable, PLOT, *args], capture_output=True, text=True,
                          timeout=60)


def marker_centre(element):
    if element.tag == SVG + "circle":
        return float(element.get("cx")), float(element.get("cy"))
    return (float(element.get("x")) + float(element.get("width")) / 2,
            float(element.get("y")) + float(element.get("height")) / 2)


class DrawsTheLogLogPlot(unittest.TestCase):
    # (primitives, naive ms, accelerated ms) spread over two files, out of order, one naive
    # time zero and one missing: neither may stop the accelerated point.
    FIRST = [(1000, 24.0, 1.6), (10, 0.9, 0.6), (100, 3.1, 0.9)]
    SECOND = [(100000, 0, 4.7), (10000, 230.0, 2.9), (50, None, 0.75)]

    def setUp(self):
        self.folder = tempfile.TemporaryDirectory()
        self.dir = self.folder.name
        self.files = [bench_file(self.dir, "a.bench.json", [scene(*p) for p in self.FIRST]),
                      bench_file(self.dir, "b.bench.json", [scene(*p) for p in self.SECOND])]
        self.output = os.path.join(self.dir, "plot.svg")

    def tearDown(self):
        self.folder.cleanup()

    def draw(self, *extra):
        result = run_plot(*self.files, "-o", self.output, *extra)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(result.stderr, "")
        return result, ET.parse(self.output).getroot()

    def test_points_follow_the_log_mapping_in_primitive_order(self):
        result, root = self.draw()
        points = sorted(self.FIRST + self.SECOND)
        area = root.find(f".//{SVG}rect[@id='plot-area']")
        self.assertIsNotNone(area, "no rect#plot-area")
        x0, y0 = float(area.get("x")), float(area.get("y"))
        width, height = float(area.get("width")), float(area.get("height"))

        # The ranges: the data rounded out to whole decades, computed here from the inputs.
        times = [ms for _, naive, fast in points for ms in (naive, fast) if ms]
        xmin = math.floor(math.log10(min(p for p, _, _ in points)))
        xmax = math.ceil(math.log10(max(p for p, _, _ in points)))
        ymin, ymax = math.floor(math.log10(min(times))), math.ceil(math.log10(max(times)))
        self.assertEqual((xmin, xmax, ymin, ymax), (1, 5, -1, 3))  # the fixture's own decades
        self.assertEqual([int(area.get(f"data-{a}-log10-{e}")) for a in "xy" for e in
                          ("min", "max")], [xmin, xmax, ymin, ymax])

        def expected(primitives, ms):
            return (x0 + (math.log10(primitives) - xmin) / (xmax - xmin) * width,
                    y0 + height - (math.log10(ms) - ymin) / (ymax - ymin) * height)

        for index, key in enumerate(("naive", "accelerated")):
            with self.subTest(series=key):
                group = root.find(f".//{SVG}g[@id='series-{key}']")
                self.assertIsNotNone(group, f"no g#series-{key}")
                markers = group.findall(f"./*[@class='point']")
                want = [(p, t[index]) for p, *t in points if t[index]]
                self.assertEqual([int(m.get("data-primitives")) for m in markers],
                                 [p for p, _ in want], "markers not in primitive order")
                self.assertEqual([float(m.get("data-ms")) for m in markers],
                                 [ms for _, ms in want])
                centres = [marker_centre(m) for m in markers]
                for (p, ms), (x, y) in zip(want, centres):
                    ex, ey = expected(p, ms)
                    self.assertAlmostEqual(x, ex, delta=TOLERANCE, msg=f"x of {p}")
                    self.assertAlmostEqual(y, ey, delta=TOLERANCE, msg=f"y of {p}")
                    self.assertTrue(x0 <= x <= x0 + width and y0 <= y <= y0 + height)
                line = group.find(f"./{SVG}polyline")
                self.assertIsNotNone(line, f"no polyline for {key}")
                vertices = [tuple(map(float, v.split(","))) for v in line.get("points").split()]
                self.assertEqual(len(vertices), len(centres))
                for v, c in zip(vertices, centres):
                    self.assertAlmostEqual(v[0], c[0], delta=TOLERANCE)
                    self.assertAlmostEqual(v[1], c[1], delta=TOLERANCE)
        self.assertNotEqual(root.find(f".//{SVG}g[@id='series-naive']").get("stroke"),
                            root.find(f".//{SVG}g[@id='series-accelerated']").get("stroke"))

        # stdout: one line per scene in primitive order, then the file written.
        lines = result.stdout.splitlines()
        self.assertEqual(len(lines), len(points) + 1)
        self.assertEqual([int(line.split()[0]) for line in lines[:-1]], [p for p, _, _ in points])
        self.assertIn("naive/accelerated 15x", lines[points.index((1000, 24.0, 1.6))])
        self.assertEqual(lines[-1], f"wrote {self.output}")

    def test_axes_legend_and_title(self):
        _, root = self.draw()
        texts = {"".join(t.itertext()).strip() for t in root.iter(SVG + "text")}
        for label in ("10", "100", "1k", "10k", "100k", "0.1", "1", "1000"):
            self.assertIn(label, texts)
        self.assertIn("primitives", texts)
        self.assertIn("frame time (ms)", texts)
        legend = root.find(f".//{SVG}g[@id='legend']")
        self.assertIsNotNone(legend, "no legend")
        legend_text = "".join(legend.itertext())
        self.assertIn("naive", legend_text)
        self.assertIn("accelerated", legend_text)
        title = "".join(root.find(f".//{SVG}text[@id='title']").itertext())
        self.assertIn("Test GPU", title)
        self.assertIn("1920x1080", title)
        self.assertNotIn("mixed", title)

    def test_title_says_mixed_and_can_be_given(self):
        self.files.append(bench_file(self.dir, "c.bench.json", [scene(20, 1.0, 0.7)],
                                     renderer="Other GPU", width=640, height=480))
        _, root = self.draw()
        title = "".join(root.find(f".//{SVG}text[@id='title']").itertext())
        self.assertIn("mixed renderers", title)
        self.assertIn("mixed sizes", title)
        _, root = self.draw("--title", "H100 <scaling> & more")
        self.assertEqual("".join(root.find(f".//{SVG}text[@id='title']").itertext()),
                         "H100 <scaling> & more")


class FailsCleanly(unittest.TestCase):
    def setUp(self):
        self.folder = tempfile.TemporaryDirectory()
        self.dir = self.folder.name
        self.output = os.path.join(self.dir, "plot.svg")
        self.good = bench_file(self.dir, "good.bench.json", [scene(10, 1.0, 0.5)])

    def tearDown(self):
        self.folder.cleanup()

    def assert_fails(self, path, *words):
        before = set(os.listdir(self.dir))
        result = run_plot(self.good, path, "-o", self.output)
        self.assertEqual(result.returncode, 1, result.stdout + result.stderr)
        lines = result.stderr.splitlines()
        self.assertEqual(len(lines), 1, result.stderr)
        self.assertTrue(lines[0].startswith("plot.py: "), lines[0])
        for word in (path, *words):
            self.assertIn(word, lines[0])
        self.assertFalse(os.path.exists(self.output), "an output file was left")
        self.assertEqual(set(os.listdir(self.dir)), before, "a temporary file was left")

    def write(self, name, text):
        path = os.path.join(self.dir, name)
        with open(path, "w") as f:
            f.write(text)
        return path

    def test_missing_file(self):
        self.assert_fails(os.path.join(self.dir, "absent.bench.json"), "no such file")

    def test_invalid_json(self):
        self.assert_fails(self.write("bad.bench.json", '{"scenes": [ {"primitives": 1,'),
                          "invalid JSON")

    def test_scene_without_primitives(self):
        bad = scene(10, 1.0, 0.5)
        del bad["primitives"]
        self.assert_fails(bench_file(self.dir, "old.bench.json", [scene(5, 1, 1), bad]),
                          "scene 2", '"primitives"')

    def test_scene_without_accelerated_median(self):
        bad = scene(10, 1.0, 0.5)
        del bad["accelerated"]["median_ms"]
        self.assert_fails(bench_file(self.dir, "nofast.bench.json", [bad]), "median_ms")

    def test_no_data(self):
        empty = bench_file(self.dir, "empty.bench.json", [])
        before = set(os.listdir(self.dir))
        result = run_plot(empty, "-o", self.output)
        self.assertEqual(result.returncode, 1)
        self.assertEqual(len(result.stderr.splitlines()), 1, result.stderr)
        self.assertTrue(result.stderr.startswith("plot.py: "))
        self.assertIn(empty, result.stderr)
        self.assertFalse(os.path.exists(self.output))
        self.assertEqual(set(os.listdir(self.dir)), before)


if __name__ == "__main__":
    unittest.main()
