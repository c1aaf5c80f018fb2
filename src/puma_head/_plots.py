"""matplotlib, set up for files (the Agg backend), with one message when it is missing."""

from __future__ import annotations

from typing import Any

from ._checks import optional


def pyplot() -> Any:
    """``matplotlib.pyplot`` on the Agg backend (PNG files, no screen).

    Raises:
        MissingExtra: matplotlib is not installed; the message says which extra has it.
    """
    matplotlib = optional("matplotlib", "viz", "plots")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt
