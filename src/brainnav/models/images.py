"""Views as inline base64 JPEG data URLs: sent inside the request, never uploaded anywhere."""

from __future__ import annotations

import base64
import io
from typing import Any

import numpy as np
from PIL import Image


def encode_image(rgb: np.ndarray, max_width: int, max_height: int, quality: int) -> str:
    """A ``data:image/jpeg;base64,...`` URL of the image, shrunk to fit the box if larger."""
    image = Image.fromarray(np.ascontiguousarray(rgb, dtype=np.uint8))
    if image.width > max_width or image.height > max_height:
        image.thumbnail((max_width, max_height), Image.Resampling.LANCZOS)
    buffer = io.BytesIO()
    # a fixed encoder setting keeps the bytes, hence recordings and cache keys, reproducible
    image.save(buffer, format="JPEG", quality=quality, optimize=False)
    return "data:image/jpeg;base64," + base64.b64encode(buffer.getvalue()).decode("ascii")


def image_part(url: str, detail: str) -> dict[str, Any]:
    return {"type": "image_url", "image_url": {"url": url, "detail": detail}}


def text_part(text: str) -> dict[str, Any]:
    return {"type": "text", "text": text}
