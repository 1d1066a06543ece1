"""Pedestrian models: the shipped file, the sorting rule, the builder, selection, the threshold."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import recontour
from _data import ROOT as DATA
from recontour import cli
from recontour.models import (
    MODEL_NAMES,
    SHAPE_WEIGHT,
    PedestrianModel,
    Silhouette,
    _model_set,
    _shape_residuals,
    build_models,
    classify,
    load_models,
    load_silhouettes,
    pedestrian_models,
    plot_models,
    rank_models,
    save_models,
    select_model,
    shipped_not_a_person,
    silhouette_features,
)
from recontour.walkers import figure_parts, make_scene

needs_data = pytest.mark.skipif(not (DATA / "gait").is_dir(), reason=f"no data at {DATA}")


def _figure_mask(view: str, phase: float, stride: float = 1.0) -> np.ndarray:
    """A procedural figure's silhouette (recontour.walkers), cut tight."""
    scene = make_scene(frames=1, warmup=0, walkers=[], poles=())
    del scene
    import cv2

    from recontour.walkers import _draw

    layer = np.zeros((200, 160), np.uint8)
    parts = figure_parts(view, 150.0, phase, stride=stride)
    _draw(layer, parts, (80.0, 185.0), {k: (255, 255, 255) for k in parts})
    ys, xs = np.nonzero(layer)
    cut = (layer[ys.min() : ys.max() + 1, xs.min() : xs.max() + 1] > 0).astype(np.uint8)
    assert cv2.countNonZero(cut) > 0
    return cut


def test_shipped_models_are_six_named_contours() -> None:
    models = pedestrian_models()
    assert [m.name for m in models] == list(MODEL_NAMES)
    for m in models:
        assert m.points.shape == (100, 2)
        assert m.points.dtype == np.float64
        assert np.ptp(m.points[:, 1]) == pytest.approx(1.0, abs=1e-2)
        assert not m.points.flags.writeable
        assert m.count > 10
    path = Path(__file__).resolve().parents[1] / "python" / "recontour" / "data"
    text = (path / "pedestrian_models.json").read_text(encoding="utf-8")
    assert len(text) < 16_000
    assert json.loads(text)["format"] == "recontour-pedestrian-models"
    assert 0 < shipped_not_a_person() < 1


def test_left_models_mirror_right_ones() -> None:
    by_name = {m.name: m for m in pedestrian_models()}
    for posture in ("standing", "walking"):
        left = by_name[f"left-{posture}"].points
        right = by_name[f"right-{posture}"].points
        mirrored = right * [-1.0, 1.0]
        # same point set (order differs by the reversal)
        d = np.linalg.norm(left[:, None] - mirrored[None], axis=2).min(axis=1)
        assert d.max() < 0.02


def test_save_and_load_round_trip(tmp_path: Path) -> None:
    square = PedestrianModel("box", [[0, 0], [1, 0], [1, 1], [0, 1]], count=3)
    path = tmp_path / "m.json"
    save_models([square], path, not_a_person=0.5)
    (back,) = load_models(path)
    assert back.name == "box" and back.count == 3
    np.testing.assert_allclose(back.points, square.points)


@pytest.mark.parametrize(
    "text", ["not json", "{}", '{"format": "recontour-pedestrian-models", "version": 9}']
)
def test_load_rejects_bad_files(tmp_path: Path, text: str) -> None:
    path = tmp_path / "bad.json"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ValueError):
        load_models(path)
    with pytest.raises(FileNotFoundError):
        load_models(tmp_path / "missing.json")


def test_model_rejects_bad_points() -> None:
    with pytest.raises(ValueError):
        PedestrianModel("x", [[0, 0], [1, 1]])
    with pytest.raises(ValueError):
        PedestrianModel("x", [[0, 0], [1, np.nan], [0, 1]])


def test_sorting_rule_on_procedural_figures() -> None:
    side, _ = classify(silhouette_features(_figure_mask("right", np.pi / 2)))
    assert side == "side-walking"
    legs_together, _ = classify(silhouette_features(_figure_mask("left", 0.0, stride=0.0)))
    assert legs_together == "side-standing"
    front, _ = classify(silhouette_features(_figure_mask("front", 0.0, stride=0.0)))
    assert front == "front-standing"
    tiny, reason = classify(silhouette_features(np.ones((20, 8), np.uint8)))
    assert tiny is None and reason == "too small"
    cut, reason = classify(silhouette_features(_figure_mask("front", 0.0)), touches_side=True)
    assert cut is None and "border" in reason


