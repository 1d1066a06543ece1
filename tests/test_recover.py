"""``recontour recover`` and :func:`recontour.recover.recover_shape`: one image's occlusion found
and its contour recovered, against a template, several, or the pedestrian models."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pytest

import recontour
from _data import MPEG7, needs_mpeg7
from recontour import ContourError
from recontour import recover as recover_module
from recontour._geometry import distances_to_polygon, signed_area
from recontour.cli import main
from recontour.evaluation import occlusion_case, score_flags
from recontour.io import contour_from_mask
from recontour.models import pedestrian_models, pose_models, save_models
from recontour.occlusion import arc_weights
from recontour.recover import MULTI_TEMPLATE, PEOPLE_RANKING, SHORTLIST, Recovery, recover_shape

BAG = (55, 110, 110, 140)  # x0, y0, x1, y1: a box carried at the hip, sticking out in front
HAT = (40, 20, 100, 60)  # a box over the head and the face, sticking out in front


def _person() -> np.ndarray:
    """The shipped right-standing model drawn 200 px tall."""
    m = np.asarray(pedestrian_models()[4].points)
    points = (m - m.min(0)) / np.ptp(m, axis=0).max() * 200 + 20
    mask = np.zeros((260, 180), np.uint8)
    cv2.fillPoly(mask, [np.round(points).astype(np.int32)], 255)
    return mask


@pytest.fixture(scope="module")
def images(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("recover")
    person = _person()
    bag = person.copy()
    cv2.rectangle(bag, BAG[:2], BAG[2:], 255, -1)
    hat = person.copy()
    cv2.rectangle(hat, HAT[:2], HAT[2:], 255, -1)
    cut = person.copy()
    cut[100:140, :45] = 0  # something in front of the back, at the person's colour
    paths = {}
    for name, mask in (("person", person), ("bag", bag), ("hat", hat), ("cut", cut)):
        paths[name] = folder / f"{name}.png"
        cv2.imwrite(str(paths[name]), mask)
    paths["empty"] = folder / "empty.png"
    cv2.imwrite(str(paths["empty"]), np.zeros((50, 50), np.uint8))
    return paths


def _on_box(points: np.ndarray, box: tuple[int, int, int, int]) -> np.ndarray:
    """Distance of each point to the outline of an axis-aligned box."""
    x0, y0, x1, y1 = box
    outline = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float)
    return distances_to_polygon(points, outline)


def _finds_the_box(r: Recovery, box: tuple[int, int, int, int], precision: float) -> None:
    """The flagged points lie on the box's outline, nearly all of its part outside the person is
    flagged, and the recovered contour is the person's, much nearer than the boxed outline is."""
    assert r.is_occluded
    flagged = r.contour[r.occluded]
    assert np.mean(_on_box(flagged, box) <= 2.0) >= precision
    person = contour_from_mask(_person())
    assert person is not None
    outside = (_on_box(r.contour, box) <= 1.0) & (distances_to_polygon(r.contour, person) > 2.0)
    assert np.mean(r.occluded[outside]) >= 0.9
    before = distances_to_polygon(r.contour, person).mean()
    after = distances_to_polygon(r.recovered, person).mean()
    assert after < 0.3 * before


def test_pedestrian_models_find_the_bag_and_recover_the_person(images: dict[str, Path]) -> None:
    six = pedestrian_models()
    clear = recover_shape(images["person"], models=six)
    assert not clear.is_occluded and clear.share == 0.0 and clear.runs == []
    ccw = signed_area(clear.contour) > 0
    assert np.array_equal(clear.recovered, clear.contour[:: 1 if ccw else -1])
    r = recover_shape(images["bag"], models=six)
    assert r.model in {m.name for m in six}
    _finds_the_box(r, BAG, 0.9)


def test_pose_models_by_default(images: dict[str, Path]) -> None:
    poses = {m.name for m in pose_models()}
    clear = recover_shape(images["person"])
    assert not clear.is_occluded and clear.model in poses
    r = recover_shape(images["hat"])
    assert r.model in poses
    _finds_the_box(r, HAT, 0.9)
    # A box at the hip is what some of the training people carry: a pose model explains it.
    bag = recover_shape(images["bag"])
    assert not bag.is_occluded and bag.model in poses


