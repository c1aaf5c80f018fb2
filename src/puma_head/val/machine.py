"""VAL's machine: a program's statements run on a :class:`~puma_head.rig.Rig`.

Every motion is one of :mod:`puma_head.motion`'s trajectories at the effective SPEED, checked
whole and sent by :meth:`~puma_head.rig.Rig.follow`: a motion that fails has moved nothing,
and the run stops on it with VAL's message, the program and the step. Units are VAL's in the
text (mm, deg, percent, s).
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Callable, Iterable, Mapping
from typing import Any, ClassVar

import numpy as np

from .. import ik, motion
from .._checks import invert
from .._window import Window
from ..exceptions import (
    BadInput,
    PumaHeadError,
    ValError,
)
from ..records import NULLTOOL, JntAng, loc_from_matrix, matrix_from_loc
from ..rig import KEEP_MOTIONS, Rig
from .grammar import (
    INT_RANGE,
    MAX_DEPTH,
    MESSAGES,
    NEST,
    READY,
    SPEED_CAP,
    SPEED_RANGE,
    WAIT_LIMIT_S,
    speed_percent,
)
from .parser import Expr, Routine, Statement
from .run import KEEP_STEPS, Run, Step, Store, message_of
from .signals import Inputs, Reaction, sample_times

__all__ = ["HANDLERS", "KEEP_MOTIONS", "Machine"]


class _Stop(Exception):
    """The executor stops: paused, halted, waiting for input."""

    def __init__(self, why: str) -> None:
        super().__init__(why)
        self.why = why


# ----------------------------------------------------------------------------- the executor
_CONFIG_PAIRS = {"LEFTY": "RIGHTY", "RIGHTY": "LEFTY", "ABOVE": "BELOW", "BELOW": "ABOVE",
                 "FLIP": "NOFLIP", "NOFLIP": "FLIP"}  # fmt: skip


class Machine:
    """Runs routines' statements on a rig: the call stack, the clock [s], signals, the hand.

    :meth:`~puma_head.val.Program.run` and the monitor make one per run; VAL's
    units throughout (mm, deg, percent, s).
    """

    def __init__(
        self,
        routines: Mapping[str, Routine],
        rig: Rig,
        store: Store,
        inputs: Any,
        answers: Iterable[str] | None,
        max_steps: int,
    ) -> None:
        if not isinstance(rig, Rig):
            raise BadInput(f"a VAL program runs on a Rig, got {type(rig).__name__}")
        if isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1:
            raise BadInput(f"max_steps is a positive integer, got {max_steps!r}")
        self.rig, self.store = rig, store
        self.routines = dict(routines)
        self.inputs = Inputs(inputs)
        self.answers: list[str] = [str(a) for a in answers] if answers is not None else []
        self.max_steps = max_steps
        self.t = 0.0
        self.steps: Window[Step] = Window(KEEP_STEPS)
        self.motions: Window[motion.Trajectory] = Window(KEEP_MOTIONS)
        self.motion_steps: Window[int] = Window(KEEP_MOTIONS)  # each kept motion's step number
        self.motion_time = 0.0
        self.output: Window[str] = Window(KEEP_STEPS)
        self.outputs: dict[int, bool] = {}
        self.signal_log: Window[tuple[float, int, bool]] = Window(KEEP_STEPS)
        self.hand_log: Window[tuple[float, Any]] = Window(KEEP_STEPS)
        self.reactions: dict[int, Reaction] = {}
        self.config_words: dict[str, str] = {}  # "arm"/"elbow"/"wrist" -> word, pending
        self.speed_once: float | None = None
        self.speed_always = 100.0
        self.monitor_speed = rig.speed  # [percent] the monitor's SPEED (the Monitor sets it)
        self.hand_next: tuple[str, float | None] | None = None
        self.stack: list[list[Any]] = []  # [routine, pc]
        self.cycles = 1
        self.main = ""
        self.result: Run = Run(self)
        self.executed = 0
        self.pending_input: tuple[str, tuple[str, ...]] | None = None
        self.messages = True  # the MESSAGES switch: TYPE prints
        self.aborting = False  # set by Run.abort (Ctrl-C): stop before the next step
        self.single = False  # NEXT: stop after one step
        self.last: tuple[list[Any], int] | None = None  # the frame and pc of the last step

    # -- entry points
    def start(self, name: str, cycles: int = 1) -> None:
        """Begin program ``name``, to run ``cycles`` times (-1: until HALT); no units."""
        if name not in self.routines:
            raise BadInput(f"no program {name!r}; there are {', '.join(self.routines) or 'none'}")
        if isinstance(cycles, bool) or not isinstance(cycles, int) or cycles == 0 or cycles < -1:
            raise BadInput(f"cycles is a positive count or -1 (forever), got {cycles!r}")
        self.main, self.cycles = name, cycles
        self.stack = [[self.routines[name], 0]]
        self.result.state = "running"

    def run(self) -> Run:
        """Execute until the end, an error, PAUSE or a PROMPT with no answer."""
        r = self.result
        r.state = "running"
        try:
            while self.stack:
                frame = self.stack[-1]
                routine, pc = frame
                if pc >= len(routine.statements):
                    self._leave()
                    continue
                if self.aborting:
                    self.aborting = self.single = False
                    raise _Stop("aborted")
                if self.executed >= self.max_steps:
                    s = routine.statements[pc]
                    raise ValError(
                        MESSAGES["steps"], line=s.line, step=pc + 1, program=routine.name,
                        instruction=s.text,
                        detail=f"{self.max_steps} statements executed (max_steps)",
                    )  # fmt: skip
                s = routine.statements[pc]
                frame[1] = pc + 1
                self.executed += 1
                self.last = (frame, pc)
                try:
                    did, traj, t0 = self._execute(s, routine, frame)
                except _Stop:
                    raise
                except ValError as exc:
                    frame[1] = pc
                    raise ValError(exc.message, line=s.line, step=pc + 1, program=routine.name,
                                   instruction=s.text, detail=exc.detail) from exc  # fmt: skip
                except PumaHeadError as exc:
                    frame[1] = pc
                    msg, detail = message_of(exc)
                    raise ValError(msg, line=s.line, step=pc + 1, program=routine.name,
                                   instruction=s.text, detail=detail) from exc  # fmt: skip
                self.steps.append(Step(routine.name, s.line, s.text, did, t0, traj, pc + 1))
                if traj is not None:
                    self._keep(traj)
                self._react()
                if self.single:
                    self.single = False
                    raise _Stop("aborted")
        except _Stop as stop:
            r.state = stop.why
            return r
        except ValError as exc:  # the stack stays, at the step: PROCEED or RETRY go on
            r.error, r.state = exc, "error"
            self.single = False
            return r
        r.state = "done"
        return r

    def _leave(self) -> None:
        """The end of a routine: back to the caller, or the next cycle of the main program."""
        self.stack.pop()
        if self.stack:
            return
        if self.cycles == -1 or self.cycles > 1:
            self.cycles = self.cycles if self.cycles == -1 else self.cycles - 1
            self.stack = [[self.routines[self.main], 0]]

    # -- values
    def value(self, e: Expr | None, default: Any = None) -> Any:
        """The value of expression ``e``: a number, or a (4, 4) transform [mm] or joints [deg]."""
        if e is None:
            if default is None:
                raise ValError(MESSAGES["missing"], detail="an argument is blank")
            return default
        kind = e[0]
        if kind == "num":
            return e[1]
        if kind == "var":
            if e[1] in self.store.locations:
                return matrix_from_loc(self.store.locations[e[1]])
            if e[1] in self.store.values:
                return self.store.values[e[1]]
            raise ValError(MESSAGES["undefined"], detail=f"{e[1]} has no value")
        if kind == "ppvar":
            if e[1] in self.store.locations:
                return self.store.locations[e[1]]
            raise ValError(MESSAGES["undefined"], detail=f"{e[1]} has no value")
        if kind == "here":
            return self.rig.placement("tool")
        if kind == "neg":
            return -self._number(e[1])
        if kind == "not":
            return -1.0 if self._number(e[1]) == 0 else 0.0
        if kind == "bin":
            return self._binary(e[1], e[2], e[3])
        if kind == "compound":
            T = np.eye(4)
            for part in e[1]:
                T = T @ self._transform(part)
            return T
        if kind == "shift":
            T = self._transform(e[1]).copy()
            T[:3, 3] += [self._number(d) if d is not None else 0.0 for d in e[2:5]]
            return T
        if kind == "call":
            return self._call(e[1], e[2])
        raise AssertionError(e)  # pragma: no cover - the parser makes no other kind

    def _number(self, e: Expr | None, default: float | None = None) -> float:
        v = self.value(e, default)
        if not isinstance(v, float):
            raise ValError(MESSAGES["value"], detail="a location where a number belongs")
        if not math.isfinite(v):
            raise ValError(MESSAGES["value"], detail=f"{v} is not a finite number")
        return v

    def _transform(self, e: Expr | None) -> np.ndarray:
        """(4, 4) [mm]: a location's transformation; a precision point's TOOL location."""
        return self._as_transform(self.value(e))

    def _as_transform(self, v: Any) -> np.ndarray:
        if isinstance(v, JntAng):
            self.rig.robot.check_limits(v.radians, self.rig.head)
            return self.rig.robot.placement("tool", v.radians, self.rig.head)
        if isinstance(v, float):
            raise ValError(MESSAGES["value"], detail="a number where a location belongs")
        return np.asarray(v)

    def _binary(self, op: str, a: Expr, b: Expr) -> float:
        x, y = self._number(a), self._number(b)
        if op == "/" and y == 0.0:
            raise ValError(MESSAGES["value"], detail="division by zero")
        out = {
            "+": lambda: x + y, "-": lambda: x - y, "*": lambda: x * y, "/": lambda: x / y,
            "EQ": lambda: -float(x == y), "NE": lambda: -float(x != y),
            "LT": lambda: -float(x < y), "GT": lambda: -float(x > y),
            "LE": lambda: -float(x <= y), "GE": lambda: -float(x >= y),
            "AND": lambda: -float(x != 0 and y != 0), "OR": lambda: -float(x != 0 or y != 0),
        }[op]()  # fmt: skip
        return float(out) + 0.0

    def _call(self, f: str, args: list[Expr | None]) -> Any:
        if f == "TRANS":
            return matrix_from_loc([self._number(a, 0.0) for a in args])
        if f == "#PPOINT":
            return JntAng(*(self._number(a, 0.0) for a in args))
        if f == "INVERSE":
            return invert(self._transform(args[0]))
        if f == "FRAME":
            return _frame_of(*(self._transform(a) for a in args))
        if f in ("DX", "DY", "DZ"):
            return float(self._transform(args[0])[{"DX": 0, "DY": 1, "DZ": 2}[f], 3])
        if f == "DISTANCE":
            a, b = (self._transform(x) for x in args)
            return float(np.linalg.norm(a[:3, 3] - b[:3, 3]))
        x = [self._number(a) for a in args]
        try:
            out = {
                "SIN": lambda: math.sin(math.radians(x[0])),
                "COS": lambda: math.cos(math.radians(x[0])),
                "TAN": lambda: math.tan(math.radians(x[0])),
                "ASIN": lambda: math.degrees(math.asin(x[0])),
                "ACOS": lambda: math.degrees(math.acos(x[0])),
                "ATAN2": lambda: math.degrees(math.atan2(x[0], x[1])),
                "SQRT": lambda: math.sqrt(x[0]), "ABS": lambda: abs(x[0]),
                "INT": lambda: float(math.trunc(x[0])),
                "MAX": lambda: max(x), "MIN": lambda: min(x),
            }[f]()  # fmt: skip
        except ValueError:
            raise ValError(MESSAGES["value"], detail=f"{f} of {x} is undefined") from None
        return float(out)

    def assign(self, name: str, v: Any) -> None:
        """Set location, precision point or real ``name`` to ``v`` (VAL's units)."""
        locs, vals = self.store.locations, self.store.values
        if name.startswith("#"):
            if not isinstance(v, JntAng):
                raise ValError(MESSAGES["value"], detail=f"{name} is a precision point: give "
                               "#PPOINT(...) or another #name")  # fmt: skip
            self.rig.robot.check_limits(v.radians, self.rig.head)
            locs[name] = v
            return
        if isinstance(v, float):
            locs.pop(name, None)
            vals[name] = v
            return
        loc = loc_from_matrix(self._as_transform(v))
        vals.pop(name, None)
        locs[name] = loc

    # -- signals
    def _signal(self, chan: int) -> bool:
        s = self.inputs.state(chan, self.t)
        return self.outputs.get(chan, False) if s is None else s

    def _latch(self, chan: int, r: Reaction) -> None:
        """Watch the signal from ``r.since`` to now, and latch a change the reaction answers.

        The level it answers is on for a positive channel, off for a negative one; the change
        is latched wherever it came (inside a motion, a DELAY, between instructions), and
        several are one latch.
        """
        level = chan > 0
        last = r.last
        for t in self.inputs.times(abs(chan), r.since, self.t):
            s = self.inputs.state(abs(chan), t)
            now = self.outputs.get(abs(chan), False) if s is None else s
            if now != last:
                last = now
                r.latched = r.latched or now == level
        now = self._signal(abs(chan))
        if now != last:  # an output the program set (SIGNAL): its level now
            r.latched = r.latched or now == level
        r.last, r.since = now, self.t

    def _react(self) -> None:
        """After each instruction: answer the latched changes (VAL's reading, docs/val.md).

        One call per reaction for the changes latched during the instruction; a reaction
        whose program is still running keeps its latch until that program returns.
        """
        for chan, r in list(self.reactions.items()):
            self._latch(chan, r)
            if r.frame is not None and any(f is r.frame for f in self.stack):
                continue  # its own program runs: answered after it returns
            r.frame = None
            if r.latched:
                r.latched = False
                self._trigger(chan, r)
                return

    def _trigger(self, chan: int, r: Reaction) -> None:
        if not r.always:
            del self.reactions[chan]
        what = f"{'REACTI' if r.immediate else 'REACT'} {chan}, {r.program}"
        self.steps.append(Step(r.program, r.line, what, f"signal {chan}: call {r.program}", self.t))
        self._gosub(r.program)
        r.frame = self.stack[-1]

    def _gosub(self, name: str) -> None:
        if name not in self.routines:
            raise ValError(MESSAGES["program"], detail=f"no program {name} is loaded")
        if len(self.stack) >= MAX_DEPTH:
            raise ValError(MESSAGES["nesting"], detail=f"more than {MAX_DEPTH} levels")
        self.stack.append([self.routines[name], 0])

    def _first_trigger(self, traj: motion.Trajectory) -> tuple[float, int, Reaction] | None:
        """The first REACTI that a motion starting now would meet, and when [s] after start."""
        best = None
        for chan, r in self.reactions.items():
            if not r.immediate:
                continue
            last = r.last
            for t in self.inputs.times(abs(chan), self.t, self.t + traj.duration):
                s = self.inputs.state(abs(chan), t)
                now = self.outputs.get(abs(chan), False) if s is None else s
                if now != last:
                    last = now
                    if now == (chan > 0):
                        if best is None or t - self.t < best[0]:
                            best = (t - self.t, chan, r)
                        break
        return best

    # -- motion
    def _speed(self, factor: float = 100.0) -> float:
        """[percent] The next motion's speed, to VAL's 0.01, capped at SPEED_CAP.

        Monitor x program / 100 (x DRIVE's / 100).
        """
        once = self.speed_once if self.speed_once is not None else self.speed_always
        self.speed_once = None
        v = self.monitor_speed * once / 100.0 * factor / 100.0
        return max(SPEED_RANGE[0], min(SPEED_CAP, round(v, 2)))

    def _config(self) -> str:
        """The words a joint motion to a location must keep.

        The arm's and the elbow's as they are now, replaced by any LEFTY ... BELOW given
        since; the wrist's only if FLIP or NOFLIP was given (else the nearest wrist solution).
        """
        arm, elbow, _ = ik.config_of(self.rig.q, self.rig.robot).split()
        words = {"arm": arm, "elbow": elbow, **self.config_words}
        self.config_words = {}
        return " ".join(words[k] for k in ("arm", "elbow", "wrist") if k in words)

    def _follow(self, traj: motion.Trajectory, opening: float | None = None) -> tuple[str, Any]:
        hit = self._first_trigger(traj) if traj.duration > 0 else None
        if hit is not None:
            traj = _cut(traj, hit[0])
        if opening is not None:  # MOVET, MOVEST: a servo hand's opening
            self._hand("open" if opening > 0 else "closed", opening)
        elif self.hand_next is not None:
            self._hand(*self.hand_next)
        self.hand_next = None
        self.rig.follow(traj)
        self.t += traj.duration
        did = f"{traj.kind} motion, {traj.duration:.3f} s"
        if hit is not None:
            _, chan, r = hit
            r.last = chan > 0
            self._trigger(chan, r)
            did += f", cut by REACTI {chan}"
        return did, traj

    def _keep(self, traj: motion.Trajectory) -> None:
        """Count the last step's motion; keep it, and drop the oldest one's samples if full."""
        self.motion_time += traj.duration
        if len(self.motions) == self.motions.maxlen:  # the oldest leaves, and its step's path
            k = self.motion_steps[0] - self.steps.dropped
            if k >= 0:
                self.steps[k] = dataclasses.replace(self.steps[k], trajectory=None)
        self.motions.append(traj)
        self.motion_steps.append(self.steps.total - 1)

    def _hand(self, state: str, mm: float | None) -> None:
        hand = self.rig.set_hand(state, mm)
        self.hand_log.append((self.t, hand))

    def _motion(self, s: Statement) -> tuple[str, Any]:
        rig, robot, a = self.rig, self.rig.robot, s.args
        q = rig.q
        n = s.name
        if n in ("MOVE", "MOVET", "READY", "NEST"):
            target = {"READY": READY, "NEST": NEST}.get(n) or self.value(a[0])
            if isinstance(target, float):
                raise ValError(MESSAGES["value"], detail="MOVE takes a location")
            if isinstance(target, JntAng):
                traj = motion.move(robot, q, target, speed=self._speed())
            else:
                traj = motion.move(robot, q, target, config=self._config(), speed=self._speed())
            opening = self._number(a[1]) if n == "MOVET" else None
            return self._follow(traj, opening)
        if n in ("MOVES", "MOVEST"):
            T = self._transform(a[0])
            traj = motion.moves(robot, q, T, speed=self._speed())
            return self._follow(traj, self._number(a[1]) if n == "MOVEST" else None)
        if n in ("APPRO", "APPROS"):
            T, d = self._transform(a[0]), self._number(a[1])
            straight = n == "APPROS"
            cfg = None if straight else self._config()
            traj = motion.appro(robot, q, T, d, straight=straight, config=cfg, speed=self._speed())
            return self._follow(traj)
        if n in ("DEPART", "DEPARTS"):
            d = self._number(a[0])
            traj = motion.depart(robot, q, d, straight=n == "DEPARTS", speed=self._speed())
            return self._follow(traj)
        if n == "DRAW":
            T = rig.placement("tool")
            T[:3, 3] += [self._number(x, 0.0) for x in a]
            return self._follow(motion.moves(robot, q, T, speed=self._speed()))
        if n == "DRIVE":
            j = self._number(a[0])
            if j != int(j) or not 1 <= j <= 6:
                raise ValError(MESSAGES["value"], detail=f"DRIVE's joint is 1 to 6, got {j:g}")
            factor = self._number(a[2], 100.0)
            if factor <= 0:
                raise ValError(MESSAGES["value"], detail=f"DRIVE's speed is > 0, got {factor:g}")
            traj = motion.drive(robot, q, int(j), self._number(a[1]), speed=self._speed(factor))
            return self._follow(traj)
        if n == "ALIGN":
            T = rig.placement("tool")
            return self._follow(motion.move(robot, q, _aligned(T), config=self._config(),
                                            speed=self._speed()))  # fmt: skip
        raise AssertionError(n)  # pragma: no cover

    # -- one statement: a handler for each kind or family (HANDLERS, beside the grammar's)
    def _execute(self, s: Statement, routine: Routine, frame: list[Any]) -> tuple[str, Any, float]:
        t0 = self.t
        if s.name in _MOTIONS:
            did, traj = self._motion(s)
            return did, traj, t0
        handler = self.HANDLERS.get(s.name)
        return (handler(self, s, routine, frame) if handler else ""), None, t0

    def _x_hand(self, s: Statement, routine: Routine, frame: list[Any]) -> str:
        """OPEN, CLOSE (at the next motion); OPENI, CLOSEI, RELAX (now); GRASP [mm]."""
        n, a = s.name, s.args
        if n in ("OPEN", "CLOSE"):
            mm = None if a[0] is None else self._number(a[0])
            self.hand_next = ("open" if n == "OPEN" else "closed", mm)
            return f"hand {self.hand_next[0]} at the next motion"
        if n in ("OPENI", "CLOSEI", "RELAX"):
            mm = None if not a or a[0] is None else self._number(a[0])
            self._hand({"OPENI": "open", "CLOSEI": "closed", "RELAX": "relaxed"}[n], mm)
            return f"hand {self.rig.hand.state}"
        least = self._number(a[0])  # GRASP
        self._hand("closed", 0.0)  # nothing is held: the fingers close fully
        if a[1] is not None and 0.0 < least:
            frame[1] = routine.labels[a[1]]
            return f"closed to 0 mm < {least:g} mm: to {a[1]}"
        return "closed"

    def _x_config(self, s: Statement, routine: Routine, frame: list[Any]) -> str:
        """LEFTY, RIGHTY, ABOVE, BELOW, FLIP, NOFLIP: at the next joint motion."""
        kind = {"LEFTY": "arm", "RIGHTY": "arm", "ABOVE": "elbow", "BELOW": "elbow"}.get(
            s.name, "wrist"
        )
        self.config_words[kind] = s.name
        return f"{s.name} at the next joint motion"

    def _x_variable(self, s: Statement, routine: Routine, frame: list[Any]) -> str:
        """SET, SETI (VAL's integers), TYPEI."""
        n, a = s.name, s.args
        if n == "SET":
            self.assign(a[0], self.value(a[1]))
            return f"{a[0]} set"
        if n == "TYPEI":
            v = self._number(("var", a[0]))
            self.output.append(f"{a[0]} = {math.trunc(v)}")
            return "typed"
        iv = math.trunc(self._number(a[1]))  # SETI
        if not INT_RANGE[0] <= iv <= INT_RANGE[1]:
            raise ValError(MESSAGES["value"], detail=f"{iv} is outside VAL's integers {INT_RANGE}")
        if a[0].startswith("#"):
            raise ValError(MESSAGES["value"], detail="an integer's name has no #")
        self.store.locations.pop(a[0], None)
        self.store.values[a[0]] = float(iv)
        return f"{a[0]} = {iv}"

    def _x_location(self, s: Statement, routine: Routine, frame: list[Any]) -> str:
        """HERE, SHIFT [mm], INVERSE, FRAME."""
        n, a, store = s.name, s.args, self.store
        if n == "HERE":
            self.here(a[0])
            return f"{a[0]} = here"
        if n == "SHIFT":
            T = self._transform(("var", a[0])).copy()
            T[:3, 3] += [self._number(x, 0.0) for x in a[1:4]]
            store.locations[a[0]] = loc_from_matrix(T)
            return f"{a[0]} shifted"
        if n == "INVERSE":
            if a[0].startswith("#"):
                raise ValError(MESSAGES["value"], detail="a precision point has no inverse")
            store.locations[a[0]] = loc_from_matrix(invert(self._transform(a[1])))
        else:  # FRAME
            store.locations[a[0]] = loc_from_matrix(_frame_of(*(self._transform(x) for x in a[1:])))
        store.values.pop(a[0], None)
        return f"{a[0]} set"

    def _x_frames(self, s: Statement, routine: Routine, frame: list[Any]) -> str:
        """TOOL [loc]; BASE [dx], [dy], [dz] [mm], [rz] [deg]."""
        a = s.args
        if s.name == "TOOL":
            tool = NULLTOOL if a[0] is None else loc_from_matrix(self._transform(a[0]))
            self.rig.set_tool(tool)
            return f"TOOL = {tool}"
        self.rig.set_base(*(self._number(x, 0.0) for x in a))
        return "BASE set"

    def _x_flow(self, s: Statement, routine: Routine, frame: list[Any]) -> str:
        """GOTO, IF (a jump, or a block), ELSE, GOSUB, RETURN, STOP, HALT, PAUSE."""
        n, a = s.name, s.args
        if n == "GOTO":
            frame[1] = routine.labels[a[0]]
            return f"to {a[0]}"
        if n == "IF":
            true = self._number(a[0]) != 0.0
            if a[1] is not None:
                if true:
                    frame[1] = routine.labels[a[1]]
            elif not true:
                frame[1] = routine.blocks[frame[1] - 1]
            return "true" if true else "false"
        if n == "ELSE":
            frame[1] = routine.blocks[frame[1] - 1]
            return ""
        if n == "GOSUB":
            self._gosub(a[0])
            return f"call {a[0]}"
        if n == "RETURN":
            self.stack.pop()
            if not self.stack:
                self.stack.append([routine, len(routine.statements)])  # the main's end
            return "return"
        if n == "PAUSE":
            text = _free_text(s)
            if text:
                self.output.append(text)
            self.steps.append(Step(routine.name, s.line, s.text, "paused", self.t))
            raise _Stop("paused")
        if n == "HALT":  # and STOP: the cycle ends; HALT ends the run too
            self.cycles = 1
        self.stack = [[self.routines[self.main], len(self.routines[self.main].statements)]]
        return n.lower()

    def _x_delay(self, s: Statement, routine: Routine, frame: list[Any]) -> str:
        """DELAY seconds [s]: the run's clock moves on."""
        d = self._number(s.args[0])
        if d < 0:
            raise ValError(MESSAGES["value"], detail=f"DELAY takes seconds >= 0, got {d:g}")
        self.t += d
        return f"waited {d:g} s"

    def _x_signal(self, s: Statement, routine: Routine, frame: list[Any]) -> str:
        """SIGNAL, IFSIG, WAIT, REACT, REACTI, IGNORE."""
        n, a = s.name, s.args
        if n == "SIGNAL":
            for c in a:
                self.outputs[abs(c)] = c > 0
                self.signal_log.append((self.t, abs(c), c > 0))
            return "signals set"
        if n == "IFSIG":
            if all(self._signal(abs(c)) == (c > 0) for c in a[0]):
                frame[1] = routine.labels[a[1]]
                return f"to {a[1]}"
            return ""
        if n == "WAIT":
            return self._wait(a[0])
        if n == "IGNORE":
            for key in (a[0], -a[0]):
                self.reactions.pop(key, None)
            return f"ignoring {abs(a[0])}"
        if a[1] not in self.routines:  # REACT, REACTI
            raise ValError(MESSAGES["program"], detail=f"no program {a[1]} is loaded")
        always = n == "REACT" and bool(a[2])
        self.reactions[a[0]] = Reaction(
            a[0], a[1], n == "REACTI", self._signal(abs(a[0])), s.line, always, self.t
        )
        return f"watching {a[0]}" + (" always" if always else "")

    def _x_speed(self, s: Statement, routine: Routine, frame: list[Any]) -> str:
        """SPEED percent [ALWAYS]: the next motion's, or every one's."""
        a = s.args
        v = speed_percent(self._number(a[0]))
        if a[1]:
            self.speed_always, self.speed_once = v, None
        else:
            self.speed_once = v
        return f"speed {v:g}" + (" always" if a[1] else "")

    def _x_text(self, s: Statement, routine: Routine, frame: list[Any]) -> str:
        """TYPE (unless DISABL MESSAGES), PROMPT."""
        if s.name == "PROMPT":
            return self._prompt(s, routine, frame)
        typed = self._typed(s)
        if self.messages:  # DISABL MESSAGES: TYPE prints nothing
            self.output.append(typed)
        return "typed"

    #: Each statement kind's handler (its family's method), beside the grammar's table: a statement
    #: named here runs so; a motion (``_MOTIONS``) is planned and sent; what neither names (a
    #: remark) does nothing when it runs.
    HANDLERS: ClassVar[dict[str, Callable[..., str]]] = {
        **dict.fromkeys(("OPEN", "CLOSE", "OPENI", "CLOSEI", "RELAX", "GRASP"), _x_hand),
        **dict.fromkeys(_CONFIG_PAIRS, _x_config),
        **dict.fromkeys(("SET", "SETI", "TYPEI"), _x_variable),
        **dict.fromkeys(("HERE", "SHIFT", "INVERSE", "FRAME"), _x_location),
        **dict.fromkeys(("TOOL", "BASE"), _x_frames),
        **dict.fromkeys(
            ("GOTO", "IF", "ELSE", "GOSUB", "RETURN", "STOP", "HALT", "PAUSE"), _x_flow
        ),
        "DELAY": _x_delay,
        **dict.fromkeys(("SIGNAL", "IFSIG", "WAIT", "REACT", "REACTI", "IGNORE"), _x_signal),
        "SPEED": _x_speed,
        **dict.fromkeys(("TYPE", "PROMPT"), _x_text),
    }

    def here(self, name: str) -> None:
        """HERE: ``name`` (``#name``: the joints [deg]) = where the arm is now."""
        if name.startswith("#"):
            self.store.locations[name] = self.rig.jntang
        else:
            self.store.values.pop(name, None)
            self.store.locations[name] = self.rig.loc

    def _typed(self, s: Statement) -> str:
        if s.args[0] == "text":
            return _free_text(s)
        out = []
        for item in s.args[1]:
            out.append(item if isinstance(item, str) else f"{self._number(item):g}")
        return " ".join(out) if len(out) > 1 else "".join(out)

    def _prompt(self, s: Statement, routine: Routine, frame: list[Any]) -> str:
        text, names = s.args
        if not self.answers:
            frame[1] -= 1  # PROCEED with an answer runs PROMPT again
            self.executed -= 1
            self.pending_input = (text, names)
            if text:
                self.output.append(text)
            raise _Stop("input")
        answer = self.answers.pop(0)
        if self.pending_input is None and text:
            self.output.append(text)
        self.pending_input = None
        parts = [p for p in re.split(r"[\s,]+", answer.strip()) if p]
        try:
            vals = [float(p) for p in parts]
        except ValueError:
            vals = []
        if len(vals) != len(names) or not all(math.isfinite(v) for v in vals):
            raise ValError(
                MESSAGES["value"], detail=f"PROMPT wants {len(names)} number(s), got {answer!r}"
            )
        for nm, v in zip(names, vals):
            self.store.locations.pop(nm, None)
            self.store.values[nm] = v
        self.output.append(answer)
        return f"read {', '.join(names)}"

    def _wait(self, chan: int) -> str:
        want, c = chan > 0, abs(chan)
        t_end = self.t + WAIT_LIMIT_S
        if self._signal(c) == want:
            return f"{c} already {'on' if want else 'off'}"
        for t in (
            self.inputs.times(c, self.t, t_end)
            if self.inputs.fn is None
            else sample_times(self.t, t_end)
        ):
            s = self.inputs.state(c, t)
            if (self.outputs.get(c, False) if s is None else s) == want:
                waited = t - self.t
                self.t = t
                return f"waited {waited:.3f} s for {chan}"
        raise ValError(MESSAGES["wait"], detail=f"no input turns {chan} {'on' if want else 'off'} "
                       f"within {WAIT_LIMIT_S:g} s")  # fmt: skip


_MOTIONS = {"MOVE", "MOVES", "MOVET", "MOVEST", "APPRO", "APPROS", "DEPART", "DEPARTS", "DRAW",
            "DRIVE", "READY", "NEST", "ALIGN"}  # fmt: skip


#: Each statement kind's handler (:attr:`Machine.HANDLERS`).
HANDLERS = Machine.HANDLERS


def _free_text(s: Statement) -> str:
    """The text after an instruction's name, as listed (TYPE, PAUSE, COMMENT)."""
    return s.text.split(" ", 1)[1] if " " in s.text else ""


def _cut(traj: motion.Trajectory, after_s: float) -> motion.Trajectory:
    """The path up to ``after_s`` [s]: REACTI stops the arm where the signal came."""
    k = max(1, int(np.searchsorted(traj.t, after_s, side="right")))
    return motion.Trajectory(
        traj.t[:k], traj.q[:k], traj.qd[:k], traj.qdd[:k], traj.kind,
        traj.knots[traj.knots <= traj.t[k - 1]], traj.speed, traj.config, traj.at,
    )  # fmt: skip


def _frame_of(
    o: np.ndarray, x: np.ndarray, y: np.ndarray, p: np.ndarray | None = None
) -> np.ndarray:
    """VAL's FRAME: X from o toward x, Y toward y in the plane of the three, origin p (or o)."""
    po, px, py = o[:3, 3], x[:3, 3], y[:3, 3]
    ex = px - po
    if np.linalg.norm(ex) < 1e-9:
        raise ValError(MESSAGES["value"], detail="FRAME's first two locations coincide")
    ex = ex / np.linalg.norm(ex)
    ey = (py - po) - ((py - po) @ ex) * ex
    if np.linalg.norm(ey) < 1e-9:
        raise ValError(MESSAGES["value"], detail="FRAME's three locations are on one line")
    ey = ey / np.linalg.norm(ey)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2] = ex, ey, np.cross(ex, ey)
    T[:3, 3] = (p if p is not None else o)[:3, 3]
    return T


def _aligned(T: np.ndarray) -> np.ndarray:
    """T turned about its own origin by the least rotation that puts its z on a LAB axis."""
    z = T[:3, 2]
    k = int(np.argmax(np.abs(z)))
    target = np.zeros(3)
    target[k] = math.copysign(1.0, z[k])
    axis = np.cross(z, target)
    s, c = float(np.linalg.norm(axis)), float(z @ target)
    R = np.eye(3)
    if s > 1e-15:
        K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]]) / s
        ang = math.atan2(s, c)
        R = np.eye(3) + math.sin(ang) * K + (1 - math.cos(ang)) * (K @ K)
    out = T.copy()
    out[:3, :3] = R @ T[:3, :3]
    return out
