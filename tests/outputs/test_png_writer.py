"""vscdyn.plot.png writes the pixels and metadata matplotlib's own PNG writer (Pillow) does."""

from __future__ import annotations

import io

import numpy as np
from PIL import Image

from vscdyn.plot import batch, png, style


def test_encode_decodes_to_the_same_array():
    rng = np.random.default_rng(0)
    a = rng.integers(0, 256, size=(37, 53, 4), dtype=np.uint8)
    a[5:20, 10:40] = (255, 255, 255, 255)  # flat areas as in plots, noise elsewhere
    im = Image.open(io.BytesIO(png.encode(a, 110, {"Software": "test"})))
    assert im.mode == "RGBA" and np.array_equal(np.asarray(im), a)
    assert im.info["Software"] == "test"
    assert np.allclose(im.info["dpi"], (110, 110), atol=0.01)


def test_saved_figure_as_matplotlib_writes_it(tmp_path):
    fig, axes = batch.figure(2, 1)
    t = np.linspace(0, 20, 300)
    axes[0, 0].plot(t, np.sin(t), label="sin")
    axes[0, 0].legend()
    axes[1, 0].plot(t, np.exp(-t))
    axes[1, 0].set_yscale("log")
    axes[0, 0].set_title("title ζ")
    ours = style.save(fig, tmp_path / "ours.png", tight=False)
    fig.savefig(tmp_path / "mpl.png", dpi=style.DPI)  # matplotlib's writer (Pillow)
    batch.release(fig)
    a, b = Image.open(ours), Image.open(tmp_path / "mpl.png")
    assert a.size == b.size and a.mode == b.mode == "RGBA"
    assert np.array_equal(np.asarray(a), np.asarray(b))
    assert a.info["Software"] == b.info["Software"] and a.info["dpi"] == b.info["dpi"]
