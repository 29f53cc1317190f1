"""Curve fitting for the PDF and SVG (curves.py): lines and cubics within the tolerance both
ways, corners sharp, straight runs straight, deterministic; and the outputs that carry them,
opened and rendered by qpdf, poppler and librsvg like the polylines they replace."""

from __future__ import annotations

import math
import subprocess

import numpy as np
import pytest
import shapely
from conftest import need_tool
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import LinearRing, LineString, Point, box

from papercut_compiler.curves import CORNER_ANGLE, TOLERANCE, fit, fit_paths
from papercut_compiler.devices.settings import Machine
from papercut_compiler.emit import Job, pdf, svg
from papercut_compiler.plan import plan_cuts
from papercut_compiler.regions import as_region

PER_SEGMENT = 256


def circle(n, r=5.0, c=(50.0, 40.0), phase=0.0):
    t = phase + np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([c[0] + r * np.cos(t), c[1] + r * np.sin(t)])


def distances(points, closed, f, p=0):
    """(farthest point of the fitted curve from the polyline, farthest vertex from the curve).

    The curve is sampled densely; a vertex is measured against the polyline through those
    samples, which strays from the curve by at most max|B''| / (8 n^2): that bound is returned
    too, to be allowed for."""
    poly = LinearRing(points) if closed else LineString(points)
    dense = f.sample(p, PER_SEGMENT)
    to_poly = shapely.distance(shapely.points(dense), poly).max()
    if len(dense) < 2:
        return to_poly, 0.0, 0.0
    b = f.bezier(p)
    acc = (
        6
        * np.maximum(
            np.hypot(*(b[:, 0] - 2 * b[:, 1] + b[:, 2]).T),
            np.hypot(*(b[:, 1] - 2 * b[:, 2] + b[:, 3]).T),
        ).max()
    )
    to_curve = shapely.distance(shapely.points(points), LineString(dense)).max()
    return to_poly, to_curve, acc / (8 * PER_SEGMENT**2)


def assert_within(points, closed, f, tol=TOLERANCE, p=0):
    to_poly, to_curve, slack = distances(points, closed, f, p)
    assert to_poly <= tol, f"the curve strays {to_poly:.5f} mm from the polyline"
    assert to_curve <= tol + slack, f"a vertex is {to_curve:.5f} mm from the curve"


def segment_angles(f, p=0):
    """The angle (degrees) between the end tangent of each segment and the start tangent of the
    next, round a closed path."""
    b = f.bezier(p)
    out_t = b[:, 1] - b[:, 0]
    in_t = b[:, 3] - b[:, 2]
    a0, a1 = in_t, np.roll(out_t, -1, axis=0)
    cos = (a0 * a1).sum(axis=1) / (np.hypot(*a0.T) * np.hypot(*a1.T))
    return np.degrees(np.arccos(np.clip(cos, -1, 1)))


# --- the fitter ------------------------------------------------------------------------


@pytest.mark.parametrize("n", [64, 128, 256, 512])
def test_a_sampled_circle_is_a_few_cubics_within_the_tolerance(n):
    pts = circle(n)
    f = fit(pts)
    assert f.cubic.all() and 3 <= f.segments <= 6, (f.segments, f.cubic)
    assert_within(pts, True, f)
    # tangent-continuous all round, the start included
    assert segment_angles(f).max() < 0.5
    assert np.array_equal(f.starts[0], pts[0]) and np.array_equal(f.ctrl[-1, 2], pts[0])


def test_a_large_circle_sampled_finely_is_still_few_cubics():
    pts = circle(4000, r=60.0)
    f = fit(pts)
    assert f.cubic.all() and f.segments <= 12
    assert_within(pts, True, f)


def test_a_square_stays_four_lines_with_sharp_corners():
    sq = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], dtype=float)
    f = fit(sq)
    assert f.segments == 4 and not f.cubic.any()
    assert np.array_equal(f.ctrl[:, 2], np.roll(sq, -1, axis=0))
    # extra collinear vertices (as booleans leave them) are merged into the sides
    dense = np.array(LinearRing(sq).segmentize(0.7).coords)[:-1]
    f = fit(dense)
    assert f.segments == 4 and not f.cubic.any()


