"""End to end on real MPEG-7 shapes: a class template against another member of the class,
occluded by a rectangle added to its mask (another object in front), and unoccluded.

The cases were picked so that they pass for the right reason: the rectangle covers a corner of
the member's bounding box and extends beyond it, so the pseudo-contour it adds (a quarter to two
fifths of the target outline) runs well away from the member's own outline, while the rest of the
outline is visible and, after the robust registration, lies within a few pixels of the template.
The same member unoccluded must give no region at all: its differences to the template (pose,
proportions) are deformation, not occlusion.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

import recontour
from recontour import evaluation as ev
from recontour.io import contour_from_mask, read_mask
from recontour.occlusion import arc_weights

#: (class, member, rectangle as fractions of the member's bounding box: x0, y0, x1, y1)
CASES = [
    ("children", 3, (0.55, -0.15, 1.15, 0.4)),
    ("children", 5, (-0.15, 0.6, 0.45, 1.15)),
    ("children", 8, (0.7, 0.3, 1.2, 0.7)),
    ("children", 12, (0.55, -0.15, 1.15, 0.4)),
    ("car", 5, (0.55, -0.15, 1.15, 0.4)),
    ("car", 8, (0.55, -0.15, 1.15, 0.4)),
    ("cup", 3, (-0.15, 0.6, 0.45, 1.15)),
    ("apple", 12, (0.2, -0.2, 0.8, 0.3)),
    ("bottle", 3, (0.7, 0.3, 1.2, 0.7)),
    ("bottle", 8, (-0.15, 0.6, 0.45, 1.15)),
    ("cup", 5, (0.2, -0.2, 0.8, 0.3)),
    ("car", 12, (0.55, -0.15, 1.15, 0.4)),
    ("device0", 3, (0.55, -0.15, 1.15, 0.4)),
]


def member(folder: Path, cls: str, i: int) -> Path:
    """Member ``i`` of class ``cls``, the class's name in any case (the set has ``Bone-1.gif``)."""
    for name in (f"{cls}-{i}.gif", f"{cls}-{i:02d}.gif"):
        if (folder / name).exists():
            return folder / name
    wanted = {f"{cls}-{i}.gif".lower(), f"{cls}-{i:02d}.gif".lower()}
    for path in folder.iterdir():
        if path.name.lower() in wanted:
            return path
    raise FileNotFoundError(f"{cls}-{i} not in {folder}")


def outline(folder: Path, cls: str, i: int) -> np.ndarray:
    """The traced outer contour of member ``i`` of class ``cls``."""
    return contour_from_mask(read_mask(member(folder, cls, i)))


def add_rectangle(mask: np.ndarray, box: tuple[float, float, float, float]) -> np.ndarray:
    """The mask with a filled rectangle, given as fractions of the object's bounding box."""
    ys, xs = np.nonzero(mask)
    x0, y0, w, h = xs.min(), ys.min(), np.ptp(xs), np.ptp(ys)
    out = mask.copy()
    p1 = (int(x0 + box[0] * w), int(y0 + box[1] * h))
    p2 = (int(x0 + box[2] * w), int(y0 + box[3] * h))
    cv2.rectangle(out, p1, p2, 255, thickness=-1)
    return out


def truth(target: np.ndarray, original: np.ndarray) -> np.ndarray:
    """Target points off the original outline (by more than 1.5 px): the pseudo-contour."""
    d2 = ((target[:, None, :] - original[None, :, :]) ** 2).sum(-1)
    return np.sqrt(d2.min(axis=1)) > 1.5


#: Cases the detector gets wrong, with why (strict: they fail, or the mark must go).
KNOWN_MISSES = {
    ("cup", 3): "the arc hypotheses (issue 3) pick an alignment that flags the cup's bottom "
    "too: |D| = 1.16 |T|",
    ("bottle", 3): "the gated ICP (issue 3) fits the template to the bottle's body exactly and "
    "leaves its longer neck unexplained, flagged with the rectangle: |D| = 1.77 |T|",
    ("cup", 5): "with the registration's direction test (issue 3) the model's rim lies closer "
    "to the rectangle's edge where the two meet, and the run stops short: |D&T| = 0.896 |T|",
}


