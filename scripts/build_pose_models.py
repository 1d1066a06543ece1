"""Rebuild the shipped pose models from the training silhouettes.

    python scripts/build_pose_models.py [--data ../shared/data] [--out python/recontour/data]
        [--leave-out-occluded]

The training silhouettes are those of Penn-Fudan's instance masks and the gait sequences that
the pedestrian models' sorting rule accepts, without the held-out ones
(:data:`recontour.models.HELD_OUT`; :func:`recontour.people.exemplars` with ``every=1``), and
with ``--leave-out-occluded`` not the Penn-Fudan people not known to be unoccluded
(:func:`recontour.people.occluded_sources`; 797 outlines, 42 pose models: not shipped, see
``scripts/build_models.py``).
:func:`recontour.models.build_pose_models` sorts their outlines into pose clusters and averages
each cluster of at least :data:`recontour.models.POSE_MIN_MEMBERS`; the result is written to
``pose_models.json`` (the format of :func:`recontour.models.save_models`). The six pedestrian
models are left as they are (``scripts/build_models.py`` rebuilds those).
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from recontour.models import POSE_CLUSTERS, POSE_MIN_MEMBERS, build_pose_models, save_models
from recontour.people import exemplars


def main() -> None:
    here = Path(__file__).resolve().parents[1]
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument(
        "--data",
        type=Path,
        default=Path(os.environ.get("RECONTOUR_DATA", here.parent / "shared" / "data")),
    )
    parser.add_argument("--out", type=Path, default=here / "python" / "recontour" / "data")
    parser.add_argument(
        "--leave-out-occluded",
        action="store_true",
        help="leave out the Penn-Fudan people not known to be unoccluded",
    )
    args = parser.parse_args()
    contours = exemplars(
        str(args.data.resolve()), every=1, leave_out_occluded=args.leave_out_occluded
    )
    models = build_pose_models(contours)
    build = {
        "training_outlines": len(contours),
        "clusters": POSE_CLUSTERS,
        "min_members": POSE_MIN_MEMBERS,
        "models": len(models),
        "members": [m.count for m in models],
    }
    print(build)
    args.out.mkdir(parents=True, exist_ok=True)
    save_models(models, args.out / "pose_models.json", build=build)
    print(f"wrote {args.out / 'pose_models.json'}")


if __name__ == "__main__":
    main()
