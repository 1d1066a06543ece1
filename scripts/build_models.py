"""Rebuild the shipped pedestrian models and measure their not-a-person threshold.

    python scripts/build_models.py [--data ../shared/data] [--out python/recontour/data]
        [--leave-out-occluded]

1. Builds the six models from Penn-Fudan's instance masks and the gait silhouettes with
   :func:`recontour.models.build_models`, leaving out the held-out silhouettes
   (:data:`recontour.models.HELD_OUT`), and with ``--leave-out-occluded`` the Penn-Fudan
   people not known to be unoccluded too (:func:`recontour.people.occluded_sources`).
2. Measures the best-model dissimilarity of the held-out people and of every MPEG-7 shape, and
   sets the threshold so that 99 % of the held-out people are below it (reported: the share of
   MPEG-7 shapes above it).
3. Writes ``pedestrian_models.json`` (with the threshold and the build counts) and a plot of
   the models over their training contours (``--plot``, default ``out/pedestrian_models.png``).

The facing of a side view cannot be read off one silhouette by a simple rule, so the build is
seeded with whole sequences whose facing was checked by eye (:data:`FACING`); every other side
view faces the way of the seeded model or its mirror, whichever it matches better.

The shipped models keep the 35 training people not known to be unoccluded (14 of the 36
Penn-Fudan side-standing ones are such: a front view half hidden sorts as a narrow side view).
Built without them (``--leave-out-occluded``, and ``scripts/build_pose_models.py
--leave-out-occluded``), on 2026-12-18: the held-out people benchmark moved by chance only
(``models`` unoccluded 0.73 -> 0.69, add +0.001; ``poses-13`` unoccluded 0.95 -> 0.97, add
-0.007), the tracker on the real walkers did better (false alarms 60 -> 54 of 395, crossings 54
-> 58 of 60), but the held-out front-view sequence (probe3) took a front model in 75 % of its
frames instead of 96 % (the cleaner side-standing model wins the rest), the pose models' false
alarms on the real walkers rose 38 -> 64 and instance masks' on the figures 25 -> 52, and seven
more tests failed their bounds (five of the tracker on generated scenes, the pose templates on
a drawn person with a bag, a real walker cut at the hips read without its size): not shipped.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

import numpy as np

from recontour.io import contour_from_mask, read_shape
from recontour.models import HELD_OUT, build_models, plot_models, rank_models, save_models
from recontour.people import held_out_people, occluded_sources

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
    parser.add_argument(
        "--leave-out-occluded",
        action="store_true",
        help="leave out the Penn-Fudan people not known to be unoccluded too",
    )
    args = parser.parse_args()
    data = args.data.resolve()
    dirs = [data / "pennfudan" / "PedMasks", data / "gait"]
    facing = {str(data / k): v for k, v in FACING.items()}
    exclude = tuple(str(data / k) for k in HELD_OUT)
    if args.leave_out_occluded:
        exclude += tuple(sorted(occluded_sources(data)))
    result = build_models(dirs, facing=facing, exclude=exclude, progress=True)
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