def _case(cls: str, i: int, box: tuple[float, float, float, float]) -> object:
    why = KNOWN_MISSES.get((cls, i))
    marks = [pytest.mark.xfail(reason=why, strict=True)] if why else []
    return pytest.param(cls, i, box, id=f"{cls}-{i}", marks=marks)


@pytest.mark.parametrize(("cls", "i", "box"), [_case(*c) for c in CASES])
def test_rectangle_occlusion_is_found_and_clean_member_is_not(
    mpeg7: Path, cls: str, i: int, box: tuple[float, float, float, float]
) -> None:
    model = outline(mpeg7, cls, 1)
    # Pad so that the rectangle may overhang the object's bounding box.
    mask = cv2.copyMakeBorder(
        read_mask(member(mpeg7, cls, i)), *[60] * 4, cv2.BORDER_CONSTANT, value=0
    )
    original = contour_from_mask(mask)
    target = contour_from_mask(add_rectangle(mask, box))
    assert model is not None and original is not None and target is not None
    true = truth(target, original)
    assert 0.15 < true.mean() < 0.45  # the case is what it says it is

    det = recontour.detect(model, target, method="ours")
    assert det.occluded
    # The paper's success rule, on the target outline: |D & T| >= 0.9 |T| and |D| <= 1.1 |T|.
    nearest = ((target[:, None, :] - det.target_points[None, :, :]) ** 2).sum(-1).argmin(axis=1)
    found = det.target_occluded[nearest]
    assert (found & true).sum() >= 0.9 * true.sum()
    assert found.sum() <= 1.1 * true.sum()
    # The recovered outline is closer to the unoccluded member than the occluded target is.
    assert mean_distance(det.recovered, original) < 0.5 * mean_distance(target, original)

    clean = recontour.detect(model, original, method="ours")
    assert clean.regions == []


def mean_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Symmetric mean closest-point distance between two point sets."""
    d = np.sqrt(((a[:, None, :] - b[None, :, :]) ** 2).sum(-1))
    return float(0.5 * (d.min(axis=1).mean() + d.min(axis=0).mean()))


#: Heavy occlusions by the benchmark's own generator (seed 0), one rectangle hiding half or more
#: of the member's outline: (class, member, mode, level in percent). Before the gated ICP and the
#: contradiction test of the alignment (issue 3) the detector missed every one of them (the
#: trimmed ICP slid the model onto the occluder, or a model scaled up onto the union won); now
#: each passes the paper's rule with a margin (recall >= 0.97, precision >= 0.95 when picked).
HEAVY = [
    ("children", 3, "cut", 60),
    ("children", 4, "cut", 60),
    ("apple", 5, "cut", 60),
    ("apple", 5, "add", 60),
    ("children", 2, "add", 50),
    ("car", 5, "add", 50),
    ("device0", 6, "add", 50),
]


def generated(
    folder: Path, cls: str, i: int, mode: str, level: int
) -> tuple[np.ndarray, np.ndarray]:
    """The benchmark generator's rectangle case (seed 0): the target and its true flags."""
    case = ev.occlusion_case(str(member(folder, cls, i)), cls, i, "rectangle", level, mode, 0)
    assert case is not None
    return case.truth.target, case.truth.target_occluded


def shortlisted(folder: Path, cls: str, i: int, target: np.ndarray, count: int) -> list[np.ndarray]:
    """Member 1 and the ``count`` other members (never member ``i``, the target's) least
    LAII-dissimilar to ``target``, as the evaluation picks a multi-template method's templates."""

    library = [outline(folder, cls, k) for k in range(2, 21) if k != i]
    return [
        outline(folder, cls, 1),
        *(library[j] for j in recontour.shortlist(library, target, count)),
    ]


