"""matplotlib, set up for files (the Agg backend), with one message when it is missing."""

from __future__ import annotations

from typing import Any

from .exceptions import PumaHeadError


def pyplot() -> Any:
    """``matplotlib.pyplot`` on the Agg backend (PNG files, no screen).

    Raises:
        PumaHeadError: matplotlib is not installed; the message says which extra has it.
    """
    try:
        import matplotlib
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise PumaHeadError(
            "plots need matplotlib: pip install -e '.[viz]' in the puma-head checkout "
            "(make demo does it)"
        ) from exc
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt
