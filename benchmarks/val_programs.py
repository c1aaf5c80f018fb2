"""Motions and VAL programs: MOVES against TOPP-RA, programs planned, checked and sent."""

from __future__ import annotations

import tracemalloc

import numpy as np
from common import Busy, Data, Row, _Quiet, fmt_t, interleaved, median_time, numba_off

#: the mixed program's block: every motion instruction, a one-motion SPEED and SPEED ALWAYS,
#: and configuration changes (FLIP and back, RIGHTY and back) at joint motions
MIXED_BLOCK = (
    "SPEED 60 ALWAYS", "MOVE HOME", "APPROS PART, 50", "MOVES PART", "DEPARTS 80", "SPEED 150",
    "APPRO BOX, 80", "MOVE BOX", "DEPART 60", "FLIP", "MOVE HOME", "NOFLIP", "MOVE BIN",
    "RIGHTY", "MOVE HOME", "LEFTY", "MOVE BOX", "DRIVE 2, 10, 50", "DRIVE 3, -15, 80",
    "APPRO BIN, 40", "MOVES BIN", "DEPARTS 40", "SHIFT PART BY 0, 0.5, 0", "X = X + 1",
)  # fmt: skip
#: its locations: HOME has J4 = 80 deg, where the flipped wrist is inside J4's limits
MIXED_LOCS = {
    "PART": (500, 200, 100, 0, 90, 0),
    "BOX": (300, 400, 100, 0, 90, 0),
    "BIN": (450, -150, 150, 0, 90, 0),
    "HOME": (687.264, 184.697, 305.094, 130.736, 14.06, 108.855),
}


def mixed_program(lines: int = 1000) -> str:
    """The mixed program of ``lines`` lines: ``X = 0``, then :data:`MIXED_BLOCK` over and over."""
    body = [MIXED_BLOCK[k % len(MIXED_BLOCK)] for k in range(lines - 1)]
    return "\n".join(["X = 0", *body])


def rows(row: Row, data: Data) -> None:
    """Motions and VAL programs: MOVES against TOPP-RA, programs planned, checked and sent."""
    import puma_head as ph

    numba_off(True)  # the [fast] install, numba loaded, as after the other families
    robot = data.robot
    # MOVES: a straight line of about a second, sampled at 1 kHz
    from puma_head import motion, straight

    q_line = np.radians([10, -150, 160, 20, 40, 30])
    l0 = robot.loc(q_line)
    goal = ph.Loc(l0.x + 150, l0.y - 100, l0.z - 80, l0.o + 5, l0.a - 5, l0.t + 10)
    traj = motion.moves(robot, q_line, goal)
    o, _ = interleaved(lambda: motion.moves(robot, q_line, goal), lambda: None, 5, 1)
    per_s = o / traj.duration
    row(f"motion.moves, {traj.duration:.2f} s of path at 1 kHz ({len(traj)} samples)", fmt_t(o),
        "", f"{fmt_t(per_s)} per s", "< 50 ms per s", per_s < 0.05)  # fmt: skip
    o_j, _ = interleaved(lambda: motion.move(robot, q_line, goal), lambda: None, 20, 1)
    tj = motion.move(robot, q_line, goal)
    row(f"motion.move (joint), {tj.duration:.2f} s of path at 1 kHz", fmt_t(o_j), "", "",
        "(reported)", None)  # fmt: skip
    try:  # TOPP-RA on the same geometric path: time-optimal, no jerk limit
        import toppra
        import toppra.algorithm as ta_algo
        import toppra.constraint as ta_con

        toppra.setup_logging("WARNING")
        vmax, amax, _ = motion.limits(robot)
        ss = np.linspace(0.0, 1.0, 201)
        # the same geometric path: our IK branch at 201 evenly spaced points of the line
        line = straight.Line(robot.placement("tool", q_line), ph.matrix_from_loc(goal))
        qs = straight.Branch(robot, line, q_line).at_s(ss)

        def topp() -> object:
            inst = ta_algo.TOPPRA(
                [ta_con.JointVelocityConstraint(np.column_stack([-vmax, vmax])),
                 ta_con.JointAccelerationConstraint(np.column_stack([-amax, amax]))],
                toppra.SplineInterpolator(ss, qs), parametrizer="ParametrizeConstAccel",
            )  # fmt: skip
            return inst.compute_trajectory()

        o_t, _ = interleaved(topp, lambda: None, 3, 1)
        jt = topp()
        tt = np.linspace(0, jt.duration, 4000)
        over = max((np.abs(jt(tt, 1)) / vmax).max(), (np.abs(jt(tt, 2)) / amax).max())
        row("  TOPP-RA on the same path (time-optimal, jerk unbounded)", fmt_t(o_t),
            f"its path {jt.duration:.3f} s", f"ours {traj.duration / jt.duration:.2f}x as long",
            "(reported)", None)  # fmt: skip
        row("  TOPP-RA's worst limit ratio between its grid points", f"{over:.5f}", "", "",
            "(reported)", None)  # fmt: skip
    except ImportError:
        row("  TOPP-RA comparison", "not run: pip install toppra", "", "", "(reported)", None)
    # VAL programs (puma_head.val): planned, checked and sent on a simulated rig
    from puma_head import motion as pm
    from puma_head import val as pg

    start = ph.JntAng(10, -40, 170, 0, 50, 0)  # LEFTY ABOVE, the TOOL pointing down
    part, box = ph.Loc(500, 200, 100, 0, 90, 0), ph.Loc(300, 400, 100, 0, 90, 0)
    block = ["APPRO PART, 50", "MOVES PART", "CLOSEI", "DEPARTS 100", "APPRO BOX, 80",
             "MOVE BOX", "OPENI", "DEPART 80", "SHIFT PART BY 0, 1, 0", "X = X + 1"]  # fmt: skip
    text = "X = 0\n" + "\n".join(block * 100)  # 1001 lines, 600 motions (200 straight)

    def val_rig() -> object:
        r = ph.Rig("puma560")
        r.move(start)
        r.history.clear()
        return r

    def planned() -> object:
        return pg.load(text).run(val_rig(), {"PART": part, "BOX": box})

    run_1000 = planned()
    assert run_1000.error is None, run_1000.error
    n_lines, n_moves = len(text.splitlines()), run_1000.motions
    # planned, checked (limits, reach, self-collision at every sample) and sent: per motion,
    # with the compiled kernels and with numpy alone, quiet and with the other core busy
    for install, on in (("[fast]", True), ("core", False)):
        numba_off(on)
        for load in ("quiet", "busy core"):
            with Busy() if load == "busy core" else _Quiet():
                t_1000 = median_time(planned, 3)
            per = t_1000 / n_moves
            row(f"{install} VAL: a generated {n_lines}-line program ({n_moves} MOVE, MOVES, "
                f"APPRO, DEPART), {load}", f"{per * 1e3:.2f} ms", "",
                f"{n_moves / t_1000:.0f} motions/s, {run_1000.duration / t_1000:.0f}x real time",
                "<= 1 ms a motion", per <= 1e-3)  # fmt: skip
    numba_off(True)
    # memory: the same program three times as long holds what the short one held
    peaks = []
    for reps in (100, 300):
        long_text = "X = 0\n" + "\n".join(block * reps)
        prog_l = pg.load(long_text)
        tracemalloc.start()
        run_l = prog_l.run(val_rig(), {"PART": part, "BOX": box})
        held, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        peaks.append((run_l.motions, held / 1e6, peak / 1e6))
    (n1, _h1, p1), (n3, _h3, p3) = peaks
    row(f"VAL: peak memory of a run, {n1} motions against {n3}", f"{p3:.0f} MB", f"{p1:.0f} MB",
        f"{p3 / p1:.2f}x", "flat (<= 1.2x)", p3 / p1 <= 1.2)  # fmt: skip
    pick = pg.load("\n".join(block[:8]))
    t_pick = median_time(lambda: pick.run(val_rig(), {"PART": part, "BOX": box}), 7)
    d_pick = pick.run(val_rig(), {"PART": part, "BOX": box}).duration
    row("VAL: the pick-and-place program, motion time over run time", fmt_t(t_pick), "",
        f"{d_pick / t_pick:.0f}x real time", ">= 100x", d_pick / t_pick >= 100)  # fmt: skip
    rig_v = val_rig()
    path = pm.move(rig_v.robot, rig_v.q, ph.JntAng(40, -60, 150, 20, 40, 30))
    every = median_time(lambda: [rig_v.robot.in_collision(qk) for qk in path.q], 3)
    ca = median_time(lambda: rig_v.robot.first_collision(path.q), 7)
    row(f"self-collision along a {path.duration:.2f} s MOVE ({len(path)} samples): "
        "first_collision vs in_collision at each", fmt_t(ca), fmt_t(every), f"{every / ca:.1f}x",
        "faster", every > ca)  # fmt: skip
    mixed_rows(row, data, val_rig)