def test_a_rounded_rectangle_is_lines_and_quarter_curves():
    rr = box(0, 0, 80, 40).buffer(-5).buffer(5, quad_segs=64)
    pts = np.array(rr.exterior.coords)[:-1]
    f = fit(pts)
    assert (~f.cubic).sum() == 4  # the four sides
    assert 4 <= f.cubic.sum() <= 8  # the corners, one or two cubics each
    sides = f.ctrl[~f.cubic, 2]
    assert_within(pts, True, f)
    # the curves leave the sides along them: no kink anywhere
    assert segment_angles(f).max() < 1.0, segment_angles(f)
    lengths = np.hypot(*(sides - np.roll(f.ctrl[:, 2], 1, axis=0)[~f.cubic]).T)
    assert sorted(np.round(lengths, 6)) == [30.0, 30.0, 70.0, 70.0]


def test_corners_of_a_shape_with_curved_sides_stay_sharp():
    # a lens: two arcs of 120 degrees meeting at two corners where the outline turns by 60
    a = Point(0, 0).buffer(10, quad_segs=128)
    b = Point(10, 0).buffer(10, quad_segs=128)
    pts = np.array(a.intersection(b).exterior.coords)[:-1]
    f = fit(pts)
    assert f.cubic.all()
    assert_within(pts, True, f)
    kinks = segment_angles(f)
    corners = kinks > 30
    assert corners.sum() == 2 and (np.abs(kinks[corners] - 60) < 2).all()
    assert (kinks[~corners] < 0.5).all()


def test_a_tiny_zigzag_does_not_explode():
    rng = np.random.default_rng(5)
    base = circle(400, r=10.0)
    normal = (base - [50.0, 40.0]) / 10.0
    zig = base + normal * 0.003 * np.where(np.arange(400) % 2, 1, -1)[:, None]
    f = fit(zig)
    assert f.segments <= 20  # within the tolerance the zigzag is a circle: a few cubics
    assert_within(zig, True, f)
    noisy = base + rng.normal(0, 0.02, base.shape)  # coarser than the tolerance: lines mostly
    f = fit(noisy)
    assert f.segments <= len(noisy)
    assert_within(noisy, True, f)


def test_a_regular_polygon_below_the_corner_angle_keeps_its_vertices():
    # a 12-gon turns 30 degrees per vertex, under the corner angle, but no curve passes them
    pts = circle(12, r=20.0)
    assert math.radians(30) < CORNER_ANGLE
    f = fit(pts)
    assert f.segments == 12 and not f.cubic.any()


def test_open_paths_and_degenerate_ones():
    arc = circle(200, r=8.0)[:120]
    f = fit(arc, closed=False)
    assert f.cubic.all() and f.segments <= 4
    assert np.array_equal(f.ctrl[-1, 2], arc[-1])
    assert_within(arc, False, f)
    two = np.array([[0.0, 0.0], [3.0, 4.0]])
    f = fit(two, closed=False)
    assert f.segments == 1 and not f.cubic.any()
    # repeated points, and a closed path that repeats its start
    sq = np.array([[0, 0], [10, 0], [10, 0], [10, 10], [0, 10], [0, 0]], dtype=float)
    f = fit(sq)
    assert f.segments == 4 and not f.cubic.any()
    f = fit(np.array([[1.0, 2.0]]))
    assert f.segments == 0 and np.array_equal(f.starts[0], [1.0, 2.0])
    with pytest.raises(ValueError):
        fit(circle(10), tolerance=0)
    for bad in (np.nan, np.inf):
        pts = circle(10)
        pts[3, 1] = bad
        with pytest.raises(ValueError, match="finite"):
            fit(pts)


def test_no_paths_fit_to_an_empty_fit():
    """No paths (a ValueError from numpy's broadcasting before: each path's first vertex was
    counted from a leading 0 that stayed when there were no paths)."""
    f = fit_paths([], [])
    assert len(f) == 0 and f.segments == 0 and f.offsets.tolist() == [0]
    assert f.starts.shape == (0, 2) and f.ctrl.shape == (0, 3, 2) and f.cubic.shape == (0,)


