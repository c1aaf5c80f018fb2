"""Shared fixtures: one Robot per preset per session, seeded generators."""

from __future__ import annotations

import os
import signal
from collections.abc import Iterator
from pathlib import Path

# MuJoCo picks its OpenGL backend when it is first imported: offscreen EGL (Mesa, no GPU)
os.environ.setdefault("MUJOCO_GL", "egl")
# every process this session starts inherits this mark (and keeps it when its parent dies)
os.environ["PUMA_HEAD_TEST_SESSION"] = f"{os.getpid()}-{os.urandom(4).hex()}"

import shutil

import numpy as np
import pytest
from hypothesis import settings

from puma_head import Robot

ARMS = ("puma560", "puma761")


def need(found: bool, what: str, install: str) -> None:
    """A test that needs a tool: skip with the reason where it is missing, fail in CI (``CI``
    set), whose .ci/run installs it."""
    if found:
        return
    if os.environ.get("CI"):
        pytest.fail(f"CI must have {what}: {install} (.ci/run installs it)")
    pytest.skip(f"{what} is not installed ({install})")


def chromium() -> str:
    """The headless Chromium on PATH, or skip (fail in CI)."""
    path = next(
        (p for n in ("chromium", "chromium-browser", "google-chrome") if (p := shutil.which(n))),
        None,
    )
    need(path is not None, "headless Chromium", "apt-get install chromium")
    return str(path)


#: What each ROS test needs of Debian's ROS 1 runtime and ROS 2 build tools
ROS_NEEDS = {
    "ros1": "ros-core ros-robot-state-publisher python3-rospy python3-tf2-ros python3-sensor-msgs",
    "kdl": "ros-core python3-pykdl",
    "colcon": "colcon ament-cmake ament-cmake-pytest python3-ament-index",
    "check_urdf": "liburdfdom-tools",
}
#: All of them, as .ci/run installs them
ROS_DEBS = " ".join(dict.fromkeys(" ".join(ROS_NEEDS.values()).split()))
#: Debian's own Python, which has rospy and PyKDL (the project's venv does not)
SYSTEM_PYTHON = "/usr/bin/python3"


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption(
        "--every-file",
        action="store_true",
        help="fail unless every test file keeps at least one selected test (make check)",
    )


@pytest.hookimpl(trylast=True)  # after -m has deselected
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """``--every-file``: the fast subset still touches every test file, so every module.
    (Under xdist only the workers collect: make check asks with ``--collect-only`` first.)"""
    if not config.getoption("--every-file") or hasattr(config, "workerinput"):
        return
    kept = {Path(str(item.fspath)).name for item in items}
    every = {p.name for p in Path(__file__).parent.glob("test_*.py")}
    if missing := sorted(every - kept):
        raise pytest.UsageError(f"no test of these files is selected: {', '.join(missing)}")


@pytest.fixture(scope="session", params=ARMS)
def robot(request: pytest.FixtureRequest) -> Robot:
    return Robot(request.param)


@pytest.fixture(scope="session")
def robots() -> dict[str, Robot]:
    return {a: Robot(a) for a in ARMS}


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(259)


def random_q(robot: Robot, rng: np.random.Generator, n: int | None = None) -> np.ndarray:
    """Arm joints uniformly within the limits, (6,) or (n, 6) [rad]."""
    shape = (6,) if n is None else (n, 6)
    return rng.uniform(robot.lower[:6], robot.upper[:6], size=shape)


def random_head(robot: Robot, rng: np.random.Generator, n: int | None = None) -> np.ndarray:
    """Head angles uniformly within the limits, (3,) or (n, 3) [rad]."""
    shape = (3,) if n is None else (n, 3)
    return rng.uniform(robot.lower[6:], robot.upper[6:], size=shape)


