"""Which lone people two tracker runs on one video flag differently, drawn for a check by eye.

    recontour track ../shared/data/video/vtest.mp4 -o out/six --no-video
    recontour track ../shared/data/video/vtest.mp4 -o out/poses --no-video --models poses
    python scripts/flag_diff.py ../shared/data/video/vtest.mp4 out/six out/poses --out out/diff

A video has no truth, so a setting that changes what is flagged there is checked by looking: the
detections of a lone person (no merged ids) clear of the frame's border that one run reports
occluded and the other does not are counted, and a seeded sample of each kind (``--samples``,
default 20) is drawn as a contact sheet (``only-A.jpg``, ``only-B.jpg``, named after the run
folders), each crop with its frame number and the run's flagged points in red. Detections are
paired by frame and box (the same region in both runs).
"""

from __future__ import annotations

import argparse
import json
import random
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from recontour.pipeline import read_source

Key = tuple[int, tuple[int, ...]]


def lone_detections(run: Path, shape: tuple[int, int]) -> dict[Key, dict[str, Any]]:
    """The run's detections of a lone person clear of the frame's border (``shape``: h, w), by
    frame and box, from its ``tracks.jsonl``."""
    h, w = shape
    out: dict[Key, dict[str, Any]] = {}
    for line in (run / "tracks.jsonl").read_text("utf-8").splitlines():
        record = json.loads(line)
        for target in record["targets"]:
            x, y, bw, bh = target["bbox"]
            at_edge = x <= 1 or y <= 1 or x + bw >= w - 1 or y + bh >= h - 1
            if not target["merged_ids"] and not at_edge:
                out[(record["frame"], tuple(target["bbox"]))] = target
    return out


def flagged_points(target: dict[str, Any]) -> np.ndarray:
    """The contour points of a detection's occluded regions (cyclic runs of indices)."""
    contour = np.asarray(target["contour"], np.float64)
    n = len(contour)
    idx = [
        i % n for start, stop in target["regions"] for i in range(start, stop + n * (stop < start))
    ]
    return contour[idx] if idx else np.zeros((0, 2))


def sheet(
    frames: dict[int, np.ndarray], picks: list[tuple[Key, dict[str, Any]]], columns: int = 10
) -> np.ndarray:
    """Crops of the picked detections (120 x 240 px each, ``columns`` a row), flagged points red."""
    cells = []
    for (frame, (x, y, w, h)), target in picks:
        image = frames[frame].copy()
        for px, py in flagged_points(target):
            cv2.circle(image, (int(px), int(py)), 1, (0, 0, 255), -1)
        x0, y0 = max(0, x - 15), max(0, y - 15)
        cell = cv2.resize(image[y0 : y + h + 15, x0 : x + w + 15], (120, 240))
        cv2.putText(cell, str(frame), (2, 12), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 255, 255), 1)
        cells.append(cell)
    while not cells or len(cells) % columns:
        cells.append(np.zeros((240, 120, 3), np.uint8))
    rows = [np.hstack(cells[i : i + columns]) for i in range(0, len(cells), columns)]
    return np.vstack(rows)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("video", type=Path)
    parser.add_argument("a", type=Path, help="a run's output folder (tracks.jsonl inside)")
    parser.add_argument("b", type=Path, help="the other run's output folder")
    parser.add_argument("--out", type=Path, required=True, help="folder for the two sheets")
    parser.add_argument("--samples", type=int, default=20, help="crops a sheet (default 20)")
    parser.add_argument("--seed", type=int, default=0, help="seeds the samples (default 0)")
    args = parser.parse_args(argv)
    first = next(iter(read_source(args.video, masks=False)), None)
    if first is None:
        raise SystemExit(f"{args.video}: no frames")
    shape = first.shape[:2]
    a, b = lone_detections(args.a, shape), lone_detections(args.b, shape)
    both = sorted(set(a) & set(b))
    only = {
        args.a.name: [k for k in both if a[k]["occluded"] and not b[k]["occluded"]],
        args.b.name: [k for k in both if b[k]["occluded"] and not a[k]["occluded"]],
    }
    flagged = sum(a[k]["occluded"] and b[k]["occluded"] for k in both)
    print(f"{len(both)} lone detections clear of the border in both runs; both flag {flagged}")
    rng = random.Random(args.seed)
    picks = {
        name: sorted(rng.sample(keys, min(args.samples, len(keys)))) for name, keys in only.items()
    }
    wanted = {frame for keys in picks.values() for frame, _ in keys}
    frames: dict[int, np.ndarray] = {}
    for index, frame in enumerate(read_source(args.video, masks=False)):
        if index in wanted:
            frames[index] = frame
        if len(frames) == len(wanted):
            break
    args.out.mkdir(parents=True, exist_ok=True)
    for (name, keys), source in zip(only.items(), (a, b), strict=True):
        path = args.out / f"only-{name}.jpg"
        cv2.imwrite(str(path), sheet(frames, [(k, source[k]) for k in picks[name]]))
        print(f"only {name}: {len(keys)} (sample of {len(picks[name])} in {path})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