def test_the_pose_models_are_ranked_with_their_own_options(
    images: dict[str, Path], monkeypatch: pytest.MonkeyPatch
) -> None:
    """Without templates the detection is detect_best's over the pose models with the
    multi-template settings and PEOPLE_RANKING; given templates, the ranking's defaults."""
    calls: list[dict[str, Any]] = []

    def spy(models: Any, target: Any, **kwargs: Any) -> Any:
        calls.append({"count": len(models), **kwargs})
        return recontour.detect_best(models, target, **kwargs)

    monkeypatch.setattr(recover_module, "detect_best", spy)
    r = recover_shape(images["hat"])
    want = {"count": len(pose_models()), "shortlist": SHORTLIST, "method": "ours"}
    assert calls == [{**want, "size_range": None, **MULTI_TEMPLATE, **PEOPLE_RANKING}]
    assert PEOPLE_RANKING["tolerance"] != recontour.detect_best.__kwdefaults__["tolerance"]
    calls.clear()
    three = [m.points for m in pose_models()[:3]]
    recover_shape(images["hat"], templates=three)
    want = {"count": 3, "shortlist": 3, "method": "ours", "size_range": None}
    assert calls == [{**want, **MULTI_TEMPLATE}]
    assert r.model in {m.name for m in pose_models()}
    # A known size reaches the detector as the aligned model's size range.
    calls.clear()
    recover_shape(images["hat"], templates=three, size=150.0)
    assert calls == [{**want, **MULTI_TEMPLATE, "size_range": recontour.size_range(150.0)}]


def test_one_template_finds_a_cut(images: dict[str, Path]) -> None:
    r = recover_shape(images["cut"], templates=[images["person"]])
    assert r.model == "person.png" and len(r.runs) == 1
    flagged = r.contour[r.occluded]
    # the cut's edge: the vertical at x = 45 and the two horizontals at y = 100 and 139 inside
    edge = (np.abs(flagged[:, 0] - 45) <= 2) | (np.abs(flagged[:, 1] - 99.5) <= 2.5)
    edge |= np.abs(flagged[:, 1] - 140) <= 2
    assert np.mean(edge) >= 0.9
    assert 0.05 < r.share < 0.3
    record = r.to_json()
    assert record["runs"] == [list(run) for run in r.runs] and record["occluded"] is True
    assert len(record["occluded_points"]) == int(r.occluded.sum())


