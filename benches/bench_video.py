"""Video benchmark: ``recontour track`` against a bare OpenCV loop over the same file.

The bare loop is what any tracker pays anyway: decode, MOG2 background subtraction and
``cv2.findContours``, nothing else. ``recontour track`` adds mask cleaning, tracking, model
selection, occlusion detection and recovery, and its outputs. Each runs in its own subprocess,
one after the other in the same run; the frame rate is frames over the subprocess's wall time
(interpreter start and imports included, stated separately as the in-process rate where the
program reports it), the peak memory is the subprocess's ``ru_maxrss`` (``os.wait4``).

Run from the repository root::

    python benches/bench_video.py                    # the whole vtest.mp4 through the CLI
    python benches/bench_video.py --frames 200       # first 200 frames, pipeline's Python API
    python benches/bench_video.py --out out/bench_video.json

Without ``recontour.pipeline`` (or the ``track`` command) the recontour side is skipped with a
message and only the bare loop is measured.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
VIDEO = ROOT.parent / "shared" / "data" / "video" / "vtest.mp4"

# The same MOG2 settings as `recontour track`'s defaults (history 200, variance threshold 16,
# shadows detected).
BARE = r"""
import json, sys, time
import cv2
path, limit = sys.argv[1], int(sys.argv[2])
t0 = time.perf_counter()
cap = cv2.VideoCapture(path)
mog = cv2.createBackgroundSubtractorMOG2(history=200, varThreshold=16, detectShadows=True)
frames = contours = 0
while limit <= 0 or frames < limit:
    ok, frame = cap.read()
    if not ok:
        break
    mask = mog.apply(frame)
    found, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    contours += len(found)
    frames += 1
print(json.dumps({"frames": frames, "seconds": time.perf_counter() - t0, "contours": contours}))
"""

# The pipeline's Python API over the first `limit` frames (no output files).
API = r"""
import itertools, json, sys, time
t0 = time.perf_counter()
from recontour.pipeline import track
path, limit = sys.argv[1], int(sys.argv[2])
frames = people = occluded = 0
results = track(path)
if limit > 0:
    results = itertools.islice(results, limit)
for r in results:
    frames += 1
    people += len(r.targets)
    occluded += sum(t.occluded for t in r.targets)
print(json.dumps({"frames": frames, "seconds": time.perf_counter() - t0, "people": people,
                  "occluded": occluded}))
