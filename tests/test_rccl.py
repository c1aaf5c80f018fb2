"""The purdue mode: RCCL's position equations, the generator, the link and the arm's servos.

Every test but those marked ``realtime`` runs the link in lockstep with the emulated arm on a
virtual clock: the same packets through the same encoder and decoder, in memory, one period a
sample, so that each result is the same at any load. The ``realtime`` ones run over UDP on
127.0.0.1 on the wall clock (``make test-realtime``) and assert only what a busy machine
still guarantees: no crash, the right exception, nothing left running.
"""

from __future__ import annotations

import math
import os
import random
import socket
import threading

import numpy as np
import psutil
import pytest
from hypothesis import given
from hypothesis import strategies as st

import puma_head as ph
from puma_head import ik, rccl
from puma_head.exceptions import (
    BadInput,
    ControllerLost,
    ControllerOutOfSync,
    ControllerRefused,
    NotRigid,
    OutsideLimits,
    Unreachable,
)
from puma_head.rccl import packets
from puma_head.val import JntAng, Loc, matrix_from_loc

from .conftest import signal_own

pytestmark = pytest.mark.timeout(180)

ARM = "puma761"


def trans(x: float, y: float, z: float) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def rotz(deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    T = np.eye(4)
    T[:2, :2] = ((c, -s), (s, c))
    return T


def rigid(rng: np.random.Generator) -> np.ndarray:
    loc = Loc(*rng.uniform(-500, 500, 3), *rng.uniform(-180, 180, 3))
    return matrix_from_loc(loc)


@pytest.fixture
def nothing_left():
    """No rccl thread and no UDP socket of this process outlives the test."""
    me = psutil.Process(os.getpid())
    before = {c.laddr for c in me.net_connections(kind="udp")}
    yield
    done = threading.Event()
    threads: list[threading.Thread] = []
    socks: set = set()
    for _ in range(100):  # up to 5 s for a thread to end (bounded, event-timed)
        threads = [t for t in threading.enumerate() if t.name.startswith("rccl-")]
        socks = {c.laddr for c in me.net_connections(kind="udp")} - before
        if not threads and not socks:
            break
        done.wait(0.05)
    assert not threads, threads
    assert not socks, socks


def virtual(link: dict | None = None, **emu_kw) -> tuple[rccl.ServoEmulator, rccl.Link, ph.Rig]:
    """An emulated 761 on a virtual clock (``emu_kw``), a lockstep link to it (``link``'s
    keywords), and a rig on the link."""
    emu = rccl.ServoEmulator(ARM, clock="virtual", **emu_kw)
    lk = rccl.Link(emu, **(link or {}))
    return emu, lk, ph.Rig(ARM, controller=lk)


@pytest.fixture
def arm():
    """An emulated 761 on a virtual clock, a link to it and a rig on the link; all closed after.

    A virtual emulator and its link have no thread and no socket: the test checks that too.
    """
    me = psutil.Process(os.getpid())
    socks0 = len(me.net_connections(kind="udp"))
    emu, link, rig = virtual()
    yield emu, link, rig
    assert not [t for t in threading.enumerate() if t.name.startswith("rccl-")]
    assert len(me.net_connections(kind="udp")) == socks0
    link.close()
    emu.close()


def arm_t6(emu: rccl.ServoEmulator, q: np.ndarray) -> np.ndarray:
    return emu.robot.base_inv @ emu.robot.placement("t6", q)


# ----------------------------------------------------------------------------- equations
def test_an_equation_is_solved_for_t6_with_any_number_of_terms() -> None:
    rng = np.random.default_rng(7)
    A, B, C, D, E = (rigid(rng) for _ in range(5))
    eq = rccl.Position([rccl.T6, rccl.const(A), rccl.const(B)], [rccl.const(C), rccl.varb(D),
                       rccl.hold(E)])  # fmt: skip
    T6 = eq.t6()
    np.testing.assert_allclose(T6 @ A @ B, C @ D @ E, atol=1e-9)
    one = rccl.Position([rccl.T6], [rccl.const(C)])
    np.testing.assert_allclose(one.t6(), C, atol=1e-12)


def test_a_varb_changes_at_once_and_a_hold_only_when_latched() -> None:
    v, h = rccl.varb(trans(1, 0, 0)), rccl.hold(trans(0, 2, 0))
    eq = rccl.Position([rccl.T6], [v, h])
    held = eq.latch()
    v.set(trans(10, 0, 0))
    h.set(trans(0, 20, 0))
    s = rccl.equations.Sample(0.0, held)
    np.testing.assert_allclose(eq.solve(s)[:3, 3], (10, 2, 0))  # varb new, hold as latched
    np.testing.assert_allclose(eq.t6()[:3, 3], (10, 20, 0))  # a new motion latches the new


def test_a_func_term_is_called_once_a_sample_however_many_equations_use_it() -> None:
    calls: list[float] = []

    def moving(t: float) -> np.ndarray:
        calls.append(t)
        return trans(100.0 * t, 0, 0)

    f = rccl.func(moving)
    a = rccl.Position([rccl.T6], [f, rccl.const(trans(0, 0, 5))])
    b = rccl.Position([rccl.T6, rccl.const(trans(0, 0, 5))], [f])
    s = rccl.equations.Sample(0.5)
    np.testing.assert_allclose(a.solve(s)[:3, 3], (50, 0, 5))
    np.testing.assert_allclose(b.solve(s)[:3, 3], (50, 0, -5))
    assert calls == [0.5] and f.evaluations == 1


def test_bad_equations_and_terms_are_refused() -> None:
    c = rccl.const(np.eye(4))
    with pytest.raises(BadInput, match="T6 first on its left"):
        rccl.Position([c], [c])
    with pytest.raises(BadInput, match="T6 appears once"):
        rccl.Position([rccl.T6], [rccl.T6])
    with pytest.raises(BadInput, match="at least one term"):
        rccl.Position([rccl.T6, c], [])
    with pytest.raises(BadInput, match="rccl terms"):
        rccl.Position([rccl.T6], [np.eye(4)])  # type: ignore[list-item]
    with pytest.raises(NotRigid):
        rccl.const(np.diag([2.0, 1, 1, 1]))
    with pytest.raises(BadInput, match="shape"):
        rccl.varb(np.eye(3))
    with pytest.raises(BadInput, match="only a varb or hold"):
        c.set(np.eye(4))
    with pytest.raises(BadInput, match="a function of time"):
        rccl.func(np.eye(4))  # type: ignore[arg-type]
    with pytest.raises(BadInput, match="only within a sample"):
        _ = rccl.T6.value
    bad = rccl.Position([rccl.T6], [rccl.func(lambda t: np.full((4, 4), math.nan), "broken")])
    with pytest.raises(BadInput, match="broken"):
        bad.t6()


# ----------------------------------------------------------------------------- packets
@given(
    st.integers(0, 2**32 - 1),
    st.floats(0, 1e6, allow_nan=False),
    st.lists(st.floats(-10, 10, allow_nan=False), min_size=6, max_size=6),
)
def test_a_setpoint_round_trips(seq: int, t: float, q: list[float]) -> None:
    data = packets.encode_setpoint(packets.SETPOINT, seq, t, np.array(q))
    assert len(data) == packets.SETPOINT_SIZE == 76
    got = packets.decode_setpoint(data)
    assert (got.command, got.seq, got.t) == (packets.SETPOINT, seq, t)
    np.testing.assert_array_equal(got.q, q)


def test_a_state_round_trips_and_a_damaged_packet_is_not_one() -> None:
    st_ = packets.State(9, 1.5, True, False, 0, 0, False, np.arange(6.0), -np.arange(6.0))
    data = packets.encode_state(st_)
    assert len(data) == packets.STATE_SIZE == 128
    got = packets.decode_state(data)
    flags = (got.seq, got.t, got.powered, got.held, got.fault, got.joints)
    assert flags == (9, 1.5, True, False, 0, False)
    np.testing.assert_array_equal(got.feedback, np.arange(6.0))
    with pytest.raises(BadInput, match="bad checksum"):
        packets.decode_state(data[:40] + bytes([data[40] ^ 1]) + data[41:])
    with pytest.raises(BadInput, match="128 bytes"):
        packets.decode_state(data[:-1])
    with pytest.raises(BadInput, match="not a setpoint"):
        packets.decode_setpoint(data[:76])
    with pytest.raises(BadInput, match="six finite joints"):
        packets.encode_setpoint(packets.SETPOINT, 0, 0.0, np.full(6, math.inf))
    with pytest.raises(BadInput, match="unknown setpoint command"):
        packets.encode_setpoint(9, 0, 0.0, np.zeros(6))


class Tap:
    """A UDP relay between the link and the arm that keeps every packet the link sends."""

    def __init__(self, target: str) -> None:
        host, port = target[len("udp://") :].split(":")
        self.target = (host, int(port))
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.01)
        self.address = f"udp://127.0.0.1:{self.sock.getsockname()[1]}"
        self.sent: list[bytes] = []
        self.peer = None
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self.run, name="rccl-test-tap")
        self.thread.start()

    def run(self) -> None:
        while not self.stop.is_set():
            try:
                data, who = self.sock.recvfrom(4096)
            except TimeoutError:
                continue
            if who == self.target:
                if self.peer is not None:
                    self.sock.sendto(data, self.peer)
            else:
                self.peer = who
                self.sent.append(data)
                self.sock.sendto(data, self.target)

    def close(self) -> None:
        self.stop.set()
        self.thread.join()
        self.sock.close()


