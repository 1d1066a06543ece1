"""The held-out pedestrian benchmark (recontour.people) and the tracker's single-frame detector
it measures (recontour.pipeline.detect_person)."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pytest

import recontour
from _cli import evaluate_args
from _data import ROOT
from _scripts import script
from recontour import evaluation as ev
from recontour import people
from recontour._geometry import signed_area
from recontour.cli import UserError
from recontour.models import HELD_OUT, pedestrian_models, pose_models, rank_models
from recontour.occlusion import KINDS as SHAPE_KINDS
from recontour.occlusion import prepare
from recontour.pipeline import CONTACT_SHARE, TrackConfig, detect_person, detector_params

HAVE_PEOPLE = (ROOT / "pennfudan" / "PedMasks").is_dir() and (ROOT / "gait").is_dir()
needs_people = pytest.mark.skipif(
    not HAVE_PEOPLE, reason=f"Penn-Fudan and gait silhouettes not found under {ROOT}"
)


def _flagged(det: recontour.Detection) -> int:
    return int(np.count_nonzero(det.target_occluded)) if det.occluded else 0


def _walker() -> np.ndarray:
    """A right-walking model's outline, larger and moved, with a box added over its back."""
    m = next(m for m in pedestrian_models() if m.name == "right-walking").points * 2.0 + 40
    x0, y0 = m.min(axis=0)
    x1, y1 = m.max(axis=0)
    mid = (y0 + y1) / 2
    box = (m[:, 0] > x1 - 0.35 * (x1 - x0)) & (np.abs(m[:, 1] - mid) < 0.2 * (y1 - y0))
    out = m.copy()
    out[box, 0] = x1 + 0.25 * (x1 - x0)  # pushed out: a flat-fronted block beside the body
    return out


# ------------------------------------------------------------------------------------------
# detect_person: the tracker's detector for one frame
# ------------------------------------------------------------------------------------------


def test_detect_person_on_a_model_itself_finds_nothing_and_names_it() -> None:
    for m in pedestrian_models():
        det, model = detect_person(m.points * 3 + 7)
        assert not det.occluded
        assert model.name == m.name


def test_detect_person_keeps_the_tied_model_that_flags_least() -> None:
    target = _walker()
    models = [m for m in pedestrian_models() if m.name in ("front-walking", "left-walking")]
    ranked = sorted(rank_models(target, models), key=lambda md: md[1])
    p = detector_params(TrackConfig())
    each = recontour.detect_many([m.points for m, _ in ranked], [target] * 2, params=p,
                                 allow_mirror=False)  # fmt: skip
    counts = [_flagged(d) for d in each]
    assert counts[1] < counts[0]  # the less dissimilar model flags more: the tie decides
    det, model = detect_person(target, config=TrackConfig(tie_margin=100.0), models=models)
    assert (model.name, _flagged(det)) == (ranked[1][0].name, counts[1])
    # No tie: the least dissimilar model alone.
    alone, first = detect_person(target, config=TrackConfig(tie_margin=0.0), models=models)
    assert first.name == ranked[0][0].name
    assert np.array_equal(alone.target_occluded, each[0].target_occluded)


def test_detect_person_uses_the_tracker_settings_and_steady_thresholds() -> None:
    cfg = TrackConfig()
    p = detector_params(cfg)
    assert (p.junction_angle, p.arc_candidates, p.opposite_sides, p.pairing_angle) == (
        cfg.junction_angle, cfg.arc_candidates, cfg.opposite_sides, cfg.pairing_angle,
    )  # fmt: skip
    assert detector_params(cfg, recontour.Params(n=64)).n == 64
    target = _walker()
    model = detect_person(target, config=TrackConfig(tie_margin=0.0))[1]
    for steady, factor in ((False, 1.0), (True, cfg.steady_factor)):
        det, _ = detect_person(target, config=TrackConfig(tie_margin=0.0), steady=steady)
        q = p.replace(residual_high=p.residual_high * factor, residual_low=p.residual_low * factor)
        want = recontour.detect(model.points, target, params=q, allow_mirror=False)
        assert np.array_equal(det.target_occluded, want.target_occluded)
    with pytest.raises(ValueError, match="m >= 3"):
        detect_person([[0.0, 0.0], [1.0, 1.0]])