"""


def run_measured(cmd: list[str]) -> dict[str, Any]:
    """Runs ``cmd`` as a direct child and reaps it with ``os.wait4`` for its own rusage."""
    t0 = time.perf_counter()
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        pid = os.posix_spawn(
            cmd[0],
            cmd,
            os.environ,
            file_actions=[
                (os.POSIX_SPAWN_DUP2, out.fileno(), 1),
                (os.POSIX_SPAWN_DUP2, err.fileno(), 2),
            ],
        )
        _, status, usage = os.wait4(pid, 0)
        wall = time.perf_counter() - t0
        out.seek(0)
        err.seek(0)
        return {
            "wall": wall,
            "rc": os.waitstatus_to_exitcode(status),
            "maxrss_mib": usage.ru_maxrss / 1024,  # KiB on Linux
            "cpu": usage.ru_utime + usage.ru_stime,
            "stdout": out.read(),
            "stderr": err.read(),
        }


def count_frames(video: Path) -> int:
    import cv2

    cap = cv2.VideoCapture(str(video))
    n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
    cap.release()
    return n


def have_pipeline() -> str | None:
    """None if the pipeline and its CLI are there, else why not."""
    try:
        import recontour.pipeline as pipeline  # noqa: F401
    except ImportError as exc:
        return f"recontour.pipeline is not importable ({exc})"
    import contextlib
    import io

    from recontour.cli import build_parser

    try:
        with contextlib.redirect_stderr(io.StringIO()):
            build_parser().parse_args(["track", "video.mp4", "-o", "out"])
    except SystemExit:
        return "the CLI has no 'track VIDEO -o OUT' command"
    return None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--video", type=Path, default=VIDEO, help=f"default {VIDEO}")
    ap.add_argument(
        "--frames",
        type=int,
        default=0,
        help="only the first N frames, through the pipeline's Python API (0: the "
        "whole file through `recontour track`)",
    )
    ap.add_argument(
        "--write-video",
        action="store_true",
        help="let `recontour track` write annotated.mp4 too (default --no-video)",
    )
    ap.add_argument(
        "--track-args",
        default="",
        metavar="ARGS",
        help="more options for `recontour track`, one string (e.g. '--own-recovery 0')",
    )
    ap.add_argument("--out", type=Path, help="write the results as JSON here")
    args = ap.parse_args(argv)
    if not args.video.exists():
        print(f"skipped: {args.video} is absent", file=sys.stderr)
        return 0
    total = count_frames(args.video)
    frames = args.frames if args.frames > 0 else total
    py = sys.executable

    bare = run_measured([py, "-c", BARE, str(args.video), str(args.frames)])
    if bare["rc"] != 0:
        print(
            f"the bare OpenCV loop failed (exit {bare['rc']}):\n{bare['stderr']}", file=sys.stderr
        )
        return 1
    bare_info = json.loads(bare["stdout"])
    results: dict[str, Any] = {
        "video": str(args.video),
        "frames": bare_info["frames"],
        "bare": {
            "wall_s": bare["wall"],
            "fps_wall": bare_info["frames"] / bare["wall"],
            "fps_loop": bare_info["frames"] / bare_info["seconds"],
            "maxrss_mib": bare["maxrss_mib"],
            "cpu_s": bare["cpu"],
        },
    }
    why = have_pipeline()
    if why is not None:
        print(f"recontour side skipped: {why}", file=sys.stderr)
        results["recontour"] = {"skipped": why}
    else:
        if args.frames > 0:
            ours = run_measured([py, "-c", API, str(args.video), str(args.frames)])
            how = f"recontour.pipeline.track, first {args.frames} frames, no outputs"
        else:
            tmp = Path(tempfile.mkdtemp(prefix="bench_video_"))
            exe = shutil.which("recontour")
            base = [exe] if exe else [py, "-m", "recontour.cli"]
            cmd = [*base, "track", str(args.video), "-o", str(tmp), "-q"]
            cmd += shlex.split(args.track_args)
            if not args.write_video:
                cmd.append("--no-video")
            ours = run_measured(cmd)
            how = " ".join(["recontour", *cmd[len(base) :]])
        if ours["rc"] != 0:
            print(f"{how} failed (exit {ours['rc']}):\n{ours['stderr']}", file=sys.stderr)
            return 1
        inner: float | None = None
        extra: dict[str, Any] = {}
        if args.frames > 0:
            info = json.loads(ours["stdout"])
            done = info["frames"]
            inner = done / info["seconds"]
            extra = {"people_per_frame": info["people"] / max(done, 1)}
        else:
            summary = json.loads((tmp / "summary.json").read_text(encoding="utf-8"))
            done = int(summary.get("frames", frames))
            inner = float(summary["fps"]) if summary.get("fps") else None
            extra = {"people_per_frame": summary.get("detections", 0) / max(done, 1)}
            shutil.rmtree(tmp, ignore_errors=True)
        results["recontour"] = {
            "how": how,
            "frames": done,
            "wall_s": ours["wall"],
            "fps_wall": done / ours["wall"],
            "fps_reported": inner,
            "maxrss_mib": ours["maxrss_mib"],
            "cpu_s": ours["cpu"],
            **extra,
        }
        b, r = results["bare"], results["recontour"]
        results["time_ratio"] = b["fps_wall"] / r["fps_wall"]
        results["memory_ratio"] = r["maxrss_mib"] / b["maxrss_mib"]

    b = results["bare"]
    print(f"{args.video.name}: {results['frames']} of {total} frames")
    print("| what | fps (wall) | fps (in-process) | peak RSS MiB | CPU s |")
    print("|---|---|---|---|---|")
    print(
        f"| bare OpenCV (decode + MOG2 + findContours) | {b['fps_wall']:.1f} | "
        f"{b['fps_loop']:.1f} | {b['maxrss_mib']:.0f} | {b['cpu_s']:.1f} |"
    )
    r = results["recontour"]
    if "skipped" not in r:
        inner_s = f"{r['fps_reported']:.1f}" if r["fps_reported"] else "-"
        print(
            f"| {r['how']} | {r['fps_wall']:.1f} | {inner_s} | {r['maxrss_mib']:.0f} | "
            f"{r['cpu_s']:.1f} |"
        )
        print(
            f"\ntime ratio (bare fps / recontour fps): {results['time_ratio']:.2f} "
            f"(target <= 2); memory ratio: {results['memory_ratio']:.2f} (target <= 1.5)"
        )
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(results, indent=2) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
