"""Simulation results: named time series, and the files they are saved to.

``res.t`` is the time vector (an event time appears twice: the sample before the event and the
one after it; ``res.event_rows`` lists those pairs of rows); ``res["gen.1_1.delta"]`` a series by
name. Names are ``<kind>.<name>.<quantity>``: every variable of the system (``gen.1_1.omega``,
``bus.8.vr``) and every model output (``gen.1_1.p`` in MW, ``bus.8.v`` in pu, ``bus.8.angle`` in
rad); :func:`vscdyn.units.units` gives the unit of each. Series are ordered by element, then
quantity (``bus.1.v, bus.1.angle, ..., gen.1_1.delta, gen.1_1.omega, ...``).

``res.save("out.csv")`` (or ``.parquet``, ``.npz``) writes ``t`` and the series (all, or those
``vars`` selects by glob pattern), with a sidecar ``out.json`` beside it: the unit of every
column, the vscdyn version, the case, the events, the step, integrator and end time of the run,
and the event rows. :func:`read_results` reads such a file back (with its sidecar if present).
CSV holds the time exactly and the series to 10 significant digits; Parquet and NPZ hold
the values exactly.
"""

from __future__ import annotations

import dataclasses
import fnmatch
import json
import os
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._display import html_table, text
from .._io import (
    atomic_write,
    atomic_write_text,  # noqa: F401 - re-exported: the one atomic writer
)
from ..errors import VscdynError
from ..units import to_degrees, units
from .system import System

FORMATS = ("csv", "parquet", "npz")


class _Series:
    """Selection, units, event rows, tables and plots: shared by :class:`Results` (a run in
    memory) and :class:`StoredResults` (a run read back from a file)."""

    t: np.ndarray

    # subclasses provide names, __getitem__ and unit()
    names: list[str]

    def unit(self, name: str) -> str:  # pragma: no cover - overridden
        raise NotImplementedError

    def _candidates(self) -> list[str]:
        return self.names

    def select(self, *patterns: str) -> list[str]:
        """Series names matching the glob patterns (``"gen.*.omega"``), pattern by pattern, each
        pattern's matches in column order. A pattern that matches nothing is an error naming
        it."""
        pats = [p for pat in patterns for p in ([pat] if isinstance(pat, str) else pat)]
        cands = self._candidates()
        first = self.names
        chosen: list[str] = []
        for pat in pats:
            # the output series first; the other variables when no output series matches
            hits = ([n for n in first if fnmatch.fnmatchcase(n, pat)]
                    or [n for n in cands if fnmatch.fnmatchcase(n, pat)])
            if not hits and pat in self:
                hits = [pat]
            if not hits:
                q = pat.rsplit(".", 1)[-1].replace("*", "")
                like = [n for n in cands if q and n.endswith("." + q)][:6] or cands[:6]
                raise VscdynError(f"no series matches {pat!r}; series are named "
                                  f"<kind>.<name>.<quantity>, e.g. {', '.join(like)}")
            chosen += [h for h in hits if h not in chosen]
        return chosen

    def in_column_order(self, names: list[str]) -> list[str]:
        order = {n: i for i, n in enumerate(self._candidates())}
        return sorted(names, key=lambda n: order.get(n, len(order)))

    def __contains__(self, name: str) -> bool:  # pragma: no cover - overridden
        return name in self.names

    def values(self, name: str, degrees: bool | None = None) -> tuple[np.ndarray, str]:
        """``(values, unit)`` of a series; ``degrees`` converts angles to deg (True) or rad
        (False); ``None`` keeps them as they are held."""
        v, u = np.asarray(self[name], dtype=float), self.unit(name)
        if degrees and u == "rad":
            return np.rad2deg(v), "deg"
        if degrees is False and u == "deg":
            return np.deg2rad(v), "rad"
        return v, u

    @property
    def event_rows(self) -> list[tuple[int, int]]:
        """``(before, after)`` row pairs of the samples repeated at event times."""
        t = np.asarray(self.t)
        k = np.flatnonzero(np.diff(t) == 0)
        return [(int(i), int(i) + 1) for i in k]

    @property
    def event_times(self) -> list[float]:
        return sorted({float(self.t[a]) for _, a in self.event_rows})

    def to_pandas(self, vars: list[str] | None = None, degrees: bool | None = None):
        """A DataFrame indexed by time (``t``; event times appear twice, before and after)."""
        try:
            import pandas as pd
        except ImportError:  # pragma: no cover - depends on the environment
            raise ImportError("to_pandas needs pandas: pip install pandas") from None
        names = self.in_column_order(self.select(*vars)) if vars else self.names
        data = {n: self.values(n, degrees)[0] for n in names}
        return pd.DataFrame(data, index=pd.Index(np.asarray(self.t), name="t"))

    def plot(self, *patterns: str, **kwargs: Any):
        """Plot the series matching the glob patterns; see :func:`vscdyn.plot.plot_results`."""
        from ..plot import plot_results

        return plot_results(self, *patterns, **kwargs)