class Recorder:
    """A virtual emulator's receive, wrapped: every packet the link hands it, kept."""

    def __init__(self, emu: rccl.ServoEmulator) -> None:
        self.sent: list[bytes] = []
        self.at: list[float] = []  # [s] when each came, on the emulator's clock
        self.clock = emu.clock
        self._receive = emu.receive
        emu.receive = self  # type: ignore[method-assign]

    def __call__(self, data: bytes) -> None:
        self.sent.append(data)
        self.at.append(self.clock.now())
        self._receive(data)


def check_the_wire(sent: list[bytes], period: float) -> None:
    got = [packets.decode_setpoint(p) for p in sent]
    assert got[0].command == packets.HELLO and got[0].t == period
    assert got[-1].command == packets.RELEASE
    body = [g for g in got if g.command == packets.SETPOINT]
    seqs = np.array([g.seq for g in body])
    assert len(body) > 10 and np.all(np.diff(seqs) >= 1)
    # each setpoint's time is its sample's: seq periods from the channel's start
    np.testing.assert_allclose([g.t for g in body], seqs * period, rtol=0, atol=1e-12)


def test_every_packet_the_lockstep_link_sends_decodes_under_the_documented_format() -> None:
    emu = rccl.ServoEmulator(ARM, clock="virtual")
    rec = Recorder(emu)
    link = rccl.Link(emu)
    rig = ph.Rig(ARM, controller=link)
    rig.move(JntAng(12, -68, 185, 3, -35, 4))
    link.close()
    check_the_wire(rec.sent, rccl.servo.DEFAULT_PERIOD_S)
    body = [packets.decode_setpoint(p) for p in rec.sent[1:-1]]
    assert [g.seq for g in body] == list(range(1, len(body) + 1))  # none skipped, in lockstep


@pytest.mark.realtime
def test_every_packet_the_link_sends_over_udp_decodes_under_the_documented_format(
    nothing_left,
) -> None:
    with rccl.ServoEmulator(ARM) as emu:
        tap = Tap(emu.address)
        try:
            link = rccl.Link(tap.address, timeout_s=2.0)
            rig = ph.Rig(ARM, controller=link)
            rig.speed = 30
            rig.move(JntAng(12, -68, 185, 3, -35, 4))
            link.close()
        finally:
            tap.close()
    check_the_wire(tap.sent, link.period_s)
    print(f"\n  over UDP: {link.stats!r}")


def test_random_bytes_change_nothing_in_the_arm_and_crash_nothing() -> None:
    rng = random.Random(3)
    emu = rccl.ServoEmulator(ARM, clock="virtual")
    q0 = emu.q
    good = packets.encode_setpoint(packets.SETPOINT, 1, 0.028, q0 + 0.3)
    for i in range(1500):
        kind = i % 3
        if kind == 0:
            data = rng.randbytes(rng.randrange(0, 200))
        elif kind == 1:  # the right size and magic, garbage after
            data = b"RCSP" + rng.randbytes(packets.SETPOINT_SIZE - 4)
        else:  # a real setpoint with one byte flipped
            k = rng.randrange(len(good))
            data = good[:k] + bytes([good[k] ^ (1 << rng.randrange(8))]) + good[k + 1 :]
        emu.receive(data)
        emu.clock.sleep(0.001)
    assert emu.received == 1500 and emu.bad == 1500
    np.testing.assert_array_equal(emu.q, q0)
    assert emu.powered and emu.fault == 0 and emu.answered == 0 and emu.reply() is None
    link = rccl.Link(emu)  # and it still serves
    rig = ph.Rig(ARM, controller=link)
    rig.move(JntAng(12, -68, 185, 3, -35, 4))
    link.close()