def test_fitting_is_deterministic_and_independent_of_the_batch():
    rng = np.random.default_rng(1)
    paths = [
        circle(
            int(rng.integers(40, 400)), r=float(rng.uniform(1, 30)), phase=float(rng.uniform(0, 6))
        )
        for _ in range(30)
    ]
    paths.append(np.array(box(0, 0, 80, 40).buffer(3, quad_segs=32).exterior.coords)[:-1])
    closed = [True] * len(paths)
    a, b = fit_paths(paths, closed), fit_paths(paths, closed)
    for name in ("starts", "closed", "offsets", "cubic", "ctrl"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    # a path comes out the same, bit for bit, on its own as among others
    for p in (0, 7, len(paths) - 1):
        alone = fit(paths[p])
        assert np.array_equal(alone.bezier(0), a.bezier(p))


# --- properties --------------------------------------------------------------------------


@st.composite
def fourier_rings(draw):
    """Smooth-ish closed rings: a radius with a few random harmonics, sampled finely or not."""
    r0 = draw(st.floats(1.0, 40.0))
    k = draw(st.integers(1, 6))
    amps = [draw(st.floats(0.0, 0.25 / (h + 1))) * r0 for h in range(k)]
    phases = [draw(st.floats(0.0, 2 * math.pi)) for _ in range(k)]
    n = draw(st.integers(16, 600))
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = r0 + sum(
        a * np.cos((h + 2) * t + p) for h, (a, p) in enumerate(zip(amps, phases, strict=True))
    )
    return np.column_stack([100 + r * np.cos(t), 100 + r * np.sin(t)])


@st.composite
def random_polygons(draw):
    """Star-shaped polygons with random radii: corners, short and long edges, near-collinear
    runs."""
    n = draw(st.integers(3, 60))
    angles = np.sort(
        np.array(draw(st.lists(st.floats(0, 2 * math.pi), min_size=n, max_size=n, unique=True)))
    )
    radii = np.array(draw(st.lists(st.floats(1.0, 30.0), min_size=n, max_size=n)))
    return np.column_stack([50 + radii * np.cos(angles), 50 + radii * np.sin(angles)])


PROPERTY = settings(
    derandomize=True, max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)


@PROPERTY
@given(fourier_rings(), st.sampled_from([0.002, 0.01, 0.05]))
def test_smooth_rings_fit_within_the_tolerance_both_ways(pts, tol):
    f = fit(pts, tolerance=tol)
    assert 1 <= f.segments <= len(pts)
    assert_within(pts, True, f, tol)


@PROPERTY
@given(random_polygons())
def test_polygons_fit_within_the_tolerance_both_ways(pts):
    if not LinearRing(pts).is_simple or len(np.unique(pts, axis=0)) < 3:
        return
    f = fit(pts)
    assert f.segments <= len(pts)
    assert_within(pts, True, f)


@PROPERTY
@given(fourier_rings(), st.integers(0, 500), st.integers(3, 400))
def test_open_runs_fit_within_the_tolerance_both_ways(pts, start, length):
    run = np.roll(pts, -start, axis=0)[: min(length, len(pts))]
    f = fit(run, closed=False)
    assert_within(run, False, f)


# --- the outputs -------------------------------------------------------------------------


def design():
    """Paper with holes of every kind: circles large and small, a rounded slot, a star, a lens,
    an ellipse, a square; flattened finely, as the fitter's tolerance asks."""
    paper = box(10, 10, 170, 110).buffer(6, quad_segs=48)
    star = [
        (140 + r * math.cos(i * math.pi / 5), 95 + r * math.sin(i * math.pi / 5))
        for i, r in enumerate([14, 6] * 5)
    ]
    holes = [
        Point(30, 35).buffer(14, quad_segs=160),
        Point(62, 25).buffer(2.5, quad_segs=24),
        box(80, 18, 150, 30).buffer(5, quad_segs=40),
        Point(25, 85)
        .buffer(15, quad_segs=128)
        .intersection(Point(40, 85).buffer(15, quad_segs=128)),
        shapely.affinity.scale(Point(80, 80).buffer(1, quad_segs=128), 20, 10),
        box(125, 45, 150, 70),
        shapely.Polygon(star),
    ]
    for h in holes:
        paper = paper.difference(h)
    return as_region(paper)


@pytest.fixture(scope="module")
def job():
    region = design()
    sheet = (200.0, 130.0)
    machine = Machine()
    return Job("curves", region, plan_cuts(region, sheet, machine), sheet, machine)


def polyline_operators(cuts, scale=pdf.PT_PER_MM):
    """The PDF path of the cuts as the polylines they were (the emitter before curves)."""
    out = []
    for c in cuts:
        p = np.round(c.points * scale, 3)
        out.append(
            "%.3f %.3f m\n" % tuple(p[0])
            + "".join("%.3f %.3f l\n" % tuple(q) for q in p[1:])
            + "h\n"
        )
    return "".join(out)


def fill_pdf(ops: str, sheet) -> bytes:
    """A page with the path filled even-odd in black, nothing stroked: what a raster compares."""
    import io

    from reportlab.pdfgen.canvas import Canvas

    buf = io.BytesIO()
    canvas = Canvas(buf, pagesize=(sheet[0] * pdf.PT_PER_MM, sheet[1] * pdf.PT_PER_MM), invariant=1)
    canvas.setFillGray(0)
    canvas.addLiteral(ops + "f*\n")
    canvas.showPage()
    canvas.save()
    return buf.getvalue()


def render(tool_args, tmp_path, name):
    from skimage.io import imread

    subprocess.run(tool_args, check=True, capture_output=True)
    img = imread(tmp_path / f"{name}.png").astype(int)
    return (
        img
        if img.ndim == 2
        else img[..., :3].mean(axis=2)
        if img.shape[-1] == 3
        else 255 - img[..., 3]
    )


def test_the_pdf_has_curves_and_passes_qpdf_check(job, tmp_path):
    qpdf = need_tool("qpdf")
    data = pdf.emit(job)
    path = tmp_path / "c.pdf"
    path.write_bytes(data)
    result = subprocess.run([qpdf, "--check", str(path)], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "No syntax or stream encoding errors" in result.stdout
    ops = pdf.path_operators(job.plan.cuts)
    lines, curves = ops.count(" l\n"), ops.count(" c\n")
    vertices = sum(len(c.points) for c in job.plan.cuts)
    assert curves > 20 and lines + curves < vertices / 10
    assert ops.count(" m\n") == ops.count("h\n") == len(job.plan.cuts)
    assert pdf.emit(job) == data  # reproducible


def test_the_pdf_renders_like_the_polylines(job, tmp_path):
    pdftoppm = need_tool("pdftoppm")
    images = []
    for name, ops in (
        ("poly", polyline_operators(job.plan.cuts)),
        ("curve", pdf.path_operators(job.plan.cuts)),
    ):
        (tmp_path / f"{name}.pdf").write_bytes(fill_pdf(ops, job.sheet))
        args = [
            pdftoppm,
            "-r",
            "150",
            "-gray",
            "-png",
            "-singlefile",
            str(tmp_path / f"{name}.pdf"),
            str(tmp_path / name),
        ]
        images.append(render(args, tmp_path, name))
    a, b = images
    assert a.shape == b.shape and (a < 128).mean() > 0.3
    # 0.01 mm is 0.06 px at 150 dpi, a few percent of an edge pixel's coverage; poppler's own
    # flattening of curves moves some edge pixels by up to a third (as much at 600 dpi: it is
    # in device space), so only a change of more than 0.4 px counts
    assert (np.abs(a - b) > 100).sum() <= 3


def svg_document(datas, sheet):
    w, h = sheet
    paths = "".join(f'<path d="{d}"/>' for d in datas)
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{w:g}mm" height="{h:g}mm" viewBox="0 0 {w:g} {h:g}">'
        f'<g fill="black" fill-rule="evenodd" stroke="none">{paths}</g></svg>'
    )


def test_the_svg_has_curves_and_renders_like_the_polylines(job, tmp_path):
    rsvg = need_tool("rsvg-convert")
    text = svg.emit(job).decode()
    cuts = job.plan.cuts
    assert text.count("<path ") == len(cuts) and 'id="cut1" data-role="hole"' in text
    assert text.count("C") > 20 and text.count("Z") == len(cuts)
    h = job.sheet[1]
    poly = ["M" + "L".join("%.4f %.4f" % (x, h - y) for x, y in c.points) + "Z" for c in cuts]
    curve = svg.path_datas([c.points for c in cuts], [c.closed for c in cuts], h)
    assert [svg.path_data(c.points, h, c.closed) for c in cuts[:3]] == curve[:3]
    assert all(f'd="{d}"' in text for d in curve)
    images = []
    for name, datas in (("poly", poly), ("curve", curve)):
        (tmp_path / f"{name}.svg").write_text(svg_document(datas, job.sheet))
        args = [
            rsvg,
            "-d",
            "150",
            "-p",
            "150",
            "-b",
            "white",
            "-o",
            str(tmp_path / f"{name}.png"),
            str(tmp_path / f"{name}.svg"),
        ]
        images.append(render(args, tmp_path, name))
    a, b = images
    assert a.shape == b.shape and (a < 128).mean() > 0.3
    assert (np.abs(a - b) > 40).sum() <= 3


def test_the_svg_read_back_is_the_fitted_curve(job):
    """svgelements (what the scene language parses path data with) reads the emitted curves
    back; sampled, they stay within the tolerance (and the rounding) of the polyline."""
    from svgelements import Close, CubicBezier, Line, Move, Path

    h = job.sheet[1]
    for cut in job.plan.cuts[:40]:
        d = svg.path_data(cut.points, h, cut.closed)
        pts = []
        for seg in Path(d):
            if isinstance(seg, CubicBezier):
                pts.extend(seg.point(t) for t in np.linspace(0, 1, 65)[1:])
            elif isinstance(seg, (Line, Close)):
                pts.append(seg.end)
            elif isinstance(seg, Move):
                pts.append(seg.end)
        xy = np.array([(p.x, h - p.y) for p in pts])
        dist = shapely.distance(shapely.points(xy), LinearRing(cut.points))
        assert dist.max() <= TOLERANCE + 1e-4


def test_a_build_fits_curves_to_the_scenes_tolerance(tmp_path):
    # The scene's chord tolerance flattened the outline; the curves may stray twice as far.
    import re

    from pypdf import PdfReader

    from papercut_compiler.pipeline import compile_scene

    counts = {}
    for tolerance in (0.005, 0.05):
        scene = tmp_path / f"t{tolerance}.yaml"
        scene.write_text(
            "version: 1\nname: t\nsheet: {width: 100mm, height: 100mm}\n"
            f"tolerance: {tolerance}\noutputs: [pdf, svg]\n"
            "nodes:\n  disc: {kind: circle, center: [50, 50], radius: 30}\n"
            "  hole: {kind: star, center: [50, 50], radius: 12, inner: 6, points: 5}\n"
            "design: {kind: difference, a: disc, b: hole}\n"
        )
        build = compile_scene(scene)
        stream = PdfReader(__import__("io").BytesIO(build.files[scene.stem + ".pdf"]))
        ops = stream.pages[0].get_contents().get_data().decode()
        svg = build.files[scene.stem + ".svg"].decode()
        counts[tolerance] = (len(re.findall(r" c\n", ops)), svg.count("C"))
        assert counts[tolerance][0] > 0 and counts[tolerance][1] == counts[tolerance][0]
    # a tighter tolerance flattens the circle finer and fits it with more, shorter cubics
    assert counts[0.005][0] > counts[0.05][0]


def one_by_one(f, fmt, closing, transform) -> list[str]:
    """Each fitted path formatted segment by segment with `%` (what the bulk writer replaces):
    a closed path's last line back to its start is left to the close."""
    out = []
    for p in range(len(f)):
        lo, hi = int(f.offsets[p]), int(f.offsets[p + 1])
        text = fmt[0] % tuple(transform(f.starts[p][None])[0])
        for s in range(lo, hi):
            if s == hi - 1 and f.closed[p] and not f.cubic[s]:
                break
            c = transform(f.ctrl[s])
            text += fmt[2] % tuple(c.ravel()) if f.cubic[s] else fmt[1] % tuple(c[2])
        out.append(text + (closing if f.closed[p] else ""))
    return out


def test_the_bulk_path_text_is_the_segments_formatted_one_by_one(job):
    cuts = job.plan.cuts
    paths = [c.points for c in cuts] + [circle(40)[:25]]  # and an open path
    f = fit_paths(paths, [c.closed for c in cuts] + [False])
    h = job.sheet[1]
    want = one_by_one(
        f, ("%.3f %.3f m\n", "%.3f %.3f l\n", "%.3f %.3f %.3f %.3f %.3f %.3f c\n"), "h\n",
        lambda xy: np.round(xy * pdf.PT_PER_MM, 3) + 0.0,
    )
    assert pdf._operators(f, pdf.PT_PER_MM) == "".join(want)
    want = one_by_one(
        f, ("M%.4f %.4f", "L%.4f %.4f", "C%.4f %.4f %.4f %.4f %.4f %.4f"), "Z",
        lambda xy: np.round(np.column_stack([xy[:, 0], h - xy[:, 1]]), 4) + 0.0,
    )
    assert svg._datas(f, h) == want
    assert f.cubic.any() and (~f.cubic).any() and not f.closed[-1]
