"""What every benchmark family shares: the timers, the load, the install switch and the batches.

Each family is a module of this folder with ``rows(row, data)``: it measures, and gives each
figure to ``row(what, ours, peer, ratio, goal, ok)``. ``run.py`` runs them in turn and writes
RESULTS.md.
"""

from __future__ import annotations

import gc
import os

os.environ.setdefault("MUJOCO_GL", "egl")  # before anything imports mujoco
import platform
import subprocess
import sys
import time
import tracemalloc
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
OUT = HERE.parent / "out" / "bench"
QUICK = "--quick" in sys.argv
N_BIG = 100_000 if QUICK else 1_000_000
ROUNDS = 3 if QUICK else 7


#: ``row(what, ours, peer, ratio_text, goal, ok)``: one figure of the table
Row = Callable[[str, str, str, str, str, "bool | None"], None]


def per_call(fn: Callable[[], object], n: int) -> float:
    t = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t) / n


def interleaved(
    ours: Callable[[], object],
    peer: Callable[[], object],
    n_ours: int,
    n_peer: int,
    rounds: int = ROUNDS,
) -> tuple[float, float]:
    """Best-of-rounds seconds per call for (ours, peer), alternating which goes first."""
    ours(), peer()  # warm up (and compile)
    best_o = best_p = float("inf")
    for r in range(rounds):
        pair = [(ours, n_ours, "o"), (peer, n_peer, "p")]
        for fn, n, who in pair if r % 2 == 0 else pair[::-1]:
            t = per_call(fn, n)
            if who == "o":
                best_o = min(best_o, t)
            else:
                best_p = min(best_p, t)
    return best_o, best_p


def peak_mb(fn: Callable[[], object]) -> float:
    gc.collect()
    tracemalloc.start()
    fn()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak / 2**20


def fmt_t(s: float) -> str:
    if s < 1e-3:
        return f"{s * 1e6:.2f} µs"
    if s < 1:
        return f"{s * 1e3:.1f} ms"
    return f"{s:.2f} s"


def cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def version(mod: str) -> str:
    try:
        from importlib.metadata import version as v

        return v(mod)
    except Exception:
        return "not installed"


def paired_over_states(
    ours: Callable[[np.ndarray], object],
    our_states: np.ndarray,
    raw: Callable[[np.ndarray], object],
    raw_states: np.ndarray,
    rounds: int = 7,
) -> tuple[float, float]:
    """Seconds per call of ours and of the raw call, a pass of each in turn, best of ``rounds``.

    Passes alternate, so that a slow spell of a shared host (this VM's per-call times move by
    2x from one second to the next) slows both sides of a ratio, not one.
    """
    best = [float("inf"), float("inf")]
    ours(our_states[0])
    raw(raw_states[0])
    for _ in range(rounds):
        for k, (fn, states) in enumerate(((ours, our_states), (raw, raw_states))):
            t = time.perf_counter()
            for s in states:
                fn(s)
            best[k] = min(best[k], (time.perf_counter() - t) / len(states))
    return best[0], best[1]


class _Quiet:
    def __enter__(self) -> _Quiet:
        return self

    def __exit__(self, *exc: object) -> None:
        pass


class Busy:
    """Another process busy on one core (a simulator or a ROS stack beside us)."""

    def __enter__(self) -> Busy:
        self.proc = subprocess.Popen([sys.executable, "-c", "while True: pass"])
        time.sleep(0.3)
        return self

    def __exit__(self, *exc: object) -> None:
        self.proc.kill()
        self.proc.wait()


def median_time(fn: Callable[[], object], rounds: int) -> float:
    """The median of ``rounds`` single calls [s]: a stall shows in it, where a best hides it."""
    fn()
    ts = []
    for _ in range(rounds):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return float(np.median(ts))