def _bus_polar(Z: np.ndarray, sys: System) -> tuple[np.ndarray, np.ndarray]:
    """``|V|`` and the angle of every bus over a trajectory (arrays ``(nt, nb)``), of
    ``V = vr + 1j * vi``.

    The system's variables begin with ``vr, vi`` of each bus in turn, so ``V`` is the complex
    view of the first ``2 nb`` columns (no copy of the trajectory); where a part is zero or
    not finite the view and the expression can differ (the sign of a zero, ``0 * inf``), and
    there the expression itself is evaluated."""
    nb = sys.nb
    pairs = (Z.dtype == np.float64 and Z.ndim == 2 and Z.strides[1] == Z.itemsize
             and np.array_equal(sys.vr_idx, np.arange(0, 2 * nb, 2))
             and np.array_equal(sys.vi_idx, sys.vr_idx + 1))
    if not pairs:
        V = Z[:, sys.vr_idx] + 1j * Z[:, sys.vi_idx]
        return np.abs(V), np.angle(V)
    V = Z[:, : 2 * nb].view(complex)
    vm, va = np.abs(V), np.angle(V)
    odd = ~(np.isfinite(V) & (V.real != 0) & (V.imag != 0))
    if odd.any():
        Vd = V.real[odd] + 1j * V.imag[odd]
        vm[odd] = np.abs(Vd)
        va[odd] = np.angle(Vd)
    return vm, va