def test_the_pose_templates_path_is_detect_best_over_the_pose_models() -> None:
    """``poses-13`` detects through one compiled set; recontour.detect_best over the pose models
    gives the same detection (the shortlist, the detections and the ranking)."""
    spec = people.METHODS["poses-13"]
    options = {k: v for k, v in spec.items() if k not in ("detector", "templates")}
    for target in (_walker(), pedestrian_models()[1].points * 150 + 20):
        det, _, error, alternatives = people._detect(spec, target, "unused")
        assert error == "" and det is not None
        assert len(alternatives) == 13 and sum(a is det for a in alternatives) == 1
        best = recontour.detect_best(
            [m.points for m in pose_models()], target, shortlist=13, **options
        )
        np.testing.assert_array_equal(det.target_occluded, best.detection.target_occluded)
        np.testing.assert_array_equal(det.recovered, best.detection.recovered)
        assert det.dissimilarity == best.detection.dissimilarity


def test_the_sized_pose_templates_hold_the_aligned_model_to_the_person_s_size() -> None:
    """``poses-13-sized`` is ``poses-13`` with ``size_range`` from the person's size: the same
    as detect_best over the pose models given that range, every template's alignment in it."""
    spec = people.METHODS["poses-13-sized"]
    assert {k: v for k, v in spec.items() if k != "known_size"} == people.METHODS["poses-13"]
    options = {k: v for k, v in spec.items() if k not in ("detector", "templates", "known_size")}
    target = _walker()
    size = 1.6 * float(np.sqrt(abs(signed_area(target))))  # a larger person, partly hidden
    det, _, error, alternatives = people._detect(spec, target, "unused", size)
    assert error == "" and det is not None
    lo, hi = recontour.size_range(size)
    for a in alternatives:
        assert lo * (1 - 1e-9) <= np.sqrt(abs(signed_area(a.aligned_model))) <= hi * (1 + 1e-9)
    best = recontour.detect_best(
        [m.points for m in pose_models()], target, shortlist=13, size_range=(lo, hi), **options
    )
    np.testing.assert_array_equal(det.target_occluded, best.detection.target_occluded)
    np.testing.assert_array_equal(det.recovered, best.detection.recovered)
    # Without a size the spec is poses-13's.
    free, *_ = people._detect(spec, target, "unused")
    plain, *_ = people._detect(people.METHODS["poses-13"], target, "unused")
    assert free is not None and plain is not None
    np.testing.assert_array_equal(free.target_occluded, plain.target_occluded)


def test_the_sized_tracker_detector_is_detect_person_with_the_size_range() -> None:
    target = _walker()
    size = 1.5 * float(np.sqrt(abs(signed_area(target))))
    det, _, error, _ = people._detect(people.METHODS["models-sized"], target, "", size)
    assert error == "" and det is not None
    bounds = recontour.size_range(size)
    want, _ = detect_person(target, params=recontour.Params(size_range=bounds))
    np.testing.assert_array_equal(det.aligned_model, want.aligned_model)
    lo, hi = bounds  # the aligned model may sit on a bound, to the last bits of a float
    assert lo * (1 - 1e-9) <= np.sqrt(abs(signed_area(det.aligned_model))) <= hi * (1 + 1e-9)
    plain, _ = detect_person(target)
    assert not np.allclose(plain.aligned_model, want.aligned_model)


