"""The model contract.

Every dynamic device family is a subclass of :class:`Model`. One object holds *all* instances
of that model in a case, and its equations are numpy code vectorised over the instances.

The contract (the assembly in :mod:`vscdyn.sim.system` relies on each rule):

1. **Named variables.** ``states`` (differential), ``algebs`` (own algebraic variables) and
   ``links`` (variables owned by somebody else: a bus voltage, a machine's field voltage) are
   tuples of names. Equations read them by name through a :class:`VarView`
   (``v.delta``, ``v.vr``), never by position.
2. **Addresses.** A variable's global address is ``"<kind>.<instance name>.<var>"``, e.g.
   ``gen.1_1.delta`` or ``bus.8.vr``. ``link_addresses`` maps each link to an address template
   filled from the instance's attributes (``"bus.{bus}.vr"``); ``link_fallbacks`` gives an
   optional link the address it reads when no device provides the first one.
3. **Residual.** :meth:`Model.residual` returns a dict keyed by variable name:
   for a state ``s`` the right-hand side ``f_s`` of ``T_s * ds/dt = f_s``; for an own algebraic
   variable ``a`` the residual ``g_a`` of ``0 = g_a``; for a link ``l`` an *additive contribution*
   to the equation that owns ``l`` (a current injected into a bus, a field voltage delivered to
   a machine). Absent keys are zero. It must be valid for arrays of any trailing shape, so that
   outputs can be evaluated over a whole trajectory at once.
4. **Mass.** :meth:`Model.mass` gives ``T_s`` per state (default 1). ``T_s = 0`` turns the state
   into an algebraic variable (a lag with zero time constant becomes its input).
5. **Non-windup limits.** ``nonwindup`` maps a state to ``(lower, upper)`` parameter names; the
   assembly stops the state at its limit (derivative zeroed while pushing outward, state clipped
   after each step).
6. **Initialisation.** :meth:`Model.init` is called in ``init_order`` order (sources and machines
   first, then exciters, stabilisers, governors, converters), after the power flow. It reads the
   values of its links from ``z`` (already set by the network and earlier models) and writes its
   own states and algebraic variables so that every residual is zero; it may set parameters
   (e.g. a voltage reference) for that purpose. A state that integrates by design at the
   operating point (a storage's state of charge) is listed in ``unsteady_states``: the
   initial-equilibrium check leaves its equation out.
7. **Jacobian.** By default the assembly builds the model's Jacobian by finite differences over
   its local variables, vectorised over the instances (instances are independent, so one
   perturbation per local variable gives every instance's column). A model may override
   :meth:`Model.jacobian` with an analytic one; tests compare the two.
8. **Outputs.** :meth:`Model.outputs` returns named series (``p``, ``q``, ``w``...) computed from
   the variables; published as ``"<kind>.<name>.<quantity>"``.
9. **Scalar path (optional).** numpy's per-call overhead dominates for a handful of instances,
   so a model may also override :meth:`Model.residual_scalar`: the residual of *one* instance,
   ``v`` and ``p`` holding Python floats (its local variables; its parameters plus the
   per-instance values of the attributes named in ``scalar_constants``, from
   :meth:`Model.scalar_params`), returning a dict of Python floats with the keys of
   :meth:`Model.residual`. The assembly then uses it for every evaluation at one point (the
   Newton iterations) of a model with at most ``scalar_max_n`` instances, and ``residual``
   for the rest (the stacked-difference Jacobian, trajectories). The two must agree to
   rounding (the assembly compares them at its first scalar evaluation of each model); where
   Python raises (``ArithmeticError``, ``ValueError``: a division by zero or an overflow
   where numpy would return inf or nan) the assembly uses ``residual``. The usual way to keep
   one copy of the equations is to write them once against an operations namespace,
   :data:`NP_OPS` (arrays) or :data:`PY_OPS` (floats). The parameter arrays are rows of one
   matrix, ``_pmat``, whose bytes key the cache of the floats: change parameters in place (a
   rebound array is re-linked into the matrix at the next call); the ``scalar_constants`` are
   re-read whenever a parameter changes, so they must follow from the parameters.
   Variables arrive as a namedtuple (read-only attributes). Models without this method
   (e.g. the damping controllers) keep the numpy residual everywhere.
10. **Equations written once.** A model should define :meth:`Model.equations`
   ``(v, p, ops, t)`` instead of ``residual``/``residual_scalar``: the base class then gives
   both (``ops`` = :data:`NP_OPS` with ``p`` = the parameter arrays, or :data:`PY_OPS` with one
   instance's floats; in both ``p`` also holds the ``scalar_constants``, the constants a model
   derives from its parameters in :meth:`Model.check`), and a compiled evaluator can trace the
   same function. Inside it, every
   non-arithmetic operation goes through ``ops`` (``ops.where``, ``ops.clip``, ``ops.exp``,
   ...), never ``np.`` or ``math.`` directly, and there is no Python ``if`` on a variable's
   value (use ``ops.where``); ``if`` on a parameter-free, structural choice is fine.
11. **Discrete logic (optional).** Protections and other logic that switch a device between
   modes (a converter bypassed or blocked, a relay) live in :meth:`Model.discrete`
   ``(v, t)``: called after each accepted time step with the model's variables at ``t``, it
   may change parameters in place (mode flags the equations read, timers) and returns one log
   line per action. When it returns any, the simulator treats the instant like an event: the
   action is logged in the results (``stats["events"]``), the algebraic variables are
   re-solved, and outputs after it are evaluated with the new parameters. The check is
   sampled at the time step (a relay's sampling delay of at most one step). A model may add
   :meth:`Model.discrete_idle` ``(z, gidx, pos)``: a cheap test, on the system's vector,
   that :meth:`Model.discrete` would do nothing at this point (then it is not called).
12. **Family.** ``family`` names the model's family, declared once in
   :mod:`vscdyn.models.families` (the variables, links and parameters every member shares, and
   the roles the engine reads: rotor angle, trip switch, machine provider). :func:`register`
   checks the model against it and adds the family's shared links the model does not list.
13. **Steady state.** A device that changes the power flow (a converter's draw, a UPFC's
   injections and losses) owns that too: :meth:`Model.steady_state` solves the power flow of a
   case holding it (models with the same ``steady_state_group`` share one solution) and writes
   the set-points it needs into the device records; :meth:`Model.init` then starts the
   dynamic model from that solution. The engine calls the protocol, never a device by name.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any, ClassVar

import numpy as np

from ..errors import CaseError
from .families import check_declaration


@dataclass(frozen=True)
class Param:
    """A model parameter: name, default (None = required), unit and description."""

    name: str
    default: float | None = None
    unit: str = "pu"
    description: str = ""
    positive: bool = False  # must be > 0
    nonnegative: bool = False  # must be >= 0


class VarView:
    """Attribute access to named rows of an array: ``v.delta`` is ``u[k]`` for ``delta``.

    The rows are views into ``u`` held in the instance dictionary (attribute reads are plain
    dictionary look-ups: this object is built at every residual evaluation); assignment writes
    into ``u``.
    """

    def __init__(self, u: np.ndarray, pos: dict[str, int]):
        d = self.__dict__
        d.update(zip(pos, u, strict=True))
        d["_u"] = u
        d["_pos"] = pos

    def __getattr__(self, name: str) -> np.ndarray:
        raise AttributeError(name)

    def __setattr__(self, name: str, value: Any) -> None:
        self._u[self._pos[name]] = value

    def __getitem__(self, name: str) -> np.ndarray:
        return self._u[self._pos[name]]


class ParamView:
    """Parameters of all instances, as attribute-accessible arrays.

    ``_stamp`` (not a parameter) counts the attributes rebound after construction, so that the
    scalar path's cache (:meth:`Model.scalar_params`) notices an array replaced by another."""

    __slots__ = ("__dict__", "_stamp")

    def __init__(self, values: dict[str, np.ndarray]):
        self.__dict__.update(values)
        object.__setattr__(self, "_stamp", 0)

    def __setattr__(self, name: str, value: Any) -> None:
        object.__setattr__(self, name, value)
        object.__setattr__(self, "_stamp", self._stamp + 1)

    def __getstate__(self) -> dict[str, np.ndarray]:
        return self.__dict__.copy()

    def __setstate__(self, values: dict[str, np.ndarray]) -> None:
        # unpickled arrays are copies, no longer rows of the model's matrix: count as rebound
        self.__dict__.update(values)
        object.__setattr__(self, "_stamp", -1)

    def as_dict(self) -> dict[str, np.ndarray]:
        return dict(self.__dict__)


