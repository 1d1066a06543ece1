"""``recontour demo``: the whole pipeline on a scene it makes itself, scored against the truth.

Renders a short scene of procedural walking people (:mod:`recontour.walkers`: two side views
crossing each other and passing behind a pole, one front view walking towards the camera), runs
the tracking pipeline (:mod:`recontour.pipeline`) on its frames, writes the pipeline's outputs and
the scene's truth to OUTDIR (default ``recontour-demo/``), and prints how well occlusions were
found and the hidden contours recovered; then tracks the scene's exact instance masks too, as an
instance-segmenting tracker would give them (``recontour track --instances``), and scores that.
It also runs detection and recovery on a built-in shape
pair (a shape and an occluded, deformed copy, :func:`recontour.shapes.demo_pair`) and draws each
(``shape-demo-add.png``, ``shape-demo-cut.png``). Needs no data; takes a few seconds.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

from recontour.cli import UserError
from recontour.shapes import run_shape_demo

__all__ = ["DEMO_SETTINGS", "register", "run_demo"]

#: Pipeline settings for the synthetic scene: a fixed MOG2 learning rate, because its automatic
#: one (1 / frames seen) absorbs a slow walker into the background within the first frames of a
#: short clip.
DEMO_SETTINGS: dict[str, Any] = {"learning_rate": 0.002}


def run_demo(
    outdir: str | Path,
    *,
    frames: int = 96,
    seed: int = 0,
    progress: bool = True,
    video: bool = True,
) -> dict[str, Any]:
    """Make the scene, track it, write everything to ``outdir`` and score it.

    Parameters
    ----------
    outdir : str or Path
        Output folder (created if needed): the pipeline's ``tracks.jsonl``, ``annotated.mp4``,
        ``summary.json``, plus ``scene.mp4`` (the input), ``truth.jsonl`` (the true whole
        contours, :meth:`~recontour.walkers.Scene.write_truth`) and ``score.json``.
    frames : int, optional
        Length of the scene.
    seed : int, optional
        Seeds the scene's texture and noise.
    progress : bool, optional
        Show a progress bar.
    video : bool, optional
        Write the two videos.

    Returns
    -------
    dict
        ``{"summary": ..., "score": ..., "instances": ..., "shapes": ..., "outdir": ...}``:
        ``instances`` the score of the scene's instance masks tracked.
    """
    from recontour.pipeline import FrameResult, run, track
    from recontour.walkers import make_scene, score

    out = Path(outdir)
    scene = make_scene(frames=frames, seed=seed)
    results: list[FrameResult] = []
    summary = run(
        scene.frames,
        out,
        video=video,
        progress=progress,
        on_frame=results.append,
        **DEMO_SETTINGS,
    )
    scored = score(scene, results)
    if video:
        scene.write_video(out / "scene.mp4")
    scene.write_truth(out / "truth.jsonl")
    (out / "score.json").write_text(json.dumps(scored.as_json(), indent=2) + "\n", "utf-8")
    labels = [scene.instances(i) for i in range(len(scene.frames))]
    instances = score(scene, track(labels, instances=True))
    shapes = run_shape_demo(out)
    return {
        "summary": summary.as_json(),
        "score": scored.as_json(),
        "instances": instances.as_json(),
        "shapes": shapes,
        "outdir": str(out),
    }


def register(subparsers: Any) -> None:
    """Add the ``demo`` subcommand."""
    p: argparse.ArgumentParser = subparsers.add_parser(
        "demo",
        help="run the whole pipeline on a generated scene of walking people (no data needed)",
        description=__doc__.split("\n\n")[1] if __doc__ else None,
    )
    p.add_argument(
        "-o",
        "--out",
        type=Path,
        default=Path("recontour-demo"),
        metavar="OUTDIR",
        help="output folder (default: recontour-demo/ in the current folder)",
    )
    p.add_argument("--frames", type=int, default=96, help="scene length (default 96)")
    p.add_argument("--seed", type=int, default=0, help="scene seed (default 0)")
    p.add_argument("--no-video", action="store_true", help="do not write the videos")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    if args.frames < 10:
        raise UserError("--frames must be at least 10")
    started = time.perf_counter()
    report = run_demo(
        args.out,
        frames=args.frames,
        seed=args.seed,
        progress=not args.quiet,
        video=not args.no_video,
    )
    s, q = report["summary"], report["score"]
    elapsed = time.perf_counter() - started
    print(
        f"demo: {s['frames']} frames in {elapsed:.1f} s; {q['people_found']} of {q['people']} "
        f"people found ({s['people']} tracks), {q['id_switches']} identity switches"
    )
    if q["pole_frames"]:
        print(
            f"  behind the pole: occlusion found in {q['pole_found']} of {q['pole_frames']} "
            f"frames; {100 * q['pole_located']:.0f} % of the occluded points found lie at the pole"
        )
        print(
            f"  hidden contour: {q['recovery_error']:.1f} px from the recovered contour "
            f"(the visible contour alone: {q['visible_error']:.1f} px)"
        )
    if q["clear_frames"]:
        print(
            f"  unoccluded: {q['false_alarms']} of {q['clear_frames']} detections wrongly "
            "called occluded"
        )
    i = report["instances"]
    behind = (
        f", the hidden part of people behind others {i['crossing_recovery_error']:.1f} px from "
        f"the recovered contour (visible {i['crossing_visible_error']:.1f} px)"
        if i["crossing_recovered"]
        else ""
    )
    print(
        f"  from the exact instance masks (--instances): the pole found in {i['pole_found']} of "
        f"{i['pole_frames']} frames, {i['false_alarms']} of {i['clear_frames']} unoccluded "
        f"called occluded{behind}"
    )
    for mode, r in report["shapes"].items():
        print(
            f"  shape pair ({mode} occlusion): occluded part found with precision "
            f"{r['precision']:.2f}, recall {r['recall']:.2f}"
        )
    print(f"outputs in {report['outdir']}/:")
    for name in (
        "tracks.jsonl",
        "annotated.mp4",
        "summary.json",
        "scene.mp4",
        "truth.jsonl",
        "score.json",
        "shape-demo-add.png",
        "shape-demo-cut.png",
    ):
        if (Path(report["outdir"]) / name).exists():
            print(f"  {name}")
    return 0