@needs_people
def test_a_known_size_reads_a_person_cut_at_the_hips_as_cut() -> None:
    """A real walker (side-coat 9, held out of the pose models) with the lower 40 % of the mask
    cut away: without a size the pose models align to the visible body at the wrong scale and
    flag its outline (the complement); with the person's size the cut edge is flagged and the
    legs recovered."""
    from recontour._geometry import distances_to_polygon
    from recontour.io import contour_from_mask
    from recontour.recover import recover_shape

    person = next(
        p for p in people.held_out_people(ROOT) if (p.group, p.number) == ("side-coat", 9)
    )
    full = contour_from_mask(person.mask)
    assert full is not None
    size = float(np.sqrt(abs(signed_area(full))))
    rows = int(0.6 * person.mask.shape[0])
    cut = person.mask.copy()
    cut[rows:] = 0
    contour = contour_from_mask(cut)
    assert contour is not None

    def error(points: np.ndarray) -> float:
        both = distances_to_polygon(points, full).mean() + distances_to_polygon(full, points).mean()
        return float(both / 2 / size)

    for known, cut_flagged, other_flagged in ((None, 0.2, 0.3), (size, 0.8, 0.05)):
        r = recover_shape(contour, size=known)
        on_edge = np.abs(r.contour[:, 1] - (rows - 0.5)) < 1.5
        if known is None:  # the complement: body flagged, the cut edge not
            assert r.occluded[on_edge].mean() <= cut_flagged
            assert r.occluded[~on_edge].mean() >= other_flagged
        else:
            assert r.occluded[on_edge].mean() >= cut_flagged
            assert r.occluded[~on_edge].mean() <= other_flagged
            assert error(r.recovered) < 0.3 * error(contour)


# ------------------------------------------------------------------------------------------
# The held-out people
# ------------------------------------------------------------------------------------------


def test_groups_of_the_sources(tmp_path: Path) -> None:
    root = tmp_path.resolve()
    assert people._group(str(root / "pennfudan/PedMasks/PennPed00005_mask.png#2"), root) == (
        "pennfudan", str(root / "pennfudan/PedMasks/PennPed00005_mask.png#2"),
    )  # fmt: skip
    assert people._group(str(root / "gait/side-coat.gif@17"), root) == (
        "side-coat", "gait/side-coat.gif",
    )  # fmt: skip
    frame = root / "gait/opengait-demo/probe3/002/002-040.png"
    assert people._group(str(frame), root) == ("probe3-002", "gait/opengait-demo/probe3/002")


def test_a_person_occludes_in_add_mode_only() -> None:
    cases = people._cases(("add", "cut"), ("rectangle", "person"), (20, 40))
    assert cases[0] == ("none", "none", 0)
    assert {(m, k) for m, k, _ in cases[1:]} == {
        ("add", "rectangle"), ("add", "person"), ("cut", "rectangle"),
    }  # fmt: skip
    assert len(cases) == 1 + 3 * 2
    assert people.KINDS[-1] == "person" and set(people.KINDS[:-1]) == set(SHAPE_KINDS)


def test_bad_options(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="every"):
        people.held_out_people(tmp_path, every=0)
    with pytest.raises(FileNotFoundError, match="pennfudan"):
        people.held_out_people(tmp_path)
    for kwargs, match in (
        ({"methods": ["models", "unicorn"]}, "unknown method unicorn"),
        ({"levels": [0]}, "levels"),
        ({"people": 0}, "people"),
        ({"workers": 0}, "workers"),
        ({"kinds": "box"}, "unknown kind box"),
    ):
        with pytest.raises(ValueError, match=match):
            people.evaluate_people(tmp_path, tmp_path / "out", **kwargs)  # type: ignore[arg-type]