def mixed_rows(row: Row, data: Data, val_rig: object) -> None:
    """The mixed 1000-line program, per motion against Robot.placement, and its memory."""
    import puma_head as ph
    from puma_head import val as pg

    locs = {k: ph.Loc(*v) for k, v in MIXED_LOCS.items()}
    prog = pg.load(mixed_program())
    first = prog.run(val_rig(), dict(locs))
    assert first.error is None, first.error
    n = first.motions
    q = data.q
    for install, on in (("[fast]", True), ("core", False)):
        numba_off(on)
        t_run = median_time(lambda: prog.run(val_rig(), dict(locs)), 5)
        t_place, _ = interleaved(lambda: data.robot.placement("tool", q), lambda: None, 20000, 1)
        per = t_run / n
        row(f"{install} VAL: a mixed 1000-line program ({n} motions: MOVE, MOVES, APPRO(S), "
            "DEPART(S), DRIVE; SPEED, FLIP, RIGHTY), per motion vs Robot.placement",
            f"{per * 1e3:.2f} ms", fmt_t(t_place), f"{per / t_place:.0f} placements",
            "<= 250 placements", per / t_place <= 250)  # fmt: skip
    numba_off(True)
    # memory: three times the program, the same peak and nothing held per step
    out = []
    for lines in (1000, 3000):
        prog_l = pg.load(mixed_program(lines))
        tracemalloc.start()
        run_l = prog_l.run(val_rig(), dict(locs))
        held, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        assert run_l.error is None, run_l.error
        out.append((lines, held, peak))
    (s1, h1, p1), (s3, h3, p3) = out
    row(f"VAL: the mixed program's peak memory, {s1} lines against {s3}", f"{p3 / 1e6:.0f} MB",
        f"{p1 / 1e6:.0f} MB", f"{p3 / p1:.2f}x", "flat (<= 1.2x)", p3 / p1 <= 1.2)  # fmt: skip
    per_k = (h3 - h1) / (s3 - s1) * 1000
    row("VAL: the mixed program's memory held after the run, per 1000 more lines",
        f"{per_k / 1e6:.2f} MB", "", "", "(reported)", None)  # fmt: skip
