"""Voronoi lattices: seeded sites (uniform or blue noise), Lloyd relaxation, lattice and holes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from papercut_compiler import registry
from papercut_compiler.context import EvalContext, Sheet
from papercut_compiler.errors import SceneError
from papercut_compiler.regions import Pattern, Region, as_region
from papercut_compiler.source import PositionMap
from papercut_compiler.voronoi import node as leaf
from papercut_compiler.voronoi import sites as vd


def ready(*models) -> None:
    """Resolve the `Operand` annotation of these models (until the lead lists them in the table)."""
    node_union, operand = registry.node_types()
    for m in models:
        if not m.__pydantic_complete__:
            m.model_rebuild(_types_namespace={"Operand": operand, "Node": node_union})


ready(leaf.Voronoi)


def ctx() -> EvalContext:
    return EvalContext(Sheet(120.0, 100.0, 5.0), 0.05, Path("."), PositionMap("t.yaml"))


def node(**fields) -> leaf.Voronoi:
    return leaf.Voronoi.model_validate({"kind": "voronoi", **fields})


# A U shape: non-convex, so clipping and sampling are really tested.
U_SHAPE = shapely.box(10, 10, 70, 60).difference(shapely.box(30, 25, 50, 61))


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(3.0, 9.0))
def test_blue_noise_keeps_its_spacing_and_fills_the_area(seed, spacing):
    sites = vd.poisson_disk_sites(U_SHAPE, spacing, np.random.default_rng(seed))
    assert shapely.contains_xy(U_SHAPE, sites[:, 0], sites[:, 1]).all()
    d = np.sqrt(((sites[:, None] - sites[None]) ** 2).sum(-1))
    np.fill_diagonal(d, np.inf)
    assert d.min() >= spacing - 1e-9
    # Maximal: no point of the area is farther than 2 * spacing from a site.
    probe = vd.uniform_sites(U_SHAPE, 400, np.random.default_rng(1))
    nearest = np.sqrt(((probe[:, None] - sites[None]) ** 2).sum(-1)).min(axis=1)
    assert nearest.max() <= 2 * spacing


def test_blue_noise_seeds_every_part_of_the_area():
    two = shapely.box(0, 0, 20, 20).union(shapely.box(50, 0, 70, 20))
    sites = vd.poisson_disk_sites(two, 4.0, np.random.default_rng(3))
    assert (sites[:, 0] < 25).sum() > 5 and (sites[:, 0] > 45).sum() > 5


def test_uniform_sites_count_and_place():
    sites = vd.uniform_sites(U_SHAPE, 250, np.random.default_rng(7))
    assert sites.shape == (250, 2)
    assert shapely.contains_xy(U_SHAPE, sites[:, 0], sites[:, 1]).all()


def test_lloyd_evens_out_the_cells():
    sites = vd.uniform_sites(U_SHAPE, 60, np.random.default_rng(2))

    def spread(s):
        areas = shapely.area(shapely.intersection(vd.voronoi_cells(s, U_SHAPE), U_SHAPE))
        return areas.std() / areas.mean()

    relaxed = vd.lloyd(sites, U_SHAPE, 10)
    assert len(relaxed) == 60
    assert spread(relaxed) < 0.5 * spread(sites)


def test_cells_belong_to_their_sites():
    sites = vd.uniform_sites(U_SHAPE, 40, np.random.default_rng(5))
    cells = vd.voronoi_cells(sites, U_SHAPE)
    assert all(c.contains(shapely.Point(p)) for c, p in zip(cells, sites, strict=True))


@pytest.mark.parametrize("sites", ["blue-noise", "random"])
def test_lattice_is_one_piece_in_a_non_convex_clip(sites):
    value = leaf.voronoi(
        node(sites=sites, spacing=5, line=0.8, relax=2), ctx(), clip=as_region(U_SHAPE)
    )
    assert isinstance(value, Region)
    assert len(value.polygon.interiors) > 20


def test_holes_are_a_pattern_inside_the_clip():
    value = leaf.voronoi(node(spacing=6, as_="holes", seed=4), ctx(), clip=as_region(U_SHAPE))
    assert isinstance(value, Pattern)
    assert U_SHAPE.buffer(-0.999).contains(value.geometry)


def test_same_seed_same_bytes_other_seed_other_bytes():
    a = leaf.voronoi(node(spacing=7, seed=11, relax=1), ctx())
    b = leaf.voronoi(node(spacing=7, seed=11, relax=1), ctx())
    c = leaf.voronoi(node(spacing=7, seed=12, relax=1), ctx())
    assert a.polygon.wkb == b.polygon.wkb
    assert a.polygon.wkb != c.polygon.wkb


def test_random_count_is_honoured():
    value = leaf.voronoi(node(sites="random", count=30, line=0.5, min_hole=0), ctx())
    assert len(value.polygon.interiors) == 30


def test_too_few_sites_is_a_scene_error():
    tiny = as_region(shapely.Point(50, 50).buffer(2))
    with pytest.raises(SceneError, match="fewer than two sites"):
        leaf.voronoi(node(spacing=30), ctx(), clip=tiny)
