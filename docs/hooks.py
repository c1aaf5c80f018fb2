"""MkDocs hooks: the API reference and the CLI page are generated, so nothing is written twice.

- ``<!-- api-reference -->`` becomes a table of ``puma_head.__all__`` (each name, where it
  lives and the first line of its docstring), then one mkdocstrings section per public module,
  restricted to that module's ``__all__``.
- ``<!-- cli-help -->`` becomes every command's ``--help``, as ``puma-head`` prints it.
- The docstrings' Sphinx roles (``:func:``, ``:class:`` ...) are dropped from the HTML.
"""

from __future__ import annotations

import contextlib
import importlib
import inspect
import io
import pkgutil
import re
from typing import Any

#: The docstrings use Sphinx's cross-reference roles (``:func:`x```), which Markdown shows as
#: text: on the site they become plain code.
ROLE = re.compile(r":(?:func|class|meth|data|attr|mod|exc|obj):(?=<code>)")

#: Modules with no reference section: the CLI has its own page, the demo is a script.
SKIP = {"cli", "demo"}


def public_modules() -> list[str]:
    """Every public submodule of puma_head, in the package's own order of concepts."""
    import puma_head

    names = [m.name for m in pkgutil.iter_modules(puma_head.__path__)]
    return [f"puma_head.{n}" for n in names if not n.startswith("_") and n not in SKIP]


def _home(name: str, obj: Any, modules: list[str]) -> str:
    for mod in modules:
        m = importlib.import_module(mod)
        if name in getattr(m, "__all__", ()) and getattr(m, name) is obj:
            return mod
    raise RuntimeError(f"puma_head.{name} is in no submodule's __all__")


def _first_line(obj: Any) -> str:
    doc = inspect.getdoc(obj) if callable(obj) or inspect.isclass(obj) else None
    if not doc:
        return f"`{obj!r}`" if not callable(obj) else ""
    return doc.strip().splitlines()[0].replace("|", "\\|")


def api_reference() -> str:
    """The markdown of the reference: the top-level table, then every module."""
    import puma_head

    modules = public_modules()
    lines = [
        "## `import puma_head as ph`",
        "",
        "| name | in | what |",
        "|---|---|---|",
    ]
    for name in puma_head.__all__:
        obj = getattr(puma_head, name)
        home = _home(name, obj, modules)
        lines.append(f"| [`ph.{name}`](#{home}.{name}) | `{home}` | {_first_line(obj)} |")
    lines.append("")
    for mod in modules:
        m = importlib.import_module(mod)
        members = list(getattr(m, "__all__", []))
        lines += [
            f"## `{mod}`",
            "",
            f"::: {mod}",
            "    options:",
            "      show_root_heading: false",
            f"      members: [{', '.join(members)}]",
            "",
        ]
    return "\n".join(lines)


def cli_help() -> str:
    """Every command's ``--help``, in code blocks."""
    from puma_head import cli

    parser = cli._parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    out = ["## `puma-head`", "", "```text", parser.format_help().rstrip(), "```", ""]
    for name, sp in sub.choices.items():
        with contextlib.redirect_stdout(io.StringIO()):
            text = sp.format_help().rstrip()
        out += [f"## `puma-head {name}`", "", "```text", text, "```", ""]
    return "\n".join(out)


def on_page_content(html: str, page: Any, config: Any, files: Any) -> str:
    """Drop the Sphinx roles in front of the rendered docstrings' code spans."""
    return ROLE.sub("", html)


def on_page_markdown(markdown: str, page: Any, config: Any, files: Any) -> str:
    """Fill the generated parts of a page."""
    if "<!-- api-reference -->" in markdown:
        markdown = markdown.replace("<!-- api-reference -->", api_reference())
    if "<!-- cli-help -->" in markdown:
        markdown = markdown.replace("<!-- cli-help -->", cli_help())
    return markdown