@pytest.mark.realtime
def test_random_bytes_over_udp_crash_nothing(nothing_left) -> None:
    rng = random.Random(3)
    with rccl.ServoEmulator(ARM) as emu:
        q0 = emu.q
        host, port = emu.address[len("udp://") :].split(":")
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            for i in range(300):
                s.sendto(rng.randbytes(rng.randrange(0, 200)), (host, int(port)))
                if i % 50 == 49:  # within the port's buffer
                    threading.Event().wait(0.02)
        np.testing.assert_array_equal(emu.q, q0)
        assert emu.powered and emu.fault == 0 and emu.answered == 0


# ----------------------------------------------------------------------------- the link
def test_a_rig_in_purdue_mode_moves_the_emulated_arm_where_it_says(arm) -> None:
    emu, link, rig = arm
    assert rig.mode == "purdue" and rig.trusted and link.virtual
    np.testing.assert_allclose(rig.q, emu.q, atol=1e-12)  # read back on connecting
    rig.move(JntAng(15, -60, 175, 10, -40, 20))
    np.testing.assert_allclose(np.degrees(emu.q), [15, -60, 175, 10, -40, 20], atol=0.011)
    rig.move(Loc(*rig.loc[:2], rig.loc[2] - 80, *rig.loc[3:]), path="straight")
    rig.depart(50.0)
    np.testing.assert_allclose(np.degrees(emu.q), np.degrees(rig.q), atol=0.011)
    assert link.stats.missed == 0 and emu.late == 0 and emu.fault == 0
    # lockstep: the clock moved one period a sample, and no setpoint was late
    assert link.time_s == pytest.approx(link.stats.sent * link.period_s, abs=1e-9)
    assert link.stats.late == 0 and max(link.stats.lateness_s) == 0.0


def run_of(seed: int) -> tuple:
    """Two motions with seeded drops and corruptions: everything the run shows."""
    emu, link, rig = virtual(drop_rate=0.05, corrupt_rate=0.05, seed=seed)
    rig.speed = 30
    rig.move(JntAng(40, -50, 170, 20, -50, 60))
    rig.move(Loc(*rig.loc[:2], rig.loc[2] - 60, *rig.loc[3:]), path="straight")
    link.close()
    arm_log = [(s, t, q.tobytes(), qd.tobytes()) for s, t, q, qd in emu.log]
    link_log = [(s, q.tobytes()) for s, q in link.log]
    st_ = link.stats
    counts = (st_.sent, st_.late, st_.replies, st_.missed, st_.corrupt, st_.skipped,
              emu.dropped, emu.late, emu.answered)  # fmt: skip
    return arm_log, link_log, counts, rig.q.tobytes()


def test_a_run_on_the_virtual_clock_repeats_bit_for_bit() -> None:
    a, b, c = run_of(5), run_of(5), run_of(6)
    assert a == b
    assert a[2][4] > 0 and a[2][6] > 0  # the faults were there: drops, corruptions
    assert c[0] != a[0]  # another seed is another run


def test_sleep_runs_samples_for_that_long_and_the_arm_holds(arm) -> None:
    emu, link, rig = arm
    rig.move(JntAng(12, -68, 185, 3, -35, 4))
    sent, t = link.stats.sent, link.time_s
    link.sleep(1.0)
    assert link.time_s == pytest.approx(t + 1.0, abs=1e-12)
    assert link.stats.sent - sent == 35  # the samples of a second at 28 ms
    np.testing.assert_allclose(np.degrees(emu.q), [12, -68, 185, 3, -35, 4], atol=0.011)
    with pytest.raises(BadInput, match="time >= 0"):
        link.sleep(-1.0)
    with pytest.raises(BadInput, match="samples >= 1"):
        link.delay(0.01, samples=0)
    with pytest.raises(BadInput, match="'wall' or 'virtual'"):
        rccl.ServoEmulator(ARM, clock="sundial")


def test_a_straight_line_at_speed_50_stays_within_half_a_millimetre_of_it(arm) -> None:
    emu, _link, rig = arm
    rig.speed = 50
    start = rig.loc
    end = Loc(start[0] - 250, start[1] + 200, start[2] + 150, *start[3:])
    n0 = emu.log.total
    rig.move(end, path="straight")
    tool = np.array(rig.robot.tool_matrix)
    pts = np.array([(arm_t6(emu, q) @ tool)[:3, 3] for _, _, q, _ in emu.log[n0 - emu.log.total :]])
    a, b = matrix_from_loc(start)[:3, 3], matrix_from_loc(end)[:3, 3]
    u = (b - a) / np.linalg.norm(b - a)
    off = (pts - a) - np.outer((pts - a) @ u, u)
    dist = np.linalg.norm(off, axis=1)
    assert len(pts) > 20 and dist.max() < 0.5, dist.max()
    assert np.linalg.norm(pts[-1] - b) < 0.25  # settled: every joint within 0.01 deg


def test_loc_feedback_recovers_the_arms_joints_in_every_configuration(arm) -> None:
    """Each of the arm's configurations that a joint motion can reach from here, visited."""
    emu, link, rig = arm
    robot = rig.robot
    loc = robot.loc(np.radians([10, -70, 190, 0, -30, 0]))
    targets = []
    for sol in robot.ik_solutions(loc):
        q = np.asarray(sol.q)
        if not robot.collisions(q, np.zeros(3)) and abs(math.sin(q[4])) > 0.05:
            targets.append(q)
    assert len(targets) >= 4
    n0 = link.log.total
    for q in targets:
        rig.move(JntAng.from_radians(q))
    truth = {seq: qa for seq, _, qa, _ in emu.log}
    recovered = list(link.log)[n0 - link.log.total :]
    compared = [(truth[s], q) for s, q in recovered if s in truth]
    assert len(compared) > 50
    worst = max(np.degrees(np.abs(a - b)).max() for a, b in compared)
    assert worst < 1e-6, worst


