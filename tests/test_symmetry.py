"""Rosettes (cyclic and dihedral) and annuli: the result maps onto itself under its group."""

from __future__ import annotations

from pathlib import Path

import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely import affinity

from papercut_compiler import registry
from papercut_compiler.context import EvalContext, Sheet
from papercut_compiler.errors import DesignError
from papercut_compiler.regions import Pattern, Pieces, Region, as_pattern, as_pieces, as_region
from papercut_compiler.source import PositionMap
from papercut_compiler.symmetry import node as sym
from papercut_compiler.symmetry.geometry import annulus


def ready(*models) -> None:
    """Resolve the `Operand` annotation of these models (until the lead lists them in the table)."""
    node_union, operand = registry.node_types()
    for m in models:
        if not m.__pydantic_complete__:
            m.model_rebuild(_types_namespace={"Operand": operand, "Node": node_union})


ready(sym.Rosette, sym.Annuli)
C = (60.0, 50.0)


def ctx() -> EvalContext:
    return EvalContext(Sheet(120.0, 100.0, 5.0), 0.05, Path("."), PositionMap("t.yaml"))


def rosette(**fields) -> sym.Rosette:
    return sym.Rosette.model_validate({"kind": "rosette", "of": "x", "center": list(C), **fields})


def annuli(**fields) -> sym.Annuli:
    return sym.Annuli.model_validate({"kind": "annuli", "center": list(C), **fields})


# An asymmetric motif above the centre: a bent leaf, so no copy can match it by accident.
LEAF = shapely.Polygon([(60, 62), (63, 66), (62, 75), (59, 70), (58.5, 66)])


def same(a, b) -> bool:
    # Overlay snaps to a 0.1 um grid: allow that much along the outline, nothing more.
    return a.symmetric_difference(b).area < 1e-3 * max(a.length, 1.0)


def turn(g, degrees):
    return affinity.rotate(g, degrees, origin=C)


def flip(g, axis):
    return turn(affinity.scale(turn(g, -axis), 1.0, -1.0, origin=C), axis)


@settings(max_examples=25, deadline=None)
@given(st.integers(1, 13), st.sampled_from(["cyclic", "dihedral"]), st.floats(0, 360))
def test_rosette_maps_onto_itself(order, kind, axis):
    value = sym.rosette(rosette(order=order, symmetry=kind, axis=axis), ctx(), of=as_pieces(LEAF))
    g = value.geometry
    assert same(turn(g, 360.0 / order), g)
    if kind == "dihedral":
        assert same(flip(g, axis), g)
    if order > 1:
        # and not onto itself by a smaller turn: the order is exactly n
        assert not same(turn(g, 360.0 / order / 2), g)


def test_cyclic_is_not_mirror_symmetric():
    g = sym.rosette(rosette(order=5, symmetry="cyclic"), ctx(), of=as_pieces(LEAF)).geometry
    assert not same(flip(g, 90.0), g)


def test_copies_and_kinds_are_kept():
    cyc = sym.rosette(rosette(order=6, symmetry="cyclic"), ctx(), of=as_pieces(LEAF))
    assert isinstance(cyc, Pieces) and cyc.pieces == 6
    aside = affinity.translate(LEAF, 4.0, 0.0)  # clear of the mirror line: 12 separate holes
    holes = sym.rosette(rosette(order=6, symmetry="dihedral"), ctx(), of=as_pattern(aside))
    assert isinstance(holes, Pattern) and len(holes.geometry.geoms) == 12
    hub = as_region(shapely.Point(C).buffer(14).union(LEAF))
    assert isinstance(sym.rosette(rosette(order=8), ctx(), of=hub), Region)


def test_fold_keeps_only_the_wedge():
    # A bar across the centre, folded as paper folded into 8 wedges (D_4): a 4-armed cross.
    bar = as_pieces(shapely.box(40, 49, 80, 51))
    folded = sym.rosette(rosette(order=4, axis=0, fold=True), ctx(), of=bar).geometry
    cross = shapely.union_all([bar.geometry, turn(bar.geometry, 90)])
    assert same(folded, cross)
    # Folding cuts what lies outside the wedge: a motif wholly outside it vanishes.
    with pytest.raises(Exception, match="wedge"):
        sym.rosette(
            rosette(order=6, axis=0, fold=True), ctx(), of=as_pieces(shapely.box(55, 40, 58, 45))
        )


RINGS = [0, 10, 22, 34]


def _band_fills():
    centre = as_pattern(shapely.Polygon([(60, 53), (61.5, 57), (60, 58.5), (58.5, 57)]))
    petals = as_pattern(shapely.Point(60, 66).buffer(3.5))
    teeth = as_pattern(shapely.Polygon([(59, 73), (62, 73), (60.5, 81)]))
    return [centre, petals, teeth]


