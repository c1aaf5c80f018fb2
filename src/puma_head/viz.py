"""Looking at the robot: plots (matplotlib) and the 3-D scene (meshcat, via Pinocchio).

Both need the ``[viz]`` extra: ``pip install 'puma-head[viz]'``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .exceptions import PumaHeadError

__all__ = ["plot_stereo_noise"]


def _pyplot() -> Any:
    try:
        import matplotlib
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise PumaHeadError("plots need matplotlib: pip install 'puma-head[viz]'") from exc
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_stereo_noise(study: dict[str, Any], path: str | Path) -> Path:
    """Plot :func:`puma_head.stereo.noise_study` (depth and x error against distance) to a PNG.

    Args:
        study: the mapping ``noise_study`` returns.
        path: the PNG to write.

    Returns:
        The path written.
    """
    plt = _pyplot()
    d = np.asarray(study["distance"]) / 1000.0
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    ax1.plot(d, study["depth_std_mc"], "o", label=f"Monte Carlo, σ = {study['sigma']:g} px")
    ax1.plot(d, study["depth_std_cov"], "-", label="first-order covariance")
    ax1.plot(d, study["depth_per_px"], "s--", label="1 px error in left x̂ alone")
    ax1.plot([2.0], [20.0], "r*", ms=14, label="TR 259 §11: ~20 mm at 2 m")
    ax1.set_xlabel("distance [m]")
    ax1.set_ylabel("depth error [mm]")
    ax1.set_title(f"Depth error, baseline {study['baseline']:.1f} mm ({study['method']})")
    ax1.grid(True, alpha=0.3)
    ax1.legend()
    ax2.plot(d, study["x_err_1deg"], "o-", label="x error, 1° left azimuth error")
    ax2.plot(d, study["x_std_mc"], "^-", label=f"x std, σ = {study['sigma']:g} px")
    ax2.plot([2.0], [20.0], "r*", ms=14, label="TR 259 §11: ~20 mm in x for 1°")
    ax2.set_xlabel("distance [m]")
    ax2.set_ylabel("lateral error [mm]")
    ax2.set_title("Lateral (x) error")
    ax2.grid(True, alpha=0.3)
    ax2.legend()
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
