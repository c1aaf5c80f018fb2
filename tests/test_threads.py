"""A Robot and a Rig shared by threads give the one-thread answers, bit for bit."""

from __future__ import annotations

import sys
import types
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from typing import Any

import numpy as np
import pytest

from puma_head import Rig, Robot

from .conftest import random_head, random_q

THREADS = 8


@contextmanager
def switching_often() -> Iterator[None]:
    """Make the interpreter switch threads every microsecond, so that a race shows."""
    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:
        yield
    finally:
        sys.setswitchinterval(old)


def calls(robot: Robot, rng: np.random.Generator, n: int) -> list[Callable[[], Any]]:
    """``n`` calls of every kind that writes Pinocchio data, at random states."""
    out: list[Callable[[], Any]] = []
    while len(out) < 15 * n:
        q, head = random_q(robot, rng), 0.6 * random_head(robot, rng)
        T = robot.placement("flange", q)
        p = T[:3, :3] @ rng.uniform([-200, -200, 900], [200, 200, 1800]) + T[:3, 3]
        h, ok = robot.aim(p, q, return_mask=True)
        if not ok:  # a point the head cannot fixate from here: draw another
            continue
        x, v, a = np.concatenate([q, head]), rng.normal(size=9), rng.normal(size=9)
        loc = robot.loc(q)
        out += [
            lambda q=q, head=head: robot.placement("cam_left", q, head),
            lambda q=q, head=head: robot.placements(q, head)["cam_right"],
            lambda q=q, head=head: robot.relative("cam_left", "t6", q, head),
            lambda loc=loc: robot.ik(loc),
            lambda p=p, q=q: robot.aim(p, q, return_mask=True)[0],
            lambda p=p, q=q, h=h: robot.project(p, q, h, "left", return_mask=True)[0],
            lambda p=p, q=q, h=h: robot.image_jacobian(p, q, h, "right"),
            lambda p=p, q=q, h=h, v=v: robot.gaze_rates(p, q, h, v[:6]),
            lambda q=q: robot.jacobian(q, warn=False),
            lambda x=x: robot.gravity(x),
            lambda x=x: robot.mass_matrix(x),
            lambda x=x, v=v, a=a: robot.inverse_dynamics(x, v, a),
            lambda x=x, v=v, a=a: robot.forward_dynamics(x, v, a),
            lambda q=q, head=head: robot.collisions(q, head),
            lambda q=q, head=head: robot.distance(q, head),
        ]
    return out


def same(a: Any, b: Any) -> bool:
    """Bit for bit (NaN equal to NaN)."""
    if isinstance(a, str) or isinstance(b, str):
        return isinstance(a, str) and isinstance(b, str) and a == b
    if isinstance(a, list | tuple):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return bool(np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True))


def answer(f: Callable[[], Any]) -> Any:
    """The call's result, or the error it raised (a wrong state can raise, e.g. BehindCamera)."""
    try:
        return f()
    except Exception as exc:
        return f"raised {type(exc).__name__}"


def wrong_answers(fns: list[Callable[[], Any]], rounds: int = 4) -> int:
    """How many of ``rounds`` x len(fns) calls, made from THREADS threads at once, differ
    from the one-thread answers."""
    expected = [f() for f in fns]
    order = np.random.default_rng(7).permutation(np.tile(np.arange(len(fns)), rounds))
    chunks = np.array_split(order, THREADS)

    def work(idx: np.ndarray) -> int:
        return sum(not same(answer(fns[i]), expected[i]) for i in idx)

    with switching_often(), ThreadPoolExecutor(THREADS) as pool:
        return sum(pool.map(work, chunks))


@pytest.fixture(scope="module")
def robot() -> Robot:
    return Robot("puma761")


def test_a_shared_robot_gives_the_one_thread_answers(robot: Robot) -> None:
    fns = calls(robot, np.random.default_rng(259), 70)  # 1050 kinds x 4 rounds = 4200 calls
    assert wrong_answers(fns) == 0


def test_the_harness_catches_a_robot_whose_threads_share_one_data() -> None:
    """The test above can fail: with every thread on one pinocchio.Data, answers go wrong."""
    shared = Robot("puma761")
    one = types.SimpleNamespace(
        si=shared.model.createData(), mm=shared.mm_model.createData(), x=np.zeros(shared.model.nq)
    )
    shared._datas = one  # what the robot was before: one Data for every thread
    fns = calls(shared, np.random.default_rng(259), 20)
    # a race needs a switch between two Pinocchio calls: 265 and 303 of 9000 calls went wrong
    # in two runs here, so 9000 right ones would be a chance far below 1e-100
    assert wrong_answers(fns, rounds=30) > 0


def test_a_calibrated_robot_is_exact_under_threads(tmp_path) -> None:
    from .test_one_robot import two_eyed_head

    robot = Robot("puma761", head_config=two_eyed_head(tmp_path))
    assert wrong_answers(calls(robot, np.random.default_rng(3), 15)) == 0


def test_a_shared_rig_gives_the_one_thread_answers() -> None:
    rig = Rig("puma761")
    rig.look_at((700.0, 1700.0, 1200.0))
    rng = np.random.default_rng(5)
    pts = rng.uniform([500, 1400, 1000], [900, 2000, 1400], (40, 3))
    pairs = [rig.project(p) for p in pts]
    fns: list[Callable[[], Any]] = []
    for p, (pl, pr) in zip(pts, pairs):
        fns += [
            lambda p=p: rig.project(p),
            lambda pl=pl, pr=pr: rig.locate(pl, pr),
            lambda: rig.placement("cam_right"),
            lambda: rig.campos("left"),
        ]
    assert wrong_answers(fns, rounds=10) == 0