@needs_people
def test_held_out_people_are_the_accepted_held_out_silhouettes() -> None:
    every = people.held_out_people(ROOT, every=1)
    # 197 that the sorting rule accepts, but for the 11 Penn-Fudan people not known to be
    # unoccluded (on the added list, or behind another person)
    assert len(every) == 197 - 11
    held = tuple(str((ROOT / k).resolve()) for k in HELD_OUT)
    assert all(p.source.startswith(held) for p in every)
    groups = {p.group for p in every}
    assert groups == {"pennfudan", "side-coat", *(f"probe3-00{k}" for k in range(1, 5))}
    thinned = people.held_out_people(ROOT, every=3)
    assert {p.source for p in thinned} < {p.source for p in every}
    # Still images all stay; a sequence keeps its 1st, 4th, 7th, ... frame.
    assert [p.source for p in thinned if p.group == "pennfudan"] == [
        p.source for p in every if p.group == "pennfudan"
    ]
    coat = [p.source for p in every if p.group == "side-coat"]
    assert [p.source for p in thinned if p.group == "side-coat"] == coat[::3]
    for g in groups:  # numbered from 1 in each group
        assert [p.number for p in thinned if p.group == g] == list(
            range(1, 1 + sum(p.group == g for p in thinned))
        )
    ex = people.exemplars(str(ROOT.resolve()))
    assert len(ex) > 100
    # the training people not known to be unoccluded are left out on request only: 35 of 832
    occluded = people.occluded_sources(ROOT)
    root = ROOT.resolve()
    training = [
        s.source for s in people._silhouettes(root, held_out=False, leave_out_occluded=False)
    ]
    assert len(training) == 832 and len(occluded & set(training)) == 35
    assert len(people.exemplars(str(root), every=1)) == 832
    assert len(people.exemplars(str(root), every=1, leave_out_occluded=True)) == 832 - 35
    assert all(c.ndim == 2 and c.shape[1] == 2 for c in ex)