@needs_mpeg7
@pytest.mark.parametrize(
    ("member", "kind", "mode"), [(4, "rectangle", "cut"), (14, "ellipse", "add")]
)
def test_several_templates_on_an_occluded_bell(
    member: int, kind: str, mode: str, tmp_path: Path
) -> None:
    assert MPEG7 is not None
    path = MPEG7 / f"bell-{member}.gif"
    occ = occlusion_case(str(path), "bell", member, kind, 30, mode, 0)
    assert occ is not None
    image = tmp_path / "target.png"
    cv2.imwrite(str(image), occ.mask.astype(np.uint8) * (255 // max(int(occ.mask.max()), 1)))
    templates = [MPEG7 / f"bell-{i}.gif" for i in range(1, 9) if i != member]
    r = recover_shape(image, templates=templates)
    assert np.array_equal(r.contour, occ.truth.target)  # the same traced contour
    score = score_flags(occ.truth.target_occluded, r.occluded, arc_weights(r.contour))
    assert score.success, (score.precision, score.recall)
    assert r.model in {p.name for p in templates}


def test_bad_inputs(images: dict[str, Path], tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="no foreground shape"):
        recover_shape(images["empty"])
    with pytest.raises(FileNotFoundError):
        recover_shape(tmp_path / "nope.png")
    with pytest.raises(ContourError, match="method must be one of"):
        recover_shape(images["person"], method="best")  # type: ignore[arg-type]
    square = np.array([[0, 0], [9, 0], [9, 9], [0, 9]], float)
    with pytest.raises(ContourError, match="sequence of images or contours"):
        recover_shape(images["person"], templates=square)  # type: ignore[arg-type]
    with pytest.raises(ContourError, match="sequence of images or contours"):
        recover_shape(images["person"], templates=images["person"])  # type: ignore[arg-type]
    with pytest.raises(ContourError, match="not both"):
        recover_shape(images["person"], templates=[square], models=pedestrian_models())
    for size in (0.0, -3.0, float("nan")):
        with pytest.raises(ContourError, match="size must be a positive"):
            recover_shape(images["person"], size=size)
    with pytest.raises(ContourError, match="at least 3 distinct points"):
        recover_shape(images["person"], templates=[[[0.0, 0.0], [1.0, 1.0]]])
    # A shape no detector takes is named, as target or template, before anything runs.
    line = np.zeros((30, 30), np.uint8)
    line[10, 3:27] = 255
    cv2.imwrite(str(tmp_path / "line.png"), line)
    for target, templates in [
        (tmp_path / "line.png", []),
        (images["person"], [square, tmp_path / "line.png"]),
    ]:
        with pytest.raises(ContourError, match=r"^line\.png: the contour encloses zero area"):
            recover_shape(target, templates=templates)
    with pytest.raises(ContourError, match=r"^template 1: the contour spans 9e200"):
        recover_shape(images["person"], templates=[square, square * 1e200])


def _error(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert err.startswith("recontour recover: error:") and err.count("\n") == 1
    return err


def test_cli_writes_the_result_and_pictures(
    images: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    assert main(["recover", str(images["hat"]), "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert printed.startswith("hat.png: occluded: ") and "model pose-" in printed
    record = json.loads((out / "hat.json").read_text())
    assert record["occluded"] is True and record["image"] == str(images["hat"])
    assert record["method"] == "ours" and 0 < record["occluded_share"] < 0.5
    assert len(record["contour"]) == len(contour_from_mask(cv2.imread(str(images["hat"]), 0)))
    for name in ("hat.overlay.png", "hat.detection.png"):
        picture = cv2.imread(str(out / name))
        assert picture is not None and picture.shape[0] >= 300
    overlay = cv2.imread(str(out / "hat.overlay.png"))
    assert np.any(np.all(overlay == (0, 0, 255), axis=-1))  # the occluded part, in red


def test_cli_several_images_leave_themselves_out(
    images: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    both = [str(images["person"]), str(images["cut"])]
    argv = ["recover", *both, "-t", both[0], "-t", both[1], "-o", str(out), "--no-plots"]
    assert main(argv) == 0
    lines = capsys.readouterr().out.splitlines()
    # each image against the other: the person is clear of the cut's notch, which a template
    # of the whole person finds
    assert lines[0].startswith("person.png: not occluded (model cut.png")
    assert lines[2].startswith("cut.png: occluded: ") and "(model person.png" in lines[2]
    assert sorted(p.name for p in out.iterdir()) == ["cut.json", "person.json"]


def test_cli_models_file_takes_the_one_model_the_tracker_would(
    images: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    models = tmp_path / "six.json"
    save_models(pedestrian_models(), models)
    out = tmp_path / "out"
    argv = ["recover", str(images["bag"]), "--models", str(models), "--no-plots", "-o", str(out)]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert printed.startswith("bag.png: occluded: ") and "model right-standing" in printed
    record = json.loads((out / "bag.json").read_text())
    assert record["occluded"] is True and record["model"] == "right-standing"


def test_cli_errors(
    images: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "o"
    assert main(["recover", str(tmp_path / "nope.png"), "-o", str(out)]) == 2
    assert "no such file" in _error(capsys)
    assert main(["recover", str(images["empty"]), "-o", str(out)]) == 2
    assert "no foreground shape" in _error(capsys)
    argv = ["recover", str(images["bag"]), "-t", str(images["person"]), "--models", "m.json"]
    assert main([*argv, "-o", str(out)]) == 2
    assert "not both" in _error(capsys)
    assert (
        main(["recover", str(images["bag"]), "--models", str(images["empty"]), "-o", str(out)]) == 2
    )
    _error(capsys)
    assert main(["recover", str(images["hat"]), "--size", "0", "-o", str(out)]) == 2
    assert "--size: size must be a positive" in _error(capsys)
    assert not out.exists()  # nothing written for a bad input


def test_cli_size_is_recover_shape_s(
    images: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``--size PX`` gives what ``recover_shape(size=PX)`` gives, which differs from no size
    (the hat's person told to be half again as large)."""
    person = contour_from_mask(_person())
    assert person is not None
    size = 1.5 * float(np.sqrt(abs(signed_area(person))))
    out = tmp_path / "out"
    argv = ["recover", str(images["hat"]), "--size", str(size), "--no-plots", "-o", str(out)]
    assert main(argv) == 0
    capsys.readouterr()
    record = json.loads((out / "hat.json").read_text())
    want = recover_shape(images["hat"], size=size)
    assert record["occluded_points"] == np.flatnonzero(want.occluded).tolist()
    assert record["recovered"] == want.recovered.tolist()
    plain = recover_shape(images["hat"])
    assert not np.array_equal(want.recovered.shape, plain.recovered.shape) or not np.allclose(
        want.recovered, plain.recovered
    )


# ------------------------------------------------------------------------------------------
# recover_people / recontour recover --instances: every person of an image of instance masks
# ------------------------------------------------------------------------------------------


def _two_people() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A label image of two walkers drawn from a pose model: 1 farther (its feet higher in the
    picture), 2 nearer and over 1's right side; and 1's and 2's whole masks."""
    person = next(m for m in pose_models()).points
    person = (person - person.min(axis=0)) / np.ptp(person[:, 1]) * 200
    labels = np.zeros((300, 320), np.uint8)
    whole = []
    for k, (dx, dy) in ((1, (60, 20)), (2, (115, 60))):
        mask = np.zeros_like(labels)
        cv2.fillPoly(mask, [np.round(person + np.array([dx, dy])).astype(np.int32)], 1)
        labels[mask > 0] = k
        whole.append(mask > 0)
    return labels, whole[0], whole[1]


def test_recover_people_knows_who_is_behind_and_recovers_them() -> None:
    labels, first, second = _two_people()
    behind, front = recover_module.recover_people(labels)
    assert (behind.id, behind.in_front, behind.known) == (1, (2,), True)
    assert (front.id, front.in_front, front.known) == (2, (), False)
    # The one behind is occluded exactly where the one in front touches it ...
    x = np.clip(np.round(behind.recovery.contour).astype(int), 0, [319, 299])
    near = cv2.dilate(second.astype(np.uint8), np.ones((3, 3), np.uint8))[x[:, 1], x[:, 0]] > 0
    assert np.array_equal(behind.recovery.occluded, near)
    # ... and its recovered contour comes back over the one in front, nearer its whole
    # outline than the visible one is.
    whole = contour_from_mask(first.astype(np.uint8))
    assert whole is not None

    def error(c: np.ndarray) -> float:
        return float(distances_to_polygon(c, whole).mean() + distances_to_polygon(whole, c).mean())

    assert error(behind.recovery.recovered) < 0.6 * error(behind.recovery.contour)
    # The one in front keeps no flag where it covers the other.
    x = np.clip(np.round(front.recovery.contour).astype(int), 0, [319, 299])
    covers = cv2.dilate(first.astype(np.uint8), np.ones((3, 3), np.uint8))[x[:, 1], x[:, 0]] > 0
    assert not (front.recovery.occluded & covers).any()
    # Without the ground's order nothing is known.
    plain = recover_module.recover_people(labels, ground_order=False)
    assert not any(p.known for p in plain)
    assert json.loads(json.dumps(behind.to_json()))["in_front"] == [2]


def test_cli_recover_instances(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    labels, _, _ = _two_people()
    image = tmp_path / "pair.png"
    assert cv2.imwrite(str(image), labels)
    out = tmp_path / "out"
    assert main(["recover", "--instances", str(image), "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert printed.startswith("pair.png: 2 people, 1 occluded: 1 (") and ", behind 2)" in printed
    record = json.loads((out / "pair.json").read_text())
    assert [p["id"] for p in record["people"]] == [1, 2]
    assert record["people"][0]["known"] and record["people"][0]["occluded"]
    assert (out / "pair.overlay.png").exists()
    assert main(["recover", "--instances", str(image), "--size", "50", "-o", str(out)]) == 2
    assert "--size is one shape's" in capsys.readouterr().err
    assert main(["recover", str(image), "--no-ground-order", "-o", str(out)]) == 2
    assert "--no-ground-order is for --instances" in capsys.readouterr().err
    plain = tmp_path / "plain"
    args = ["recover", "--instances", "--no-ground-order", str(image), "-o", str(plain)]
    assert main(args) == 0
    assert "behind" not in capsys.readouterr().out
    assert not any(p["known"] for p in json.loads((plain / "pair.json").read_text())["people"])
    floats = tmp_path / "floats.tif"
    assert cv2.imwrite(str(floats), labels.astype(np.float32))
    assert main(["recover", "--instances", str(floats), "-o", str(tmp_path / "x")]) == 2
    assert "floats.tif" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
