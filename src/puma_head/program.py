"""VAL, spoken: VAL programs and monitor commands, run on a :class:`~puma_head.rig.Rig`.

VAL text is parsed once into a tree (:func:`load` gives a :class:`Program` of statements, each
with its line and the expressions of its arguments); a separate executor runs the tree on a
rig, so on its controller, its TOOL and BASE, its limits and its collision checks. Nothing a
user types is ever evaluated as Python.

The language is one table, :data:`INSTRUCTIONS` (and :data:`MONITOR_COMMANDS`): each entry's
syntax, meaning and source. ``docs/val.md`` prints the same table, and a test holds the two
together. The sources are Unimation's *User's Guide to VAL* (398H2A, version 12, June 1980),
the 1977-1979 VAL drafts kept in the Stanford AI Lab's archive, and, where the lab's later
controller differs, VAL II (real variables and expressions, ``TRANS(...)``, ``#PPOINT(...)``,
structured IF). Where they are silent, the choice is ours and ``docs/val.md`` says so.

Units are VAL's in the text: millimetres and degrees (locations, DRAW, APPRO and DEPART
distances, DRIVE's change, trigonometric functions), percent (SPEED) and seconds (DELAY).
Every motion is one of :mod:`puma_head.motion`'s trajectories at the effective SPEED, checked
whole and sent by :meth:`~puma_head.rig.Rig.follow`: a motion that fails has moved
nothing, and the run stops on it with VAL's message and the line.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from . import ik, motion
from ._checks import invert
from .exceptions import (
    BadInput,
    ControllerLost,
    ControllerOutOfSync,
    ControllerRefused,
    OutsideLimits,
    PumaHeadError,
    SelfCollision,
    Unreachable,
    ValError,
    ValSyntaxError,
)
from .rig import Rig
from .val import NULLTOOL, JntAng, Loc, loc_from_matrix, matrix_from_loc

__all__ = [
    "INSTRUCTIONS",
    "MESSAGES",
    "MONITOR_COMMANDS",
    "Instruction",
    "Monitor",
    "Program",
    "Run",
    "Statement",
    "Step",
    "format_where",
    "instruction_table",
    "load",
    "parse_command",
    "read_locations",
    "write_locations",
]

# ----------------------------------------------------------------------------- the table
#: Short names of the sources, as the tables cite them (:func:`instruction_table` lists them).
SOURCES = {
    "UG80": "User's Guide to VAL, 398H2A, version 12 (Unimation, June 1980)",
    "SAIL79": "VAL - The Unimation Robot Control System (drafts of 1977-1979, SAIL archive)",
    "VAL II": "VAL II, Unimation's later controller language (reals, TRANS, #PPOINT, IF blocks)",
    "ours": "not in the sources: our choice, said so in docs/val.md",
}


class Instruction(NamedTuple):
    """One VAL instruction or monitor command: its syntax, its meaning and where it is from.

    No units of its own: the syntax says them (mm, deg, percent, s).
    """

    name: str
    syntax: str
    group: str
    meaning: str
    source: str


def _table(rows: str) -> dict[str, Instruction]:
    out = {}
    for row in rows.strip().splitlines():
        name, syntax, group, meaning, source = (c.strip() for c in row.split("|"))
        out[name] = Instruction(name, syntax, group, meaning, source)
    return out


#: Every program instruction (DO runs any of them at the monitor).
INSTRUCTIONS = _table("""
MOVE | MOVE loc | motion | joint-interpolated motion to loc, keeping the arm's configuration unless a configuration word asks otherwise | UG80, SAIL79
MOVES | MOVES loc | motion | TOOL on a straight line to loc (orientation on the slerp), configuration unchanged | UG80, SAIL79
MOVET | MOVET loc, opening | motion | MOVE, with a servo hand's opening [mm] set as it starts | UG80
MOVEST | MOVEST loc, opening | motion | MOVES, with a servo hand's opening [mm] set as it starts | UG80
APPRO | APPRO loc, dist | motion | joint motion to dist [mm] back along loc's own TOOL z (negative: beyond it) | UG80, SAIL79
APPROS | APPROS loc, dist | motion | APPRO on a straight line | UG80
DEPART | DEPART dist | motion | joint motion dist [mm] back along the TOOL's z from where the arm is | UG80, SAIL79
DEPARTS | DEPARTS dist | motion | DEPART on a straight line | UG80
DRAW | DRAW [dx], [dy], [dz] | motion | straight line by dx, dy, dz [mm] along LAB's (BASE's) axes; a blank is 0 | UG80, SAIL79
DRIVE | DRIVE joint, change [, speed] | motion | turn one joint by change [deg] at speed [percent of the monitor's] | UG80, SAIL79
READY | READY | motion | joint motion to VAL's READY precision point #PPOINT(0, -90, 90, 0, 0, 0) | UG80
NEST | NEST | motion | joint motion to the nest: JntAng = 0 here (the lab's INIT on the 761) | UG80, ours
ALIGN | ALIGN | motion | turn the TOOL (not move it) until its z lies on the nearest LAB axis | UG80
OPEN | OPEN [opening] | hand | open the hand as the next motion starts | UG80, SAIL79
OPENI | OPENI [opening] | hand | open the hand now | UG80, SAIL79
CLOSE | CLOSE [opening] | hand | close the hand as the next motion starts | UG80, SAIL79
CLOSEI | CLOSEI [opening] | hand | close the hand now | UG80, SAIL79
GRASP | GRASP opening [, label] | hand | close now; if it closes to less than opening [mm], go to label (no part is ever held here, so it goes) | UG80
RELAX | RELAX | hand | turn the hand's valves off (limp) | UG80
LEFTY | LEFTY | configuration | the next joint motion to a location takes a LEFTY solution | UG80, SAIL79
RIGHTY | RIGHTY | configuration | ... a RIGHTY solution | UG80, SAIL79
ABOVE | ABOVE | configuration | ... elbow ABOVE | UG80, SAIL79
BELOW | BELOW | configuration | ... elbow BELOW | UG80, SAIL79
FLIP | FLIP | configuration | ... wrist FLIP (J5 < 0) | UG80, SAIL79
NOFLIP | NOFLIP | configuration | ... wrist NOFLIP (J5 >= 0) | UG80, SAIL79
SET | SET name = expr | location | assign a location, precision point or (VAL II) real | UG80, VAL II
HERE | HERE name | location | name (or #name) = where the arm is now | UG80, SAIL79
SHIFT | SHIFT name BY [dx], [dy], [dz] | location | add dx, dy, dz [mm] to name's X, Y, Z (LAB's axes) | SAIL79, UG80
INVERSE | INVERSE name = loc | location | name = the inverse transformation of loc | UG80
FRAME | FRAME name = o, x, y [, p] | location | name = the frame with X from o toward x, Y toward y in their plane, origin at p (default o) | UG80, VAL II
TOOL | TOOL [loc] | location | set the TOOL transform (no argument: NULLTOOL) | UG80, SAIL79
BASE | BASE [dx], [dy], [dz], [rz] | location | set the base: the Puma's base in LAB, [mm] and a turn about Z [deg] | UG80
SETI | SETI name = expr | value | integer assignment (-32768 to 32767), truncated toward zero | UG80, SAIL79
TYPEI | TYPEI name | value | print name = its value | UG80, SAIL79
GOTO | GOTO label | control | go to the statement with that label | UG80, SAIL79
IF | IF expr THEN label, or IF expr THEN ... [ELSE ...] END | control | branch when expr is true (nonzero); EQ NE LT GT LE GE, == <> < > <= >=, AND OR NOT | UG80, VAL II
ELSE | ELSE | control | the other branch of an IF block | VAL II
END | END | control | the end of an IF block | VAL II
GOSUB | GOSUB program | control | run program as a subroutine | UG80, SAIL79
RETURN | RETURN | control | back from a subroutine (in the main program: its end) | UG80, SAIL79
PAUSE | PAUSE [text] | control | print text and stop; PROCEED goes on | UG80, SAIL79
STOP | STOP | control | end this cycle (EXECUTE's loop count goes on) | UG80, SAIL79
HALT | HALT | control | end the run, whatever cycles are left | UG80, VAL II
DELAY | DELAY seconds | control | wait, the arm still [s] | VAL II
SIGNAL | SIGNAL chan [, chan ...] | signal | output channels on (positive) or off (negative) | UG80, SAIL79
IFSIG | IFSIG chan [, chan ...] THEN label | signal | go to label if every channel is in its state | UG80, SAIL79
WAIT | WAIT chan | signal | wait until the input channel is on (positive) or off (negative) | UG80, SAIL79
REACT | REACT chan, program [, ALWAYS] | signal | when chan goes to its state, GOSUB program after the current instruction | UG80
REACTI | REACTI chan, program | signal | the same, stopping the arm at once (a motion is cut where the signal came) | UG80
IGNORE | IGNORE chan | signal | stop watching chan | UG80
SPEED | SPEED expr [ALWAYS] | misc | the next motion's speed [percent of the monitor's]; ALWAYS: every motion's | UG80, SAIL79
TYPE | TYPE text, or TYPE "text", expr, ... | misc | print a line | UG80, VAL II
PROMPT | PROMPT "text", name [, name ...] | misc | print text and read numbers into names (Run: from answers) | VAL II
COMMENT | COMMENT text | misc | a remark; ; starts one anywhere outside quotes | UG80, VAL II
REMARK | REMARK text | misc | a remark (VAL I's word) | UG80
""")

#: The monitor's own commands (and any instruction above, through DO).
MONITOR_COMMANDS = _table("""
DO | DO instruction | program control | run one instruction now | UG80, SAIL79
EXECUTE | EXECUTE [program] [, cycles] | program control | run a program cycles times (-1: until HALT or the step limit) | UG80, SAIL79
PROCEED | PROCEED | program control | go on after PAUSE | UG80, SAIL79
HERE | HERE name | locations | name = where the arm is; prints it | UG80, SAIL79
WHERE | WHERE | locations | print the TOOL location, the hand and the joints | UG80, SAIL79
POINT | POINT name [= loc] | locations | set name (from loc), print it and ask CHANGE?; a line of values changes it, an empty line ends | UG80
LISTL | LISTL [name, ...] | listing | list locations as X/JT1 ... T/JT6 | UG80, SAIL79
LISTP | LISTP [program, ...] | listing | list programs | UG80, SAIL79
EDIT | EDIT program | editing | type a program line by line; E ends | UG80, SAIL79
DELETEL | DELETEL name [, name ...] | editing | forget locations | UG80
DELETEP | DELETEP program [, program ...] | editing | forget programs | UG80
STORE | STORE file [= program, ...] | storage | write file.PG (the programs) and file.LC (every location) | UG80, SAIL79
STOREP | STOREP file [= program, ...] | storage | write file.PG only | UG80
STOREL | STOREL file [= name, ...] | storage | write file.LC only | UG80
LOAD | LOAD file | storage | read file.PG and file.LC (what exists) | UG80, SAIL79
SPEED | SPEED percent | status | the monitor speed, (0, 100] | UG80, SAIL79
TOOL | TOOL [loc] | locations | set the TOOL transform | UG80
BASE | BASE [dx], [dy], [dz], [rz] | locations | set the base [mm, deg] | UG80
READY | READY | motion | DO READY | UG80
ZERO | ZERO | editing | forget every program, location and variable (after ARE YOU SURE (Y/N)?) | UG80, SAIL79
STATUS | STATUS | status | the program, its state, speeds, cycles left and step | UG80, SAIL79
""")

#: VAL's messages, by what went wrong. Their wording is VAL's style (capitals between
#: asterisks); docs/val.md says which are the sources' and which are ours.
MESSAGES = {
    "unknown": "*UNKNOWN INSTRUCTION*",
    "ambiguous": "*AMBIGUOUS NAME*",
    "argument": "*INVALID ARGUMENT*",
    "missing": "*MISSING ARGUMENT*",
    "label": "*UNDEFINED LABEL*",
    "duplicate label": "*DUPLICATE LABEL*",
    "block": "*UNMATCHED IF BLOCK*",
    "reach": "*LOCATION OUT OF RANGE*",
    "limit": "*JOINT {n} LIMIT STOP*",
    "configuration": "*CONFIGURATION NOT AVAILABLE*",
    "straight": "*CAN'T CHANGE CONFIGURATION IN STRAIGHT LINE*",
    "collision": "*SELF-COLLISION*",
    "undefined": "*UNDEFINED VALUE*",
    "value": "*ILLEGAL VALUE*",
    "program": "*UNDEFINED PROGRAM*",
    "return": "*ILLEGAL RETURN*",
    "nesting": "*SUBROUTINES NESTED TOO DEEPLY*",
    "steps": "*STEP LIMIT REACHED*",
    "wait": "*WAIT TIMED OUT*",
    "input": "*NO INPUT*",
    "controller": "*CONTROLLER REFUSED*",
    "lost": "*CONTROLLER LOST*",
    "sync": "*CONTROLLER OUT OF SYNC*",
    "file": "*FILE NOT FOUND*",
    "file error": "*FILE ERROR*",
}

#: Subroutine calls (GOSUB and reactions) nested deeper than this stop the run.
MAX_DEPTH = 100
#: [s] A WAIT that no input can end within this much simulated time stops the run.
WAIT_LIMIT_S = 3600.0
#: [s] How often a callable ``inputs`` is sampled while waiting or moving (REACTI).
INPUT_SAMPLE_S = 0.01
#: VAL I's integers (SETI): 16 bits.
INT_RANGE = (-32768, 32767)
#: VAL's READY precision point [deg].
READY = JntAng(0.0, -90.0, 90.0, 0.0, 0.0, 0.0)
#: The nest here: every joint at zero [deg] (the 761's INIT, TR 259 Figure 1).
NEST = JntAng(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def instruction_table() -> str:
    """The Markdown table of :data:`INSTRUCTIONS` and :data:`MONITOR_COMMANDS` (no units).

    ``docs/val.md`` carries exactly this text between its table markers.
    """
    lines = ["Sources: " + "; ".join(f"**{k}**: {v}" for k, v in SOURCES.items()) + ".", ""]
    for title, table in (("Program instructions", INSTRUCTIONS), ("Monitor", MONITOR_COMMANDS)):
        lines += [f"### {title}", "", "| name | syntax | group | meaning | source |"]
        lines.append("|---|---|---|---|---|")
        for ins in table.values():
            syntax = ins.syntax.replace("|", "\\|")
            lines.append(
                f"| {ins.name} | `{syntax}` | {ins.group} | {ins.meaning} | {ins.source} |"
            )
        lines.append("")
    return "\n".join(lines)


# ----------------------------------------------------------------------------- tokens
_TOKEN = re.compile(
    r"""(?P<ws>\s+)
    |(?P<num>(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)
    |(?P<pname>\#[A-Za-z][A-Za-z0-9._]*)
    |(?P<name>[A-Za-z][A-Za-z0-9._]*)
    |(?P<str>"[^"]*")
    |(?P<op><>|<=|>=|==|[-+*/(),:=<>])""",
    re.X,
)


class _Tok(NamedTuple):
    kind: str  # num, name, pname, str, op, end
    text: str
    col: int  # 1-based


class _Syntax(Exception):
    """A parse error inside one line: VAL's message key, the column, our detail."""

    def __init__(self, key: str, col: int, detail: str = "") -> None:
        super().__init__(key)
        self.key, self.col, self.detail = key, col, detail


def _strip_comment(text: str) -> str:
    """The text before a ``;`` that is outside double quotes."""
    quoted = False
    for i, ch in enumerate(text):
        if ch == '"':
            quoted = not quoted
        elif ch == ";" and not quoted:
            return text[:i]
    return text


def _tokens(text: str, offset: int) -> list[_Tok]:
    out, i = [], 0
    while i < len(text):
        m = _TOKEN.match(text, i)
        if m is None:
            if text[i] == '"':
                raise _Syntax("argument", offset + i, "a string without its closing quote")
            raise _Syntax("argument", offset + i, f"unexpected {text[i]!r}")
        kind = m.lastgroup or ""
        if kind != "ws":
            word = m.group()
            out.append(_Tok(kind, word if kind == "str" else word.upper(), offset + i))
        i = m.end()
    out.append(_Tok("end", "", offset + len(text)))
    return out


def _resolve(word: str, names: Iterable[str], col: int) -> str:
    """An instruction's full name from VAL's abbreviation: exact, else the unique prefix."""
    names = list(names)
    if word in names:
        return word
    hits = [n for n in names if n.startswith(word)]
    if len(hits) == 1:
        return hits[0]
    if hits:
        raise _Syntax("ambiguous", col, f"{word} could be {', '.join(sorted(hits))}")
    raise _Syntax("unknown", col, f"{word} is no VAL instruction")


# ----------------------------------------------------------------------------- expressions
#: Expressions are tuples: ("num", v) ("var", NAME) ("ppvar", #NAME) ("neg", e) ("not", e)
#: ("bin", op, a, b) ("call", NAME, args) ("compound", [e, ...]) ("shift", e, dx, dy, dz)
#: ("here",); a blank optional argument is None.
Expr = tuple

_REL = {"==": "EQ", "<>": "NE", "<": "LT", ">": "GT", "<=": "LE", ">=": "GE"}
_FUNCS = {
    "SIN": 1, "COS": 1, "TAN": 1, "ASIN": 1, "ACOS": 1, "ATAN2": 2, "SQRT": 1, "ABS": 1,
    "INT": 1, "MAX": 2, "MIN": 2, "DX": 1, "DY": 1, "DZ": 1, "DISTANCE": 2,
    "TRANS": 6, "INVERSE": 1, "FRAME": 4, "#PPOINT": 6,
}  # fmt: skip


class _Parser:
    """Recursive descent over one line's tokens."""

    def __init__(self, toks: list[_Tok]) -> None:
        self.toks, self.i = toks, 0
        self.last_int_col = 0

    @property
    def tok(self) -> _Tok:
        return self.toks[self.i]

    def take(self) -> _Tok:
        t = self.toks[self.i]
        self.i = min(self.i + 1, len(self.toks) - 1)
        return t

    def at(self, text: str) -> bool:
        return self.tok.kind in ("op", "name") and self.tok.text == text

    def accept(self, text: str) -> bool:
        if self.at(text):
            self.take()
            return True
        return False

    def expect(self, text: str, what: str = "") -> None:
        if not self.accept(text):
            key = "missing" if self.tok.kind == "end" else "argument"
            raise _Syntax(key, self.tok.col, f"expected {what or text!r}")

    def end(self) -> None:
        if self.tok.kind != "end":
            raise _Syntax("argument", self.tok.col, f"unexpected {self.tok.text!r}")

    def at_end(self) -> bool:
        return self.tok.kind == "end"

    def name(self, what: str = "a name", pp: bool = True) -> str:
        t = self.tok
        if t.kind == "name" or (pp and t.kind == "pname"):
            self.take()
            return t.text
        raise _Syntax("missing" if t.kind == "end" else "argument", t.col, f"expected {what}")

    def integer(self, what: str) -> int:
        neg = self.accept("-")
        n = self.tok
        if n.kind != "num" or not re.fullmatch(r"\d+", n.text):
            raise _Syntax("missing" if n.kind == "end" else "argument", n.col, f"expected {what}")
        self.take()
        self.last_int_col = n.col
        return -int(n.text) if neg else int(n.text)

    def optional(self) -> Expr | None:
        """A blank argument (between commas, or at the end) is None."""
        if self.at(",") or self.at_end() or self.at("BY") or self.at("THEN"):
            return None
        return self.expr()

    def arguments(self, n_max: int) -> list[Expr | None]:
        args = [self.optional()]
        while self.accept(","):
            if len(args) == n_max:
                raise _Syntax("argument", self.tok.col, f"at most {n_max} arguments")
            args.append(self.optional())
        return args + [None] * (n_max - len(args))

    # -- precedence climbing: OR, AND, NOT, relations, + -, * /, unary, compound ':'
    def expr(self) -> Expr:
        a = self._and()
        while self.accept("OR"):
            a = ("bin", "OR", a, self._and())
        return a

    def _and(self) -> Expr:
        a = self._not()
        while self.accept("AND"):
            a = ("bin", "AND", a, self._not())
        return a

    def _not(self) -> Expr:
        if self.accept("NOT"):
            return ("not", self._not())
        return self._rel()

    def _rel(self) -> Expr:
        a = self._sum()
        t = self.tok
        op = _REL.get(t.text) if t.kind == "op" else None
        if op is None and t.kind == "name" and t.text in _REL.values():
            op = t.text
        if op is not None:
            self.take()
            return ("bin", op, a, self._sum())
        return a

    def _sum(self) -> Expr:
        a = self._term()
        while self.tok.kind == "op" and self.tok.text in "+-":
            op = self.take().text
            a = ("bin", op, a, self._term())
        return a

    def _term(self) -> Expr:
        a = self._unary()
        while self.tok.kind == "op" and self.tok.text in "*/":
            op = self.take().text
            a = ("bin", op, a, self._unary())
        return a

    def _unary(self) -> Expr:
        if self.accept("-"):
            return ("neg", self._unary())
        if self.accept("+"):
            return self._unary()
        return self._compound()

    def _compound(self) -> Expr:
        parts = [self._primary()]
        while self.accept(":"):
            parts.append(self._primary())
        return parts[0] if len(parts) == 1 else ("compound", parts)

    def _primary(self) -> Expr:
        t = self.tok
        if t.kind == "num":
            self.take()
            return ("num", float(t.text))
        if self.accept("("):
            e = self.expr()
            self.expect(")")
            return e
        if t.kind in ("name", "pname"):
            self.take()
            if self.at("("):
                return self._call(t)
            if t.kind == "pname":
                return ("ppvar", t.text)
            if t.text == "HERE":
                return ("here",)
            return ("var", t.text)
        raise _Syntax("missing" if t.kind == "end" else "argument", t.col, "expected a value")

    def _call(self, t: _Tok) -> Expr:
        self.expect("(")
        if t.text == "SHIFT":  # SHIFT(loc BY dx, dy, dz)
            loc = self.expr()
            self.expect("BY")
            args = self.arguments(3)
            self.expect(")")
            return ("shift", loc, *args)
        if t.text not in _FUNCS:
            raise _Syntax("argument", t.col, f"{t.text} is no VAL function")
        n = _FUNCS[t.text]
        args = self.arguments(n) if t.text in ("TRANS", "#PPOINT") else [self.expr()]
        while len(args) < n and self.accept(","):
            args.append(self.expr())
        if len([a for a in args if a is not None or t.text in ("TRANS", "#PPOINT")]) != n:
            raise _Syntax("argument", self.tok.col, f"{t.text} takes {n} arguments")
        self.expect(")")
        return ("call", t.text, args)


# ----------------------------------------------------------------------------- statements
@dataclass(frozen=True)
class Statement:
    """One parsed line: the instruction, its arguments (expression trees) and where it is.

    Attributes:
        name: the instruction's full name (abbreviations resolved), e.g. ``"APPRO"``.
        args: its arguments, as parsed (no units of their own: VAL's mm, deg, percent, s).
        line: the line in the text it came from (1-based).
        text: the line as listed (``APPRO PART, 50``), its instruction spelled out.
        label: its VAL label (an integer) or None.
        label_column: for GOTO, IF, IFSIG and GRASP, the column of the label it names.
    """

    name: str
    args: tuple
    line: int
    text: str
    label: int | None = None
    label_column: int = 0


def _parse_statement(body: str, line: int, offset: int) -> Statement:
    """One instruction (after any step number and label) into a :class:`Statement`.

    ``offset`` is the column (1-based) of ``body``'s first character on its line.
    """
    m = re.match(r"\s*([A-Za-z][A-Za-z0-9._]*)", body)
    if m is None:
        lead = len(body) - len(body.lstrip())
        key = "missing" if not body.strip() else "unknown"
        raise _Syntax(key, offset + lead, "expected an instruction")
    word, col, rest = m.group(1).upper(), offset + m.start(1), body[m.end() :]
    rest_col = offset + m.end()
    if word not in INSTRUCTIONS and re.match(r"\s*=(?!=)", rest):  # VAL II: X = expr
        p = _Parser(_tokens(rest, rest_col))
        p.expect("=")
        e = p.expr()
        p.end()
        return Statement("SET", (word, e), line, f"{word} = {_listed(rest.split('=', 1)[1])}")
    name = _resolve(word, INSTRUCTIONS, col)
    if name in ("PAUSE", "COMMENT", "REMARK") or (
        name == "TYPE" and not rest.lstrip().startswith('"')
    ):
        return Statement(name, ("text",), line, f"{name} {rest.strip()}".rstrip())
    p = _Parser(_tokens(rest, rest_col))
    args = _ARGS[name](p) if name in _ARGS else ()
    p.end()
    target = p.last_int_col if name in ("GOTO", "IF", "IFSIG", "GRASP") else 0
    return Statement(name, args, line, f"{name} {_listed(rest)}".rstrip(), None, target)


def _listed(text: str) -> str:
    """The text as typed, stripped, in capitals outside strings."""
    out, quoted = [], False
    for ch in text.strip():
        quoted = (not quoted) if ch == '"' else quoted
        out.append(ch if quoted or ch == '"' else ch.upper())
    return "".join(out)


def _assign(p: _Parser) -> tuple:
    target = p.name("a name to assign")
    p.expect("=")
    return (target, p.expr())


def _loc_and(n: int) -> Callable[[_Parser], tuple]:
    def parse(p: _Parser) -> tuple:
        out = [p.expr()]
        for _ in range(n):
            p.expect(",", "a comma and an argument")
            out.append(p.expr())
        return tuple(out)

    return parse


def _channels(p: _Parser) -> tuple:
    out = [p.integer("a signal number")]
    while p.accept(","):
        out.append(p.integer("a signal number"))
    if any(c == 0 for c in out):
        raise _Syntax("argument", p.tok.col, "signal numbers are nonzero (negative: off)")
    return tuple(out)


def _if(p: _Parser) -> tuple:
    cond = p.expr()
    p.expect("THEN")
    if p.at_end():
        return (cond, None)  # an IF block
    return (cond, p.integer("a label after THEN"))


def _ifsig(p: _Parser) -> tuple:
    chans = _channels(p)
    p.expect("THEN")
    return (chans, p.integer("a label after THEN"))


def _react(always: bool) -> Callable[[_Parser], tuple]:
    def parse(p: _Parser) -> tuple:
        col = p.tok.col
        chan = p.integer("a signal number")
        if chan == 0:
            raise _Syntax("argument", col, "signal numbers are nonzero (negative: off)")
        p.expect(",", "a comma and a program name")
        prog = p.name("a program name", pp=False)
        flag = always and p.accept(",") and p.accept("ALWAYS")
        return (chan, prog, bool(flag))

    return parse


def _type(p: _Parser) -> tuple:
    if p.tok.kind != "str":
        return ("text",)  # VAL I: the rest of the line, as typed
    items: list[Any] = []
    while True:
        t = p.tok
        if t.kind == "str":
            p.take()
            items.append(t.text[1:-1])
        else:
            items.append(p.expr())
        if not p.accept(","):
            break
    p.end()
    return ("items", tuple(items))


def _prompt(p: _Parser) -> tuple:
    t = p.tok
    text = ""
    if t.kind == "str":
        p.take()
        text = t.text[1:-1]
        p.expect(",", "a comma and a name")
    names = [p.name("a name to read into", pp=False)]
    while p.accept(","):
        names.append(p.name("a name to read into", pp=False))
    return (text, tuple(names))


def _shift_stmt(p: _Parser) -> tuple:
    name = p.name("a location name", pp=False)
    p.expect("BY")
    return (name, *p.arguments(3))


def _frame(p: _Parser) -> tuple:
    name = p.name("a location name", pp=False)
    p.expect("=")
    args = [p.expr()]
    while p.accept(","):
        args.append(p.expr())
    if not 3 <= len(args) <= 4:
        raise _Syntax("argument", p.tok.col, "FRAME takes 3 or 4 locations")
    return (name, *args)


def _speed(p: _Parser) -> tuple:
    e = p.expr()
    return (e, p.accept("ALWAYS"))


def _drive(p: _Parser) -> tuple:
    j = p.expr()
    p.expect(",", "a comma and the change [deg]")
    change = p.expr()
    speed = p.expr() if p.accept(",") else None
    return (j, change, speed)


def _grasp(p: _Parser) -> tuple:
    e = p.expr()
    return (e, p.integer("a label") if p.accept(",") else None)


def _opt(p: _Parser) -> tuple:
    return (None,) if p.at_end() else (p.expr(),)


_ARGS: dict[str, Callable[[_Parser], tuple]] = {
    "MOVE": _loc_and(0), "MOVES": _loc_and(0), "MOVET": _loc_and(1), "MOVEST": _loc_and(1),
    "APPRO": _loc_and(1), "APPROS": _loc_and(1), "DEPART": _loc_and(0), "DEPARTS": _loc_and(0),
    "DRAW": lambda p: tuple(p.arguments(3)), "DRIVE": _drive,
    "OPEN": _opt, "OPENI": _opt, "CLOSE": _opt, "CLOSEI": _opt, "GRASP": _grasp,
    "SET": _assign, "SETI": _assign, "INVERSE": _assign, "HERE": lambda p: (p.name(),),
    "SHIFT": _shift_stmt, "FRAME": _frame, "TOOL": _opt,
    "BASE": lambda p: tuple(p.arguments(4)), "TYPEI": lambda p: (p.name(pp=False),),
    "GOTO": lambda p: (p.integer("a label"),), "IF": _if,
    "GOSUB": lambda p: (p.name("a program name", pp=False),),
    "SIGNAL": _channels, "IFSIG": _ifsig,
    "WAIT": lambda p: (_channels(p)[0],), "REACT": _react(True), "REACTI": _react(False),
    "IGNORE": lambda p: (_channels(p)[0],), "SPEED": _speed, "DELAY": _loc_and(0),
    "TYPE": _type, "PROMPT": _prompt,
}  # fmt: skip
_LINE = re.compile(r"^(\s*)(?:(\d+)\.(?=\s|$)\s*)?(?:(\d+)(?=\s)\s*)?(.*)$")


@dataclass
class _Routine:
    name: str
    statements: list[Statement]
    labels: dict[int, int]
    blocks: dict[int, int]  # IF block / ELSE -> where to go on false / from the true branch


def _compile(name: str, statements: list[Statement]) -> _Routine:
    labels: dict[int, int] = {}
    for k, s in enumerate(statements):
        if s.label is not None:
            if s.label in labels:
                raise ValSyntaxError(
                    MESSAGES["duplicate label"], line=s.line, column=1, instruction=s.text,
                    program=name, detail=f"label {s.label} is also on line "
                    f"{statements[labels[s.label]].line}",
                )  # fmt: skip
            labels[s.label] = k
    blocks: dict[int, int] = {}
    stack: list[list[int]] = []
    for k, s in enumerate(statements):
        if s.name == "IF" and s.args[1] is None:
            stack.append([k])
        elif s.name in ("ELSE", "END"):
            if not stack or (s.name == "ELSE" and len(stack[-1]) > 1):
                raise ValSyntaxError(
                    MESSAGES["block"], line=s.line, column=1, instruction=s.text, program=name,
                    detail=f"{s.name} with no IF ... THEN before it",
                )  # fmt: skip
            if s.name == "ELSE":
                stack[-1].append(k)
            else:
                opened = stack.pop()
                blocks[opened[0]] = (opened[1] if len(opened) > 1 else k) + 1
                if len(opened) > 1:
                    blocks[opened[1]] = k + 1
    if stack:
        s = statements[stack[-1][0]]
        raise ValSyntaxError(
            MESSAGES["block"], line=s.line, column=1, instruction=s.text, program=name,
            detail="an IF ... THEN block with no END",
        )  # fmt: skip
    for s in statements:
        target = s.args[-1] if s.name in ("GOTO", "IFSIG") else None
        if (s.name == "IF" and s.args[1] is not None) or s.name == "GRASP":
            target = s.args[1]
        if target is not None and target not in labels:
            raise ValSyntaxError(
                MESSAGES["label"], line=s.line, column=s.label_column, instruction=s.text,
                program=name, detail=f"no statement has label {target}",
            )  # fmt: skip
    return _Routine(name, statements, labels, blocks)


# ----------------------------------------------------------------------------- programs
@dataclass
class Program:
    """VAL programs as parsed: the first is the main one, the others its subroutines.

    No units of its own: the text's are VAL's (mm, deg, percent, s).

    Attributes:
        routines: {name: its statements}, in the order of the text.
    """

    routines: dict[str, _Routine]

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
    ) -> Run:
        """Run the main program on ``rig``: every motion checked whole, then sent and recorded.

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
            cycles: how many times to run the main program (-1: until HALT or max_steps).

        Returns:
            The :class:`Run`; an error stops it and is its ``.error``, not raised.
        """
        machine = _Machine(self.routines, rig, _Store.of(locations), inputs, answers, max_steps)
        machine.start(self.name, cycles)
        return machine.run()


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
    text, path = _text_of(text_or_path, "load", ".PG")
    if path is not None:
        name = re.sub(r"[^A-Z0-9.]", "", path.stem.upper()) or "MAIN"
    groups: list[tuple[str, list[Statement]]] = []
    current: list[Statement] | None = None
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = _strip_comment(raw).rstrip()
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
        current.append(_statement(line, lineno, groups[-1][0]))
    if not groups:
        raise BadInput("the VAL text has no program (no instruction in it)")
    routines: dict[str, _Routine] = {}
    for pname, stmts in groups:
        if pname in routines:
            raise BadInput(f"program {pname} is in the text twice")
        routines[pname] = _compile(pname, stmts)
    return Program(routines)


def _text_of(text_or_path: Any, what: str, suffix: str) -> tuple[str, Path | None]:
    """The text of a VAL file (a Path, or one word ending in ``suffix``) or the text itself."""
    if isinstance(text_or_path, str) and not isinstance(text_or_path, Path):
        word = text_or_path.strip()
        names_a_file = (
            "\n" not in word and word and not any(c.isspace() for c in word)
            and (word.upper().endswith(suffix) or Path(word).is_file())
        )  # fmt: skip
        if not names_a_file:
            return text_or_path, None
        text_or_path = Path(word)
    if not isinstance(text_or_path, Path):
        raise BadInput(f"{what} takes VAL text or a path, got {type(text_or_path).__name__}")
    try:
        return text_or_path.read_text(encoding="utf-8"), text_or_path
    except FileNotFoundError:
        raise BadInput(f"{what}: no file {text_or_path}") from None
    except UnicodeDecodeError as exc:
        raise BadInput(f"{what}: {text_or_path} is not text (byte {exc.start})") from None


def _statement(line: str, lineno: int, program: str | None) -> Statement:
    """Parse one listed line (``  3. 10 MOVE A``) with its step number and label."""
    m = _LINE.match(line)
    assert m is not None  # the pattern matches any line
    body = m.group(4)
    offset = m.start(4) + 1
    try:
        s = _parse_statement(body, lineno, offset)
    except _Syntax as exc:
        raise ValSyntaxError(
            MESSAGES[exc.key], line=lineno, column=exc.col, instruction=line.strip(),
            program=program, detail=exc.detail,
        ) from None  # fmt: skip
    label = int(m.group(3)) if m.group(3) else None
    return Statement(s.name, s.args, s.line, s.text, label, s.label_column)


# ----------------------------------------------------------------------------- location files
_LC_HEAD = f"{'':<10}" + "".join(
    f"{h:>10}" for h in ("X/JT1", "Y/JT2", "Z/JT3", "O/JT4", "A/JT5", "T/JT6")
)


def _cell(v: float, digits: int, width: int = 10) -> str:
    return f"{round(float(v), digits) + 0.0:{width}.{digits}f}"  # + 0.0: no "-0.000"


def _row(name: str, value: Loc | JntAng) -> str:
    digits = [3] * 6 if isinstance(value, JntAng) else [2, 2, 2, 3, 3, 3]
    return f"{name:<10}" + "".join(_cell(v, d) for v, d in zip(value, digits))


def write_locations(locations: Mapping[str, Loc | JntAng], path: str | Path | None = None) -> str:
    """The locations as LISTL prints them (a ``.LC`` file): X, Y, Z [mm] and angles [deg].

    X, Y, Z to 0.01 mm, angles to 0.001 deg; precision points are ``#NAME`` rows of joints
    [deg]. Written to ``path`` too, if given. :func:`read_locations` reads it back, to the
    digit printed.
    """
    rows = [_LC_HEAD] + [_row(n, v) for n, v in sorted(locations.items(), key=_lc_order)]
    text = "\n".join(rows) + "\n"
    if path is not None:
        Path(path).write_text(text, encoding="utf-8")
    return text


def _lc_order(item: tuple[str, Any]) -> tuple[bool, str]:
    return (item[0].startswith("#"), item[0])


def read_locations(text_or_path: Any) -> dict[str, Loc | JntAng]:
    """Read a ``.LC`` file (or its text) as :func:`write_locations` writes it: {name: value}.

    Locations are :class:`Loc` [mm, deg], ``#NAME`` rows :class:`JntAng` [deg].

    Raises:
        ValSyntaxError: a row that is not a name and six numbers, with its line.
    """
    text, _ = _text_of(text_or_path, "read_locations", ".LC")
    out: dict[str, Loc | JntAng] = {}
    for lineno, raw in enumerate(text.splitlines(), 1):
        s = raw.strip()
        if not s or s.upper().startswith("X/JT1"):
            continue
        parts = s.replace(",", " ").split()
        name = parts[0].upper()
        ok = re.fullmatch(r"#?[A-Z][A-Z0-9._]*", name) and len(parts) == 7
        try:
            vals = [float(v) for v in parts[1:]] if ok else []
        except ValueError:
            vals = []
        if not ok or not vals or not all(math.isfinite(v) for v in vals):
            raise ValSyntaxError(
                MESSAGES["argument"], line=lineno, column=1, instruction=s,
                detail="a location row is a name and six numbers",
            )  # fmt: skip
        out[name] = JntAng(*vals) if name.startswith("#") else Loc(*vals)
    return out


def format_where(loc: Loc, q_deg: JntAng, hand: float | None = None) -> str:
    """What WHERE prints: X Y Z [mm], O A T [deg] and the hand [mm], then JT1 ... JT6 [deg]."""
    h = _cell(hand, 2, 9) if hand is not None else f"{'-':>9}"
    top = "".join(f"{k:>9}" for k in ("X", "Y", "Z", "O", "A", "T", "HAND"))
    vals = "".join(_cell(v, d, 9) for v, d in zip(loc, (2, 2, 2, 3, 3, 3))) + h
    jt = "".join(f"{f'JT{k}':>9}" for k in range(1, 7))
    jv = "".join(_cell(v, 3, 9) for v in q_deg)
    return "\n".join((top, vals, jt, jv))


# ----------------------------------------------------------------------------- a run
@dataclass(frozen=True)
class Step:
    """One executed statement.

    Attributes:
        program: the program it is in.
        line: its line in the text (1-based).
        instruction: its text as listed.
        did: what it did, in a few words.
        t: [s] the run's clock when it started.
        trajectory: the path the arm followed (a :class:`~puma_head.motion.Trajectory`),
            or None.
    """

    program: str
    line: int
    instruction: str
    did: str
    t: float
    trajectory: motion.Trajectory | None = None


@dataclass
class _Store:
    """What VAL keeps between commands: locations, variables and programs."""

    locations: dict[str, Loc | JntAng] = field(default_factory=dict)
    values: dict[str, float] = field(default_factory=dict)
    programs: dict[str, _Routine] = field(default_factory=dict)

    @classmethod
    def of(cls, locations: Any) -> _Store:
        if locations is None:
            return cls()
        if isinstance(locations, (str, Path)):
            return cls(read_locations(locations))
        if not isinstance(locations, Mapping):
            raise BadInput(
                f"locations must be a mapping or a .LC path, got {type(locations).__name__}"
            )
        out: dict[str, Loc | JntAng] = {}
        for k, v in locations.items():
            name = str(k).upper()
            if name.startswith("#"):
                out[name] = v if isinstance(v, JntAng) else JntAng(*(float(x) for x in v))
            else:
                out[name] = v if isinstance(v, Loc) else Loc(*(float(x) for x in v))
        return cls(out)


class _Inputs:
    """The input signals: a callable of time, a schedule of events, or nothing."""

    def __init__(self, inputs: Any) -> None:
        self.fn: Callable[[float], Any] | None = None
        self.events: list[tuple[float, int, bool]] = []
        if inputs is None:
            return
        if callable(inputs):
            self.fn = inputs
            return
        try:
            ev = sorted((float(t), int(c), bool(on)) for t, c, on in inputs)
        except (TypeError, ValueError):
            raise BadInput(
                "inputs must be a callable of time [s] or (t [s], channel, on) events"
            ) from None
        if any(not math.isfinite(t) or c <= 0 for t, c, _ in ev):
            raise BadInput("input events need finite times and positive channel numbers")
        self.events = ev

    def state(self, chan: int, t: float) -> bool | None:
        if self.fn is not None:
            got = self.fn(t)
            if isinstance(got, Mapping):
                v = got.get(chan)
                return None if v is None else bool(v)
            return chan in set(got)
        last = None
        for te, c, on in self.events:
            if te > t:
                break
            if c == chan:
                last = on
        return last

    def times(self, chan: int, t0: float, t1: float) -> list[float]:
        """The times in (t0, t1] [s] at which ``chan`` may change, in order."""
        if self.fn is not None:
            n = max(1, math.ceil((t1 - t0) / INPUT_SAMPLE_S - 1e-9))
            return [t0 + (t1 - t0) * (k + 1) / n for k in range(n)]
        return [t for t, c, _ in self.events if c == chan and t0 < t <= t1]


@dataclass
class _Reaction:
    chan: int
    program: str
    immediate: bool
    last: bool
    line: int


class _Stop(Exception):
    """The executor stops: paused, halted, waiting for input."""

    def __init__(self, why: str) -> None:
        super().__init__(why)
        self.why = why


class Run:
    """What a :meth:`Program.run` did.

    Attributes:
        steps: every executed :class:`Step`, in order.
        output: the lines TYPE, TYPEI, PAUSE and PROMPT printed.
        locations: {name: :class:`Loc` [mm, deg] or :class:`JntAng` [deg]} after the run.
        values: {name: value} the real and integer variables after the run.
        signals: {channel: on} the output channels after the run.
        signal_log: ``(t [s], channel, on)`` for every output change (SIGNAL).
        hand: ``(t [s], Hand)`` for every hand change.
        error: None, or the first :class:`~puma_head.exceptions.ValError` (VAL's message,
            ``.line``); the instruction it names moved nothing.
        state: ``"done"``, ``"error"``, ``"paused"`` (PAUSE: :meth:`proceed` goes on) or
            ``"input"`` (PROMPT with no answer left).
    """

    def __init__(self, machine: _Machine) -> None:
        self._m = machine
        self.steps: list[Step] = machine.steps
        self.output: list[str] = machine.output
        self.locations = machine.store.locations
        self.values = machine.store.values
        self.signals: dict[int, bool] = machine.outputs
        self.signal_log: list[tuple[float, int, bool]] = machine.signal_log
        self.hand = machine.hand_log
        self.error: ValError | None = None
        self.state = "done"

    @property
    def duration(self) -> float:
        """[s] the time the arm spent moving, at VAL's timing of each motion."""
        return float(sum(t.duration for t in self.trajectories))

    @property
    def clock(self) -> float:
        """[s] the run's time: the motions plus DELAY and WAIT."""
        return self._m.t

    @property
    def trajectories(self) -> list[motion.Trajectory]:
        """Every path the arm followed, in order (the same ones the rig's history took)."""
        return [s.trajectory for s in self.steps if s.trajectory is not None]

    def proceed(self, answer: str | None = None) -> Run:
        """Go on after PAUSE (VAL's PROCEED), or after PROMPT with ``answer``; no units.

        ``answer`` is a line of numbers, as the terminal would take it. Returns this run,
        updated.
        """
        if self.state not in ("paused", "input"):
            raise BadInput(f"the run is {self.state}: only a paused run can proceed")
        if answer is not None:
            self._m.answers.append(str(answer))
        return self._m.run()

    def animate(self, viewer: Any, *, fps: float = 30.0) -> int:
        """Play every motion in a :class:`~puma_head.viz.Viewer` at real time [s].

        Each motion keeps VAL's timing at its SPEED. Returns the number of animation frames
        (``fps`` [1/s]).
        """
        if not self.trajectories:
            raise BadInput("the run moved nothing: there is no motion to play")
        return int(viewer.animate(self.trajectories, self._m.rig.head, fps=fps))

    def play(self, scene: Any, *, fps: float = 30.0, eye: str | None = None) -> list[Any]:
        """Play the motions through a :class:`~puma_head.sim.Scene` (MuJoCo), frame by frame.

        The arm follows each path at its own timing (VAL's servos hold it there) and the head
        is held by MuJoCo's position servos, stepped at ``fps`` [1/s] of motion time.

        Returns:
            With ``eye`` (``"left"`` or ``"right"``), that eye's rendered images (H, W, 3),
            one per frame; else the head's readings (3,) [rad] per frame.
        """
        if not self.trajectories:
            raise BadInput("the run moved nothing: there is no motion to play")
        head = self._m.rig.head
        out: list[Any] = []
        scene.set_state(self.trajectories[0].q[0], head)
        for traj in self.trajectories:
            times = np.append(np.arange(0.0, traj.duration, 1.0 / fps)[1:], traj.duration)
            last = 0.0
            for t in times:
                q = traj.at([t])[0][0]
                got = scene.step(q, head, max(t - last, 1e-6))
                last = t
                out.append(scene.render(eye) if eye else got)
        return out

    def summary(self) -> str:
        """One line: steps, motion time [s], the arm's Loc [mm, deg] and how the run ended."""
        end = self.error.message if self.error else self.state
        return (
            f"{len(self.steps)} steps, {len(self.trajectories)} motions, {self.duration:.3f} s "
            f"of motion; the arm at {self._m.rig.loc}; {end}"
        )

    def __repr__(self) -> str:
        return f"Run({self.summary()})"


# ----------------------------------------------------------------------------- the executor
_CONFIG_PAIRS = {"LEFTY": "RIGHTY", "RIGHTY": "LEFTY", "ABOVE": "BELOW", "BELOW": "ABOVE",
                 "FLIP": "NOFLIP", "NOFLIP": "FLIP"}  # fmt: skip


def _limit_stop(joint: str) -> str:
    """``*JOINT n LIMIT STOP*``, or ``*JOINT LIMIT STOP*`` when which joint is not known."""
    return MESSAGES["limit"].format(n=joint).replace("  ", " ")


def _message(exc: Exception) -> tuple[str, str]:
    """VAL's message and our detail for an error of the motion, rig or controller."""
    if isinstance(exc, ValError):
        return exc.message, exc.detail
    if isinstance(exc, ControllerRefused):  # a real controller's own words
        return exc.message, str(exc)
    if isinstance(exc, ControllerLost):
        return MESSAGES["lost"], str(exc)
    if isinstance(exc, ControllerOutOfSync):
        return MESSAGES["sync"], str(exc)
    if isinstance(exc, SelfCollision):
        return MESSAGES["collision"], str(exc)
    if isinstance(exc, OutsideLimits):
        joints = [j for j in exc.joints if re.fullmatch(r"j\d", j)]
        return _limit_stop(joints[0][1:] if joints else ""), str(exc)
    if isinstance(exc, Unreachable):
        if exc.reason == "outside joint limits":
            m = re.search(r"J(\d)", exc.detail)
            return _limit_stop(m.group(1) if m else ""), str(exc)
        key = {"configuration not available": "configuration",
               "configuration change": "straight", "self-collision": "collision"}.get(exc.reason, "reach")  # fmt: skip
        return MESSAGES[key], str(exc)
    if isinstance(exc, BadInput):
        return MESSAGES["value"], str(exc)
    return MESSAGES["controller"], f"{type(exc).__name__}: {exc}"


class _Machine:
    """Runs routines' statements on a rig: the call stack, the clock, signals, the hand."""

    def __init__(
        self,
        routines: Mapping[str, _Routine],
        rig: Rig,
        store: _Store,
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
        self.inputs = _Inputs(inputs)
        self.answers: list[str] = [str(a) for a in answers] if answers is not None else []
        self.max_steps = max_steps
        self.t = 0.0
        self.steps: list[Step] = []
        self.output: list[str] = []
        self.outputs: dict[int, bool] = {}
        self.signal_log: list[tuple[float, int, bool]] = []
        self.hand_log: list[tuple[float, Any]] = []
        self.reactions: dict[int, _Reaction] = {}
        self.config_words: dict[str, str] = {}  # "arm"/"elbow"/"wrist" -> word, pending
        self.speed_once: float | None = None
        self.speed_always = 100.0
        self.hand_next: tuple[str, float | None] | None = None
        self.stack: list[list[Any]] = []  # [routine, pc]
        self.cycles = 1
        self.main = ""
        self.result: Run = Run(self)
        self.executed = 0
        self.pending_input: tuple[str, tuple[str, ...]] | None = None

    # -- entry points
    def start(self, name: str, cycles: int = 1) -> None:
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
                if self.executed >= self.max_steps:
                    s = routine.statements[pc]
                    raise ValError(
                        MESSAGES["steps"], line=s.line, program=routine.name, instruction=s.text,
                        detail=f"{self.max_steps} statements executed (max_steps)",
                    )  # fmt: skip
                s = routine.statements[pc]
                frame[1] = pc + 1
                self.executed += 1
                try:
                    did, traj, t0 = self._execute(s, routine, frame)
                except _Stop:
                    raise
                except ValError as exc:
                    frame[1] = pc
                    raise ValError(exc.message, line=s.line, program=routine.name,
                                   instruction=s.text, detail=exc.detail) from exc  # fmt: skip
                except PumaHeadError as exc:
                    frame[1] = pc
                    msg, detail = _message(exc)
                    raise ValError(msg, line=s.line, program=routine.name, instruction=s.text,
                                   detail=detail) from exc  # fmt: skip
                self.steps.append(Step(routine.name, s.line, s.text, did, t0, traj))
                self._react()
        except _Stop as stop:
            r.state = stop.why
            return r
        except ValError as exc:
            r.error, r.state = exc, "error"
            self.stack = []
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
                "INT": lambda: float(math.trunc(x[0])), "MAX": lambda: max(x), "MIN": lambda: min(x),
            }[f]()  # fmt: skip
        except ValueError:
            raise ValError(MESSAGES["value"], detail=f"{f} of {x} is undefined") from None
        return float(out)

    def assign(self, name: str, v: Any) -> None:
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

    def _react(self) -> None:
        for chan, r in list(self.reactions.items()):
            now = self._signal(abs(chan))
            if now != r.last:
                r.last = now
                if now == (chan > 0):
                    self._trigger(chan, r)
                    return

    def _trigger(self, chan: int, r: _Reaction) -> None:
        del self.reactions[chan]
        what = f"{'REACTI' if r.immediate else 'REACT'} {chan}, {r.program}"
        self.steps.append(Step(r.program, r.line, what, f"signal {chan}: call {r.program}", self.t))
        self._gosub(r.program)

    def _gosub(self, name: str) -> None:
        if name not in self.routines:
            raise ValError(MESSAGES["program"], detail=f"no program {name} is loaded")
        if len(self.stack) >= MAX_DEPTH:
            raise ValError(MESSAGES["nesting"], detail=f"more than {MAX_DEPTH} levels")
        self.stack.append([self.routines[name], 0])

    def _first_trigger(self, traj: motion.Trajectory) -> tuple[float, int, _Reaction] | None:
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
        once = self.speed_once if self.speed_once is not None else self.speed_always
        self.speed_once = None
        return min(100.0, self.rig.speed * once / 100.0 * factor / 100.0)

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

    # -- one statement
    def _execute(self, s: Statement, routine: _Routine, frame: list[Any]) -> tuple[str, Any, float]:
        t0, n, a = self.t, s.name, s.args
        store = self.store
        if n in _MOTIONS:
            did, traj = self._motion(s)
            return did, traj, t0
        did = ""
        if n in ("OPEN", "CLOSE"):
            mm = None if a[0] is None else self._number(a[0])
            self.hand_next = ("open" if n == "OPEN" else "closed", mm)
            did = f"hand {self.hand_next[0]} at the next motion"
        elif n in ("OPENI", "CLOSEI", "RELAX"):
            mm = None if not a or a[0] is None else self._number(a[0])
            self._hand({"OPENI": "open", "CLOSEI": "closed", "RELAX": "relaxed"}[n], mm)
            did = f"hand {self.rig.hand.state}"
        elif n == "GRASP":
            least = self._number(a[0])
            self._hand("closed", 0.0)  # nothing is held: the fingers close fully
            if a[1] is not None and 0.0 < least:
                frame[1] = routine.labels[a[1]]
                did = f"closed to 0 mm < {least:g} mm: to {a[1]}"
            else:
                did = "closed"
        elif n in _CONFIG_PAIRS:
            kind = {"LEFTY": "arm", "RIGHTY": "arm", "ABOVE": "elbow", "BELOW": "elbow"}.get(
                n, "wrist"
            )
            self.config_words[kind] = n
            did = f"{n} at the next joint motion"
        elif n == "SET":
            self.assign(a[0], self.value(a[1]))
            did = f"{a[0]} set"
        elif n == "SETI":
            v = self._number(a[1])
            iv = math.trunc(v)
            if not INT_RANGE[0] <= iv <= INT_RANGE[1]:
                raise ValError(
                    MESSAGES["value"], detail=f"{iv} is outside VAL's integers {INT_RANGE}"
                )
            if a[0].startswith("#"):
                raise ValError(MESSAGES["value"], detail="an integer's name has no #")
            store.locations.pop(a[0], None)
            store.values[a[0]] = float(iv)
            did = f"{a[0]} = {iv}"
        elif n == "TYPEI":
            v = self._number(("var", a[0]))
            self.output.append(f"{a[0]} = {math.trunc(v)}")
            did = "typed"
        elif n == "HERE":
            self.here(a[0])
            did = f"{a[0]} = here"
        elif n == "SHIFT":
            T = self._transform(("var", a[0])).copy()
            T[:3, 3] += [self._number(x, 0.0) for x in a[1:4]]
            store.locations[a[0]] = loc_from_matrix(T)
            did = f"{a[0]} shifted"
        elif n == "INVERSE":
            if a[0].startswith("#"):
                raise ValError(MESSAGES["value"], detail="a precision point has no inverse")
            store.locations[a[0]] = loc_from_matrix(invert(self._transform(a[1])))
            store.values.pop(a[0], None)
            did = f"{a[0]} set"
        elif n == "FRAME":
            store.locations[a[0]] = loc_from_matrix(_frame_of(*(self._transform(x) for x in a[1:])))
            store.values.pop(a[0], None)
            did = f"{a[0]} set"
        elif n == "TOOL":
            tool = NULLTOOL if a[0] is None else loc_from_matrix(self._transform(a[0]))
            self.rig.set_tool(tool)
            did = f"TOOL = {tool}"
        elif n == "BASE":
            vals = [self._number(x, 0.0) for x in a]
            self.rig.set_base(*vals)
            did = "BASE set"
        elif n == "GOTO":
            frame[1] = routine.labels[a[0]]
            did = f"to {a[0]}"
        elif n == "IF":
            true = self._number(a[0]) != 0.0
            if a[1] is not None:
                if true:
                    frame[1] = routine.labels[a[1]]
            elif not true:
                frame[1] = routine.blocks[frame[1] - 1]
            did = "true" if true else "false"
        elif n == "ELSE":
            frame[1] = routine.blocks[frame[1] - 1]
        elif n == "GOSUB":
            self._gosub(a[0])
            did = f"call {a[0]}"
        elif n == "RETURN":
            self.stack.pop()
            if not self.stack:
                self.stack.append([routine, len(routine.statements)])  # the main's end
            did = "return"
        elif n in ("STOP", "HALT"):
            if n == "HALT":
                self.cycles = 1
            self.stack = [[self.routines[self.main], len(self.routines[self.main].statements)]]
            did = n.lower()
        elif n == "PAUSE":
            text = _free_text(s)
            if text:
                self.output.append(text)
            self.steps.append(Step(routine.name, s.line, s.text, "paused", t0))
            raise _Stop("paused")
        elif n == "DELAY":
            d = self._number(a[0])
            if d < 0:
                raise ValError(MESSAGES["value"], detail=f"DELAY takes seconds >= 0, got {d:g}")
            self.t += d
            did = f"waited {d:g} s"
        elif n == "SIGNAL":
            for c in a:
                self.outputs[abs(c)] = c > 0
                self.signal_log.append((self.t, abs(c), c > 0))
            did = "signals set"
        elif n == "IFSIG":
            if all(self._signal(abs(c)) == (c > 0) for c in a[0]):
                frame[1] = routine.labels[a[1]]
                did = f"to {a[1]}"
        elif n == "WAIT":
            did = self._wait(a[0])
        elif n in ("REACT", "REACTI"):
            if a[1] not in self.routines:
                raise ValError(MESSAGES["program"], detail=f"no program {a[1]} is loaded")
            self.reactions[a[0]] = _Reaction(
                a[0], a[1], n == "REACTI", self._signal(abs(a[0])), s.line
            )
            did = f"watching {a[0]}"
        elif n == "IGNORE":
            for key in (a[0], -a[0]):
                self.reactions.pop(key, None)
            did = f"ignoring {abs(a[0])}"
        elif n == "SPEED":
            v = self._number(a[0])
            if not 0.0 < v <= 100.0:
                raise ValError(MESSAGES["value"], detail=f"SPEED is in (0, 100] percent, got {v:g}")
            if a[1]:
                self.speed_always, self.speed_once = v, None
            else:
                self.speed_once = v
            did = f"speed {v:g}" + (" always" if a[1] else "")
        elif n == "TYPE":
            self.output.append(self._typed(s))
            did = "typed"
        elif n == "PROMPT":
            did = self._prompt(s, routine, frame)
        return did, None, t0

    def here(self, name: str) -> None:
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

    def _prompt(self, s: Statement, routine: _Routine, frame: list[Any]) -> str:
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
            self.inputs.times(c, self.t, t_end) if self.inputs.fn is None else _steps(self.t, t_end)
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


def _steps(t0: float, t1: float) -> Iterator[float]:
    k = 1
    while t0 + k * INPUT_SAMPLE_S <= t1 + 1e-12:
        yield t0 + k * INPUT_SAMPLE_S
        k += 1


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


# ----------------------------------------------------------------------------- the monitor
#: Typed at the monitor, a command or a DO instruction that moves the arm is taken only when
#: spelled in full: the sources allow abbreviation (a unique prefix) without saying whether
#: a motion may be abbreviated, and a unique prefix is one typo from another word ("READ
#: ASSEMBLY1" was READY, and the arm moved). docs/val.md writes this choice down.
MOVES_THE_ARM = frozenset(n for n, i in INSTRUCTIONS.items() if i.group == "motion") | {"READY"}


def _monitor_word(text: str) -> tuple[str, str]:
    """(the command's full name, the rest of the line) of a typed monitor line.

    Raises:
        _Syntax: an unknown or ambiguous command, one that moves the arm given as an
            abbreviation, or text after a command that takes none; DO's instruction is
            checked the same way.
    """
    word, _, rest = text.partition(" ")
    typed = word.upper()
    name = _resolve(typed, MONITOR_COMMANDS, 1)
    rest = rest.strip()
    if name in MOVES_THE_ARM and typed != name:
        raise _Syntax(
            "unknown", 1, f"{typed} would be {name}, which moves the arm: type it in full"
        )
    if MONITOR_COMMANDS[name].syntax == name and rest:
        raise _Syntax("argument", len(word) + 2, f"{name} takes nothing after it, got {rest!r}")
    if name == "DO" and rest:
        inner = rest.partition(" ")[0].upper()
        try:
            full = _resolve(inner, INSTRUCTIONS, len(word) + 2)
        except _Syntax:  # not an instruction: the statement's own parse says so
            full = inner
        if full in MOVES_THE_ARM and inner != full:
            raise _Syntax(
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
    text = _strip_comment(line).strip()
    word, _, rest = text.partition(" ")
    try:
        name, _ = _monitor_word(text)
    except _Syntax as exc:
        raise ValSyntaxError(MESSAGES[exc.key], line=1, column=exc.col, instruction=text,
                             detail=exc.detail) from None  # fmt: skip
    if name != "DO":
        return name, None
    offset = len(word) + 1 + (len(rest) - len(rest.lstrip()))
    try:
        return name, _parse_statement(rest.strip(), 1, offset + 1)
    except _Syntax as exc:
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

    Attributes:
        locations: {name: :class:`Loc` [mm, deg] or :class:`JntAng` [deg]}.
        values: {name: value} real and integer variables.
        programs: {name: its statements}.
        last_run: the :class:`Run` of the last EXECUTE or DO, or None.
    """

    prompt = "."

    def __init__(self, rig: Rig, *, directory: str | Path = ".", max_steps: int = 100_000) -> None:
        if not isinstance(rig, Rig):
            raise BadInput(f"Monitor drives a Rig, got {type(rig).__name__}")
        self.rig = rig
        self.directory = Path(directory)
        self.max_steps = max_steps
        self._mem = _Store()
        self.locations = self._mem.locations
        self.values = self._mem.values
        self.programs = self._mem.programs
        self.last_run: Run | None = None
        self._pending: Callable[[str], str] | None = None
        self._machine: _Machine | None = None

    def execute(self, line: str) -> str:
        """Run one monitor line; return the terminal's text for it ('' when VAL prints nothing).

        Errors are printed, as VAL prints them (``*LOCATION OUT OF RANGE*``), not raised.
        """
        if not isinstance(line, str):
            raise BadInput(f"execute takes a line of text, got {type(line).__name__}")
        if self._pending is not None:
            pending, self._pending = self._pending, None
            return pending(line)
        text = _strip_comment(line).strip()
        if not text:
            return ""
        try:
            return self._command(text)
        except ValError as exc:
            return _printed(exc)
        except _Syntax as exc:
            return MESSAGES[exc.key] + (f" ({exc.detail})" if exc.detail else "")
        except PumaHeadError as exc:
            return _message(exc)[0]
        except OSError as exc:  # STORE or LOAD: a file that cannot be written or read
            return f"{MESSAGES['file error']} ({exc.strerror}: {exc.filename})"

    def _command(self, text: str) -> str:
        word = text.partition(" ")[0].upper()
        if word in INSTRUCTIONS and word not in MONITOR_COMMANDS:
            raise ValError(MESSAGES["unknown"], detail=f"a program instruction: DO {text}")
        cmd, rest = _monitor_word(text)  # refused here, before anything runs
        handler = getattr(self, "_" + cmd.lower())
        return str(handler(rest))

    # -- commands
    def _do(self, rest: str) -> str:
        s = _statement(rest, 1, None)
        if s.name in ("GOTO", "IF", "IFSIG", "ELSE", "END", "RETURN", "GRASP") and (
            s.name != "GRASP" or s.args[1] is not None
        ):
            raise ValError(MESSAGES["argument"], detail=f"{s.name} has no place in DO")
        routine = _Routine("DO", [s], {}, {})
        m = self._new_machine({**self.programs, "DO": routine})
        m.start("DO")
        return self._finish(m.run())

    def _new_machine(self, routines: Mapping[str, _Routine]) -> _Machine:
        m = _Machine(routines, self.rig, self._mem, None, None, self.max_steps)
        if self._machine is not None:  # SPEED ALWAYS and the hand's next action carry over
            m.speed_always, m.hand_next = self._machine.speed_always, self._machine.hand_next
            m.config_words = self._machine.config_words
        self._machine = m
        return m

    def _finish(self, run: Run) -> str:
        self.last_run = run
        out = list(run.output)
        if run.state == "error" and run.error is not None:
            out.append(_printed(run.error))
        elif run.state == "paused":
            out.append("PAUSED (PROCEED to go on)")
        elif run.state == "input":
            self._pending = self._answer
        return "\n".join(out)

    def _answer(self, line: str) -> str:
        run = self.last_run
        assert run is not None
        before = len(run.output)
        run.proceed(line)
        got = self._finish(run)
        return "\n".join(got.splitlines()[before:]) if got else ""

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
        out = self._finish(m.run())
        if self.last_run is not None and self.last_run.state == "done":
            out = "\n".join([*([out] if out else []), "PROGRAM COMPLETED"])
        return out

    def _proceed(self, rest: str) -> str:
        run = self.last_run
        if run is None or run.state != "paused":
            raise ValError(MESSAGES["program"], detail="no program is paused")
        before = len(run.output)
        run.proceed()
        text = self._finish(run)
        lines = text.splitlines()[before:]
        if run.state == "done":
            lines.append("PROGRAM COMPLETED")
        return "\n".join(lines)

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
            s = _statement(f"SET {name} = {source}", 1, None)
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
        name = rest.strip().upper()
        if not re.fullmatch(r"[A-Z][A-Z0-9._]*", name):
            raise ValError(MESSAGES["argument"], detail="EDIT takes a program name")
        lines = [s for s in self.programs[name].statements] if name in self.programs else []

        def more(line: str) -> str:
            if line.strip().upper() == "E":
                try:
                    self.programs[name] = _compile(name, lines)
                except ValSyntaxError as exc:
                    return _printed(exc)
                return ""
            if line.strip():
                try:
                    s = _statement(line, len(lines) + 1, name)
                    lines.append(s)
                except ValSyntaxError as exc:
                    self._pending = more
                    return f"{_printed(exc)}\n{len(lines) + 1:>4}. "
            self._pending = more
            return f"{len(lines) + 1:>4}. "

        self._pending = more
        return f".PROGRAM {name}\n{len(lines) + 1:>4}. "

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
        if locations and self.locations:
            wanted = names if not programs and names else list(self.locations)
            missing = [n for n in wanted if n not in self.locations]
            if missing:
                raise ValError(MESSAGES["undefined"], detail=f"no location {', '.join(missing)}")
            chosen = {n: self.locations[n] for n in wanted}
            path = stem.with_suffix(".LC")
            write_locations(chosen, path)
            written.append(path.name)
        return "STORED " + ", ".join(written) if written else "NOTHING TO STORE"

    def _store(self, rest: str) -> str:
        return self._store_(rest, True, True)

    def _storep(self, rest: str) -> str:
        return self._store_(rest, True, False)

    def _storel(self, rest: str) -> str:
        return self._store_(rest, False, True)

    def _load(self, rest: str) -> str:
        stem, _ = self._file(rest)
        out = []
        pg, lc = stem.with_suffix(".PG"), stem.with_suffix(".LC")
        if not pg.exists() and not lc.exists():
            raise ValError(MESSAGES["file"], detail=f"neither {pg} nor {lc}")
        if pg.exists():
            prog = load(pg)
            self.programs.update(prog.routines)
            out += [f".PROGRAM {n}" for n in prog.names]
        if lc.exists():
            got = read_locations(lc)
            self.locations.update(got)
            out.append(f"{len(got)} LOCATIONS")
        return "\n".join(out)

    def _speed(self, rest: str) -> str:
        try:
            self.rig.speed = float(rest)
        except (ValueError, BadInput):
            raise ValError(
                MESSAGES["value"], detail=f"SPEED takes a percent in (0, 100], got {rest!r}"
            ) from None
        return ""

    def _tool(self, rest: str) -> str:
        return self._do(f"TOOL {rest}".strip())

    def _base(self, rest: str) -> str:
        return self._do(f"BASE {rest}".strip())

    def _ready(self, rest: str) -> str:
        return self._do("READY")

    def _zero(self, rest: str) -> str:
        def confirm(line: str) -> str:
            if line.strip().upper().startswith("Y"):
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
            f"{prog:<10}{state:<10}{self.rig.speed:8.2f}{cycles:>13}{step:>6}"
        )


def _printed(exc: ValError) -> str:
    """How the terminal shows an error: VAL's message, then where (if in a program)."""
    where = ""
    if exc.line is not None and exc.program not in (None, "DO"):
        where = f"\n{exc.program} line {exc.line}: {exc.instruction}"
    return exc.message + where