def test_a_link_to_nothing_or_to_an_arm_that_sends_joints_is_refused(nothing_left) -> None:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))  # a port that hears and never answers
        port = s.getsockname()[1]
        with pytest.raises(ControllerLost, match="no answer from udp://127.0.0.1"):
            rccl.Link(f"udp://127.0.0.1:{port}", timeout_s=0.2)
    with pytest.raises(BadInput, match="udp://HOST:PORT"):
        rccl.Link("127.0.0.1")
    with pytest.raises(BadInput, match="feedback"):
        rccl.Link("udp://127.0.0.1:9", feedback="pose")
    emu, link, rig = virtual(feedback="joints")  # the link expects Locs
    with pytest.raises(ControllerLost, match="sends joints"):
        rig.move(JntAng(12, -68, 185, 3, -35, 4))
    assert not rig.trusted
    link.close()
    emu = rccl.ServoEmulator(ARM, clock="virtual", period_s=0.004)
    with pytest.raises(ControllerRefused, match="NOT UNDER CONTROL"):
        rccl.Link(emu)  # at 28 ms


def test_joint_feedback_works_too() -> None:
    emu, link, rig = virtual(link={"feedback": "joints"}, feedback="joints")
    rig.move(JntAng(12, -68, 185, 3, -35, 4))
    np.testing.assert_allclose(np.degrees(emu.q), [12, -68, 185, 3, -35, 4], atol=0.011)
    link.close()


# ----------------------------------------------------------------------------- faults
def stops_where_the_arm_says(emu, link, rig) -> None:
    """The arm is at rest, and the rig, once synced, is where the arm is."""
    assert not rig.trusted
    with pytest.raises(ControllerOutOfSync, match="sync"):
        rig.move(JntAng(10, -70, 190, 0, -30, 0))
    rig.sync()
    assert rig.trusted
    np.testing.assert_allclose(rig.q, emu.q, atol=1e-9)
    assert np.all(emu.qd == 0.0)


@pytest.mark.parametrize(
    ("fault", "words"),
    [("power_off_after_s", "ARM POWER OFF"), ("servo_fault_after_s", "SERVO FAULT")],
)
def test_an_arm_fault_part_way_stops_it_and_leaves_the_rig_untrusted(
    fault: str, words: str
) -> None:
    emu = rccl.ServoEmulator(ARM, clock="virtual", **{fault: 0.3})
    rec = Recorder(emu)
    link = rccl.Link(emu)
    rig = ph.Rig(ARM, controller=link)
    start = rig.q
    with pytest.raises(ControllerOutOfSync, match=f"{words}: the arm stopped part way") as e:
        rig.move(JntAng(60, -30, 150, 40, -60, 90))
    assert isinstance(e.value.__cause__, ControllerRefused)
    assert np.abs(emu.q - start).max() > 0.01 and not emu.powered
    assert str(emu.fault) == words and emu.fault == packets.Fault[words.replace(" ", "_")]
    # timed in virtual seconds from the first setpoint that moved the arm: the brakes hold
    # (the rates exactly zero) from the first sample 0.3 s or more after it
    P = link.period_s
    sps = [(t, packets.decode_setpoint(d)) for t, d in zip(rec.at, rec.sent)]
    moved_at = min(t for t, sp in sps if sp.command == packets.SETPOINT and np.any(sp.q != start))
    t_off = min(t for _, t, _, qd in emu.log if t > moved_at and np.all(qd == 0.0))
    assert 0.3 - 1e-9 <= t_off - moved_at < 0.3 + P
    stops_where_the_arm_says(emu, link, rig)
    with pytest.raises(ControllerRefused, match=words):
        rig.move(JntAng(10, -70, 190, 0, -30, 0))
    before = emu.q
    assert rig.trusted  # a refusal before any motion: the arm did not move
    np.testing.assert_array_equal(emu.q, before)
    emu.power_on()
    rig.move(JntAng(10, -70, 190, 0, -30, 0))
    np.testing.assert_allclose(np.degrees(emu.q), [10, -70, 190, 0, -30, 0], atol=0.011)
    link.close()


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"hang_after_s": 0.2}, "no reply from the arm"), ({}, "no reply from the arm")],
    ids=["hang-up", "arm-gone"],
)
def test_a_lost_link_raises_controller_lost_and_the_rig_stays_untrusted(
    kwargs: dict, match: str
) -> None:
    emu, link, rig = virtual(link={"timeout_s": 0.2}, **kwargs)
    if "hang_after_s" not in kwargs:
        emu.close()  # the arm's side goes away between motions
    t0 = link.time_s
    with pytest.raises(ControllerLost, match=match):
        rig.move(JntAng(60, -30, 150, 40, -60, 90))
    assert not rig.trusted
    if "hang_after_s" not in kwargs:  # lost within the timeout and a sample, on the clock
        assert link.time_s - t0 == pytest.approx(0.2, abs=2 * link.period_s)
    with pytest.raises(ControllerLost, match=match):
        rig.sync()
    assert not rig.trusted
    link.close()


def test_every_setpoint_lost_is_late_samples_and_the_arm_stops_unmoved() -> None:
    emu, link, rig = virtual(drop_rate=1.0)
    start = emu.q
    with pytest.raises(ControllerRefused, match="TOO MANY LATE SAMPLES"):
        rig.move(JntAng(12, -68, 185, 3, -35, 4))
    assert rig.trusted and not emu.powered and emu.late == rccl.servo.MAX_LATE
    np.testing.assert_allclose(emu.q, start, atol=1e-9)
    link.close()


def test_a_reply_always_garbled_is_a_lost_link_from_hello_on() -> None:
    emu = rccl.ServoEmulator(ARM, clock="virtual", corrupt_rate=1.0)
    with pytest.raises(ControllerLost, match="no readable answer"):
        rccl.Link(emu, timeout_s=0.2)


def test_a_few_lost_or_garbled_packets_are_ridden_out() -> None:
    emu, link, rig = virtual(drop_rate=0.05, corrupt_rate=0.05, seed=11)
    rig.speed = 30  # a lost setpoint is a held one: at full speed a stop-and-go saturates
    rig.move(JntAng(40, -50, 170, 20, -50, 60))
    rig.move(JntAng(10, -70, 190, 0, -30, 0))
    assert emu.dropped > 0 and link.stats.corrupt > 0 and link.stats.missed > 0
    assert emu.fault == 0 and rig.trusted
    np.testing.assert_allclose(np.degrees(emu.q), [10, -70, 190, 0, -30, 0], atol=0.011)
    link.close()


def hello(emu: rccl.ServoEmulator) -> packets.State:
    """The protocol by hand, in memory: HELLO, and the arm's answer."""
    emu.receive(packets.encode_setpoint(packets.HELLO, 0, 0.028, np.zeros(6)))
    return packets.decode_state(emu.reply())