@dataclass(repr=False)
class Results(_Series):
    t: np.ndarray
    Z: np.ndarray
    system: System
    status: str = "completed"  # or "loss_of_synchronism", "failed"
    message: str = ""
    stats: dict[str, Any] = field(default_factory=dict)
    #: ``(first sample, parameters of every block)`` from each parameter-changing event on
    segments: list[tuple[int, list[dict[str, np.ndarray]]]] = field(default_factory=list)
    #: how the run was made: case name and source, tf, dt, integrator, events (set by simulate)
    run: dict[str, Any] = field(default_factory=dict)
    _series: dict[str, np.ndarray] | None = None
    #: the simulated case (set by :func:`~vscdyn.sim.simulate.simulate`; for branch flows)
    case: Any = None

    # ----------------------------------------------------------------- access
    def _compute(self) -> dict[str, np.ndarray]:
        if self._series is not None:
            return self._series
        s: dict[str, np.ndarray] = {}
        sys = self.system
        vm, va = _bus_polar(self.Z, sys)
        for k, b in enumerate(sys.bus_names):
            s[f"bus.{b}.v"] = vm[:, k]
            s[f"bus.{b}.angle"] = va[:, k]
        segs = self.segments or [(0, None)]
        bounds = [i0 for i0, _ in segs] + [len(self.t)]
        for j, blk in enumerate(sys.blocks):
            m = blk.model
            current = {k: v.copy() for k, v in m.p.as_dict().items()}
            parts: dict[str, list[np.ndarray]] = {}
            for k, (i0, snap) in enumerate(segs):
                if snap is not None:
                    for name, val in snap[j].items():
                        getattr(m.p, name)[:] = val
                out = m.outputs(sys.local_trajectory(blk, self.Z[i0:bounds[k + 1]]))
                for q, arr in out.items():
                    parts.setdefault(q, []).append(np.asarray(arr, dtype=float).reshape(
                        bounds[k + 1] - i0, m.n))
            for name, val in current.items():
                getattr(m.p, name)[:] = val
            for q, arrs in parts.items():
                arr = np.concatenate(arrs, axis=0)
                for i, n in enumerate(m.names):
                    s[f"{m.kind}.{n}.{q}"] = arr[:, i]
        self._series = _by_element(s)
        return self._series

    @property
    def names(self) -> list[str]:
        """Output series names, by element then quantity (variables are available too, through
        ``res[name]``)."""
        return list(self._compute())

    def _candidates(self) -> list[str]:
        return self.names + [a for a in self.system.addresses if a not in self._compute()]

    def unit(self, name: str) -> str:
        return units(name)

    def __contains__(self, name: str) -> bool:
        return name in self._compute() or name in self.system.index

    def __getitem__(self, name: str) -> np.ndarray:
        s = self._compute()
        if name in s:
            return s[name]
        if name in self.system.index:
            return self.Z[:, self.system.index[name]]
        close = [n for n in list(s) + self.system.addresses if name.split(".")[-1] in n][:8]
        raise KeyError(f"no series {name!r}; series are named <kind>.<name>.<quantity>, "
                       f"e.g. {close or list(s)[:8]}")

    def final(self, name: str) -> float:
        return float(self[name][-1])

    def branch_power(self, line: str, at_bus: str | None = None) -> np.ndarray:
        """Complex power (MW + j Mvar) flowing into in-service branch ``line`` at its
        ``at_bus`` end (default: its from-end), from the bus voltages of every sample."""
        from ..errors import CaseError
        from ..network.ybus import branch_admittances

        case = self.case
        if case is None:
            raise CaseError("branch_power needs the results of simulate() (res.case is unset)")
        names = [b.name for b in case.branches if b.status]
        if line not in names:
            raise CaseError(f"branch_power: no in-service branch {line!r}; branches: "
                            f"{', '.join(names)}")
        f, t, yff, yft, ytf, ytt = branch_admittances(case)
        k = names.index(line)
        br = case.branch(line)
        if at_bus is not None and str(at_bus) not in (br.from_bus, br.to_bus):
            raise CaseError(f"branch_power: branch {line!r} ({br.from_bus}-{br.to_bus}) has "
                            f"no end at bus {at_bus!r}")
        sysm = self.system
        V = self.Z[:, sysm.vr_idx] + 1j * self.Z[:, sysm.vi_idx]
        vf, vt = V[:, f[k]], V[:, t[k]]
        if at_bus is not None and str(at_bus) == br.to_bus and br.to_bus != br.from_bus:
            s = vt * np.conj(ytf[k] * vf + ytt[k] * vt)
        else:
            s = vf * np.conj(yff[k] * vf + yft[k] * vt)
        return s * case.base_mva

    # ---------------------------------------------------------------- export
    def to_dict(self, include_states: bool = False) -> dict[str, np.ndarray]:
        d = {"t": self.t}
        d.update(self._compute())
        if include_states:
            for a, k in self.system.index.items():
                d.setdefault(a, self.Z[:, k])
        return d

    def metadata(self) -> dict[str, Any]:
        """What the sidecar records about the run (without the columns)."""
        from .._version import __version__

        run = dict(self.run)
        case = run.pop("case", {})
        stats = {k: v for k, v in self.stats.items() if k != "events"}
        return {"vscdyn_version": __version__, "case": case, "run": run,
                "event_log": list(self.stats.get("events", [])), "status": self.status,
                "message": self.message, "stats": stats}

    def save(self, path: str | os.PathLike, format: str | None = None, *,
             vars: list[str] | None = None, degrees: bool = False,
             include_states: bool = False, sidecar: bool = True) -> list[str]:
        """Write ``t`` and the series (all, or those the glob patterns ``vars`` select) as
        ``csv``, ``parquet`` or ``npz`` (by default from the file's suffix), and the sidecar
        ``<stem>.json``; ``degrees`` writes angles in degrees. Returns the files written."""
        names = self.in_column_order(self.select(*vars)) if vars else (
            list(self.to_dict(include_states))[1:])
        cols = {"t": np.asarray(self.t, dtype=float)}
        for n in names:
            v = np.asarray(self[n], dtype=float)
            cols[n] = to_degrees(n, v) if degrees else v
        col_units = {n: units(n, degrees) for n in cols}
        return write_columns(path, cols, col_units, self.metadata(), format=format,
                             degrees=degrees, sidecar=sidecar)

    def to_csv(self, path: str | os.PathLike, include_states: bool = False) -> None:
        """Write ``t`` and every series as CSV columns, with the sidecar ``<stem>.json``."""
        self.save(path, "csv", include_states=include_states)

    # ----------------------------------------------------------------- display
    def _summary(self) -> list[tuple[str, str]]:
        case = self.run.get("case", {}).get("name", "")
        t = np.asarray(self.t)
        span = f"{t[0]:g} to {t[-1]:g} s, {len(t)} samples" if len(t) else "no samples"
        ev = self.stats.get("events", [])
        rows = [("case", case or "?"), ("time", span), ("series", str(len(self.names))),
                ("status", self.status + (f" ({self.message})" if self.message else ""))]
        if self.run.get("dt") is not None:
            rows.append(("step", f"dt = {self.run['dt']:g} s, {self.run.get('integrator', '')}"))
        if ev:
            rows.append(("events", "; ".join(ev[:4]) + (f"; ... ({len(ev)})" if len(ev) > 4
                                                         else "")))
        return rows

    def __repr__(self) -> str:
        return text("Results", self._summary())

    def _repr_html_(self) -> str:
        return html_table("Results", self._summary())


