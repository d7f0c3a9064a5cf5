"""Figures drawn only to be written to files, in a long-lived process that draws many (the
paper job's workers): made without pyplot (a ``Figure`` on its own Agg canvas, whatever the
process's backend; nothing shown, nothing registered), and reused.

A figure given back with :func:`release` is kept, one per layout (rows, columns, shared x
axis), and handed out again by the next :func:`figure` of that layout emptied and set to the
size asked for (:func:`_reset`): its axes and their tick objects are made once per layout and
process instead of once per figure, and, while the size stays, its canvas and renderer (with
the renderer's caches of text extents and parsed mathtext). Emptied means drawn as a new
figure would be: every artist removed, titles, labels, scales, limits, the colour cycle,
legends and the figure's title reset (``tests/outputs/test_batch_figures.py`` compares the
files with those of new figures, drawn in either order and at other sizes). matplotlib's
settings (``rcParams``: fonts, tick sizes) are those in force when the layout's figure was
first made; :func:`clear` after changing them.
"""

from __future__ import annotations

import threading
from typing import Any

from . import style

_POOL: dict[tuple, Any] = {}
_LOCK = threading.Lock()
_SUBPLOT_PARAMS = ("left", "right", "bottom", "top", "wspace", "hspace")
#: figures made since the process started (new ones, not reused)
made = 0


def figure(nrows: int = 1, ncols: int = 1, figsize: tuple[float, float] | None = None,
           height: float | None = None, sharex: bool | None = None):
    """A figure and its axes array (always 2-D), of :func:`vscdyn.plot.style.figure`'s sizes
    unless ``figsize`` is given; an emptied one of the same layout if one was released."""
    if figsize is None:
        figsize = style.figsize(nrows, height)
    sharex = nrows > 1 if sharex is None else bool(sharex)
    figsize = (float(figsize[0]), float(figsize[1]))
    key = (nrows, ncols, sharex)
    with _LOCK:
        kept = _POOL.pop(key, None)
    if kept is not None:
        fig, axes = kept
        try:
            _reset(fig, figsize)
        except Exception:  # noqa: BLE001, S110 - matplotlib internals of another version:
            pass  # that figure is dropped (never registered with pyplot) and a new one made
        else:
            return fig, axes
    return _new(key, figsize)


def _new(key: tuple, figsize: tuple[float, float]):
    global made
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    nrows, ncols, sharex = key
    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, sharex=sharex, squeeze=False)
    fig._vscdyn_batch = (key, axes)
    made += 1
    return fig, axes


def release(fig) -> None:
    """Give back a figure of :func:`figure` once written (it is kept for the next figure of
    its layout, replacing any kept before); any other figure is closed
    (:func:`vscdyn.plot.style.close`)."""
    kept = getattr(fig, "_vscdyn_batch", None)
    if kept is None:
        style.close(fig)
        return
    key, axes = kept
    with _LOCK:
        _POOL[key] = (fig, axes)


def clear() -> None:
    """Forget the kept figures (the next ones are made anew)."""
    with _LOCK:
        _POOL.clear()


def _reset(fig, figsize: tuple[float, float]) -> None:
    """Empty a figure of :func:`figure` for the next one of its layout, of size ``figsize``
    (inches)."""
    from matplotlib import rcParams
    from matplotlib.transforms import Bbox

    if tuple(fig.get_size_inches()) != figsize:
        fig.set_size_inches(figsize)
    for ax in fig.axes:
        if ax.legend_ is not None:
            ax.legend_.remove()
        for artist in list(ax._children):
            artist.remove()
        for loc in ("center", "left", "right"):
            if ax.get_title(loc):
                ax.set_title("", loc=loc)
        ax.set_xlabel("")
        ax.set_ylabel("")
        ax.set_prop_cycle(None)
        for axis in (ax.xaxis, ax.yaxis):
            axis.set_tick_params(which="both", gridOn=False, grid_alpha=rcParams["grid.alpha"])
        for axis, scale in ((ax.xaxis, ax.set_xscale), (ax.yaxis, ax.set_yscale)):
            if axis.get_scale() != "linear":
                scale("linear")
        ax.dataLim.set_points(Bbox.null().get_points())
        # the limits of a new axes: lines partly in axes coordinates (axvline) pass through
        # them on their way to the data limits
        ax.viewLim.set_points(Bbox.unit().get_points())
        ax.ignore_existing_data_limits = True
        ax.set_autoscale_on(True)
        ax._request_autoscale_view()
        ax.set_aspect("auto")
    # the panels where a new figure has them until it is laid out: they too take part in
    # the data limits of lines in axes coordinates
    fig.subplots_adjust(**{k: rcParams[f"figure.subplot.{k}"] for k in _SUBPLOT_PARAMS})
    for text in list(fig.texts):
        text.remove()
    fig._suptitle = None
    for legend in list(fig.legends):
        legend.remove()