@pytest.mark.parametrize(
    ("step_deg", "words"),
    [
        ((0, 0, 0, 0, 0, 20.0), "JOINT VELOCITY LIMIT"),  # 714 deg/s for a 28 ms sample
        ((0, 0, 40.0, 0, 0, 0), "JOINT LIMIT"),  # J3 to 230, over its 225
    ],
)
def test_the_arm_checks_each_setpoint_and_stops_on_a_bad_one(step_deg, words) -> None:
    emu = rccl.ServoEmulator(ARM, clock="virtual")
    q0 = hello(emu).feedback
    emu.clock.sleep(0.028)
    emu.receive(packets.encode_setpoint(packets.SETPOINT, 1, 0.028, q0 + np.radians(step_deg)))
    got = packets.decode_state(emu.reply())
    assert packets.FAULTS[got.fault] == words and not got.powered
    assert got.fault == packets.Fault[words.replace(" ", "_")]
    np.testing.assert_array_equal(emu.q, q0)


def test_a_stalled_motor_is_a_current_fault() -> None:
    """J2 asked to swing ±2 deg every sample (under its rate limit): its amplifier saturates."""
    emu = rccl.ServoEmulator(ARM, clock="virtual")
    q0 = hello(emu).feedback
    for k in range(1, 40):
        emu.clock.sleep(0.028)
        q = q0 + np.radians([0, 2.0 * (-1) ** k, 0, 0, 0, 0])
        emu.receive(packets.encode_setpoint(packets.SETPOINT, k, 0.028 * k, q))
        got = packets.decode_state(emu.reply())
        if got.fault:
            break
    assert packets.FAULTS[got.fault] == "MOTOR CURRENT LIMIT"
    assert np.abs(got.torque[1]) == pytest.approx(emu.robot.model.effortLimit[1])


def test_a_silent_host_is_held_then_powered_off_after_max_late_samples() -> None:
    emu = rccl.ServoEmulator(ARM, clock="virtual")
    q0 = hello(emu).feedback
    emu.clock.sleep(10 * 0.028)  # nothing from the host for ten periods
    states = []
    while (data := emu.reply()) is not None:
        states.append(packets.decode_state(data))
    assert [x.late for x in states] == list(range(1, rccl.servo.MAX_LATE + 1))
    assert all(x.held for x in states)
    # each late sample a period and a half after the last setpoint, then a period apart
    np.testing.assert_allclose([x.t for x in states], 0.028 * (1.5 + np.arange(5)), atol=1e-12)
    assert packets.FAULTS[states[-1].fault] == "TOO MANY LATE SAMPLES"
    np.testing.assert_allclose(emu.q, q0, atol=1e-6)  # it held


@pytest.mark.parametrize("late_periods", [0.3, 1.2, 4.4, 4.6])
def test_a_late_host_is_held_and_powered_off_exactly_at_max_late(arm, late_periods) -> None:
    """The host late by ``late_periods`` periods at one sample: each late sample the arm holds
    is a period and a half after the last setpoint, then one a period; the fifth powers it
    off."""
    emu, link, rig = arm
    P = link.period_s
    rig.move(JntAng(12, -68, 185, 3, -35, 4))
    link.sleep(5 * P)
    late0, held, host_late0 = emu.late, emu.q, link.stats.late
    link.delay(late_periods * P)
    link.sleep(3 * P + late_periods * P)
    expect = math.floor(late_periods - 0.5) + 1 if late_periods >= 0.5 else 0
    assert emu.late - late0 == expect
    assert link.stats.late - host_late0 == 1  # the one sample, counted by the host too
    powered_off = expect >= rccl.servo.MAX_LATE
    assert emu.powered is not powered_off
    if powered_off:
        assert str(emu.fault) == "TOO MANY LATE SAMPLES"
        with pytest.raises(ControllerRefused, match="TOO MANY LATE SAMPLES"):
            rig.move(JntAng(10, -70, 190, 0, -30, 0))
    np.testing.assert_allclose(emu.q, held, atol=2e-5)  # held where it was (settling in µrad)
    if not powered_off:
        rig.move(JntAng(10, -70, 190, 0, -30, 0))
        np.testing.assert_allclose(np.degrees(emu.q), [10, -70, 190, 0, -30, 0], atol=0.011)


def test_the_fault_codes_are_an_enum_with_the_arms_words() -> None:
    assert [int(f) for f in packets.Fault] == list(range(8))
    assert str(packets.Fault.MOTOR_CURRENT_LIMIT) == "MOTOR CURRENT LIMIT"
    assert packets.FAULTS[packets.Fault.NONE] == "" and packets.FAULTS[5] == "TOO MANY LATE SAMPLES"
    st_ = packets.State(1, 0.0, False, False, 0, packets.Fault.SERVO_FAULT, False, np.zeros(6),
                        np.zeros(6))  # fmt: skip
    got = packets.decode_state(packets.encode_state(st_))
    assert got.fault is packets.Fault.SERVO_FAULT
    with pytest.raises(BadInput, match="fault 9"):
        bad = st_._replace(fault=9)
        packets.decode_state(packets.encode_state(bad))


# ----------------------------------------------------------------------------- the generator
def conveyor(emu: rccl.ServoEmulator, speed: float, offset=(40.0, 30.0, -40.0)):
    """COORD: a frame that starts near the arm's TOOL and moves along x at ``speed`` mm/s."""
    start = emu.t6() @ trans(0, 0, 100)
    start[:3, 3] += offset
    calls: list[float] = []

    def coord(t: float) -> np.ndarray:
        calls.append(t)
        T = start.copy()
        T[0, 3] += speed * t
        return T

    return coord, calls