class StoredResults(_Series):
    """A results file read back: ``t``, the columns, their units and the sidecar's record."""

    def __init__(self, t: np.ndarray, columns: dict[str, np.ndarray], units_: dict[str, str],
                 meta: dict[str, Any], path: str):
        self.t = t
        self.columns = columns
        self._units = units_
        self.meta = meta
        self.path = path

    @property
    def names(self) -> list[str]:
        return list(self.columns)

    def __contains__(self, name: str) -> bool:
        return name in self.columns

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "t":
            return self.t
        if name not in self.columns:
            raise KeyError(f"{self.path}: no column {name!r}; columns: "
                           f"{', '.join(self.names[:8])}{', ...' if len(self.names) > 8 else ''}")
        return self.columns[name]

    def unit(self, name: str) -> str:
        return self._units.get(name) or units(name, bool(self.meta.get("degrees")))

    @property
    def event_log(self) -> list[str]:
        return list(self.meta.get("event_log", []))

    def _summary(self) -> list[tuple[str, str]]:
        t = self.t
        span = f"{t[0]:g} to {t[-1]:g} s, {len(t)} samples" if len(t) else "no samples"
        rows = [("file", os.path.basename(self.path)),
                ("case", self.meta.get("case", {}).get("name", "?")), ("time", span),
                ("series", str(len(self.columns)))]
        if self.meta.get("status"):
            rows.append(("status", self.meta["status"]))
        return rows

    def __repr__(self) -> str:
        return text("StoredResults", self._summary())

    def _repr_html_(self) -> str:
        return html_table("StoredResults", self._summary())


