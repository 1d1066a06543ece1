"""The README's vtest figure: four frames of ``recontour track``'s annotated video, tiled 2 x 2.

    recontour track ../shared/data/video/vtest.mp4 -o out/vtest
    python scripts/vtest_frames.py out/vtest/annotated.mp4 [--frames 62 131 165 209]
        [--out docs/images/vtest-frames.jpg]

Each frame is scaled to 480 px wide; the tracker's annotation already names it (0-based, as in
``tracks.jsonl``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import cv2
import numpy as np

from recontour.pipeline import SourceError, read_source


def read_frames(video: Path, wanted: list[int]) -> dict[int, np.ndarray]:
    """The frames of ``video`` at the indices ``wanted`` (decoded in order by the tracker's own
    reader, :func:`recontour.pipeline.read_source`, which stops at the last one wanted)."""
    got: dict[int, np.ndarray] = {}
    last = max(wanted)
    for index, frame in enumerate(read_source(video, masks=False)):
        if index in wanted:
            got[index] = frame
        if index == last:
            return got
    missing = sorted(set(wanted) - set(got))
    raise SystemExit(f"{video} ends before frames {missing}")


def tile(frames: list[np.ndarray], labels: list[str], width: int = 480) -> np.ndarray:
    """Frames scaled to ``width``, labelled (an empty label: none), two per row (a blank fills an
    odd last row)."""
    cells = []
    for frame, label in zip(frames, labels, strict=True):
        h, w = frame.shape[:2]
        cell = cv2.resize(frame, (width, round(h * width / w)), interpolation=cv2.INTER_AREA)
        if label:
            cv2.putText(cell, label, (8, 24), cv2.FONT_HERSHEY_SIMPLEX, 0.7, (0, 0, 0), 4)
            cv2.putText(cell, label, (8, 24), cv2.FONT_HERSHEY_SIMPLEX, 0.7, (255, 255, 255), 1)
        cells.append(cell)
    if len(cells) % 2:
        cells.append(np.zeros_like(cells[0]))
    rows = [np.hstack(cells[i : i + 2]) for i in range(0, len(cells), 2)]
    return np.vstack(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("video", type=Path, help="annotated.mp4 written by recontour track")
    parser.add_argument("--frames", type=int, nargs="+", default=[62, 131, 165, 209])
    parser.add_argument("--out", type=Path, default=Path("docs/images/vtest-frames.jpg"))
    parser.add_argument(
        "--label", action="store_true", help="write the index on each frame (the tracker does)"
    )
    args = parser.parse_args()
    try:
        frames = read_frames(args.video, args.frames)
    except SourceError as exc:
        raise SystemExit(str(exc)) from None
    labels = [f"frame {i}" if args.label else "" for i in args.frames]
    image = tile([frames[i] for i in args.frames], labels)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(args.out), image, [cv2.IMWRITE_JPEG_QUALITY, 85]):
        raise SystemExit(f"cannot write {args.out}")
    print(f"wrote {args.out} ({image.shape[1]} x {image.shape[0]})")


if __name__ == "__main__":
    main()
