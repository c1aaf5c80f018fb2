"""numba, in one place: whether it may be used, its import, and how a kernel is compiled.

Every kernel of the package is a plain Python function in its family's module (the twin that
runs without numba), compiled here on first use: a batch kernel (:func:`batch`) in two twins,
serial and parallel (:data:`PARALLEL_MIN`), a per-call kernel (:class:`PerCall`) once numba is
already imported. ``import puma_head`` never imports numba.
"""

from __future__ import annotations

import functools
import importlib.util
import os
import sys
import types
from collections.abc import Callable
from pathlib import Path
from typing import Any

#: Batches smaller than this use numpy: compiled code would not pay for its call overhead.
MIN_BATCH = 20_000
#: Batches at least this big use each kernel's parallel twin (numba's threads); smaller ones
#: its serial twin. A parallel kernel waits for its slowest thread: with another process
#: busy on one of this machine's two cores, a thread waits a scheduler slice (4-8 ms) for that
#: core, and 20 000 triangulations went from 1.3 ms (serial) to a median of 6.2 ms. Each
#: threshold is about 15 ms of serial work: above it two threads win when the machine is
#: quiet (2x) and lose little when it is not. IK (0.4 us a pose) wins from 20 000 poses
#: either way: 5.7 against 8.3 ms quiet, 8.0 against 10.2 ms with a core busy; at 200 000,
#: 53 against 94 ms quiet and 102 against 93 ms busy. Medians on this machine, serial
#: against parallel, quiet then busy: loc_from_matrix at 200 000 stalled (32.7 / 17.1 ms
#: quiet, 29.3 / 54.0 ms busy) and is even from 400 000 (60.0 / 39.2, 71.9 / 72.5);
#: project at 2M stalled (9.4 / 7.3, 9.4 / 14.5) and is even at 4M (24.4 / 16.7, 24.8 /
#: 24.9). benchmarks/RESULTS.md has the rows, at each threshold, quiet and with a core busy.
PARALLEL_MIN = {
    "ik": 20_000,
    "loc_from_matrix": 400_000,
    "matrix_from_loc": 250_000,
    # vectorised (AVX2) and bound by memory: a second thread lost at every size measured,
    # 200 000 to 4M pairs (11.8 ms serial against 14.9 ms at 1M)
    "triangulate": 10_000_000,
    "project": 4_000_000,
}


@functools.cache
def have_numba() -> bool:
    if os.environ.get("PUMA_HEAD_NUMBA", "1") == "0":
        return False
    return importlib.util.find_spec("numba") is not None


def enabled(n: int) -> bool:
    """True if a batch of ``n`` should use the compiled kernels."""
    return n >= MIN_BATCH and have_numba()


@functools.cache
def numba() -> Any:
    import numba

    return numba


def loaded() -> Any:
    """numba, if it is installed, allowed and already imported in this process; else None.

    The per-call kernels (:func:`friction`, :func:`ik_one`, :func:`branch`, :func:`bank`)
    compile only then: importing numba holds the interpreter for 1-2 s, which a one-call user,
    or a real-time link in the same process, cannot wait out.
    """
    if not have_numba() or "numba" not in sys.modules:
        return None
    return numba()


#: What a process says before a kernel's first compile of an install, and how long that takes:
#: ik's took 23 s cold on a 2-core VM with the other core busy (``ik_batch`` of 20 000 poses;
#: 0.8 s once cached), the others a few seconds each.
COMPILE_NOTICE = (
    "puma-head: compiling the numba kernels for {name}, once for this install (typically"
    " {typical}); later runs load them from {where}"
)
_TYPICAL = {"ik": "20-45 s"}
_CHECKED: set[str] = set()  # the kernels whose cache this process has looked for, once each


def _announce(name: str, kernel: Any) -> None:
    """Say on stderr, once, that ``kernel`` is about to compile: its on-disk cache is empty.

    numba names a function's cache index ``<qualname>-<first line>.py<version>.nbi`` in the
    folder its public ``stats.cache_path`` gives.
    """
    if name in _CHECKED:  # one look a process: a batch call does no file I/O for it
        return
    _CHECKED.add(name)
    where = kernel.stats.cache_path
    fn = kernel.py_func
    index = f"*.{fn.__name__}-{fn.__code__.co_firstlineno}.py*.nbi"
    if where is None or not any(Path(where).glob(index)):
        typical = _TYPICAL.get(name, "a few seconds")
        print(COMPILE_NOTICE.format(name=name, typical=typical, where=where), file=sys.stderr)


#: How every kernel is compiled: cached on disk, IEEE arithmetic (no fastmath: the kernels
#: are held to numpy's numbers), and without the interpreter's lock (threads run them at once).
OPTIONS = {"cache": True, "fastmath": False, "nogil": True}

