"""The one style of vscdyn's figures: sizes, line widths, grid, event markers, saving.

Every figure of the package (results, eigenvalues, the paper's figures, sweeps) is made through
these functions, so that they look alike and are written the same way (atomically, with the
permissions of the umask).
"""

from __future__ import annotations

import os
from typing import Any

FIGSIZE = (7.0, 4.0)
DPI = 110
LINEWIDTH = 1.3
GRID_ALPHA = 0.3
LEGEND_FONTSIZE = 8
TITLE_FONTSIZE = 10
EVENT_STYLE = {"color": "0.45", "lw": 0.8, "ls": ":"}
#: most lines a legend lists; beyond it the legend is left out (the title says how many)
MAX_LEGEND = 12
#: savefig options by format: PNGs with zlib's fastest level (the same pixels as the default
#: level 6; the file about 10 % larger, its encoding about half the time)
_SAVE_KW = {"png": {"pil_kwargs": {"compress_level": 1}}}


def batch() -> None:
    """Choose the non-interactive Agg backend for figures that are only written to files (the
    command line, the paper's job), unless pyplot is in use already or MPLBACKEND is set."""
    import sys

    if "matplotlib.pyplot" not in sys.modules and not os.environ.get("MPLBACKEND"):
        import matplotlib

        matplotlib.use("Agg")


def pyplot():
    """``matplotlib.pyplot`` (on the backend matplotlib chooses: inline in Jupyter, a window on
    a desktop, Agg without a display)."""
    import matplotlib.pyplot as plt

    return plt


def figsize(nrows: int = 1, height: float | None = None) -> tuple[float, float]:
    """The size (inches) of a figure of ``nrows`` panels: the style's width, and ``height``
    or the style's height for one panel, 2.2 in more per further panel."""
    h = height if height is not None else (FIGSIZE[1] if nrows == 1 else 1.2 + 2.2 * nrows)
    return (FIGSIZE[0], h)


def figure(nrows: int = 1, ncols: int = 1, height: float | None = None, **kw: Any):
    """A new figure and its axes array (always 2-D)."""
    plt = pyplot()
    kw.setdefault("sharex", nrows > 1)
    return plt.subplots(nrows, ncols, figsize=figsize(nrows, height), squeeze=False, **kw)


def finish(ax, xlabel: str | None = None, ylabel: str | None = None,
           title: str | None = None, legend: bool = True) -> None:
    """Grid, labels, title and (if the axes has labelled lines, and not too many) a legend."""
    if xlabel is not None:
        ax.set_xlabel(xlabel)
    if ylabel is not None:
        ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=TITLE_FONTSIZE)
    ax.grid(True, alpha=GRID_ALPHA)
    handles, labels = ax.get_legend_handles_labels()
    if legend and handles and len(handles) <= MAX_LEGEND:
        ax.legend(fontsize=LEGEND_FONTSIZE)


def mark_events(ax, times: list[float], legend: bool = True) -> None:
    """A dotted vertical line at each event time (``gid="event"``); the first one is labelled
    "event" for the legend."""
    for k, te in enumerate(times):
        ax.axvline(te, gid="event", label="event" if legend and k == 0 else None, **EVENT_STYLE)


def event_caption(times: list[float], labels: list[str], n: int = 3) -> str:
    """``"events: 1 s fault on at bus 8; 1.1 s ..."`` (the first ``n``)."""
    parts = [f"{te:g} s {lab}".rstrip() for te, lab in zip(times, labels, strict=False)]
    more = f"; ... ({len(parts)} in all)" if len(parts) > n else ""
    return ("events: " + "; ".join(parts[:n]) + more) if parts else ""


def fixed_layout(fig, left: float = 1.0, right: float = 0.2, bottom: float = 0.5,
                 top: float = 0.35, hspace: float = 0.25, wspace: float = 1.0) -> None:
    """Margins and gaps between panels fixed in inches (the figure's size is kept): the
    layout ``tight_layout`` would find for labels of the usual widths (tick labels of up to
    about seven characters, one line of axis label and title), without measuring every text
    of the figure once more before it is drawn. ``top`` holds one line of title."""
    w, h = fig.get_size_inches()
    axes = fig.axes
    nrows = max((a.get_subplotspec().get_geometry()[0] for a in axes
                 if a.get_subplotspec() is not None), default=1)
    ncols = max((a.get_subplotspec().get_geometry()[1] for a in axes
                 if a.get_subplotspec() is not None), default=1)
    inner_h = h - bottom - top
    inner_w = w - left - right
    # matplotlib's hspace/wspace are fractions of the mean panel height/width
    ph = (inner_h - hspace * (nrows - 1)) / nrows
    pw = (inner_w - wspace * (ncols - 1)) / ncols
    fig.subplots_adjust(left=left / w, right=1 - right / w, bottom=bottom / h, top=1 - top / h,
                        hspace=hspace / ph if nrows > 1 else 0.2,
                        wspace=wspace / pw if ncols > 1 else 0.2)


def save(fig, path: str | os.PathLike, tight: bool = True) -> str:
    """Write a figure (format from the suffix, PNG by default) atomically, with the umask's
    permissions; ``tight`` applies ``tight_layout`` first. Returns the path."""
    from .._io import atomic_write
    from . import png

    path = os.fspath(path)
    fmt = os.path.splitext(path)[1].lstrip(".").lower() or "png"
    if tight:
        fig.tight_layout()
    data = png.figure_png(fig, DPI) if fmt == "png" else None
    if data is not None:  # the Agg canvas's pixels, encoded here (:mod:`.png`)
        atomic_write(path, lambda fh: fh.write(data), binary=True)
        return path
    kw = _SAVE_KW.get(fmt, {})
    atomic_write(path, lambda fh: fig.savefig(fh, dpi=DPI, format=fmt, **kw), binary=True)
    return path


def close(fig) -> None:
    pyplot().close(fig)


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def plain_log_labels(axis) -> None:
    """Decade labels of a log or symlog axis (``axis``: ``ax.yaxis``, after its scale is set)
    written as plain text, ``10⁻⁶``, instead of mathtext's ``$10^{-6}$``: the same labels,
    without parsing each one (pyparsing) in every new figure. Labels of other forms (between
    decades) are left to mathtext."""
    axis.set_major_formatter(_plain_log_formatter()(base=axis.get_major_formatter()._base))


def _plain_log_formatter():
    from matplotlib.ticker import LogFormatterSciNotation

    class PlainLogFormatter(LogFormatterSciNotation):
        def __call__(self, x, pos=None):
            s = super().__call__(x, pos)
            if not (s.startswith(r"$\mathdefault{") and s.endswith("}$")):
                return s
            body = s[len(r"$\mathdefault{"):-2]
            sign = "−" if body.startswith("-") else ""
            body = body.lstrip("-")
            if body.isdigit():
                return sign + body
            head, sep, exp = body.partition("^{")
            if sep and head.isdigit() and exp.endswith("}") and exp[:-1].lstrip("-").isdigit():
                return sign + head + exp[:-1].translate(_SUPERSCRIPT)
            return s

    return PlainLogFormatter
