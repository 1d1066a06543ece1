"""Rebuild the shipped pedestrian models and measure their not-a-person threshold.

    python scripts/build_models.py [--data ../shared/data] [--out python/recontour/data]

1. Builds the six models from Penn-Fudan's instance masks and the gait silhouettes with
   :func:`recontour.models.build_models`, leaving out the held-out silhouettes
   (:data:`recontour.models.HELD_OUT`).
2. Measures the best-model dissimilarity of the held-out people and of every MPEG-7 shape, and
   sets the threshold so that 99 % of the held-out people are below it (reported: the share of
   MPEG-7 shapes above it).
3. Writes ``pedestrian_models.json`` (with the threshold and the build counts) and a plot of
   the models over their training contours (``--plot``, default ``out/pedestrian_models.png``).

The facing of a side view cannot be read off one silhouette by a simple rule, so the build is
seeded with whole sequences whose facing was checked by eye (:data:`FACING`); every other side
view faces the way of the seeded model or its mirror, whichever it matches better.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

import numpy as np

from recontour.io import contour_from_mask, read_shape
from recontour.models import HELD_OUT, build_models, plot_models, rank_models, save_models
from recontour.people import held_out_people

#: Sequences whose facing was checked by eye (relative to the data folder). CASIA-style
#: side-normal/bag/coat: the rear foot lifts on the right, the backpack is on the right: facing
#: left. side-walking-sil and opengait probe4/004: backpack on the left: facing right.
FACING = {
    "gait/side-normal.gif": "left",
    "gait/side-bag.gif": "left",
    "gait/side-walking-sil.gif": "right",
    "gait/opengait-demo/probe4/004": "right",
}


def main() -> None:
    here = Path(__file__).resolve().parents[1]
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument(
        "--data",
        type=Path,
        default=Path(os.environ.get("RECONTOUR_DATA", here.parent / "shared" / "data")),
    )
    parser.add_argument("--out", type=Path, default=here / "python" / "recontour" / "data")
    parser.add_argument("--plot", type=Path, default=here / "out" / "pedestrian_models.png")
    parser.add_argument("--quantile", type=float, default=0.99)
    args = parser.parse_args()
    data = args.data.resolve()
    dirs = [data / "pennfudan" / "PedMasks", data / "gait"]
    facing = {str(data / k): v for k, v in FACING.items()}
    held = tuple(str(data / k) for k in HELD_OUT)
    result = build_models(dirs, facing=facing, exclude=held, progress=True)
    print(json.dumps(result.summary(), indent=1))

    # held-out people: every held-out silhouette the sorting rule accepts, but for the
    # Penn-Fudan people not known to be unoccluded (recontour.people.held_out_people; the
    # shipped threshold was measured before they were left out, on 197)
    people = []
    for person in held_out_people(data, every=1):
        contour = contour_from_mask(person.mask)
        if contour is not None:
            people.append(rank_models(contour, result.models)[0][1])
    shapes = []
    for f in sorted((data / "mpeg7").iterdir()):
        try:
            shapes.append(rank_models(read_shape(f), result.models)[0][1])
        except (ValueError, FileNotFoundError):
            continue
    p = np.asarray(people)
    s = np.asarray(shapes)
    threshold = float(np.quantile(p, args.quantile))
    report = {
        "held_out_people": len(p),
        "people_quantiles": np.round(np.quantile(p, [0.5, 0.9, 0.99, 1.0]), 4).tolist(),
        "mpeg7_shapes": len(s),
        "mpeg7_quantiles": np.round(np.quantile(s, [0.01, 0.1, 0.5]), 4).tolist(),
        "threshold": round(threshold, 4),
        "mpeg7_rejected": round(float((s > threshold).mean()), 4),
    }
    print(json.dumps(report, indent=1))
    args.out.mkdir(parents=True, exist_ok=True)
    build = {**result.summary(), "not_a_person": report}
    save_models(
        result.models, args.out / "pedestrian_models.json", not_a_person=threshold, build=build
    )
    args.plot.parent.mkdir(parents=True, exist_ok=True)
    plot_models(result.models, args.plot, training=result.training)
    print(f"wrote {args.out / 'pedestrian_models.json'}")


if __name__ == "__main__":
    main()