def Rx(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    T = np.eye(4)
    T[1:3, 1:3] = [[c, -s], [s, c]]
    return T


def Ry(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    T = np.eye(4)
    T[0, 0], T[0, 2], T[2, 0], T[2, 2] = c, s, -s, c
    return T


def Rz(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    return T


def Tr(x: float, y: float, z: float) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


# ------------------------------------------------------------------------- Hypothesis
# "dev" (local default): a fresh random search each run, failures kept in .hypothesis/.
# "ci" (when CI is set): derandomised, so a submission cannot go red by luck of the draw,
#   with twice the examples and no database.
# "stress": random, no database, twenty times the examples (see docs/testing.md).
# PUMA_HEAD_HYPOTHESIS=dev|ci|stress overrides the choice.
_SCALE = {"dev": 1, "ci": 2, "stress": 20}
settings.register_profile("dev", deadline=None)
settings.register_profile("ci", deadline=None, derandomize=True, database=None, print_blob=True)
settings.register_profile("stress", deadline=None, database=None, print_blob=True)
PROFILE = os.environ.get("PUMA_HEAD_HYPOTHESIS") or ("ci" if os.environ.get("CI") else "dev")
if PROFILE not in _SCALE:
    raise ValueError(f"PUMA_HEAD_HYPOTHESIS must be one of {sorted(_SCALE)}, got {PROFILE!r}")
settings.load_profile(PROFILE)


def examples(n: int) -> int:
    """A property test's example count, scaled by the Hypothesis profile."""
    return n * _SCALE[PROFILE]


#: The environment entry of this session's processes: the meshcat servers to stop at the end
#: are those that carry it.
SESSION_MARK = f"PUMA_HEAD_TEST_SESSION={os.environ['PUMA_HEAD_TEST_SESSION']}"


def session_processes(cmd: bytes = b"", mark: str = SESSION_MARK) -> set[int]:
    """The pids of live processes (not zombies) whose environment carries ``mark`` and whose
    command line contains ``cmd``, read from /proc: never a process of another session.

    :data:`SESSION_MARK` is in every process this session starts (and theirs); a test that
    must tell its own child apart gives it a mark of its own.
    """
    found = set()
    for d in Path("/proc").glob("[0-9]*"):
        try:
            if cmd and cmd not in (d / "cmdline").read_bytes():
                continue
            state = (d / "stat").read_text().split(")")[-1].split()[0]
            env = (d / "environ").read_bytes().split(b"\0")
        except OSError:
            continue
        if state != "Z" and mark.encode() in env:
            found.add(int(d.name))
    return found


def _stats() -> Iterator[tuple[int, list[str]]]:
    """Each process's pid and its /proc stat fields after the command (state, ppid, pgrp, ...);
    a process that ends while it is read is left out."""
    for d in Path("/proc").glob("[0-9]*"):
        try:
            yield int(d.name), (d / "stat").read_text().split(")")[-1].split()
        except OSError:
            continue


def _adopt_orphans() -> None:
    """Make this process the subreaper of its descendants (Linux's PR_SET_CHILD_SUBREAPER).

    A server a test starts (meshcat's, a ROS master) outlives the process that started it;
    it is then reparented to this process instead of init, so that it stays in this process's
    own tree, where :func:`own_tree` finds it. Elsewhere a no-op: nothing is then signalled
    that has left the tree.
    """
    import ctypes

    try:
        ctypes.CDLL(None, use_errno=True).prctl(36, 1, 0, 0, 0)  # PR_SET_CHILD_SUBREAPER
    except (OSError, AttributeError):
        pass


_adopt_orphans()


def own_tree(root: int | None = None) -> set[int]:
    """The pids of the live (not zombie) descendants of ``root`` (default this process), from
    /proc's parent links: the processes a test of this session started, and theirs."""
    root = os.getpid() if root is None else root
    kids: dict[int, list[int]] = {}
    live = set()
    for pid, fields in _stats():
        kids.setdefault(int(fields[1]), []).append(pid)
        if fields[0] != "Z":
            live.add(pid)
    found, todo = set(), [root]
    while todo:
        for kid in kids.get(todo.pop(), ()):
            if kid not in found:
                found.add(kid)
                todo.append(kid)
    return found & live


def signal_own(pids: set[int] | list[int], sig: int = signal.SIGKILL) -> set[int]:
    """Send ``sig`` to each of ``pids`` that is in this process's own tree (:func:`own_tree`),
    and to nothing else; return those signalled.

    Each process is held by a pidfd before the tree is read, and signalled through it: a
    process that ends after the tree is read is not signalled, and its pid, if another
    process takes it meanwhile, names that process to nothing here.
    """
    held = {}
    for pid in set(pids):
        try:
            held[pid] = os.pidfd_open(pid)
        except ProcessLookupError:  # gone already
            continue
    signalled = set()
    try:
        mine = own_tree()
        for pid, fd in held.items():
            if pid not in mine:
                continue
            try:
                signal.pidfd_send_signal(fd, sig)
            except ProcessLookupError:  # ended since: the pidfd still names it, not a newcomer
                continue
            signalled.add(pid)
    finally:
        for fd in held.values():
            os.close(fd)
    return signalled


def group_members(pgid: int) -> set[int]:
    """The pids of live processes in process group ``pgid`` (from /proc; nothing signalled)."""
    return {pid for pid, fields in _stats() if fields[0] != "Z" and int(fields[2]) == pgid}


def _meshcat_servers(mark: str = SESSION_MARK) -> set[int]:
    """The pids of running meshcat servers that this test session started (from /proc).

    A server is this session's if its environment carries :data:`SESSION_MARK`: a viewer the
    user opened meanwhile, from another shell, does not, and is never signalled.
    """
    return session_processes(b"meshcat.servers.zmqserver", mark)


@pytest.fixture(scope="session", autouse=True)
def _leaves_no_meshcat_server() -> Iterator[None]:
    """The suite leaves no meshcat server running (each viewer it starts, it stops)."""
    before = _meshcat_servers()
    yield
    left = _meshcat_servers() - before
    signal_own(left)  # those of this process's own tree; any other is only reported
    assert not left, f"the tests left {len(left)} meshcat server(s) running"


@pytest.fixture
def saved_figures(monkeypatch: pytest.MonkeyPatch) -> list:
    """Every matplotlib figure saved during the test, in order: a figure read back, not its PNG."""
    figure = pytest.importorskip("matplotlib.figure")
    figures: list = []
    save = figure.Figure.savefig

    def keep(fig, *args, **kwargs):
        figures.append(fig)
        return save(fig, *args, **kwargs)

    monkeypatch.setattr(figure.Figure, "savefig", keep)
    return figures
