"""Pictures of a detection: model, target, occluded part, recovered contour, evidence.

Uses matplotlib's Agg backend (no display needed).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from recontour._api import Detection

__all__ = ["plot_detection", "save_detection"]


def _closed(points: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.vstack([points, points[:1]]) if len(points) else points


def plot_detection(
    det: Detection, *, axes: Any = None, title: str | None = None, truth: Any = None
) -> Any:
    """Draw a detection in three panels, like the paper's Figure 7.

    Parameters
    ----------
    det : Detection
        What :func:`recontour.detect` returned.
    axes : sequence of 3 matplotlib Axes, optional
        Where to draw; a new figure when omitted.
    title : str, optional
        Figure title.
    truth : ndarray of shape (M, 2), optional
        Target points known to be occluded, drawn as small magenta dots.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if axes is None:
        fig, axes = plt.subplots(1, 3, figsize=(13, 4.5))
    else:
        fig = axes[0].figure
    a0, a1, a2 = axes
    mp = det.model_points
    a0.plot(*_closed(mp).T, "k-", lw=1.2)
    a0.plot(*mp[det.model_occluded].T, "r.", ms=5)
    a0.set_title("model (occluded region in red)")
    tp = det.target_points
    a1.plot(*_closed(tp).T, color="0.35", lw=1.0, label="target")
    if truth is not None and len(truth):
        a1.plot(*np.asarray(truth).T, ".", color="m", ms=2, label="true occluded")
    occ = np.where(det.target_occluded, tp[:, 0], np.nan), tp[:, 1]
    a1.plot(occ[0], occ[1], "r-", lw=2.5, label="detected occluded")
    a1.plot(*_closed(det.recovered).T, "b-", lw=1.0, label="recovered")
    a1.set_title("target")
    a1.legend(loc="lower left", fontsize=7)
    for a in (a0, a1):
        a.set_aspect("equal")
        a.invert_yaxis()
        a.set_xticks([])
        a.set_yticks([])
    a2.plot(det.evidence, "k-", lw=1.0)
    a2.fill_between(
        np.arange(len(det.evidence)),
        0,
        det.evidence,
        where=det.model_occluded,
        color="r",
        alpha=0.3,
    )
    a2.set_xlabel("model point")
    a2.set_title("evidence (occluded regions shaded)")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def save_detection(det: Detection, path: str | Path, **kwargs: Any) -> Path:
    """:func:`plot_detection` written to a PNG file; returns its path."""
    import matplotlib.pyplot as plt

    fig = plot_detection(det, **kwargs)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
