"""Views as inline base64 JPEG data URLs: sent inside the request, never uploaded anywhere."""

from __future__ import annotations

import base64
import io

import numpy as np
from PIL import Image as PILImage

from brainnav.models.messages import Image, Text


def encode_image(rgb: np.ndarray, max_width: int, max_height: int, quality: int) -> str:
    """A ``data:image/jpeg;base64,...`` URL of the image, shrunk to fit the box if larger."""
    image = PILImage.fromarray(np.ascontiguousarray(rgb, dtype=np.uint8))
    if image.width > max_width or image.height > max_height:
        image.thumbnail((max_width, max_height), PILImage.Resampling.LANCZOS)
    buffer = io.BytesIO()
    # a fixed encoder setting keeps the bytes, hence recordings and cache keys, reproducible
    image.save(buffer, format="JPEG", quality=quality, optimize=False)
    return "data:image/jpeg;base64," + base64.b64encode(buffer.getvalue()).decode("ascii")


def image_part(url: str, detail: str, label: str = "") -> Image:
    """An image part; ``label`` is how the call record names it ("front", "place 7")."""
    return Image(url, detail, label)


def text_part(text: str) -> Text:
    return Text(text)
