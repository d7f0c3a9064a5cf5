"""PNG files of figures written from the Agg canvas's pixels directly (:func:`encode`).

The pixels are the canvas's RGBA buffer as matplotlib would write it, and the file holds the
same chunks as matplotlib's (through Pillow): the ``Software`` text, the resolution (pHYs),
the image, the end. What differs is only the compression of the image data: every row
unfiltered (filter type 0) and one pass of zlib at ``level``, where Pillow chooses a filter
per row; for the flat colours of plots that is the cheaper encoding, for files of about the
same size (``docs/performance.md``, section 7.6). Decoded, the image is the same array.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _chunk(kind: bytes, data: bytes) -> bytes:
    return (struct.pack(">I", len(data)) + kind + data
            + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))


def encode(rgba: np.ndarray, dpi: float, text: dict[str, str] | None = None,
           level: int = 1) -> bytes:
    """The PNG file of an ``(height, width, 4)`` array of ``uint8`` (8-bit RGBA), with the
    resolution ``dpi`` and the ``tEXt`` entries ``text`` (Latin-1)."""
    a = np.ascontiguousarray(rgba, dtype=np.uint8)
    if a.ndim != 3 or a.shape[2] != 4:
        raise ValueError(f"an RGBA image of shape (height, width, 4) is needed, not {a.shape}")
    h, w, _ = a.shape
    rows = np.empty((h, 1 + 4 * w), dtype=np.uint8)
    rows[:, 0] = 0  # filter type None
    rows[:, 1:] = a.reshape(h, 4 * w)
    ppm = int(dpi / 0.0254 + 0.5)
    parts = [_SIGNATURE, _chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0))]
    for key, value in (text or {}).items():
        parts.append(_chunk(b"tEXt", key.encode("latin-1") + b"\0" + value.encode("latin-1")))
    parts.append(_chunk(b"pHYs", struct.pack(">IIB", ppm, ppm, 1)))
    parts.append(_chunk(b"IDAT", zlib.compress(rows.data, level)))
    parts.append(_chunk(b"IEND", b""))
    return b"".join(parts)


def figure_png(fig, dpi: float, level: int = 1) -> bytes | None:
    """The PNG file of ``fig`` drawn at ``dpi`` (by ``savefig``, with matplotlib's own
    metadata), or ``None`` if its canvas is not matplotlib's Agg canvas (the caller then
    writes it with ``savefig``)."""
    import io

    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    if not isinstance(fig.canvas, FigureCanvasAgg):
        return None
    raw = io.BytesIO()
    fig.savefig(raw, dpi=dpi, format="rgba")
    renderer = fig.canvas.renderer  # the one savefig drew with, at dpi
    w, h = int(renderer.width), int(renderer.height)
    data = raw.getbuffer()
    if len(data) != 4 * w * h:
        return None
    software = f"Matplotlib version{matplotlib.__version__}, https://matplotlib.org/"
    return encode(np.frombuffer(data, dtype=np.uint8).reshape(h, w, 4), dpi,
                  {"Software": software}, level)
