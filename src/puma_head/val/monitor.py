"""The VAL monitor on a rig: one typed line in, what the terminal prints out.

Nothing moves by a typo: a command given text it does not take is refused, and a command or
DO instruction that moves the arm is taken only when typed in full (``docs/val.md``).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from ..exceptions import BadInput, PumaHeadError, ValError, ValSyntaxError
from ..records import JntAng, Loc
from ..rig import Aborts, Calibrates, Rig, supports
from .editor import Editor
from .files import as_printed, format_where, printed, read_locations, write_locations
from .grammar import (
    FULL_WORDS,
    INSTRUCTIONS,
    MESSAGES,
    MONITOR_COMMANDS,
    MOVES_THE_ARM,
    speed_percent,
)
from .machine import Machine
from .parser import (
    LineError,
    Routine,
    Statement,
    parse_line,
    parse_statement,
    resolve,
    strip_comment,
)
from .pendant import AXES, MODES, Pendant
from .programs import Program, load
from .run import Run, Store, message_of
from .signals import check_inputs

__all__ = [
    "Monitor",
    "monitor_word",
    "parse_command",
]


# ----------------------------------------------------------------------------- the monitor
def monitor_word(text: str) -> tuple[str, str]:
    """(the command's full name, the rest of the line) of a typed monitor line; no units.

    Raises:
        LineError: an unknown or ambiguous command, one that moves the arm given as an
            abbreviation, or text after a command that takes none; DO's instruction is
            checked the same way.
    """
    word, _, rest = text.partition(" ")
    typed = word.upper()
    name = resolve(typed, [n for n in MONITOR_COMMANDS if n not in FULL_WORDS or n == typed], 1)
    rest = rest.strip()
    if name in MOVES_THE_ARM and typed != name:
        raise LineError(
            "unknown", 1, f"{typed} would be {name}, which moves the arm: type it in full"
        )
    if MONITOR_COMMANDS[name].syntax == name and rest:
        raise LineError("argument", len(word) + 2, f"{name} takes nothing after it, got {rest!r}")
    if name == "DO" and rest:
        inner = rest.partition(" ")[0].upper()
        try:
            full = resolve(inner, INSTRUCTIONS, len(word) + 2)
        except LineError:  # not an instruction: the statement's own parse says so
            full = inner
        if full in MOVES_THE_ARM and inner != full:
            raise LineError(
                "unknown", len(word) + 2,
                f"{inner} would be {full}, which moves the arm: type it in full",
            )  # fmt: skip
    return name, rest


def parse_command(line: str) -> tuple[str, Statement | None]:
    """A monitor line's command (its full name) and, for DO, its parsed instruction; no units.

    What a client sends a VAL console can be checked with this against the grammar of
    ``docs/val.md`` (:data:`MONITOR_COMMANDS`, :data:`INSTRUCTIONS`).

    Raises:
        ValSyntaxError: not a monitor command, or DO of an instruction that does not parse.
    """
    text = strip_comment(line).strip()
    word, _, rest = text.partition(" ")
    try:
        name, _ = monitor_word(text)
    except LineError as exc:
        raise ValSyntaxError(MESSAGES[exc.key], line=1, column=exc.col, instruction=text,
                             detail=exc.detail) from None  # fmt: skip
    if name != "DO":
        return name, None
    offset = len(word) + 1 + (len(rest) - len(rest.lstrip()))
    try:
        return name, parse_statement(rest.strip(), 1, offset + 1)
    except LineError as exc:
        raise ValSyntaxError(MESSAGES[exc.key], line=1, column=exc.col, instruction=text,
                             detail=exc.detail) from None  # fmt: skip


class Monitor:
    """The VAL monitor on a rig: one typed line in, what the terminal prints out.

    :meth:`execute` takes the line; there are no units of its own (VAL's mm and degrees).

    Locations, variables and programs persist between commands, as in VAL, until ZERO.
    Commands may be abbreviated (the shortest unique prefix); a line VAL would refuse prints
    VAL's message. POINT, ZERO, EDIT and a PROMPT of a running program take the next line as
    their answer, as the terminal does.

    Args:
        rig: the :class:`~puma_head.rig.Rig` the monitor drives.
        directory: where STORE writes and LOAD reads files (default the current folder).
        max_steps: each EXECUTE's limit on statements.
        inputs: the input signals, as :meth:`Program.run` takes them (a callable of time [s],
            or ``(t [s], channel, on)`` events), on the session's clock: it starts at 0 and
            goes on with every command's motions and delays, so that a REACT of a program
            run by EXECUTE or DO watches them as a program run alone does.

    Attributes:
        locations: {name: :class:`Loc` [mm, deg] or :class:`JntAng` [deg]}.
        values: {name: value} real and integer variables.
        programs: {name: its statements}.
        last_run: the :class:`Run` of the last EXECUTE or DO, or None.
        speed: [percent] the monitor's SPEED, 0.01 to 327.67 (default 100); a motion runs at
            this x the program's SPEED / 100, at most 100 (the arm's rated speeds).
        clock_s: [s] the session's clock (the inputs' time).
    """

    prompt = "."

    def __init__(
        self,
        rig: Rig,
        *,
        directory: str | Path = ".",
        max_steps: int = 100_000,
        inputs: Any = None,
    ) -> None:
        if not isinstance(rig, Rig):
            raise BadInput(f"Monitor drives a Rig, got {type(rig).__name__}")
        self.rig = rig
        self.inputs = inputs
        check_inputs(inputs)  # now, not at the first EXECUTE
        self.clock_s = 0.0
        self.directory = Path(directory)
        self.max_steps = max_steps
        self._mem = Store()
        self.locations = self._mem.locations
        self.values = self._mem.values
        self.programs = self._mem.programs
        self.last_run: Run | None = None
        self.speed = 100.0
        self.switches = {"MESSAGES": True}
        self.ended = False
        self._running: Run | None = None
        self._stored: dict[str, dict[str, object]] = {"programs": {}, "locations": {}}
        self._pending: Callable[[str], str] | None = None
        self._machine: Machine | None = None
        #: the simulated pendant: its jogs and RECORD (``TEACH``)
        self.pendant = Pendant(self)
        self._teaching: tuple[str, list[str]] | None = None  # TEACH's name, and what it recorded

    def execute(self, line: str) -> str:
        """Run one monitor line; return the terminal's text for it ('' when VAL prints nothing).

        Errors are printed, as VAL prints them (``*LOCATION OUT OF RANGE*``), not raised.
        """
        if not isinstance(line, str):
            raise BadInput(f"execute takes a line of text, got {type(line).__name__}")
        if self._pending is not None:
            pending, self._pending = self._pending, None
            return pending(line)
        text = strip_comment(line).strip()
        if not text:
            return ""
        return self._printed(lambda: self._command(text))

    def _printed(self, action: Callable[[], str]) -> str:
        """What the terminal prints for ``action``: its text, or its error as VAL prints it."""
        try:
            return action()
        except ValError as exc:
            return printed(exc)
        except LineError as exc:
            return MESSAGES[exc.key] + (f" ({exc.detail})" if exc.detail else "")
        except PumaHeadError as exc:
            return message_of(exc)[0]
        except OSError as exc:  # STORE or LOAD: a file that cannot be written or read
            return f"{MESSAGES['file error']} ({exc.strerror}: {exc.filename})"

    def do(self, instruction: str, speed: float | None = None) -> str:
        """``DO instruction`` at ``speed`` [percent] (default the monitor's); what VAL prints.

        The pendant's jogs run so: planned, checked and sent as every motion is.
        """
        saved = self.speed
        try:
            if speed is not None:
                self.speed = speed_percent(speed)
            return self._printed(lambda: self._do(instruction))
        finally:
            self.speed = saved

    def taught(self, loc: Loc) -> str:
        """RECORD during ``TEACH name``: ``loc`` [mm, deg] is the next of name1, name2, ...

        Returns the location as LISTL prints it, or why nothing was recorded.
        """
        if self._teaching is None:
            return "NOTHING RECORDED (RECORD records during TEACH name)"
        name, done = self._teaching
        key = f"{name}{len(done) + 1}"
        self.values.pop(key, None)
        self.locations[key] = loc
        done.append(key)
        return self._listl(key)

    def _teach_key(self, line: str) -> str:
        """A line during TEACH: a pendant key (RECORD, a jog, its speed), or an empty one."""
        assert self._teaching is not None
        words = line.strip().upper().split()
        if not words:  # the end of the TEACH
            done = self._teaching[1]
            self._teaching = None
            return f"TAUGHT {', '.join(done)}" if done else "NOTHING TAUGHT"
        self._pending = self._teach_key  # the next line is a key too
        if words in (["R"], ["RECORD"]):
            return self.pendant.record()
        if len(words) == 2 and words[0] == "SPEED":
            return self._printed(lambda: self._pendant_speed(words[1]))
        axes = ("1", "2", "3", "4", "5", "6") if words[0] == "JOINT" else AXES
        if len(words) == 3 and words[0] in MODES and words[1] in axes:
            try:
                amount = float(words[2])
            except ValueError:
                amount = math.nan
            if math.isfinite(amount):
                return self._printed(lambda: self.pendant.jog(words[0], words[1], amount))
        return (
            f"{MESSAGES['argument']} (while teaching: R records; WORLD or TOOL "
            f"{'|'.join(AXES)} mm|deg; JOINT 1..6 deg; SPEED percent; an empty line ends)"
        )

    def _pendant_speed(self, word: str) -> str:
        try:
            value = float(word)
        except ValueError:
            detail = f"SPEED takes a number, got {word}"
            raise ValError(MESSAGES["argument"], detail=detail) from None
        self.pendant.speed = speed_percent(value)
        return ""

    def _teach(self, rest: str) -> str:
        name = rest.strip().upper()
        if not re.fullmatch(r"[A-Z][A-Z0-9._]*", name):
            raise ValError(MESSAGES["argument"], detail="TEACH takes a location name")
        self._teaching = (name, [])
        self._pending = self._teach_key
        return (
            f"TEACH {name}: RECORD (R) stores {name}1, {name}2, ...; jog with WORLD or TOOL "
            f"X|Y|Z mm or RX|RY|RZ deg, JOINT n deg, at SPEED {self.pendant.speed:g}; "
            "an empty line ends"
        )

    def _command(self, text: str) -> str:
        word = text.partition(" ")[0].upper()
        if word in INSTRUCTIONS and word not in MONITOR_COMMANDS:
            raise ValError(MESSAGES["unknown"], detail=f"a program instruction: DO {text}")
        cmd, rest = monitor_word(text)  # refused here, before anything runs
        handler = getattr(self, "_" + cmd.lower())
        return str(handler(rest))

    # -- commands
    def _do(self, rest: str) -> str:
        s = parse_line(rest, 1, None)
        if s.name in ("GOTO", "IF", "IFSIG", "ELSE", "END", "RETURN", "GRASP") and (
            s.name != "GRASP" or s.args[1] is not None
        ):
            raise ValError(MESSAGES["argument"], detail=f"{s.name} has no place in DO")
        routine = Routine("DO", [s], {}, {})
        m = self._new_machine({**self.programs, "DO": routine})
        m.start("DO")
        return self._go(m.result, m.run)

    def _new_machine(self, routines: Mapping[str, Routine]) -> Machine:
        m = Machine(routines, self.rig, self._mem, self.inputs, None, self.max_steps)
        m.t = self.clock_s  # the session's clock goes on
        m.monitor_speed = self.speed
        m.messages = self.switches["MESSAGES"]
        if self._machine is not None:  # SPEED ALWAYS and the hand's next action carry over
            m.speed_always, m.hand_next = self._machine.speed_always, self._machine.hand_next
            m.config_words = self._machine.config_words
        self._machine = m
        return m

    def _go(self, run: Run, action: Callable[[], Run]) -> str:
        """Run (or go on with) a program, abortable meanwhile (:meth:`abort`).

        Returns what it printed: the TYPE lines it added, then how it stopped.
        """
        since = run.output.total
        self._running = run
        try:
            action()
        finally:
            self._running = None
            if self._machine is not None:
                self.clock_s = max(self.clock_s, self._machine.t)
        return self._finish(run, since)

    def abort(self) -> None:
        """VAL's ABORT (Ctrl-C): the running program stops after the step in progress.

        Safe from a signal handler or another thread; with nothing running it does nothing.
        """
        run = self._running
        if run is not None:
            run.abort()

    def _finish(self, run: Run, since: int) -> str:
        """The lines the run printed after its ``since``-th, and how it stopped."""
        self.last_run = run
        new = run.output.total - since
        out = run.output[max(len(run.output) - new, 0) :] if new > 0 else []
        if run.state == "error" and run.error is not None:
            out.append(printed(run.error))
        elif run.state == "paused":
            out.append("PAUSED (PROCEED to go on)")
        elif run.state == "input":
            self._pending = self._answer
        elif run.state == "aborted":
            step = run.steps[-1] if run.steps else None
            at = f" AFTER {step.program} STEP {step.step}" if step is not None else ""
            out.append(f"ABORTED{at} (PROCEED, RETRY or NEXT to go on)")
            if supports(self.rig.controller, Aborts):  # a console: VAL's own ABORT, its prompt
                self.rig.controller.abort()
        return "\n".join(out)

    def _answer(self, line: str) -> str:
        run = self.last_run
        assert run is not None
        since = run.output.total
        run.proceed(line)
        return self._finish(run, since)

    def _execute(self, rest: str) -> str:
        parts = [p.strip().upper() for p in rest.split(",")] if rest else [""]
        if len(parts) > 2:
            raise ValError(
                MESSAGES["argument"], detail=f"EXECUTE takes a program and cycles, got {rest!r}"
            )
        name = parts[0] or (
            self._machine.main if self._machine and self._machine.main in self.programs else ""
        )
        if not name:
            raise ValError(MESSAGES["program"], detail="EXECUTE which program?")
        if name not in self.programs:
            raise ValError(MESSAGES["program"], detail=f"no program {name} is loaded")
        cycles = 1
        if len(parts) > 1 and parts[1]:
            try:
                cycles = int(parts[1])
            except ValueError:
                raise ValError(MESSAGES["argument"], detail=f"cycles {parts[1]!r}") from None
        m = self._new_machine(self.programs)
        try:
            m.start(name, cycles)
        except BadInput as exc:
            raise ValError(MESSAGES["argument"], detail=str(exc)) from None
        out = self._go(m.result, m.run)
        if self.last_run is not None and self.last_run.state == "done":
            out = "\n".join([*([out] if out else []), "PROGRAM COMPLETED"])
        return out

    def _resume(self, how: str) -> str:
        run = self.last_run
        if (
            run is None
            or run.state not in ("paused", "aborted", "error")
            or (how == "retry" and run.state == "paused")
        ):
            raise ValError(MESSAGES["program"], detail="no program is stopped")
        text = self._go(run, getattr(run, how))
        lines = text.splitlines()
        if run.state == "done":
            lines.append("PROGRAM COMPLETED")
        return "\n".join(lines)

    def _proceed(self, rest: str) -> str:
        return self._resume("proceed")

    def _retry(self, rest: str) -> str:
        return self._resume("retry")

    def _next(self, rest: str) -> str:
        return self._resume("next")

    def _abort(self, rest: str) -> str:
        run = self.last_run  # typed at the prompt, nothing is running: a paused one stops
        if run is not None and run.state in ("paused", "input"):
            run.state = "aborted"
        return ""

    def _here(self, rest: str) -> str:
        name = rest.strip().upper()
        if not re.fullmatch(r"#?[A-Z][A-Z0-9._]*", name):
            raise ValError(MESSAGES["argument"], detail="HERE takes a location name")
        m = self._machine or self._new_machine(self.programs)
        m.here(name)
        return self._listl(name)

    def _where(self, rest: str) -> str:
        return format_where(self.rig.loc, self.rig.jntang, self.rig.hand.opening_mm)

    def _point(self, rest: str) -> str:
        name, _, source = rest.partition("=")
        name = name.strip().upper()
        if not re.fullmatch(r"#?[A-Z][A-Z0-9._]*", name):
            raise ValError(MESSAGES["argument"], detail="POINT takes a location name")
        if source.strip():
            s = parse_line(f"SET {name} = {source}", 1, None)
            m = self._machine or self._new_machine(self.programs)
            m.assign(name, m.value(s.args[1]))
        elif name not in self.locations:
            self.locations[name] = (
                JntAng(*self.rig.jntang) if name.startswith("#") else self.rig.loc
            )
        return self._listl(name) + "\nCHANGE?" + self._ask_change(name)

    def _ask_change(self, name: str) -> str:
        def change(line: str) -> str:
            if not line.strip():
                return ""
            old = list(self.locations[name])
            fields = line.split(",")
            if len(fields) > 6:
                self._pending = change
                return "*INVALID ARGUMENT*\nCHANGE?"
            try:
                new = [float(f) if f.strip() else o for f, o in zip(fields + [""] * 6, old)]
            except ValueError:
                self._pending = change
                return "*INVALID ARGUMENT*\nCHANGE?"
            if not all(math.isfinite(v) for v in new):
                self._pending = change
                return "*ILLEGAL VALUE*\nCHANGE?"
            self.locations[name] = JntAng(*new) if name.startswith("#") else Loc(*new)
            self._pending = change
            return self._listl(name) + "\nCHANGE?"

        self._pending = change
        return ""

    def _listl(self, rest: str) -> str:
        names = [n.strip().upper() for n in rest.split(",") if n.strip()]
        missing = [n for n in names if n not in self.locations]
        if missing:
            raise ValError(MESSAGES["undefined"], detail=f"no location {', '.join(missing)}")
        chosen = {n: self.locations[n] for n in (names or self.locations)}
        return write_locations(chosen).rstrip("\n")

    def _listp(self, rest: str) -> str:
        names = [n.strip().upper() for n in rest.split(",") if n.strip()]
        missing = [n for n in names if n not in self.programs]
        if missing:
            raise ValError(MESSAGES["program"], detail=f"no program {', '.join(missing)}")
        if not self.programs:
            return ""
        return Program(dict(self.programs)).listing(names or None).rstrip("\n")

    def _edit(self, rest: str) -> str:
        name, _, step = (p.strip().upper() for p in rest.partition(","))
        if not re.fullmatch(r"[A-Z][A-Z0-9._]*", name):
            raise ValError(MESSAGES["argument"], detail="EDIT takes a program name")
        if step and not re.fullmatch(r"\d+", step):
            raise ValError(MESSAGES["argument"], detail=f"EDIT's step is a number, got {step!r}")

        def record(loc: str) -> None:
            (self._machine or self._new_machine(self.programs)).here(loc)

        editor = Editor(self.programs, name, int(step) if step else 1, record=record, jog=self._do)

        def more(line: str) -> str:
            out = editor.take(line)
            if not editor.done:
                self._pending = more
            return out

        self._pending = more
        return editor.opening()

    def _deletel(self, rest: str) -> str:
        for n in [n.strip().upper() for n in rest.split(",") if n.strip()]:
            if self.locations.pop(n, None) is None:
                raise ValError(MESSAGES["undefined"], detail=f"no location {n}")
        return ""

    def _deletep(self, rest: str) -> str:
        for n in [n.strip().upper() for n in rest.split(",") if n.strip()]:
            if self.programs.pop(n, None) is None:
                raise ValError(MESSAGES["program"], detail=f"no program {n}")
        return ""

    def _file(self, rest: str) -> tuple[Path, list[str]]:
        fname, _, what = rest.partition("=")
        fname = fname.strip()
        if not fname:
            raise ValError(MESSAGES["missing"], detail="which file?")
        stem = re.sub(r"\.(PG|LC)$", "", fname, flags=re.I)
        return self.directory / stem, [w.strip().upper() for w in what.split(",") if w.strip()]

    def _store_(self, rest: str, programs: bool, locations: bool) -> str:
        stem, names = self._file(rest)
        written = []
        if programs and self.programs:
            text = Program(dict(self.programs)).listing(names or None) if programs else ""
            path = stem.with_suffix(".PG")
            path.write_text(text, encoding="utf-8")
            written.append(path.name)
            self._mark_stored("programs", {n: self.programs[n] for n in names or self.programs})
        if locations and self.locations:
            wanted = names if not programs and names else list(self.locations)
            missing = [n for n in wanted if n not in self.locations]
            if missing:
                raise ValError(MESSAGES["undefined"], detail=f"no location {', '.join(missing)}")
            chosen = {n: self.locations[n] for n in wanted}
            path = stem.with_suffix(".LC")
            write_locations(chosen, path)
            written.append(path.name)
            self._mark_stored("locations", chosen)
        return "STORED " + ", ".join(written) if written else "NOTHING TO STORE"

    def _store(self, rest: str) -> str:
        return self._store_(rest, True, True)

    def _storep(self, rest: str) -> str:
        return self._store_(rest, True, False)

    def _storel(self, rest: str) -> str:
        return self._store_(rest, False, True)

    def _load_(self, rest: str, programs: bool, locations: bool) -> str:
        stem, _ = self._file(rest)
        out = []
        pg, lc = stem.with_suffix(".PG"), stem.with_suffix(".LC")
        pg_in, lc_in = programs and pg.exists(), locations and lc.exists()
        if not pg_in and not lc_in:
            wanted = [str(f) for f, w in ((pg, programs), (lc, locations)) if w]
            raise ValError(MESSAGES["file"], detail=f"no {' or '.join(wanted)}")
        if pg_in:
            prog = load(pg)
            self.programs.update(prog.routines)
            self._mark_stored("programs", prog.routines)
            out += [f".PROGRAM {n}" for n in prog.names]
        if lc_in:
            got = read_locations(lc)
            self.locations.update(got)
            self._mark_stored("locations", got)
            out.append(f"{len(got)} LOCATIONS")
        return "\n".join(out)

    def _load(self, rest: str) -> str:
        return self._load_(rest, True, True)

    def _loadp(self, rest: str) -> str:
        return self._load_(rest, True, False)

    def _loadl(self, rest: str) -> str:
        return self._load_(rest, False, True)

    def _files(self) -> list[Path]:
        if not self.directory.is_dir():
            raise ValError(MESSAGES["file"], detail=f"no disk: {self.directory} (FORMAT first)")
        return sorted(
            f for f in self.directory.iterdir()
            if f.is_file() and f.suffix.upper() in (".PG", ".LC")
        )  # fmt: skip

    def _listf(self, rest: str) -> str:
        rows = []
        for f in self._files():
            text = f.read_text(encoding="utf-8", errors="replace")
            n = sum(1 for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("."))
            what = "PROGRAM STEPS" if f.suffix.upper() == ".PG" else "LOCATIONS"
            if f.suffix.upper() == ".LC":
                n = max(0, n - 1)  # the header row
            rows.append(f"{f.name:<16}{n:>6} {what}")
        return "\n".join(rows) if rows else "NO FILES"

    def _directory(self, rest: str) -> str:
        return self._listf(rest)

    @staticmethod
    def _sure(line: str) -> bool:
        """Whether the answer to ARE YOU SURE (Y/N)? is yes: Y alone.

        A bare return, or anything else, is no (SAIL79: a carriage return aborts a disk
        command).
        """
        return line.strip().upper() == "Y"

    def _format(self, rest: str) -> str:
        if rest.strip():
            raise ValError(MESSAGES["argument"], detail="FORMAT takes nothing after it")
        folder = self.directory

        def confirm(line: str) -> str:
            if not self._sure(line):
                return "NOTHING FORMATTED"
            folder.mkdir(parents=True, exist_ok=True)
            gone = self._files()
            for f in gone:
                f.unlink()
            return f"FORMATTED: {folder} HOLDS NO VAL FILE ({len(gone)} REMOVED)"

        self._pending = confirm
        there = len(self._files()) if folder.is_dir() else 0
        return f"FORMAT {folder} ({there} VAL FILES ARE LOST): ARE YOU SURE (Y/N)?"

    def _erase(self, rest: str) -> str:
        if rest.strip():
            raise ValError(MESSAGES["argument"], detail="ERASE takes nothing after it")
        if not self.directory.is_dir():
            raise ValError(MESSAGES["file"], detail=f"no disk: {self.directory} (FORMAT first)")
        there = self._files()

        def confirm(line: str) -> str:
            if not self._sure(line):
                return "NOTHING ERASED"
            for f in there:
                f.unlink(missing_ok=True)
            return f"ERASED {len(there)} FILES"

        self._pending = confirm
        return f"ERASE EVERY VAL FILE ({len(there)}) IN {self.directory}: ARE YOU SURE (Y/N)?"

    def _delete(self, rest: str) -> str:
        stem, names = self._file(rest)
        if names:
            raise ValError(MESSAGES["argument"], detail="DELETE takes a file name only")
        there = [f for f in (stem.with_suffix(".PG"), stem.with_suffix(".LC")) if f.exists()]
        if not there:
            raise ValError(MESSAGES["file"], detail=f"no {stem}.PG or {stem}.LC")

        def confirm(line: str) -> str:
            if not self._sure(line):
                return "NOTHING DELETED"
            for f in there:
                f.unlink()
            return "DELETED " + ", ".join(f.name for f in there)

        self._pending = confirm
        return f"DELETE {', '.join(f.name for f in there)}: ARE YOU SURE (Y/N)?"

    def _compress(self, rest: str) -> str:
        return "NOTHING TO COMPRESS (files are kept in a folder, not on a floppy)"

    def _free(self, rest: str) -> str:
        steps = sum(len(r.statements) for r in self.programs.values())
        return (
            f"{len(self.programs)} PROGRAMS, {steps} STEPS, {len(self.locations)} LOCATIONS, "
            f"{len(self.values)} VARIABLES (memory has no fixed size here)"
        )

    def _switch(self, rest: str, on: bool) -> str:
        name = rest.strip().upper()
        if name == "CP":
            if on:
                raise ValError(
                    MESSAGES["argument"],
                    detail="CP (blending one motion into the next) is not available: "
                    "every motion here stops at its end",
                )
            return ""
        if name not in self.switches:
            raise ValError(
                MESSAGES["argument"], detail=f"no switch {name}; there are MESSAGES and CP"
            )
        self.switches[name] = on
        return ""

    def _enabl(self, rest: str) -> str:
        return self._switch(rest, True)

    def _disabl(self, rest: str) -> str:
        return self._switch(rest, False)

    def _calib(self, rest: str) -> str:
        def confirm(line: str) -> str:
            if not self._sure(line):
                return ""
            controller = self.rig.controller
            if not supports(controller, Calibrates):
                return "CALIBRATED (the simulated arm's encoders need none: nothing moved)"
            controller.calibrate()  # the arm moves: the rig trusts nothing until WHERE again
            self.rig.sync()
            return "CALIBRATED"

        self._pending = confirm
        return "CALIB MOVES THE ARM: ARE YOU SURE (Y/N)?"

    # -- the session's end
    def _mark_stored(self, kind: str, items: Mapping[str, object]) -> None:
        self._stored[kind].update({n: _kept(v) for n, v in items.items()})

    def unstored(self) -> tuple[list[str], list[str]]:
        """The programs and locations in memory that no STORE wrote or LOAD read as they are.

        No units. Returns (program names, location names), sorted.
        """
        progs = [n for n, r in self.programs.items() if self._stored["programs"].get(n) != _kept(r)]
        locs = [
            n for n, v in self.locations.items() if self._stored["locations"].get(n) != _kept(v)
        ]
        return sorted(progs), sorted(locs)

    def goodbye(self) -> str:
        """What the session's end prints: what was not stored, or that everything was."""
        progs, locs = self.unstored()
        if not progs and not locs:
            return "EVERYTHING IS STORED"
        parts = [
            f"{kind} {', '.join(names)}"
            for kind, names in (("PROGRAMS", progs), ("LOCATIONS", locs))
            if names
        ]
        return "NOT STORED: " + "; ".join(parts)

    def _exit(self, rest: str) -> str:
        self.ended = True
        return self.goodbye()

    def _done(self, rest: str) -> str:
        return self._exit(rest)

    def _speed(self, rest: str) -> str:
        try:
            value = float(rest)
        except ValueError:
            raise ValError(
                MESSAGES["value"], detail=f"SPEED takes a number, got {rest!r}"
            ) from None
        self.speed = speed_percent(value)
        return ""

    def _tool(self, rest: str) -> str:
        return self._do(f"TOOL {rest}".strip())

    def _base(self, rest: str) -> str:
        return self._do(f"BASE {rest}".strip())

    def _ready(self, rest: str) -> str:
        return self._do("READY")

    def _zero(self, rest: str) -> str:
        def confirm(line: str) -> str:
            if self._sure(line):
                self.locations.clear()
                self.values.clear()
                self.programs.clear()
                self._machine, self.last_run = None, None
            return ""

        self._pending = confirm
        return "ARE YOU SURE (Y/N)?"

    def _status(self, rest: str) -> str:
        run, m = self.last_run, self._machine
        prog = m.main if m is not None and m.main else "-"
        state = run.state.upper() if run is not None else "IDLE"
        busy = m is not None and run is not None and run.state in ("paused", "input")
        cycles = (m.cycles - 1 if m.cycles > 0 else -1) if busy and m is not None else 0
        step = run.steps[-1].line if run is not None and run.steps else 0
        return (
            f"{'PROGRAM':<10}{'STATUS':<10}{'SPEED':>8}{'CYCLES LEFT':>13}{'STEP':>6}\n"
            f"{prog:<10}{state:<10}{self.speed:8.2f}{cycles:>13}{step:>6}"
        )


def _kept(value: object) -> object:
    """What a program or location is, for comparing with what was stored.

    A program is its listed steps: a typed and a loaded program differ only in their lines.
    A location is its values to the digits a ``.LC`` file keeps (0.01 mm, 0.001 deg).
    """
    if isinstance(value, Routine):
        return [(s.label, s.text) for s in value.statements]
    if isinstance(value, (Loc, JntAng)):
        return as_printed(value)
    return value
