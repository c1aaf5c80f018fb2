"""``make test-latest``'s report: the suite against the newest releases, beside the lock.

Run with the interpreter of a venv that holds the newest releases (``make test-latest`` makes
one). It runs pytest there with the arguments after ``--``, then writes ``OUT/drift.md``: every
package whose installed version is not the one the lock pins (and those only one side has),
and every test that failed or errored. It prints the same, and exits with pytest's code.

    python requirements/drift.py --lock requirements/test.txt --out out/latest -- -q -n 2
"""

from __future__ import annotations

import argparse
import importlib.metadata as md
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

PIN = re.compile(r"^([A-Za-z0-9_.-]+)==([^\s;]+)")


def canonical(name: str) -> str:
    """A distribution's name as PEP 503 compares it."""
    return re.sub(r"[-_.]+", "-", name).lower()


def locked(lock: Path) -> dict[str, str]:
    """Map each ``name==version`` line of a lock file: name -> version."""
    pins = {}
    for line in lock.read_text(encoding="utf-8").splitlines():
        m = PIN.match(line)
        if m:
            pins[canonical(m.group(1))] = m.group(2)
    return pins


def installed() -> dict[str, str]:
    """Map every distribution in this interpreter's environment: name -> version."""
    return {canonical(d.metadata["Name"]): d.version for d in md.distributions()}


def drift(pins: dict[str, str], now: dict[str, str]) -> list[tuple[str, str, str]]:
    """(name, locked, installed) for each package that differs; "-" where one side lacks it."""
    rows = []
    for name in sorted(set(pins) | set(now)):
        a, b = pins.get(name, "-"), now.get(name, "-")
        if a != b and name not in {"puma-head", "pip", "setuptools", "wheel"}:  # venv's own
            rows.append((name, a, b))
    return rows


def failures(junit: Path) -> tuple[dict[str, int], list[str]]:
    """The counts (tests, failures, errors, skipped) and the failed tests' ids of a JUnit file."""
    if not junit.exists():
        return {}, []
    root = ET.parse(junit).getroot()
    suites = [root] if root.tag == "testsuite" else list(root)
    counts = {k: sum(int(s.get(k, 0)) for s in suites) for k in ("tests", "failures", "errors")}
    counts["skipped"] = sum(int(s.get("skipped", 0)) for s in suites)
    bad = []
    for case in root.iter("testcase"):
        if case.find("failure") is not None or case.find("error") is not None:
            bad.append(f"{case.get('classname')}::{case.get('name')}")
    return counts, bad


def main(argv: list[str] | None = None) -> int:
    """Run the suite here, write the report, return pytest's exit code."""
    args = sys.argv[1:] if argv is None else argv
    own, pytest_args = (
        (args[: args.index("--")], args[args.index("--") + 1 :]) if "--" in args else (args, [])
    )
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lock", type=Path, required=True)
    ap.add_argument("--out", type=Path, required=True)
    opt = ap.parse_args(own)
    opt.out.mkdir(parents=True, exist_ok=True)
    junit = opt.out / "junit.xml"
    junit.unlink(missing_ok=True)
    code = subprocess.call([sys.executable, "-m", "pytest", *pytest_args, f"--junitxml={junit}"])
    rows = drift(locked(opt.lock), installed())
    counts, bad = failures(junit)
    lines = [
        "# The suite against the newest releases",
        "",
        f"pytest exited {code}: "
        + (", ".join(f"{v} {k}" for k, v in counts.items()) if counts else "no JUnit report"),
        "",
        f"## {len(rows)} packages differ from `{opt.lock}`",
        "",
        "| package | locked | newest |",
        "|---|---|---|",
        *[f"| {n} | {a} | {b} |" for n, a, b in rows],
        "",
        f"## {len(bad)} tests failed or errored",
        "",
        *[f"- `{b}`" for b in bad],
    ]
    (opt.out / "drift.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n".join(lines))
    return code


if __name__ == "__main__":
    raise SystemExit(main())
