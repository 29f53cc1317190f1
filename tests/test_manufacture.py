"""Manufacturability rules: hand-made designs with one known violation each, found at the right
place with the right width; designs without one pass; severities and limits are settings."""

from __future__ import annotations

import math
import re

import pytest
import shapely
from shapely.geometry import Point, Polygon, box

from papercut_compiler.context import Sheet
from papercut_compiler.manufacture.repair import repair
from papercut_compiler.manufacture.rules import check_manufacturable
from papercut_compiler.manufacture.settings import Material
from papercut_compiler.manufacture.violation import has_errors
from papercut_compiler.regions import as_region

SHEET = Sheet(100, 100, 0)
MATERIAL = Material()  # bridge 0.5, hole 0.6, strip 0.4, web 0.5


def violations(geom, material=MATERIAL, sheet=SHEET):
    return check_manufacturable(as_region(geom), material, sheet)


def neck(width: float, length: float = 4.0):
    """Two 10 mm squares joined by a straight neck, centred at (25, 15) + length/2."""
    return shapely.union_all(
        [
            box(10, 10, 20, 20),
            box(20, 15 - width / 2, 20 + length, 15 + width / 2),
            box(20 + length, 10, 30 + length, 20),
        ]
    )


# (name, design, rule, kind, width, where: box that must hold the location)
CASES = [
    ("thin neck", neck(0.2), "bridge", "neck", 0.2, (20, 14.8, 24, 15.2)),
    (
        "neck between notches",
        shapely.union_all(
            [
                box(10, 10, 14, 20),
                Polygon([(14, 10), (18, 14.9), (22, 10), (22, 20), (18, 15.1), (14, 20)]),
            ]
        ),
        "bridge",
        "neck",
        0.2,
        (17.9, 14.9, 18.1, 15.1),
    ),
    (
        "corner contact",
        Polygon(
            [(10, 10), (30, 10), (30, 30), (10, 30)],
            [[(12, 12), (20, 12), (20, 20), (12, 20)], [(20, 20), (28, 20), (28, 28), (20, 28)]],
        ),
        "point_contact",
        "contact",
        0.0,
        (19.99, 19.99, 20.01, 20.01),
    ),
    (
        "hole touching the outline",
        Polygon([(10, 10), (30, 10), (30, 30), (10, 30)], [[(10, 20), (15, 17), (15, 23)]]),
        "point_contact",
        "contact",
        0.0,
        (9.99, 19.99, 10.01, 20.01),
    ),
    (
        "tiny hole",
        box(10, 10, 30, 30).difference(Point(20, 22).buffer(0.2)),
        "hole",
        "small_hole",
        0.4,
        (19.9, 21.9, 20.1, 22.1),
    ),
    (
        "thin slot",
        box(10, 10, 30, 30).difference(box(15, 20, 25, 20.3)),
        "hole",
        "small_hole",
        0.3,
        (15, 20, 25, 20.3),
    ),
    (
        "slit of a larger hole",
        box(10, 10, 30, 30).difference(box(15, 15, 20, 20).union(box(20, 17.4, 25, 17.6))),
        "hole",
        "slit",
        0.2,
        (20, 17.4, 25, 17.6),
    ),
    (
        "hole near the sheet edge",
        box(0, 0, 100, 100).difference(box(0.3, 40, 5, 60)),
        "web",
        "edge",
        0.3,
        (0, 40, 0.3, 60),
    ),
    (
        "holes too close",
        box(10, 10, 90, 90)
        .difference(Point(30, 50).buffer(3))
        .difference(Point(36.3, 50).buffer(3)),
        "web",
        "holes",
        0.3,
        (33, 49.9, 33.3, 50.1),
    ),
    (
        "tendril",
        box(10, 10, 30, 30).union(box(30, 15, 36, 15.2)),
        "strip",
        "tendril",
        0.2,
        (30, 15, 36, 15.2),
    ),
    (
        "thin spot in a loop",
        box(10, 10, 40, 40).difference(box(10.25, 15, 35, 35)),
        "strip",
        "loop",
        0.25,
        (10, 15, 10.25, 35),
    ),
]


@pytest.mark.parametrize("name, design, rule, kind, width, where", CASES, ids=[c[0] for c in CASES])
def test_one_known_violation_found_in_place(name, design, rule, kind, width, where):
    found = violations(design)
    assert [(v.rule, v.kind) for v in found] == [(rule, kind)], [v.text() for v in found]
    v = found[0]
    assert v.width == pytest.approx(width, abs=0.01)
    x0, y0, x1, y1 = where
    assert x0 - 0.01 <= v.location[0] <= x1 + 0.01 and y0 - 0.01 <= v.location[1] <= y1 + 0.01
    assert v.severity == "error" and v.limit == MATERIAL.limit_of(rule)
    bx0, by0, bx1, by1 = v.bbox
    assert bx0 <= v.location[0] + 1e-6 and v.location[0] <= bx1 + 1e-6


