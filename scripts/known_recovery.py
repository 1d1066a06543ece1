"""How well a person's hidden outline is recovered when the masks say where it is hidden.

    python scripts/known_recovery.py [--data ../shared/data] [--levels 20,30,40]

Each held-out person (:func:`recontour.people.held_out_people`) is hidden by another held-out
person of another group slid in front of them (:func:`recontour.occlusion.occlude_by`, cut
mode: the one in front is an instance of its own, as an instance segmenter gives it, so the
visible person is their mask less the other's), and the part of the outline the other hides
is known (its points off the original outline: where the two masks meet, what
``recontour recover --instances`` and the tracker's instance path know). Every case is
detected as ``recontour recover`` does (the shipped pose models as templates) and its
recovered contour scored by the benchmarks' error (the symmetric mean distance to the
unoccluded outline over sqrt(area)) four ways: the visible outline as it is, the detector's
own recovery, the detection's splice at the known points (``recovered_contour(det, flags=)``),
and :func:`recontour.with_hidden` (the model registered again onto the visible outline
only, then spliced in at the known points). Prints the means, medians and how often each beats
the outline as it is, and each way's mean overlap (IoU) of the region its contour encloses
(filled as ``cv2.fillPoly`` fills it) with the person's: the distance does not see a contour
that passes twice along the visible outline (the distances are small both ways), the overlap
does.
"""

from __future__ import annotations

import argparse
import math
import os
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from recontour import evaluation as ev
from recontour import occlusion as occ_mod
from recontour import recovered_contour, with_hidden
from recontour.people import held_out_people
from recontour.recover import recover_shape

WAYS = ("observed", "detector", "splice at the known points", "with_hidden")


@dataclass
class Found:
    """Each way's error (``distance``) and overlap (``overlap``) on every case that reached its
    level, in the same order."""

    distance: dict[str, list[float]] = field(default_factory=lambda: {k: [] for k in WAYS})
    overlap: dict[str, list[float]] = field(default_factory=lambda: {k: [] for k in WAYS})


def _filled(contour: np.ndarray, grid: tuple[int, int]) -> np.ndarray:
    mask = np.zeros(grid, np.uint8)
    cv2.fillPoly(mask, [np.round(contour).astype(np.int32)], 1)
    return mask.astype(bool)


def errors(data: Path, levels: list[int], seed: int = 0) -> Found:
    """Each way's error and overlap on every case that reached its level."""
    everyone = held_out_people(data, every=3)
    out = Found()
    for level in levels:
        for p in everyone:
            shape = occ_mod.prepare(p.mask)
            grid = (int(shape.mask.shape[0]), int(shape.mask.shape[1]))
            to_original = ev._Field(shape.contour, grid)
            original = shape.contour.astype(np.float64)
            key = f"{seed}/{p.group}/{p.number}/{level}".encode()
            rng = np.random.default_rng(zlib.crc32(key))
            others = [q for q in everyone if q.group != p.group]
            other = others[int(rng.integers(len(others)))]
            occ = occ_mod.occlude_by(shape, other.mask, level=level / 100, mode="cut", seed=rng)
            if occ is None:
                continue
            case = ev._case_inputs(occ, shape, original, to_original)
            target, hidden = case.target, case.truth
            if not hidden.any():
                continue
            size = math.sqrt(shape.area)

            found = recover_shape(target)
            det = found.detection
            known = with_hidden(det, target, hidden)
            recovered = {
                "detector": found.recovered,
                "splice at the known points": recovered_contour(det, target, flags=hidden),
                "with_hidden": recovered_contour(known, target, flags=hidden),
            }
            whole = _filled(original, grid)
            out.distance["observed"].append(case.occluded_error)
            for way, contour in {"observed": target, **recovered}.items():
                points = np.asarray(contour, np.float64)
                if way != "observed":
                    error = ev._distance_via_field(points, to_original, original)
                    out.distance[way].append(error / size)
                filled = _filled(points, grid)
                out.overlap[way].append(float((filled & whole).sum() / (filled | whole).sum()))
    return out


def main() -> None:
    here = Path(__file__).resolve().parents[1]
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    default = Path(os.environ.get("RECONTOUR_DATA", here.parent / "shared" / "data"))
    parser.add_argument("--data", type=Path, default=default)
    parser.add_argument("--levels", default="20,30,40", help="hidden share in percent")
    args = parser.parse_args()
    levels = [int(v) for v in args.levels.split(",") if v]
    found = errors(args.data, levels)
    observed = np.asarray(found.distance["observed"])
    print(f"{len(observed)} cases (levels {args.levels} %)")
    print("| recovered contour | mean | median | better than observed | over observed | IoU |")
    print("|---|---|---|---|---|---|")
    for way, values in found.distance.items():
        v = np.asarray(values)
        print(
            f"| {way} | {v.mean():.4f} | {np.median(v):.4f} | {np.mean(v < observed):.2f} "
            f"| {v.mean() / observed.mean():.2f} | {np.mean(found.overlap[way]):.3f} |"
        )


if __name__ == "__main__":
    main()
