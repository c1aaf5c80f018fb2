"""RCCL's position equations: transforms of four kinds, and the equation solved for T6.

RCCL (Hayward and Paul, Purdue, 1983) describes a task as *position equations*: a ring of
transforms ``T6 · TOOL = COORD · POS``, any number of terms on either side, the arm's T6 first
on the left. The trajectory generator solves the ring for T6 once per sample,

    T6 = (rhs[0] · rhs[1] · ...) · (lhs[1] · lhs[2] · ...)^-1,

and the arm follows it. The terms are of RCCL's kinds:

- :func:`const`: a constant transform, fixed when it is made (RCCL's ``const``);
- :func:`varb`: a variable the user's program may change at any time (``varb``); the
  generator reads its newest value each sample;
- :func:`hold`: a variable read once, when a motion towards the equation starts, and held for
  that motion (``hold``): a later change takes effect with the next motion;
- :func:`func`: a functionally defined transform, ``fn(t [s]) -> (4, 4) [mm]``, that the
  generator evaluates once per sample (RCCL's "age": the value a term has within one sample
  is one value, however many equations use it).

Every transform is (4, 4) [mm], rigid, in the frames its equation names; T6 is in the arm's
base frame (the ``Alvin`` frame of TR 259 §15), as RCCL's is.
"""

from __future__ import annotations

import itertools
import os
import threading
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from .._checks import as_array, check_rigid, invert
from ..exceptions import BadInput, NotRigid

__all__ = ["T6", "Position", "Sample", "Term", "const", "func", "hold", "varb"]

KINDS = ("t6", "const", "varb", "hold", "func")
_keys = itertools.count(1)


def _term_from_state(state: dict[str, Any]) -> Term:
    """A term unpickled: its state, and a lock of its own."""
    term = Term.__new__(Term)
    term.__dict__.update(state, _lock=threading.Lock())
    return term


def _rigid(T: Any, name: str) -> np.ndarray:
    m = as_array(T, name, (4, 4)).copy()
    if m.ndim != 2:
        raise BadInput(f"{name} must be one (4, 4) transform [mm], got shape {m.shape}")
    check_rigid(m, name)
    m.setflags(write=False)
    return m


class Term:
    """One transform of a position equation: its kind, and its value now.

    Made by :func:`const`, :func:`varb`, :func:`hold` or :func:`func` (and :data:`T6`, the
    arm's own term); see the module's docstring for what each kind means.

    Attributes:
        kind: ``"t6"``, ``"const"``, ``"varb"``, ``"hold"`` or ``"func"``.
        name: a label for messages (no units).
        evaluations: how many times a ``func`` term's function has been called (once per
            sample in which some equation needed it).
        overruns: how many of those calls took longer than the share of the period they
            were given (:attr:`budget_s`); each is reported, not absorbed.
        budget_s: [s] the time a ``func`` term's function may take within one sample; None
            until a manipulator sets it (a quarter of its period).
        last_s: [s] how long the last call took.
        key: the term's identity across processes: a copy pickled into the real-time
            channel's process has the same key, and :meth:`set` reaches it there.

    A term pickles (a ``func`` term if its function does), and :data:`T6` pickles as itself.
    """

    def __init__(self, kind: str, value: Any = None, fn: Any = None, name: str = "") -> None:
        self.kind = kind
        self.name = name or kind
        self._fn: Callable[[float], Any] | None = fn
        self._value = None if value is None else _rigid(value, self.name)
        self._lock = threading.Lock()
        self.evaluations = 0
        self.overruns = 0
        self.budget_s: float | None = None
        self.last_s = 0.0
        self.key = f"{os.getpid()}:{next(_keys)}"
        self._listeners: list[Callable[[Term, np.ndarray], None]] = []

    def __reduce__(self) -> Any:
        if self.kind == "t6":
            return "T6"  # the module's own T6, not a copy
        state = {k: v for k, v in self.__dict__.items() if k not in ("_lock", "_listeners")}
        state["_listeners"] = []
        return (_term_from_state, (state,))

    def listen(self, fn: Callable[[Term, np.ndarray], None]) -> None:
        """Call ``fn(term, T (4, 4) [mm])`` after each :meth:`set` (a channel's process)."""
        self._listeners.append(fn)

    def __repr__(self) -> str:
        return f"rccl.{self.kind}({self.name!r})" if self.kind != "t6" else "rccl.T6"

    @property
    def value(self) -> np.ndarray:
        """(4, 4) [mm] the term's value now (a const's, a varb's newest, a hold's newest).

        Raises:
            BadInput: T6 and func terms have no value outside a sample.
        """
        if self._value is None:
            raise BadInput(f"{self!r} has a value only within a sample of the generator")
        return self._value

    def set(self, T: Any) -> None:
        """Change a ``varb`` or ``hold`` term to ``T`` (4, 4) [mm] (any thread, at any time).

        A varb's new value is used from the next sample on; a hold's from the next motion.

        Raises:
            BadInput: the term is of another kind, or ``T`` is not one transform.
            NotRigid: ``T`` is not rigid.
        """
        if self.kind not in ("varb", "hold"):
            raise BadInput(f"only a varb or hold term can be set, not {self!r}")
        m = _rigid(T, self.name)
        with self._lock:
            self._value = m
        for fn in self._listeners:
            fn(self, m)

    def call(self, t: float) -> np.ndarray:
        """Evaluate a ``func`` term at time ``t`` [s]: its (4, 4) [mm], checked.

        Counts the call in :attr:`evaluations`, and an overrun of :attr:`budget_s` in
        :attr:`overruns`.

        Raises:
            BadInput: the function returned something that is not one transform.
            NotRigid: it returned a matrix that is not rigid.
        """
        assert self._fn is not None
        start = time.perf_counter()
        out = self._fn(t)
        self.last_s = time.perf_counter() - start
        self.evaluations += 1
        if self.budget_s is not None and self.last_s > self.budget_s:
            self.overruns += 1
        try:
            return _rigid(out, f"{self.name}(t={t:.4f} s)")
        except NotRigid:
            raise
        except BadInput as exc:
            raise BadInput(f"the func term {self.name!r} returned a bad transform: {exc}") from None


#: The arm's own term: first on the left of every position equation.
T6 = Term("t6", name="T6")


def const(T: Any, name: str = "") -> Term:
    """A constant transform (RCCL's ``const``): ``T`` (4, 4) [mm], copied now.

    Raises:
        BadInput: not one (4, 4) finite transform. NotRigid: not rigid.
    """
    return Term("const", T, name=name or "const")


def varb(T: Any, name: str = "") -> Term:
    """A variable transform (RCCL's ``varb``): ``T`` (4, 4) [mm] now; :meth:`Term.set` changes it.

    The generator reads the newest value at each sample.

    Raises:
        BadInput: not one (4, 4) finite transform. NotRigid: not rigid.
    """
    return Term("varb", T, name=name or "varb")


def hold(T: Any, name: str = "") -> Term:
    """A held transform (RCCL's ``hold``): ``T`` (4, 4) [mm], read when a motion starts.

    :meth:`Term.set` changes it; the change is used by the next motion towards an equation
    with it, not by one already under way.

    Raises:
        BadInput: not one (4, 4) finite transform. NotRigid: not rigid.
    """
    return Term("hold", T, name=name or "hold")


def func(fn: Callable[[float], Any], name: str = "") -> Term:
    """A functionally defined transform: ``fn(t [s]) -> (4, 4) [mm]``, once per sample.

    ``t`` is the time of the sample, on the manipulator's clock (seconds since it started).
    The function runs in the generator's thread, within the sample: it must return well
    within a quarter of the period, and an overrun is counted in :attr:`Term.overruns` (and
    the setpoint it delays is reported late).

    Raises:
        BadInput: ``fn`` is not callable.
    """
    if not callable(fn):
        raise BadInput(f"func takes a function of time, got {type(fn).__name__}")
    return Term("func", fn=fn, name=name or getattr(fn, "__name__", "func"))


