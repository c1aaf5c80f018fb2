"""What every ``puma-head`` command shares: the parser's set-up, reading numbers and files.

Degrees and mm in, text or JSON out; every error is one line on stderr.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import io
import json
import math
import re
import signal
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..exceptions import BadInput, PumaHeadError


class CliError(PumaHeadError):
    """A command-line usage error."""


def six(values: list[str] | None, name: str) -> list[float] | None:
    """Six numbers from the command line (a Loc X Y Z O A T [mm, deg], or TRANS(...)), or None."""
    if values is None:
        return None
    text = " ".join(values)
    from ..records import Loc

    return list(Loc.parse(text)) if "(" in text or len(values) == 1 else floats(values, 6, name)


def floats(values: list[str], n: int, name: str) -> list[float]:
    """``n`` numbers from the command line, as floats (their units are the option's)."""
    try:
        out = [float(v) for v in values]
    except ValueError:
        raise CliError(f"{name} takes {n} numbers, got {' '.join(values)!r}") from None
    if len(out) != n:
        raise CliError(f"{name} takes {n} numbers, got {len(out)}")
    if not all(math.isfinite(v) for v in out):
        raise CliError(f"{name} must be finite numbers, got {' '.join(values)}")
    return out


def read_text(path: str) -> str:
    """The text of a file (or stdin for '-'), UTF-8 with or without a BOM (as Excel writes)."""
    data = sys.stdin.buffer.read() if path == "-" else Path(path).read_bytes()
    name = "stdin" if path == "-" else path
    if b"\x00" in data:
        raise CliError(
            f"{name}: a binary file, not CSV or JSON lines (byte {data.index(0)} is NUL)"
        )
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise CliError(
            f"{name}: not UTF-8 text (byte {exc.start} is 0x{data[exc.start]:02x}); "
            "give CSV or JSON lines"
        ) from None


def is_number(field: str) -> bool:
    """Whether a CSV field is a number (a header's fields are not); no units."""
    try:
        float(field)
    except ValueError:
        return False
    return True


def split_fields(s: str) -> list[str]:
    """A line's fields: comma-, semicolon- (European Excel) or blank-separated."""
    for sep in (",", ";"):
        if sep in s:
            return [v.strip() for v in next(csv.reader(io.StringIO(s), delimiter=sep))]
    return s.split()


def read_rows(path: str) -> np.ndarray:
    """Rows of numbers from a CSV or JSON-lines file, or '-' for stdin.

    A first line is a header only if none of its fields is a number; any other line that is
    not a row of finite numbers is an error naming its line. No row is ever dropped.
    """
    from ..records import Loc

    text = read_text(path)
    name = "stdin" if path == "-" else path
    rows: list[list[float]] = []
    lines: list[int] = []  # each row's line in the file
    header = False
    for lineno, line in enumerate(text.splitlines(), 1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        where = f"{name}:{lineno}"
        if s.startswith("[") or s.startswith("{"):
            try:
                obj = json.loads(s)
                if isinstance(obj, dict):
                    obj = list(obj.values())
                vals = [float(v) for v in np.ravel(np.asarray(obj, dtype=object))]
            except (ValueError, TypeError, json.JSONDecodeError) as exc:
                raise CliError(f"{where}: not a JSON row of numbers ({exc}): {s[:60]!r}") from None
        elif "TRANS" in s.upper() or "PPOINT" in s.upper():
            try:
                vals = list(Loc.parse(re.sub(r"#?PPOINT", "", s, flags=re.IGNORECASE)))
            except BadInput as exc:
                raise CliError(f"{where}: {exc}") from None
        else:
            fields = [v for v in split_fields(s) if v]
            bad = [v for v in fields if not is_number(v)]
            if bad:
                if not rows and not header and len(bad) == len(fields):
                    header = True  # a header: no field of it is a number
                    continue
                raise CliError(
                    f"{where}: not a row of numbers: {s[:60]!r} ({bad[0][:20]!r} is not a number)"
                )
            vals = [float(v) for v in fields]
        if not all(math.isfinite(v) for v in vals):
            raise CliError(f"{where}: numbers must be finite, got {s[:60]!r}")
        rows.append(vals)
        lines.append(lineno)
    if not rows:
        raise CliError(f"{name}: a header but no rows" if header else f"{name}: no rows")
    odd = next((k for k, r in enumerate(rows) if len(r) != len(rows[0])), None)
    if odd is not None:
        raise CliError(
            f"{name}:{lines[odd]}: {len(rows[odd])} numbers, where the rows before it have "
            f"{len(rows[0])} (line {lines[0]})"
        )
    return np.array(rows)


def batch(path: str | None, values: list[str] | None, n: int, row: str, one: str) -> np.ndarray:
    """(N, n) rows from --input PATH, or the one row given on the command line."""
    if path and values:
        raise CliError(f"give {one} or --input FILE, not both")
    if path:
        rows = read_rows(path)
        if rows.shape[1] != n:
            raise CliError(f"{path}: rows must be {row}, got {rows.shape[1]} numbers")
        return rows
    if values:
        return np.array([floats(values, n, one)])
    raise CliError(f"give {one} or --input FILE")


def robot_of(a: argparse.Namespace, **kw: Any) -> Any:
    """The command's Robot: its --arm, and its --head-config where it takes one."""
    from ..model import Robot

    return Robot(a.arm, head_config=getattr(a, "head_config", None) or None, **kw)


def q_of(a: argparse.Namespace) -> np.ndarray:
    """(6,) [rad] the arm joints of ``--joints`` [deg]."""
    return np.radians(floats(a.joints, 6, "--joints"))


def head_of(a: argparse.Namespace) -> np.ndarray:
    """(3,) [rad] the head readings of ``--head`` [deg] (zeros without it)."""
    head = getattr(a, "head", None)  # aim has no --head
    return np.radians(floats(head, 3, "--head")) if head else np.zeros(3)


def state_of(a: argparse.Namespace, robot: Any) -> tuple[np.ndarray, np.ndarray]:
    """--joints and --head [deg] as radians, refused outside the limits unless --no-limits."""
    from ..exceptions import OutsideLimits

    q, head = q_of(a), head_of(a)
    if not getattr(a, "no_limits", False):
        try:
            robot.check_limits(q, head)
        except OutsideLimits as exc:
            raise OutsideLimits(
                f"{exc} (VAL refuses it; --no-limits allows it)", exc.joints, joint=exc.joint
            ) from None
    return q, head


def num(v: float, digits: int = 3) -> str:
    """A number to ``digits`` decimals, never "-0.000"."""
    return f"{round(float(v), digits) + 0.0:.{digits}f}"


def fmt_row(vals: Any, digits: int = 3) -> str:
    """Numbers as one printed row, two spaces apart (their units are theirs)."""
    return "  ".join(num(v, digits) for v in vals)


@contextlib.contextmanager
def stopped_by_signals() -> Any:
    """SIGTERM and SIGHUP end a serving command as Ctrl-C does, its cleanup run."""

    def stop(signum: int, _frame: Any) -> None:
        raise SystemExit(128 + signum)

    handlers = {s: signal.signal(s, stop) for s in (signal.SIGTERM, signal.SIGHUP)}
    try:
        yield
    finally:
        for s, h in handlers.items():
            signal.signal(s, h)


def serve(seconds: float) -> None:
    """Wait ``seconds`` [s] (0: until Ctrl-C or a signal) while a server runs."""
    end = time.monotonic() + seconds if seconds else math.inf
    while time.monotonic() < end:
        time.sleep(0.1)


def serving(server: Any, banner: str, seconds: float) -> None:
    """Print ``banner``, serve ``seconds`` [s] (0: until Ctrl-C or a signal), close ``server``."""
    with stopped_by_signals():
        try:
            print(banner, flush=True)
            serve(seconds)
        finally:
            server.close()


def pairs(values: list[str]) -> list[tuple[str, float]]:
    """NAME=VALUE pairs (``--fix``) as (name, value); the values in the names' units."""
    out = []
    for v in values:
        name, _, num = v.partition("=")
        try:
            out.append((name, float(num)))
        except ValueError:
            raise CliError(f"--fix takes NAME=VALUE, got {v!r}") from None
    return out


def version() -> str:
    """The package's version (no units)."""
    from .. import __version__

    return __version__


class ParseError(CliError):
    """A command line argparse refused, with the program it was for."""

    def __init__(self, prog: str, message: str) -> None:
        super().__init__(message)
        self.prog = prog


class Parser(argparse.ArgumentParser):
    """argparse, with negative numbers in exponent form taken as numbers."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        # argparse's own pattern misses exponents: "-6.1e-17" would be taken for an option
        self._negative_number_matcher = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")

    def error(self, message: str) -> None:  # type: ignore[override]
        """Raise ParseError: main prints one line and exits 2."""
        raise ParseError(self.prog, message)


def emit(result: Any, as_json: bool) -> None:
    """Print a command's result: text as it is, else JSON (no units of its own)."""
    if result is None:
        return
    if as_json:
        print(json.dumps(result, default=json_default, indent=2))
    elif isinstance(result, str):
        print(result)
    else:
        print(json.dumps(result, default=json_default, indent=2))


def json_default(o: Any) -> Any:
    """NumPy arrays and scalars for json.dumps (no units of its own)."""
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.floating | np.integer | np.bool_):
        return o.item()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


class Registry:
    """The parser's commands as the groups add them, and the options they share.

    Each command gets ``--arm``, ``--json`` and its example; ``--joints`` and the head's
    options are in degrees.

    Args:
        sub: the ``puma-head`` parser's subparsers.
        examples: {command: its example line(s)}, shown in its --help.
    """

    def __init__(self, sub: Any, examples: dict[str, str]) -> None:
        self.sub, self.examples = sub, examples

    def add(self, name: str, help_: str, arm: str = "puma560") -> argparse.ArgumentParser:
        """A command's parser, with ``--arm`` (default ``arm``) and ``--json``."""
        sp = self.sub.add_parser(
            name,
            help=help_,
            description=help_,
            epilog="example:\n  " + self.examples[name],
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        sp.add_argument(
            "--arm",
            default=arm,
            choices=("puma560", "puma761"),
            help=f"the arm preset (default {arm})",
        )
        sp.add_argument("--json", action="store_true", help="machine-readable output")
        return sp

    def joints(self, sp: argparse.ArgumentParser, required: bool = True) -> None:
        """``--joints`` j1..j6 [deg] and ``--no-limits``."""
        sp.add_argument(
            "--joints",
            nargs=6,
            metavar="J",
            required=required,
            default=None if required else ["0"] * 6,
            help="arm joints j1..j6 [deg]",
        )
        sp.add_argument(
            "--no-limits",
            action="store_true",
            help="allow joint and head angles outside the limits (VAL would refuse them)",
        )

    def head(self, sp: argparse.ArgumentParser, angles: bool = True) -> None:
        """``--head`` readings [deg] (with ``angles``) and ``--head-config``."""
        if angles:
            sp.add_argument(
                "--head",
                nargs=3,
                metavar=("ALT", "AZL", "AZR"),
                help="head encoder readings: altitude and azimuths [deg] (default 0 0 0)",
            )
        sp.add_argument(
            "--head-config",
            metavar="YAML",
            help="a calibrated head (puma-head calibrate --out): its geometry, cameras, zeros",
        )
