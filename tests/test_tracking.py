"""The tracking benchmark (recontour.tracking): real silhouette walkers in generated scenes, and
the tracker scored on them."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from _cli import evaluate_args
from _data import ROOT
from recontour import evaluation as ev
from recontour import tracking
from recontour.cli import UserError
from recontour.models import HELD_OUT

HAVE_GAIT = (ROOT / "gait").is_dir()
needs_gait = pytest.mark.skipif(not HAVE_GAIT, reason=f"gait silhouettes not found under {ROOT}")


def test_figures_group_needs_no_data_and_scores_the_tracker() -> None:
    # the demo's layout with the procedural figures: the tracker finds the pole and the
    # crossing, and flags few clear frames (bounds a tracker that flags everything, or
    # nothing, would miss)
    seen: list[tuple[str, str, str]] = []
    report = tracking.evaluate_tracking(
        None,
        configs=["default"],
        groups=["figures"],
        layouts=["crossing"],
        progress=False,
        on_result=lambda c, g, layout, _: seen.append((c, g, layout)),
    )
    assert seen == [("default", "figures", "crossing")]
    s = report["configs"]["default"]["figures"]["total"]
    assert s["people"] == 3 and s["people_found"] == 3 and s["frames"] == 96
    assert s["pole_frames"] >= 15 and s["pole_found"] >= 0.5 * s["pole_frames"]
    assert s["crossing_frames"] >= 15 and s["crossing_found"] >= 0.7 * s["crossing_frames"]
    assert s["clear_frames"] >= 100 and s["false_alarms"] <= 0.35 * s["clear_frames"]
    assert 0.1 < s["pole_located"] <= 1.0 and s["recovery_error"] > 0
    assert "| default | figures |" in tracking.markdown(report)


def test_a_person_first_seen_behind_a_pole_is_one_person() -> None:
    # the figure walking towards the camera is cut in two by the pole from its first frame:
    # no track has seen it whole, so only the pair join (no size vouches for it) makes it one
    # person, its bridges reported occluded and only them (63 fragments, the pole found in 23
    # of 75 frames, before the pair join; 0.69 of the flags at the pole with the detector's own
    # flags reported too)
    report = tracking.evaluate_tracking(
        None, configs=["default"], groups=["figures"], layouts=["front-pole"], progress=False
    )
    s = report["configs"]["default"]["figures"]["total"]
    assert s["pole_frames"] >= 60 and s["pole_found"] >= 0.8 * s["pole_frames"]
    assert s["fragments"] <= 20 and s["id_switches"] <= 4
    assert s["pole_located"] >= 0.85 and s["false_alarms"] <= 0.3 * s["clear_frames"]


def test_the_low_wall_hides_legs() -> None:
    scene = tracking.scenes(None, groups=["figures"], layouts=["low-wall"])[("figures", "low-wall")]
    _, (wall,) = tracking.LAYOUTS["low-wall"]
    behind = [p for people in scene.truth for p in people if "pole" in p.occluders]
    assert len(behind) >= 60
    for p in behind:
        ys = np.flatnonzero(p.mask.any(axis=1))
        assert ys.max() >= wall[1] > ys.min() + 0.5 * (ys.max() - ys.min())  # the lower half
        assert 0 < p.pole_hidden < 0.5


def test_noisy_instances_move_outlines_only() -> None:
    scene = tracking.scenes(None, groups=["figures"], layouts=["crossing"])[("figures", "crossing")]
    frame = next(i for i, people in enumerate(scene.truth) if len(people) >= 2)
    exact = scene.instances(frame).astype(np.int64)
    rng = np.random.default_rng(0)
    noisy = tracking.noisy_instances(scene, frame, 1.5, rng).astype(np.int64)
    assert set(np.unique(noisy)) == set(np.unique(exact))  # the same people
    changed = noisy != exact
    assert 0 < changed.mean() < 0.05
    # only near an outline: within 5 px of a pixel whose id differs from a neighbour's
    edges = np.zeros(exact.shape, bool)
    edges[:, 1:] |= exact[:, 1:] != exact[:, :-1]
    edges[1:, :] |= exact[1:, :] != exact[:-1, :]
    near = cv2.dilate(edges.astype(np.uint8), np.ones((11, 11), np.uint8)).astype(bool)
    assert not (changed & ~near).any()
    again = tracking.noisy_instances(scene, frame, 1.5, np.random.default_rng(0))
    assert np.array_equal(again, noisy)  # seeded
    assert np.array_equal(tracking.noisy_instances(scene, frame, 0.0, rng), exact)


def test_unknown_names_are_refused() -> None:
    with pytest.raises(ValueError, match="unknown configuration"):
        tracking.evaluate_tracking(None, configs=["fast"], groups=["figures"])
    with pytest.raises(ValueError, match="unknown layout"):
        tracking.scenes(None, groups=["figures"], layouts=["beach"])
    with pytest.raises(ValueError, match="unknown group"):
        tracking.scenes(None, groups=["cartoons"])
    with pytest.raises(ValueError, match="needs the data folder"):
        tracking.scenes(None, groups=["real"])


def test_sequences_are_held_out() -> None:
    for rel, _ in tracking.SEQUENCES.values():
        assert any(rel.startswith(h.rstrip("/")) for h in HELD_OUT), rel
    for slots, _ in tracking.LAYOUTS.values():
        assert all(s.sequence in tracking.SEQUENCES for s in slots)


@needs_gait
def test_real_sequences_and_scenes(tmp_path: Path) -> None:
    seqs = tracking.held_out_sequences(ROOT)
    assert len(seqs["side-coat"]) == 63
    assert all(len(seqs[f"front-{k}"]) == 53 for k in range(1, 5))
    a = tracking.scenes(ROOT, groups=["real"], layouts=["two-poles"], frames=30)
    b = tracking.scenes(ROOT, groups=["real"], layouts=["two-poles"], frames=30)
    for fa, fb in zip(
        a[("real", "two-poles")].frames, b[("real", "two-poles")].frames, strict=True
    ):
        np.testing.assert_array_equal(fa, fb)
    report = tracking.evaluate_tracking(
        ROOT, tmp_path, configs=["default"], groups=["real"], layouts=["crossing"], progress=False
    )
    s = report["configs"]["default"]["real"]["total"]
    assert s["pole_frames"] >= 15 and s["pole_found"] >= 0.5 * s["pole_frames"]
    assert s["crossing_found"] >= 0.7 * s["crossing_frames"] > 0
    assert s["false_alarms"] <= 0.4 * s["clear_frames"]
    saved = json.loads((tmp_path / "summary.json").read_text())
    assert saved["configs"]["default"]["real"]["total"] == s
    assert (tmp_path / "summary.md").read_text().startswith("# The tracker on real people")


def test_cli_user_errors(tmp_path: Path) -> None:
    for argv, match in (
        (["--data", str(tmp_path / "nowhere")], "no such data folder"),
        (["--data", str(tmp_path)], "no such file or folder"),
        (["--data", str(tmp_path), "--levels", "20"], "--levels is not an option"),
        (["--data", str(tmp_path), "--members", "2"], "--members is not an option"),
        (["--data", str(tmp_path), "--methods", "ours-13"], "unknown configuration ours-13"),
        (["--data", str(tmp_path), "--layouts", "beach"], "unknown layout beach"),
    ):
        with pytest.raises(UserError, match=match):
            ev.run(evaluate_args(["evaluate", "tracking", *argv]))
