"""A lattice clipped to a window keeps the window's outline as its rim (issue 13): the cell of a
sliver that the clip's edge leaves joins the neighbour it shares the longest edge with, instead
of the sliver staying paper, so no patch of paper wider than a bar is left inside the rim (the
moon window's lower edge followed the tiles; the hexagon window was ragged cells)."""

from __future__ import annotations

import textwrap

import pytest
from shapely.geometry import Point, Polygon

from papercut_compiler.context import Sheet
from papercut_compiler.manufacture.rules import check_manufacturable
from papercut_compiler.pipeline import check_scene, evaluate_scene

MOON = ("{kind: circle, center: [55, 155], radius: 42}", Point(55, 155).buffer(42, quad_segs=64))
HEXAGON = (
    "{kind: polygon, sides: 6, center: [55, 55], radius: 44, angle: 30}",
    None,  # the window as the compiler makes it (see _window)
)
CASES = {
    "moon": (MOON, "{kind: tiling, type: IH41, edges: [[[0.3, 0.25]], [[0.3, 0.25]]], cell: 13mm, "
             "line: 1.4mm, border: 2.5mm, clip: window, as: holes, rim: %s}", 1.4),
    "hexagon": (HEXAGON, "{kind: tiling, preset: turtle-shell, cell: 9mm, line: 1.6mm, "
                "border: 2.5mm, clip: window, as: holes, rim: %s}", 1.6),
}


def _evaluate(tmp_path, case: str, rim: bool):
    (window, _), lattice, _ = CASES[case]
    scene = tmp_path / f"{case}-{rim}.yaml"
    scene.write_text(
        textwrap.dedent(f"""\
        version: 1
        name: rim
        sheet: {{width: 210mm, height: 210mm, margin: 8mm}}
        nodes:
          window: {window}
          lattice: {lattice % str(rim).lower()}
        design: {{kind: intersect, a: {{kind: rectangle, size: [194, 194]}}, b: lattice}}
        """)
    )
    loaded, graph = check_scene(scene)
    region, values, _ = evaluate_scene(loaded, graph)
    return region.holes(), values[("nodes", "window")].polygon


def _stray_paper(holes, window: Polygon, line: float, border: float = 2.5) -> float:
    """Paper inside the rim that no bar accounts for: the window less its rim, less the holes
    grown by (a little more than) half a bar, which covers the bars and their junctions."""
    inner = window.buffer(-border, join_style="mitre")
    return inner.difference(holes.buffer(line * 0.75, quad_segs=4)).area


@pytest.mark.parametrize("case", sorted(CASES))
def test_the_rim_follows_the_window_not_the_cells(tmp_path, case):
    line = CASES[case][2]
    holes, window = _evaluate(tmp_path, case, True)
    old_holes, _ = _evaluate(tmp_path, case, False)
    without = _stray_paper(old_holes, window, line)
    assert without > 10.0  # slivers left as paper: patches inside the rim
    assert _stray_paper(holes, window, line) < 0.05 * without
    assert len(holes.geoms) <= len(old_holes.geoms)  # joined, never split


ICE_RAY = (
    "{kind: polygon, sides: 4, center: [105, 105], radius: 45}",
    "{kind: tiling, preset: ice-ray, cell: 12mm, line: 1.3mm, border: 2.5mm, clip: window, "
    "as: holes, rim: %s}",
)


def _ice_ray(tmp_path, rim: bool):
    window, lattice = ICE_RAY
    scene = tmp_path / f"ice-{rim}.yaml"
    scene.write_text(
        textwrap.dedent(f"""\
        version: 1
        name: rim
        sheet: {{width: 210mm, height: 210mm, margin: 8mm}}
        material: {{min_bridge: 0.8mm, min_hole: 0.8mm}}
        nodes:
          window: {window}
          lattice: {lattice % str(rim).lower()}
        design: {{kind: intersect, a: {{kind: rectangle, size: [194, 194]}}, b: lattice}}
        """)
    )
    loaded, graph = check_scene(scene)
    region, values, _ = evaluate_scene(loaded, graph)
    return loaded, region


def _corner_faults(holes, min_hole: float = 0.8, reach: float = 6.0) -> list[tuple]:
    """Per corner of the square (on its corner, 45 mm from (105, 105)), what is wrong within
    `reach` of the rim's corner: more than one hole, or hole narrower than min_hole there (what
    an opening by min_hole/2 takes away, beyond the rounding of a right angle)."""
    faults = []
    r = min_hole / 2
    for x, y in [(105, 150 - 2.5 * 2**0.5), (60 + 2.5 * 2**0.5, 105), (105, 60 + 2.5 * 2**0.5),
                 (150 - 2.5 * 2**0.5, 105)]:
        zone = Point(x, y).buffer(reach)
        there = [h for h in holes.geoms if h.intersects(zone)]
        if len(there) != 1:
            faults.append(((x, y), f"{len(there)} holes"))
        for h in there:
            thin = h.difference(h.buffer(-r, quad_segs=16).buffer(r, quad_segs=16)).intersection(zone)
            if thin.area > 2 * r * r * (1 - 3.1416 / 4):  # a right angle's rounding is r²(1 - π/4)
                faults.append(((x, y), f"{thin.area:.3f} mm² narrower than {min_hole} mm"))
    return faults


def test_the_ice_ray_window_keeps_its_corners(tmp_path):
    """Each corner of the square is one hole's corner, nowhere narrower than min_hole; without
    the rim the cells that the corner cuts leave a thin hole (or two) running into it."""
    loaded, region = _ice_ray(tmp_path, True)
    assert _corner_faults(region.holes()) == []
    assert _corner_faults(_ice_ray(tmp_path, False)[1].holes()) != []
    found = check_manufacturable(region, loaded.scene.material, Sheet(210, 210, 8), tolerance=0.05)
    assert found == []