def scored(det: recontour.Detection, target: np.ndarray, true: np.ndarray) -> ev.Score:
    """The paper's rule for a detection on the target's own points."""
    found = ev.transfer_flags(target, det.target_points, det.target_occluded)
    return ev.score_flags(true, found, arc_weights(target))


def only_first_passes(
    first: recontour.BestDetection,
    second: recontour.BestDetection,
    target: np.ndarray,
    true: np.ndarray,
) -> None:
    """The paper's rule passes the first ranking's detection and fails the second's."""
    score = scored(first.detection, target, true)
    assert score.success, (score.precision, score.recall)
    assert not scored(second.detection, target, true).success


@pytest.mark.parametrize(("cls", "i", "mode", "level"), HEAVY, ids=lambda v: str(v))
def test_heavy_rectangle_occlusion_is_found(
    mpeg7: Path, cls: str, i: int, mode: str, level: int
) -> None:
    target, true = generated(mpeg7, cls, i, mode, level)
    model = outline(mpeg7, cls, 1)
    det = recontour.detect(model, target)
    assert det.occluded
    score = scored(det, target, true)
    assert score.success, (score.precision, score.recall)


#: Added rectangles (the benchmark's generator, seed 0) whose outline runs near and along the
#: member's hidden part, so that the registration bends the template onto it and the occluded
#: run stops short of a junction (recall 0.66-0.88 without ``grow_residual``); grown through
#: the points the unbent, aligned template leaves outside, each passes with a margin (issue 3):
#: (class, member, level in percent).
GROWN = [("bottle", 5, 40), ("bone", 6, 50), ("hammer", 6, 60), ("car", 6, 20)]


@pytest.mark.parametrize(("cls", "i", "level"), GROWN, ids=lambda v: str(v))
def test_added_runs_grow_to_the_junctions_the_registration_bent_away(
    mpeg7: Path, cls: str, i: int, level: int
) -> None:
    target, true = generated(mpeg7, cls, i, "add", level)
    model = outline(mpeg7, cls, 1)
    # On one registration: a second, tighter one (added_inlier_factor) also stops the bending
    # at 50-60 %, and with it these pass without growing.
    once = {"added_inlier_factor": 1.0}
    grown = scored(recontour.detect(model, target, **once), target, true)
    stopped = scored(recontour.detect(model, target, grow_residual=0.0, **once), target, true)
    assert grown.success and grown.recall >= 0.95, (grown.precision, grown.recall)
    assert not stopped.success and stopped.recall < 0.9


#: Cut rectangles (the benchmark's generator, seed 0) where the template, registered once,
#: cannot follow the member's visible outline closely enough and flags part of it with the cut
#: (precision 0.47-0.88, or a run cut short); registered again with the looser inlier cut-off a
#: cut allows (``cut_inlier_factor``), each passes (issue 3): (class, member, level in
#: percent). The same sweep found four cases that pass only with one registration (apple-4 and
#: bell-9 at 30 %, bell-2 and car-7 at 40 %) against eleven that pass only with two.
#: Re-picked when the alignment's support began to weigh edge directions (cup-6-40 and
#: device0-6-20 no longer show it).
REREGISTERED = [("cup", 6, 20), ("bone", 4, 50), ("car", 4, 20), ("cup", 3, 30)]


@pytest.mark.parametrize(("cls", "i", "level"), REREGISTERED, ids=lambda v: str(v))
def test_a_cut_is_found_again_on_a_looser_registration(
    mpeg7: Path, cls: str, i: int, level: int
) -> None:
    target, true = generated(mpeg7, cls, i, "cut", level)
    model = outline(mpeg7, cls, 1)
    twice = scored(recontour.detect(model, target), target, true)
    once = scored(recontour.detect(model, target, cut_inlier_factor=1.0), target, true)
    assert twice.success and twice.precision >= 0.98, (twice.precision, twice.recall)
    assert not once.success