#: every batch kernel: name -> (its plain function, its error model, what it inlines)
_BATCH: dict[str, tuple[Callable[..., Any], str, Callable[[], object] | None]] = {}


def batch(
    name: str, error_model: str = "python", prepare: Callable[[], object] | None = None
) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Register a batch kernel ``name`` (a plain function, returned as it is).

    ``prepare`` makes the helpers it inlines (module globals, compiled) before it compiles.
    """

    def register(fn: Callable[..., Any]) -> Callable[..., Any]:
        _BATCH[name] = (fn, error_model, prepare)
        return fn

    return register


@functools.cache
def twins_of(name: str) -> tuple[Callable[..., Any], Callable[..., Any]]:
    """Batch kernel ``name``'s (serial, parallel) compilations, made once a process."""
    nb = numba()
    fn, error_model, prepare = _BATCH[name]
    if prepare is not None:
        prepare()
    fn.__globals__["prange"] = nb.prange  # the family's module: range without numba
    return _twins(nb, fn, error_model)


def compiled(name: str, n: int) -> Callable[..., Any]:
    """Kernel ``name`` for a batch of ``n``: the parallel one from its :data:`PARALLEL_MIN` up."""
    serial, parallel = twins_of(name)
    kernel = parallel if n >= PARALLEL_MIN[name] else serial
    _announce(name, kernel)
    return kernel


def _twins(
    nb: Any, fn: Callable[..., Any], error_model: str = "python"
) -> tuple[Callable[..., Any], Callable[..., Any]]:
    """(serial, parallel) compilations of one kernel (``prange`` is ``range`` in the first).

    The serial twin is a copy of the function under another name, so that numba's on-disk
    cache, which is keyed by the function's name and not by ``parallel``, keeps both.
    ``error_model="numpy"`` drops the zero test before each division (a division by zero
    is inf or NaN, as in numpy), which lets a loop of them run 4 wide.
    """
    twin = types.FunctionType(
        fn.__code__, fn.__globals__, f"{fn.__name__}_serial", fn.__defaults__, fn.__closure__
    )
    twin.__qualname__ = f"{fn.__qualname__}_serial"
    opts = {**OPTIONS, "error_model": error_model}
    return nb.njit(parallel=False, **opts)(twin), nb.njit(parallel=True, **opts)(fn)


#: Every :class:`PerCall` kernel made, in the order their modules made them.
PER_CALL: list[PerCall] = []


def clear_per_call() -> None:
    """Forget every per-call kernel's compilation (a benchmark turning numba off and on)."""
    for kernel in PER_CALL:
        kernel.clear()


def warm_per_call() -> None:
    """Compile, or load from numba's cache, every per-call kernel that has an example, now.

    Only once numba is loaded, and each kernel once a process. A kernel's first call takes
    about 0.1 s even from the cache (a MOVE's first plan and check took 0.48 s against
    0.014), holding the interpreter: a real-time channel in this process calls this before it
    streams, so that no motion's first plan makes its samples late.
    """
    if loaded() is None:
        return
    for kernel in PER_CALL:
        kernel.warm()


class PerCall:
    """A per-call kernel: compiled once numba is imported in the process, else None.

    Calling it gives the compiled kernel, or None while numba is not loaded (it never imports
    numba: that holds the interpreter for 1-2 s, which a one-call user, or a real-time link in
    the same process, cannot wait out). :meth:`clear` forgets the compilation (a test, or a
    benchmark turning numba off). ``options`` are numba's, over :data:`OPTIONS`.
    """

    def __init__(
        self,
        fn: Callable[..., Any],
        prepare: Callable[[], object] | None = None,
        example: Callable[[], tuple[Any, ...]] | None = None,
        **options: Any,
    ) -> None:
        self.fn, self.prepare, self.example = fn, prepare, example
        self.options = {**OPTIONS, **options}
        self.kernel: Callable[..., Any] | None = None
        self.warmed = False
        PER_CALL.append(self)

    def warm(self) -> None:
        """Call the kernel once on its ``example``'s arguments, the types its callers pass."""
        kernel = self()
        if kernel is not None and self.example is not None and not self.warmed:
            kernel(*self.example())
            self.warmed = True

    def __call__(self) -> Callable[..., Any] | None:
        if self.kernel is None:
            nb = loaded()
            if nb is None:
                return None
            if self.prepare is not None:
                self.prepare()
            self.kernel = nb.njit(**self.options)(self.fn)
        return self.kernel

    def clear(self) -> None:
        """Forget the compiled kernel."""
        self.kernel, self.warmed = None, False


def inline(fn: Callable[..., Any], **options: Any) -> Any:
    """``fn`` compiled to be inlined (``inline="always"``, cached), once numba is imported."""
    return numba().njit(inline="always", cache=True, **options)(fn)