class Sample:
    """One sample of the generator: its time, and the values of its terms (each once).

    Args:
        t: [s] the sample's time.
        held: {id(term): (4, 4)} the hold terms' values latched for the motion under way.
    """

    def __init__(self, t: float, held: dict[int, np.ndarray] | None = None) -> None:
        self.t = float(t)
        self.held = held or {}
        self.overruns = 0  # func calls in this sample that took more than their budget
        self._values: dict[int, np.ndarray] = {}

    def value(self, term: Term) -> np.ndarray:
        """(4, 4) [mm] ``term``'s value in this sample (a func term is called once)."""
        got = self._values.get(id(term))
        if got is not None:
            return got
        if term.kind == "func":
            got = term.call(self.t)
            if term.budget_s is not None and term.last_s > term.budget_s:
                self.overruns += 1
        elif term.kind == "hold":
            got = self.held.get(id(term), term.value)
        else:
            got = term.value
        self._values[id(term)] = got
        return got


def _product(mats: Sequence[np.ndarray]) -> np.ndarray:
    out = np.eye(4)
    for m in mats:
        out = out @ m
    return out


class Position:
    """A position equation ``lhs[0] · lhs[1] · ... = rhs[0] · rhs[1] · ...``, lhs[0] T6.

    Args:
        lhs: the left side, :data:`T6` first, then (say) TOOL: ``[T6, tool]``.
        rhs: the right side, at least one term: ``[coord, pos]``.
        name: a label for messages (no units).

    Raises:
        BadInput: ``lhs`` does not start with T6, T6 appears elsewhere, a side is empty, or a
            term is not a :class:`Term`.
    """

    def __init__(self, lhs: Sequence[Term], rhs: Sequence[Term], name: str = "") -> None:
        lhs, rhs = list(lhs), list(rhs)
        for side in (lhs, rhs):
            for term in side:
                if not isinstance(term, Term):
                    raise BadInput(
                        f"a position equation's terms are rccl terms (const, varb, hold, "
                        f"func, T6), got {type(term).__name__}"
                    )
        if not lhs or lhs[0] is not T6:
            raise BadInput("a position equation has T6 first on its left side: [T6, tool]")
        if any(t is T6 for t in lhs[1:]) or any(t is T6 for t in rhs):
            raise BadInput("T6 appears once in a position equation, first on the left")
        if not rhs:
            raise BadInput("a position equation's right side needs at least one term")
        self.lhs, self.rhs, self.name = lhs, rhs, name

    def __repr__(self) -> str:
        def side(terms: list[Term]) -> str:
            return " · ".join(t.name for t in terms)

        label = f"{self.name}: " if self.name else ""
        return f"Position({label}{side(self.lhs)} = {side(self.rhs)})"

    @property
    def terms(self) -> list[Term]:
        """Every term but T6, left then right (no units)."""
        return [*self.lhs[1:], *self.rhs]

    def latch(self) -> dict[int, np.ndarray]:
        """The hold terms' values now, for a motion that starts: {id(term): (4, 4) [mm]}."""
        return {id(t): t.value for t in self.terms if t.kind == "hold"}

    def solve(self, sample: Sample) -> np.ndarray:
        """T6 (4, 4) [mm] in the arm's base frame for one sample: rhs · (lhs[1:])^-1.

        Raises:
            BadInput, NotRigid: a func term returned a bad transform.
        """
        right = _product([sample.value(t) for t in self.rhs])
        left = _product([sample.value(t) for t in self.lhs[1:]])
        return right @ invert(left)

    def t6(self, t: float = 0.0) -> np.ndarray:
        """T6 (4, 4) [mm] now, in a sample of its own at time ``t`` [s] (func terms called)."""
        return self.solve(Sample(t))
