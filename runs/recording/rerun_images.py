"""Images of a Rerun recording: lossless PNG blobs and 8-bit layer maps.

A layer map (float) becomes gray levels ``g`` in 0..255 with, per frame,
``value = offset + scale * g`` (``scale`` = value per gray level):

- a map without negative values: ``offset = 0``, ``scale = max / 255``, so
  that 0 is black and the map's maximum white;
- a signed map (a name in :data:`SIGNED_LAYERS`, or any map holding a
  negative value): a symmetric scale ``scale = max|value| / 127``,
  ``offset = -128 * scale``, so that 0 stays at gray 128 and the sign of a
  value reads off the image.

Rounding to the nearest level keeps every value within half a level of the
map (``scale / 2``); an all-zero map has ``scale = 0``.
"""

from __future__ import annotations

import cv2
import numpy as np

__all__ = ["SIGNED_LAYERS", "MEDIA_TYPE", "decode_png", "dequantise", "encode_png", "quantise"]

MEDIA_TYPE = "image/png"
SIGNED_LAYERS = frozenset({"dsn"})
"""Layers quantised symmetrically on every frame, even one without negative
values, so that their zero does not jump between black and mid-gray."""

# the fastest level: a recording at every frame costs 7x an unlogged trial here, 13x at
# zlib's default 6, whose files are only 6 % smaller
_PNG_PARAMS = [cv2.IMWRITE_PNG_COMPRESSION, 1]


def encode_png(image) -> bytes:
    """A (H, W) uint8 image as PNG bytes (lossless)."""
    image = np.asarray(image)
    if image.dtype != np.uint8 or image.ndim != 2:
        raise ValueError(f"expected a (H, W) uint8 image, got {image.dtype} {image.shape}")
    ok, blob = cv2.imencode(".png", image, _PNG_PARAMS)
    if not ok:
        raise ValueError("PNG encoding failed")
    return blob.tobytes()


def decode_png(blob) -> np.ndarray:
    """PNG bytes back to the (H, W) uint8 image."""
    image = cv2.imdecode(np.frombuffer(bytes(blob), np.uint8), cv2.IMREAD_UNCHANGED)
    if image is None:
        raise ValueError("not a PNG image")
    return image


def quantise(plane, signed: bool = False) -> tuple[np.ndarray, float, float]:
    """(gray levels uint8, scale, offset) of a float map, ``value ~ offset + scale * g``.

    ``signed`` asks for the symmetric scale (0 at 128); a map with negative
    values gets it anyway, since the other one would clip them.
    """
    plane = np.asarray(plane, np.float64)
    if not np.all(np.isfinite(plane)):
        raise ValueError("a layer map to quantise must be finite")
    signed = signed or bool(plane.size and plane.min() < 0)
    top = float(np.abs(plane).max()) if plane.size else 0.0
    levels, zero = (127, 128) if signed else (255, 0)
    scale = top / levels
    codes = zero + np.rint(plane / scale) if scale > 0 else np.full(plane.shape, zero)
    return codes.astype(np.uint8), scale, 0.0 - zero * scale  # no -0.0


def dequantise(codes, scale: float, offset: float) -> np.ndarray:
    """The physical values (float64) of gray levels quantised by :func:`quantise`."""
    return offset + scale * np.asarray(codes, np.float64)