@needs_people
def test_a_small_run_scores_every_method_on_the_same_cases(tmp_path: Path) -> None:
    summary = people.evaluate_people(
        ROOT, tmp_path, people=1, levels=[40], kinds=["rectangle"],
        methods=["models", "models-default", "paper", "poses-13"], workers=1, quiet=True,
        plots=False,
    )  # fmt: skip
    report = json.loads((tmp_path / "summary.json").read_text())
    groups = report["config"]["classes"]
    assert len(groups) == 6 and report["cases"]["unoccluded"] == 6
    assert report["cases"]["occluded"] + report["cases"]["skipped"] == 12
    assert report["cases"]["detector_errors"] == 0
    assert "goals" not in report["methods"]["models"]
    # A perfect choice among the pose templates bounds poses-13 (every template's detection is
    # scored); the one-model methods have no choice to bound.
    ceiling = report["methods"]["poses-13"]["choice_ceiling"]
    assert ceiling["unoccluded_correct"] >= summary.unoccluded("poses-13")
    assert report["methods"]["models"].get("choice_ceiling") is None
    assert "perfect choice" in (tmp_path / "summary.md").read_text()
    with (tmp_path / "cases.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    by = {}
    for r in rows:
        by.setdefault(r["method"], set()).add((r["class"], r["member"], r["mode"], r["kind"]))
    assert by["models"] == by["paper"] == by["models-default"]
    for r in rows:
        assert r["error"] == ""
        if r["mode"] != "none":
            assert 0.35 <= float(r["achieved"]) <= 0.45
            assert float(r["occluded_error"]) > 0
    # The paper's detector, as written, forms no region on these either (as on MPEG-7).
    assert summary.success("paper", "add") == 0.0
    md = (tmp_path / "summary.md").read_text()
    assert md.startswith("# Occluded held-out pedestrians") and "Goals" not in md
    # The "models" rows are detect_person's detections.
    person = people.held_out_people(ROOT)[0]
    contour = prepare(person.mask).contour.astype(float)
    det, _ = detect_person(contour)
    first = next(r for r in rows if r["method"] == "models" and r["mode"] == "none"
                 and r["class"] == person.group and r["member"] == "1")  # fmt: skip
    assert first["occluded"] == str(int(det.occluded))


def test_a_person_method_s_options_reach_the_tracker_s_detector() -> None:
    """Options of a ``person`` spec set the TrackConfig (its fields) and the Params (the rest),
    as detect_person takes them; none were passed before."""
    target = recontour.pedestrian_models()[0].points * 100 + np.array([3.0, 7.0])
    target[40:55] += np.array([9.0, 0.0])  # a bump, so the settings matter
    low = {"residual_high": 0.01, "residual_low": 0.005}
    det, _, error, alternatives = people._detect(
        {"detector": "person", "arc_candidates": 8, **low}, target, ""
    )
    assert error == "" and det is not None and alternatives == []
    config = TrackConfig(arc_candidates=8)
    want, _ = detect_person(target, config=config, params=recontour.Params(**low))
    plain, _ = detect_person(target)
    np.testing.assert_array_equal(det.target_occluded, want.target_occluded)
    np.testing.assert_allclose(det.evidence, want.evidence)
    assert det.target_occluded.sum() > plain.target_occluded.sum()  # the thresholds reached it


@needs_people
def test_worker_processes_give_the_rows_of_one_process(tmp_path: Path) -> None:
    """The run over worker processes (evaluation._run_pool, which survives a crashed one) keeps
    the people's order: cases.csv is the same as from one process, but for the seconds."""
    options: dict[str, Any] = dict(
        people=1, levels=[40], kinds=["ellipse"], modes=["cut"], methods=["models"],
        quiet=True, plots=False,
    )  # fmt: skip
    tables = []
    for workers in (1, 2):
        people.evaluate_people(ROOT, tmp_path / str(workers), workers=workers, **options)
        with (tmp_path / str(workers) / "cases.csv").open() as fh:
            tables.append(
                [{k: v for k, v in r.items() if k != "seconds"} for r in csv.DictReader(fh)]
            )
    assert tables[0] == tables[1]
    assert len({r["class"] for r in tables[0]}) == 6 and not any(r["error"] for r in tables[0])


# ------------------------------------------------------------------------------------------
# The command
# ------------------------------------------------------------------------------------------


def test_cli_user_errors(tmp_path: Path) -> None:
    for argv, match in (
        (["--data", str(tmp_path / "nowhere")], "no such data folder"),
        (["--data", str(tmp_path)], "no pennfudan"),
        (["--data", str(tmp_path), "--classes", "bell"], "--classes is for the mpeg7"),
        (["--data", str(tmp_path), "--template", "2"], "--template is for the mpeg7"),
        (["--data", str(tmp_path), "--methods", "ours-13"], "unknown method ours-13"),
        (["--data", str(tmp_path), "--every", "0"], "--every must be at least 1"),
        (["--data", str(tmp_path), "--layouts", "pair"], "--layouts is for the tracking"),
    ):
        with pytest.raises(UserError, match=match):
            ev.run(evaluate_args(["evaluate", "people", *argv]))
    with pytest.raises(UserError, match="--every is for the people"):
        ev.run(evaluate_args(["evaluate", "mpeg7", "--data", str(tmp_path), "--every", "2"]))
    with pytest.raises(UserError, match="--layouts is for the tracking"):
        ev.run(evaluate_args(["evaluate", "mpeg7", "--data", str(tmp_path), "--layouts", "pair"]))


@needs_people
def test_cli_small_run(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = evaluate_args(
        [
            "evaluate", "people", "--data", str(ROOT), "--out", str(tmp_path),
            "--members", "1", "--levels", "30", "--kinds", "ellipse", "--modes", "add",
            "--methods", "models", "--every", "5", "--workers", "2", "--quiet",
        ]
    )  # fmt: skip
    assert ev.run(args) == 0
    out = capsys.readouterr().out
    assert "| models | add |" in out
    written = {p.name for p in tmp_path.iterdir()}
    assert {"cases.csv", "summary.json", "summary.md", "figure11.png"} <= written
    assert "success_vs_level.png" in written and "recovery_error.png" in written
    report = json.loads((tmp_path / "summary.json").read_text())
    assert report["config"]["every"] == 5 and report["config"]["modes"] == ["add"]


# ------------------------------------------------------------------------------------------
# Real occlusions: Penn-Fudan's people behind people
# ------------------------------------------------------------------------------------------


def _photos(root: Path) -> Path:
    """A data folder with two hand-made instance-mask images named as Penn-Fudan's: in a
    held-out one (HELD_OUT's FudanPed00005) person 2 stands in front of person 1 (its lowest
    row lower), 3 is alone, 4 is cut by the right border, 5 is alone but on the added list; in
    a training one (PennPed00001) one person alone."""
    folder = root / "pennfudan" / "PedMasks"
    folder.mkdir(parents=True)
    labels = np.zeros((260, 240), np.uint8)
    labels[20:150, 20:60] = 1
    labels[10:170, 55:100] = 2  # over 1's right side: 1 ends at column 54
    labels[40:160, 130:160] = 3
    labels[60:200, 215:240] = 4  # at the border
    labels[180:250, 170:200] = 5
    assert cv2.imwrite(str(folder / "FudanPed00005_mask.png"), labels)
    other = np.zeros((200, 200), np.uint8)
    other[30:170, 60:110] = 1
    assert cv2.imwrite(str(folder / "PennPed00001_mask.png"), other)
    (root / "pennfudan" / "added-object-list.txt").write_text(
        "# image name (\\t) object index\nFudanPed00005.png\t5\n"
    )
    return root


def test_real_people_are_the_ones_behind_people_and_those_alone(tmp_path: Path) -> None:
    cases = people.real_people(_photos(tmp_path))
    ids = [(c.group, c.source.rsplit("#", 1)[1], c.occluded) for c in cases]
    assert ids == [
        ("held-out", "1", True),  # behind 2
        ("held-out", "2", False),  # in front of everybody it touches: its outline is its own
        ("held-out", "3", False),
        ("training", "1", False),
    ]  # not 4 (the border cuts it) nor 5 (the added list: small or highly occluded)
    behind = cases[0]
    x, y = behind.contour[:, 0], behind.contour[:, 1]
    # Hidden exactly where 2 hides it: 1's last column.
    assert np.array_equal(behind.hidden, x == 54)
    assert y[behind.hidden].min() == 20 and y[behind.hidden].max() == 149
    assert behind.level == 30 and 0.35 < behind.hidden.mean() < 0.45  # 30: the top level
    assert [c.number for c in cases] == [1, 2, 3, 1]
    assert all(not c.hidden.any() for c in cases[1:])
    assert behind.shape == (260, 240)
    with pytest.raises(FileNotFoundError, match="no pennfudan/PedMasks"):
        people.real_people(tmp_path / "nowhere")


def test_the_real_benchmark_scores_each_case_once_a_method(tmp_path: Path) -> None:
    data = _photos(tmp_path / "data")
    summary = people.evaluate_real(
        data, tmp_path / "out", methods=["models", "poses-13"], workers=1, quiet=True
    )
    rows = summary.rows
    assert len(rows) == 4 * 2
    behind = [r for r in rows if r.mode == "cut"]
    assert {(r.class_name, r.member, r.kind, r.level) for r in behind} == {
        ("held-out", 1, "person", 30)
    }
    assert all(math.isnan(r.recovery_error) for r in rows)  # the unoccluded outline: unknown
    assert all(r.true_fraction > 0.3 for r in behind)
    written = {p.name for p in (tmp_path / "out").iterdir()}
    assert {"cases.csv", "summary.json", "summary.md", "figure10_cut.png"} <= written
    report = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert report["cases"] == {
        "occluded": 1,
        "unoccluded": 3,
        "skipped": 0,
        "by_group": {"held-out": {"behind": 1, "alone": 2}, "training": {"behind": 0, "alone": 1}},
        "detector_errors": 0,
    }
    md = (tmp_path / "out" / "summary.md").read_text()
    assert md.startswith("# Real occlusions") and "| poses-13 | cut |" in md
    assert "judged occluded" in md
    with pytest.raises(ValueError, match="unknown method poses-13-sized"):
        people.evaluate_real(data, tmp_path / "x", methods=["poses-13-sized"])


def test_real_methods_need_no_unoccluded_size_and_no_training_exemplar() -> None:
    assert "models" in people.REAL_METHODS and "poses-13" in people.REAL_METHODS
    assert not {"models-sized", "poses-13-sized", "exemplars-13"} & set(people.REAL_METHODS)


def test_cli_real(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    data = _photos(tmp_path / "data")
    for argv, match in (
        (["--levels", "20"], "--levels is not an option of the real"),
        (["--members", "2"], "--members is not an option of the real"),
        (["--methods", "exemplars-13"], "unknown method exemplars-13"),
        (["--workers", "0"], "--workers must be at least 1"),
    ):
        with pytest.raises(UserError, match=match):
            ev.run(evaluate_args(["evaluate", "real", "--data", str(data), *argv]))
    with pytest.raises(UserError, match="no pennfudan/PedMasks"):
        ev.run(evaluate_args(["evaluate", "real", "--data", str(tmp_path)]))
    args = evaluate_args(
        [
            "evaluate", "real", "--data", str(data), "--out", str(tmp_path / "out"),
            "--methods", "models", "--workers", "1", "--quiet", "--no-plots",
        ]
    )  # fmt: skip
    assert ev.run(args) == 0
    assert "| models | cut |" in capsys.readouterr().out


@needs_people
def test_penn_fudan_s_people_behind_people() -> None:
    cases = people.real_people(ROOT)
    behind = [c for c in cases if c.occluded]
    assert len(behind) >= 30 and len(cases) - len(behind) >= 250
    assert all(c.hidden.mean() >= CONTACT_SHARE for c in behind)
    sources = {c.source.rsplit("/", 1)[1] for c in behind}
    # FudanPed00025: 4 stands between 3 and 5, 6 behind 1 (by eye).
    assert {"FudanPed00025_mask.png#4", "FudanPed00025_mask.png#6"} <= sources
    assert {c.group for c in behind} == {"held-out", "training"}
    # None of them, and nobody on the added list, is a held-out unoccluded person.
    held = {p.source for p in people.held_out_people(ROOT, every=1)}
    assert not held & {c.source for c in behind}
    assert not any("FudanPed00025_mask.png#2" in s for s in held)  # on the added list


@needs_people
def test_a_known_hidden_part_is_recovered_better_than_the_detection_s_splice() -> None:
    # scripts/known_recovery.py at one level: held-out people cut by another held-out person,
    # the part the other hides known (as instance masks say): with_hidden's recovery beats the
    # detection's own splice at the same points, which beats the outline left as it is.
    known_recovery = script("known_recovery")
    both = known_recovery.errors(ROOT, [30])
    found = both.distance
    observed = np.mean(found["observed"])
    assert len(found["observed"]) >= 60
    assert np.mean(found["with_hidden"]) < 0.7 * observed
    assert np.mean(found["with_hidden"]) < np.mean(found["splice at the known points"])
    assert np.mean(np.asarray(found["with_hidden"]) < found["observed"]) > 0.8
    # and the region it encloses is the person's: no splice goes round the model back along
    # the visible outline (recover.rs's splice; 0.77 at this level when some did, 0.87 now)
    overlap = {k: np.mean(v) for k, v in both.overlap.items()}
    assert overlap["with_hidden"] > overlap["splice at the known points"] + 0.03
    assert overlap["splice at the known points"] > overlap["observed"]
