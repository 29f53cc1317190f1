"""Bridges built at once (bridge/bulk.py): what the fast tests accept, the exact one-by-one
test accepts too, with the same paper; what they cannot vouch for is left to it."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from helpers import bridge_widths_ok, raster_pieces
from shapely.geometry import Point, box

from papercut_compiler.bridge.bulk import build_many
from papercut_compiler.bridge.candidates import Candidate, nearest_pairs
from papercut_compiler.bridge.paper import PaperIndex
from papercut_compiler.bridge.solve import Bridge, Options, _Builder, plan_bridges
from papercut_compiler.regions import polygons_of

OPTIONS = Options(width=1.0, clearance=0.6)


def lattice(rows: int = 6, cols: int = 7) -> list:
    """A frame holding a staggered lattice of round and square islands, 2 to 3 mm apart."""
    sheet = box(-6, -6, 10 * cols + 2, 9 * rows + 2)
    hole = box(-3, -3, 10 * cols - 1, 9 * rows - 1)
    islands = []
    for r in range(rows):
        for c in range(cols):
            x, y = 10 * c + 5 * (r % 2) + 0.5, 9 * r + 3
            islands.append(Point(x, y).buffer(3.5) if (r + c) % 2 else box(x - 3.2, y - 3.2, x + 3.2, y + 3.2))
    islands = [g.intersection(hole.buffer(-1.5)) for g in islands]
    return polygons_of(shapely.union_all([sheet.difference(hole), *islands]))


def test_what_the_fast_tests_accept_the_exact_test_accepts():
    pieces = lattice()
    index = PaperIndex(pieces)
    builder = _Builder(index, OPTIONS)
    cands = nearest_pairs(index, OPTIONS.width)
    got = build_many(builder, cands)
    accepted = [(c, g) for c, g in zip(cands, got, strict=True) if isinstance(g, Bridge)]
    refused = [(c, g) for c, g in zip(cands, got, strict=True) if isinstance(g, str)]
    assert len(accepted) > len(pieces)  # most of the neighbours' shortest lines
    assert refused  # some meet a round island's outline at a corner of a square one
    for c, g in accepted:
        exact = builder.build(c)  # nothing placed: each on its own
        assert not isinstance(exact, str), (c, exact)
        assert g.polygon.symmetric_difference(exact.polygon).area < 0.01 * exact.polygon.area
        assert g.area == pytest.approx(exact.area, rel=1e-3)
    for c, why in refused:  # for the same reason
        assert builder.build(c) == why


def test_a_bridge_out_of_a_notch_is_left_to_the_exact_test():
    # an island whose edge facing the frame has a notch 1.6 mm wide: a 1 mm bridge out of it
    # would leave 0.3 mm slits either side, narrower than the clearance
    sheet = box(0, 0, 40, 30).difference(box(5, 5, 35, 25))
    island = box(10, 10, 30, 22).difference(box(19.2, 20, 20.8, 22))
    index = PaperIndex(polygons_of(shapely.union_all([sheet, island])))
    builder = _Builder(index, OPTIONS)
    notch = Candidate(5.0, 1, 0, (20.0, 20.0), (20.0, 25.0))
    plain = Candidate(3.0, 1, 0, (13.0, 22.0), (13.0, 25.0))
    got = build_many(builder, [notch, plain])
    assert got[0] is None
    assert isinstance(got[1], Bridge) and got[1].length == pytest.approx(3.0)


def test_accepted_bridges_keep_clear_of_each_other():
    # two bridges from one island to the frame 0.4 mm apart (the clearance is 0.6): the
    # first is accepted, the second is left to the exact test; 6 mm apart, both are accepted
    sheet = box(0, 0, 40, 30).difference(box(5, 5, 35, 25))
    index = PaperIndex(polygons_of(shapely.union_all([sheet, box(10, 10, 30, 22)])))
    builder = _Builder(index, OPTIONS)

    def up(x: float) -> Candidate:
        return Candidate(3.0, 1, 0, (x, 22.0), (x, 25.0))

    near = build_many(builder, [up(13.0), up(14.4)])
    assert isinstance(near[0], Bridge) and near[1] is None
    assert all(isinstance(g, Bridge) for g in build_many(builder, [up(13.0), up(19.0)]))


def test_a_lattice_is_one_piece_with_a_bridge_an_island():
    pieces = lattice(8, 9)
    plan = plan_bridges(pieces, OPTIONS)
    assert not plan.stranded and len(plan.bridges) == len(pieces) - 1
    geom = plan.geometry()
    assert len(polygons_of(geom)) == 1 and raster_pieces(geom, 10.0) == 1
    assert bridge_widths_ok(geom, OPTIONS.width)
    assert all(np.isfinite(b.area) and b.area > 0 for b in plan.bridges)