def numba_off(on: bool) -> None:
    """Turn puma-head's compiled paths off (the core install) or back on, in this process.

    On is the ``[fast]`` install with numba imported, as in a program that has used a batch
    kernel or imported numba itself: the per-call kernels (a motion's IK, its samples, its
    collision advancement) compile only then.
    """
    from puma_head._kernels import jit

    if on:
        os.environ.pop("PUMA_HEAD_NUMBA", None)
        import numba  # noqa: F401
    else:
        os.environ["PUMA_HEAD_NUMBA"] = "0"
    jit.have_numba.cache_clear()
    jit.clear_per_call()


#: The seeded records :class:`Data` draws from one generator, all together when one is asked for
_DRAWN = ("rng", "locs", "M", "cam", "pts", "CL", "CR", "P", "pl", "pr", "pts_lab")


class Data:
    """The batches several families time: one robot and pose, and the seeded random records.

    The big batches are made when a family first asks for one (a family that needs none, as
    ``--only val``, makes none), each group in the order its draws were always made: the same
    records in every run.
    """

    def __init__(self) -> None:
        import roboticstoolbox as rtb

        import puma_head as ph

        self.robot = ph.Robot("puma560")
        self.q = np.radians([10.0, -30.0, 60.0, 5.0, 20.0, 0.0])
        self.puma = rtb.models.DH.Puma560()
        #: peak memory [MB] of each batched call, for RESULTS.md's list (the figures family)
        self.peaks: dict[str, float] = {}

    def __getattr__(self, name: str) -> Any:  # only for what is not made yet
        if name == "T_many":
            self._turned_poses()
        elif name in _DRAWN:
            self._draw()
        else:
            raise AttributeError(name)
        return self.__dict__[name]

    def _turned_poses(self) -> None:
        """Many poses: FK of 2000 random in-limit joints, each turned about LAB z at random."""
        robot = self.robot
        rng = np.random.default_rng(259)
        q_rand = robot.lower[:6] + rng.random((2000, 6)) * (robot.upper[:6] - robot.lower[:6])
        T_fk = np.array([robot.placement("tool", qk) for qk in q_rand])
        ang = rng.uniform(-np.pi, np.pi, N_BIG)
        Rz = np.zeros((N_BIG, 4, 4))
        Rz[:, 0, 0], Rz[:, 0, 1] = np.cos(ang), -np.sin(ang)
        Rz[:, 1, 0], Rz[:, 1, 1] = np.sin(ang), np.cos(ang)
        Rz[:, 2, 2] = Rz[:, 3, 3] = 1.0
        self.T_many = Rz @ np.tile(T_fk, (N_BIG // 2000, 1, 1))

    def _draw(self) -> None:
        """Loc records, camera points and stereo pairs: one generator, drawn in this order."""
        import puma_head as ph
        from puma_head.head import aim_in_flange, campos_from_angles

        self.rng = rng = np.random.default_rng(0)
        self.locs = np.column_stack(
            [rng.uniform(-1000, 1000, (N_BIG, 3)), rng.uniform(-180, 180, (N_BIG, 3))]
        )
        self.M = ph.matrix_from_loc(self.locs)
        self.cam = cam = ph.Camera()
        self.pts = np.column_stack(
            [rng.uniform(-800, 800, (N_BIG, 2)), rng.uniform(300, 5000, N_BIG)]
        )
        a = aim_in_flange([69.85, -149.2, 1500.0])
        self.CL = CL = campos_from_angles(a[0], a[1], "left")
        self.CR = CR = campos_from_angles(a[0], a[2], "right")
        P = np.column_stack([rng.uniform(-300, 300, (N_BIG, 2)), rng.uniform(600, 4000, N_BIG)])
        self.P = P
        self.pl = cam.project((P - CL[:3, 3]) @ CL[:3, :3]) + rng.normal(0, 0.5, (N_BIG, 2))
        self.pr = cam.project((P - CR[:3, 3]) @ CR[:3, :3]) + rng.normal(0, 0.5, (N_BIG, 2))
        Tf = self.robot.placement("flange", self.q)
        self.pts_lab = P @ Tf[:3, :3].T + Tf[:3, 3]
