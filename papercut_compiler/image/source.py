"""Reading an image source: PNG or JPEG to RGB, refusing images over the pixel limit."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import StepError


def read_image(path: Path, max_pixels: int) -> np.ndarray:
    """The image at `path` as an H x W x 3 uint8 RGB array; transparent pixels become white.

    The pixel count is checked from the header, before anything is decoded. The last few
    images decoded are kept by the digest of their file's bytes (a copy is returned): the
    layers of a depth stack, and scenes of one batch that cut the same photograph, decode it
    once.
    """
    digest = _digest(path)
    kept = _DECODED.get(digest) if digest is not None else None
    if kept is not None:
        h, w = kept.shape[:2]
        if w * h > max_pixels:
            raise StepError(
                f"'{path.name}' has {w} x {h} = {w * h} pixels, over the limit of {max_pixels}",
                "src",
            )
        return kept.copy()
    rgb = _decoded(path, max_pixels)
    small = rgb.nbytes <= DECODED_BYTES // DECODED_KEPT
    if digest is not None and small and _digest(path) == digest:
        _DECODED[digest] = rgb.copy()  # kept only if the file did not change while decoded
        while len(_DECODED) > DECODED_KEPT:
            del _DECODED[next(iter(_DECODED))]
    return rgb


DECODED_KEPT = 4
"""How many decoded images a process keeps (read_image)."""
DECODED_BYTES = 64_000_000
"""Bytes of decoded images a process keeps at most (a larger image is not kept)."""

_DECODED: dict[bytes, np.ndarray] = {}


def _digest(path: Path) -> bytes | None:
    """The digest of the file's bytes, read a block at a time (a file may be as large as the
    file limit, and a decoder reads little of one with data after the image), or None when
    it cannot be read (the decoder then says why)."""
    import hashlib

    h = hashlib.blake2b(digest_size=20)
    try:
        with path.open("rb") as f:
            while block := f.read(1 << 20):
                h.update(block)
    except OSError:
        return None
    return h.digest()


def _decoded(path: Path, max_pixels: int) -> np.ndarray:
    """read_image without the memory of recent images."""
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(path) as im:
            w, h = im.size
            if w * h > max_pixels:
                raise StepError(
                    f"'{path.name}' has {w} x {h} = {w * h} pixels, over the limit of {max_pixels}",
                    "src",
                )
            im.load()
            rgba = np.asarray(im.convert("RGBA"))
    except (OSError, UnidentifiedImageError, Image.DecompressionBombError, SyntaxError) as exc:
        raise StepError(f"cannot read '{path.name}' as an image: {exc}", "src") from exc
    if rgba[..., 3].min() == 255:  # opaque (a photograph): the blend below changes nothing
        return np.ascontiguousarray(rgba[..., :3])
    rgba = rgba.astype(np.float32)
    alpha = rgba[..., 3:4] / 255.0
    rgb = rgba[..., :3] * alpha + 255.0 * (1.0 - alpha)
    return np.clip(np.rint(rgb), 0, 255).astype(np.uint8)


def read_mask(path: Path, shape: tuple[int, int], max_pixels: int) -> np.ndarray:
    """A foreground mask image (white or opaque = foreground) resized to `shape` (rows, cols)."""
    import cv2

    rgb = read_image(path, max_pixels)
    mask = np.maximum(np.maximum(rgb[..., 0], rgb[..., 1]), rgb[..., 2]) >= 128
    if mask.shape != shape:
        mask = (
            cv2.resize(mask.astype(np.uint8), (shape[1], shape[0]), interpolation=cv2.INTER_NEAREST)
            > 0
        )
    return mask
