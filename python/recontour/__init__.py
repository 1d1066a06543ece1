"""recontour: find where a contour is occluded and recover the hidden part, from the contour alone.

After Zhang, Liu, Li and Zhang, "Target Contour Recovering for Tracking People in Complex
Environments", Computational and Mathematical Methods in Medicine 2012, doi:10.1155/2012/506908.
"""

from recontour._api import (
    ContourError,
    Detection,
    Match,
    Params,
    as_contour,
    detect,
    detect_many,
    laii,
    match,
    resample,
)
from recontour._core import __version__

__all__ = [
    "ContourError",
    "Detection",
    "Match",
    "Params",
    "__version__",
    "as_contour",
    "detect",
    "detect_many",
    "laii",
    "match",
    "resample",
]