@pytest.mark.parametrize("width", [0.1, 0.3, 0.45])
def test_neck_width_is_measured(width):
    (v,) = violations(neck(width))
    assert v.rule == "bridge" and v.width == pytest.approx(width, abs=0.005)


def test_wide_neck_and_plain_shapes_pass():
    assert violations(neck(0.55)) == []
    assert violations(box(10, 10, 30, 30).difference(Point(20, 20).buffer(2))) == []
    assert violations(Point(50, 50).buffer(20)) == []


def test_sharp_corners_are_not_strips_but_needles_are():
    star = Polygon(
        [
            (
                50 + (20 if k % 2 == 0 else 8) * math.cos(math.pi / 2 + k * math.pi / 5),
                50 + (20 if k % 2 == 0 else 8) * math.sin(math.pi / 2 + k * math.pi / 5),
            )
            for k in range(10)
        ]
    )
    assert violations(star) == []
    needle = box(10, 10, 30, 30).union(Polygon([(30, 19), (45, 20), (30, 21)]))
    assert [v.rule for v in violations(needle)] == ["strip"]


def test_thin_webs_in_a_perforation_are_bridges():
    holes = [box(10.2 + 2 * k, 49, 12 + 2 * k, 51) for k in range(10)]
    design = box(10, 40, 30.2, 60).difference(shapely.union_all(holes))
    found = violations(design)
    assert {v.rule for v in found} == {"bridge"}
    assert len(found) == 11
    assert all(v.width == pytest.approx(0.2, abs=0.01) for v in found)


def test_severity_downgrades_and_turns_off():
    design = (
        box(10, 10, 90, 90)
        .difference(Point(30, 50).buffer(3))
        .difference(Point(36.3, 50).buffer(3))
    )
    (v,) = violations(design, Material(severity={"web": "warning"}))
    assert v.severity == "warning" and not has_errors([v])
    # with webs off, the same thin paper is a strip... unless that is off too
    assert [v.rule for v in violations(design, Material(severity={"web": "off"}))] == ["strip"]
    assert violations(design, Material(severity={"web": "off", "strip": "off"})) == []
    assert violations(design, Material(min_web=0.2, min_strip=0.2)) == []


def test_downgraded_for_a_command_line_option():
    m = Material(severity={"hole": "off"}).downgraded(["all"])
    assert [m.severity_of(r) for r in ("bridge", "strip", "hole", "web")] == [
        "warning",
        "warning",
        "off",
        "warning",
    ]
    assert Material().downgraded(["web"]).severity_of("bridge") == "error"
    with pytest.raises(ValueError, match="unknown rule"):
        Material().downgraded(["bridges"])
    with pytest.raises(ValueError, match="always errors"):
        Material().downgraded(["point_contact"])


def test_profile_defaults_fill_only_what_the_scene_left_unset():
    from papercut_compiler.manufacture.settings import TOOL_DEFAULTS

    m = Material.model_validate({"min_bridge": "1mm"}).with_defaults(TOOL_DEFAULTS["laser"])
    assert (m.min_bridge, m.min_hole, m.min_strip, m.min_web) == (1.0, 0.2, 0.25, 0.3)
    assert Material().with_defaults(TOOL_DEFAULTS["knife"]) == Material()


def test_point_contacts_cannot_be_downgraded():
    with pytest.raises(ValueError):
        Material(severity={"point_contact": "warning"})
    assert Material().severity_of("point_contact") == "error"


def test_material_accepts_units_and_rejects_unknown_keys():
    m = Material.model_validate({"min_bridge": "1mm", "min_web": "0.05in", "repair": True})
    assert m.min_bridge == 1.0 and m.min_web == pytest.approx(1.27) and m.repair
    with pytest.raises(ValueError):
        Material.model_validate({"min_brige": 1})


def test_each_rule_reports_once_per_place():
    found = violations(neck(0.1))  # also thinner than min_strip: reported once, as a bridge
    assert [v.rule for v in found] == ["bridge"]


def test_manifold_backend_agrees():
    design = (
        box(10, 10, 30, 30)
        .difference(Point(15, 20).buffer(4.9))
        .difference(Point(25, 20).buffer(4.9))
    )
    a = check_manufacturable(as_region(design), MATERIAL, SHEET, backend="shapely")
    b = check_manufacturable(as_region(design), MATERIAL, SHEET, backend="manifold")
    assert [(v.rule, round(v.width, 2)) for v in a] == [(v.rule, round(v.width, 2)) for v in b]
    assert len(a) == 3


def test_results_are_deterministic():
    design = (
        box(10, 10, 30, 30)
        .difference(Point(15, 20).buffer(4.9))
        .difference(Point(25, 20).buffer(4.9))
    )
    runs = [[v.to_json() for v in violations(design)] for _ in range(2)]
    assert runs[0] == runs[1]