def test_builder_on_procedural_silhouettes() -> None:
    sils = []
    for k in range(8):
        phase = np.pi / 2 + 0.15 * k
        sils.append(Silhouette(f"right/{k}", _figure_mask("right", phase)))
        sils.append(Silhouette(f"left/{k}", _figure_mask("left", phase + 0.05)))
        sils.append(Silhouette(f"front/{k}", _figure_mask("front", 0.0, stride=0.0)))
    result = build_models(silhouettes=sils, facing={"right/": "right"}, n=60)
    names = {m.name for m in result.models}
    assert {"front-standing", "left-walking", "right-walking"} <= names
    by_name = {m.name: m for m in result.models}
    assert by_name["right-walking"].points.shape == (60, 2)
    assert by_name["right-walking"].count == 16  # the left views, mirrored, join them
    # the unseeded left views were found to face left
    assert result.facing["side-walking facing left"] == 8
    # a right-facing figure selects the right model, a left-facing one the left
    right_fig = _figure_mask("right", np.pi / 2 + 0.4)
    from recontour.io import contour_from_mask

    model, _ = select_model(contour_from_mask(right_fig), result.models)
    assert model.name == "right-walking"
    model, _ = select_model(contour_from_mask(right_fig[:, ::-1].copy()), result.models)
    assert model.name == "left-walking"


def test_builder_leaves_out_exactly_the_excluded_sources() -> None:
    from recontour.models import _comes_from

    assert _comes_from("d/m.png#1", ["d/m.png#1"])
    assert not _comes_from("d/m.png#12", ["d/m.png#1"])  # another person of the image
    assert _comes_from("d/m.png#12", ["d/m.png", "x"])  # a person of the file
    assert _comes_from("d/a.gif@3", ["d/a.gif"]) and not _comes_from("d/a.gif2@3", ["d/a.gif"])
    assert _comes_from("d/seq/0001.png", ["d/seq/"]) and _comes_from("d/seq/0001.png", ["d/seq"])
    assert not _comes_from("d/sequel/0001.png", ["d/seq"]) and not _comes_from("d/m.png", [])
    sils = [
        Silhouette(f"right/{k}", _figure_mask("right", np.pi / 2 + 0.09 * k)) for k in range(12)
    ]
    result = build_models(silhouettes=sils, facing={"right/": "right"}, n=60, exclude=["right/1"])
    assert result.rejects["excluded"] == 1  # right/1, not right/10 or right/11
    assert "right/1" not in result.sources["right-walking"]
    assert {"right/10", "right/11"} <= set(result.sources["right-walking"])


def test_plot(tmp_path: Path) -> None:
    models = pedestrian_models()
    training = {m.name: np.stack([m.points * 1.05, m.points * 0.95]) for m in models}
    plot_models(models, tmp_path / "models.png", training=training)
    assert (tmp_path / "models.png").stat().st_size > 1000


def test_not_a_person() -> None:
    threshold = shipped_not_a_person()
    t = np.linspace(0, 2 * np.pi, 120, endpoint=False)
    disc = np.c_[50 * np.cos(t), 50 * np.sin(t)]
    bar = np.array([[0, 0], [200, 0], [200, 20], [0, 20]], float)
    for blob in (disc, bar):
        _, d = select_model(blob)
        assert d > threshold
    person = pedestrian_models()[3].points * 120 + 7
    _, d = select_model(person)
    assert d < threshold


def test_rank_models_adds_the_upright_shape_residual() -> None:
    models = pedestrian_models()
    person = models[3].points
    matches = _model_set(models, None).match_all(np.ascontiguousarray(person * 120 + 7))
    residuals = _shape_residuals(matches)
    assert residuals.shape == (6,)
    # a model against itself, moved and scaled: no residual; on its side: a large one
    assert residuals[3] < 1e-9
    turned = _shape_residuals(
        _model_set(models, None).match_all(np.ascontiguousarray(person[:, ::-1] * 120))
    )
    assert turned[3] > 0.1
    # matches of different sizes, one by one: each its own value
    m50 = recontour.match(models[0].points, person * 120 + 7, n=50, allow_mirror=False)
    small = {k: getattr(m50, k) for k in ("model_points", "target_points", "correspondence")}
    mixed = _shape_residuals([matches[0], small])
    np.testing.assert_allclose(mixed, [residuals[0], _shape_residuals([small])[0]])
    assert abs(mixed[1] - residuals[0]) > 1e-6
    ranked = dict((m.name, d) for m, d in rank_models(person * 120 + 7, models))
    plain = dict((m.name, d) for m, d in rank_models(person * 120 + 7, models, shape_weight=0))
    for i, m in enumerate(models):
        assert ranked[m.name] == pytest.approx(plain[m.name] + SHAPE_WEIGHT * residuals[i])
    assert _shape_residuals([]).shape == (0,)


@needs_data
def test_selection_on_held_out_real_silhouettes() -> None:
    """side-coat.gif (a person facing left) and opengait probe3 (people walking towards the
    camera) were held out of the shipped build (scripts/build_models.py)."""
    from recontour.io import contour_from_mask

    def views(folder: Path, step: int) -> list[str]:
        out = []
        for sil in list(load_silhouettes([folder]))[::step]:
            cls, _ = classify(silhouette_features(sil.mask), touches_side=sil.touches_side)
            contour = contour_from_mask(sil.mask)
            if cls is not None and contour is not None:
                out.append(select_model(contour)[0].view)
        return out

    side = views(DATA / "gait" / "side-coat.gif", 2)
    assert len(side) >= 15
    assert side.count("left") / len(side) >= 0.85
    front = views(DATA / "gait" / "opengait-demo" / "probe3", 4)
    assert len(front) >= 15
    assert front.count("front") / len(front) >= 0.9