#: Cut rectangles (the benchmark's generator, seed 0) that remove the end of a handle, a bit or
#: a knob: the target's edge across it is far shorter than T_n, the template's hidden part long
#: (``cut_edges``, issue 3): (class, member, level in percent).
CUT_EDGES = [("key", 2, 30), ("hammer", 2, 30), ("bone", 4, 30)]


@pytest.mark.parametrize(("cls", "i", "level"), CUT_EDGES, ids=lambda v: str(v))
def test_a_cut_across_a_protrusion_is_found_by_the_template_s_length(
    mpeg7: Path, cls: str, i: int, level: int
) -> None:
    target, true = generated(mpeg7, cls, i, "cut", level)
    model = outline(mpeg7, cls, 1)
    edges = scored(recontour.detect(model, target, cut_edges=True), target, true)
    assert edges.success and edges.precision >= 0.95, (edges.precision, edges.recall)
    assert scored(recontour.detect(model, target), target, true).recall == 0.0


@pytest.mark.parametrize("i", [4, 5, 6], ids=lambda v: f"hammer-{v}")
def test_one_template_reads_a_shorter_handle_as_cut_so_cut_edges_is_off(
    mpeg7: Path, i: int
) -> None:
    # Why ``cut_edges`` is off by default: unoccluded hammers whose handles are shorter than
    # member 1's are, to one template, hammers whose handle was cut.
    model = outline(mpeg7, "hammer", 1)
    target = outline(mpeg7, "hammer", i)
    assert recontour.detect(model, target, cut_edges=True).occluded
    assert not recontour.detect(model, target).occluded


#: Added rectangles (the benchmark's generator, seed 0) hiding half or more of the member's
#: outline, beside which the registration bends the template onto the rectangle's edge and the
#: run stops short (recall 0.79-0.87); registered again with the tighter inlier cut-off such an
#: occlusion gets (``added_inlier_factor``), each passes (issue 3): (class, member, level in
#: percent). The sweep that found them (9 classes, members 2-8, 50 and 60 %) found four cases
#: gained and one lost (bat-6 at 50 %: precision 0.99 -> 0.82).
TIGHTENED = [("bone", 7, 60), ("elephant", 3, 50)]


@pytest.mark.parametrize(("cls", "i", "level"), TIGHTENED, ids=lambda v: str(v))
def test_a_long_added_occlusion_is_found_again_on_a_tighter_registration(
    mpeg7: Path, cls: str, i: int, level: int
) -> None:
    target, true = generated(mpeg7, cls, i, "add", level)
    model = outline(mpeg7, cls, 1)
    twice = scored(recontour.detect(model, target), target, true)
    once = scored(recontour.detect(model, target, added_inlier_factor=1.0), target, true)
    assert twice.success and twice.recall >= 0.92, (twice.precision, twice.recall)
    assert not once.success and once.recall < 0.9


#: Added rectangles (the benchmark's generator, seed 0) where the template that runs along the
#: occluder's outline explains the target best on the target's side, and the right one on the
#: model's side, which ``recontour.misfits`` takes when most detections read the occlusion as
#: added (issue 3): (class, member, level in percent).
#: Re-picked when the alignment's support began to weigh edge directions (bottle-6-40 and
#: apple-3-40 no longer show it).
RANKED = [("bottle", 4, 40), ("apple", 2, 30)]


@pytest.mark.parametrize(("cls", "i", "level"), RANKED, ids=lambda v: str(v))
def test_three_templates_are_ranked_on_the_side_the_occluder_leaves_clean(
    mpeg7: Path, cls: str, i: int, level: int
) -> None:
    target, true = generated(mpeg7, cls, i, "add", level)
    others = [k for k in range(2, 6) if k != i][:2]  # two fixed templates besides member 1
    models = [outline(mpeg7, cls, k) for k in (1, *others)]
    best = recontour.detect_best(models, target)
    on_target = recontour.detect_best(models, target, side="target")
    assert best.index != on_target.index
    only_first_passes(best, on_target, target, true)


#: Unoccluded bells (member numbers) that member 1 and the two lowest-numbered others read as
#: occluded, their own proportions taken for a hidden part, and that member 1 and the two others
#: least LAII-dissimilar to them (``recontour.shortlist``, as the evaluation picks ours-13's
#: templates) read as unoccluded (issue 3).
SHORTLISTED = [6, 13, 20]


@pytest.mark.parametrize("i", SHORTLISTED, ids=lambda v: f"bell-{v}")
def test_shortlisted_templates_take_a_bell_in_its_own_proportions_for_unoccluded(
    mpeg7: Path, i: int
) -> None:
    def shape(k: int) -> np.ndarray:
        return outline(mpeg7, "bell", k)

    target = shape(i)
    others = [k for k in range(2, 21) if k != i]
    library = [shape(k) for k in others]
    near = recontour.shortlist(library, target, 2)
    lowest = recontour.detect_best([shape(1), *library[:2]], target)
    shortlisted = recontour.detect_best([shape(1), *(library[j] for j in near)], target)
    assert lowest.detection.occluded
    assert not shortlisted.detection.occluded, [others[j] for j in near]


#: Added rectangles (the benchmark's generator, seed 0) where member 1 and four shortlisted
#: templates mostly find the occlusion, and the template that fits the visible part and hides the
#: rest inside the target wins only once such hidden points cost ``recontour.HIDDEN_COST``
#: instead of as much as unexplained ones (issue 3): (class, member, level in percent).
#: Re-picked when the alignment's support began to weigh edge directions (car-2-50 no longer
#: shows it).
HIDDEN = [("car", 2, 40), ("cup", 6, 30), ("bottle", 5, 50)]


@pytest.mark.parametrize(("cls", "i", "level"), HIDDEN, ids=lambda v: str(v))
def test_hidden_model_points_inside_the_target_cost_less_than_unexplained_ones(
    mpeg7: Path, cls: str, i: int, level: int
) -> None:
    target, true = generated(mpeg7, cls, i, "add", level)
    models = shortlisted(mpeg7, cls, i, target, 4)
    # The misfit alone (recovery_weight=0): the recovered contours would pick these winners
    # with either cost, and this test is of the cost.
    best = recontour.detect_best(models, target, recovery_weight=0.0)
    flat = recontour.detect_best(models, target, hidden_cost=1.0, recovery_weight=0.0)
    assert best.index != flat.index
    only_first_passes(best, flat, target, true)


#: Rectangles (the benchmark's generator, seed 0) where member 1 and four shortlisted templates
#: explain the target about equally (misfits within ``recontour.RECOVERY_MARGIN``), and the one
#: whose recovered contour looks like the other templates passes the paper's rule while the one
#: of least misfit alone fails (issue 3): (class, member, mode, level in percent).
#: Re-picked when the alignment's support began to weigh edge directions (bell-2 cut 40 and
#: cup-4 cut 30 no longer show it).
RECOVERED = [("hammer", 2, "add", 40), ("hammer", 8, "cut", 50), ("bell", 6, "add", 20)]


@pytest.mark.parametrize(("cls", "i", "mode", "level"), RECOVERED, ids=lambda v: str(v))
def test_the_recovered_contour_decides_between_near_equal_misfits(
    mpeg7: Path, cls: str, i: int, mode: str, level: int
) -> None:
    target, true = generated(mpeg7, cls, i, mode, level)
    models = shortlisted(mpeg7, cls, i, target, 4)
    best = recontour.detect_best(models, target)
    flat = recontour.detect_best(models, target, recovery_weight=0.0)
    assert best.index != flat.index
    assert best.misfits[best.index] <= best.misfits.min() + recontour.RECOVERY_MARGIN
    only_first_passes(best, flat, target, true)


