"""recontour: find where a contour is occluded and recover the hidden part, from the contour alone.

After Zhang, Liu, Li and Zhang, "Target Contour Recovering for Tracking People in Complex
Environments", Computational and Mathematical Methods in Medicine 2012, doi:10.1155/2012/506908.
"""

from recontour._api import (
    AGREEMENT,
    AGREEMENT_MARGIN,
    CUT_END_STEPS,
    END_TOLERANCE,
    HIDDEN_COST,
    HIDDEN_QUORUM,
    RECOVERY_MARGIN,
    RECOVERY_WEIGHT,
    BestDetection,
    ContourError,
    Detection,
    Match,
    Params,
    as_contour,
    detect,
    detect_best,
    detect_many,
    laii,
    match,
    misfit,
    misfits,
    occluded_points,
    occluder_added,
    recovered_contour,
    recovered_dissimilarity,
    resample,
    shortlist,
)
from recontour._core import __version__
from recontour.models import NOT_A_PERSON, PedestrianModel, pedestrian_models, select_model
from recontour.pipeline import track

__all__ = [
    "AGREEMENT",
    "AGREEMENT_MARGIN",
    "CUT_END_STEPS",
    "END_TOLERANCE",
    "HIDDEN_COST",
    "HIDDEN_QUORUM",
    "NOT_A_PERSON",
    "RECOVERY_MARGIN",
    "RECOVERY_WEIGHT",
    "BestDetection",
    "ContourError",
    "Detection",
    "Match",
    "Params",
    "PedestrianModel",
    "__version__",
    "as_contour",
    "detect",
    "detect_best",
    "detect_many",
    "laii",
    "match",
    "misfit",
    "misfits",
    "occluded_points",
    "occluder_added",
    "pedestrian_models",
    "recovered_contour",
    "recovered_dissimilarity",
    "resample",
    "select_model",
    "shortlist",
    "track",
]