def test_annuli_keep_every_band_order():
    fields = {"radii": RINGS, "fills": ["a", "b", "c"], "orders": [6, 12, 24]}
    value = sym.annuli(annuli(**fields), ctx(), fills=_band_fills())
    assert isinstance(value, Region)
    g = value.geometry
    assert same(turn(g, 60.0), g) and same(flip(g, 90.0), g)
    # each band keeps its own order: the outer band alone has 24-fold symmetry
    band = g.intersection(annulus(C, 22.0, 40.0, 0.05, 48, 90.0))
    assert same(turn(band, 15.0), band)
    assert not same(turn(g, 15.0), g)
    # rims are paper: a ring at every band boundary survives
    for r in RINGS[1:-1]:
        assert g.contains(
            shapely.Point(C).buffer(r + 0.3).exterior.difference(shapely.Point(C).buffer(r - 0.3))
        )


def test_annuli_paper_fill_cuts_the_rest_of_its_band_away():
    spoke = as_pieces(shapely.box(59, 40, 61, 80))  # a bar through both rims: paper
    value = sym.annuli(
        annuli(radii=[0, 12, 30], fills=["a", "b"], orders=[1, 8], rim=1.5),
        ctx(),
        fills=[as_pattern(shapely.Point(C).buffer(4)), spoke],
    )
    g = value.geometry
    assert isinstance(value, Region)
    # between the rims, paper is only where the 8 spokes are
    mid = shapely.Point(C).buffer(25).difference(shapely.Point(C).buffer(16))
    assert g.intersection(mid).area == pytest.approx(
        mid.area * 8 * 2 / (2 * 3.14159 * 20.5), rel=0.1
    )


def test_annuli_floating_paper_is_reported():
    island = as_pieces(shapely.Point(60, 71).buffer(2))  # a dot that touches no rim
    with pytest.raises(DesignError, match="fall apart"):
        sym.annuli(
            annuli(radii=[0, 10, 30], fills=["a", "b"], orders=[1, 6]),
            ctx(),
            fills=[as_pattern(shapely.Point(C).buffer(3)), island],
        )


def test_annuli_lists_must_agree():
    with pytest.raises(ValueError, match="need 3 radii"):
        annuli(radii=[0, 10], fills=["a", "b"], orders=[1, 2])
    with pytest.raises(ValueError, match="increase"):
        annuli(radii=[0, 10, 5], fills=["a", "b"], orders=[1, 2])
    with pytest.raises(ValueError, match="orders"):
        annuli(radii=[0, 10, 15], fills=["a", "b"], orders=[1])


@settings(max_examples=30, deadline=None)
@given(
    st.integers(2, 24),
    st.sampled_from(["cyclic", "dihedral"]),
    st.floats(0, 360),
    st.floats(0.5, 20),
)
def test_folding_a_centred_disc_gives_the_disc_back_whole(order, kind, axis, radius):
    # The folded pieces meet along every mirror line; they must merge, leaving no hairline.
    from papercut_compiler.flatten import ellipse_points

    disc = as_pattern(shapely.Polygon(ellipse_points(*C, radius, radius, 0.0, 0.01)))
    value = sym.rosette(rosette(order=order, symmetry=kind, axis=axis, fold=True), ctx(), of=disc)
    parts = list(value.geometry.geoms)
    assert len(parts) == 1 and len(parts[0].interiors) == 0
    # a polygon re-cut along other lines: equal to within its chord tolerance along the outline
    assert parts[0].area == pytest.approx(disc.geometry.area, abs=2 * 3.1416 * radius * 0.02)


def test_annuli_leave_slivers_as_paper():
    # A wide hole that the band's rim trims to a sliver 0.3 mm wide at r 10.3..10.6 mm
    sliver = as_pattern(
        shapely.box(58, 50 + 10.3, 62, 50 + 10.6).union(shapely.box(58, 63, 62, 66))
    )
    fields = {"radii": [0, 10, 20], "fills": ["a", "b"], "orders": [1, 6], "rim": 1.0}
    eye = as_pattern(shapely.Point(C).buffer(3))
    kept = sym.annuli(annuli(**fields), ctx(), fills=[eye, sliver]).geometry
    assert len(kept.interiors) == 1 + 6  # the eye and six wide holes; the slivers stay paper
    loose = sym.annuli(annuli(**fields, min_hole=0.1), ctx(), fills=[eye, sliver]).geometry
    assert len(loose.interiors) == 1 + 12