def test_the_arm_follows_a_conveyor_within_a_millimetre(arm) -> None:
    emu, link, rig = arm
    fn, calls = conveyor(emu, 100.0)
    truth, _ = conveyor(emu, 100.0)  # the same motion, for the test's own use
    tool = trans(0, 0, 100)
    eq = rccl.Position([rccl.T6, rccl.const(tool)], [rccl.func(fn, "COORD"), rccl.const(np.eye(4))])
    m = rccl.Manipulator(rig)
    n0 = emu.log.total
    req = m.move(eq, mode="cartesian")
    assert m.wait(req, timeout_s=10) and req.status == "done"
    link.sleep(1.0)  # tracking
    m.stop()
    log = emu.log[n0 - emu.log.total :]
    # the arm's TOOL against COORD · POS at the same time: the state for setpoint k is the arm
    # at k periods on the link's clock, COORD's time is the manipulator's
    errs = []
    for seq, _, q, _ in log:
        t = seq * link.period_s - m.t0_s
        if req.started_s + req.duration_s + 0.3 <= t <= req.started_s + req.duration_s + 0.9:
            errs.append(np.linalg.norm((arm_t6(emu, q) @ tool)[:3, 3] - truth(t)[:3, 3]))
    assert len(errs) > 15
    assert max(errs) < 1.0, max(errs)
    # RCCL's age: never twice in one sample, and the samples a period apart
    ts = np.array(calls)
    assert len(np.unique(ts)) == len(ts)
    steps = np.diff(ts)
    np.testing.assert_allclose(steps[steps < 1.5 * link.period_s], link.period_s, atol=1e-9)
    m.close()


def test_a_cartesian_motion_to_a_still_target_is_a_straight_line(arm) -> None:
    emu, link, rig = arm
    T0 = emu.t6()
    goal = T0.copy()
    goal[:3, 3] += (-200.0, 150.0, 100.0)
    m = rccl.Manipulator(rig)
    n0 = emu.log.total
    req = m.move(rccl.Position([rccl.T6], [rccl.const(goal)]), mode="cartesian", velocity=150.0)
    assert m.wait(req, timeout_s=10)
    link.sleep(0.5)
    m.close()
    pts = np.array([arm_t6(emu, q)[:3, 3] for _, _, q, _ in emu.log[n0 - emu.log.total :]])
    a, b = T0[:3, 3], goal[:3, 3]
    u = (b - a) / np.linalg.norm(b - a)
    dist = np.linalg.norm((pts - a) - np.outer((pts - a) @ u, u), axis=1)
    assert dist.max() < 0.5, dist.max()
    assert np.linalg.norm(pts[-1] - b) < 0.1
    np.testing.assert_allclose(rig.q, emu.q, atol=1e-5)  # closed: the rig synced (it settles)


def test_a_joint_motion_and_its_queue_run_in_order(arm) -> None:
    emu, link, rig = arm
    T0 = emu.t6()
    up, down = T0 @ trans(0, 0, -60), T0 @ trans(30, 0, 0)
    m = rccl.Manipulator(rig)
    r1 = m.move(rccl.Position([rccl.T6], [rccl.const(up)]), mode="joint", tseg_s=0.6)
    r2 = m.move(rccl.Position([rccl.T6], [rccl.const(down)]), mode="joint", tseg_s=0.6)
    assert r2.status == "queued"
    assert m.wait(r2, timeout_s=10)
    assert r1.status == r2.status == "done"
    assert r1.ended_s <= r2.started_s + 1e-9
    assert r1.duration_s == pytest.approx(0.6)
    assert r1.ended_s == pytest.approx(r1.started_s + 0.6, abs=link.period_s)  # on the clock
    link.sleep(0.4)
    np.testing.assert_allclose(emu.t6()[:3, 3], down[:3, 3], atol=0.1)
    m.close()


def test_the_generator_stops_the_arm_rather_than_send_a_bad_setpoint(arm) -> None:
    emu, link, rig = arm
    far = emu.t6()
    far[0, 3] += 5000.0  # out of reach
    m = rccl.Manipulator(rig)
    req = m.move(rccl.Position([rccl.T6], [rccl.const(far)]), mode="cartesian", velocity=200.0)
    with pytest.raises(Unreachable) as e:  # out of reach, or too fast as the arm stretches
        m.wait(req, timeout_s=60)
    assert e.value.reason in ("out of reach", "too fast", "too sudden")
    assert req.status == "failed"
    assert link.run_until(lambda: np.abs(emu.qd).max() < 1e-3, 3.0)
    assert emu.fault == 0  # stopped, not faulted
    # and a target that the joints' rate cannot follow: a jump, the rate check refuses it
    jump = rccl.varb(emu.t6(), "JUMP")
    req = m.move(rccl.Position([rccl.T6], [jump]), mode="cartesian", velocity=50.0)
    assert m.wait(req, timeout_s=10)
    jump.set(emu.t6() @ rotz(60.0))  # J6 would turn 60 deg in one sample
    assert not link.run_until(lambda: emu.fault != 0, 1.0)  # never sent: the arm never faults
    assert isinstance(m.error, Unreachable) and m.error.reason == "too fast"
    m.stop()
    m.close()


def test_a_joint_motion_changes_configuration_and_the_new_one_is_held(arm) -> None:
    emu, link, rig = arm
    robot = rig.robot
    T0 = emu.t6()
    words0 = set(ik.config_of(emu.q, robot).split())
    goal = next(
        sol for sol in robot.ik_solutions(robot.loc(emu.q))
        if ("ABOVE" in sol.config.split()) != ("ABOVE" in words0)
        and not robot.collisions(np.asarray(sol.q), np.zeros(3)) and abs(math.sin(sol.q[4])) > 0.05
    )  # fmt: skip
    elbow = "ABOVE" if "ABOVE" in goal.config else "BELOW"
    m = rccl.Manipulator(rig)
    here = rccl.Position([rccl.T6], [rccl.const(T0)])
    with pytest.raises(BadInput, match="joint motion only"):
        m.move(here, mode="cartesian", config=elbow)
    with pytest.raises(BadInput, match="one of each pair"):
        m.move(here, config="ABOVE BELOW")
    with pytest.raises(BadInput, match="VAL's words"):
        m.move(here, config="UPSIDE")
    r = m.move(here, mode="joint", tseg_s=3.0, config=elbow)
    assert m.wait(r, timeout_s=20), m.error
    link.sleep(0.5)
    assert elbow in ik.config_of(emu.q, robot).split()
    np.testing.assert_allclose(emu.t6()[:3, 3], T0[:3, 3], atol=0.2)  # the same pose
    r = m.move(rccl.Position([rccl.T6], [rccl.const(T0 @ trans(0, 0, -30))]), mode="cartesian",
               velocity=50.0)  # fmt: skip
    assert m.wait(r, timeout_s=10)
    assert elbow in ik.config_of(emu.q, robot).split()  # held through the next motion
    m.close()


