"""The `image` node kind: real images in, one positioned Region out, errors at their fields."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from pydantic import ValidationError
from scipy import ndimage

import papercut_compiler.image.node as leaf
from papercut_compiler import registry
from papercut_compiler.context import EvalContext, Limits, Sheet
from papercut_compiler.errors import Position, SceneError
from papercut_compiler.regions import Region

IMAGES = Path(__file__).resolve().parent.parent / "scenes" / "images"


class Positions:
    """Positions that spell out the data path they were asked for, so tests can check it."""

    def lookup(self, loc: tuple) -> Position:
        return Position("/".join(str(p) for p in loc), 1, 1)


@pytest.fixture(scope="module", autouse=True)
def kinds():
    registry.node_types()


@pytest.fixture
def ctx(tmp_path):
    for name in ("camera.png", "horse.png", "dahlia.jpg"):
        shutil.copy(IMAGES / name, tmp_path / name)
    return EvalContext(Sheet(200, 200, 10), 0.05, tmp_path, Positions()).at(("nodes", "pic"))


def build(ctx: EvalContext, **fields) -> Region:
    node = leaf.Image.model_validate({"kind": "image", "at": [10, 20], "width": 100, **fields})
    return leaf.image(node, ctx)


def fails_at(ctx: EvalContext, loc: str, match: str, **fields) -> None:
    with pytest.raises(SceneError, match=match) as err:
        build(ctx, **fields)
    assert err.value.diagnostics[0].position.path == "/".join(["nodes", "pic", loc])


def test_camera_becomes_one_region_placed_on_the_sheet(ctx):
    region = build(
        ctx, src="camera.png", blur="1px", layers=[{"kind": "threshold", "interval": [0, 70]}]
    )
    assert isinstance(region, Region) and region.polygon.is_valid
    x0, y0, x1, y1 = region.polygon.bounds
    assert 10 - 1e-6 <= x0 and x1 <= 110 + 1e-6 and 20 - 1e-6 <= y0 and y1 <= 120 + 1e-6
    assert x1 - x0 > 80  # the cameraman and his tripod fill most of the frame


def test_the_region_matches_the_raster_and_is_one_piece(ctx):
    region = build(
        ctx, src="horse.png", layers=[{"kind": "threshold", "interval": [0, 127]}], close=0
    )
    from PIL import Image

    horse = np.asarray(Image.open(ctx.base_dir / "horse.png").convert("L")) < 128
    pixel = 100 / horse.shape[1]
    assert abs(region.polygon.area - horse.sum() * pixel**2) < 0.03 * horse.sum() * pixel**2
    assert ndimage.label(horse, structure=ndimage.generate_binary_structure(2, 1))[1] == 1


def test_height_placement_and_negative_polarity(ctx):
    common = dict(
        src="dahlia.jpg", blur="2px", layers=[{"kind": "threshold", "interval": [0, 120]}]
    )
    node = leaf.Image.model_validate({"kind": "image", "at": [0, 0], "height": 80, **common})
    positive = leaf.image(node, ctx)
    negative = leaf.image(node.model_copy(update={"polarity": "negative"}), ctx)
    assert (
        abs(positive.polygon.bounds[3] - 80) < 1.0
        and positive.polygon.bounds[2] <= 80 * 640 / 427 + 1e-6
    )
    assert positive.polygon.area + negative.polygon.area > 0.8 * 80 * 80 * 640 / 427
    assert positive.polygon.intersection(negative.polygon).area < 0.2 * min(
        positive.polygon.area, negative.polygon.area
    )


def test_layers_edges_foreground_and_paper_strategy(ctx):
    region = build(
        ctx,
        src="camera.png",
        foreground={"kind": "grabcut", "rect": ["25%", "5%", "75%", "100%"], "iterations": 2},
        layers=[
            {"kind": "threshold", "interval": [0, 60]},
            {
                "kind": "threshold",
                "rect": ["40%", "5%", "70%", "35%"],
                "interval": [0, 120],
                "merge": "or",
            },
            {"kind": "canny", "low": 60, "high": 160, "width": "2px", "merge": "or"},
        ],
        connect={"strategy": "paper", "drop_specks_below": "6px"},
    )
    x0, _, x1, _ = region.polygon.bounds
    assert x0 >= 10 + 0.2 * 100 and x1 <= 10 + 0.8 * 100  # nothing outside the foreground


def test_errors_are_scene_errors_at_the_field(ctx):
    fails_at(ctx, "src", "does not exist", src="missing.png")
    fails_at(
        ctx,
        "layers/1/rect",
        "leaves",
        src="horse.png",
        layers=[
            {"kind": "threshold", "interval": [0, 100]},
            {"kind": "threshold", "interval": [0, 100], "rect": [0, 0, "150%", 10]},
        ],
    )
    with pytest.raises(
        ValidationError, match="empty"
    ) as err:  # caught by the schema, before any pixel
        leaf.Image.model_validate(
            {
                "kind": "image",
                "src": "horse.png",
                "at": [0, 0],
                "width": 10,
                "layers": [{"kind": "threshold", "interval": [200, 100]}],
            }
        )
    assert err.value.errors()[0]["loc"] == ("layers", 0, "threshold", "interval")
    fails_at(
        ctx,
        "foreground/anchors/1",
        "outside",
        src="horse.png",
        foreground={"kind": "scissors", "anchors": [[1, 1], [9000, 2], [3, 40]]},
    )
    (ctx.base_dir / "broken.png").write_bytes(b"\x89PNG nonsense")
    fails_at(ctx, "src", "cannot read", src="broken.png")
    small = EvalContext(
        Sheet(200, 200, 10), 0.05, ctx.base_dir, Positions(), limits=Limits(max_pixels=10_000)
    ).at(("nodes", "pic"))
    fails_at(small, "src", "over the limit", src="camera.png")
    fails_at(
        ctx,
        "connect",
        "no paper",
        src="horse.png",
        layers=[{"kind": "threshold", "interval": [250, 250]}],
        polarity="positive",
    )


def test_a_foreground_in_two_parts_cannot_be_joined(ctx, tmp_path):
    from PIL import Image

    mask = np.zeros((328, 400), np.uint8)
    mask[:, :150] = mask[:, 250:] = 255
    Image.fromarray(mask).save(tmp_path / "split.png")
    with pytest.raises(SceneError, match="cannot be joined") as err:
        build(ctx, src="horse.png", foreground={"kind": "mask", "src": "split.png"})
    assert err.value.diagnostics[0].position.path == "nodes/pic/connect"


def test_the_schema_is_regular_and_tagged():
    with pytest.raises(ValidationError, match="width or its height"):
        leaf.Image.model_validate({"kind": "image", "src": "a.png", "at": [0, 0]})
    with pytest.raises(ValidationError, match="either rect or polygon"):
        leaf.ThresholdLayer.model_validate(
            {
                "kind": "threshold",
                "interval": [0, 1],
                "rect": [0, 0, 1, 1],
                "polygon": [[0, 0], [1, 0], [0, 1]],
            }
        )
    with pytest.raises(ValidationError):
        leaf.Image.model_validate(
            {"kind": "image", "src": "a.png", "at": [0, 0], "width": 10, "blur": "2 parsecs"}
        )
    schema = leaf.Image.model_json_schema()
    defs = schema["$defs"]
    tags = {
        d["properties"]["kind"].get("const")
        for d in defs.values()
        if "kind" in d.get("properties", {})
    }
    assert {"threshold", "canny", "dog", "mask", "grabcut", "scissors"} <= tags


def test_the_same_scene_gives_the_same_geometry(ctx):
    fields = dict(
        src="dahlia.jpg",
        foreground={"kind": "grabcut", "rect": ["24%", "14%", "72%", "86%"], "iterations": 2},
        layers=[{"kind": "threshold", "interval": [0, 215]}],
    )
    first = build(ctx, **fields).polygon.wkb
    assert build(ctx, **fields).polygon.wkb == first


def test_a_picture_too_busy_to_trace_is_refused_before_the_work(tmp_path):
    """Noise (an edge at every pixel) is refused at the connect step by its outline's size,
    counted in one pass, before the connection or the tracing that would grow with it."""
    import cv2

    noise = (np.random.default_rng(3).random((300, 300)) < 0.5).astype(np.uint8) * 255
    cv2.imwrite(str(tmp_path / "noise.png"), noise)
    small = EvalContext(Sheet(200, 200, 10), 0.05, tmp_path, Positions(), limits=Limits(max_vertices=20_000))
    node = leaf.Image.model_validate(
        {"kind": "image", "src": "noise.png", "at": [10, 20], "width": 100,
         "layers": [{"kind": "threshold", "interval": [0, 128]}]}
    )
    with pytest.raises(SceneError, match=r"outline is \d+ pixel edges, over the limit of 20000") as err:
        leaf.image(node, small.at(("nodes", "pic")))
    assert err.value.diagnostics[0].position.path == "nodes/pic/connect"


def test_nesting_depth_by_pointer_jumping_counts_every_ancestor():
    from papercut_compiler.image.vectorize import nesting_depth

    rng = np.random.default_rng(5)
    for _ in range(100):
        n = int(rng.integers(1, 200))
        order = rng.permutation(n)
        parent = np.full(n, -1)
        for k in range(1, n):
            if rng.random() < 0.9:
                parent[order[k]] = order[rng.integers(0, k)]
        want = np.zeros(n, dtype=np.int64)
        for i in range(n):  # walk up by hand
            d, j = 0, parent[i]
            while j >= 0:
                d, j = d + 1, parent[j]
            want[i] = d
        assert (nesting_depth(parent) == want).all()
    chain = np.arange(-1, 9_999)  # one contour inside the next, 10,000 deep
    assert nesting_depth(chain)[-1] == 9_999


def test_too_many_pieces_or_holes_are_refused_at_their_step(tmp_path):
    shutil.copy(IMAGES / "camera.png", tmp_path / "camera.png")
    fields = {"kind": "image", "src": "camera.png", "at": [10, 20], "width": 100,
              "layers": [{"kind": "threshold", "interval": [0, 100]}]}
    node = leaf.Image.model_validate(fields)
    for limits, where, match in (
        (Limits(max_image_components=20), "connect", r"thresholded paper has \d+ pieces and holes, over the limit of 20: .*blur"),
        (Limits(max_image_holes=3), "close", r"cleaned paper has \d+ holes, over the limit of 3: .*raise `close`"),
    ):
        small = EvalContext(Sheet(200, 200, 10), 0.05, tmp_path, Positions(), limits=limits)
        with pytest.raises(SceneError, match=match) as err:
            leaf.image(node, small.at(("nodes", "pic")))
        assert err.value.diagnostics[0].position.path == f"nodes/pic/{where}"
    assert isinstance(leaf.image(node, EvalContext(Sheet(200, 200, 10), 0.05, tmp_path, Positions()).at(("nodes", "pic"))), Region)