def _by_element(s: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The series grouped by element (``<kind>.<name>``, in order of first appearance)."""
    groups: dict[str, list[str]] = {}
    for n in s:
        groups.setdefault(n.rsplit(".", 1)[0], []).append(n)
    return {n: s[n] for g in groups.values() for n in g}


def _jsonable(x: Any) -> Any:
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return {"type": type(x).__name__, **{k: _jsonable(v) for k, v in
                                             dataclasses.asdict(x).items()}}
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    return x


def sidecar_path(path: str | os.PathLike) -> str:
    root, _ = os.path.splitext(os.fspath(path))
    return root + ".json"


def _format_of(path: str, format: str | None) -> str:
    fmt = (format or os.path.splitext(path)[1].lstrip(".") or "csv").lower()
    if fmt not in FORMATS:
        raise VscdynError(f"{path}: unknown results format {fmt!r}; use one of "
                          f"{', '.join(FORMATS)} (or the suffix .csv, .parquet, .npz)")
    return fmt


def write_columns(path: str | os.PathLike, cols: dict[str, np.ndarray],
                  col_units: dict[str, str], meta: dict[str, Any], *, format: str | None = None,
                  degrees: bool = False, sidecar: bool = True) -> list[str]:
    """Write the columns (the first is ``t``) in a format, and the sidecar."""
    path = os.fspath(path)
    fmt = _format_of(path, format)
    if sidecar and os.path.splitext(path)[1].lower() == ".json":
        raise VscdynError(f"{path}: a results file cannot end in .json (that is its sidecar)")
    names = list(cols)
    if fmt == "csv":
        data = np.column_stack([cols[n] for n in names])
        atomic_write(path, lambda fh: _write_csv(fh, names, data))
    elif fmt == "npz":
        arrays = {"__columns__": np.array(names)}
        arrays.update({f"c{i}": cols[n] for i, n in enumerate(names)})
        atomic_write(path, lambda fh: np.savez(fh, **arrays), binary=True)
    else:
        pd = _pandas_for("parquet")
        df = pd.DataFrame({n: cols[n] for n in names})
        atomic_write(path, lambda fh: df.to_parquet(fh, index=False), binary=True)
    written = [path]
    if sidecar:
        t = cols["t"]
        side = dict(meta, file=os.path.basename(path), format=fmt, degrees=bool(degrees),
                    columns=names, units=col_units,
                    event_rows=[[int(i), int(i) + 1] for i in np.flatnonzero(np.diff(t) == 0)])
        text = json.dumps(_jsonable(side), indent=1, allow_nan=True) + "\n"
        atomic_write(sidecar_path(path), lambda fh: fh.write(text))
        written.append(sidecar_path(path))
    return written


def _pandas_for(fmt: str):
    try:
        import pandas as pd
        if fmt == "parquet":
            import pyarrow  # noqa: F401
    except ImportError:
        raise VscdynError(f"the {fmt} format needs pandas and pyarrow: "
                          "pip install 'vscdyn[parquet]'") from None
    return pd


def read_results(path: str | os.PathLike) -> StoredResults:
    """Read a results file written by :meth:`Results.save` (``csv``, ``parquet`` or ``npz``)
    and its sidecar ``<stem>.json`` if it is there."""
    path = os.fspath(path)
    fmt = _format_of(path, None)
    if not os.path.exists(path):
        raise VscdynError(f"{path}: no such results file")
    try:
        if fmt == "csv":
            with open(path, encoding="utf-8") as fh:
                names = fh.readline().strip().split(",")
                with warnings.catch_warnings():  # "input contained no data": reported below
                    warnings.simplefilter("ignore", UserWarning)
                    data = np.loadtxt(fh, delimiter=",", ndmin=2)
            if data.size == 0:
                raise VscdynError(f"{path}: a results file without data rows")
            if data.shape[1] != len(names):
                raise VscdynError(f"{path}: the header names {len(names)} columns, the rows "
                                  f"hold {data.shape[1]}; not a vscdyn csv results file")
            cols = {n: data[:, i] for i, n in enumerate(names)}
        elif fmt == "npz":
            with np.load(path, allow_pickle=False) as z:
                names = [str(n) for n in z["__columns__"]]
                cols = {n: z[f"c{i}"] for i, n in enumerate(names)}
        else:
            df = _pandas_for("parquet").read_parquet(path)
            cols = {str(n): df[n].to_numpy(dtype=float) for n in df.columns}
    except (ValueError, KeyError, OSError) as exc:
        raise VscdynError(f"{path}: not a vscdyn {fmt} results file ({exc})") from None
    if "t" not in cols:
        raise VscdynError(f"{path}: no time column 't'")
    meta: dict[str, Any] = {}
    side = sidecar_path(path)
    if os.path.exists(side):
        try:
            with open(side, encoding="utf-8") as fh:
                meta = json.load(fh)
        except (ValueError, OSError) as exc:
            raise VscdynError(f"{side}: unreadable sidecar ({exc})") from None
    t = cols.pop("t")
    return StoredResults(t, cols, dict(meta.get("units", {})), meta, path)


def _write_csv(fh, names: list[str], data: np.ndarray, max_changes: int = 16) -> None:
    """Time exactly (shortest repr), the series to 10 significant digits (``%.10g``).

    A series that changes value (bit for bit) at most ``max_changes`` times over the run
    (a constant, a flag) is formatted once per stretch between its changes and written into
    the row format of that stretch, so each row formats only the others: the same bytes
    as formatting every value."""
    fh.write(",".join(names) + "\n")
    if data.shape[1] == 1:
        fh.writelines(f"{float(x)!r}\n" for x in data[:, 0])
        return
    n = data.shape[0]
    if n == 0:
        return
    body = data[:, 1:]
    bits = np.ascontiguousarray(body, dtype=np.float64).view(np.int64)  # (changes, bitwise)
    changed = bits[1:] != bits[:-1]
    few = np.count_nonzero(changed, axis=0) <= max_changes
    fixed, cols = body[:, few], np.flatnonzero(few).tolist()
    rest = np.column_stack([data[:, 0], body[:, ~few]]).astype(float).tolist()
    starts = np.flatnonzero(np.r_[True, changed[:, few].any(axis=1)]).tolist()
    for a, b in zip(starts, starts[1:] + [n], strict=True):
        cells = ["%.10g"] * body.shape[1]
        for j, v in zip(cols, fixed[a].tolist(), strict=True):
            cells[j] = "%.10g" % v  # noqa: UP031 - the very formatting of the rows
        fmt = "%r," + ",".join(cells) + "\n"
        fh.writelines([fmt % tuple(r) for r in rest[a:b]])
