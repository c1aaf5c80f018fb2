"""The layers of docs/architecture.md, held against the code's own imports and attributes."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SRC = ROOT / "src" / "puma_head"


def layers() -> dict[str, int]:
    """{module: layer} from the table in docs/architecture.md."""
    text = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    out: dict[str, int] = {}
    for m in re.finditer(r"^\| (\d+) \| [^|]+ \| (.+) \|$", text, re.M):
        for name in re.findall(r"`(\w+)`", m.group(2)):
            out[name] = int(m.group(1))
    return out


def imports(path: Path) -> set[str]:
    """Every puma_head module that ``path`` imports, anywhere in it (functions and
    TYPE_CHECKING blocks included)."""
    found: set[str] = set()
    modules = {p.stem for p in SRC.glob("*.py")}
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            if node.level == 1:
                if node.module:
                    found.add(node.module.split(".")[0])
                else:
                    found.update(a.name for a in node.names)
            elif node.level == 0 and node.module and node.module.startswith("puma_head"):
                parts = node.module.split(".")
                if len(parts) > 1:
                    found.add(parts[1])
                else:
                    found.update(a.name for a in node.names if a.name in modules)
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("puma_head."):
                    found.add(a.name.split(".")[1])
    return found & modules


def graph() -> dict[str, set[str]]:
    return {p.stem: imports(p) for p in SRC.glob("*.py") if p.stem != "__init__"}


def test_every_module_has_a_layer_and_every_layer_a_module() -> None:
    modules = {p.stem for p in SRC.glob("*.py")} - {"__init__"}
    table = layers()
    assert set(table) == modules, (
        f"not in docs/architecture.md: {sorted(modules - set(table))}; "
        f"listed but gone: {sorted(set(table) - modules)}"
    )


def test_imports_only_point_down() -> None:
    table = layers()
    up = [
        f"{m} (layer {table[m]}) imports {d} (layer {table[d]})"
        for m, deps in graph().items()
        for d in deps
        if table[d] > table[m]
    ]
    assert not up, up


def find_cycle(g: dict[str, set[str]]) -> list[str]:
    state: dict[str, int] = {}

    def visit(u: str, path: list[str]) -> list[str]:
        state[u] = 1
        for v in sorted(g.get(u, ())):
            if state.get(v) == 1:
                return [*path[path.index(v) :], v]
            if v not in state:
                found = visit(v, [*path, v])
                if found:
                    return found
        state[u] = 2
        return []

    for m in sorted(g):
        if m not in state:
            found = visit(m, [m])
            if found:
                return found
    return []


def test_there_is_no_import_cycle() -> None:
    assert find_cycle(graph()) == []


def test_the_cycle_finder_finds_a_cycle() -> None:
    # the check above could pass by never finding anything: it must see the one made here
    g = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert find_cycle(g) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) == []


def private_reaches(path: Path) -> list[str]:
    """``x._name`` where x is not ``self`` or ``cls``: another object's private member."""
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if not isinstance(node, ast.Attribute):
            continue
        name = node.attr
        if not name.startswith("_") or name.startswith("__"):
            continue
        owner = node.value
        if isinstance(owner, ast.Name) and owner.id in ("self", "cls"):
            continue
        out.append(f"{path.name}:{node.lineno}: {ast.unparse(node)}")
    return out


def test_no_module_touches_another_objects_private_members() -> None:
    found = [r for p in sorted(SRC.glob("*.py")) for r in private_reaches(p)]
    assert not found, found


def test_the_private_reach_check_sees_one(tmp_path: Path) -> None:
    f = tmp_path / "m.py"
    f.write_text("def f(robot):\n    return robot._sense, self._ok, robot.__class__\n")
    assert private_reaches(f) == ["m.py:2: robot._sense"]


@pytest.mark.parametrize("name", ["model"])
def test_the_facade_is_only_a_facade(name: str) -> None:
    """model.py defines Robot (and its IKSolution record); every method body is short."""
    tree = ast.parse((SRC / f"{name}.py").read_text(encoding="utf-8"))
    classes = [n for n in tree.body if isinstance(n, ast.ClassDef)]
    assert {c.name for c in classes} == {"Robot", "IKSolution"}
    funcs = [n for n in tree.body if isinstance(n, ast.FunctionDef)]
    assert funcs == [], [f.name for f in funcs]
    robot = next(c for c in classes if c.name == "Robot")
    long = []
    for f in robot.body:
        if isinstance(f, ast.FunctionDef):
            body = [s for s in f.body if not isinstance(s, ast.Expr)]  # less the docstring
            if len(body) > 6:
                long.append(f"{f.name}: {len(body)} statements")
    assert not long, long


def test_the_capabilities_never_import_the_facade() -> None:
    g = graph()
    for cap in ("ik", "gaze", "dynamics", "collision", "stereo", "kinematics"):
        assert "model" not in g[cap], cap
