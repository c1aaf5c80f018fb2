"""The puma-head command line, run as a user would: a subprocess."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from .conftest import examples

CMD = [sys.executable, "-m", "puma_head.cli"]


def run(*args: str, stdin: str | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([*CMD, *args], capture_output=True, text=True, input=stdin, timeout=120)


def ok(*args: str, stdin: str | None = None) -> str:
    res = run(*args, stdin=stdin)
    assert res.returncode == 0, res.stderr
    return res.stdout


def test_console_script_is_installed() -> None:
    exe = Path(sys.executable).parent / "puma-head"
    path = str(exe) if exe.exists() else shutil.which("puma-head")
    assert path, "the puma-head console script is not installed"
    res = subprocess.run([path, "--help"], capture_output=True, text=True)
    assert res.returncode == 0 and "fk" in res.stdout


def test_fk_json_has_loc() -> None:
    out = json.loads(
        ok("fk", "--arm", "puma761", "--joints", "0", "0", "0", "0", "0", "0", "--json")
    )
    assert out["loc"] == [650.0, 190.13, 975.0, 90.0, -90.0, 0.0]
    assert np.array(out["frames"]["flange"]).shape == (4, 4)
    text = ok("fk", "--arm", "puma761", "--joints", "0", "0", "0", "0", "0", "0")
    assert "Loc = TRANS(650, 190.13, 975, 90, -90, 0)" in text and "cam_left" in text


def test_fk_with_head_and_tool() -> None:
    out = json.loads(
        ok(
            "fk",
            "--joints",
            "0",
            "0",
            "0",
            "0",
            "0",
            "0",
            "--head",
            "10",
            "5",
            "-5",
            "--tool",
            "0",
            "0",
            "100",
            "90",
            "-90",
            "0",
            "--json",
        )
    )
    assert out["loc"][2] == pytest.approx(489.32 + 100)
    assert out["head_deg"] == [10.0, 5.0, -5.0]


def test_ik_lists_solutions_with_configurations() -> None:
    out = json.loads(
        ok("ik", "--arm", "puma761", "650", "190.13", "975", "90", "-90", "0", "--json")
    )
    configs = {s["config"] for s in out["solutions"]}
    assert "LEFTY BELOW NOFLIP" in configs
    assert any(np.allclose(s["joints_deg"], 0, atol=1e-9) for s in out["solutions"])
    text = ok("ik", "--arm", "puma761", "TRANS(650, 190.13, 975, 90, -90, 0)")
    assert "solution(s) for TRANS(650, 190.13, 975, 90, -90, 0)" in text


def test_loc_both_ways_and_batches() -> None:
    m = json.loads(ok("loc", "TRANS(650, 190.13, 975, 90, -90, 0)", "--json"))["matrix"]
    np.testing.assert_allclose(
        m, [[1, 0, 0, 650], [0, 1, 0, 190.13], [0, 0, 1, 975], [0, 0, 0, 1]], atol=1e-12
    )
    assert ok("loc", "--matrix", *map(str, np.ravel(m))).strip() == (
        "TRANS(650, 190.13, 975, 90, -90, 0)"
    )
    csv = "x,y,z,o,a,t\n650,190.13,975,90,-90,0\n0,0,0,-180,0,-90\n"
    out = json.loads(ok("loc", "--input", "-", "--json", stdin=csv))
    assert np.array(out["matrices"]).shape == (2, 4, 4)
    jsonl = "\n".join(json.dumps(np.ravel(M).tolist()) for M in out["matrices"])
    back = json.loads(ok("loc", "--input", "-", "--json", stdin=jsonl))["locs"]
    # FLANGE_TOOL (0, 0, 0, -180, 0, -90) reads back with O in (-180, 180]: the same matrix
    np.testing.assert_allclose(
        back, [[650, 190.13, 975, 90, -90, 0], [0, 0, 0, 180, 0, -90]], atol=1e-9
    )


def test_aim_project_triangulate_round_trip(tmp_path: Path) -> None:
    joints = ["--joints", "10", "-35", "75", "0", "35", "0"]
    head = json.loads(ok("aim", "--arm", "puma761", *joints, "850", "1600", "250", "--json"))
    h = [str(v) for v in head["head_deg"]]
    pts = tmp_path / "points.csv"
    pts.write_text("850 1600 250\n900 1650 300\n")
    px = json.loads(
        ok("project", "--arm", "puma761", *joints, "--head", *h, "--input", str(pts), "--json")
    )
    np.testing.assert_allclose(px["left"][0], [255, 255], atol=1e-6)
    rows = "\n".join(json.dumps([*l_, *r_]) for l_, r_ in zip(px["left"], px["right"]))
    X = json.loads(
        ok(
            "triangulate",
            "--arm",
            "puma761",
            *joints,
            "--head",
            *h,
            "--input",
            "-",
            "--json",
            stdin=rows,
        )
    )["points"]
    np.testing.assert_allclose(X, [[850, 1600, 250], [900, 1650, 300]], atol=1e-6)
    one = ok(
        "triangulate",
        "--arm",
        "puma761",
        *joints,
        "--head",
        *h,
        "--method",
        "optimal",
        *map(str, px["left"][0]),
        *map(str, px["right"][0]),
    )
    np.testing.assert_allclose([float(v) for v in one.split()], [850, 1600, 250], atol=1e-3)


def test_urdf_to_stdout_and_folder(tmp_path: Path) -> None:
    assert ok("urdf", "--arm", "puma761").startswith("<?xml")
    ok("urdf", "--all", "--out", str(tmp_path))
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "puma560_head.urdf",
        "puma761_head.urdf",
        "rochester_head.urdf",
    ]


@pytest.mark.parametrize(
    ("args", "stdin", "match"),
    [
        (["fk", "--joints", "0", "0"], None, "expected 6 arguments"),
        (["fk", "--joints", "0", "0", "0", "0", "0", "x"], None, "--joints takes 6 numbers"),
        (["fk", "--joints", "0", "0", "0", "0", "0", "nan"], None, "must be finite"),
        (["ik", "5000", "0", "0", "0", "0", "0"], None, "unreachable location .* out of reach"),
        (["ik", "1", "2", "3"], None, "the location takes 6 numbers, got 3"),
        (["ik", "TRANS(1, 2)"], None, "cannot parse"),
        (["loc", "--input", "/no/such/file.csv"], None, "No such file or directory"),
        (["loc", "--input", "-"], "1,2,3\n4,5,6\n", "rows must have 6 numbers .* or 16"),
        (["loc", "--input", "-"], "1,2,3,4,5,6\n1,2\n", "rows have different lengths"),
        (["loc", "--input", "-"], "1,2,3,4,5,6\nfoo,bar\n", "not a row of numbers"),
        (["loc", "--matrix", *["2"] * 16], None, "not rigid|not homogeneous"),
        (
            ["aim", "--joints", "0", "0", "0", "0", "0", "0", "411", "149", "489"],
            None,
            "cannot aim",
        ),
        (
            ["project", "--joints", "0", "0", "0", "0", "0", "0", "400", "-1000", "700"],
            None,
            "behind the lens plane",
        ),
        (
            ["triangulate", "--joints", "0", "0", "0", "0", "0", "0", "255", "255", "255", "255"],
            None,
            "parallel",
        ),
        (
            ["fk", "--arm", "puma600", "--joints", "0", "0", "0", "0", "0", "0"],
            None,
            "invalid choice",
        ),
        (["nonsense"], None, "invalid choice"),
        (["loc", "--input", "-"], "# only a comment\n", "-: no rows"),
        (["loc"], None, r"give a Loc \(six numbers or TRANS\(\.\.\.\)\), --matrix, or --input"),
        (
            ["project", "--joints", "0", "0", "0", "0", "0", "0"],
            None,
            "give a point X Y Z .mm. or --input FILE",
        ),
        (
            ["triangulate", "--joints", "0", "0", "0", "0", "0", "0", "--input", "-"],
            "1,2,3\n",
            r"rows must be xL, yL, xR, yR \[px\], got 3 numbers",
        ),
        (["urdf", "--all"], None, "--all writes several files: give --out FOLDER"),
    ],
)
def test_bad_input_is_one_line_and_nonzero(args, stdin, match: str) -> None:
    import re

    res = run(*args, stdin=stdin)
    assert res.returncode != 0
    assert "Traceback" not in res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    assert re.search(match, lines[0]), lines[0]
    assert lines[0].startswith("puma-head")


@pytest.mark.parametrize(
    "cmd", ["fk", "ik", "loc", "aim", "project", "triangulate", "urdf", "view", "demo"]
)
def test_help_shows_a_working_example(cmd: str) -> None:
    from puma_head.cli import EXAMPLES

    out = ok(cmd, "--help")
    assert "example:" in out and EXAMPLES[cmd].splitlines()[0] in out
    if cmd in ("view", "demo"):
        return  # exercised by their own tests
    example = EXAMPLES[cmd].splitlines()[0].split()[1:]
    if cmd == "loc":
        example = ["loc", "TRANS(650, 190.13, 975, 90, -90, 0)"]
    if cmd == "urdf":
        example = ["urdf", "--arm", "puma761"]
    assert run(*example).returncode == 0


def test_view_writes_a_static_page(tmp_path: Path) -> None:
    pytest.importorskip("meshcat")
    page = tmp_path / "scene.html"
    out = ok(
        "view",
        "--arm",
        "puma761",
        "--joints",
        "10",
        "-35",
        "75",
        "0",
        "35",
        "0",
        "--point",
        "850",
        "1600",
        "250",
        "--html",
        str(page),
    )
    assert "wrote" in out and page.stat().st_size > 100_000


def test_view_serves_and_prints_its_url() -> None:
    pytest.importorskip("meshcat")
    res = run("view", "--seconds", "0.5")
    assert res.returncode == 0, res.stderr
    assert "viewer at http://127.0.0.1:" in res.stdout


@settings(max_examples=examples(60), suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(
        st.sampled_from(
            [
                "fk",
                "ik",
                "loc",
                "aim",
                "project",
                "triangulate",
                "--joints",
                "--head",
                "--tool",
                "--json",
                "--arm",
                "puma761",
                "--matrix",
                "--method",
                "pinv",
                "0",
                "1.5",
                "-90",
                "nan",
                "inf",
                "1e400",
                "x",
                "TRANS(1,2,3,4,5,6)",
                "700",
                "1700",
                "1200",
                "255",
            ]
        ),
        min_size=1,
        max_size=14,
    )
)
def test_cli_never_shows_a_traceback(argv: list[str]) -> None:
    """Whatever is typed: exit 0 or 2, and at most one line on stderr."""
    import contextlib
    import io

    from puma_head.cli import main

    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse's --help
            code = int(exc.code or 0)
    assert code in (0, 2), (argv, err.getvalue())
    assert "Traceback" not in err.getvalue()
    assert len(err.getvalue().strip().splitlines()) <= 1
