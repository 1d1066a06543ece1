"""Type stubs of the compiled core (rust/python.rs)."""

from typing import Any, final

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "ContourError",
    "ModelSet",
    "__version__",
    "default_params",
    "detect",
    "detect_many",
    "dissimilarities",
    "distances_to_polygon",
    "laii",
    "match_",
    "recover_hidden",
    "resample",
]

__version__: str

class ContourError(ValueError):
    """A contour or parameter that recontour cannot work with; the message says what and why."""

def default_params() -> dict[str, Any]: ...
def resample(contour: NDArray[np.float64], n: int) -> NDArray[np.float64]: ...
def distances_to_polygon(
    points: NDArray[np.float64], polygon: NDArray[np.float64]
) -> NDArray[np.float64]: ...
def laii(
    contour: NDArray[np.float64], radii: list[float], *, relative: bool = True
) -> NDArray[np.float64]: ...
def match_(
    model: NDArray[np.float64], target: NDArray[np.float64], params: dict[str, Any]
) -> dict[str, Any]: ...
def detect(
    model: NDArray[np.float64], target: NDArray[np.float64], params: dict[str, Any]
) -> dict[str, Any]: ...
def recover_hidden(
    aligned_model: NDArray[np.float64],
    target_points: NDArray[np.float64],
    hidden: NDArray[np.bool_],
    mirrored: bool,
    params: dict[str, Any],
) -> dict[str, Any]: ...
def detect_many(
    models: list[NDArray[np.float64]],
    targets: list[NDArray[np.float64]],
    params: dict[str, Any],
    *,
    threads: int | None = None,
    size_ranges: list[tuple[float, float] | None] | None = None,
) -> list[dict[str, Any]]: ...
def dissimilarities(
    models: list[NDArray[np.float64]], target: NDArray[np.float64], params: dict[str, Any]
) -> NDArray[np.float64]: ...

@final
class ModelSet:
    """Models validated, resampled and described once, matched against many targets."""

    def __new__(cls, models: list[NDArray[np.float64]], params: dict[str, Any]) -> ModelSet: ...
    def __len__(self) -> int: ...
    def dissimilarities(
        self, target: NDArray[np.float64], indices: list[int]
    ) -> NDArray[np.float64]: ...
    def detect(
        self,
        target: NDArray[np.float64],
        indices: list[int],
        size_range: tuple[float, float] | None = None,
        threads: int = 1,
    ) -> list[dict[str, Any]]: ...
    def match_all(self, target: NDArray[np.float64]) -> list[dict[str, Any]]: ...
