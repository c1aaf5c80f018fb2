"""The ``puma-head`` command line: degrees and mm in, text or JSON out.

Every error is one line on stderr and a nonzero exit, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from .exceptions import PumaHeadError

EXAMPLES = {
    "urdf": "puma-head urdf --arm puma761 --out urdf/",
    "demo": "puma-head demo --out out",
}


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="puma-head",
        description="The Rochester Puma and two-camera head (TR 259). Degrees and mm.",
    )
    sub = p.add_subparsers(dest="cmd", required=True)

    def add(name: str, help_: str) -> argparse.ArgumentParser:
        sp = sub.add_parser(
            name,
            help=help_,
            description=help_,
            epilog="example:\n  " + EXAMPLES[name],
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        sp.add_argument("--arm", default="puma560", choices=("puma560", "puma761"))
        sp.add_argument("--json", action="store_true", help="machine-readable output")
        return sp

    sp = add("urdf", "write the generated URDF of an arm preset (or all, or the head alone)")
    sp.add_argument("--out", default="-", help="a folder, or - for stdout")
    sp.add_argument("--all", action="store_true", help="every preset and the head alone")
    sp.add_argument("--head-only", action="store_true", help="the head alone, rooted at flange")

    sp = add("demo", "the main job: the Figure 1 state, frames, aiming and stereo")
    sp.add_argument("--out", default="out", help="folder for scene.html and stereo_noise.png")
    return p


def _cmd_urdf(a: argparse.Namespace) -> Any:
    from . import description

    jobs: list[tuple[str, str | None]]
    if a.all:
        jobs = [(f"{arm}_head.urdf", arm) for arm in description.ARMS]
        jobs.append(("rochester_head.urdf", None))
    elif a.head_only:
        jobs = [("rochester_head.urdf", None)]
    else:
        jobs = [(f"{a.arm}_head.urdf", a.arm)]
    if a.out == "-":
        if len(jobs) != 1:
            raise _UsageError("--all writes several files: give --out FOLDER")
        sys.stdout.write(description.urdf_string(jobs[0][1]))
        return None
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, arm in jobs:
        (out / name).write_text(description.urdf_string(arm), encoding="utf-8")
        written.append(str(out / name))
    return {"written": written}


def _cmd_demo(a: argparse.Namespace) -> Any:
    from .demo import run

    return run(out=a.out, arm=a.arm if a.arm != "puma560" else "puma761", as_json=a.json)


class _UsageError(PumaHeadError):
    pass


COMMANDS = {"urdf": _cmd_urdf, "demo": _cmd_demo}


def _emit(result: Any, as_json: bool) -> None:
    if result is None:
        return
    if as_json:
        print(json.dumps(result, default=_json_default, indent=2))
    elif isinstance(result, str):
        print(result)
    elif isinstance(result, dict) and "text" in result:
        print(result["text"])
    else:
        print(json.dumps(result, default=_json_default, indent=2))


def _json_default(o: Any) -> Any:
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.floating | np.integer):
        return o.item()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        result = COMMANDS[args.cmd](args)
        _emit(result, args.json)
    except PumaHeadError as exc:
        print(f"puma-head {args.cmd}: error: {exc}", file=sys.stderr)
        return 2
    except (OSError, ValueError) as exc:
        print(f"puma-head {args.cmd}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