def test_a_generator_cannot_share_the_arm_with_rig_motions(arm) -> None:
    emu, _link, rig = arm
    m = rccl.Manipulator(rig)
    with pytest.raises(ControllerRefused, match="Manipulator drives the arm"):
        rig.move(JntAng(12, -68, 185, 3, -35, 4))
    with pytest.raises(ControllerRefused, match="another generator"):
        rccl.Manipulator(rig)
    with pytest.raises(BadInput, match="rccl.Position"):
        m.move(np.eye(4))  # type: ignore[arg-type]
    with pytest.raises(BadInput, match="mode"):
        m.move(rccl.Position([rccl.T6], [rccl.const(emu.t6())]), mode="straight")
    with pytest.raises(BadInput, match="tseg_s must be"):
        m.move(rccl.Position([rccl.T6], [rccl.const(emu.t6())]), tseg_s=0.1, ta_s=0.2)
    with pytest.raises(BadInput, match="not both"):
        m.move(rccl.Position([rccl.T6], [rccl.const(emu.t6())]), tseg_s=1.0, velocity=10.0)
    m.close()
    rig.move(JntAng(12, -68, 185, 3, -35, 4))  # handed back


def test_a_manipulator_needs_a_trusted_purdue_rig() -> None:
    with pytest.raises(BadInput, match="purdue mode"):
        rccl.Manipulator(ph.Rig(ARM))


@pytest.mark.realtime
def test_an_overrunning_func_term_is_counted_and_its_setpoint_reported_late(nothing_left) -> None:
    with rccl.ServoEmulator(ARM) as emu:
        link = rccl.Link(emu, timeout_s=2.0)
        rig = ph.Rig(ARM, controller=link)
        T = emu.t6()
        slow_at = []

        def slow(t: float) -> np.ndarray:
            if len(slow_at) == 10:
                threading.Event().wait(0.6 * link.period_s)  # over its share, within the period
            if len(slow_at) == 20:
                threading.Event().wait(1.3 * link.period_s)  # past the next sample: late
            slow_at.append(t)
            return T

        m = rccl.Manipulator(rig)
        req = m.move(rccl.Position([rccl.T6], [rccl.func(slow, "SLOW")]), tseg_s=0.8)
        assert m.wait(req, timeout_s=10)
        # the two slow calls (and any that a busy machine made slow too), each counted once
        assert m.stats.overruns == req.position.rhs[0].overruns >= 2
        assert link.stats.late >= 1
        assert max(link.stats.lateness_s) > 0.25 * link.period_s  # the 1.3-period one
        print(f"\n  {link.stats!r}; arm: late {emu.late}, fault {emu.fault!r}")
        m.close()
        link.close()


def test_on_the_virtual_clock_a_func_term_sees_the_samples_times_and_costs_none(arm) -> None:
    emu, link, rig = arm
    T = emu.t6()
    seen: list[float] = []

    def still(t: float) -> np.ndarray:
        seen.append(t)
        return T

    m = rccl.Manipulator(rig)
    req = m.move(rccl.Position([rccl.T6], [rccl.func(still, "STILL")]), tseg_s=0.8)
    link.delay(0.5 * link.period_s, samples=2)  # the host late twice: reported, not absorbed
    assert m.wait(req, timeout_s=10)
    P = link.period_s
    ks = np.array(seen) / P
    np.testing.assert_allclose(ks, np.round(ks), atol=1e-9)  # each a sample's time, k P
    assert np.all(np.diff(np.round(ks)) == 1)  # once a sample, none skipped
    assert req.position.rhs[0].budget_s is None and m.stats.overruns == 0
    assert link.stats.late == 2 and max(link.stats.lateness_s) == pytest.approx(0.5 * P)
    assert emu.late == 0  # half a period late is not late for the arm (a period and a half)
    m.close()


def test_the_profile_is_smooth_and_ends_at_rest() -> None:
    T, ta = 1.0, 0.2
    tau = np.linspace(0, T, 2001)
    s = np.array([rccl.profile(x, T, ta) for x in tau])
    assert s[0] == 0.0 and s[-1] == 1.0 and np.all(np.diff(s) >= 0)
    v = np.gradient(s, tau)
    assert abs(v[0]) < 1e-3 and abs(v[-1]) < 1e-3
    assert v.max() == pytest.approx(1.0 / (T - ta), rel=1e-3)


def test_with_a_failing_move_then_outside_limits_names_the_joint(arm) -> None:
    _emu, _link, rig = arm
    T = rig.robot.base_inv @ rig.robot.placement("t6", np.radians([10, -70, 190, 0, -30, 0]))
    # J6 turns 170 deg, then 170 more: past its 266 limit on the way
    m = rccl.Manipulator(rig)
    r = m.move(rccl.Position([rccl.T6], [rccl.const(T @ rotz(170))]), mode="joint", tseg_s=1.5)
    assert m.wait(r, timeout_s=10)
    r = m.move(rccl.Position([rccl.T6], [rccl.const(T @ rotz(340))]), mode="joint", tseg_s=1.5)
    with pytest.raises((OutsideLimits, Unreachable), match="J6"):
        m.wait(r, timeout_s=10)
    m.close()


# ------------------------------------------------------------------------ the channel's process
def conveyor_x(t: float) -> np.ndarray:
    """A frame moving along x at 20 mm/s: a module-level function, so it pickles."""
    return trans(20.0 * t, 0.0, 0.0)


def test_terms_and_errors_cross_to_another_process_as_they_were() -> None:
    import pickle

    v = rccl.varb(trans(1, 2, 3), "V")
    f = rccl.func(conveyor_x, "CONVEYOR")
    eq = rccl.Position([rccl.T6, rccl.const(trans(0, 0, 5))], [f, v], "grasp")
    got = pickle.loads(pickle.dumps(eq))
    assert got.lhs[0] is rccl.T6  # T6 is the module's own, not a copy
    assert [t.key for t in got.terms] == [t.key for t in eq.terms] and got.rhs[1] is not v
    np.testing.assert_allclose(got.t6(2.0), eq.t6(2.0), atol=1e-12)
    heard = []
    v.listen(lambda term, T: heard.append((term.key, T[0, 3])))
    v.set(trans(7, 0, 0))
    assert heard == [(v.key, 7.0)]
    with pytest.raises(Exception, match="lambda"):
        pickle.dumps(rccl.func(lambda t: np.eye(4), "L"))
    refused = ControllerRefused("move", "ARM POWER OFF")
    out = ControllerOutOfSync("ARM POWER OFF: the arm stopped part way")
    out.__cause__ = refused
    back = pickle.loads(pickle.dumps(out))
    assert type(back) is ControllerOutOfSync and str(back) == str(out)
    assert (
        isinstance(back.__cause__, ControllerRefused) and back.__cause__.message == refused.message
    )
    un = pickle.loads(pickle.dumps(Unreachable("T6", "too fast", "J6 would turn")))
    assert (un.reason, str(un)) == ("too fast", str(Unreachable("T6", "too fast", "J6 would turn")))
    with pytest.raises(BadInput, match="lockstep"):
        rccl.ProcessLink(rccl.ServoEmulator(ARM, clock="virtual"))


