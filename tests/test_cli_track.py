"""``recontour track``, ``recontour demo`` and ``python -m recontour``: exit codes, messages."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

import recontour
from _scripts import script
from recontour.cli import main
from recontour.walkers import Walker, make_scene


@pytest.fixture(scope="module")
def clip(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("clip")
    scene = make_scene(frames=20, walkers=[Walker("right", (60.0, 206.0), 112.0, 3.0)])
    scene.write_masks(folder / "masks")
    scene.write_instances(folder / "instances")
    return scene.write_video(folder / "scene.mp4")


def _error(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert err.startswith("recontour track: error:") and err.count("\n") == 1
    return err


def test_track_video(clip: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    assert main(["track", str(clip), "-o", str(out), "-q"]) == 0
    for name in ("tracks.jsonl", "annotated.mp4", "summary.json"):
        assert (out / name).exists()
    assert json.loads((out / "summary.json").read_text())["frames"] == 20
    assert capsys.readouterr().out == ""  # --quiet


def test_track_masks(clip: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    assert main(["track", "--masks", str(clip.parent / "masks"), "-o", str(out), "--no-video"]) == 0
    assert len((out / "tracks.jsonl").read_text().splitlines()) == 20
    assert not (out / "annotated.mp4").exists()
    assert "frames" in capsys.readouterr().out


def test_track_instances(clip: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    folder = clip.parent / "instances"
    assert main(["track", "--instances", str(folder), "-o", str(out), "--no-video", "-q"]) == 0
    records = [json.loads(line) for line in (out / "tracks.jsonl").read_text().splitlines()]
    assert len(records) == 20
    ids = {t["id"] for r in records for t in r["targets"]}
    assert ids == {1}  # the walker's own id (0 + 1), as written in the label images
    summary = json.loads((out / "summary.json").read_text())
    assert summary["people"] == 1


def test_bad_instances(clip: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import cv2
    import numpy as np

    floats = tmp_path / "floats"
    floats.mkdir()
    cv2.imwrite(str(floats / "f.tif"), np.ones((8, 8), np.float32))
    assert main(["track", "--instances", str(floats), "-o", str(tmp_path / "o")]) == 2
    assert "integer ids" in _error(capsys)
    assert not (tmp_path / "o").exists()
    assert main(["track", "--instances", str(clip), "-o", str(tmp_path / "o")]) == 2
    assert "--instances needs a folder" in _error(capsys)


def test_missing_video(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["track", str(tmp_path / "nope.mp4"), "-o", str(tmp_path / "o")]) == 2
    assert "no such file" in _error(capsys)
    assert not (tmp_path / "o").exists()  # nothing written for a bad input


def test_unreadable_and_empty_video(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    empty = tmp_path / "empty.mp4"
    empty.write_bytes(b"")
    assert main(["track", str(empty), "-o", str(tmp_path / "o")]) == 2
    _error(capsys)
    junk = tmp_path / "junk.mp4"
    junk.write_bytes(b"this is not a video" * 100)
    assert main(["track", str(junk), "-o", str(tmp_path / "o")]) == 2
    _error(capsys)


def test_the_tracker_s_options_reach_the_run(
    clip: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from recontour import pipeline

    seen: list[dict[str, object]] = []
    monkeypatch.setattr(pipeline, "run", lambda *a, **kw: seen.append(kw))
    flags = ["--no-known-size", "--tie-margin", "0", "--join-gap", "0.3", "--own-recovery", "0"]
    flags += ["--own-veto", "--no-ground-order", "--steady-factor", "1.5"]
    for extra in ([], flags):
        assert main(["track", str(clip), "-o", str(tmp_path / "o"), "-q", *extra]) == 0
    assert [kw["known_size"] for kw in seen] == [True, False]
    assert (seen[1]["tie_margin"], seen[1]["join_gap"], seen[1]["own_recovery"]) == (0.0, 0.3, 0)
    assert seen[0]["tie_margin"] == pipeline.TrackConfig().tie_margin
    assert seen[0]["own_recovery"] == pipeline.TrackConfig().own_recovery
    assert (seen[0]["own_veto"], seen[1]["own_veto"]) == (False, True)
    assert (seen[0]["ground_order"], seen[1]["ground_order"]) == (True, False)
    assert (seen[0]["steady_factor"], seen[1]["steady_factor"]) == (1.25, 1.5)


def test_models_by_name_or_file(
    clip: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from recontour import pipeline
    from recontour.models import pose_models, save_models

    seen: list[Any] = []
    monkeypatch.setattr(pipeline, "run", lambda *a, **kw: seen.append(kw.get("models")))
    few = tmp_path / "few.json"
    save_models(pose_models()[:2], few)
    for value in ("poses", "pedestrian", str(few)):
        assert main(["track", str(clip), "-o", str(tmp_path / "o"), "-q", "--models", value]) == 0
    names = [[m.name for m in models] for models in seen]
    assert names[0] == [m.name for m in pose_models()]
    assert names[1] == [m.name for m in recontour.pedestrian_models()]
    assert names[2] == [m.name for m in pose_models()[:2]]
    assert main(["track", str(clip), "-o", str(tmp_path / "o"), "--models", "posse"]) == 2
    assert "posse" in _error(capsys)


def test_mask_folder_without_images(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "masks").mkdir()
    (tmp_path / "masks" / "notes.txt").write_text("no images here")
    assert main(["track", "--masks", str(tmp_path / "masks"), "-o", str(tmp_path / "o")]) == 2
    assert "no mask images" in _error(capsys)


def test_unwritable_outdir(clip: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    assert main(["track", str(clip), "-o", str(blocker), "-q"]) == 2
    assert "cannot" in _error(capsys)
    assert main(["track", str(clip), "-o", str(blocker / "sub"), "-q"]) == 2
    _error(capsys)


def test_video_or_masks(clip: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["track", "-o", str(tmp_path / "o")]) == 2
    assert "one of a VIDEO" in _error(capsys)
    masks = str(clip.parent / "masks")
    assert main(["track", str(clip), "--masks", masks, "-o", str(tmp_path / "o")]) == 2
    _error(capsys)
    instances = str(clip.parent / "instances")
    assert main(["track", "--masks", masks, "--instances", instances, "-o", str(tmp_path)]) == 2
    _error(capsys)


def test_bad_confirm(clip: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for k, n in (("0", "3"), ("4", "3")):
        argv = ["track", str(clip), "-o", str(tmp_path / "o"), "--confirm", k, n]
        assert main(argv) == 2
        assert "--confirm K N needs 1 <= K <= N" in _error(capsys)
    assert not (tmp_path / "o").exists()


def test_bad_own_recovery(clip: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for value in ("-1", "25"):
        argv = ["track", str(clip), "-o", str(tmp_path / "o"), "--own-recovery", value]
        assert main(argv) == 2
        assert "--own-recovery must be between 0 and 24" in _error(capsys)
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("flag", ["--join-gap", "--tie-margin"])
def test_bad_fraction(
    flag: str, clip: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for value in ("-0.5", "nan", "inf"):
        argv = ["track", str(clip), "-o", str(tmp_path / "o"), flag, value]
        assert main(argv) == 2
        assert f"{flag} must be finite and at least 0" in _error(capsys)
    assert not (tmp_path / "o").exists()


def test_instance_class_needs_instances(
    clip: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["track", str(clip), "-o", str(tmp_path / "o"), "--instance-class", "2"]) == 2
    assert "--instance-class needs --instances" in _error(capsys)
    folder = str(clip.parent / "instances")
    argv = ["track", "--instances", folder, "-o", str(tmp_path / "o"), "--instance-class", "-1"]
    assert main(argv) == 2
    _error(capsys)
    assert not (tmp_path / "o").exists()
    argv = ["track", "--instances", folder, "-o", str(tmp_path / "o"), "-q", "--no-video"]
    assert main([*argv, "--instance-class", "0"]) == 0  # the walker's id 1 is class 0
    lines = (tmp_path / "o" / "tracks.jsonl").read_text().splitlines()
    assert {t["id"] for line in lines for t in json.loads(line)["targets"]} == {1}
    assert main([*argv, "--instance-class", "2"]) == 0  # nobody of class 2
    lines = (tmp_path / "o" / "tracks.jsonl").read_text().splitlines()
    assert all(not json.loads(line)["targets"] for line in lines)


def test_bad_steady_factor(clip: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for value in ("0", "-1", "nan", "inf"):
        argv = ["track", str(clip), "-o", str(tmp_path / "o"), "--steady-factor", value]
        assert main(argv) == 2
        assert "--steady-factor must be finite and above 0" in _error(capsys)
    assert not (tmp_path / "o").exists()
    with pytest.raises(ValueError, match="steady_factor"):
        recontour.pipeline.TrackConfig(steady_factor=0.0)


def test_demo(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "demo"
    assert main(["demo", "-o", str(out), "-q", "--frames", "30", "--no-video"]) == 0
    text = capsys.readouterr().out
    assert str(out) in text and "people found" in text
    assert "from the exact instance masks (--instances)" in text
    for name in ("tracks.jsonl", "summary.json", "truth.jsonl", "score.json"):
        assert (out / name).exists()
    assert main(["demo", "-o", str(out), "--frames", "3"]) == 2


def test_python_dash_m_runs_the_same_command_line() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "recontour", "--version"], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == f"recontour {recontour.__version__}"


def test_flag_diff_counts_and_draws_what_two_runs_flag_differently(
    clip: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    flag_diff = script("flag_diff")
    square = [[20.0, 20.0], [40.0, 20.0], [40.0, 60.0], [20.0, 60.0]]

    def target(box: list[int], occluded: bool, merged: tuple[int, ...] = ()) -> dict[str, Any]:
        regions = [[3, 1]] if occluded else []  # a run that wraps: points 3 and 0
        return {
            "bbox": box,
            "occluded": occluded,
            "regions": regions,
            "contour": square,
            "merged_ids": list(merged),
        }

    person, other, at_border = [10, 10, 30, 50], [50, 5, 9, 9], [0, 5, 9, 9]
    for name, flags in {"a": (True, False, True, True), "b": (False, False, True, False)}.items():
        frames = [
            [target(person, flags[0]), target(at_border, True)],
            [target(person, flags[1]), target(other, flags[2])],
            [target(person, flags[3], merged=(4,))],
        ]
        (tmp_path / name).mkdir()
        lines = [json.dumps({"frame": i, "targets": t}) for i, t in enumerate(frames)]
        (tmp_path / name / "tracks.jsonl").write_text("\n".join(lines))
    runs = [str(tmp_path / "a"), str(tmp_path / "b")]
    assert flag_diff.main([str(clip), *runs, "--out", str(tmp_path / "d")]) == 0
    out = capsys.readouterr().out
    # lone and clear of the border: frame 0's first, frame 1's two (the box at x = 0 touches
    # the border, frame 2's is merged)
    assert "3 lone detections clear of the border in both runs; both flag 1" in out
    assert "only a: 1" in out and "only b: 0" in out
    assert (tmp_path / "d" / "only-a.jpg").is_file() and (tmp_path / "d" / "only-b.jpg").is_file()
    points = flag_diff.flagged_points(target(person, True))
    assert points.tolist() == [square[3], square[0]]


def test_ground_sheet_draws_the_pairs_the_ground_orders(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import cv2
    import numpy as np

    sheet = script("ground_sheet")
    folder = tmp_path / "masks"
    folder.mkdir()
    pair = np.zeros((200, 200), np.uint16)
    pair[20:150, 20:60] = 1  # behind 2 (its lowest row higher)
    pair[30:170, 60:100] = 2
    pair[40:150, 140:170] = 3  # alone
    cv2.imwrite(str(folder / "a.png"), pair)
    cv2.imwrite(str(folder / "b.png"), np.where(pair == 3, 3, 0).astype(np.uint16))
    assert sheet.main([str(folder), "--out", str(tmp_path / "out")]) == 0
    assert "2 images, 1 with people ordered by the ground, 1 pairs" in capsys.readouterr().out
    drawn = cv2.imread(str(tmp_path / "out" / "ground-0.png"))
    assert drawn.shape == (sheet.TILE, 6 * sheet.TILE, 3)
    assert (drawn == (40, 40, 200)).all(axis=2).any() and (drawn == (40, 180, 40)).all(axis=2).any()


def test_a_stream_url_is_read_as_the_video_is(
    clip: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["track", str(clip), "-o", str(tmp_path / "a"), "-q", "--no-video"]) == 0
    url = clip.resolve().as_uri()  # file:///...: a URL OpenCV's FFmpeg backend opens
    assert main(["track", url, "-o", str(tmp_path / "b"), "-q", "--no-video"]) == 0
    a, b = ((tmp_path / d / "tracks.jsonl").read_text() for d in "ab")
    assert a == b and len(a.splitlines()) == 20


def test_max_frames_stops_the_run(clip: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    assert main(["track", str(clip), "-o", str(out), "-q", "--max-frames", "7"]) == 0
    assert len((out / "tracks.jsonl").read_text().splitlines()) == 7
    assert json.loads((out / "summary.json").read_text())["frames"] == 7
    whole = tmp_path / "whole"
    assert main(["track", str(clip), "-o", str(whole), "-q", "--max-frames", "99"]) == 0
    assert len((whole / "tracks.jsonl").read_text().splitlines()) == 20


def _fps(video: Path) -> float:
    import cv2

    capture = cv2.VideoCapture(str(video))
    rate = float(capture.get(cv2.CAP_PROP_FPS))
    capture.release()
    return rate


def test_the_annotated_video_keeps_the_source_s_frame_rate(clip: Path, tmp_path: Path) -> None:
    import cv2

    source = cv2.VideoCapture(str(clip))
    fast = tmp_path / "fast.mp4"
    writer = cv2.VideoWriter(str(fast), cv2.VideoWriter.fourcc(*"mp4v"), 25.0, (320, 240))
    ok, frame = source.read()
    while ok:
        writer.write(cv2.resize(frame, (320, 240)))
        ok, frame = source.read()
    writer.release()
    source.release()
    assert main(["track", str(fast), "-o", str(tmp_path / "a"), "-q"]) == 0
    assert _fps(tmp_path / "a" / "annotated.mp4") == pytest.approx(25.0)
    assert main(["track", str(fast), "-o", str(tmp_path / "b"), "-q", "--fps", "5"]) == 0
    assert _fps(tmp_path / "b" / "annotated.mp4") == pytest.approx(5.0)
    masks = str(clip.parent / "masks")
    assert main(["track", "--masks", masks, "-o", str(tmp_path / "c"), "-q"]) == 0
    assert _fps(tmp_path / "c" / "annotated.mp4") == pytest.approx(10.0)  # no rate of its own


def test_bad_streams_and_rates(
    clip: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "o"
    assert main(["track", "http://127.0.0.1:1/none.mp4", "-o", str(out)]) == 2
    assert "cannot open the stream http://127.0.0.1:1/none.mp4" in _error(capsys)
    assert not out.exists()
    for argv, message in (
        (["--fps", "0"], "--fps must be finite and above 0"),
        (["--fps", "inf"], "--fps must be finite and above 0"),
        (["--max-frames", "0"], "--max-frames must be at least 1"),
    ):
        assert main(["track", str(clip), "-o", str(out), *argv]) == 2
        assert message in _error(capsys)
    with pytest.raises(ValueError, match="fps must be finite"):
        recontour.pipeline.run(clip, out, fps=-1.0)
    with pytest.raises(ValueError, match="max_frames must be at least 1"):
        recontour.pipeline.run(clip, out, max_frames=0)


def test_what_names_a_stream(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from recontour.pipeline import SourceError, read_source, stream_source

    assert stream_source("rtsp://10.0.0.7:554/s") == "rtsp://10.0.0.7:554/s"
    assert stream_source("HTTP://cam/video.mjpg") == "HTTP://cam/video.mjpg"
    assert stream_source(2) == 2 and stream_source("2") == 2  # a camera's index
    assert stream_source(True) is None  # not camera 1
    assert stream_source(Path("rtsp://x")) is None  # a Path is a path
    assert stream_source("videos/a.mp4") is None and stream_source("C:/a.mp4") is None
    monkeypatch.chdir(tmp_path)
    (tmp_path / "3").write_bytes(b"")
    assert stream_source("3") is None  # a file of that name comes first
    with pytest.raises(SourceError, match="--masks needs a folder of images, not the stream"):
        next(read_source("rtsp://x/y", masks=True))