class Floats:
    """A plain attribute namespace (one instance's Python floats in the scalar path)."""


def _cis_np(x: np.ndarray) -> np.ndarray:
    return np.exp(1j * x)


def _cis_py(x: float) -> complex:
    return complex(math.cos(x), math.sin(x))


def _clip_py(x: float, lo: float, hi: float) -> float:
    return min(max(x, lo), hi)


def _where_py(c: bool, a: Any, b: Any) -> Any:
    return a if c else b


#: operations on numpy arrays, for equations written once for arrays and floats (rule 9)
NP_OPS = SimpleNamespace(maximum=np.maximum, minimum=np.minimum, clip=np.clip, where=np.where,
                         sqrt=np.sqrt, cos=np.cos, sin=np.sin, tanh=np.tanh, cis=_cis_np,
                         exp=np.exp, log=np.log, abs=np.abs, atan2=np.arctan2, sign=np.sign,
                         all=np.all, flag=lambda b: np.asarray(b, dtype=float),
                         num=lambda x: x)
#: the same operations on Python numbers (``where`` evaluates both branches, as numpy does;
#: ``cis(x) = exp(jx)``)
PY_OPS = SimpleNamespace(maximum=max, minimum=min, clip=_clip_py, where=_where_py,
                         sqrt=math.sqrt, cos=math.cos, sin=math.sin, tanh=math.tanh,
                         cis=_cis_py, exp=math.exp, log=math.log, abs=abs, atan2=math.atan2,
                         sign=lambda x: float((x > 0) - (x < 0)),
                         all=bool, flag=float, num=float)