#: Rectangles (the benchmark's generator, seed 0) that member 1 and nine shortlisted templates
#: with ``cut_edges`` (the evaluation's multi-template method when this was found) get wrong on a
#: target resampled to the models' 100 points and right on one of 150 (issue 3): (class, member,
#: mode, level in percent).
#: Re-picked when the alignment's support began to weigh edge directions (cup-2 cut 60 no
#: longer shows it).
FINER = [("cup", 2, "cut", 40), ("car", 4, "add", 50), ("bone", 3, "cut", 30)]


@pytest.mark.parametrize(("cls", "i", "mode", "level"), FINER, ids=lambda v: str(v))
def test_ten_templates_rank_better_on_a_finer_target(
    mpeg7: Path, cls: str, i: int, mode: str, level: int
) -> None:
    target, true = generated(mpeg7, cls, i, mode, level)
    models = shortlisted(mpeg7, cls, i, target, 9)
    fine = recontour.detect_best(models, target, cut_edges=True, target_n=150)
    coarse = recontour.detect_best(models, target, cut_edges=True)
    assert len(fine.detection.target_points) == 150
    only_first_passes(fine, coarse, target, true)


#: Unoccluded members (class, member number) that member 1 and nine shortlisted templates (the
#: evaluation's multi-template method when this was found) read as occluded through one template's
#: difference from the target that none of the others sees there, and that an unoccluded reading
#: nearly as good explains (``recontour.AGREEMENT``; issue 3).
DISAGREED = [("cup", 4), ("fork", 2), ("elephant", 6)]


@pytest.mark.parametrize(("cls", "i"), DISAGREED, ids=lambda v: str(v))
def test_an_occlusion_only_one_template_sees_gives_way_to_an_unoccluded_reading(
    mpeg7: Path, cls: str, i: int
) -> None:
    target = outline(mpeg7, cls, i)
    models = shortlisted(mpeg7, cls, i, target, 9)
    best = recontour.detect_best(models, target, cut_edges=True, target_n=150)
    unchecked = recontour.detect_best(models, target, cut_edges=True, target_n=150, agreement=0)
    assert unchecked.detection.occluded
    assert not best.detection.occluded
    margin = recontour.AGREEMENT_MARGIN
    assert best.misfits[best.index] <= unchecked.misfits[unchecked.index] + margin


def test_recovered_contour_keeps_its_parts_in_place_where_the_outline_runs_past_itself(
    mpeg7: Path,
) -> None:
    # Bottle 4 cut by three shapes at 40 %: the cuts leave slivers where the traced outline runs
    # a pixel from itself, so a resampled point's nearest contour pixel can lie across the
    # sliver. Placed by nearest pixel, a spliced part landed in the wrong run and the recovered
    # contour came out 1.63x as long as det.recovered, a chord across the bottle; placed by arc
    # length, the two agree to the traced outline's staircase.
    path = member(mpeg7, "bottle", 4)
    case = ev.occlusion_case(str(path), "bottle", 4, "three", 40, "cut", 0)
    assert case is not None
    target = case.truth.target.astype(float)
    det = recontour.detect(outline(mpeg7, "bottle", 1), target)
    assert det.occluded and len(det.regions) == 3

    def perimeter(c: np.ndarray) -> float:
        return float(np.linalg.norm(np.roll(c, -1, axis=0) - c, axis=1).sum())

    out = recontour.recovered_contour(det, target)
    assert 1.0 < perimeter(out) / perimeter(np.asarray(det.recovered)) < 1.25
    steps = np.linalg.norm(np.roll(out, -1, axis=0) - out, axis=1)
    assert steps.max() < 10  # no chord: the longest step is a spliced model's spacing