def channel_processes() -> list[psutil.Process]:
    """This process's live channel children. A child that has ended but is not yet reaped
    (a zombie: an earlier test's, in a busy worker) has no command line to read, and is
    not a live channel: psutil's ZombieProcess on it failed the test at random."""
    found = []
    for p in psutil.Process().children(recursive=True):
        try:
            cmd = " ".join(p.cmdline())
        except (psutil.ZombieProcess, psutil.NoSuchProcess):
            continue
        if "puma_head.rccl.process" in cmd:
            found.append(p)
    return found


@pytest.mark.realtime
def test_a_process_link_streams_and_runs_the_generator_in_its_own_process(nothing_left) -> None:
    with rccl.ServoEmulator(ARM) as emu:
        link = rccl.ProcessLink(emu, timeout_s=2.0, preload=(conveyor_x.__module__,))
        try:
            assert [p.pid for p in channel_processes()] == [link.pid]
            rig = ph.Rig(ARM, controller=link)
            rig.speed = 30
            rig.move(JntAng(15, -60, 175, 10, -40, 20))
            np.testing.assert_allclose(np.degrees(emu.q), [15, -60, 175, 10, -40, 20], atol=0.011)
            np.testing.assert_allclose(np.degrees(rig.q - emu.q), 0.0, atol=0.011)  # settled
            with pytest.raises(BadInput, match="generator is an rccl.Manipulator"):
                link.drive(lambda t, q: None)
            with pytest.raises(BadInput, match="samples are in its process"):
                link.observe(lambda: None)
            m = rccl.Manipulator(rig)
            assert isinstance(m, rccl.ProcessManipulator)
            with pytest.raises(BadInput, match="'LOCAL' runs in the channel's process"):
                m.move(rccl.Position([rccl.T6], [rccl.func(lambda t: np.eye(4), "LOCAL")]))
            T0 = emu.t6()
            offset = rccl.varb(T0, "OFFSET")
            eq = rccl.Position([rccl.T6], [rccl.func(conveyor_x, "CONVEYOR"), offset])
            req = m.move(eq, mode="cartesian", velocity=50.0)
            assert m.wait(req, timeout_s=20) and req.status == "done"
            lower = trans(0, 0, -1.0) @ T0  # a millimetre down: within a sample's rates
            goal_z = lower[2, 3]
            assert abs(emu.t6()[2, 3] - goal_z) > 0.8
            offset.set(lower)  # reaches the process: the arm follows it
            assert link.run_until(lambda: abs(emu.t6()[2, 3] - goal_z) < 0.2, 10.0), m.error
            far_T = T0.copy()
            far_T[0, 3] += 5000.0  # out of reach
            far = rccl.Position([rccl.T6], [rccl.const(far_T)])
            req = m.move(far, mode="cartesian", velocity=200.0)
            with pytest.raises(Unreachable):  # raised there, as it was
                m.wait(req, timeout_s=60)
            assert m.stats.samples > 10 and emu.fault == 0
            m.close()
            assert rig.trusted
            lat = list(link.stats.lateness_s)
            print(
                f"\n  the process link: {link.stats!r}",
                [(i, round(x * 1e3, 1)) for i, x in enumerate(lat) if x > 1e-3],
            )
        finally:
            link.close()
    assert not channel_processes()


@pytest.mark.realtime
def test_a_channel_process_that_dies_is_a_lost_link(nothing_left) -> None:
    with rccl.ServoEmulator(ARM) as emu:
        link = rccl.ProcessLink(emu, timeout_s=2.0)
        rig = ph.Rig(ARM, controller=link)
        assert signal_own([link.pid]) == {link.pid}  # the link's own child, and only it
        with pytest.raises(ControllerLost, match="the channel's process"):
            rig.move(JntAng(12, -68, 185, 3, -35, 4))
        assert not rig.trusted
        link.close()
    assert not channel_processes()


def test_the_manipulators_rotation_log_and_exp_are_pinocchios() -> None:
    """The generator's own so(3) maps (its cartesian interpolation): a wrong skew matrix or
    the half-turn branch's axis survived the tenth mutation run."""
    import pinocchio as pin

    from puma_head.rccl.manipulator import _exp3, _log3

    rng = np.random.default_rng(47)
    ws = [rng.normal(size=3) * a for a in rng.uniform(0.01, 3.1, 40)]
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    ws += [axis * (np.pi - 1e-8), np.array([np.pi, 0.0, 0.0]), np.zeros(3), axis * 1e-10]
    for w in ws:
        R = pin.exp3(w)
        np.testing.assert_allclose(_exp3(w), R, atol=1e-12)
        back = _log3(R)
        np.testing.assert_allclose(pin.exp3(back), R, atol=1e-7)  # the same rotation
        if np.linalg.norm(w) < np.pi - 1e-6:
            np.testing.assert_allclose(back, w, atol=1e-9)


WARM_SCRIPT = """
import sys
from puma_head import rccl
from puma_head._kernels import jit

with rccl.ServoEmulator("puma761") as emu:
    rccl.Link(emu.address, timeout_s=5.0).close()
assert "numba" not in sys.modules, "a link imported numba"
import numba
rccl.Link(rccl.ServoEmulator("puma761", clock="virtual")).close()
assert not any(k.warmed for k in jit.PER_CALL), "a lockstep link warmed the kernels"
with rccl.ServoEmulator("puma761") as emu:
    rccl.Link(emu.address, timeout_s=5.0).close()
cold = [k.fn.__name__ for k in jit.PER_CALL if k.example is not None and not k.warmed]
assert not cold, cold
print("ok")
"""


def test_a_wall_clock_link_warms_the_kernels_only_once_numba_is_loaded() -> None:
    """In a fresh process: a UDP link made before numba is imported does not import it (1-2
    s of a held interpreter); a lockstep link warms nothing; a UDP link made once numba is
    loaded warms every per-call kernel before its stream starts."""
    import subprocess
    import sys

    out = subprocess.run(
        [sys.executable, "-c", WARM_SCRIPT], capture_output=True, text=True, timeout=300
    )
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr[-2000:]
