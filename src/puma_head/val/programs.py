"""VAL programs as parsed (:class:`Program`), from text or a ``.PG`` file (:func:`load`).

A file may hold several programs, each under ``.PROGRAM NAME``; :meth:`Program.run` runs one of
them (the first by default) on a :class:`~puma_head.rig.Rig`, the others being its
subroutines. No units of its own: VAL's mm, deg, percent and s.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..exceptions import BadInput, ValSyntaxError
from ..rig import Rig
from .files import text_of
from .grammar import MESSAGES
from .machine import Machine
from .parser import Routine, Statement, compile_routine, parse_line, strip_comment
from .run import Run, Store

__all__ = [
    "Program",
    "load",
]


# ----------------------------------------------------------------------------- programs
@dataclass
class Program:
    """VAL programs as parsed: the first is the main one, the others its subroutines.

    No units of its own: the text's are VAL's (mm, deg, percent, s).

    Attributes:
        routines: {name: its statements}, in the order of the text.
    """

    routines: dict[str, Routine]

    @property
    def name(self) -> str:
        """The main program's name (the first in the text)."""
        return next(iter(self.routines))

    @property
    def names(self) -> list[str]:
        """Every program's name, the main one first."""
        return list(self.routines)

    def statements(self, name: str | None = None) -> list[Statement]:
        """The statements of one program (default the main one), as parsed."""
        return list(self.routines[name or self.name].statements)

    def listing(self, names: Iterable[str] | None = None) -> str:
        """The programs as VAL lists them (a ``.PG`` file); no units.

        ``.PROGRAM NAME``, numbered steps, ``.END``: :func:`load` reads it back to the same
        statements.
        """
        out = []
        for n in names or self.routines:
            if n not in self.routines:
                raise BadInput(f"no program {n!r}; there are {', '.join(self.routines)}")
            out.append(f".PROGRAM {n}")
            for k, s in enumerate(self.routines[n].statements, 1):
                label = f"{s.label} " if s.label is not None else ""
                out.append(f"{k:>4}. {label}{s.text}")
            out.append(".END")
        return "\n".join(out) + "\n"

    def save(self, path: str | Path) -> Path:
        """Write :meth:`listing` to ``path`` (a ``.PG`` file); returns the path (no units)."""
        p = Path(path)
        p.write_text(self.listing(), encoding="utf-8")
        return p

    def run(
        self,
        rig: Rig,
        locations: Any = None,
        inputs: Any = None,
        max_steps: int = 100_000,
        *,
        answers: Iterable[str] | None = None,
        cycles: int = 1,
        program: str | None = None,
    ) -> Run:
        """Run one program on ``rig``: every motion checked whole, then sent and recorded.

        The others in the text are its subroutines (GOSUB, REACT).

        Args:
            rig: the :class:`~puma_head.rig.Rig` (its TOOL, BASE, SPEED, limits, collision
                checks and controller are the run's).
            locations: {name: :class:`Loc` [mm, deg] or :class:`JntAng` [deg]} (``#NAME`` for
                precision points), or a ``.LC`` file's path; copied, never changed.
            inputs: the input signals: a callable of the run's time [s] returning the
                channels that are on (or a {channel: bool} mapping), or a schedule of
                ``(t [s], channel, on)`` events. None: every input off.
            max_steps: the most statements executed before ``*STEP LIMIT REACHED*``.
            answers: the lines PROMPT reads, in turn.
            cycles: how many times to run the program (-1: until HALT or max_steps).
            program: which program of the text to run (any case); None: the first.

        Returns:
            The :class:`Run`; an error stops it and is its ``.error``, not raised.

        Raises:
            BadInput: no program of that name in the text (the message lists them), a bad
                ``cycles`` or ``max_steps``, not a rig.
        """
        name = self.name if program is None else self._named(program)
        machine = Machine(self.routines, rig, Store.of(locations), inputs, answers, max_steps)
        machine.start(name, cycles)
        return machine.run()

    def _named(self, program: Any) -> str:
        if not isinstance(program, str) or program.strip().upper() not in self.routines:
            raise BadInput(f"no program {program!r} in the text; it has {', '.join(self.routines)}")
        return program.strip().upper()


def load(text_or_path: Any) -> Program:
    """Parse VAL program text, as VAL lists it, or a ``.PG`` file, into a :class:`Program`.

    Programs may be numbered (``  4. MOVES PART``) or not, under ``.PROGRAM NAME`` headers
    (each ending at ``.END`` or the next header) or without (one program, named after the
    file, or ``MAIN``). A label is an integer before the instruction. Instructions may be
    abbreviated to any unique prefix, as VAL accepts them; ``;`` starts a remark. No units
    of its own: VAL's mm, deg, percent and s.

    Raises:
        ValSyntaxError: a line that does not parse, with ``.line``, ``.column`` and VAL's
            message; an undefined or duplicate label; an IF block without its END.
        BadInput: not text or a path; an empty program.
    """
    name = "MAIN"
    text, path = text_of(text_or_path, "load", ".PG")
    if path is not None:
        name = re.sub(r"[^A-Z0-9.]", "", path.stem.upper()) or "MAIN"
    groups: list[tuple[str, list[Statement]]] = []
    current: list[Statement] | None = None
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = strip_comment(raw).rstrip()
        head = line.strip().upper()
        if not head:
            continue
        if head.startswith(".PROGRAM"):
            m = re.fullmatch(r"\.PROGRAM\s+([A-Z][A-Z0-9._]*)\s*(\(.*\))?", head)
            if not m:
                raise ValSyntaxError(
                    MESSAGES["argument"], line=lineno, column=len(raw) - len(raw.lstrip()) + 10,
                    instruction=head, detail="expected .PROGRAM NAME",
                )  # fmt: skip
            current = []
            groups.append((m.group(1), current))
            continue
        if head == ".END":
            current = None
            continue
        if current is None:
            current = []
            groups.append((name if not groups else f"{name}{len(groups)}", current))
        current.append(parse_line(line, lineno, groups[-1][0], len(current) + 1))
    if not groups:
        raise BadInput("the VAL text has no program (no instruction in it)")
    routines: dict[str, Routine] = {}
    for pname, stmts in groups:
        if pname in routines:
            raise BadInput(f"program {pname} is in the text twice")
        routines[pname] = compile_routine(pname, stmts)
    return Program(routines)