def horse(mm_per_pixel: float):
    """The silhouette of skimage's horse, traced at `mm_per_pixel`: legs, a tail and a slit."""
    from functools import reduce

    import numpy as np
    from skimage import data, measure

    image = ~data.horse()
    rings = [
        Polygon(np.c_[c[:, 1] * mm_per_pixel + 5, (image.shape[0] - c[:, 0]) * mm_per_pixel + 5])
        for c in measure.find_contours(image.astype(float), 0.5)
        if len(c) > 3
    ]
    return as_region(reduce(lambda a, b: a.symmetric_difference(b), rings))


def test_a_traced_image_is_measured_consistently():
    region = horse(0.1)  # 40 x 30 mm: legs about 1 mm wide
    material = Material(min_bridge=1.5, min_strip=1.2)
    found = check_manufacturable(region, material, Sheet(50, 45, 2))
    rules = [v.rule for v in found]
    assert "bridge" in rules and "strip" in rules and "hole" in rules
    x0, y0, x1, y1 = region.polygon.bounds
    for v in found:
        assert 0 <= v.width < v.limit, v.text()
        assert x0 - v.limit <= v.location[0] <= x1 + v.limit
        assert y0 - v.limit <= v.location[1] <= y1 + v.limit
    # at three times the size only the ears and the end of the tail are too thin
    bigger = horse(0.3)
    found = check_manufacturable(bigger, material, Sheet(130, 110, 2))
    assert {v.rule for v in found} <= {"strip", "hole"} and len(found) <= 6
    fixed, changes = repair(bigger, material, Sheet(130, 110, 2))
    assert changes and check_manufacturable(fixed, material, Sheet(130, 110, 2)) == []


def test_a_width_just_under_the_limit_reads_as_under_it():
    from papercut_compiler.manufacture.violation import mm

    assert mm(0.30, 0.5) == "0.30"  # plain cases keep two decimals
    assert mm(0.4974, 0.5) == "0.497"  # not 0.50, which reads as no violation
    assert mm(0.49996, 0.5) == "0.49996"
    assert mm(0.4999999, 0.5) == "0.499999"  # rounded down, never up to the limit
    assert mm(0.5, 0.5) == "0.500000"
    (v,) = violations(neck(0.4974), Material(min_bridge=0.5))
    assert (
        v.rule == "bridge"
        and "bridge 0.497 mm wide" in v.text()
        and "(min_bridge 0.5 mm)" in v.text()
    )
    designs = [
        box(10, 10, 30, 30).difference(Point(20, 20).buffer(0.2985)),  # a hole 0.597 mm wide
        box(10, 10, 90, 90)
        .difference(Point(30, 50).buffer(3))
        .difference(Point(36.4985, 50).buffer(3)),  # two holes 0.4985 mm apart
    ]
    for design in designs:
        (v,) = violations(design)
        width, limit = re.search(
            r"([\d.]+) mm (?:wide|apart).*\(min_\w+ ([\d.]+) mm\)", v.text()
        ).groups()
        assert len(width) > 4 and float(width) < float(limit), v.text()


def _distinct_one_by_one(found):
    """rules._distinct as first written: every violation against every kept one."""
    from papercut_compiler.manufacture.rules import _PAPER, RULES, _same_place

    kept = []
    for v in found:
        family = _PAPER if v.rule in _PAPER else ("point_contact",)
        if any(_same_place(v, k) for k in kept if k.rule in family):
            continue
        kept.append(v)
    order = {r: i for i, r in enumerate(RULES)}
    kept.sort(key=lambda v: (order[v.rule], round(v.location[1], 4), round(v.location[0], 4)))
    return kept


def test_distinct_keeps_what_comparing_every_pair_keeps():
    import random

    from papercut_compiler.manufacture.rules import _distinct
    from papercut_compiler.manufacture.settings import RULES
    from papercut_compiler.manufacture.violation import Violation

    rng = random.Random(5)
    for _ in range(60):
        found = []
        for _ in range(rng.randint(0, 80)):
            x, y = rng.uniform(0, 12), rng.uniform(0, 12)
            w, h = rng.choice([0.0, rng.uniform(0, 2)]), rng.choice([0.0, rng.uniform(0, 2)])
            limit = rng.choice([0.3, 0.5, 0.8])
            part = rng.choice([None, box(x - w, y - h, x + w / 3, y + h / 3)])
            at = (x + rng.uniform(-0.2, 0.2), y + rng.uniform(-0.2, 0.2))
            bbox = (min(x - w, at[0]), min(y - h, at[1]), max(x + w / 3, at[0]), max(y + h / 3, at[1]))
            found.append(
                Violation(rng.choice(RULES), 0.1, limit, at, bbox, "error", "m", geometry=part)
            )
        assert _distinct(found) == _distinct_one_by_one(found)