class Model:
    """Base class of all device models; see the module docstring for the contract."""

    name: ClassVar[str] = ""  # model name, e.g. "GENROU"
    kind: ClassVar[str] = ""  # address prefix, e.g. "gen"
    #: the family (rule 12): a key of :data:`vscdyn.models.families.FAMILIES`
    family: ClassVar[str] = ""
    init_order: ClassVar[int] = 50
    states: ClassVar[tuple[str, ...]] = ()
    algebs: ClassVar[tuple[str, ...]] = ()
    links: ClassVar[tuple[str, ...]] = ()
    link_addresses: ClassVar[dict[str, str]] = {}
    #: where a link reads when its address is provided by no device (an optional input,
    #: e.g. an exciter's compensated voltage: the terminal voltage without a compensator)
    link_fallbacks: ClassVar[dict[str, str]] = {}
    params: ClassVar[tuple[Param, ...]] = ()
    nonwindup: ClassVar[dict[str, tuple[str, str]]] = {}
    #: states not at rest at the operating point by design (rule 6)
    unsteady_states: ClassVar[tuple[str, ...]] = ()
    #: series names published by :meth:`outputs`, for documentation and CSV column order
    output_names: ClassVar[tuple[str, ...]] = ()
    #: attributes (arrays over the instances) that :meth:`scalar_params` adds to the parameters
    scalar_constants: ClassVar[tuple[str, ...]] = ()
    #: the assembly uses :meth:`residual_scalar` (when overridden) up to this many instances
    scalar_max_n: ClassVar[int] = 8
    #: parameters defaulted from the generator record (parameter -> ``Generator`` attribute),
    #: beyond those of the family's ``generator_params``
    generator_params: ClassVar[dict[str, str]] = {}
    #: models with the same non-empty group share one steady-state solution (rule 13)
    steady_state_group: ClassVar[str] = ""

    def __init__(self, names: list[str], values: list[dict[str, Any]],
                 attrs: list[dict[str, str]] | None = None, source: str | None = None):
        """``names``: instance names; ``values``: parameter dicts; ``attrs``: the strings the
        link templates use (``bus``, ``gen``...)."""
        self.names = list(names)
        self.n = len(self.names)
        self.attrs = attrs or [{} for _ in names]
        self.source = source
        known = {p.name for p in self.params}
        cols: dict[str, np.ndarray] = {}
        for p in self.params:
            col = np.empty(self.n)
            for i, vals in enumerate(values):
                x = vals.get(p.name, p.default)
                if x is None:
                    raise CaseError(
                        f"{self.name} {self.names[i]!r}: parameter {p.name!r} is required "
                        f"({p.description})", source)
                try:
                    col[i] = float(x)
                except (TypeError, ValueError):
                    raise CaseError(f"{self.name} {self.names[i]!r}: parameter {p.name!r} must "
                                    f"be a number, got {x!r}", source) from None
                if p.positive and not col[i] > 0:
                    raise CaseError(f"{self.name} {self.names[i]!r}: parameter {p.name!r} must "
                                    f"be positive, got {col[i]}", source)
                if p.nonnegative and not col[i] >= 0:
                    raise CaseError(f"{self.name} {self.names[i]!r}: parameter {p.name!r} must "
                                    f"be non-negative, got {col[i]}", source)
            cols[p.name] = col
        for i, vals in enumerate(values):
            unknown = set(vals) - known
            if unknown:
                raise CaseError(
                    f"{self.name} {self.names[i]!r}: unknown parameter(s) {sorted(unknown)}; "
                    f"known: {sorted(known)}", source)
        self.p = ParamView(cols)
        # the parameter arrays are the rows of one matrix (one ``tobytes`` keys the scalar
        # path's cache, :meth:`scalar_params`)
        self._scalar_cache: tuple[bytes, list[Floats]] | None = None
        self._link_params()
        self.check()

    # ---------------------------------------------------------------- contract
    @classmethod
    def local_names(cls) -> tuple[str, ...]:
        return cls.states + cls.algebs + cls.links

    def check(self) -> None:
        """Extra parameter checks (override); raise CaseError naming the instance."""

    def mass(self) -> dict[str, np.ndarray]:
        """``T_s`` of each state (default 1); 0 makes a state algebraic."""
        return {}

    def equations(self, v: Any, p: Any, ops: SimpleNamespace, t: Any) -> dict[str, Any]:
        """Rule 10: the model's equations, written once (the single source).

        ``v`` holds the local variables, ``p`` the parameters, ``ops`` the operations
        (:data:`NP_OPS` on arrays over all instances, :data:`PY_OPS` on one instance's floats,
        or a compiled evaluator's own). Returns the dict of :meth:`residual`. A model that
        defines it gets :meth:`residual` and :meth:`residual_scalar` from the base class."""
        raise NotImplementedError

    @classmethod
    def has_equations(cls) -> bool:
        """True when the model writes its equations once, in :meth:`equations`."""
        return cls.equations is not Model.equations

    def residual(self, v: VarView, t: float) -> dict[str, np.ndarray]:
        """Rule 3; by default :meth:`equations` on arrays."""
        if not self.has_equations():  # pragma: no cover
            raise NotImplementedError(f"{self.name}: neither residual nor equations defined")
        return self.equations(v, self.array_params(), NP_OPS, t)

    def array_params(self) -> Any:
        """What :meth:`equations` receives as ``p`` on arrays: the parameters, plus the
        ``scalar_constants`` (arrays over the instances) when the model has any."""
        if not self.scalar_constants:
            return self.p
        ns = Floats()
        ns.__dict__.update(self.p.__dict__)
        for c in self.scalar_constants:
            ns.__dict__[c] = getattr(self, c)
        return ns

    def residual_scalar(self, v: Any, p: Any, t: float) -> dict[str, float]:
        """Rule 9: the residual of one instance on Python floats (optional; see the module
        docstring). ``v`` holds the local variables, ``p`` the instance's
        :meth:`scalar_params`. By default :meth:`equations` on floats."""
        if not self.has_equations():  # pragma: no cover
            raise NotImplementedError(f"{self.name}: no scalar residual")
        return self.equations(v, p, PY_OPS, t)

    def discrete(self, v: VarView, t: float) -> list[str]:
        """Rule 11: discrete logic after each step (optional); returns log lines."""
        return []

    def discrete_idle(self, z: np.ndarray, gidx: np.ndarray, pos: dict[str, int]) -> bool:
        """Rule 11 (optional): True only when :meth:`discrete` would change nothing and log
        nothing at the system's point ``z`` (the model's variables ``z[gidx[pos[name]]]``);
        False when it may act. Lets the simulator skip building the variable view."""
        return False

    @classmethod
    def has_discrete(cls) -> bool:
        """True when the model has discrete logic (rule 11)."""
        return cls.discrete is not Model.discrete

    @classmethod
    def has_scalar(cls) -> bool:
        """True when the model has a scalar path (rule 9): its own or from :meth:`equations`."""
        return cls.residual_scalar is not Model.residual_scalar or cls.has_equations()

    def scalar_params(self) -> list[Floats]:
        """Per instance, a namespace of Python floats: the parameters and the
        ``scalar_constants``. Cached; the key is the bytes of the parameter matrix, so an
        in-place change (init, an event) is seen at the next call."""
        p = self.p
        if p._stamp != self._pmat_stamp:  # arrays rebound since the matrix was built
            self._link_params()
        key = self._pmat.tobytes()
        cache = self._scalar_cache
        if cache is not None and cache[0] == key:
            return cache[1]
        names = [q.name for q in self.params] + list(self.scalar_constants)
        rows = self._pmat.T.tolist()
        consts = [np.broadcast_to(np.asarray(getattr(self, c), dtype=float), (self.n,)).tolist()
                  for c in self.scalar_constants]
        out = []
        for i in range(self.n):
            f = Floats()
            f.__dict__.update(zip(names, rows[i] + [c[i] for c in consts], strict=True))
            out.append(f)
        self._scalar_cache = (key, out)
        return out

    def _link_params(self) -> None:
        """Make the parameter arrays rows of ``_pmat`` again (after one was rebound)."""
        p = self.p
        self._pmat = np.array([getattr(p, q.name) for q in self.params],
                              dtype=float).reshape(len(self.params), self.n)
        for k, q in enumerate(self.params):
            p.__dict__[q.name] = self._pmat[k]
        self._pmat_stamp = p._stamp
        self._scalar_cache = None

    #: the record keys a device (``case.devices``) names its buses with (the default
    #: :meth:`from_devices`)
    device_attr_keys: ClassVar[tuple[str, ...]] = ("bus", "to", "from")

    @classmethod
    def from_devices(cls, case: Any, records: list[dict[str, Any]]) -> list[Model]:
        """Model objects for this model's records in ``case.devices`` (dicts with ``model``,
        ``name``, the bus keys :attr:`device_attr_keys` and parameters). Default: one object,
        ``cls(names, params, attrs)``; a model may group its instances by options."""
        names, values, attrs = [], [], []
        for rec in records:
            rec = dict(rec)
            rec.pop("model", None)
            if "name" not in rec:
                raise CaseError(f"a {cls.name} device has no name", getattr(case, "source",
                                                                               None))
            names.append(str(rec.pop("name")))
            attrs.append({a: str(rec.pop(a)) for a in cls.device_attr_keys if a in rec})
            values.append(rec)
        return [cls(names, values, attrs, source=getattr(case, "source", None))]

    @classmethod
    def steady_state(cls, case: Any) -> tuple[Any, Any]:
        """Rule 12: the power flow of ``case``, which holds devices of this model (and of the
        models with the same ``steady_state_group``). Returns ``(case, pf)``: the case to build
        the models from (the device records completed with their set-points) and a result
        with ``V`` and the generators' ``p_mw``/``q_mvar``. By default: none is known."""
        raise CaseError(f"no steady state for {cls.name} devices in a general case yet; solve "
                        "the power flow yourself and pass pf= to prepare()",
                        getattr(case, "source", None))

    def init(self, v: VarView, ctx: InitContext) -> None:  # pragma: no cover
        raise NotImplementedError

    def outputs(self, v: VarView) -> dict[str, np.ndarray]:
        return {}

    def address(self, i: int, var: str) -> str:
        if var in self.link_addresses:
            return self.link_addresses[var].format(**self.attrs[i])
        return f"{self.kind}.{self.names[i]}.{var}"

    def fallback_address(self, i: int, var: str) -> str | None:
        """The address a link reads when :meth:`address` names no variable (None: none)."""
        if var in self.link_fallbacks:
            return self.link_fallbacks[var].format(**self.attrs[i])
        return None

    # helpers for models
    def check_initial_limit(self, what: str, x: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                            advice: str) -> None:
        """Raise InitializationError if an initial value ``x`` is outside ``[lo, hi]``."""
        bad = (x < lo - 1e-9) | (x > hi + 1e-9)
        if bad.any():
            from ..errors import InitializationError

            k = int(np.flatnonzero(bad)[0])
            raise InitializationError(
                (f"{self.source}: " if self.source else "")
                + f"{self.name} {self.names[k]}: the initial {what} = {x[k]:.6g} is outside its "
                f"limits [{lo[k]:.6g}, {hi[k]:.6g}]{advice}")

    def fail(self, i: int | np.ndarray, message: str) -> CaseError:
        if isinstance(i, np.ndarray):
            idx = np.flatnonzero(i)
            names = ", ".join(self.names[k] for k in idx[:5])
        else:
            names = self.names[i]
        return CaseError(f"{self.name} {names}: {message}", self.source)


@dataclass
class InitContext:
    """What a model's :meth:`Model.init` may use besides its links' values.

    ``s_gen``: complex power (pu on the system base) injected by each generator in the power flow,
    keyed by generator name. ``base_mva`` and ``w_b`` (rad/s) are the system constants.
    """

    s_gen: dict[str, complex]
    base_mva: float
    w_b: float
    freq_hz: float


MODEL_REGISTRY: dict[str, type[Model]] = {}


def register(cls: type[Model]) -> type[Model]:
    """Class decorator: check a model against its family (rule 12) and add it to the registry
    under its ``name``."""
    check_declaration(cls)
    MODEL_REGISTRY[cls.name.upper()] = cls
    return cls
