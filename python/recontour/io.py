"""Reading shapes: binary masks and images to closed contours.

The one place where pixels become contours, for the CLI, the evaluation and the video pipeline.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

__all__ = ["contour_from_mask", "read_mask", "read_shape"]


def read_mask(path: str | Path, *, threshold: int = 128) -> NDArray[np.uint8]:
    """Read an image file as a binary mask (0 or 255).

    Parameters
    ----------
    path : str or Path
        Any image OpenCV reads (PNG, GIF, JPEG, ...). Colour images are converted to grey.
    threshold : int, optional
        Grey levels at or above it are foreground (anti-aliased edges: 128).

    Returns
    -------
    ndarray of shape (H, W), uint8
        255 on the foreground, 0 elsewhere.

    Raises
    ------
    FileNotFoundError
        If the file does not exist or OpenCV cannot decode it.
    """
    path = Path(path)
    image = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    if image is None:
        # cv2.imread does not read GIFs on every build; fall back to VideoCapture, which does.
        capture = cv2.VideoCapture(str(path))
        ok, frame = capture.read()
        capture.release()
        if not ok or frame is None:
            raise FileNotFoundError(f"cannot read an image from {path}")
        image = cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY) if frame.ndim == 3 else frame
    return np.where(image >= threshold, 255, 0).astype(np.uint8)


def contour_from_mask(
    mask: NDArray[np.generic], *, min_area: float = 0.0
) -> NDArray[np.float64] | None:
    """The outer contour of the largest connected foreground component of a mask.

    Parameters
    ----------
    mask : ndarray of shape (H, W)
        Non-zero pixels are foreground. Holes and specks are ignored: only the largest
        component's outer boundary is returned.
    min_area : float, optional
        Components smaller than this (in pixels) do not count.

    Returns
    -------
    ndarray of shape (N, 2), float64, or None
        The boundary pixel centres (x, y) in traversal order, without a closing point; ``None``
        when there is no component of at least ``min_area`` with 3 or more boundary pixels.
    """
    binary = (np.asarray(mask) != 0).astype(np.uint8)
    contours, _ = cv2.findContours(binary, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    best: NDArray[np.float64] | None = None
    best_area = min_area
    for c in contours:
        area = float(cv2.contourArea(c))
        if len(c) >= 3 and area >= best_area and (best is None or area > best_area):
            best, best_area = c.reshape(-1, 2).astype(np.float64), area
    return best


def read_shape(path: str | Path) -> NDArray[np.float64]:
    """Read an image file and return the contour of its largest component (see
    :func:`contour_from_mask`).

    Raises
    ------
    FileNotFoundError
        If the file cannot be read.
    ValueError
        If the image holds no foreground component.
    """
    contour = contour_from_mask(read_mask(path))
    if contour is None:
        raise ValueError(f"{path} holds no foreground shape")
    return contour
