"""The `image` leaf: a photograph made into one piece of paper (the paper's Section 3).

    portrait:
      kind: image
      src: images/camera.png          # PNG or JPEG, relative to the scene file
      at: [20, 20]                    # lower-left corner on the sheet (mm)
      width: 160mm                    # or height; the pixel size follows
      foreground: {kind: grabcut, rect: [10%, 0%, 90%, 100%]}
      blur: 1.5px
      layers:
        - {kind: threshold, interval: [0, 90]}
        - {kind: threshold, rect: [30%, 10%, 70%, 45%], interval: [0, 140], merge: or}
        - {kind: canny, low: 40, high: 120, merge: or}
      polarity: positive
      connect: {strategy: fast, drop_specks_below: 4px}
      close: 3px

Steps run in that order (see papercut_compiler.image). Image coordinates are [x, y] from the
image's top-left corner, in pixels or percentages; sizes are mm (bare numbers) or `px`.

    foreground: {kind: mask, src: mask.png}                        # white = subject
              | {kind: grabcut, rect: [x0, y0, x1, y1]}            # and/or scribbles:
              | {kind: grabcut, paper: [[[x, y], ...]], background: [[[x, y], ...]]}
              | {kind: scissors, anchors: [[x, y], [x, y], [x, y], ...]}
    layers: [{kind: threshold, interval: [lo, hi]}                 # 0..255, inclusive
             | {kind: canny, low: 50, high: 150, width: 1px}
             | {kind: dog, sigma: 1px, k: 1.6, threshold: 2, width: 1px}]
            each with an optional rect: [x0, y0, x1, y1] or polygon: [[x, y], ...], and
            merge: or | and | xor (a layer changes the pixels of its region only)
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, Annotated, Literal

from pydantic import BeforeValidator, Field, WithJsonSchema, field_validator, model_validator

from ..registry import node_kind, node_precheck
from ..schema.base import NodeModel, NonNegativeLength, Point, PositiveLength
from ..units import parse_length
from .coords import COORD_PATTERN, parse_coord

if TYPE_CHECKING:
    from pathlib import Path

    from ..context import EvalContext
    from ..errors import Diagnostic
    from ..precheck import PrecheckContext

_PX_RE = re.compile(r"^\s*([-+]?(?:\d+(?:\.\d*)?|\.\d+))\s*px\s*$")
_AREA_RE = re.compile(r"^\s*((?:\d+(?:\.\d*)?|\.\d+))\s*(px|mm2)?\s*$")


def _pixels_or_length(value: object) -> float | str:
    if isinstance(value, str) and _PX_RE.match(value):
        if float(_PX_RE.match(value).group(1)) < 0:
            raise ValueError("a size in pixels cannot be negative")
        return value.strip()
    length = parse_length(value)
    if length < 0:
        raise ValueError("a size cannot be negative")
    return length


def _area(value: object) -> float | str:
    if isinstance(value, (int, float)) and not isinstance(value, bool) and value >= 0:
        return float(value)
    if isinstance(value, str) and _AREA_RE.match(value):
        return value.strip()
    raise ValueError(f"'{value}' is not an area; write mm² as a number or 2mm2, or pixels as 12px")


ImageCoord = Annotated[
    float | str,
    BeforeValidator(parse_coord),
    WithJsonSchema(
        {
            "anyOf": [{"type": "number"}, {"type": "string", "pattern": COORD_PATTERN}],
            "description": "Image pixels from the top-left corner (120, 120px) or a percentage of the image (40%).",
        }
    ),
]
ImagePoint = tuple[ImageCoord, ImageCoord]
Rect = tuple[ImageCoord, ImageCoord, ImageCoord, ImageCoord]
PixelsOrLength = Annotated[
    float | str,
    BeforeValidator(_pixels_or_length),
    WithJsonSchema(
        {
            "anyOf": [{"type": "number", "minimum": 0}, {"type": "string"}],
            "description": "A size in image pixels (2px) or a length on the sheet (0.5mm; a bare number is mm).",
        }
    ),
]
Area = Annotated[
    float | str,
    BeforeValidator(_area),
    WithJsonSchema(
        {
            "anyOf": [
                {"type": "number", "minimum": 0},
                {"type": "string", "pattern": _AREA_RE.pattern},
            ],
            "description": "An area: mm² (a number, or 2mm2) or a count of pixels (12px).",
        }
    ),
]
Level = Annotated[float, Field(ge=0, le=255)]


class MaskForeground(NodeModel):
    """A mask image the size of the source (or resized to it): white is foreground."""

    file_fields = ("src",)

    kind: Literal["mask"]
    src: str = Field(description="The mask image, relative to the scene file")


class GrabCutForeground(NodeModel):
    """GrabCut from a rectangle around the subject and/or scribbled strokes."""

    kind: Literal["grabcut"]
    rect: Rect | None = Field(None, description="[x0, y0, x1, y1]: the subject lies inside")
    paper: list[list[ImagePoint]] = Field(
        default_factory=list, description="strokes on the subject"
    )
    background: list[list[ImagePoint]] = Field(
        default_factory=list, description="strokes off the subject"
    )
    stroke: PixelsOrLength = "5px"
    iterations: int = Field(5, ge=1, le=50)

    @model_validator(mode="after")
    def _hints(self):
        if self.rect is None and not (self.paper and self.background):
            raise ValueError("grabcut needs a rect, or both paper and background strokes")
        return self


class ScissorsForeground(NodeModel):
    """Intelligent scissors: the outline snaps to image edges between consecutive anchors."""

    kind: Literal["scissors"]
    anchors: list[ImagePoint] = Field(min_length=3)


Foreground = Annotated[
    MaskForeground | GrabCutForeground | ScissorsForeground, Field(discriminator="kind")
]


class _Layer(NodeModel):
    kind: str
    rect: Rect | None = Field(
        None, description="[x0, y0, x1, y1]: the layer's region (default: the whole image)"
    )
    polygon: list[ImagePoint] | None = Field(
        None, min_length=3, description="the layer's region as a polygon"
    )
    merge: Literal["or", "and", "xor"] = "or"

    @model_validator(mode="after")
    def _one_region(self):
        if self.rect is not None and self.polygon is not None:
            raise ValueError("give a layer either rect or polygon, not both")
        return self


class ThresholdLayer(_Layer):
    """Paper where the value lies in `interval` (inclusive, 0..255)."""

    kind: Literal["threshold"]
    interval: tuple[Level, Level]
    feather: PixelsOrLength | None = Field(
        None,
        description=(
            "with a rect or polygon: the band inside the region's edge across which the interval "
            "blends in from no change, so the region leaves no straight line in the picture "
            "(px or mm; default an eighth of the region's smaller side; 0 for a hard edge)"
        ),
    )

    @field_validator("interval")
    @classmethod
    def _not_empty(cls, interval: tuple[float, float]) -> tuple[float, float]:
        if interval[0] > interval[1]:
            raise ValueError(
                f"the interval [{interval[0]:g}, {interval[1]:g}] is empty: write [low, high] with low <= high"
            )
        return interval


class CannyLayer(_Layer):
    """Canny edges as paper lines (hysteresis thresholds on the gradient)."""

    kind: Literal["canny"]
    low: float = Field(50.0, ge=0)
    high: float = Field(150.0, ge=0)
    width: PixelsOrLength = "1px"


class DogLayer(_Layer):
    """Difference-of-Gaussians lines (Gooch et al.): where G(sigma) is darker than G(k sigma)."""

    kind: Literal["dog"]
    sigma: PixelsOrLength = "1px"
    k: float = Field(1.6, gt=1)
    threshold: float = Field(2.0, ge=0)
    width: PixelsOrLength = "1px"


Layer = Annotated[ThresholdLayer | CannyLayer | DogLayer, Field(discriminator="kind")]


class Connect(NodeModel):
    """How the paper is made one 4-connected piece (Section 3.2)."""

    strategy: Literal["fast", "paper"] = "fast"
    drop_specks_below: Area = 0.0  # a float, as validation makes it: `float | str` warns on an int


class Image(NodeModel):
    """An image made into one piece of paper: foreground, blur, layers, polarity, connect, close."""

    file_fields = ("src",)

    kind: Literal["image"]
    src: str = Field(description="PNG or JPEG file, relative to the scene file")
    at: Point = Field(description="[x, y]: the image's lower-left corner on the sheet (mm)")
    width: PositiveLength | None = None
    height: PositiveLength | None = None
    foreground: Foreground | None = None
    blur: PixelsOrLength = 0.0
    value: Literal["max", "luminance", "min"] = Field(
        "max",
        description="the value thresholded: max of R, G, B (the paper's), luminance, or min of "
        "R, G, B (the shading of a warm-coloured subject)",
    )
    layers: list[Layer] = Field(
        default_factory=lambda: [ThresholdLayer(kind="threshold", interval=(0, 127))], min_length=1
    )
    polarity: Literal["positive", "negative"] = "positive"
    connect: Connect = Field(default_factory=Connect)
    upsample: int = Field(
        1,
        ge=1,
        le=4,
        description="read the photograph at this many times its resolution (bicubic) after "
        "the foreground: a small photograph's thin features (the gaps between petals) then "
        "survive the closes, which a blade's width makes several of its pixels wide. Lengths "
        "in px stay the photograph's pixels",
    )
    close: PixelsOrLength = "3px"
    smoothing: PixelsOrLength = Field("1px", description="outline smoothing (Gaussian sigma)")
    tolerance: NonNegativeLength | None = Field(
        None, description="vector tolerance (default: the scene's)"
    )

    @model_validator(mode="after")
    def _one_size(self):
        if (self.width is None) == (self.height is None):
            raise ValueError("give the image's width or its height on the sheet (one of them)")
        return self


# ---- what can be found wrong from the image's header alone (pre-check and build) -----------


def image_size(path: Path, max_pixels: int) -> tuple[tuple[int, int] | None, str | None]:
    """((width, height), None) from the image file's header (nothing is decoded), or
    (None, why it is refused): not an image, or over the pixel limit. The same messages as
    image.source.read_image gives."""
    from PIL import Image as PILImage
    from PIL import UnidentifiedImageError

    try:
        with PILImage.open(path) as im:
            w, h = im.size
    except (OSError, UnidentifiedImageError, PILImage.DecompressionBombError, SyntaxError) as e:
        return None, f"cannot read '{path.name}' as an image: {e}"
    if w * h > max_pixels:
        return None, f"'{path.name}' has {w} x {h} = {w * h} pixels, over the limit of {max_pixels}"
    return (w, h), None


def _px(value: float | str, extent: int) -> float:
    from .coords import to_pixels

    return to_pixels(value, extent)


def _outside(x: float, y: float, w: int, h: int) -> bool:
    eps = 1e-6
    return not (-eps <= x <= w + eps and -eps <= y <= h + eps)


def rect_problem(rect, w: int, h: int) -> str | None:
    """Why a rect [x0, y0, x1, y1] is refused in a w x h image (image.coords.rect_mask's rule)."""
    x0, y0, x1, y1 = _px(rect[0], w), _px(rect[1], h), _px(rect[2], w), _px(rect[3], h)
    if _outside(x0, y0, w, h) or _outside(x1, y1, w, h):
        return f"the rectangle [{x0:g}, {y0:g}, {x1:g}, {y1:g}] px leaves the {w} x {h} image"
    if x1 <= x0 or y1 <= y0:
        return "the rectangle is empty: write [x0, y0, x1, y1] with x0 < x1 and y0 < y1"
    return None


def polygon_problem(points, w: int, h: int) -> str | None:
    """Why a polygon is refused in a w x h image, as far as that is known without drawing it."""
    if any(_outside(_px(p[0], w), _px(p[1], h), w, h) for p in points):
        return f"the polygon leaves the {w} x {h} image"
    return None


def point_problem(point, w: int, h: int) -> str | None:
    x, y = _px(point[0], w), _px(point[1], h)
    if not (0 <= x <= w and 0 <= y <= h):
        return f"the point [{x:g}, {y:g}] px is outside the {w} x {h} image"
    return None


def _size_px(size: float | str, pixel_mm: float) -> float:
    if isinstance(size, str):
        return float(_PX_RE.match(size).group(1))
    return float(size) / pixel_mm


def image_problems(
    node: Image, size: tuple[int, int], material=None, max_pixels: int | None = None
) -> list[tuple[str, tuple]]:
    """(message, field path in the node) of what is wrong with the node in an image of `size`
    (width, height) pixels: its regions and points outside the image, and kernels (closes,
    blurs, widths, the material's bridges and holes in pixels) far larger than the image,
    whose work grows with their size. For the pre-check and the build (image.pipeline)."""
    w, h = size
    out: list[tuple[str, tuple]] = []
    if min(w, h) < 2:
        return [(f"the image is only {w} x {h} pixels", ("src",))]
    u = node.upsample
    if max_pixels is not None and u > 1 and w * h * u * u > max_pixels:
        out.append(
            (
                f"upsample: {u} x makes {w * u} x {h * u} = {w * h * u * u} pixels, "
                f"over the limit of {max_pixels}",
                ("upsample",),
            )
        )
    pixel_mm = node.width / w if node.width is not None else node.height / h
    fg = node.foreground
    if fg is not None and fg.kind == "grabcut":
        if fg.rect is not None and (problem := rect_problem(fg.rect, w, h)):
            out.append((problem, ("foreground", "rect")))
        for name in ("paper", "background"):
            for i, stroke in enumerate(getattr(fg, name)):
                for j, p in enumerate(stroke):
                    if problem := point_problem(p, w, h):
                        out.append((problem, ("foreground", name, i, j)))
    elif fg is not None and fg.kind == "scissors":
        for i, p in enumerate(fg.anchors):
            if problem := point_problem(p, w, h):
                out.append((problem, ("foreground", "anchors", i)))
    for i, layer in enumerate(node.layers):
        if i == 0 and layer.merge != "or":
            out.append(
                (
                    f"the first layer has nothing to merge with by '{layer.merge}'; use or",
                    ("layers", 0, "merge"),
                )
            )
        if layer.rect is not None and (problem := rect_problem(layer.rect, w, h)):
            out.append((problem, ("layers", i, "rect")))
        if layer.polygon is not None and (problem := polygon_problem(layer.polygon, w, h)):
            out.append((problem, ("layers", i, "polygon")))
    # kernels: (size in pixels, across how many pixels it reaches, field)
    kernels = [
        (_size_px(node.blur, pixel_mm), 6, ("blur",)),
        (_size_px(node.close, pixel_mm), 1, ("close",)),
        (_size_px(node.smoothing, pixel_mm), 6, ("smoothing",)),
    ]
    if fg is not None and fg.kind == "grabcut":
        kernels.append((_size_px(fg.stroke, pixel_mm), 1, ("foreground", "stroke")))
    for i, layer in enumerate(node.layers):
        if layer.kind in ("canny", "dog"):
            kernels.append((_size_px(layer.width, pixel_mm), 1, ("layers", i, "width")))
        if layer.kind == "dog":
            kernels.append((_size_px(layer.sigma, pixel_mm) * layer.k, 6, ("layers", i, "sigma")))
    # a kernel several times the image does nothing more, and its work grows with it
    extent = 4 * max(w, h, 64)
    for px, reach, loc in kernels:
        if px * reach > extent:
            out.append((f"{loc[-1]}: {px:g} px is far larger than the {w} x {h} image", loc))
    if material is not None:
        for name in ("min_bridge", "min_strip", "min_hole"):
            mm = getattr(material, name, None) or 0.0
            px = mm / pixel_mm
            if px > extent:
                out.append(
                    (
                        f"the material's {name} of {mm:g} mm is {px:.0f} "
                        f"pixels of this image, far beyond its {w} x {h} pixels",
                        (),
                    )
                )
    return out


@node_precheck(Image)
def _image_check(node: Image, pctx: PrecheckContext) -> list[Diagnostic]:
    out = []
    files = [(("src",), node.src)]
    if node.foreground is not None and node.foreground.kind == "mask":
        files.append((("foreground", "src"), node.foreground.src))
    size = None
    for loc, name in files:
        path = pctx.file(name)
        if path is None:
            continue  # the file checks report it
        got, problem = image_size(path, pctx.limits.max_pixels)
        if problem:
            out.append(pctx.error(problem, *loc))
        elif loc == ("src",):
            size = got
    if size is not None:
        problems = image_problems(node, size, pctx.material, pctx.limits.max_pixels)
        out.extend(pctx.error(msg, *loc) for msg, loc in problems)
    from ..precheck import MAX_TOLERANCE, MIN_TOLERANCE

    t = node.tolerance
    if t is not None and t != 0 and not MIN_TOLERANCE <= t <= MAX_TOLERANCE:
        out.append(
            pctx.error(
                f"tolerance: {t:g} mm is outside {MIN_TOLERANCE:g}..{MAX_TOLERANCE:g} mm "
                "(0 keeps every vertex of the outline)",
                "tolerance",
            )
        )
    return out


@node_kind(Image)
def image(node: Image, ctx: EvalContext):
    """Run Section 3's steps on the node's image; a Region, or a scene error at the field."""
    from ..regions import NotOnePiece, as_region
    from . import StepError
    from .pipeline import run_image

    try:
        geom = run_image(node, ctx)
    except StepError as exc:
        ctx.fail(str(exc), *exc.loc)
    import shapely

    # every ring's vertices, closing ones included (as its rings' coordinate sequences count)
    ctx.check_vertices(int(shapely.get_num_coordinates(geom)) if geom.geom_type == "Polygon" else 0)
    try:
        return as_region(geom)
    except NotOnePiece as exc:
        ctx.fail(f"the image did not become one piece of paper: {exc}", "connect")
