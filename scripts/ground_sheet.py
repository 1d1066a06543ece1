"""Who the tracker takes to be in front where people touch, drawn for a check by eye.

    python scripts/ground_sheet.py ../shared/data/pennfudan/PedMasks --out out/ground

Instance masks (label images, :func:`recontour.pipeline.instance_labels`) say who is who but
not who is in front; ``recontour track --instances`` orders two people in contact by the ground
(:func:`recontour.pipeline.ground_order`: the one whose lowest row is lower in the picture is
nearer the camera). Each ordered pair of every image is drawn, the one taken to be behind in
red, the one in front in green, the image's other people in grey, on contact sheets of 24
(``ground-0.png``, ...); the counts are printed. In front is right where the red outline is cut
where the green passes, or the red is smaller and farther.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import cv2
import numpy as np

from recontour.pipeline import ground_order, instance_labels, read_source

TILE = 230
PER_SHEET = 24


def tile(labels: np.ndarray, behind: int, front: int, caption: str) -> np.ndarray:
    """One pair, cropped to the two and scaled into a TILE-square tile with its caption."""
    image = np.zeros((*labels.shape, 3), np.uint8)
    image[labels > 0] = (60, 60, 60)
    image[labels == behind] = (40, 40, 200)
    image[labels == front] = (40, 180, 40)
    ys, xs = np.nonzero((labels == behind) | (labels == front))
    crop = image[ys.min() : ys.max() + 1, xs.min() : xs.max() + 1]
    scale = (TILE - 10) / max(crop.shape[:2])
    crop = cv2.resize(crop, None, fx=scale, fy=scale, interpolation=cv2.INTER_NEAREST)
    out = np.zeros((TILE, TILE, 3), np.uint8)
    out[: crop.shape[0], : crop.shape[1]] = crop
    cv2.putText(out, caption, (2, TILE - 4), cv2.FONT_HERSHEY_PLAIN, 0.8, (255, 255, 255), 1)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("masks", type=Path, help="a folder of instance masks")
    parser.add_argument("--out", type=Path, required=True, help="folder for the sheets")
    args = parser.parse_args(argv)
    files = sorted(p for p in args.masks.iterdir() if p.is_file())
    tiles: list[np.ndarray] = []
    images = touching = 0
    for path, frame in zip(files, read_source(args.masks, instances=True), strict=False):
        labels = instance_labels(frame)
        images += 1
        pairs = ground_order(labels)
        touching += bool(pairs)
        for behind, front in pairs:
            caption = f"{len(tiles)} {path.stem[:16]} {behind}<{front}"
            tiles.append(tile(labels, behind, front, caption))
    args.out.mkdir(parents=True, exist_ok=True)
    for k in range(0, len(tiles), PER_SHEET):
        sheet = tiles[k : k + PER_SHEET]
        sheet += [np.zeros_like(sheet[0])] * (-len(sheet) % 6)
        rows = [np.hstack(sheet[i : i + 6]) for i in range(0, len(sheet), 6)]
        cv2.imwrite(str(args.out / f"ground-{k // PER_SHEET}.png"), np.vstack(rows))
    print(f"{images} images, {touching} with people ordered by the ground, {len(tiles)} pairs")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
