"""VAL's files and printed forms: ``.LC`` location files, LISTL's rows and WHERE's table.

Locations are X, Y, Z [mm] and O, A, T [deg] to VAL's printed digits (0.01 mm, 0.001 deg);
precision points are ``#NAME`` rows of joints [deg].
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..exceptions import BadInput, ValError, ValSyntaxError
from ..records import JntAng, Loc
from .grammar import MESSAGES

__all__ = [
    "as_printed",
    "format_where",
    "printed",
    "read_locations",
    "text_of",
    "write_locations",
]


def text_of(text_or_path: Any, what: str, suffix: str) -> tuple[str, Path | None]:
    """The text of a VAL file (a Path, or one word ending in ``suffix``) or the text itself.

    No units: a file's text. Returns (the text, the path or None).

    Raises:
        BadInput: not text or a path, a missing file, or one that is not text.
    """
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


# ----------------------------------------------------------------------------- location files
_LC_HEAD = f"{'':<10}" + "".join(
    f"{h:>10}" for h in ("X/JT1", "Y/JT2", "Z/JT3", "O/JT4", "A/JT5", "T/JT6")
)


def _cell(v: float, digits: int, width: int = 10) -> str:
    return f"{round(float(v), digits) + 0.0:{width}.{digits}f}"  # + 0.0: no "-0.000"


def _digits(value: Loc | JntAng) -> tuple[int, ...]:
    return (3,) * 6 if isinstance(value, JntAng) else (2, 2, 2, 3, 3, 3)


def as_printed(value: Loc | JntAng) -> tuple[float, ...]:
    """A location's six values to the digits LISTL prints and a ``.LC`` file keeps.

    X, Y, Z to 0.01 mm and angles to 0.001 deg (a precision point's joints to 0.001 deg).
    """
    return tuple(round(float(v), d) + 0.0 for v, d in zip(value, _digits(value)))


def _row(name: str, value: Loc | JntAng) -> str:
    return f"{name:<10}" + "".join(_cell(v, d) for v, d in zip(value, _digits(value)))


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
    text, _ = text_of(text_or_path, "read_locations", ".LC")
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


def printed(exc: ValError) -> str:
    """How the terminal shows an error: VAL's message, then where (if in a program); no units."""
    where = ""
    if exc.program not in (None, "DO") and (exc.step or exc.line) is not None:
        at = f"step {exc.step}" if exc.step is not None else f"line {exc.line}"
        where = f"\n{exc.program} {at}: {exc.instruction}"
    return exc.message + where