@needs_data
def test_build_models_command_on_a_small_set(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "models.json"
    code = cli.main(
        [
            "build-models",
            str(DATA / "gait" / "side-walking-sil.gif"),
            str(DATA / "gait" / "opengait-demo" / "gallery" / "001"),
            "--out",
            str(out),
            "--max-per-class",
            "12",
            "-q",
        ]
    )
    assert code == 0
    models = load_models(out)
    assert {"front-walking", "right-walking", "left-walking"} <= {m.name for m in models}
    assert out.with_suffix(".png").exists()
    assert "wrote" in capsys.readouterr().out


def test_build_models_command_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert (
        cli.main(["build-models", str(tmp_path / "nope"), "--out", str(tmp_path / "m.json")]) == 2
    )
    assert "no such file or folder" in capsys.readouterr().err
    empty = tmp_path / "empty"
    empty.mkdir()
    assert cli.main(["build-models", str(empty), "--out", str(tmp_path / "m.json")]) == 2
    assert "no silhouette" in capsys.readouterr().err


# ------------------------------------------------------------------------------------------
# Pose models
# ------------------------------------------------------------------------------------------


def _family(width: float, count: int, seed: int) -> list[np.ndarray]:
    """``count`` noisy, differently sized and placed, reversed or not copies of an ellipse
    ``width`` wide for a height of 1."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 2 * np.pi, 120, endpoint=False)
    base = np.c_[0.5 * width * np.cos(t), 0.5 * np.sin(t)]
    out = []
    for _ in range(count):
        c = base * rng.uniform(40, 90) + rng.uniform(-50, 50, 2) + rng.normal(0, 0.3, base.shape)
        out.append(c[::-1] if rng.uniform() < 0.5 else c)
    return out


def test_pose_outline_is_oriented_from_the_top_centred_unit_height() -> None:
    from recontour.models import _pose_outline

    c = _family(0.4, 1, 0)[0]
    p = _pose_outline(c, 64)
    assert p.shape == (64, 2)
    assert np.ptp(p[:, 1]) == pytest.approx(1.0)
    np.testing.assert_allclose(p.mean(axis=0), 0.0, atol=1e-12)
    assert recontour.models.signed_area(p) > 0  # orient's orientation
    assert p[0, 1] == pytest.approx(p[:, 1].min(), abs=0.02)  # from the topmost point
    np.testing.assert_allclose(_pose_outline(c[::-1] * 3 + 7, 64), p, atol=0.03)


def test_pose_models_average_each_cluster_and_drop_small_ones() -> None:
    from recontour.models import _pose_outline, build_pose_models

    wide, narrow, round_ = _family(0.6, 12, 1), _family(0.3, 9, 2), _family(1.0, 3, 3)
    models = build_pose_models([*wide, *narrow, *round_], clusters=3, min_members=4, n=60)
    assert [(m.name, m.count) for m in models] == [("pose-01", 12), ("pose-02", 9)]
    mean = np.mean([_pose_outline(c, 60) for c in wide], axis=0)
    want = (mean - mean.mean(axis=0)) / np.ptp(mean[:, 1])  # centred, unit height again
    np.testing.assert_allclose(models[0].points, want, atol=1e-12)
    again = build_pose_models([*wide, *narrow, *round_], clusters=3, min_members=4, n=60)
    assert all(np.array_equal(a.points, b.points) for a, b in zip(models, again, strict=True))
    assert len(build_pose_models([*wide, *narrow, *round_], clusters=3, min_members=3)) == 3
    with pytest.raises(ValueError, match="cannot make"):
        build_pose_models(wide[:2], clusters=3)
    with pytest.raises(ValueError, match="at least"):
        build_pose_models(wide, clusters=0)


def test_shipped_pose_models() -> None:
    from recontour.models import POSE_MIN_MEMBERS, pose_models

    poses = pose_models()
    assert len(poses) >= 30
    assert [m.name for m in poses] == [f"pose-{i + 1:02d}" for i in range(len(poses))]
    counts = [m.count for m in poses]
    assert counts == sorted(counts, reverse=True) and min(counts) >= POSE_MIN_MEMBERS
    for m in poses:
        assert m.points.shape == (100, 2)
        assert np.ptp(m.points[:, 1]) == pytest.approx(1.0, abs=1e-3)


@needs_data
def test_shipped_pose_models_are_rebuilt_from_the_training_silhouettes() -> None:
    from recontour.models import build_pose_models, pose_models
    from recontour.people import exemplars

    rebuilt = build_pose_models(exemplars(str(DATA.resolve()), every=1))
    shipped = pose_models()
    assert [(m.name, m.count) for m in rebuilt] == [(m.name, m.count) for m in shipped]
    for a, b in zip(rebuilt, shipped, strict=True):
        np.testing.assert_allclose(a.points, b.points, atol=6e-4)  # the file's 3 decimals
